"""The tasks of the environments, as pure functions (dm_control's ``Task``, Gymnasium's
functional environments): what is drawn at reset, what the agent observes, the reward and
termination, kept apart from the physics and the env mechanics (:mod:`foldfin.envs.env`).

A task is a frozen dataclass of parameters (weights, sizes, the time limit). Its episode
state is a second frozen dataclass, replaced at every step, never mutated:

* ``initial(rng) -> (state, pose)`` -- the episode drawn from ``rng`` and the start pose
  (x m, y m, heading rad);
* ``observation(state, o) -> {name: value}`` -- in the order of ``OBS_NAMES``, bounded as
  ``OBS_BOUNDS`` says (the rest unbounded);
* ``reward(prev, o, action) -> {term: value}`` -- the weighted terms of ``REWARD_TERMS`` of
  the step from the state ``prev`` to the plant's observation ``o``, the action (the
  entries of ``action_names``, ``(turn, throttle)`` for the planar tasks) clipped; the
  reward is their sum in this order (:func:`total`);
* ``transition(prev, o) -> state`` -- the episode's bookkeeping after the step;
* ``terminal(state, o) -> outcome or None`` -- why the episode ends after the step;
* ``info(prev, o) -> {name: value}`` -- what the step measured.

A task's action is the vector ``action_names`` names, each entry in [-1, 1]; ``commands``
turns it into the plant's commands (:class:`Commands`). ``default_config()`` is the robot a
task runs on when the environment is given none, ``check(config)`` refuses one it cannot.

Every task sees the plant (:class:`foldfin.control.plant.Plant`) only through its
:class:`~foldfin.control.plant.Observation` (the six-DOF robot's through
:class:`RobotObservation`). ``docs/control.md`` ("Environments") holds the table
:func:`reward_table` writes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from foldfin.config.params import Config
from foldfin.config.presets import get_config
from foldfin.control.controllers import differential_amplitudes
from foldfin.control.course import MAX_POINTS
from foldfin.control.guidance import Route, Tank, wrap_angle
from foldfin.control.plant import Observation

__all__ = ["DEPTH_ACTUATORS", "DEPTH_ROBOT", "MAX_DRAWS", "MAX_WAYPOINTS", "SPACING_COVER",
           "TANK", "TASKS", "WALL_MARGIN", "Commands", "DepthHold", "DepthHoldState",
           "HeadingHold", "HeadingHoldState", "PathFollow", "PathFollowState",
           "RewardTerm", "RobotObservation", "SwimToTarget", "SwimToTargetState", "Task",
           "check_field", "fin_amplitudes", "reward_table", "total"]

TANK = Tank((0.0, 3.0), (0.0, 2.0))
"""The tank of SwimToTarget and PathFollow: x in [0, 3] m, y in [0, 2] m (the square
course's)."""

WALL_MARGIN = 0.2
"""Targets and starts of SwimToTarget lie at least this far from the walls, m (about the
robot's half length)."""

UNIT = (-1.0, 1.0)
"""The bounds of a sine or cosine."""

MAX_WAYPOINTS = MAX_POINTS
"""The most waypoints of a PathFollow course (a course file's bound,
:data:`foldfin.control.course.MAX_POINTS`)."""

SPACING_COVER = 0.9
"""PathFollow's ``spacing`` s must satisfy pi s^2 <= SPACING_COVER A, A the area of the region
the waypoints are drawn from (the tank less its margin, L x W). From any point p of it the
box spanned by p and the farthest corner (at least L/2 x W/2) less a quarter disc of radius s
holds at least A/4 - pi s^2/4 >= 0.025 A of points far enough: the defaults (A = 2.31 m^2,
s = 0.8 m) give pi s^2 = 0.87 A."""

SLIDER_MASS = 0.1
"""DepthHold's sliding mass, kg (part of the body's 1.04 kg; the paper's robot has none):
at its full travel (2 cm) it pitches the default ballast (BG = 5 mm) by about 0.4 rad and the
robot dives at some 6 cm/s at T2, so a 0.3 m step takes seconds, not the episode."""

MAX_DRAWS = 10_000
"""The most candidate points PathFollow draws for one waypoint before it gives up: with the
spacing bound of :data:`SPACING_COVER` each draw qualifies with probability >= 0.025, so all
10,000 fail with probability below 0.975^10000 < 1e-100."""


@dataclass(frozen=True)
class RewardTerm:
    """One weighted term of a task's reward."""

    name: str
    """Its key in ``info["reward_terms"]``."""
    weight: str
    """The task's field that weighs it."""
    meaning: str
    """What it adds per control period, with units."""


def total(terms: dict[str, float]) -> float:
    """The reward: the terms summed left to right (each float addition in this order)."""
    reward = 0.0
    for value in terms.values():
        reward += value
    return reward


def check_field(name: str, kind: str, value: Any) -> None:
    """Refuse ``value`` for the task field ``name`` of the annotation ``kind``: a ``float``
    field takes a finite real number >= 0 (never a bool or a string), an ``int`` field an
    integer in [1, :data:`MAX_WAYPOINTS`], a ``Tank`` field a :class:`Tank`, a ``bool``
    field True or False, a ``str`` field a string (its choices are the task's to check).
    TypeError for the wrong type, ValueError for a bad value; one line naming the field."""
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                             np.floating)):
            raise TypeError(f"{name}: expected a finite number >= 0, got {value!r}")
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name}: expected a finite number >= 0, got {value!r}")
    elif kind == "int":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise TypeError(f"{name}: expected an integer in [1, {MAX_WAYPOINTS}], got "
                            f"{value!r}")
        if not 1 <= value <= MAX_WAYPOINTS:
            raise ValueError(f"{name}: expected an integer in [1, {MAX_WAYPOINTS}], got "
                             f"{value!r}")
    elif kind == "Tank" and not isinstance(value, Tank):
        raise TypeError(f"{name}: expected a foldfin.control.guidance.Tank, got {value!r}")
    elif kind == "bool" and not isinstance(value, bool):
        raise TypeError(f"{name}: expected True or False, got {value!r}")
    elif kind == "str" and not isinstance(value, str):
        raise TypeError(f"{name}: expected a string, got {value!r}")


