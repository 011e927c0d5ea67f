"""The tasks of the environments: what is drawn at reset, what the agent observes, the reward,
termination (dm_control's "Task", kept apart from the physics and the env mechanics).

Every task sees the plant (:class:`foldfin.control.plant.Plant`) only through its
:class:`~foldfin.control.plant.Observation`. Rewards are per control period; their terms and
weights are the class attributes, documented in ``docs/control.md`` ("Environments").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foldfin.control.controllers import wrap_angle
from foldfin.control.plant import Observation

__all__ = ["TANK", "HeadingHold", "PathFollow", "SwimToTarget", "Task"]

TANK = ((0.0, 3.0), (0.0, 2.0))
"""The tank of SwimToTarget and PathFollow: x in [0, 3] m, y in [0, 2] m (the square
course's)."""

WALL_MARGIN = 0.2
"""Targets, waypoints and starts lie at least this far from the walls, m (about the
robot's half length)."""


def _inside(x: float, y: float) -> bool:
    (x0, x1), (y0, y1) = TANK
    return x0 <= x <= x1 and y0 <= y <= y1


def _draw_point(rng: np.random.Generator, margin: float = WALL_MARGIN
                ) -> tuple[float, float]:
    (x0, x1), (y0, y1) = TANK
    return (float(rng.uniform(x0 + margin, x1 - margin)),
            float(rng.uniform(y0 + margin, y1 - margin)))


def _body_velocity(o: Observation) -> list[float]:
    return [o.v_x, o.v_y, o.omega_z]


@dataclass
class Task:
    """The interface: ``reset(rng) -> (x, y, psi)`` start pose, ``observe(o)`` the vector,
    ``step(o, action) -> (reward, terminated, info)``."""

    size: int = 0
    """Length of the observation vector."""
    velocity_index: int = 0
    """Where v_x, v_y and omega_z (in this order) sit in the observation vector."""
    episode_time: float = 30.0
    """Time limit of an episode, s (truncation)."""

    def reset(self, rng: np.random.Generator) -> tuple[float, float, float]:
        raise NotImplementedError

    def observe(self, o: Observation) -> np.ndarray:
        raise NotImplementedError

    def step(self, o: Observation, action: np.ndarray) -> tuple[float, bool, dict]:
        raise NotImplementedError


@dataclass
class HeadingHold(Task):
    """Hold a random heading: the target is drawn uniformly in [-pi, pi) at reset and again
    at half the episode. Observation: sin e, cos e (e = wrap(target - psi), rad), v_x, v_y
    (m/s), omega_z (rad/s). Reward per control period: ``-w_error |e| / pi - w_turn u^2``.
    Never terminates (but for a failed integration); truncated at ``episode_time``."""

    size: int = 5
    velocity_index: int = 2
    episode_time: float = 30.0
    w_error: float = 1.0
    w_turn: float = 0.05

    def reset(self, rng):
        self.targets = (float(rng.uniform(-math.pi, math.pi)),
                        float(rng.uniform(-math.pi, math.pi)))
        return 0.0, 0.0, 0.0

    def target(self, t: float) -> float:
        """The target heading at ``t`` (rad)."""
        return self.targets[0] if t < 0.5 * self.episode_time - 1e-9 else self.targets[1]

    def error(self, o: Observation) -> float:
        return wrap_angle(self.target(o.t) - o.psi)

    def observe(self, o):
        e = self.error(o)
        return np.array([math.sin(e), math.cos(e), *_body_velocity(o)], dtype=np.float32)

    def step(self, o, action):
        e = self.error(o)
        reward = -self.w_error * abs(e) / math.pi - self.w_turn * float(action[0]) ** 2
        return reward, False, {"heading_error": e}


@dataclass
class SwimToTarget(Task):
    """Reach a random point of the tank within ``radius``: start pose and target drawn
    uniformly (at least WALL_MARGIN from the walls, start heading in [-pi, pi)).
    Observation: the target in the body frame (m), its distance (m), v_x, v_y, omega_z.
    Reward: ``w_progress`` times the distance gained (per m), ``-w_time`` per control period,
    ``+bonus`` on reaching the target, ``-penalty`` on leaving the tank; terminates on either;
    truncated at ``episode_time``."""

    size: int = 6
    velocity_index: int = 3
    episode_time: float = 60.0
    radius: float = 0.15
    w_progress: float = 10.0
    w_time: float = 0.01
    bonus: float = 10.0
    penalty: float = 10.0

    def reset(self, rng):
        x, y = _draw_point(rng)
        psi = float(rng.uniform(-math.pi, math.pi))
        self.goal = _draw_point(rng)
        self.last = math.hypot(self.goal[0] - x, self.goal[1] - y)
        return x, y, psi

    def observe(self, o):
        dx, dy = self.goal[0] - o.x, self.goal[1] - o.y
        c, s = math.cos(o.psi), math.sin(o.psi)
        return np.array([c * dx + s * dy, -s * dx + c * dy, math.hypot(dx, dy),
                         *_body_velocity(o)], dtype=np.float32)

    def step(self, o, action):
        d = math.hypot(self.goal[0] - o.x, self.goal[1] - o.y)
        reward = self.w_progress * (self.last - d) - self.w_time
        self.last = d
        if d <= self.radius:
            return reward + self.bonus, True, {"outcome": "reached", "distance": d}
        if not _inside(o.x, o.y):
            return reward - self.penalty, True, {"outcome": "left-tank", "distance": d}
        return reward, False, {"distance": d}


@dataclass
class PathFollow(Task):
    """Follow a random course of ``n_waypoints`` points of the tank from a random start,
    heading for the first one. Observation: the cross-track error e of the active segment
    (m, positive left), sin and cos of the path angle minus the heading, the distance to the
    next waypoint (m), v_x, v_y, omega_z, the fraction of waypoints reached. A waypoint is
    reached inside its circle of acceptance (``acceptance``, m) or when the along-track
    distance passes it (as :class:`foldfin.control.ALOS` switches). Reward:
    ``w_progress`` times the along-track distance gained (per m), ``-w_cross |e|`` per
    control period (per m), ``+bonus`` per waypoint reached, ``-penalty`` on leaving the tank;
    terminates when the last waypoint is reached or the tank left; truncated at
    ``episode_time``. Waypoints lie at least ``margin`` from the walls (the robot's turning
    radius with room to spare) and ``spacing`` from the previous point."""

    size: int = 8
    velocity_index: int = 4
    episode_time: float = 120.0
    n_waypoints: int = 3
    acceptance: float = 0.45
    margin: float = 0.45
    spacing: float = 0.8
    w_progress: float = 10.0
    w_cross: float = 0.1
    bonus: float = 5.0
    penalty: float = 20.0

    def reset(self, rng):
        self.path = [_draw_point(rng, self.margin)]
        while len(self.path) <= self.n_waypoints:
            point = _draw_point(rng, self.margin)
            if math.dist(point, self.path[-1]) >= self.spacing:
                self.path.append(point)
        start = self.path[0]
        self.segment = 0
        (x0, y0), (x1, y1) = self.path[0], self.path[1]
        self.along = 0.0
        return start[0], start[1], math.atan2(y1 - y0, x1 - x0)

    def geometry(self, o: Observation) -> tuple[float, float, float, float]:
        """(path angle rad, cross-track m, along-track m, distance to the next waypoint m) of
        the active segment (the last one once every waypoint is reached)."""
        k = min(self.segment, self.n_waypoints - 1)
        (x0, y0), (x1, y1) = self.path[k], self.path[k + 1]
        pi_p = math.atan2(y1 - y0, x1 - x0)
        c, s = math.cos(pi_p), math.sin(pi_p)
        return (pi_p, -(o.x - x0) * s + (o.y - y0) * c, (o.x - x0) * c + (o.y - y0) * s,
                math.hypot(x1 - o.x, y1 - o.y))

    def observe(self, o):
        pi_p, e, _, d = self.geometry(o)
        chi = wrap_angle(pi_p - o.psi)
        return np.array([e, math.sin(chi), math.cos(chi), d, *_body_velocity(o),
                         self.segment / self.n_waypoints], dtype=np.float32)

    def step(self, o, action):
        _, e, along, d = self.geometry(o)
        reward = self.w_progress * (along - self.along) - self.w_cross * abs(e)
        self.along = along
        (x0, y0), (x1, y1) = self.path[self.segment], self.path[self.segment + 1]
        if d <= self.acceptance or along >= math.hypot(x1 - x0, y1 - y0):
            reward += self.bonus
            self.segment += 1
            if self.segment == self.n_waypoints:
                return reward, True, {"outcome": "finished", "cross_track": e}
            self.along = self.geometry(o)[2]
        if not _inside(o.x, o.y):
            return reward - self.penalty, True, {"outcome": "left-tank", "cross_track": e}
        return reward, False, {"cross_track": e}
