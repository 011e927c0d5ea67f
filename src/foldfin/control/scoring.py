"""What a closed-loop run is scored by: heading-step response and energy (the cross-track
error is :func:`foldfin.control.guidance.path_distance`).

Pure functions of sampled series (SI units); :func:`foldfin.control.run.score_course` applies
them to a course's record and gathers them in a :class:`CourseMetrics`.

* :func:`step_response` -- of one heading step: rise time (10 % to 90 % of the step),
  settling time (the step's start to the last time the error leaves the +-5 degree band),
  overshoot (the largest excursion past the target, % of the step), all in the direction of
  the turn taken (:func:`turn_taken`);
* :func:`energy` -- the motors' input energy, the integral of ``power_in`` (A10), J;
* :func:`depth_settling` -- of one depth step: from the step to the last entry into the
  +-2 cm band; :func:`polyline_depth` -- the depth of a path with depths below each point;
  :func:`depth_scores` -- the depth metrics of a run.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.control.depth import schedule_depth
from foldfin.control.guidance import wrap_angle

__all__ = ["DEPTH_BAND", "SETTLING_BAND", "CourseMetrics", "depth_scores", "depth_settling",
           "polyline_depth", "HeadingStep", "StepResponse", "energy",
           "step_response", "turn_taken"]

SETTLING_BAND = math.radians(5.0)
"""Half-width of the settling band of a heading step, rad (+-5 degrees)."""

DEPTH_BAND = 0.02
"""Half-width of the settling band of a depth step, m (+-2 cm)."""


@dataclass(frozen=True)
class StepResponse:
    """The response to one heading step (times in s from the step; NaN: never)."""

    start: float
    """Time of the step, s."""
    size_deg: float
    """The error at the step, deg (positive: a left turn)."""
    rise_time: float
    """From 10 % to 90 % of the step, s."""
    settling_time: float
    """From the step to the last entry into the +-5 degree band, s; NaN if the error is
    outside the band at the window's end."""
    overshoot_pct: float
    """Largest excursion past the target, % of the step (0: none)."""

    def to_dict(self) -> dict[str, float]:
        return {"start_s": self.start, "size_deg": self.size_deg,
                "rise_time_s": self.rise_time, "settling_time_s": self.settling_time,
                "overshoot_pct": self.overshoot_pct}


@dataclass(frozen=True)
class HeadingStep:
    """One step of a heading schedule: its response and its nominal size."""

    response: StepResponse
    """The measured response."""
    nominal_deg: float
    """The scheduled change of heading, wrapped into [-180, 180), deg (positive: left)."""

    def to_dict(self) -> dict[str, float]:
        return {**self.response.to_dict(), "nominal_deg": self.nominal_deg}


def _unit(unit: str | None, **options: Any) -> Any:
    return dataclasses.field(metadata={"unit": unit}, **options)