def _check_margin(task: Any) -> tuple[float, float]:
    """The sides (m) of the region of ``task.tank`` at least ``task.margin`` from every wall,
    longer first; ValueError when the margin leaves no such region."""
    (x0, x1), (y0, y1) = task.tank.x, task.tank.y
    sides = (x1 - x0 - 2.0 * task.margin, y1 - y0 - 2.0 * task.margin)
    if not min(sides) > 0:
        raise ValueError(f"margin: {task.margin!r} m leaves no room in the tank "
                         f"{task.tank}: expected less than half its shorter side, "
                         f"{0.5 * min(x1 - x0, y1 - y0):g} m")
    return max(sides), min(sides)


def fin_amplitudes(turn: float, throttle: float) -> tuple[float, float]:
    """(a_L, a_R) of the clipped ``[turn, throttle]``: ``throttle`` sets the stronger fin's
    amplitude b = (1 + throttle) / 2, ``turn`` weakens one fin
    (:func:`foldfin.control.differential_amplitudes`: turn > 0 turns left)."""
    return differential_amplitudes(turn, 0.5 * (1.0 + throttle))


def _velocities(o: Observation) -> dict[str, float]:
    return {"v_x": o.v_x, "v_y": o.v_y, "omega_z": o.omega_z}


@dataclass(frozen=True)
class RobotObservation(Observation):
    """The six-DOF robot's :class:`Observation` with what a depth task needs beside it: the
    shafts' directional angles (their servos' state) and the hull's clearances from the
    tank's surface and floor (:mod:`foldfin.model.spatial.tank`: the spheroid's highest
    point below the surface, its lowest above the floor)."""

    tilt_left: float = 0.0
    """beta_L: the left shaft's directional angle, rad (positive leans its top forward)."""
    tilt_right: float = 0.0
    """beta_R: the right shaft's directional angle, rad."""
    surface_clearance: float = math.inf
    """Depth of the hull's highest point below the surface, m (<= 0: it has met it)."""
    floor_clearance: float = math.inf
    """Height of the hull's lowest point above the floor, m (<= 0: it has met it)."""


