"""Depth and pitch control of the six-degree-of-freedom robot (docs/control.md, "Depth and
pitch").

Successive loop closure, as Fossen's remus100 autopilots (Fossen 2021, ch. 15): an outer loop
turns the depth error into a pitch reference, saturated at ``max_pitch_deg``; an inner loop
turns the pitch error into the actuators' commands, the slider's position
(``body3d.slider_*``), the shafts' directional angle (both shafts together,
``body3d.tilt_*``), or both. Pitch is positive nose down, depth positive down, so a deeper
target asks for a positive pitch, which the slider gives moved forward.

* the reference: a depth schedule (``[[t, depth], ...]``: the outer loop
  theta_ref = kz e + kz_i integral(e) dt, e = depth_ref - depth), or waypoints with depths
  (the vertical plane of Fossen's 3-D line of sight, :func:`foldfin.control.los.vertical_los`,
  theta_ref = gamma_d + kz_i integral(-e_v) dt on the active segment);
* the inner loop: slider x_s = x_ff(theta_ref) + kp_slider (theta_ref - theta) -
  kd_slider q with the static trim x_ff = m BG tan(theta_ref) / m_s (the slider's position
  that holds the pitch theta_ref at rest, docs/model.md "The centre-variation mechanism"),
  clipped to the travel; tilt beta = kp_tilt (theta_ref - theta) - kd_tilt q, clipped to
  ``body3d.tilt_limit``;
* the integral is frozen while the pitch reference is saturated in the direction of the
  error (conditional integration).

The controller reads the :class:`~foldfin.control.plant.Observation` (depth, pitch, pitch
rate, the horizontal position for the line of sight), never the state; its state is one
frozen dataclass replaced at every call.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

from foldfin.config.params import Config
from foldfin.control.guidance import Route
from foldfin.control.los import vertical_los
from foldfin.control.plant import Observation

__all__ = ["DEPTH_ACTUATORS", "DEPTH_GAINS", "DEPTH_GAIN_UNITS", "DepthController",
           "DepthSpec", "DepthState", "schedule_depth"]

DEPTH_ACTUATORS = ("slider", "tilt", "both")
"""What the inner loop moves: the slider, the shafts' directional angle, or both."""

DEPTH_GAINS = {"kz": 3.0, "kz_i": 0.05, "kp_slider": 0.02, "kd_slider": 0.02,
               "kp_tilt": 2.0, "kd_tilt": 1.0, "lookahead": 0.5}
"""Every gain of the depth loop with its default (units in :data:`DEPTH_GAIN_UNITS`)."""

DEPTH_GAIN_UNITS = {"kz": "rad/m", "kz_i": "rad/(m s)", "kp_slider": "m/rad",
                    "kd_slider": "m s/rad", "kp_tilt": "rad/rad", "kd_tilt": "s",
                    "lookahead": "m"}
"""The unit of every depth gain: kz the pitch reference per m of depth error, kz_i per m s of
its integral, kp_* the actuator per rad of pitch error, kd_* per rad/s of pitch rate,
lookahead the vertical line of sight's look-ahead distance."""


@dataclass(frozen=True)
class DepthSpec:
    """A course's depth task (COURSE.toml ``[depth]``): the actuator, the gains, the pitch
    limit and the reference (a schedule, or the waypoints' depths)."""

    actuator: str = "slider"
    """One of :data:`DEPTH_ACTUATORS`."""
    gains: Mapping[str, float] = field(default_factory=lambda: dict(DEPTH_GAINS))
    """Every key of :data:`DEPTH_GAINS`."""
    max_pitch_deg: float = 20.0
    """The pitch reference's saturation, deg."""
    schedule: tuple[tuple[float, float], ...] = ()
    """(from time s, depth m), increasing times; empty with waypoint depths."""
    depths: tuple[float, ...] = ()
    """The depth of the start, then of every waypoint (m); empty with a schedule."""

    def __post_init__(self) -> None:
        if self.actuator not in DEPTH_ACTUATORS:
            raise ValueError(f"depth.actuator: expected one of {', '.join(DEPTH_ACTUATORS)}, "
                             f"got {self.actuator!r}")
        if not 0.0 < self.max_pitch_deg < 90.0:
            raise ValueError(f"depth.max_pitch_deg: expected a number in (0, 90) deg, got "
                             f"{self.max_pitch_deg!r}")
        if bool(self.schedule) == bool(self.depths):
            raise ValueError("depth: give a schedule or waypoint depths (one of them)")

    def reference(self, t: float) -> float:
        """The scheduled depth at ``t`` (s), m."""
        return schedule_depth(self.schedule, t)


def schedule_depth(schedule: Sequence[tuple[float, float]], t: float) -> float:
    """The depth (m) of the schedule ``schedule`` ((from time s, depth m), increasing) at
    ``t`` (s): the last entry from a time <= t (the first before it)."""
    depth = schedule[0][1]
    for start, value in schedule:
        if start > t:
            break
        depth = value
    return depth


@dataclass(frozen=True)
class DepthState:
    """What changes between two decisions of :class:`DepthController`."""

    integral: float = 0.0
    """The integral of the depth shortfall (target deeper than the robot: positive), m s."""
    segment: int = 0
    """The active segment of the waypoints (vertical line of sight)."""
    depth_ref: float = math.nan
    """The last decision's reference depth, m."""
    pitch_ref: float = 0.0
    """The last decision's pitch reference, rad."""
    commands: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """The last decision's (tilt_left rad, tilt_right rad, slider m)."""


