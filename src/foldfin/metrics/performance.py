"""Measuring a run the way the paper does (Sections 4.3, 5.1-5.4, Appendix A9-A11, Eq. 18).

The paper reports steady-state averages over whole stroke cycles,
``V̄ = (1/T_w) ∫_{t0}^{t0+T_w} V dt`` with ``t0`` the beginning of the steady state (Sec. 4.3),
and builds on them the cost of transport ``COT = P̄_i / (m_R V̄)``, the propulsive efficiency
``η = P̄_o / P̄_i``, the mechanical efficiency ``η_m = P̄_o / P̄_mi`` and the Strouhal number
``St = f A / v`` (Sec. 5.4, A9-A11). The model's agreement with a measured record is its nRMSE
(Eq. 18).

:func:`analyse` applies the signal tools of :mod:`foldfin.metrics.signals` to a
:class:`foldfin.result.Result` and returns a :class:`Metrics`.

Conventions
-----------
* Cycles are ``[t_start + k T, t_start + (k + 1) T)`` for ``k = 0, 1, ...``; only cycles lying
  wholly inside the sampled interval count (a tolerance of
  :data:`foldfin.model.scenario.STROKE_TOLERANCE` periods absorbs round-off at the ends). In
  :func:`analyse` cycles are aligned to ``t = 0``, the start of a recovery stroke (Eq. 16).
* Every integral is the trapezoidal rule on the samples, with the integrand linearly
  interpolated at the cycle edges, i.e. the exact integral of the piecewise-linear interpolant.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.formats.jsonable import jsonable
from foldfin.metrics.depth import DEPTH_CHANNELS, DepthMetrics, depth_metrics, empty_depth_metrics
from foldfin.metrics.signals import (
    NotSteadyError,
    clip_window,
    cycle_means,
    cycle_peak_to_peak,
    fit_circle,
    steady_window,
    strouhal,
    strouhal_excursion,
)
from foldfin.model.scenario import STROKE_TOLERANCE

__all__ = ["METRIC_STATUSES", "METRIC_UNITS", "Metrics", "SpatialMetrics", "analyse",
           "driven_fin", "planar_metrics"]

METRIC_STATUSES = ("ok", "failed", "not-steady")
"""Values of :attr:`Metrics.status`: ``ok``; ``failed`` (the run itself failed);
``not-steady`` (too few whole cycles, or the cycle means never settled)."""


# --------------------------------------------------------------------------- metrics
METRIC_UNITS: dict[str, str] = {
    "mean_speed_m_s": "m/s",
    "mean_speed_bl_s": "BL/s",
    "turning_radius_m": "m",
    "turning_radius_bl": "BL",
    "turning_speed_m_s": "m/s",
    "yaw_rate_rad_s": "rad/s",
    "input_power_w": "W",
    "output_power_w": "W",
    "mechanical_power_w": "W",
    "cost_of_transport_j_kg_m": "J/(kg m)",
    "cost_of_transport_j_kg_bl": "J/(kg BL)",
    "efficiency": "1",
    "mechanical_efficiency": "1",
    "strouhal": "1",
    "excursion_m": "m",
    "hinge_sweep_deg": "deg",
    "mean_hinge_deg": "deg",
    "max_fold_deg": "deg",
    "peak_torque_n_m": "N m",
    "min_clearance_deg": "deg",
    "min_clearance_m": "m",
    "steady_from_s": "s",
    "n_cycles": "1",
}
"""Unit of every numeric field of :class:`Metrics` ("1" = dimensionless)."""


@dataclass(frozen=True)
class Metrics:
    """Steady-state performance of one run (Sections 5.1-5.4); units in :data:`METRIC_UNITS`.

    All averages are over the same whole steady cycles (``n_cycles`` of them, from
    ``steady_from_s``). Turning fields are ``None`` in straight swimming; values that could not
    be measured are NaN (``None`` in :meth:`to_dict`).
    """

    mean_speed_m_s: float
    """V̄: mean of V = sqrt(v_x² + v_y²) over the steady cycles, m/s."""
    mean_speed_bl_s: float
    """V̄ / BL, body lengths per second."""
    turning_radius_m: float | None
    """Radius of the circle fitted to (X, Y) over the steady cycles, m (None when straight)."""
    turning_radius_bl: float | None
    """Turning radius / BL (None when straight)."""
    turning_speed_m_s: float | None
    """Mean speed V̄ in a turning mode, m/s (None when straight)."""
    yaw_rate_rad_s: float
    """Mean yaw rate omega_z, rad/s."""
    input_power_w: float
    """P̄_i: mean of tau_R theta_R_dot + tau_L theta_L_dot (A10), W."""
    output_power_w: float
    """P̄_o: mean of F_Tx v_x (A9), W."""
    mechanical_power_w: float
    """P̄_mi: mean power delivered to the fluid by the fins (A11), W."""
    cost_of_transport_j_kg_m: float
    """COT = P̄_i / (m_R V̄), J/(kg m) (Sec. 5.4)."""
    cost_of_transport_j_kg_bl: float
    """COT × BL, J/(kg BL)."""
    efficiency: float
    """η = P̄_o / P̄_i (Sec. 5.4)."""
    mechanical_efficiency: float
    """η_m = P̄_o / P̄_mi (Sec. 5.4)."""
    strouhal: float
    """St = f A / V̄ (Sec. 5.4)."""
    excursion_m: float
    """A: tip excursion from the driven fin's hinge sweep (Sec. 5.4), m."""
    hinge_sweep_deg: float
    """Driven fin's peak-to-peak hinge sweep, mean over the steady cycles, deg."""
    mean_hinge_deg: float
    """Driven fin's mean hinge angle over the steady cycles, deg."""
    max_fold_deg: float
    """Largest |gamma| of the driven fin's two panels over the steady cycles, deg."""
    peak_torque_n_m: float
    """Largest |tau_K| of either motor over the steady cycles (Eq. 17, modulation included), N m:
    what the motor and its gearing must deliver."""
    min_clearance_deg: float
    """Smallest angle between either fin's hinge bar and the body side over the steady
    cycles, deg: ``min(s theta_K, pi - s theta_K)`` with ``s = +1`` for the right fin and ``-1``
    for the left; negative when a fin swings into the hull (docs/model.md, "Hinge clearance")."""
    min_clearance_m: float
    """Smallest distance of either fin's tip from the plane of the body side over the steady
    cycles, ``(L_0 + L) sin(s theta_K)``, m; negative inside the hull."""
    steady_from_s: float
    """Start of the steady state (start of the first averaged cycle), s."""
    n_cycles: int
    """Number of whole steady cycles averaged over."""
    status: str
    """One of :data:`METRIC_STATUSES`."""
    message: str
    """Explanation of the status (and of any metric that could not be measured)."""

    def to_dict(self) -> dict[str, Any]:
        """Field -> value with plain Python types; NaN and infinities become ``None``."""
        return {f.name: jsonable(getattr(self, f.name)) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class SpatialMetrics(Metrics):
    """The :class:`Metrics` of a six-degree-of-freedom run, with its :class:`DepthMetrics`
    over the same steady cycles (NaN when the run failed or never settled)."""

    depth: DepthMetrics
    """Depth change, dive rate, heave, pitch and roll of the steady cycles."""

    def to_dict(self) -> dict[str, Any]:
        """The planar fields as :meth:`Metrics.to_dict`, then the depth fields."""
        planar = {f.name: jsonable(getattr(self, f.name)) for f in dataclasses.fields(Metrics)}
        return {**planar, **self.depth.to_dict()}


_FLOAT_FIELDS = tuple(name for name in METRIC_UNITS if name != "n_cycles")
_TURNING_FIELDS = ("turning_radius_m", "turning_radius_bl", "turning_speed_m_s")


def _empty_metrics(status: str, message: str, *, straight: bool) -> Metrics:
    values: dict[str, Any] = {name: math.nan for name in _FLOAT_FIELDS}
    if straight:
        values.update({name: None for name in _TURNING_FIELDS})
    return Metrics(**values, n_cycles=0, status=status, message=message)


def _ratio(num: float, den: float) -> float:
    if not (math.isfinite(num) and math.isfinite(den)) or den == 0.0:
        return math.nan
    return num / den


def driven_fin(mode: str) -> str:
    """"R" in straight swimming and turn-left (the right fin drives), "L" in turn-right."""
    return "L" if mode == "turn-right" else "R"


class _SteadyWindow:
    """The steady cycles of a run from ``t0`` on: which whole cycles count, the sample window
    they span, the cycle means of the ``speed`` (m/s), and the run's channels read through it
    (missing ones are noted, not fatal)."""

    def __init__(self, result: Any, period: float, t0: float, speed: np.ndarray) -> None:
        self.result, self.t, self.period = result, result.time, period
        starts, self.speed_means = cycle_means(self.t, speed, period)
        self.steady = starts >= t0 - STROKE_TOLERANCE * period
        self.n_cycles = int(np.count_nonzero(self.steady))
        t1 = float(starts[self.steady][-1] + period)
        lo, hi = clip_window(self.t, t0, t1)
        self.in_window = (self.t >= lo) & (self.t <= hi)
        self.missing: list[str] = []

    def channel(self, name: str) -> np.ndarray | None:
        """The channel ``name``, or None (and noted as missing)."""
        if name in self.result:
            return self.result[name]
        self.missing.append(name)
        return None

    def mean(self, name: str) -> float:
        """Mean over the steady cycles of the cycle means of channel ``name`` (NaN if absent)."""
        values = self.channel(name)
        if values is None:
            return math.nan
        return float(np.mean(cycle_means(self.t, values, self.period)[1][self.steady]))


def _turning_radius(win: _SteadyWindow, notes: list[str]) -> float:
    """Radius of the circle fitted to (X, Y) over the steady window, m (NaN, with a note,
    when it cannot be fitted)."""
    x, y = win.channel("X"), win.channel("Y")
    radius = math.nan
    if x is not None and y is not None:
        try:
            radius = fit_circle(x[win.in_window], y[win.in_window])[2]
        except ValueError as exc:
            notes.append(f"turning radius: {exc}")
    return radius


def _hinge_and_folds(win: _SteadyWindow, fin: str) -> tuple[float, float, float]:
    """Of the driven fin ``fin`` over the steady cycles: the mean peak-to-peak hinge sweep, the
    mean hinge angle and the largest panel fold |gamma|, rad (NaN where channels are missing)."""
    theta = win.channel(f"theta_{fin}")
    sweep = mean_hinge = math.nan
    if theta is not None:
        sweep = float(np.mean(cycle_peak_to_peak(win.t, theta, win.period)[1][win.steady]))
        mean_hinge = float(np.mean(cycle_means(win.t, theta, win.period)[1][win.steady]))
    folds = [win.channel(f"gamma_{fin}{k}") for k in (1, 2)]
    max_fold = math.nan
    if all(g is not None for g in folds):
        max_fold = float(max(np.max(np.abs(g[win.in_window])) for g in folds))
    return sweep, mean_hinge, max_fold


def _torque_and_clearance(win: _SteadyWindow, config: Any) -> tuple[float, float, float]:
    """Over the steady window, of both fins: the largest motor torque |tau_K| (N m), and the
    smallest clearance from the body side as an angle (rad) and as the tip's distance (m);
    NaN where channels are missing."""
    torques = [win.channel(f"tau_{fin}") for fin in ("L", "R")]
    peak = math.nan
    if all(tau is not None for tau in torques):
        peak = float(max(np.max(np.abs(tau[win.in_window])) for tau in torques))
    angle = distance = math.nan
    thetas = [win.channel(f"theta_{fin}") for fin in ("L", "R")]
    if all(theta is not None for theta in thetas):
        # s theta_K: the angle of fin K from the body side towards the stern, 0..pi outside.
        outward = np.concatenate([-thetas[0][win.in_window], thetas[1][win.in_window]])
        angle = float(np.min(np.minimum(outward, math.pi - outward)))
        distance = float(np.min(config.hinge_length * np.sin(outward)))
    return peak, angle, distance


def analyse(result: Any, *, steady_tol: float = 0.02, min_cycles: int = 2) -> Metrics:
    """Steady-state metrics of a :class:`foldfin.result.Result` (:func:`planar_metrics`); a
    result with the channels of :data:`foldfin.metrics.depth.DEPTH_CHANNELS` (a
    six-degree-of-freedom run) gets a :class:`SpatialMetrics`, whose depth metrics
    (:func:`foldfin.metrics.depth.depth_metrics`) span the same steady cycles."""
    metrics = planar_metrics(result, steady_tol=steady_tol, min_cycles=min_cycles)
    if not all(name in result for name in DEPTH_CHANNELS):
        return metrics
    depth = empty_depth_metrics()
    if metrics.status == "ok":
        depth = depth_metrics(result.time, result["Z"], result["pitch"], result["roll"],
                              result.config.drive.period, metrics.steady_from_s)
    planar = {f.name: getattr(metrics, f.name) for f in dataclasses.fields(Metrics)}
    return SpatialMetrics(**planar, depth=depth)


def planar_metrics(result: Any, *, steady_tol: float = 0.02, min_cycles: int = 2) -> Metrics:
    """The planar steady-state metrics of a :class:`foldfin.result.Result`, as the paper
    measures them.

    1. Speed ``V = sqrt(v_x² + v_y²)``; its whole-cycle means (period
       ``config.drive.period``, cycles aligned to t = 0) give the steady start
       (:func:`steady_window` with ``steady_tol``, ``min_cycles``: a state that repeats
       every two cycles counts, averaged over whole pairs).
    2. Over the same steady cycles: mean speed, mean input (A10), output (A9) and mechanical
       (A11) power, mean yaw rate; ``COT = P̄_i / (m_R V̄)`` with ``m_R = config.dry_mass`` (and
       × BL), ``η = P̄_o / P̄_i``, ``η_m = P̄_o / P̄_mi`` (NaN when a denominator is 0).
    3. Turning modes: circle fit (:func:`fit_circle`) of (X, Y) over the steady window gives the
       radius; the turning speed is V̄.
    4. The driven fin (right in straight and turn-left, left in turn-right): hinge sweep = mean
       over the steady cycles of each cycle's peak-to-peak theta, mean hinge angle, largest
       |gamma| of its panels; the Strouhal number from that sweep (``strouhal_excursion`` with
       the panel span and root chord, ``f = config.drive.frequency``).
    5. Of both fins over the steady window: the peak motor torque, and the smallest clearance
       of the hinge bar from the body side (angle, and distance of the tip).

    A failed run or one that never settles gives a :class:`Metrics` of NaN/None with the status
    and message saying why; this function does not raise for those. Channels other than
    ``v_x`` and ``v_y`` may be missing; the metrics that need them are then NaN and the message
    lists them.
    """
    config = result.config
    mode = config.drive.mode
    straight = mode == "straight"
    if not result.ok:
        return _empty_metrics("failed", f"the run failed: {result.message or 'no message'}",
                              straight=straight)
    period = config.drive.period
    speed = np.hypot(result["v_x"], result["v_y"])
    try:
        t0, multiple = steady_window(result.time, speed, period, rel_tol=steady_tol,
                                     min_cycles=min_cycles)
    except NotSteadyError as exc:
        return _empty_metrics("not-steady", f"speed: {exc}", straight=straight)
    win = _SteadyWindow(result, period, t0, speed)
    mean_speed = float(np.mean(win.speed_means[win.steady]))
    body_length = config.body.length
    p_in = win.mean("power_in")
    p_out = win.mean("power_out")
    p_mech = win.mean("power_mech")
    yaw_rate = win.mean("omega_z")
    cot = _ratio(p_in, config.dry_mass * mean_speed)

    notes: list[str] = []
    radius: float | None = None
    radius_bl: float | None = None
    turning_speed: float | None = None
    if not straight:
        turning_speed = mean_speed
        radius = _turning_radius(win, notes)
        radius_bl = radius / body_length

    fin = driven_fin(mode)
    sweep, mean_hinge, max_fold = _hinge_and_folds(win, fin)
    peak_torque, clearance, clearance_m = _torque_and_clearance(win, config)
    excursion = strouhal_excursion(sweep, config.panel.span, config.panel.root_chord)
    st = strouhal(config.drive.frequency, excursion, mean_speed)

    if multiple == 2:
        notes.append("a two-cycle limit cycle (period doubling): averaged over whole pairs "
                     "of cycles")
    if win.missing:
        notes.append(f"missing channels (their metrics are NaN): {', '.join(win.missing)}")
    message = (f"steady from t = {t0:.6g} s over {win.n_cycles} cycle(s) of {period:.6g} s"
               f" (driven fin: {'right' if fin == 'R' else 'left'})")
    if notes:
        message += "; " + "; ".join(notes)
    return Metrics(
        mean_speed_m_s=mean_speed,
        mean_speed_bl_s=mean_speed / body_length,
        turning_radius_m=radius,
        turning_radius_bl=radius_bl,
        turning_speed_m_s=turning_speed,
        yaw_rate_rad_s=yaw_rate,
        input_power_w=p_in,
        output_power_w=p_out,
        mechanical_power_w=p_mech,
        cost_of_transport_j_kg_m=cot,
        cost_of_transport_j_kg_bl=cot * body_length,
        efficiency=_ratio(p_out, p_in),
        mechanical_efficiency=_ratio(p_out, p_mech),
        strouhal=st,
        excursion_m=excursion,
        hinge_sweep_deg=math.degrees(sweep),
        mean_hinge_deg=math.degrees(mean_hinge),
        max_fold_deg=math.degrees(max_fold),
        peak_torque_n_m=peak_torque,
        min_clearance_deg=math.degrees(clearance),
        min_clearance_m=clearance_m,
        steady_from_s=t0,
        n_cycles=win.n_cycles,
        status="ok",
        message=message,
    )