@dataclass(frozen=True)
class Commands:
    """What one action commands: the fins' amplitudes and, on the six-DOF robot, the shafts'
    directional angles and the slider's position."""

    amplitude_l: float
    """Left fin's amplitude, in [0, 1]."""
    amplitude_r: float
    """Right fin's amplitude, in [0, 1]."""
    depth: tuple[float, float, float] | None = None
    """(tilt_left rad, tilt_right rad, slider m) for ``Plant.set_depth_commands``; None on a
    planar task."""


@dataclass(frozen=True)
class Task:
    """The parameters every task has; subclasses set the class attributes and the functions
    of the module's docstring."""

    OBS_NAMES: ClassVar[tuple[str, ...]] = ()
    """The observation's entries, in the order of the vector."""
    OBS_BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {}
    """(low, high) of the bounded entries."""
    REWARD_TERMS: ClassVar[tuple[RewardTerm, ...]] = ()
    """The reward's terms, in the order they are summed."""

    episode_time: float = 30.0
    """Time limit of an episode, s (truncation)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            check_field(f.name, f.type, getattr(self, f.name))
        if not self.episode_time > 0:
            raise ValueError(f"episode_time: expected a time > 0 s, got "
                             f"{self.episode_time!r}")

    @property
    def action_names(self) -> tuple[str, ...]:
        """The action's entries, in the order of the vector (each in [-1, 1])."""
        return ("turn", "throttle")

    def commands(self, action: tuple[float, ...], config: Config) -> Commands:
        """The plant's commands of the clipped ``action``: the fins' amplitudes of
        ``[turn, throttle]`` (:func:`fin_amplitudes`)."""
        return Commands(*fin_amplitudes(*action))

    @staticmethod
    def default_config() -> Config:
        """The robot of an environment given no configuration: the paper preset, T2."""
        return get_config("paper", "T2")

    def check(self, config: Config) -> None:
        """Refuse, in one line naming the field, a configuration the task cannot run on (the
        planar tasks run on any)."""

    def initial(self, rng: np.random.Generator) -> tuple[Any, tuple[float, float, float]]:
        raise NotImplementedError

    def observation(self, state: Any, o: Observation) -> dict[str, float]:
        raise NotImplementedError

    def reward(self, prev: Any, o: Observation, action: tuple[float, float]
               ) -> dict[str, float]:
        raise NotImplementedError

    def transition(self, prev: Any, o: Observation) -> Any:
        return prev

    def terminal(self, state: Any, o: Observation) -> str | None:
        return None

    def info(self, prev: Any, o: Observation) -> dict[str, float]:
        return {}


@dataclass(frozen=True)
class HeadingHoldState:
    """A HeadingHold episode."""

    targets: tuple[float, float]
    """The target heading of the first and the second half of the episode, rad."""


@dataclass(frozen=True)
class HeadingHold(Task):
    """Hold a random heading: the target is drawn uniformly in [-pi, pi) at reset and again
    at half the episode; the start is at rest at the origin, heading 0. Observation: sin e,
    cos e (e = wrap(target - psi), rad), v_x, v_y (m/s), omega_z (rad/s). Never terminates
    (but for a failed integration); truncated at ``episode_time``."""

    OBS_NAMES: ClassVar[tuple[str, ...]] = ("sin_error", "cos_error", "v_x", "v_y", "omega_z")
    OBS_BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {"sin_error": UNIT,
                                                            "cos_error": UNIT}
    REWARD_TERMS: ClassVar[tuple[RewardTerm, ...]] = (
        RewardTerm("heading_error", "w_error", "-w_error abs(e) / pi (e in rad)"),
        RewardTerm("turn", "w_turn", "-w_turn u^2 (u the turn action)"))

    episode_time: float = 30.0
    w_error: float = 1.0
    w_turn: float = 0.05

    def initial(self, rng):
        targets = (float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(-math.pi, math.pi)))
        return HeadingHoldState(targets), (0.0, 0.0, 0.0)

    def target(self, state: HeadingHoldState, t: float) -> float:
        """The target heading at ``t`` s (rad)."""
        return state.targets[0] if t < 0.5 * self.episode_time - 1e-9 else state.targets[1]

    def error(self, state: HeadingHoldState, o: Observation) -> float:
        """e = wrap(target - psi), rad."""
        return wrap_angle(self.target(state, o.t) - o.psi)

    def observation(self, state, o):
        e = self.error(state, o)
        return {"sin_error": math.sin(e), "cos_error": math.cos(e), **_velocities(o)}

    def reward(self, prev, o, action):
        e = self.error(prev, o)
        return {"heading_error": -self.w_error * abs(e) / math.pi,
                "turn": -(self.w_turn * float(action[0]) ** 2)}

    def info(self, prev, o):
        return {"heading_error": self.error(prev, o)}