class DepthController:
    """The depth and pitch loop of a :class:`DepthSpec` on the robot of ``config``, decided
    every ``control_period`` s; ``points`` (the start and the waypoints, m) and
    ``acceptance`` (m) give the line of sight's segments and switching."""

    def __init__(self, spec: DepthSpec, config: Config, control_period: float, *,
                 points: Sequence[tuple[float, float]] = (), acceptance: float = 0.0):
        unknown = sorted(set(spec.gains) - set(DEPTH_GAINS))
        if unknown:
            raise ValueError(f"depth.gains.{unknown[0]}: unknown gain; known: "
                             f"{', '.join(DEPTH_GAINS)}")
        for name, value in spec.gains.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not value >= 0 or not math.isfinite(value):
                raise ValueError(f"depth.gains.{name}: expected a finite number >= 0 "
                                 f"({DEPTH_GAIN_UNITS[name]}), got {value!r}")
        self.gains = {**DEPTH_GAINS, **spec.gains}
        if self.gains["lookahead"] <= 0:
            raise ValueError(f"depth.gains.lookahead: expected a distance > 0 m, got "
                             f"{self.gains['lookahead']!r}")
        b3 = config.body3d
        if spec.actuator in ("slider", "both") and b3.slider_mass <= 0:
            raise ValueError(f"depth.actuator: {spec.actuator!r} moves the slider, but "
                             f"body3d.slider_mass = {b3.slider_mass:g} kg: give the slider a "
                             f"mass")
        if spec.depths and len(spec.depths) != len(points):
            raise ValueError(f"depth: {len(spec.depths)} depths for {len(points)} points "
                             f"(the start and the waypoints)")
        self.spec = spec
        self.control_period = control_period
        self.max_pitch = math.radians(spec.max_pitch_deg)
        self.travel = b3.slider_travel
        self.tilt_limit = b3.tilt_limit
        # m BG / m_s: the slider's static trim per unit of tan(pitch), m
        self.trim = config.body.mass * b3.metacentric_height / b3.slider_mass \
            if b3.slider_mass > 0 else 0.0
        self.route = Route(tuple(points), acceptance) if spec.depths else None
        self.state = DepthState()

    def reset(self) -> None:
        """Back to the initial state."""
        self.state = DepthState()

    def pitch_reference(self, t: float, obs: Observation) -> tuple[float, float, float, int]:
        """(pitch_ref unsaturated rad, depth_ref m, shortfall m, segment) at ``obs``: the
        outer loop's proportional part (the schedule) or the line of sight (waypoints)."""
        g = self.gains
        if self.route is None:
            ref = self.spec.reference(t)
            shortfall = ref - obs.depth
            return g["kz"] * shortfall, ref, shortfall, 0
        k = self.route.switch(self.state.segment, obs.x, obs.y)
        k = min(k, self.route.segments - 1)
        _, along, _ = self.route.frame(k, obs.x, obs.y)
        (x0, y0), (x1, y1) = self.route.points[k], self.route.points[k + 1]
        length = math.hypot(x1 - x0, y1 - y0)
        d0, d1 = self.spec.depths[k], self.spec.depths[k + 1]
        gamma_d, e_v = vertical_los(along, obs.depth, d0, d1, length, g["lookahead"])
        ref = d0 + (d1 - d0) * min(max(along / length, 0.0), 1.0)
        return gamma_d, ref, -e_v, k

    def __call__(self, t: float, obs: Observation) -> tuple[float, float, float]:
        """(tilt_left rad, tilt_right rad, slider m) at the control instant ``t`` (s) for
        ``obs``; replaces :attr:`state`."""
        g, s = self.gains, self.state
        base, depth_ref, shortfall, segment = self.pitch_reference(t, obs)
        unsat = base + g["kz_i"] * s.integral
        pitch_ref = min(max(unsat, -self.max_pitch), self.max_pitch)
        saturated = unsat != pitch_ref and (unsat > 0) == (shortfall > 0)
        integral = s.integral if saturated else s.integral + self.control_period * shortfall
        error = pitch_ref - obs.pitch
        slider = tilt = 0.0
        if self.spec.actuator in ("slider", "both"):
            slider = self.trim * math.tan(pitch_ref) + g["kp_slider"] * error \
                - g["kd_slider"] * obs.omega_y
            slider = min(max(slider, -self.travel), self.travel)
        if self.spec.actuator in ("tilt", "both"):
            tilt = g["kp_tilt"] * error - g["kd_tilt"] * obs.omega_y
            tilt = min(max(tilt, -self.tilt_limit), self.tilt_limit)
        commands = (tilt, tilt, slider)
        self.state = replace(s, integral=integral, segment=segment, depth_ref=depth_ref,
                             pitch_ref=pitch_ref, commands=commands)
        return commands

    def telemetry(self) -> dict[str, float]:
        """What the loop logs of the last decision: the reference depth (m), the pitch
        reference (rad), the commands (rad, m) and the integral (m s)."""
        s = self.state
        return {"depth_ref_m": s.depth_ref, "pitch_ref_rad": s.pitch_ref,
                "tilt_command_rad": s.commands[0], "slider_command_m": s.commands[2],
                "depth_integral_m_s": s.integral}
