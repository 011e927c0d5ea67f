"""Bench tests of the fin joints (Sec. 4.2, Table I): stiffness, free-decay damping, Table I.

* :func:`fit_stiffness` -- k_f and k_b from a load-deflection test: one ordinary least-squares
  line ``tau = c + k theta`` per side of the joint, with standard errors.
* :func:`fit_free_decay` -- b_f from a free-decay trace: extremes found and refined by a local
  parabola, the logarithmic decrement from their successive peak-to-peak heights (baseline-free),
  the damping ratio from the exact relation ``delta = 2 pi zeta / sqrt(1 - zeta^2)``, and
  ``b_f = 2 zeta sqrt(k J_p)``; the paper's approximation ``b_f ~ (1/pi) sqrt(k J_p) delta``
  and its bias ``1/sqrt(1 - zeta^2) - 1`` are reported alongside.
* :func:`bench_table` -- Table I (k_f, k_b, b_f per fin type) from a folder of such records.

Units: angles in rad, torques in N m, stiffness in N m/rad, damping in N m s/rad, inertia in
kg m^2 (Table I prints "N/rad" and "Ns/rad"; the joint is rotational).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.params import FinPanel
from foldfin.formats.document import Block, Document, to_markdown
from foldfin.formats.text import shown
from foldfin.identification.record_format import Record, RecordError
from foldfin.identification.record_load import load_records

__all__ = [
    "BenchRow",
    "DecayEstimate",
    "LineFit",
    "StiffnessEstimate",
    "bench_table",
    "damped_oscillation",
    "fit_free_decay",
    "fit_line",
    "fit_stiffness",
    "table_csv",
    "table_blocks",
    "table_markdown",
]


# --------------------------------------------------------------------------- stiffness

@dataclass(frozen=True)
class LineFit:
    """Ordinary least squares ``y = intercept + slope x`` with standard errors."""

    slope: float
    slope_se: float
    intercept: float
    intercept_se: float
    n: int
    rms: float


def fit_line(x: Any, y: Any, *, through_origin: bool = False) -> LineFit:
    """OLS line with the classical standard errors ``s^2 (X^T X)^-1``, ``s^2 = SSR/(n - p)``."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    p = 1 if through_origin else 2
    if x.size != y.size or x.size < p + 1:
        raise ValueError(f"fit_line: need at least {p + 1} points, got {x.size}")
    design = x[:, None] if through_origin else np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    s2 = float(resid @ resid) / (x.size - p)
    cov = s2 * np.linalg.inv(design.T @ design)
    if through_origin:
        return LineFit(float(coef[0]), float(math.sqrt(cov[0, 0])), 0.0, 0.0, x.size,
                       float(np.sqrt(np.mean(resid**2))))
    return LineFit(float(coef[1]), float(math.sqrt(cov[1, 1])), float(coef[0]),
                   float(math.sqrt(cov[0, 0])), x.size, float(np.sqrt(np.mean(resid**2))))


@dataclass(frozen=True)
class StiffnessEstimate:
    """k_f (soft side) and k_b (stiff side) of one joint, N m/rad, with their fits."""

    k_soft: float
    k_soft_se: float
    k_stiff: float
    k_stiff_se: float
    soft: LineFit
    stiff: LineFit
    soft_side: str


def fit_stiffness(angle: Any, torque: Any, *, soft_side: str = "positive",
                  split: float = 0.0, through_origin: bool = False) -> StiffnessEstimate:
    """One linear fit per side of the joint: ``tau = c + k theta``.

    ``angle`` (rad) and ``torque`` (N m, the torque *applied* to hold the deflection) of a
    load-deflection test; points with ``angle > split`` form one side, ``angle < split`` the
    other; ``soft_side`` says which is the soft (folding) side. Each side needs 3 points.
    """
    theta = np.asarray(angle, dtype=np.float64)
    tau = np.asarray(torque, dtype=np.float64)
    if soft_side not in ("positive", "negative"):
        raise ValueError(f"soft_side must be 'positive' or 'negative', got {shown(soft_side)}")
    pos, neg = theta > split, theta < split
    fits = {}
    for label, sel in (("positive", pos), ("negative", neg)):
        if np.count_nonzero(sel) < 3:
            raise ValueError(f"load-deflection: only {np.count_nonzero(sel)} point(s) on the "
                             f"{label} side of the joint; need at least 3")
        fits[label] = fit_line(theta[sel], tau[sel], through_origin=through_origin)
        if not fits[label].slope > 0:
            raise ValueError(f"load-deflection: the torque does not rise with the angle on the "
                             f"{label} side (slope {fits[label].slope:.3g} N m/rad); give the "
                             "applied torque, not the restoring one")
    soft = fits[soft_side]
    stiff = fits["negative" if soft_side == "positive" else "positive"]
    return StiffnessEstimate(soft.slope, soft.slope_se, stiff.slope, stiff.slope_se, soft,
                             stiff, soft_side)