@dataclass(frozen=True)
class SwimToTargetState:
    """A SwimToTarget episode."""

    goal: tuple[float, float]
    """The target, m."""
    last: float
    """Distance to the target at the last observation, m."""


@dataclass(frozen=True)
class SwimToTarget(Task):
    """Reach a random point of the tank within ``radius`` m: start pose and target drawn
    uniformly (at least ``margin`` m from the walls, start heading in [-pi, pi)).
    Observation: the target in the body frame (m), its distance (m), v_x, v_y, omega_z.
    Terminates on reaching the target or leaving the tank; truncated at ``episode_time``."""

    OBS_NAMES: ClassVar[tuple[str, ...]] = ("target_x", "target_y", "distance", "v_x", "v_y",
                                            "omega_z")
    OBS_BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {"distance": (0.0, math.inf)}
    REWARD_TERMS: ClassVar[tuple[RewardTerm, ...]] = (
        RewardTerm("progress", "w_progress", "w_progress per m of distance to the target "
                   "gained"),
        RewardTerm("time", "w_time", "-w_time"),
        RewardTerm("reached", "bonus", "+bonus on reaching the target"),
        RewardTerm("left_tank", "penalty", "-penalty on leaving the tank"))

    episode_time: float = 60.0
    radius: float = 0.15
    """Radius of the target, m."""
    w_progress: float = 10.0
    w_time: float = 0.01
    bonus: float = 10.0
    penalty: float = 10.0
    tank: Tank = TANK
    margin: float = WALL_MARGIN
    """Least distance of the start and the target from the walls, m."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_margin(self)

    def initial(self, rng):
        x, y = self.tank.draw(rng, self.margin)
        psi = float(rng.uniform(-math.pi, math.pi))
        goal = self.tank.draw(rng, self.margin)
        return SwimToTargetState(goal, math.hypot(goal[0] - x, goal[1] - y)), (x, y, psi)

    @staticmethod
    def distance(state: SwimToTargetState, o: Observation) -> float:
        """Distance from the body origin to the target, m."""
        return math.hypot(state.goal[0] - o.x, state.goal[1] - o.y)

    def observation(self, state, o):
        dx, dy = state.goal[0] - o.x, state.goal[1] - o.y
        c, s = math.cos(o.psi), math.sin(o.psi)
        return {"target_x": c * dx + s * dy, "target_y": -s * dx + c * dy,
                "distance": math.hypot(dx, dy), **_velocities(o)}

    def reward(self, prev, o, action):
        outcome = self.terminal(prev, o)
        return {"progress": self.w_progress * (prev.last - self.distance(prev, o)),
                "time": -self.w_time,
                "reached": self.bonus if outcome == "reached" else 0.0,
                "left_tank": -self.penalty if outcome == "left-tank" else 0.0}

    def transition(self, prev, o):
        return SwimToTargetState(prev.goal, self.distance(prev, o))

    def terminal(self, state, o):
        if self.distance(state, o) <= self.radius:
            return "reached"
        if not self.tank.contains(o.x, o.y):
            return "left-tank"
        return None

    def info(self, prev, o):
        return {"distance": self.distance(prev, o)}


@dataclass(frozen=True)
class PathFollowState:
    """A PathFollow episode."""

    route: Route
    """The course: the start, then the waypoints."""
    segment: int = 0
    """The active segment (the waypoints reached so far)."""
    along: float = 0.0
    """Along-track distance on the active segment at the last observation, m."""


@dataclass(frozen=True)
class PathFollow(Task):
    """Follow a random course of ``n_waypoints`` points of the tank from a random start,
    heading for the first one. Observation: the cross-track error e of the active segment
    (m, positive left), sin and cos of the path angle minus the heading, the distance to the
    next waypoint (m), v_x, v_y, omega_z, the fraction of waypoints reached. Waypoint
    switching is :class:`foldfin.control.guidance.Route`'s with a circle of acceptance
    (``acceptance``, m) around every waypoint, the last one included, and at most one
    waypoint per control period. Terminates when the last waypoint is reached or the tank
    left; truncated at ``episode_time``. Waypoints lie at least ``margin`` m from the walls
    (the robot's turning radius with room to spare) and ``spacing`` m from the previous
    point."""

    OBS_NAMES: ClassVar[tuple[str, ...]] = ("cross_track", "sin_path_angle",
                                            "cos_path_angle", "distance", "v_x", "v_y",
                                            "omega_z", "fraction_reached")
    OBS_BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {
        "sin_path_angle": UNIT, "cos_path_angle": UNIT, "distance": (0.0, math.inf),
        "fraction_reached": (0.0, 1.0)}
    REWARD_TERMS: ClassVar[tuple[RewardTerm, ...]] = (
        RewardTerm("progress", "w_progress", "w_progress per m of along-track progress"),
        RewardTerm("cross_track", "w_cross", "-w_cross abs(e) (e in m)"),
        RewardTerm("waypoint", "bonus", "+bonus per waypoint reached"),
        RewardTerm("left_tank", "penalty", "-penalty on leaving the tank (not on the "
                   "finishing step)"))

    episode_time: float = 120.0
    n_waypoints: int = 3
    acceptance: float = 0.45
    """Radius of the circles of acceptance, m."""
    margin: float = 0.45
    spacing: float = 0.8
    w_progress: float = 10.0
    w_cross: float = 0.1
    bonus: float = 5.0
    penalty: float = 20.0
    tank: Tank = TANK

    def __post_init__(self) -> None:
        super().__post_init__()
        longer, shorter = _check_margin(self)
        most = math.sqrt(SPACING_COVER * longer * shorter / math.pi)
        if not self.spacing <= most:
            raise ValueError(f"spacing: {self.spacing!r} m does not fit the {longer:g} m x "
                             f"{shorter:g} m the tank {self.tank} leaves at margin "
                             f"{self.margin:g} m: expected at most {most:.3g} m")

    def initial(self, rng):
        path = [self.tank.draw(rng, self.margin)]
        draws = 0
        while len(path) <= self.n_waypoints:
            point = self.tank.draw(rng, self.margin)
            draws += 1
            if math.dist(point, path[-1]) >= self.spacing:
                path.append(point)
                draws = 0
            elif draws == MAX_DRAWS:
                raise RuntimeError(f"spacing: no point {self.spacing:g} m from {path[-1]} "
                                   f"in {MAX_DRAWS} draws")
        route = Route(tuple(path), self.acceptance, last_circle=True)
        (x0, y0) = path[0]
        return PathFollowState(route), (x0, y0, route.frame(0, x0, y0)[0])

    def observation(self, state, o):
        pi_p, _, e = state.route.frame(state.segment, o.x, o.y)
        chi = wrap_angle(pi_p - o.psi)
        return {"cross_track": e, "sin_path_angle": math.sin(chi),
                "cos_path_angle": math.cos(chi),
                "distance": state.route.to_waypoint(state.segment, o.x, o.y),
                **_velocities(o), "fraction_reached": state.segment / self.n_waypoints}

    def reward(self, prev, o, action):
        _, along, e = prev.route.frame(prev.segment, o.x, o.y)
        state = self.transition(prev, o)
        return {"progress": self.w_progress * (along - prev.along),
                "cross_track": -(self.w_cross * abs(e)),
                "waypoint": self.bonus if state.segment > prev.segment else 0.0,
                "left_tank": -self.penalty if self.terminal(state, o) == "left-tank"
                else 0.0}

    def transition(self, prev, o):
        route, k = prev.route, prev.segment
        _, along, _ = route.frame(k, o.x, o.y)
        if route.reached(k, o.x, o.y):
            k += 1
            if k < route.segments:
                along = route.frame(k, o.x, o.y)[1]
        return PathFollowState(route, k, along)

    def terminal(self, state, o):
        if state.segment == state.route.segments:
            return "finished"
        if not self.tank.contains(o.x, o.y):
            return "left-tank"
        return None

    def info(self, prev, o):
        return {"cross_track": prev.route.frame(prev.segment, o.x, o.y)[2]}


DEPTH_ACTUATORS = ("tilt", "slider", "both")
"""What DepthHold's action moves: both shafts' directional angle, the slider, or both."""

DEPTH_ROBOT = {"body3d.dynamics": "six-dof", "body3d.slider_mass": SLIDER_MASS}
"""DepthHold's robot: the paper preset (T2) in six degrees of freedom with a sliding mass."""


@dataclass(frozen=True)
class DepthHoldState:
    """A DepthHold episode."""

    target: float
    """The target depth of the body origin below the surface, m."""


@dataclass(frozen=True)
class DepthHold(Task):
    """Hold a random depth while swimming straight on the six-DOF robot (T2, 0.75 Hz): the
    target is drawn uniformly in [``depth_min``, ``depth_max``] m at reset; the start is level
    and at rest at the origin, heading 0, at ``body3d.start_depth``. The action moves both
    shafts' directional angle (``tilt`` in [-1, 1] of ``body3d.tilt_limit``; positive leans
    the shafts' tops forward: the stroke pushes down), the slider (``slider`` in [-1, 1] of
    ``body3d.slider_travel``; positive forward: nose down), or both (``actuators``), then
    with ``amplitudes`` the fins' ``[turn, throttle]`` (else both fins at amplitude 1).
    Observation: the depth error e = depth - target (m, positive: too deep), the depth (m),
    pitch theta (rad, positive: nose down), roll (rad), heave v_z (m/s), pitch rate q
    (rad/s), surge v_x (m/s), the shafts' angles (rad) and the slider's position (m); with
    ``observe = "sensors"`` the depth, attitude, rates and velocities are the navigation's
    estimate (the pressure sensor, the IMU, the camera and the gyro), the shafts' and the
    slider's positions their servos' own feedback. Terminates when the hull meets the
    surface or the floor (``body3d.tank_depth``); truncated at ``episode_time``."""

    OBS_NAMES: ClassVar[tuple[str, ...]] = ("depth_error", "depth", "pitch", "roll", "v_z",
                                            "omega_y", "v_x", "tilt_left", "tilt_right",
                                            "slider")
    OBS_BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {
        "pitch": (-0.5 * math.pi, 0.5 * math.pi), "roll": (-math.pi, math.pi)}
    REWARD_TERMS: ClassVar[tuple[RewardTerm, ...]] = (
        RewardTerm("depth_error", "w_depth", "-w_depth abs(e) (e in m)"),
        RewardTerm("pitch", "w_pitch", "-w_pitch abs(theta) (theta in rad)"),
        RewardTerm("effort", "w_effort", "-w_effort times the mean square of the tilt and "
                   "slider actions"),
        RewardTerm("tank_limit", "penalty", "-penalty on meeting the surface or the floor"))

    episode_time: float = 20.0
    depth_min: float = 0.15
    """Shallowest target, m."""
    depth_max: float = 0.6
    """Deepest target, m."""
    actuators: str = "both"
    """One of :data:`DEPTH_ACTUATORS`."""
    amplitudes: bool = False
    """Whether the action ends with the fins' ``[turn, throttle]``."""
    w_depth: float = 10.0
    w_pitch: float = 0.5
    w_effort: float = 0.05
    penalty: float = 20.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.actuators not in DEPTH_ACTUATORS:
            raise ValueError(f"actuators: expected one of {', '.join(DEPTH_ACTUATORS)}, got "
                             f"{self.actuators!r}")
        if not self.depth_min <= self.depth_max:
            raise ValueError(f"depth_max: expected at least depth_min = {self.depth_min:g} m, "
                             f"got {self.depth_max!r}")

    @property
    def action_names(self):
        moved = ("tilt", "slider") if self.actuators == "both" else (self.actuators,)
        return moved + (("turn", "throttle") if self.amplitudes else ())

    def commands(self, action, config):
        named = dict(zip(self.action_names, action))
        b3 = config.body3d
        tilt = (named["tilt"] * b3.tilt_limit,) * 2 if "tilt" in named else \
            (b3.tilt_left, b3.tilt_right)
        slider = named["slider"] * b3.slider_travel if "slider" in named else 0.0
        amplitudes = fin_amplitudes(named["turn"], named["throttle"]) if self.amplitudes \
            else (1.0, 1.0)
        return Commands(*amplitudes, (*tilt, slider))

    @staticmethod
    def default_config():
        """The paper preset (T2) with :data:`DEPTH_ROBOT`."""
        return get_config("paper", "T2").with_overrides(DEPTH_ROBOT)

    def check(self, config):
        b3 = config.body3d
        if b3.dynamics != "six-dof":
            raise ValueError(f"body3d.dynamics: DepthHold needs 'six-dof', got "
                             f"{b3.dynamics!r}")
        if self.actuators != "tilt" and not b3.slider_mass > 0:
            raise ValueError(f"body3d.slider_mass: actuators = {self.actuators!r} moves the "
                             f"slider, expected a mass > 0 kg, got {b3.slider_mass!r}")
        b = config.body.semi_axis_b  # the level hull's half-height
        if not b < self.depth_min:
            raise ValueError(f"depth_min: {self.depth_min!r} m puts the level hull out of the "
                             f"water: expected more than body.semi_axis_b = {b:g} m")
        if not self.depth_max < b3.tank_depth - b:
            raise ValueError(f"depth_max: {self.depth_max!r} m puts the level hull in the "
                             f"floor: expected less than body3d.tank_depth - body.semi_axis_b "
                             f"= {b3.tank_depth - b:g} m")

    def initial(self, rng):
        return DepthHoldState(float(rng.uniform(self.depth_min, self.depth_max))), \
            (0.0, 0.0, 0.0)

    def observation(self, state, o):
        return {"depth_error": o.depth - state.target, "depth": o.depth, "pitch": o.pitch,
                "roll": o.roll, "v_z": o.v_z, "omega_y": o.omega_y, "v_x": o.v_x,
                "tilt_left": o.tilt_left, "tilt_right": o.tilt_right, "slider": o.slider}

    def reward(self, prev, o, action):
        named = dict(zip(self.action_names, action))
        moved = [named[name] for name in ("tilt", "slider") if name in named]
        effort = 0.0
        for a in moved:
            effort += a * a
        return {"depth_error": -(self.w_depth * abs(o.depth - prev.target)),
                "pitch": -(self.w_pitch * abs(o.pitch)),
                "effort": -(self.w_effort * effort / len(moved)),
                "tank_limit": -self.penalty if self.terminal(prev, o) is not None else 0.0}

    def terminal(self, state, o):
        if o.surface_clearance <= 0.0:
            return "surface"
        if o.floor_clearance <= 0.0:
            return "floor"
        return None

    def info(self, prev, o):
        return {"depth_error": o.depth - prev.target}


TASKS = (HeadingHold, SwimToTarget, PathFollow, DepthHold)
"""The shipped tasks, in the order of the docs."""


def reward_table() -> str:
    """The Markdown table of every task's reward terms with their default weights (the one
    in ``docs/control.md``, "Environments")."""
    lines = ["| task | term (`info[\"reward_terms\"]`) | weight | default | per control "
             "period |", "|---|---|---|---|---|"]
    for task in TASKS:
        default = task()
        for term in task.REWARD_TERMS:
            lines.append(f"| `{task.__name__}` | `{term.name}` | `{term.weight}` | "
                         f"{getattr(default, term.weight):g} | {term.meaning} |")
    return "\n".join(lines) + "\n"
