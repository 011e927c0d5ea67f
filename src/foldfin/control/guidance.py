"""Guidance: where the robot should go, kept apart from how a controller gets it there (the
split of Fossen's PythonVehicleSimulator, ``lib/gnc.py`` ``ssa`` and ``guidance.py``).

* :func:`wrap_angle` -- an angle into [-pi, pi), rad;
* :func:`segment_frame` -- the path angle and the along- and cross-track distances of a point
  from one segment;
* :class:`Route` -- a polyline of waypoints and its waypoint switching (circle of acceptance,
  or the segment's end passed);
* :func:`path_distance` -- the distance of points from a polyline (the nearest point of any
  segment);
* :class:`Line`, :class:`Arc` and :class:`PlannedPath` -- a planned path of line and arc
  pieces (:mod:`foldfin.control.planning` plans them), with the same frame (path angle,
  along- and cross-track distances) on every piece and switching at each piece's end;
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

__all__ = ["Arc", "Line", "Piece", "PlannedPath", "Route", "Tank", "path_distance",
           "segment_frame", "wrap_angle"]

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

    def curvature(self, k: int, along: float = 0.0, ahead: float = 0.0) -> float:
        """Signed curvature (1/m) of the path ahead of segment k: 0, every segment is
        straight."""
        return 0.0

    def waypoints_reached(self, k: int) -> int:
        """The waypoints reached on segment k: k."""
        return k

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:func:`path_distance` of the points (x, y) from the polyline, m."""
        return path_distance(x, y, np.array(self.points))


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
class Line:
    """A straight piece of a planned path, from ``start`` to ``end`` (m)."""

    start: Point
    end: Point

    @property
    def length(self) -> float:
        """Length, m."""
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def curvature(self) -> float:
        """Signed curvature, 1/m: 0, straight."""
        return 0.0

    def frame(self, x: float, y: float) -> tuple[float, float, float]:
        """(pi_p, along, cross) of (x, y): :func:`segment_frame` of the line."""
        return segment_frame(self.start, self.end, x, y)

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance (m) of the points (x, y) from the piece."""
        return path_distance(x, y, np.array([self.start, self.end]))


@dataclass(frozen=True)
class Arc:
    """A circular piece of a planned path: centre ``centre`` (m), radius ``radius`` (m), from
    the polar angle ``phase`` (rad, of its start point seen from the centre) through the
    angle ``sweep`` (rad, > 0, < 2 pi), counter-clockwise for ``turn`` = +1 (a left turn) and
    clockwise for -1.

    The frame of a point at polar angle phi and distance r from the centre: along-track
    distance R turn (phi - phase) (the angle wrapped to within pi of the arc's middle),
    cross-track error turn (R - r) (positive: left of the direction of travel), path angle
    phi + turn pi / 2 (the tangent at the point's projection)."""

    centre: Point
    radius: float
    phase: float
    sweep: float
    turn: int

    def __post_init__(self) -> None:
        if not (self.radius > 0 and math.isfinite(self.radius)):
            raise ValueError(f"arc.radius: expected a radius > 0 m, got {self.radius!r}")
        if not 0 <= self.sweep < 2 * math.pi:
            raise ValueError(f"arc.sweep: expected an angle in [0, 2 pi) rad, got "
                             f"{self.sweep!r}")
        if self.turn not in (-1, 1):
            raise ValueError(f"arc.turn: expected +1 (left) or -1 (right), got {self.turn!r}")

    @property
    def length(self) -> float:
        """Length, m."""
        return self.radius * self.sweep

    @property
    def curvature(self) -> float:
        """Signed curvature turn / R, 1/m (positive: turning left)."""
        return self.turn / self.radius

    def point(self, angle: float) -> Point:
        """The point of the circle at the polar angle ``angle`` (rad), m."""
        return (self.centre[0] + self.radius * math.cos(angle),
                self.centre[1] + self.radius * math.sin(angle))

    @property
    def start(self) -> Point:
        """The first point, m."""
        return self.point(self.phase)

    @property
    def end(self) -> Point:
        """The last point, m."""
        return self.point(self.phase + self.turn * self.sweep)

    def frame(self, x: float, y: float) -> tuple[float, float, float]:
        """(pi_p, along, cross) of (x, y) on the arc (see the class)."""
        dx, dy = x - self.centre[0], y - self.centre[1]
        phi = math.atan2(dy, dx)
        half = 0.5 * self.sweep
        progress = wrap_angle(self.turn * (phi - self.phase) - half) + half
        return (phi + self.turn * 0.5 * math.pi, self.radius * progress,
                self.turn * (self.radius - math.hypot(dx, dy)))

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance (m) of the points (x, y) from the arc: from the circle where the point's
        polar angle lies within the arc, else from the nearer end."""
        dx, dy = np.asarray(x) - self.centre[0], np.asarray(y) - self.centre[1]
        half = 0.5 * self.sweep
        progress = wrap_angle(self.turn * (np.arctan2(dy, dx) - self.phase) - half) + half
        (x0, y0), (x1, y1) = self.start, self.end
        ends = np.minimum(np.hypot(x - x0, y - y0), np.hypot(x - x1, y - y1))
        inside = (progress >= 0) & (progress <= self.sweep)
        return np.where(inside, np.abs(np.hypot(dx, dy) - self.radius), ends)


Piece = Line | Arc


@dataclass(frozen=True)
class PlannedPath:
    """A planned path: ``pieces`` (lines and arcs, each starting where the one before ends),
    followed in order. The robot on piece k moves to piece k + 1 once its along-track
    distance passes the piece's end (the pieces join tangentially, so no circle of
    acceptance is needed). ``marks[k]``: the waypoints reached once piece k is done."""

    pieces: tuple[Piece, ...]
    marks: tuple[int, ...]

    def __post_init__(self) -> None:
        if not self.pieces:
            raise ValueError("path.pieces: expected at least one piece, got none")
        if len(self.marks) != len(self.pieces):
            raise ValueError(f"path.marks: expected one per piece ({len(self.pieces)}), got "
                             f"{len(self.marks)}")

    @property
    def segments(self) -> int:
        """The number of pieces."""
        return len(self.pieces)

    def frame(self, k: int, x: float, y: float) -> tuple[float, float, float]:
        """(pi_p, along, cross) of (x, y) on piece k (the last one for k past it)."""
        return self.pieces[min(k, self.segments - 1)].frame(x, y)

    def curvature(self, k: int, along: float = 0.0, ahead: float = 0.0) -> float:
        """Signed curvature (1/m) of the path ``ahead`` m past the along-track distance
        ``along`` (m) on piece k (the last piece for k or the point past it)."""
        k = min(k, self.segments - 1)
        along += ahead
        while k + 1 < self.segments and along > self.pieces[k].length:
            along -= self.pieces[k].length
            k += 1
        return self.pieces[k].curvature

    def switch(self, k: int, x: float, y: float) -> int:
        """The active piece at (x, y) from piece k, after every switch the point makes
        (:attr:`segments` once the end of the last piece is passed)."""
        while k < self.segments and self.pieces[k].frame(x, y)[1] >= self.pieces[k].length:
            k += 1
        return k

    def waypoints_reached(self, k: int) -> int:
        """The waypoints reached on piece k (all of them past the last piece)."""
        return self.marks[k - 1] if k > 0 else 0

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance (m) of the points (x, y) from the path (the nearest piece)."""
        return np.min([piece.distance(x, y) for piece in self.pieces], axis=0)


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