@dataclass(frozen=True)
class CourseMetrics:
    """The metrics of a course run (docs/control.md, "Metrics"); the unit of every field in
    :meth:`units` (None: text, or units of their own). Fields that do not apply to the
    course's kind (a path, a heading schedule) are None. NaN: never (not finished, no
    sample)."""

    outcome: str = _unit(None)
    """How the run ended (:data:`foldfin.control.run.OUTCOMES`)."""
    message: str = _unit(None)
    """The integration's message."""
    controller: str = _unit(None)
    """The controller's name."""
    gains: Mapping[str, float] = _unit(None)
    """The gains it ran with (units in :data:`foldfin.control.controllers.GAIN_UNITS`)."""
    control_period_s: float = _unit("s")
    """Time between two decisions, s."""
    apply: str = _unit(None)
    """When its amplitude changes took effect (``immediate``, ``stroke``)."""
    duration_s: float = _unit("s")
    """The record's last time, s."""
    energy_j: float = _unit("J")
    """The motors' input energy, the integral of ``power_in`` (A10), J."""
    distance_m: float = _unit("m")
    """The length of the body origin's path, m."""
    waypoints: int | None = _unit("1", default=None)
    """A path: the number of waypoints after the start."""
    waypoints_reached: int | None = _unit("1", default=None)
    """A path: the waypoints reached at the last sample."""
    time_to_finish_s: float | None = _unit("s", default=None)
    """A path: the time the last waypoint was reached, s (NaN: not finished)."""
    cross_track_rms_m: float | None = _unit("m", default=None)
    """A path: the RMS over the record of the distance from the path followed (the planned
    path, or the polyline), m."""
    cross_track_max_m: float | None = _unit("m", default=None)
    """A path: the largest distance of the record from the path followed, m."""
    cross_track_polyline_rms_m: float | None = _unit("m", default=None)
    """A planned path: the RMS over the record of the distance from the polyline of the
    path's start and the waypoints, m (None without a planned path: the path followed is
    the polyline)."""
    steps: tuple[HeadingStep, ...] | None = _unit(None, default=None)
    """A heading schedule: every step after the first heading (units in their names)."""
    settling_time_90deg_s: float | None = _unit("s", default=None)
    """A heading schedule: the longest settling time of its 90 degree steps, s (NaN: no 90
    degree step)."""
    settling_s: float | None = _unit("s", default=None)
    """A heading schedule: the longest settling time of its steps, s (NaN: a step that never
    settles, or no step)."""
    overshoot: float | None = _unit("1", default=None)
    """A heading schedule: the largest overshoot of its steps, as a fraction of the step
    (0.05: 5 %; NaN: no step)."""
    depth_settling_s: float | None = _unit("s", default=None)
    """A depth task: the longest time from a depth step (a schedule's entry) to the last
    entry into +-2 cm of its depth, within the step's window; on a path with depths, the
    first time within +-2 cm of the path's depth; s (NaN: never)."""
    depth_rms_m: float | None = _unit("m", default=None)
    """A depth task: the RMS depth error from the first settling to the end, m (NaN: never
    settled)."""
    depth_max_error_m: float | None = _unit("m", default=None)
    """A depth task: the largest depth error from the first settling to the end, m."""
    pitch_max_deg: float | None = _unit("deg", default=None)
    """A depth task: the largest magnitude of the pitch over the run, deg."""

    @classmethod
    def units(cls) -> dict[str, str]:
        """Field -> unit, for every field that has one."""
        return {f.name: f.metadata["unit"] for f in dataclasses.fields(cls)
                if f.metadata["unit"] is not None}

    def to_dict(self) -> dict[str, Any]:
        """Field -> value of every field that applies, in the fields' order (what
        ``metrics.json`` holds, through :func:`foldfin.formats.jsonable.jsonable`)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            if f.name == "gains":
                value = dict(value)
            elif f.name == "steps":
                value = [step.to_dict() for step in value]
            out[f.name] = value
        return out


def turn_taken(psi: np.ndarray, target: float) -> float:
    """The turn (rad) from ``psi[0]`` to ``target`` the way the heading ``psi`` (rad, not
    wrapped) went: of the ways round, wrap(target - psi[0]) and that one minus or plus a full
    turn, the one nearest the heading's change at the window's end (ties: the wrapped one,
    the shortest way)."""
    shortest = float(wrap_angle(target - psi[0]))
    change = float(psi[-1] - psi[0])
    ways = (shortest, shortest - 2.0 * math.pi, shortest + 2.0 * math.pi)
    return min(ways, key=lambda way: abs(change - way))


def step_response(t: np.ndarray, psi: np.ndarray, target: float, start: float,
                  end: float, band: float = SETTLING_BAND) -> StepResponse:
    """The response of the heading ``psi`` (rad, at times ``t`` s) to a step to ``target``
    (rad) at ``start``, measured in the window [start, end] (s) and in the direction of the
    turn taken (:func:`turn_taken`: a half turn swum either way is measured the way it was
    swum, without a false overshoot); settling is into +-``band`` (rad)."""
    keep = (t >= start) & (t <= end)
    tt, error = t[keep], wrap_angle(target - psi[keep])
    if tt.size < 2:
        return StepResponse(start, math.nan, math.nan, math.nan, math.nan)
    # the error along the turn taken: where the wrap would jump to the other way round (a
    # half turn, or a twitch the wrong way at its start), the error unwound from the start
    unwound = turn_taken(psi[keep], target) - (psi[keep] - psi[keep][0])
    error = np.where(np.abs(unwound - error) > math.pi, unwound, error)
    size = error[0]
    if abs(size) < 1e-12:
        return StepResponse(start, 0.0, 0.0, 0.0, 0.0)
    progress = 1.0 - error / size  # 0 at the step, 1 on target, > 1 past it
    rise = math.nan
    i10 = np.flatnonzero(progress >= 0.1)
    i90 = np.flatnonzero(progress >= 0.9)
    if i10.size and i90.size:
        rise = float(tt[i90[0]] - tt[i10[0]])
    outside = np.flatnonzero(np.abs(error) > band)
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] == tt.size - 1:
        settling = math.nan
    else:
        settling = float(tt[outside[-1] + 1] - start)
    overshoot = max(0.0, float(np.max(progress) - 1.0)) * 100.0
    return StepResponse(start, math.degrees(size), rise, settling, overshoot)


def energy(t: np.ndarray, power: np.ndarray) -> float:
    """The trapezoidal integral of ``power`` (W) over ``t`` (s), J."""
    if t.size < 2:
        return 0.0
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))


def depth_settling(t: np.ndarray, depth: np.ndarray, target: float, start: float,
                   end: float, band: float = DEPTH_BAND) -> float:
    """From ``start`` (s) to the last entry of ``depth`` (m, at times ``t`` s) into
    +-``band`` (m) of ``target`` (m) within [start, end], s; 0 if never outside, NaN if
    outside at the window's end."""
    keep = (t >= start) & (t <= end)
    tt, error = t[keep], depth[keep] - target
    outside = np.flatnonzero(np.abs(error) > band)
    if tt.size == 0 or (outside.size and outside[-1] == tt.size - 1):
        return math.nan
    return 0.0 if outside.size == 0 else float(tt[outside[-1] + 1] - start)


