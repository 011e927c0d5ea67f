"""Guidance: where the robot should go, kept apart from how a controller gets it there (the
split of Fossen's PythonVehicleSimulator, ``lib/gnc.py`` ``ssa`` and ``guidance.py``).

* :func:`wrap_angle` -- an angle into [-pi, pi), rad;
* :func:`segment_frame` -- the path angle and the along- and cross-track distances of a point
  from one segment;
* :class:`Route` -- a polyline of waypoints and its waypoint switching (circle of acceptance,
  or the segment's end passed);
* :func:`path_distance` -- the distance of points from a polyline (the nearest point of any
  segment);
* :class:`Tank` -- the walls: inside or outside, with a margin, and points drawn inside.

:class:`~foldfin.control.controllers.ALOS`, the path-following environment
(:class:`~foldfin.envs.tasks.PathFollow`), the course scoring and the environments'
baselines all use these. Lengths in m, angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Route", "Tank", "path_distance", "segment_frame", "wrap_angle"]

Point = tuple[float, float]


def wrap_angle(angle: Any) -> Any:
    """``angle`` (rad, a number or a numpy array) wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def segment_frame(p0: Point, p1: Point, x: float, y: float) -> tuple[float, float, float]:
    """(pi_p, along, cross) of the point (x, y) on the segment from ``p0`` to ``p1``: the
    path angle pi_p = atan2(y1 - y0, x1 - x0) (rad), the along-track distance from ``p0``
    (m, positive towards ``p1``) and the cross-track error (m, positive left of the
    segment)."""
    (x0, y0), (x1, y1) = p0, p1
    pi_p = math.atan2(y1 - y0, x1 - x0)
    c, s = math.cos(pi_p), math.sin(pi_p)
    return pi_p, (x - x0) * c + (y - y0) * s, -(x - x0) * s + (y - y0) * c


@dataclass(frozen=True)
class Route:
    """A path through ``points`` (the start, then the waypoints, m) with waypoint switching.

    Segment k runs from point k to point k + 1. The robot on segment k has reached waypoint
    k + 1 inside its circle of acceptance (radius ``acceptance``, m; Fossen 2021, ch. 12) or
    once its along-track distance passes the segment's end (so that a waypoint missed by more
    than the radius is not chased back). ``last_circle``: whether the last waypoint has a
    circle too (False: it is reached only by passing it, so the whole last segment is swum).
    """

    points: tuple[Point, ...]
    acceptance: float
    """Radius of the circles of acceptance, m."""
    last_circle: bool = False

    def __post_init__(self) -> None:
        if len(self.points) < 2:
            raise ValueError(f"waypoints: expected at least one waypoint after the start, "
                             f"got {len(self.points) - 1}")
        if not self.acceptance >= 0:
            raise ValueError(f"acceptance: expected a radius >= 0 m, got {self.acceptance!r}")

    @property
    def segments(self) -> int:
        """The number of segments (waypoints after the start)."""
        return len(self.points) - 1

    def frame(self, k: int, x: float, y: float) -> tuple[float, float, float]:
        """:func:`segment_frame` of (x, y) on segment k (the last one for k past it)."""
        k = min(k, self.segments - 1)
        return segment_frame(self.points[k], self.points[k + 1], x, y)

    def to_waypoint(self, k: int, x: float, y: float) -> float:
        """Distance from (x, y) to the end of segment k (the last one for k past it), m."""
        x1, y1 = self.points[min(k, self.segments - 1) + 1]
        return math.hypot(x1 - x, y1 - y)

    def reached(self, k: int, x: float, y: float) -> bool:
        """Whether the robot at (x, y) on segment k (< :attr:`segments`) has reached its end
        waypoint."""
        (x0, y0), (x1, y1) = self.points[k], self.points[k + 1]
        _, along, _ = segment_frame((x0, y0), (x1, y1), x, y)
        circle = self.last_circle or k + 1 < self.segments
        inside = circle and math.hypot(x1 - x, y1 - y) <= self.acceptance
        return inside or along >= math.hypot(x1 - x0, y1 - y0)

    def switch(self, k: int, x: float, y: float) -> int:
        """The active segment at (x, y) from segment k, after every switch the point makes
        (:attr:`segments` once the last waypoint is reached)."""
        while k < self.segments and self.reached(k, x, y):
            k += 1
        return k


def path_distance(x: np.ndarray, y: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance (m) of every point (x, y) from the polyline ``path`` ((n, 2), m): the nearest
    point of any of its segments."""
    px, py = np.asarray(x)[:, None], np.asarray(y)[:, None]
    a, b = path[:-1], path[1:]
    d = b - a
    length2 = np.maximum((d ** 2).sum(axis=1), 1e-300)
    s = np.clip(((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / length2, 0.0, 1.0)
    qx, qy = a[:, 0] + s * d[:, 0], a[:, 1] + s * d[:, 1]
    return np.sqrt((px - qx) ** 2 + (py - qy) ** 2).min(axis=1)


@dataclass(frozen=True)
class Tank:
    """The walls of a rectangular tank: x in ``x`` = (low, high) m, y in ``y`` = (low, high)
    m."""

    x: tuple[float, float]
    y: tuple[float, float]

    def __post_init__(self) -> None:
        for axis in ("x", "y"):
            low, high = getattr(self, axis)
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                raise ValueError(f"tank.{axis}: expected finite low < high, got [{low:g}, "
                                 f"{high:g}]")

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) m lies in the tank, at least ``margin`` m from every wall (the walls
        themselves count as inside)."""
        (x0, x1), (y0, y1) = self.x, self.y
        return x0 + margin <= x <= x1 - margin and y0 + margin <= y <= y1 - margin

    def draw(self, rng: np.random.Generator, margin: float = 0.0) -> Point:
        """A point (x, y) m drawn uniformly at least ``margin`` m from the walls (x first)."""
        (x0, x1), (y0, y1) = self.x, self.y
        return (float(rng.uniform(x0 + margin, x1 - margin)),
                float(rng.uniform(y0 + margin, y1 - margin)))

    def __str__(self) -> str:
        (x0, x1), (y0, y1) = self.x, self.y
        return f"x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}] m"