# --------------------------------------------------------------------------- free decay

def damped_oscillation(t: Any, *, stiffness: float, damping: float, inertia: float,
                       amplitude: float, phase: float = 0.0, baseline: float = 0.0) -> np.ndarray:
    """The analytic under-damped oscillator ``J x'' + b x' + k x = 0`` released from rest.

    ``x(t) = baseline + A e^{-zeta w_n t} (cos(w_d t) + zeta/sqrt(1-zeta^2) sin(w_d t))`` for
    ``phase = 0`` (x(0) = A, x'(0) = 0); a non-zero ``phase`` shifts the cosine start.
    """
    t = np.asarray(t, dtype=np.float64)
    wn = math.sqrt(stiffness / inertia)
    zeta = damping / (2.0 * math.sqrt(stiffness * inertia))
    if not 0 <= zeta < 1:
        raise ValueError(f"damped_oscillation: zeta = {zeta:.3g} is not under-damped")
    wd = wn * math.sqrt(1 - zeta**2)
    c = zeta / math.sqrt(1 - zeta**2)
    return baseline + amplitude * np.exp(-zeta * wn * t) * (np.cos(wd * t + phase)
                                                            + c * np.sin(wd * t + phase))


@dataclass(frozen=True)
class DecayEstimate:
    """Damping of a joint from one free-decay trace."""

    delta: float
    """Logarithmic decrement per cycle, ln(x_i / x_(i+1)) (regression over all extremes)."""
    delta_se: float
    delta_spread: float
    """Standard deviation of the successive single-cycle decrements."""
    zeta: float
    """Damping ratio from the exact relation delta = 2 pi zeta / sqrt(1 - zeta^2)."""
    zeta_se: float
    damped_frequency_hz: float
    natural_frequency_hz: float
    stiffness: float
    stiffness_se: float
    inertia: float
    damping: float
    """b_f = 2 zeta sqrt(k J_p), N m s/rad (exact)."""
    damping_se: float
    damping_paper: float
    """The paper's b_f ~ (1/pi) sqrt(k J_p) delta."""
    approximation_bias: float
    """damping_paper / damping - 1 = 1/sqrt(1 - zeta^2) - 1 (> 0: the approximation is high)."""
    damping_dynamic: float
    """b_f = 2 zeta J_p w_n from the measured frequency alone (independent of k)."""
    stiffness_dynamic: float
    """k = J_p w_n^2 implied by the measured frequency (a consistency check on k)."""
    n_extremes: int
    extreme_times: tuple[float, ...] = field(repr=False, default=())
    extreme_values: tuple[float, ...] = field(repr=False, default=())
    successive: tuple[float, ...] = field(repr=False, default=())


