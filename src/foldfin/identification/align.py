"""Aligning records in time: resampling, and a record's clock offset against a reference.

:func:`resample` and :func:`resample_record` interpolate onto a new time axis;
:func:`estimate_offset` finds the offset ``s`` (s) with ``y(t) ~ y_ref(t - s)`` by a global
grid search and :func:`refine_offset` polishes it by Gauss-Newton steps (the swim fit profiles
an ``align = "xcorr"`` record's offset this way); :func:`require_time_zero` refuses a
record whose time zero a fit needs and its sidecar does not give, and
:func:`warn_time_zero_assumed` says in one line where it is assumed.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.formats.text import shown
from foldfin.identification.record_format import Record, RecordError

__all__ = ["UnalignedRecordWarning", "estimate_offset", "refine_offset", "require_time_zero",
           "resample", "resample_record", "warn_time_zero_assumed"]


class UnalignedRecordWarning(UserWarning):
    """A swim record whose sidecar says nowhere when the drive starts: its time is read as
    drive time (``align = "none"``) without the sidecar saying so."""


_NO_TIME_ZERO = "time.align: not given, and neither [time] offset_s nor an 'led' column " \
                "says when the drive starts"


def warn_time_zero_assumed(sidecar_path: Path, *, stacklevel: int = 2) -> None:
    """Warn (one line, :class:`UnalignedRecordWarning`) that the record of ``sidecar_path``
    is read as drive time without its sidecar saying so."""
    warnings.warn(f"{sidecar_path}: {_NO_TIME_ZERO}: the record's time is read as drive time "
                  "(align = 'none'); write align = 'none' to say so, or give [time] offset_s",
                  UnalignedRecordWarning, stacklevel=stacklevel + 1)


def require_time_zero(record: Record, needed_for: str) -> None:
    """Refuse (one-line RecordError naming the sidecar's ``time.align``) a record whose
    time zero was assumed, not given (:attr:`Record.align_assumed`), where ``needed_for``
    (what the fit does with it, e.g. "the camera's steady window") depends on it."""
    if record.align_assumed:
        raise RecordError(f"{record.sidecar_path}: {_NO_TIME_ZERO}; {needed_for} is in drive "
                          "time: give [time] offset_s (the drive start on the record's clock, "
                          "s), an 'led' column, or align = 'none' if the record starts with "
                          "the drive")


# --------------------------------------------------------------------------- resampling

def resample(t: Any, y: Any, t_new: Any, *, extrapolate: bool = False) -> np.ndarray:
    """Linear interpolation of ``(t, y)`` at ``t_new``.

    Outside ``[t[0], t[-1]]`` the result is NaN unless ``extrapolate`` (then the end values
    are held).
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    t_new = np.asarray(t_new, dtype=np.float64)
    if t.ndim != 1 or t.shape != y.shape or t.size < 2:
        raise ValueError("resample: t and y must be 1-D of the same length >= 2")
    if extrapolate:
        return np.interp(t_new, t, y)
    return np.interp(t_new, t, y, left=np.nan, right=np.nan)


def resample_record(record: Record, rate_hz: float, *, start: float | None = None,
                    end: float | None = None) -> Record:
    """A copy of ``record`` resampled at ``rate_hz`` on its own clock, between ``start`` and
    ``end`` (default: its whole span)."""
    if record.time is None:
        raise ValueError(f"{record.name}: a {record.kind} record has no time axis")
    if not rate_hz > 0:
        raise ValueError(f"rate_hz must be > 0, got {shown(rate_hz)}")
    t0 = record.time[0] if start is None else start
    t1 = record.time[-1] if end is None else end
    n = int(math.floor((t1 - t0) * rate_hz + 1e-9)) + 1
    t_new = t0 + np.arange(n) / rate_hz
    channels = {k: resample(record.time, v, t_new) for k, v in record.channels.items()}
    return dataclasses.replace(record, time=t_new, channels=channels, sample_rate_hz=rate_hz)


# --------------------------------------------------------------------------- time offsets

def _sse_at(t: np.ndarray, y: np.ndarray, t_ref: np.ndarray, y_ref: np.ndarray,
            shifts: np.ndarray) -> np.ndarray:
    out = np.empty(shifts.size)
    for k, s in enumerate(shifts):
        r = y - np.interp(t - s, t_ref, y_ref)
        out[k] = float(np.dot(r, r))
    return out


def refine_offset(t: Any, y: Any, t_ref: Any, y_ref: Any, offset: float, *,
                  iterations: int = 4, max_step: float | None = None) -> float:
    """Gauss-Newton refinement of the offset ``s`` minimising ``sum (y - y_ref(t - s))^2``.

    ``y_ref`` is held at its end values outside its range. Deterministic (a fixed number of
    iterations from ``offset``), so a residual that profiles the offset out this way stays a
    smooth function of the model parameters. Several channels: pass 2-D ``y``/``y_ref`` of
    shape (n_channels, n).
    """
    t = np.asarray(t, dtype=np.float64)
    t_ref = np.asarray(t_ref, dtype=np.float64)
    y = np.atleast_2d(np.asarray(y, dtype=np.float64))
    y_ref = np.atleast_2d(np.asarray(y_ref, dtype=np.float64))
    dref = np.gradient(y_ref, t_ref, axis=1)
    dt = float(np.median(np.diff(t_ref)))
    max_step = 10 * dt if max_step is None else max_step
    s = float(offset)
    for _ in range(iterations):
        num = den = 0.0
        for yc, rc, dc in zip(y, y_ref, dref):
            tau = t - s
            r = yc - np.interp(tau, t_ref, rc)
            g = np.interp(tau, t_ref, dc)  # d r / d s
            num += float(np.dot(r, g))
            den += float(np.dot(g, g))
        if den <= 0:
            break
        step = -num / den
        s += float(np.clip(step, -max_step, max_step))
    return s


def estimate_offset(t: Any, y: Any, t_ref: Any, y_ref: Any, *,
                    bounds: tuple[float, float] = (-2.0, 2.0),
                    step: float | None = None) -> float:
    """The offset ``s`` (s) such that ``y(t) ~ y_ref(t - s)``: a record sampled at its own
    clock ``t`` against a reference on drive time ``t_ref``.

    Global search of the sum of squared differences on a grid of ``step`` (default half the
    record's sample interval) over ``bounds``, a parabola through the best three points, then
    :func:`refine_offset`. ``y_ref`` is held at its end values outside its range, so a record
    that starts before the drive aligns on the onset of motion.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    t_ref = np.asarray(t_ref, dtype=np.float64)
    y_ref = np.asarray(y_ref, dtype=np.float64)
    if t.shape != y.shape or t_ref.shape != y_ref.shape or t.size < 3 or t_ref.size < 3:
        raise ValueError("estimate_offset: need matching 1-D (t, y) and (t_ref, y_ref) of "
                         "at least 3 samples")
    lo, hi = float(bounds[0]), float(bounds[1])
    if not hi > lo:
        raise ValueError(f"estimate_offset: bounds must be increasing, got {shown(bounds)}")
    if step is None:
        step = 0.5 * float(np.median(np.diff(t)))
    shifts = np.arange(lo, hi + 0.5 * step, step)
    sse = _sse_at(t, y, t_ref, y_ref, shifts)
    k = int(np.argmin(sse))
    best = float(shifts[k])
    if 0 < k < shifts.size - 1:
        a, b, c = sse[k - 1], sse[k], sse[k + 1]
        den = a - 2 * b + c
        if den > 0:
            best += 0.5 * step * (a - c) / den
    return refine_offset(t, y, t_ref, y_ref, best, max_step=step)
