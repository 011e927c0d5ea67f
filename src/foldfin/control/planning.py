"""Paths the robot can swim: planned from waypoints or lanes with its minimum turning radius.

* :func:`min_turning_radius` -- the robot's own minimum turning radius at its drive: the
  turning-mode run's circle fit (:func:`foldfin.metrics.performance.analyse`,
  ``turning_radius_m``), measured once per configuration;
* :func:`turn_curve` -- the steady curvature the robot swims at each turn command
  (measured); :func:`foldfin.control.rate_law.curve_command` inverts it (the command of a
  curvature);
* :func:`fillet` -- the polyline with every corner rounded by a circular arc of the turn
  radius, tangent to both segments (a corner whose arc does not fit its segments is
  refused);
* :func:`dubins` -- the shortest path of lines and arcs of one radius from one pose to
  another (L. E. Dubins, Amer. J. Math. 79(3), 1957; the six words LSL, RSR, LSR, RSL, RLR,
  LRL in the closed forms of A. M. Shkel and V. Lumelsky, Robotics and Autonomous Systems
  34, 2001); :func:`dubins_waypoints` through waypoint poses;
* :func:`lane_path` -- straight lanes joined by Dubins turns (a U-turn between lanes closer than
  the turning diameter, an S-turn for a lane change);
* :func:`fillet_radius` and :func:`looping_free` -- the ``"auto"`` radius brought down, never
  under the robot's own, where a corner has no room for its fillet or a Dubins join would
  loop (:func:`heading_span`);
* :func:`path_points` -- points along a planned path, to draw it;
* :class:`Guidance` and :func:`guidance_from_table` -- a COURSE.toml's ``[guidance]``
  section (:data:`GUIDANCE_TABLE`): the law, the path, the turn radius, the path's start.

Lengths in m, angles in rad.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.control.guidance import Arc, Line, Piece, PlannedPath, Route, Tank, wrap_angle
from foldfin.control.rate_law import rising_curve
from foldfin.formats.schema import Boolean, ListOf, Number, OneOf, Table, Text, fail
from foldfin.metrics.performance import analyse
from foldfin.simulation import simulate

__all__ = ["GUIDANCE_TABLE", "JOIN_RADII", "LAWS", "PATHS", "TURN_COMMANDS", "WALL_CLEARANCE",
           "Guidance", "dubins", "dubins_waypoints", "fillet", "fillet_radius",
           "guidance_from_table", "heading_span", "lane_path", "looping_free",
           "min_turning_radius", "path_points", "turn_curve"]

Point = tuple[float, float]
Pose = tuple[float, float, float]

LAWS = ("alos", "ilos")
"""The line-of-sight laws (:mod:`foldfin.control.los`)."""
PATHS = ("polyline", "fillet", "dubins")
"""How the path is made from the waypoints: the polyline itself, its corners rounded
(:func:`fillet`), or Dubins paths between waypoint poses (:func:`dubins_waypoints`)."""

TAU = 2.0 * math.pi


@functools.lru_cache(maxsize=32)
def min_turning_radius(config: Config) -> float:
    """The robot's minimum turning radius at the drive of ``config``, m: the circle fit of a
    turn-left run (one fin driven, the paper's turning mode) over its steady cycles, for 30 s
    or 20 stroke periods, whichever is longer, in still water (the robot's own radius: a
    current would carry the circle away). ValueError if the run never turns steadily."""
    duration = max(30.0, 20.0 * config.drive.period)
    turning = config.with_overrides({"drive.mode": "turn-left", "run.duration": duration,
                                     "run.sample_rate": 20.0, "current.kind": "none"})
    metrics = analyse(simulate(turning))
    radius = metrics.turning_radius_m
    if metrics.status != "ok" or radius is None or not math.isfinite(radius):
        raise ValueError(f"guidance.turn_radius_m: the turning run gave no radius "
                         f"({metrics.status}: {metrics.message}); give a number in m")
    return float(radius)


TURN_COMMANDS = (0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0)
"""The turn commands u at which :func:`turn_curve` measures the robot's curvature."""


@functools.lru_cache(maxsize=32)
def turn_curve(config: Config) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(u, kappa): the steady curvature kappa (1/m) the robot swims at each turn command u of
    :data:`TURN_COMMANDS` (the left fin's amplitude 1 - u, the right fin's 1: a left turn),
    up to the command of the tightest turn, so that kappa increases with u. Each from a run
    of 30 s from rest held at u, in still water: the mean yaw rate over the mean speed
    through the water of its last 15 s."""
    def curvature(record: Any) -> float:
        steady = record.time >= 15.0
        speed = float(np.mean(np.hypot(record["v_x"][steady], record["v_y"][steady])))
        return float(np.mean(record["omega_z"][steady])) / speed

    return rising_curve(config, TURN_COMMANDS, 30.0, curvature)


def _arc(x: float, y: float, heading: float, radius: float, turn: int,
         sweep: float) -> tuple[Arc, Pose]:
    """The arc from the pose (x, y, heading) turning ``turn`` (+1 left) through ``sweep``
    rad at ``radius`` m, and the pose at its end."""
    cx, cy = x - turn * radius * math.sin(heading), y + turn * radius * math.cos(heading)
    arc = Arc((cx, cy), radius, heading - turn * 0.5 * math.pi, sweep, turn)
    return arc, (*arc.end, heading + turn * sweep)


def fillet(points: Sequence[Point], radius: float) -> PlannedPath:
    """The polyline ``points`` (m) with each corner replaced by the arc of ``radius`` (m)
    tangent to its two segments (its tangent points R tan(|turn| / 2) from the corner).
    ValueError naming the waypoint where two arcs overlap on a segment, or an arc runs past
    the polyline's ends (a corner too sharp for its segments' lengths)."""
    pts = [(float(x), float(y)) for x, y in points]
    n = len(pts) - 1
    angles = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts, pts[1:])]
    lengths = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:])]
    turns = [0.0] + [wrap_angle(angles[i] - angles[i - 1]) for i in range(1, n)] + [0.0]
    tangents = [radius * math.tan(0.5 * abs(t)) if abs(t) < math.pi - 1e-6 else math.inf
                for t in turns]
    for j in range(n):
        if tangents[j] + tangents[j + 1] > lengths[j] * (1 + 1e-12):
            corner = j + 1 if tangents[j + 1] >= tangents[j] else j
            raise ValueError(
                f"guidance.path: the corner at waypoint {corner} turns "
                f"{math.degrees(abs(turns[corner])):.0f} deg: its arc of radius {radius:g} m "
                f"needs {tangents[corner]:.3g} m of each segment, and segment {j + 1} is "
                f"{lengths[j]:.3g} m long with {tangents[j] + tangents[j + 1]:.3g} m needed; "
                f"move the waypoints apart, or use path = \"dubins\" or lanes")
    pieces: list[Piece] = []
    marks: list[int] = []
    begin = pts[0]
    for i in range(1, n):
        if tangents[i] == 0.0:
            continue
        c, s = math.cos(angles[i - 1]), math.sin(angles[i - 1])
        a = (pts[i][0] - tangents[i] * c, pts[i][1] - tangents[i] * s)
        if math.hypot(a[0] - begin[0], a[1] - begin[1]) > 0:
            pieces.append(Line(begin, a))
            marks.append(i - 1)
        arc, _ = _arc(*a, angles[i - 1], radius, 1 if turns[i] > 0 else -1, abs(turns[i]))
        pieces.append(arc)
        marks.append(i)
        begin = arc.end
    pieces.append(Line(begin, pts[-1]))
    marks.append(n)
    return PlannedPath(tuple(pieces), tuple(marks))


def fillet_radius(points: Sequence[Point], radius: float, least: float) -> float:
    """The largest radius (m) up to ``radius`` with which every corner of the polyline
    ``points`` (m) has room for its fillet, but never under ``least`` (m): ``radius`` where it
    fits, else the room the tightest segment leaves (L / (tan(|a|/2) + tan(|b|/2)) for a
    segment of length L between corners turning a and b), else ``radius`` (and
    :func:`fillet` refuses it)."""
    pts = [(float(x), float(y)) for x, y in points]
    angles = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts, pts[1:])]
    lengths = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:])]
    turns = [0.0] + [wrap_angle(angles[i] - angles[i - 1]) for i in range(1, len(angles))] \
        + [0.0]
    room = radius
    for j, length in enumerate(lengths):
        need = math.tan(0.5 * abs(turns[j])) + math.tan(0.5 * abs(turns[j + 1]))
        if need > 0:
            room = min(room, length / need)
    return room if room >= least else radius


def _words(alpha: float, beta: float, d: float) -> list[tuple[str, tuple[float, float,
                                                                             float]]]:
    """The feasible Dubins words and their (t, p, q) in the normalised frame (radius 1, the
    goal on the x axis at distance d; alpha, beta the start and goal headings)."""
    sa, sb, ca, cb = math.sin(alpha), math.sin(beta), math.cos(alpha), math.cos(beta)
    cab = math.cos(alpha - beta)
    out = []
    p2 = 2 + d * d - 2 * cab + 2 * d * (sa - sb)
    if p2 >= 0:
        t1 = math.atan2(cb - ca, d + sa - sb)
        out.append(("LSL", ((t1 - alpha) % TAU, math.sqrt(p2), (beta - t1) % TAU)))
    p2 = 2 + d * d - 2 * cab + 2 * d * (sb - sa)
    if p2 >= 0:
        t1 = math.atan2(ca - cb, d - sa + sb)
        out.append(("RSR", ((alpha - t1) % TAU, math.sqrt(p2), (t1 - beta) % TAU)))
    p2 = -2 + d * d + 2 * cab + 2 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        t2 = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out.append(("LSR", ((t2 - alpha) % TAU, p, (t2 - beta) % TAU)))
    p2 = -2 + d * d + 2 * cab - 2 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        t2 = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out.append(("RSL", ((alpha - t2) % TAU, p, (beta - t2) % TAU)))
    c = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8
    if abs(c) <= 1:
        p = (TAU - math.acos(c)) % TAU
        t = (alpha - math.atan2(ca - cb, d - sa + sb) + 0.5 * p) % TAU
        out.append(("RLR", (t, p, (alpha - beta - t + p) % TAU)))
    c = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8
    if abs(c) <= 1:
        p = (TAU - math.acos(c)) % TAU
        t = (-alpha - math.atan2(ca - cb, d + sa - sb) + 0.5 * p) % TAU
        out.append(("LRL", (t, p, (beta - alpha - t + p) % TAU)))
    return out


def dubins(start: Pose, goal: Pose, radius: float) -> list[Piece]:
    """The shortest Dubins path (m, rad) from the pose ``start`` = (x, y, heading) to
    ``goal`` with arcs of ``radius`` (m): up to three pieces (pieces shorter than 1 um
    left out)."""
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    theta = math.atan2(dy, dx)
    d = math.hypot(dx, dy) / radius
    alpha, beta = (start[2] - theta) % TAU, (goal[2] - theta) % TAU
    word, lengths = min(_words(alpha, beta, d), key=lambda w: sum(w[1]))
    pieces: list[Piece] = []
    pose = (start[0], start[1], start[2])
    for letter, length in zip(word, lengths):
        if letter == "S":
            end = (pose[0] + length * radius * math.cos(pose[2]),
                   pose[1] + length * radius * math.sin(pose[2]))
            piece: Piece = Line(pose[:2], end)
            pose = (*end, pose[2])
        else:
            piece, pose = _arc(*pose, radius, 1 if letter == "L" else -1, length)
        if piece.length > 1e-6:
            pieces.append(piece)
    return pieces


def heading_span(pieces: Sequence[Piece]) -> float:
    """The range (rad) the heading sweeps along ``pieces``, from their first heading: a
    path spanning a full turn (2 pi) or more holds a loop."""
    heading, low, high = 0.0, 0.0, 0.0
    for piece in pieces:
        if isinstance(piece, Arc):
            heading += piece.turn * piece.sweep
            low, high = min(low, heading), max(high, heading)
    return high - low


JOIN_RADII = 20
"""The radii between the largest and the least that :func:`looping_free` tries."""
WALL_CLEARANCE = 0.1
"""How far inside the tank's walls a Dubins join must keep, m: the largest cross-track
error the examples swim (0.09-0.11 m)."""


def _swimmable(pieces: list[Piece], tank: Tank | None) -> bool:
    """Whether ``pieces`` hold no loop and, with a ``tank``, keep :data:`WALL_CLEARANCE`
    inside its walls."""
    if heading_span(pieces) >= TAU:
        return False
    if tank is None or not pieces:
        return True
    points = path_points(PlannedPath(tuple(pieces), (0,) * len(pieces)))
    return all(tank.contains(x, y, WALL_CLEARANCE) for x, y in points)


def looping_free(start: Pose, goal: Pose, radius: float, least: float | None,
                 tank: Tank | None = None) -> list[Piece]:
    """The Dubins path from ``start`` to ``goal`` at ``radius`` (m); where it holds a loop
    (:func:`heading_span` of a full turn) or comes within :data:`WALL_CLEARANCE` of the
    ``tank``'s walls, and ``least`` (m) is given, at the largest of :data:`JOIN_RADII` radii
    evenly from ``radius`` down to ``least`` where it does neither (at ``radius`` if there
    is none)."""
    pieces = dubins(start, goal, radius)
    if least is None or least >= radius or _swimmable(pieces, tank):
        return pieces
    for k in range(1, JOIN_RADII + 1):
        smaller = dubins(start, goal, radius - k * (radius - least) / JOIN_RADII)
        if _swimmable(smaller, tank):
            return smaller
    return pieces


def _joined(parts: Sequence[list[Piece]]) -> PlannedPath:
    """The path of ``parts`` in order, each part ending at a waypoint."""
    pieces: list[Piece] = []
    marks: list[int] = []
    for k, part in enumerate(parts, 1):
        pieces.extend(part)
        marks.extend([k - 1] * (len(part) - 1) + [k] if part else [])
    return PlannedPath(tuple(pieces), tuple(marks))


def dubins_waypoints(points: Sequence[Point], radius: float, least: float | None = None,
                     tank: Tank | None = None) -> PlannedPath:
    """Dubins paths of ``radius`` (m) through the poses of ``points`` (m): at each inner
    waypoint the heading bisects its two segments' directions; at the first and last point
    it is the first and last segment's direction. With ``least`` (m), a join that would loop
    or leave the ``tank`` takes a smaller radius, down to ``least`` (:func:`looping_free`)."""
    pts = [(float(x), float(y)) for x, y in points]
    angles = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts, pts[1:])]
    headings = [angles[0]] + [angles[i - 1] + 0.5 * wrap_angle(angles[i] - angles[i - 1])
                              for i in range(1, len(angles))] + [angles[-1]]
    poses = [(*p, h) for p, h in zip(pts, headings)]
    return _joined([looping_free(a, b, radius, least, tank) for a, b in zip(poses, poses[1:])])


def lane_path(lane_list: Sequence[tuple[Point, Point]], radius: float,
              least: float | None = None, tank: Tank | None = None) -> PlannedPath:
    """The straight lanes of ``lane_list`` (each (start, end), m) swum in order, each lane's
    end joined to the next lane's start by the Dubins path of ``radius`` (m) between their
    poses; with ``least`` (m), a join that would loop or leave the ``tank`` takes a smaller
    radius, down to ``least`` (:func:`looping_free`). The waypoints are the lanes' ends and
    starts after the first start."""
    parts: list[list[Piece]] = []
    for k, (a, b) in enumerate(lane_list):
        if k:
            pa, pb = lane_list[k - 1]
            before = math.atan2(pb[1] - pa[1], pb[0] - pa[0])
            after = math.atan2(b[1] - a[1], b[0] - a[0])
            parts.append(looping_free((*pb, before), (*a, after), radius, least,
                                      tank))
        parts.append([Line(tuple(map(float, a)), tuple(map(float, b)))])
    return _joined(parts)


def path_points(path: PlannedPath, spacing: float = 0.01) -> np.ndarray:
    """Points (n x 2, m) along ``path`` in order: each line's two ends, each arc's points at
    most ``spacing`` m apart along it (its ends included)."""
    if not spacing > 0:
        raise ValueError(f"spacing: expected a number > 0 (m), got {spacing!r}")
    points: list[Point] = []
    for piece in path.pieces:
        if isinstance(piece, Line):
            points.extend((piece.start, piece.end))
        else:
            n = max(2, math.ceil(piece.length / spacing) + 1)
            points.extend(piece.point(piece.phase + piece.turn * a)
                          for a in np.linspace(0.0, piece.sweep, n))
    return np.array(points, dtype=float)


@dataclass(frozen=True)
class Guidance:
    """How a path course is guided (a COURSE.toml's ``[guidance]``).

    ``law``: :data:`LAWS`; ``integral_gain``: sigma of the integral law, 1/s. ``path``:
    :data:`PATHS`. ``turn_radius_m``: the planned arcs' radius, m, or None (``"auto"``):
    ``turn_margin`` times :func:`min_turning_radius`. ``path_start``: the path's first point
    (m), or None: the robot's start. ``lanes``: straight lanes ((start, end) pairs, m) joined
    by Dubins turns, in place of waypoints (a ``line`` is one lane). ``feedforward``: whether
    the heading loop gets the arcs' turn rate and turn command ahead of the error, taken
    ``preview_m`` (m) ahead of the robot's projection on the path."""

    law: str = "alos"
    integral_gain: float = 0.05
    path: str = "polyline"
    turn_radius_m: float | None = None
    turn_margin: float = 1.5
    path_start: Point | None = None
    lanes: tuple[tuple[Point, Point], ...] = ()
    feedforward: bool = True
    preview_m: float = 0.2
    tank: Tank | None = None

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise ValueError(f"guidance.law: expected one of {', '.join(LAWS)}, got "
                             f"{self.law!r}")
        if self.path not in PATHS:
            raise ValueError(f"guidance.path: expected one of {', '.join(PATHS)}, got "
                             f"{self.path!r}")
        if not self.integral_gain >= 0:
            raise ValueError(f"guidance.integral_gain: expected a number >= 0 (1/s), got "
                             f"{self.integral_gain!r}")
        if self.turn_radius_m is not None and not self.turn_radius_m > 0:
            raise ValueError(f"guidance.turn_radius_m: expected a number > 0 (m) or "
                             f"\"auto\", got {self.turn_radius_m!r}")
        if not self.preview_m >= 0:
            raise ValueError(f"guidance.preview_m: expected a number >= 0 (m), got "
                             f"{self.preview_m!r}")
        if not self.turn_margin >= 1:
            raise ValueError(f"guidance.turn_margin: expected a number >= 1, got "
                             f"{self.turn_margin!r}")

    @property
    def planned(self) -> bool:
        """Whether the path has arcs (a fillet, Dubins or lane path)."""
        return self.path != "polyline" or bool(self.lanes)

    @property
    def waypoints(self) -> tuple[Point, ...]:
        """The waypoints of a lane course: every lane's start and end after the first
        start (none without lanes)."""
        flat = [p for lane in self.lanes for p in lane]
        return tuple(flat[1:])

    def start(self, robot: Point) -> Point:
        """The path's first point: ``path_start``, the first lane's start, or ``robot``."""
        if self.lanes:
            return self.lanes[0][0]
        return self.path_start if self.path_start is not None else robot

    def radius(self, config: Config) -> float:
        """The planned arcs' radius, m."""
        if self.turn_radius_m is not None:
            return self.turn_radius_m
        return self.turn_margin * min_turning_radius(config)

    def route(self, config: Config, robot: Point, waypoints: Sequence[Point],
              acceptance: float) -> Route | PlannedPath:
        """The path to follow from the robot's start ``robot`` through ``waypoints`` (m):
        the polyline (:class:`Route`, circles of acceptance of radius ``acceptance`` m) or
        the planned path."""
        points = (tuple(map(float, self.start(robot))),) + tuple(
            (float(x), float(y)) for x, y in waypoints)
        if not self.planned:
            return Route(points, acceptance)
        radius = self.radius(config)
        least = min_turning_radius(config) if self.turn_radius_m is None else None
        if self.lanes:
            return lane_path(self.lanes, radius, least, self.tank)
        if self.path == "fillet":
            return fillet(points, radius if least is None
                          else fillet_radius(points, radius, least))
        return dubins_waypoints(points, radius, least, self.tank)


_POINT = ListOf(Number(unit="m"), min_len=2, max_len=2, what="a pair [x, y] of numbers (m)")
_LANE = ListOf(_POINT, min_len=2, max_len=2, what="a lane [[x0, y0], [x1, y1]] (m)")

GUIDANCE_TABLE = Table({
    "law": Text(choices=LAWS),
    "integral_gain": Number(low=0.0, unit="1/s"),
    "path": Text(choices=PATHS),
    "turn_radius_m": OneOf((Number(low=0.0, low_open=True, unit="m"),
                            Text(choices=("auto",)))),
    "turn_margin": Number(low=1.0),
    "path_start": _POINT,
    "line": _LANE,
    "lanes": ListOf(_LANE, min_len=1, max_len=100, what="a list of 1 to 100 lanes"),
    "feedforward": Boolean(),
    "preview_m": Number(low=0.0, unit="m"),
})
"""The keys of a COURSE.toml's ``[guidance]`` section (docs/control.md, "Guidance the robot
can follow")."""


def guidance_from_table(table: dict[str, Any], where: str,
                        tank: Tank | None = None) -> Guidance:
    """The :class:`Guidance` of a validated ``[guidance]`` table (:data:`GUIDANCE_TABLE`) in
    the course's ``tank`` (or None); ``where`` (the file's name) starts every message.
    One-line ValueError naming the field."""
    if "line" in table and "lanes" in table:
        raise fail(where, "guidance.line", "give a line or lanes, not both")
    if ("line" in table or "lanes" in table) and "path_start" in table:
        raise fail(where, "guidance.path_start", "a line or lanes start where they start: "
                   "give no path_start with them")
    lane_list = [table["line"]] if "line" in table else table.get("lanes", [])
    radius = table.get("turn_radius_m", "auto")
    try:
        return Guidance(
            law=table.get("law", "alos"), integral_gain=table.get("integral_gain", 0.05),
            path=table.get("path", "polyline"),
            turn_radius_m=None if radius == "auto" else radius,
            turn_margin=table.get("turn_margin", 1.5),
            path_start=tuple(table["path_start"]) if "path_start" in table else None,
            lanes=tuple((tuple(a), tuple(b)) for a, b in lane_list),
            feedforward=table.get("feedforward", True),
            preview_m=table.get("preview_m", 0.2), tank=tank)
    except ValueError as exc:
        raise fail(where, "", str(exc)) from None
