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
  the step from the state ``prev`` to the plant's observation ``o``, the action ``(turn,
  throttle)`` clipped; the reward is their sum in this order (:func:`total`);
* ``transition(prev, o) -> state`` -- the episode's bookkeeping after the step;
* ``terminal(state, o) -> outcome or None`` -- why the episode ends after the step;
* ``info(prev, o) -> {name: value}`` -- what the step measured.

Every task sees the plant (:class:`foldfin.control.plant.Plant`) only through its
:class:`~foldfin.control.plant.Observation`. ``docs/control.md`` ("Environments") holds the
table :func:`reward_table` writes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from foldfin.control.course import MAX_POINTS
from foldfin.control.guidance import Route, Tank, wrap_angle
from foldfin.control.plant import Observation

__all__ = ["MAX_DRAWS", "MAX_WAYPOINTS", "SPACING_COVER", "TANK", "TASKS", "WALL_MARGIN",
           "HeadingHold", "HeadingHoldState", "PathFollow", "PathFollowState", "RewardTerm",
           "SwimToTarget", "SwimToTargetState", "Task", "check_field", "reward_table", "total"]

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
    integer in [1, :data:`MAX_WAYPOINTS`], a ``Tank`` field a :class:`Tank`. TypeError for
    the wrong type, ValueError for a bad value; one line naming the field."""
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


def _velocities(o: Observation) -> dict[str, float]:
    return {"v_x": o.v_x, "v_y": o.v_y, "omega_z": o.omega_z}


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


TASKS = (HeadingHold, SwimToTarget, PathFollow)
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
