"""Measuring a six-degree-of-freedom run in depth: dive rate, heave, pitch and roll per stroke.

The robot's own channels (``Z``, m, up, 0 at the surface; ``pitch``, rad, positive nose down;
``roll``, rad; docs/model.md, "Six degrees of freedom: the body") are measured over the same
whole stroke cycles as the planar metrics (:mod:`foldfin.metrics.performance`):

* the change of a signal over a cycle, ``y(t_k + T) - y(t_k)`` (:func:`cycle_changes`); its
  mean over the cycles divided by ``T`` is the mean of ``dy/dt`` over them, exactly;
* the swing of a signal within a cycle, half the peak-to-peak of ``y`` less the chord from
  ``y(t_k)`` to ``y(t_k + T)`` (:func:`cycle_swings`): a body that dives while it heaves
  swings about its descent, so a steady dive alone has no swing;
* cycle means as :func:`foldfin.metrics.signals.cycle_means`.

:func:`depth_metrics` gathers them into :class:`DepthMetrics` (units in
:data:`DEPTH_METRIC_UNITS`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.formats.jsonable import jsonable
from foldfin.metrics.signals import clip_window, cycle_means
from foldfin.model.scenario import STROKE_TOLERANCE

__all__ = ["DEPTH_CHANNELS", "DEPTH_METRIC_UNITS", "DepthMetrics", "cycle_changes",
           "cycle_swings", "depth_metrics", "empty_depth_metrics"]

DEPTH_CHANNELS = ("Z", "pitch", "roll")
"""The channels a result must carry for its depth metrics (a six-degree-of-freedom run's)."""

DEPTH_METRIC_UNITS: dict[str, str] = {
    "depth_change_per_stroke_m": "m",
    "dive_rate_m_s": "m/s",
    "heave_amplitude_m": "m",
    "pitch_amplitude_rad": "rad",
    "roll_amplitude_rad": "rad",
    "mean_pitch_rad": "rad",
    "mean_roll_rad": "rad",
}
"""Unit of every field of :class:`DepthMetrics`."""


@dataclass(frozen=True)
class DepthMetrics:
    """The depth, heave, pitch and roll of the steady cycles of a six-degree-of-freedom run;
    units in :data:`DEPTH_METRIC_UNITS`, NaN where they could not be measured."""

    depth_change_per_stroke_m: float
    """Mean over the steady cycles of the depth gained in one stroke cycle,
    ``-(Z(t_k + T) - Z(t_k))``, m (positive: deeper)."""
    dive_rate_m_s: float
    """Mean of dZ/dt over the steady cycles, m/s (negative: diving)."""
    heave_amplitude_m: float
    """Mean over the steady cycles of the half peak-to-peak of Z about the cycle's chord, m."""
    pitch_amplitude_rad: float
    """Mean over the steady cycles of the half peak-to-peak of the pitch about the cycle's
    chord, rad."""
    roll_amplitude_rad: float
    """Mean over the steady cycles of the half peak-to-peak of the roll about the cycle's
    chord, rad."""
    mean_pitch_rad: float
    """Mean pitch over the steady cycles, rad (positive: nose down)."""
    mean_roll_rad: float
    """Mean roll over the steady cycles, rad."""

    def to_dict(self) -> dict[str, Any]:
        """Field -> value with plain Python types; NaN and infinities become ``None``."""
        return {f.name: jsonable(getattr(self, f.name)) for f in dataclasses.fields(self)}


def empty_depth_metrics() -> DepthMetrics:
    """The :class:`DepthMetrics` of a run that failed or never settled: every field NaN."""
    return DepthMetrics(**{name: math.nan for name in DEPTH_METRIC_UNITS})


def _cycles(t: Any, y: Any, period: float, t_start: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, y, starts)``: the samples as float arrays and the starts of the whole cycles of
    :func:`cycle_means` (which checks the arguments)."""
    starts, _ = cycle_means(t, y, period, t_start)
    return np.asarray(t, dtype=np.float64), np.asarray(y, dtype=np.float64), starts


def cycle_changes(t: Any, y: Any, period: float,
                  t_start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``y(t_k + T) - y(t_k)`` over each whole cycle (the cycles of
    :func:`foldfin.metrics.signals.cycle_means`), ``y`` interpolated linearly at the edges.

    Returns ``(starts, changes)``: cycle start times (s) and the changes (units of ``y``).
    """
    t, y, starts = _cycles(t, y, period, t_start)
    changes = np.empty(starts.size)
    for k, a in enumerate(starts):
        lo, hi = clip_window(t, a, a + period)
        y_lo, y_hi = np.interp([lo, hi], t, y)
        changes[k] = y_hi - y_lo
    return starts, changes


def cycle_swings(t: Any, y: Any, period: float,
                 t_start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Half the peak-to-peak of ``y`` less its chord within each whole cycle.

    In cycle ``[a, b]`` the chord is the line from ``(a, y(a))`` to ``(b, y(b))``; the swing
    is ``(max r - min r) / 2`` of ``r = y - chord`` over the samples inside and the two edges
    (where ``r = 0``). A sine of amplitude ``A`` and period ``T`` gives ``A`` (to the
    sampling), whatever steady drift it rides on.

    Returns ``(starts, swings)``: cycle start times (s) and the swings (units of ``y``).
    """
    t, y, starts = _cycles(t, y, period, t_start)
    swings = np.empty(starts.size)
    for k, a in enumerate(starts):
        lo, hi = clip_window(t, a, a + period)
        y_lo, y_hi = np.interp([lo, hi], t, y)
        inside = (t >= lo) & (t <= hi)
        residual = y[inside] - (y_lo + (y_hi - y_lo) * (t[inside] - lo) / (hi - lo))
        values = np.concatenate((residual, [0.0]))
        swings[k] = 0.5 * (np.max(values) - np.min(values))
    return starts, swings


def depth_metrics(t: Any, z: Any, pitch: Any, roll: Any, period: float,
                  t0: float) -> DepthMetrics:
    """:class:`DepthMetrics` over the whole cycles of ``period`` (s; aligned to t = 0) that
    start at ``t0`` (s) or later: ``z`` is the height Z (m, up), ``pitch`` and ``roll`` the
    Euler angles (rad), all sampled at ``t`` (s).

    Raises
    ------
    ValueError
        If no whole cycle starts at ``t0`` or later, or for malformed input.
    """
    starts, dz = cycle_changes(t, z, period)
    steady = starts >= t0 - STROKE_TOLERANCE * period
    if not steady.any():
        raise ValueError(f"t0: no whole cycle of {period:.6g} s starts at {t0!r} s or later")

    def steady_mean(values: np.ndarray) -> float:
        return float(np.mean(values[steady]))

    change = steady_mean(dz)
    return DepthMetrics(
        depth_change_per_stroke_m=-change,
        dive_rate_m_s=change / period,
        heave_amplitude_m=steady_mean(cycle_swings(t, z, period)[1]),
        pitch_amplitude_rad=steady_mean(cycle_swings(t, pitch, period)[1]),
        roll_amplitude_rad=steady_mean(cycle_swings(t, roll, period)[1]),
        mean_pitch_rad=steady_mean(cycle_means(t, pitch, period)[1]),
        mean_roll_rad=steady_mean(cycle_means(t, roll, period)[1]),
    )
