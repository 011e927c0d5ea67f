"""Controllers: small objects that turn an observation into an actuation at control instants.

Every controller is a :class:`Controller`: a ``name`` (its key in :data:`CONTROLLERS`), the
``gains`` it runs with, a declared ``control_period`` (s) and ``apply`` (when its amplitude
changes take effect: ``"immediate"`` or ``"stroke"``, :data:`foldfin.model.command.APPLY`),
``reset(seed)``, ``__call__(t, observation) -> Actuation``, ``telemetry()`` (what the run loop
logs of its last decision) and ``done(observation)`` (whether its task is complete). Its state
is one frozen dataclass, ``controller.state``, replaced (never mutated) at each call and
restored by ``reset``: nothing else changes between calls, so two controllers with the same
gains, reset with the same seed and fed the same observations give the same actions
(``tests/control/test_controllers.py``).

* :class:`OpenLoop` -- the configuration's drive, never changed (its control period is a
  whole number of stroke periods, so that a closed loop of it is bitwise
  :func:`foldfin.simulate`).
* :class:`HeadingPID` -- heading PI(D) on the differential amplitude (docs/control.md,
  "Heading loop"): a left heading error (the target counter-clockwise of the heading) weakens
  the left fin and turns the robot left; its options, the stroke-mean yaw rate and the
  half-turn rule and the rate law, are docs/control.md's "The heading loop across the
  range".
* :class:`ALOS` -- adaptive line-of-sight path following through waypoints (Fossen 2021,
  ch. 12; Fossen, Pettersen & Galeazzi 2015) on top of the heading loop, with circle-of-
  acceptance waypoint switching.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from foldfin.config.params import Config
from foldfin.control.guidance import path_distance, wrap_angle
from foldfin.control.los import alos, ilos
from foldfin.control.planning import Guidance, turn_curve
from foldfin.control.plant import Observation
from foldfin.control.rate_law import (
    PROFILE,
    RateProfile,
    curve_command,
    desired_rate,
    rate_curve,
)
from foldfin.model.command import APPLY, MAX_AMPLITUDE, Actuation
from foldfin.model.scenario import STROKE_TOLERANCE

__all__ = ["ALOS", "CONTROLLERS", "FILTERS", "GAIN_HIGH", "GAIN_UNITS", "HALF_TURNS",
           "HALF_TURN_MARGIN", "HALF_TURN_TIE", "HEADING_LAWS", "HEADING_OPTIONS", "TELEMETRY",
           "ALOSState",
           "Controller", "HeadingPID", "OpenLoop", "PIDState", "PathFollower",
           "differential_amplitudes", "keep_turning", "make_controller", "stroke_mean_rate"]


def differential_amplitudes(u: float, throttle: float = 1.0) -> tuple[float, float]:
    """(a_L, a_R) of a turn command ``u`` in [-1, 1] at ``throttle`` (the amplitude of the
    stronger fin): u > 0 (turn left) weakens the left fin, a_L = throttle (1 - u); u < 0 the
    right, a_R = throttle (1 + u). u = 0 is straight swimming, u = +-1 the paper's one-fin
    turn with a free passive fin (the weakened fin gets no torque)."""
    u = min(1.0, max(-1.0, u))
    return throttle * (1.0 - max(u, 0.0)), throttle * (1.0 + min(u, 0.0))


TELEMETRY: dict[str, float] = {"turn_command": math.nan, "psi_ref_rad": math.nan,
                                "waypoints_reached": 0.0, "cross_track_m": math.nan}
"""What a controller of a course may report in :meth:`Controller.telemetry` (the unit in each
name: the turn command u in [-1, 1], the reference heading in rad, the waypoints reached, the
cross-track error of the active segment in m), with the value the run loop logs for a
controller that does not report it."""


class Controller:
    """What the run loop (:func:`foldfin.control.run.closed_loop`) knows of a controller, and
    all it calls. A controller subclasses it, sets :attr:`name`, :attr:`GAINS`, :attr:`gains`,
    :attr:`control_period` and :attr:`apply`, and defines :meth:`initial_state` and
    :meth:`__call__`; :meth:`telemetry` and :meth:`done` have defaults (nothing to report,
    never done)."""

    name: ClassVar[str] = ""
    """The controller's key in :data:`CONTROLLERS` (what a course's ``controller.name``
    says)."""
    GAINS: ClassVar[dict[str, float]] = {}
    """Every gain with its default value (units in :data:`GAIN_UNITS`)."""
    gains: dict[str, float]
    """The gains it runs with, every key of :attr:`GAINS` (units in :data:`GAIN_UNITS`)."""
    apply: str = "immediate"
    """When its amplitude changes take effect (:data:`foldfin.model.command.APPLY`)."""
    control_period: float = 0.1
    """Time between two decisions, s."""
    state: Any = None
    """Everything that changes between calls, one frozen dataclass (or None)."""

    def reset(self, seed: int | None = None) -> None:
        """Back to the initial state. ``seed`` is for controllers that draw random numbers
        (none of the shipped ones do; it is recorded so that a caller may always pass it)."""
        self.seed = seed
        self.state = self.initial_state()

    def initial_state(self) -> Any:
        """The state after :meth:`reset`."""
        raise NotImplementedError

    def __call__(self, t: float, observation: Observation) -> Actuation:
        """The actuation at the control instant ``t`` (s) for ``observation``; replaces
        :attr:`state`."""
        raise NotImplementedError

    def telemetry(self) -> dict[str, float]:
        """What the loop logs of the last decision, once per control period: name (its unit
        in the name, :data:`TELEMETRY`) -> value. The default reports nothing."""
        return {}

    def done(self, observation: Observation) -> bool:
        """Whether the controller's task is complete at ``observation`` (checked by the loop
        before every decision and at the end; dm_control's ``get_termination``). The default
        is never: the run goes to its time limit."""
        return False


class OpenLoop(Controller):
    """The configuration's drive (amplitudes 1), never changed.

    ``control_period`` must be a whole number of stroke periods (default one), so that every
    control instant is a stroke boundary and a closed loop of this controller takes bitwise
    the steps of :func:`foldfin.simulate`."""

    name = "open-loop"
    GAINS: ClassVar[dict[str, float]] = {}

    def __init__(self, config: Config, control_period: float | None = None,
                 apply: str = "stroke"):
        self.gains = {}
        self.base = Actuation.of(config)
        period = config.drive.period
        self.control_period = period if control_period is None else control_period
        cycles = self.control_period / period
        if abs(cycles - round(cycles)) > STROKE_TOLERANCE * max(1.0, cycles) or round(cycles) < 1:
            raise ValueError(f"controller.control_period: an open-loop controller acts at "
                             f"stroke boundaries only: expected a whole number of stroke "
                             f"periods (T = {period:.6g} s), got {self.control_period!r}")
        self.apply = apply
        self.reset()

    def initial_state(self) -> None:
        return None

    def __call__(self, t: float, observation: Observation) -> Actuation:
        return self.base

    def telemetry(self) -> dict[str, float]:
        """The turn command: 0, straight swimming."""
        return {"turn_command": 0.0}


FILTERS = ("none", "stroke-mean")
"""What the heading loop's derivative reads: the measured yaw rate (``"none"``) or its mean
over the last stroke period (``"stroke-mean"``, :func:`stroke_mean_rate`)."""

HEADING_LAWS = ("pid", "rate")
"""What the heading loop's command is: the PI(D) law on the heading error (``"pid"``), or the
command that swims a desired yaw rate (``"rate"``, :mod:`foldfin.control.rate_law`)."""

HALF_TURNS = ("wrap", "hysteresis")
"""How the heading loop takes an error near 180 degrees: always the shortest way
(``"wrap"``), or the way already turning until the other becomes shorter by more than
:data:`HALF_TURN_MARGIN` (``"hysteresis"``, :func:`keep_turning`)."""

HALF_TURN_TIE = math.radians(1.0)
"""A new heading within this angle (rad) of a half turn away is turned to the left: one
degree, so that the rule, not the last bits of the heading, decides a half turn."""

HALF_TURN_MARGIN = math.radians(30.0)
"""How much shorter (rad) the other way round must become before a loop with
``half_turn = "hysteresis"`` changes the way it turns: 30 degrees (the switch comes 15
degrees past the half turn), twice the wrong-way twitch at the start of a large turn on T2
(about 7 degrees, the motor's reaction torque on the hull)."""


def stroke_mean_rate(history: tuple[tuple[float, float], ...], t: float, psi: float,
                     omega_z: float, period: float
                     ) -> tuple[tuple[tuple[float, float], ...], float]:
    """The heading's mean rate over the last stroke period, (psi(t) - psi(t - T)) / T
    (rad/s; T = ``period`` s, psi(t - T) interpolated linearly between the decisions in
    ``history``), and the history with (t s, psi rad) added and what it no longer needs
    dropped. Before one stroke period of history the mean is taken over what there is; at
    the first decision it is the measured ``omega_z`` (rad/s). Averaging over a whole stroke
    removes the stroke's ripple from the rate (the yaw torque of a differential stroke comes
    in one pulse per power stroke)."""
    history = history + ((t, psi),)
    start = t - period
    keep = 0
    for k, (tk, _) in enumerate(history):
        if tk <= start:
            keep = k
    history = history[keep:]
    t0, psi0 = history[0]
    if len(history) == 1 or t <= t0:
        return history, omega_z
    if t0 < start:
        t1, psi1 = history[1]
        psi0 = psi0 + (psi1 - psi0) * (start - t0) / (t1 - t0)
        t0 = start
    return history, (psi - psi0) / (t - t0)


def keep_turning(error: float, direction: float, new_reference: bool) -> tuple[float, float]:
    """The heading error (rad) the loop acts on and the way it turns (+1 left, -1 right)
    under the half-turn rule. At a new reference (or before any) the shortest way, ``error``
    as wrapped into [-pi, pi), except that a turn within :data:`HALF_TURN_TIE` of a half
    turn goes left (so that the last bits of the heading do not choose); after it the way
    already turning, ``error`` taken the long way round, until the other way becomes shorter
    by more than :data:`HALF_TURN_MARGIN`."""
    if new_reference or direction == 0.0:
        if abs(error) > math.pi - HALF_TURN_TIE and error < 0.0:
            error += 2.0 * math.pi
    elif error * direction < 0.0 and abs(error) > math.pi - 0.5 * HALF_TURN_MARGIN:
        error += 2.0 * math.pi * direction
    if error != 0.0:
        direction = 1.0 if error > 0.0 else -1.0
    return error, direction


@dataclass(frozen=True)
class PIDState:
    """The heading loop's state."""

    integral: float = 0.0
    """Integral of the heading error, rad s."""
    error: float = 0.0
    """Last heading error, wrapped, rad."""
    command: float = 0.0
    """Last turn command u in [-1, 1]."""
    reference: float = 0.0
    """Last reference heading psi_ref, rad."""
    history: tuple[tuple[float, float], ...] = ()
    """(t s, psi rad) at the decisions of the last stroke period and the one before it
    (``filter = "stroke-mean"`` only)."""
    direction: float = 0.0
    """The way the loop is turning, +1 left, -1 right, 0 not yet decided
    (``half_turn = "hysteresis"`` only)."""


class HeadingPID(Controller):
    """Heading PI(D) on the differential amplitude.

    With the heading error e = wrap(psi_ref - psi) (rad; positive: the target lies
    counter-clockwise, to the left), the turn command is

        u = sat(k_p e + k_i integral(e) dt - k_d omega_z),   sat: clip to [-1, 1],

    the derivative taken on the measured yaw rate (no kick at a reference step); the
    integral is frozen while u is saturated in the direction of e (conditional integration,
    anti-windup). The fins' amplitudes are :func:`differential_amplitudes` (u, throttle).
    ``schedule``: (time s, heading rad) pairs, the reference from each time on (before the
    first: the first). ``filter`` (:data:`FILTERS`): ``"stroke-mean"`` puts the yaw rate's
    mean over the last stroke period in place of omega_z (:func:`stroke_mean_rate`);
    ``half_turn`` (:data:`HALF_TURNS`): ``"hysteresis"`` takes e the way already turning
    near 180 degrees (:func:`keep_turning`). ``law`` (:data:`HEADING_LAWS`): ``"rate"``
    asks for a yaw rate instead,

        r_d = desired_rate(e - k_d omega_z),   u = sat(r^-1(r_d)),

    the heading error predicted k_d s ahead (k_d in s) shaped by
    :func:`~foldfin.control.rate_law.desired_rate` with the near gain k_p (1/s) and
    ``profile``, r^-1 the inverse of the measured rate curve
    (:func:`~foldfin.control.rate_law.rate_curve`, measured at construction); k_i is not
    used. The defaults (``"none"``, ``"wrap"``, ``"pid"``) are the loop above, bitwise.
    """

    name = "heading-pid"
    GAINS: ClassVar[dict[str, float]] = {"kp": 0.7, "ki": 0.0, "kd": 0.3, "throttle": 1.0}
    """Tuned on T2 at 0.75 Hz (``examples/heading_steps.toml``, docs/control.md)."""

    def __init__(self, config: Config, gains: Mapping[str, float] | None = None, *,
                 control_period: float = 0.1, apply: str = "immediate",
                 schedule: Sequence[tuple[float, float]] = ((0.0, 0.0),),
                 filter: str = "none", half_turn: str = "wrap", law: str = "pid",
                 profile: RateProfile = PROFILE):
        g = {**self.GAINS, **(gains or {})}
        self.gains = {k: g[k] for k in self.GAINS}
        self.kp, self.ki, self.kd, self.throttle = g["kp"], g["ki"], g["kd"], g["throttle"]
        self.base = Actuation.of(config)
        self.stroke_period = config.drive.period
        self.control_period = control_period
        self.apply = apply
        if filter not in FILTERS:
            raise ValueError(f"controller.filter: expected one of {', '.join(FILTERS)}, got "
                             f"{filter!r}")
        if half_turn not in HALF_TURNS:
            raise ValueError(f"controller.half_turn: expected one of {', '.join(HALF_TURNS)}, "
                             f"got {half_turn!r}")
        if law not in HEADING_LAWS:
            raise ValueError(f"controller.law: expected one of {', '.join(HEADING_LAWS)}, got "
                             f"{law!r}")
        self.filter = filter
        self.half_turn = half_turn
        self.law = law
        self.profile = profile
        self.rate_curve = rate_curve(config) if law == "rate" else None
        self.schedule = tuple(sorted((float(t), float(h)) for t, h in schedule))
        self.reset()

    def initial_state(self) -> PIDState:
        return PIDState()

    def reference(self, t: float) -> float:
        """The scheduled heading at ``t`` (rad)."""
        heading = self.schedule[0][1]
        for start, value in self.schedule:
            if start <= t + 1e-9:
                heading = value
        return heading

    def step(self, psi_ref: float, observation: Observation) -> Actuation:
        """One control period towards ``psi_ref`` (rad): the new state and the actuation."""
        st = self.state
        history, rate = st.history, observation.omega_z
        if self.filter == "stroke-mean":
            history, rate = stroke_mean_rate(history, observation.t, observation.psi,
                                             rate, self.stroke_period)
        e = wrap_angle(psi_ref - observation.psi)
        direction = st.direction
        if self.half_turn == "hysteresis":
            e, direction = keep_turning(e, direction, psi_ref != st.reference)
        if self.rate_curve is not None:
            return self.rate_step(psi_ref, e, rate, history, direction)
        u = self.kp * e + self.ki * st.integral - self.kd * rate
        integral = st.integral
        saturated = abs(u) >= 1.0 and u * e > 0
        if not saturated:
            integral += e * self.control_period
        u = min(1.0, max(-1.0, u))
        self.state = PIDState(integral, e, u, psi_ref, history, direction)
        left, right = differential_amplitudes(u, self.throttle)
        return self.base.replace(amplitude_l=left, amplitude_r=right)

    def rate_step(self, psi_ref: float, e: float, rate: float,
                  history: tuple[tuple[float, float], ...], direction: float) -> Actuation:
        """The rate law's decision on the heading error ``e`` (rad) and the yaw ``rate``
        (rad/s, filtered): the new state and the actuation."""
        top = self.rate_curve[1][-1]
        wanted = desired_rate(e - self.kd * rate, self.kp, top, self.profile)
        u = min(1.0, max(-1.0, curve_command(self.rate_curve, wanted)))
        self.state = PIDState(self.state.integral, e, u, psi_ref, history, direction)
        left, right = differential_amplitudes(u, self.throttle)
        return self.base.replace(amplitude_l=left, amplitude_r=right)

    def __call__(self, t: float, observation: Observation) -> Actuation:
        return self.step(self.reference(t), observation)

    def telemetry(self) -> dict[str, float]:
        """The last turn command (1) and reference heading (rad)."""
        return {"turn_command": self.state.command, "psi_ref_rad": self.state.reference}


@dataclass(frozen=True)
class ALOSState:
    """The path-following state (with the heading loop's)."""

    segment: int = 0
    """Index k of the active segment, from waypoint k to k + 1 of the path (the start is
    waypoint 0), or of the active piece of a planned path; the number of segments (pieces)
    once the last waypoint is reached."""
    beta_hat: float = 0.0
    """The law's state (:mod:`foldfin.control.los`): the estimate of the sideslip (crab)
    angle the path needs, rad (alos), or the integral of the cross-track error y_int, m s
    (ilos)."""
    cross_track: float = 0.0
    """Last cross-track error e of the active segment, m (positive: left of the path)."""
    heading_ref: float = 0.0
    """Last desired heading psi_d, rad."""
    heading: PIDState = PIDState()
    """The heading loop's state."""


class ALOS(Controller):
    """Adaptive line-of-sight path following (Fossen, *Handbook of Marine Craft Hydrodynamics
    and Motion Control*, 2nd ed., Wiley 2021, ch. 12; T. I. Fossen, K. Y. Pettersen and
    R. Galeazzi, "Line-of-sight path following for Dubins paths with adaptive sideslip
    compensation of drift forces", IEEE Trans. Control Syst. Technol. 23(2), 2015).

    On the segment from waypoint p_k to p_k+1, with its angle pi_p = atan2(dy, dx) and the
    cross-track error e = -(x - x_k) sin pi_p + (y - y_k) cos pi_p (positive: left of it):

        psi_d = pi_p - beta_hat - atan(e / Delta),
        beta_hat' = gamma Delta e / sqrt(Delta^2 + e^2),

    with the look-ahead distance Delta (m) and the adaptation gain gamma (1/s); the heading
    loop (:class:`HeadingPID`) tracks psi_d. Waypoint switching: the next segment becomes
    active when the robot enters the circle of acceptance of radius R around p_k+1 (Fossen
    2021, ch. 12), or when its along-track distance passes the segment's end (so that a
    waypoint missed by more than R is not chased back). The last waypoint has no circle: it
    is reached when the along-track distance passes it, so that the robot swims the whole
    last segment. ``waypoints``: (x, y) in m; the path starts at ``start`` (the robot's
    initial position).

    ``plan`` (:class:`~foldfin.control.planning.Guidance`, a course's ``[guidance]``) may
    choose the integral law instead (:func:`foldfin.control.los.ilos`), start the path
    elsewhere (the robot converges onto its first segment), or plan a path of lines and arcs
    (:class:`~foldfin.control.guidance.PlannedPath`): on an arc pi_p is the tangent at the
    robot's projection and e its signed distance from the circle, the same law; the pieces
    switch at their ends, and the heading loop gets the arc's turn ahead of the error
    (:meth:`feedforward`).
    """

    name = "alos"
    GAINS: ClassVar[dict[str, float]] = {"kp": 2.0, "ki": 0.0, "kd": 1.0, "throttle": 1.0,
                                         "lookahead": 0.35, "acceptance": 0.45,
                                         "adaptation": 0.02}
    """Tuned on T2 at 0.75 Hz (``examples/course_square_polyline.toml``, docs/control.md)."""

    def __init__(self, config: Config, gains: Mapping[str, float] | None = None, *,
                 control_period: float = 0.1, apply: str = "immediate",
                 waypoints: Sequence[tuple[float, float]] = (),
                 start: tuple[float, float] = (0.0, 0.0), plan: Guidance | None = None):
        g = {**self.GAINS, **(gains or {})}
        self.gains = {k: g[k] for k in self.GAINS}
        self.lookahead, self.acceptance, self.adaptation = (g["lookahead"], g["acceptance"],
                                                            g["adaptation"])
        self.heading = HeadingPID(config, {k: g[k] for k in HeadingPID.GAINS},
                                  control_period=control_period, apply=apply)
        self.control_period = control_period
        self.apply = apply
        self.plan = plan or Guidance()
        waypoints = waypoints or self.plan.waypoints
        self.polyline = (tuple(map(float, self.plan.start(start))),) + tuple(
            (float(x), float(y)) for x, y in waypoints)
        self.route = self.plan.route(config, start, waypoints, self.acceptance)
        self.turn_curve = turn_curve(config) \
            if self.plan.planned and self.plan.feedforward else None
        self.reset()

    def initial_state(self) -> ALOSState:
        return ALOSState()

    def reset(self, seed: int | None = None) -> None:
        self.heading.reset(seed)
        super().reset(seed)

    @property
    def path(self) -> tuple[tuple[float, float], ...]:
        """The polyline: the path's start and the waypoints, m."""
        return self.polyline

    @property
    def planned(self) -> bool:
        """Whether the path followed is a planned one (lines and arcs)."""
        return self.plan.planned

    @property
    def finished(self) -> bool:
        """Whether the last waypoint has been reached."""
        return self.state.segment >= self.route.segments

    @property
    def reached(self) -> int:
        """Waypoints reached so far (the start not counted)."""
        return self.route.waypoints_reached(self.state.segment)

    def waypoints_reached(self, x: float, y: float) -> int:
        """The waypoints reached with the robot at (x, y) m (switching applied)."""
        return self.route.waypoints_reached(self.guidance(x, y)[0])

    def cross_track(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The distances (m) of the points (x, y) from the path followed and from the
        polyline."""
        return self.route.distance(x, y), path_distance(x, y, np.array(self.polyline))

    def guidance(self, x: float, y: float) -> tuple[int, float, float, float]:
        """(segment, pi_p, e, along-track distance) at (x, y) m, after waypoint switching
        (:class:`foldfin.control.guidance.Route`)."""
        k = self.route.switch(self.state.segment, x, y)
        pi_p, along, e = self.route.frame(k, x, y)
        return k, pi_p, e, along

    def __call__(self, t: float, observation: Observation) -> Actuation:
        st = self.state
        k, pi_p, e, along = self.guidance(observation.x, observation.y)
        if self.plan.law == "ilos":
            psi_d, integral = ilos(pi_p, e, st.beta_hat, self.lookahead,
                                   self.plan.integral_gain, self.control_period)
        else:
            psi_d, integral = alos(pi_p, e, st.beta_hat, self.lookahead, self.adaptation,
                                   self.control_period)
        self.heading.state = st.heading
        offset = self.feedforward(k, along, observation)
        action = self.heading.step(psi_d + offset if offset else psi_d, observation)
        if self.turn_curve is not None:  # no command past the tightest turn's
            weakest = self.heading.throttle * (1.0 - self.turn_curve[0][-1])
            action = action.replace(amplitude_l=max(action.amplitude_l, weakest),
                                    amplitude_r=max(action.amplitude_r, weakest))
        self.state = ALOSState(k, integral, e, psi_d, self.heading.state)
        return action

    def feedforward(self, k: int, along: float, observation: Observation) -> float:
        """The heading offset (rad) that gives the heading loop the path's turn ahead of the
        error: with the curvature kappa (1/m) of the path ``preview_m`` past the robot's
        projection (``along`` m on piece k; the robot's yaw lags its command) and the speed V
        (m/s), the turn rate r_d = kappa V in the rate term and the turn command u_ff that
        swims kappa (:func:`~foldfin.control.rate_law.curve_command` on the measured curve),
        so that u = k_p e_psi + k_d (r_d - omega_z) + u_ff. 0 on straight pieces, without
        feedforward, or with k_p = 0."""
        kappa = self.route.curvature(k, along, self.plan.preview_m)
        kp = self.heading.kp
        if kappa == 0.0 or kp == 0.0 or self.turn_curve is None:
            return 0.0
        rate = kappa * math.hypot(observation.v_x, observation.v_y)
        return (curve_command(self.turn_curve, kappa) + self.heading.kd * rate) / kp

    def telemetry(self) -> dict[str, float]:
        """The last turn command (1), desired heading (rad), waypoints reached and
        cross-track error (m)."""
        st = self.state
        return {"turn_command": st.heading.command, "psi_ref_rad": st.heading_ref,
                "waypoints_reached": st.segment, "cross_track_m": st.cross_track}

    def done(self, observation: Observation) -> bool:
        """Whether the last waypoint is reached at ``observation`` (waypoint switching
        applied to its position)."""
        return self.guidance(observation.x, observation.y)[0] == self.route.segments


@runtime_checkable
class PathFollower(Protocol):
    """What the course scoring asks of a controller that follows a path (:class:`ALOS`)."""

    planned: bool
    """Whether the path followed is a planned one (lines and arcs), not the polyline."""

    def waypoints_reached(self, x: float, y: float) -> int:
        """The waypoints reached with the robot at (x, y) m."""
        ...

    def cross_track(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The distances (m) of the points (x, y) from the path followed and from the
        polyline."""
        ...


CONTROLLERS: dict[str, type[Controller]] = {c.name: c for c in (OpenLoop, HeadingPID, ALOS)}
"""The controllers by name (what a course's ``controller.name`` may say)."""

GAIN_UNITS = {"kp": "1/rad", "ki": "1/(rad s)", "kd": "s/rad", "throttle": "1",
              "lookahead": "m", "acceptance": "m", "adaptation": "1/s"}
"""The unit of every gain."""

HEADING_OPTIONS = {"filter": FILTERS, "half_turn": HALF_TURNS, "law": HEADING_LAWS}
"""The heading loop's options (a course's ``controller.filter``, ``controller.half_turn`` and
``controller.law``) with their values, the first the default."""

GAIN_HIGH = {"throttle": MAX_AMPLITUDE}
"""The largest value of the gains that have one: a throttle is the stronger fin's amplitude,
which the plant takes up to :data:`foldfin.model.command.MAX_AMPLITUDE`."""


def make_controller(name: str, config: Config, gains: Mapping[str, float] | None = None, *,
                    control_period: float | None = None, apply: str | None = None,
                    schedule: Sequence[tuple[float, float]] = ((0.0, 0.0),),
                    waypoints: Sequence[tuple[float, float]] = (),
                    start: tuple[float, float] = (0.0, 0.0),
                    plan: Guidance | None = None,
                    options: Mapping[str, str] | None = None) -> Controller:
    """The controller ``name`` of :data:`CONTROLLERS` with ``gains`` (the rest default),
    the path plan ``plan`` (alos) and the heading loop's ``options`` (``filter``:
    :data:`FILTERS`, ``half_turn``: :data:`HALF_TURNS`, ``law``: :data:`HEADING_LAWS`;
    heading-pid only). ValueError, naming
    the field as a course file spells it, for an unknown name, gain or option, a negative
    gain, a bad option value, or an ``apply`` not in :data:`foldfin.model.command.APPLY`."""
    if name not in CONTROLLERS:
        raise ValueError(f"controller.name: expected one of {', '.join(CONTROLLERS)}, got "
                         f"{name!r}")
    cls = CONTROLLERS[name]
    gains = dict(gains or {})
    for key, value in gains.items():
        if key not in cls.GAINS:
            known = ", ".join(sorted(cls.GAINS)) or "none"
            raise ValueError(f"controller.gains.{key}: unknown gain of {name}; known: {known}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value) or value < 0:
            raise ValueError(f"controller.gains.{key}: expected a number >= 0 "
                             f"({GAIN_UNITS[key]}), got {value!r}")
        if key in GAIN_HIGH and value > GAIN_HIGH[key]:
            raise ValueError(f"controller.gains.{key}: expected a number in (0, "
                             f"{GAIN_HIGH[key]:g}] ({GAIN_UNITS[key]}), got {value!r}")
    for key in ("lookahead", "throttle"):
        if key in gains and gains[key] <= 0:
            raise ValueError(f"controller.gains.{key}: expected a number > 0 "
                             f"({GAIN_UNITS[key]}), got {gains[key]!r}")
    if apply is not None and apply not in APPLY:
        raise ValueError(f"controller.apply: expected one of {', '.join(APPLY)}, got "
                         f"{apply!r}")
    options = dict(options or {})
    for key in options:
        if key not in HEADING_OPTIONS:
            raise ValueError(f"controller.{key}: unknown option; known: "
                             f"{', '.join(HEADING_OPTIONS)}")
        if cls is not HeadingPID:
            raise ValueError(f"controller.{key}: an option of heading-pid, not of {name}")
    if cls is OpenLoop:
        return OpenLoop(config, control_period, apply or "stroke")
    timing: dict[str, Any] = {"apply": apply or "immediate"}
    if control_period is not None:
        timing["control_period"] = control_period
    if cls is HeadingPID:
        return HeadingPID(config, gains, schedule=schedule, **timing, **options)
    return ALOS(config, gains, waypoints=waypoints, start=start, plan=plan, **timing)