def _noise_sigma(x: np.ndarray) -> float:
    """Robust white-noise level from second differences (MAD), in x's units."""
    d2 = np.diff(x, 2)
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def _extremes(t: np.ndarray, x: np.ndarray, min_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Alternating extremes of an oscillation, each refined by a local parabola."""
    from scipy.signal import find_peaks, periodogram

    fs = 1.0 / float(np.median(np.diff(t)))
    centred = x - np.median(x[-max(5, x.size // 5):])
    freqs, power = periodogram(centred * np.hanning(centred.size), fs=fs)
    f0 = float(freqs[1:][np.argmax(power[1:])])
    if not f0 > 0:
        raise ValueError("free decay: no oscillation found")
    half = 0.5 * fs / f0
    distance = max(1, int(0.6 * 2 * half))
    found = []
    for sign in (1.0, -1.0):
        idx, _ = find_peaks(sign * centred, distance=distance, prominence=min_height)
        found += [(int(i), sign) for i in idx]
    found.sort()
    # keep alternating maxima/minima (the larger of a same-sign run)
    kept: list[tuple[int, float]] = []
    for i, sign in found:
        if kept and kept[-1][1] == sign:
            if sign * centred[i] > sign * centred[kept[-1][0]]:
                kept[-1] = (i, sign)
            continue
        kept.append((i, sign))
    w = max(2, int(round(0.1 * 2 * half)))
    times, values = [], []
    for i, _sign in kept:
        lo, hi = max(0, i - w), min(x.size, i + w + 1)
        if hi - lo < 5:
            continue
        tt = t[lo:hi] - t[i]
        a, b, c = np.polyfit(tt, x[lo:hi], 2)
        if a == 0 or abs(-b / (2 * a)) > (t[hi - 1] - t[lo]):
            times.append(t[i])
            values.append(x[i])
            continue
        tv = -b / (2 * a)
        times.append(t[i] + tv)
        values.append(c - b * b / (4 * a))
    return np.asarray(times), np.asarray(values)


def fit_free_decay(t: Any, angle: Any, *, inertia: float, stiffness: float | None = None,
                   stiffness_se: float = 0.0, inertia_se: float = 0.0,
                   noise_floor: float = 15.0, max_extremes: int | None = None) -> DecayEstimate:
    """Damping of a joint from a free-decay trace ``angle(t)`` (rad).

    Extremes are detected (alternating maxima and minima, prominence above ``noise_floor``
    times the noise level) and refined by a parabola through the samples within a tenth of a
    period. Successive peak-to-peak heights ``h_k = |x_k - x_(k+1)|`` shrink by ``e^{delta/2}``
    per half cycle whatever the baseline, so ``delta`` is twice the slope of a weighted
    regression of ``-ln h_k`` on ``k``; its standard error comes from that regression and the
    spread from the successive single-cycle decrements ``2 ln(h_k / h_(k+1))``. Heights below
    ``noise_floor`` noise levels are not used.

    ``stiffness`` (N m/rad, e.g. k_f from :func:`fit_stiffness`) enters ``b = 2 zeta sqrt(k J)``;
    without it the dynamic value ``J w_n^2`` is used. Standard errors propagate those of
    ``delta``, ``stiffness`` and ``inertia`` to first order.
    """
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(angle, dtype=np.float64)
    if t.size != x.size or t.size < 20:
        raise ValueError("free decay: need matching time and angle arrays of >= 20 samples")
    if not inertia > 0:
        raise ValueError(f"free decay: inertia must be > 0, got {shown(inertia)}")
    sigma = max(_noise_sigma(x), 1e-12 * float(np.max(np.abs(x - np.median(x))) or 1.0))
    times, values = _extremes(t, x, noise_floor * sigma)
    heights = np.abs(np.diff(values))
    keep = heights > noise_floor * sigma
    # use the leading run of heights above the floor (the tail is noise)
    n_keep = int(np.argmin(keep)) if not keep.all() else keep.size
    heights = heights[:n_keep]
    if max_extremes is not None:
        heights = heights[:max_extremes]
    if heights.size < 3:
        raise ValueError(f"free decay: only {heights.size} peak-to-peak height(s) above the "
                         f"noise (need 3); record a larger release angle or less noise")
    k_idx = np.arange(heights.size, dtype=np.float64)
    y = np.log(heights)
    # var(ln h) ~ (sqrt(2) sigma / h)^2: weight by h^2
    wts = heights**2
    design = np.column_stack([np.ones_like(k_idx), k_idx])
    wd = design * np.sqrt(wts)[:, None]
    coef, *_ = np.linalg.lstsq(wd, y * np.sqrt(wts), rcond=None)
    resid = (y - design @ coef) * np.sqrt(wts)
    dof = max(heights.size - 2, 1)
    s2 = float(resid @ resid) / dof
    # floor the scatter by the noise model: var(ln h) = 2 sigma^2 / h^2 (weighted: 2 sigma^2)
    s2 = max(s2, 2.0 * sigma**2)
    cov = s2 * np.linalg.inv(wd.T @ wd)
    delta = -2.0 * float(coef[1])
    delta_se = 2.0 * math.sqrt(float(cov[1, 1]))
    successive = 2.0 * np.log(heights[:-1] / heights[1:])
    spread = float(np.std(successive, ddof=1)) if successive.size > 1 else math.nan
    if not delta > 0:
        raise ValueError(f"free decay: the oscillation does not decay (delta = {delta:.3g})")
    ext_t = times[: heights.size + 1]
    half_period = fit_line(np.arange(ext_t.size), ext_t).slope
    fd = 1.0 / (2.0 * half_period)
    zeta = delta / math.sqrt(4 * math.pi**2 + delta**2)
    dzeta = 4 * math.pi**2 / (4 * math.pi**2 + delta**2) ** 1.5
    zeta_se = dzeta * delta_se
    wn = 2 * math.pi * fd / math.sqrt(1 - zeta**2)
    k_dyn = inertia * wn**2
    k = k_dyn if stiffness is None else float(stiffness)
    k_se = 0.0 if stiffness is None else float(stiffness_se)
    root = math.sqrt(k * inertia)
    b = 2 * zeta * root
    rel = math.sqrt((zeta_se / zeta) ** 2 + (0.5 * k_se / k) ** 2
                    + (0.5 * inertia_se / inertia) ** 2)
    b_paper = root * delta / math.pi
    return DecayEstimate(
        delta=delta, delta_se=delta_se, delta_spread=spread, zeta=zeta, zeta_se=zeta_se,
        damped_frequency_hz=fd, natural_frequency_hz=wn / (2 * math.pi), stiffness=k,
        stiffness_se=k_se, inertia=inertia, damping=b, damping_se=b * rel,
        damping_paper=b_paper, approximation_bias=b_paper / b - 1.0,
        damping_dynamic=2 * zeta * inertia * wn, stiffness_dynamic=k_dyn,
        n_extremes=int(heights.size + 1), extreme_times=tuple(map(float, ext_t)),
        extreme_values=tuple(map(float, values[: heights.size + 1])),
        successive=tuple(map(float, successive)))


# --------------------------------------------------------------------------- Table I

@dataclass(frozen=True)
class BenchRow:
    """One row of Table I: a fin type's joint, with standard errors and diagnostics."""

    fin: str
    k_soft: float
    k_soft_se: float
    k_stiff: float
    k_stiff_se: float
    damping: float
    damping_se: float
    damping_paper: float
    approximation_bias: float
    zeta: float
    delta: float
    delta_spread: float
    inertia: float
    natural_frequency_hz: float
    stiffness_dynamic: float
    n_load_points: int
    n_decay_records: int
    sources: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["sources"] = list(self.sources)
        out["notes"] = list(self.notes)
        return out

    def joint_overrides(self) -> dict[str, float]:
        """``joint.k_soft``, ``joint.k_stiff``, ``joint.damping`` for a Config."""
        out = {}
        if math.isfinite(self.k_soft):
            out["joint.k_soft"] = self.k_soft
        if math.isfinite(self.k_stiff):
            out["joint.k_stiff"] = self.k_stiff
        if math.isfinite(self.damping):
            out["joint.damping"] = self.damping
        return out


def _default_inertia() -> float:

    return FinPanel().inertia_about_joint


def _record_fin(record: Record) -> str:
    return str(record.conditions.fin or record.experiment)


def _torque(record: Record) -> np.ndarray:
    if "torque" in record.channels:
        return record["torque"]
    return record["force"] * float(record.conditions.extra["lever_arm_m"])


def bench_table(records: Iterable[Record] | str | Path, *,
                inertia: float | None = None, source: str | None = None) -> list[BenchRow]:
    """Table I from load-deflection and free-decay records, one row per fin type.

    ``records``: loaded records, or a folder / pattern for :func:`load_records`; those of a
    joint (an ``angle`` channel; a bending panel's are
    :func:`foldfin.identification.bending.bending_table`'s). Records are grouped by
    ``conditions.fin``. Per fin: all load-deflection points are pooled into one
    linear fit per side (``conditions.soft_side``, default ``"positive"``); each free-decay
    record gives a damping (``conditions.joint_side``: the side it oscillates on, default
    ``"soft"``, whose stiffness enters b_f), and several are combined by inverse-variance
    weighting. ``J_p`` is ``conditions.panel_inertia_kg_m2`` of the decay record, else
    ``inertia``, else the paper's panel (``FinPanel().inertia_about_joint``). ``source``
    names where the records came from in the error when there are none (default: the
    folder or pattern given, else the folders of the records).
    """
    if isinstance(records, (str, Path)):
        source = str(records) if source is None else source
        records = load_records(records, kinds=("load_deflection", "free_decay"))
    given = list(records)
    records = [r for r in given if r.kind in ("load_deflection", "free_decay") and "angle" in r]
    if not records:
        if source is None:
            folders = sorted({str(r.sidecar_path.parent) for r in given})
            source = ", ".join(folders) if folders else "the records given"
        raise RecordError(f"{source}: no load_deflection or free_decay records found "
                          "(bench table)")
    fins: dict[str, list[Record]] = {}
    for r in records:
        fins.setdefault(_record_fin(r), []).append(r)
    rows = []
    for fin, group in fins.items():
        rows.append(_bench_row(fin, group, inertia))
    return rows


def _bench_row(fin: str, group: Sequence[Record], inertia: float | None) -> BenchRow:
    notes: list[str] = []
    loads = [r for r in group if r.kind == "load_deflection"]
    decays = [r for r in group if r.kind == "free_decay"]
    stiff: StiffnessEstimate | None = None
    n_points = 0
    if loads:
        sides = {r.conditions.extra.get("soft_side", "positive") for r in loads}
        if len(sides) > 1:
            raise RecordError(f"{loads[0].sidecar_path}: conditions.soft_side: the "
                              f"load-deflection records of fin {shown(fin)} disagree "
                              f"({sorted(sides)})")
        theta = np.concatenate([r["angle"] for r in loads])
        tau = np.concatenate([_torque(r) for r in loads])
        n_points = theta.size
        try:
            stiff = fit_stiffness(theta, tau, soft_side=sides.pop())
        except ValueError as exc:
            raise RecordError(f"{loads[0].sidecar_path}: column 'angle': {exc}") from None
    else:
        notes.append("no load-deflection record: k_f, k_b not measured")
    estimates: list[DecayEstimate] = []
    for r in decays:
        side = r.conditions.extra.get("joint_side", "soft")
        if side not in ("soft", "stiff"):
            raise RecordError(f"{r.sidecar_path}: conditions.joint_side: must be 'soft' or "
                              f"'stiff', got {shown(side)}")
        j = float(r.conditions.extra.get("panel_inertia_kg_m2", inertia or _default_inertia()))
        k = k_se = None
        if stiff is not None:
            k, k_se = ((stiff.k_soft, stiff.k_soft_se) if side == "soft"
                       else (stiff.k_stiff, stiff.k_stiff_se))
        try:
            estimates.append(fit_free_decay(r.time, r["angle"], inertia=j, stiffness=k,
                                            stiffness_se=k_se or 0.0))
        except ValueError as exc:
            raise RecordError(f"{r.data_path}: column 'angle': {exc}") from None
    if decays and stiff is None:
        notes.append("b_f uses the stiffness implied by the decay frequency (J_p w_n^2)")
    if not decays:
        notes.append("no free-decay record: b_f not measured")
    nan = math.nan
    if estimates:
        w = np.array([1.0 / e.damping_se**2 if e.damping_se > 0 else 1.0 for e in estimates])
        b = float(np.sum(w * [e.damping for e in estimates]) / np.sum(w))
        b_se = float(1.0 / math.sqrt(np.sum(w))) if all(e.damping_se > 0 for e in estimates) \
            else nan
        if len(estimates) > 1:
            scatter = float(np.std([e.damping for e in estimates], ddof=1) /
                            math.sqrt(len(estimates)))
            b_se = max(b_se, scatter) if math.isfinite(b_se) else scatter
        first = estimates[0]
        mean = lambda name: float(np.mean([getattr(e, name) for e in estimates]))  # noqa: E731
        spread = float(np.mean([e.delta_spread for e in estimates]))
        b_paper, bias = mean("damping_paper"), mean("approximation_bias")
        zeta, delta = mean("zeta"), mean("delta")
        j, fn, kd = first.inertia, mean("natural_frequency_hz"), mean("stiffness_dynamic")
    else:
        b = b_se = b_paper = bias = zeta = delta = spread = fn = kd = nan
        j = inertia or _default_inertia()
    return BenchRow(
        fin=fin,
        k_soft=stiff.k_soft if stiff else nan, k_soft_se=stiff.k_soft_se if stiff else nan,
        k_stiff=stiff.k_stiff if stiff else nan, k_stiff_se=stiff.k_stiff_se if stiff else nan,
        damping=b, damping_se=b_se, damping_paper=b_paper, approximation_bias=bias, zeta=zeta,
        delta=delta, delta_spread=spread, inertia=j, natural_frequency_hz=fn,
        stiffness_dynamic=kd, n_load_points=n_points, n_decay_records=len(decays),
        sources=tuple(str(r.sidecar_path.name) for r in group), notes=tuple(notes))


def _value_and_se(value: float, se: float, scale: float) -> str:
    """``value ± se`` in units of ``scale``, three decimals (the value alone without an se)."""
    if not math.isfinite(value):
        return "—"
    if not math.isfinite(se):
        return f"{value / scale:.3f}"
    return f"{value / scale:.3f} ± {se / scale:.3f}"


def table_blocks(rows: Sequence[BenchRow]) -> list[Block]:
    """Table I (values ± one standard error), the damping diagnostics and the notes, as
    document blocks (:mod:`foldfin.formats.document`)."""
    doc = Document()
    doc.table(["Fin type", "k_f (10⁻³ N m/rad)", "k_b (10⁻³ N m/rad)", "b_f (10⁻⁶ N m s/rad)"],
              [[r.fin, _value_and_se(r.k_soft, r.k_soft_se, 1e-3),
                _value_and_se(r.k_stiff, r.k_stiff_se, 1e-3),
                _value_and_se(r.damping, r.damping_se, 1e-6)] for r in rows])
    diagnostics = []
    for r in rows:
        if not math.isfinite(r.delta):
            diagnostics.append([r.fin, "—", "—", "—", "—", f"{r.inertia:.3g}", "—", "—"])
            continue
        diagnostics.append([r.fin, f"{r.delta:.4f}", f"{r.delta_spread:.4f}", f"{r.zeta:.4f}",
                            f"{r.natural_frequency_hz:.3f}", f"{r.inertia:.3g}",
                            f"{r.damping_paper / 1e-6:.3f}",
                            f"{100 * r.approximation_bias:+.2f} %"])
    doc.table(["Fin type", "δ (per cycle)", "spread of δ", "ζ", "f_n (Hz)", "J_p (kg m²)",
               "b_f paper approx. (10⁻⁶)", "approx. bias"], diagnostics)
    notes = [f"{r.fin}: {note}" for r in rows for note in r.notes]
    if notes:
        doc.ul(notes)
    return doc.blocks


def table_markdown(rows: Sequence[BenchRow]) -> str:
    """Table I as Markdown (values ± one standard error), then the damping diagnostics."""
    return to_markdown(table_blocks(rows))


def table_csv(rows: Sequence[BenchRow]) -> str:
    """Table I as CSV, SI units, one row per fin type."""
    return rows_csv(rows, BenchRow)


def rows_csv(rows: Sequence[Any], row_type: type) -> str:
    """CSV of the fit rows ``rows`` (dataclasses of ``row_type`` with ``to_dict``): one column
    per field but the sources and the notes, numbers written exactly (``repr``), SI units."""
    keys = [k for k in row_type.__dataclass_fields__ if k not in ("sources", "notes")]
    lines = [",".join(keys)]
    for r in rows:
        d = r.to_dict()
        lines.append(",".join(str(d[k]) if isinstance(d[k], str) else repr(float(d[k]))
                              for k in keys))
    return "\n".join(lines) + "\n"