def polyline_depth(x: np.ndarray, y: np.ndarray, points: np.ndarray, depths: np.ndarray
                   ) -> np.ndarray:
    """The depth (m) of the path through ``points`` ((n, 2), m) with ``depths`` ((n,), m)
    below them, at the horizontally nearest point of the path to each (x, y) (m): the depth
    interpolated along that segment."""
    px, py = np.asarray(x)[:, None], np.asarray(y)[:, None]
    a, b = points[:-1], points[1:]
    d = b - a
    length2 = np.maximum((d ** 2).sum(axis=1), 1e-300)
    s = np.clip(((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / length2, 0.0, 1.0)
    dist = (px - a[:, 0] - s * d[:, 0]) ** 2 + (py - a[:, 1] - s * d[:, 1]) ** 2
    k = np.argmin(dist, axis=1)
    rows = np.arange(k.size)
    return depths[k] + s[rows, k] * (depths[k + 1] - depths[k])


def depth_scores(t: np.ndarray, depth: np.ndarray, pitch: np.ndarray,
                 schedule: tuple[tuple[float, float], ...] = (),
                 reference: np.ndarray | None = None) -> dict[str, float]:
    """``depth_settling_s``, ``depth_rms_m``, ``depth_max_error_m`` and ``pitch_max_deg`` of a
    run's ``depth`` and ``pitch`` (m, rad at times ``t`` s) against a depth ``schedule``
    ((from time s, depth m); the start depth before its first time is not a step) or the
    path's depth ``reference`` at every sample (m)."""
    if reference is None:
        reference = np.array([schedule_depth(schedule, ti) for ti in t])
        before = [float(depth[0])] + [target for _, target in schedule[:-1]]
        steps = [(start, target, schedule[i + 1][0] if i + 1 < len(schedule)
                  else float(t[-1])) for i, (start, target) in enumerate(schedule)
                 if abs(target - before[i]) > DEPTH_BAND]
        times = [depth_settling(t, depth, target, start, end) for start, target, end in steps]
        settling = math.nan if any(math.isnan(v) for v in times) else max(times, default=0.0)
        first = steps[0][0] + times[0] if steps else float(t[0])
    else:
        inside = np.flatnonzero(np.abs(depth - reference) <= DEPTH_BAND)
        settling = float(t[inside[0]] - t[0]) if inside.size else math.nan
        first = t[0] + settling
    after = t >= first if not math.isnan(first) else np.zeros(t.size, dtype=bool)
    error = (depth - reference)[after]
    return {"depth_settling_s": settling,
            "depth_rms_m": float(np.sqrt(np.mean(error ** 2))) if error.size else math.nan,
            "depth_max_error_m": float(np.max(np.abs(error))) if error.size else math.nan,
            "pitch_max_deg": math.degrees(float(np.max(np.abs(pitch)))) if t.size else math.nan}

