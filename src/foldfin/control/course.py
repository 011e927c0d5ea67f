"""A course (``COURSE.toml``): the robot, its start pose, the tank, waypoints or a heading
schedule, the controller and its gains, and the time limit (the task of a closed loop).

Format (``docs/control.md``)::

    title = "1.5 m square in a 3 m x 2 m tank"
    preset = "paper"
    fin = "T2"
    config = "tuned_config.toml"   # optional: a configuration file (relative path), e.g. the
                                   # fin foldfin tune co-designed
    time_limit = 150.0          # s

    [fixed]                     # any configuration field, section.field = value
    run.sample_rate = 50.0

    [start]
    x = 0.75                    # m
    y = 0.25                    # m
    heading_deg = 0.0

    [current]                   # optional: the water current (docs/model.md, "Currents")
    kind = "uniform"
    speed = 0.05                # m/s
    direction = 1.5708          # rad

    [tank]                      # optional: the walls, x in [0, 3] m and y in [0, 2] m
    x = [0.0, 3.0]
    y = [0.0, 2.0]

    waypoints = [[2.25, 0.25], [2.25, 1.75], [0.75, 1.75], [0.75, 0.25]]   # m
    # or: headings = [[0.0, 0.0], [5.0, 45.0]]   # (from time s, heading deg)
    # or waypoints with depths (m, the six-DOF robot): [[2.25, 0.25, 0.3], ...]
    # or one table per waypoint, in order (the same course, bitwise):
    # [[waypoint]]
    # x = 2.25                  # m
    # y = 0.25                  # m
    # depth = 0.3               # m below the surface (optional: every waypoint or none)

    [depth]                     # optional: depth control (the six-DOF robot; control/depth.py)
    actuator = "slider"         # slider, tilt or both
    schedule = [[0.0, 0.1], [5.0, 0.4]]   # (from time s, depth m); or waypoint depths
    max_pitch_deg = 20.0        # deg
    gains_file = "tuned_depth.toml"   # optional: the depth gains foldfin tune wrote
    [depth.gains]               # control.depth.DEPTH_GAINS, over the gains file's
    kz = 3.0

    [controller]
    name = "alos"               # open-loop, heading-pid, alos
    gains_file = "tuned.toml"   # optional: gains written by foldfin tune (relative path)
    control_period = 0.1        # s
    apply = "immediate"         # or "stroke"
    # heading-pid only (docs/control.md, "The heading loop across the range"):
    # filter = "stroke-mean", half_turn = "hysteresis", schedule = "auto", law = "rate"

    [controller.gains]          # over the gains file's
    kp = 2.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foldfin.config.files import read_base, read_study
from foldfin.config.params import Config
from foldfin.control.controllers import (
    ALOS,
    CONTROLLERS,
    HEADING_OPTIONS,
    Controller,
    make_controller,
)
from foldfin.control.depth import DEPTH_ACTUATORS, DepthController, DepthSpec
from foldfin.control.gains_file import course_gains
from foldfin.control.guidance import Tank
from foldfin.control.navigation import (
    NAVIGATION_TABLE,
    VERTICAL_SENSORS,
    NavigationSpec,
    navigation_from_table,
)
from foldfin.control.planning import GUIDANCE_TABLE, Guidance, guidance_from_table
from foldfin.control.schedule import SCHEDULES, scheduled_controller
from foldfin.formats.schema import (
    Anything,
    ListOf,
    Number,
    Table,
    TableList,
    Text,
    fail,
    validate,
)
from foldfin.model.command import APPLY
from foldfin.model.scenario import STROKE_TOLERANCE, check_size

__all__ = ["COURSE_FILE", "MAX_ANGLE_DEG", "MAX_POINTS", "Course", "load_course",
           "course_from_dict"]

MAX_POINTS = 1000
"""The most waypoints, or heading-schedule entries, a course may list: a tank course has a few
dozen; a thousand is more than any tank holds at the robot's turning radius."""

MAX_ANGLE_DEG = 1440.0
"""The largest magnitude of a heading a course may give, deg (four turns: a heading schedule
may wind up, but not without bound)."""

_ANGLE = Number(low=-MAX_ANGLE_DEG, high=MAX_ANGLE_DEG, unit="deg")
_POINT = ListOf(Number(), min_len=2, max_len=3,
                what="a pair [x, y] or a triple [x, y, depth] of numbers (m)")
_INTERVAL = ListOf(Number(), min_len=2, max_len=2, what="a pair [low, high] of numbers (m)")

COURSE_FILE = Table({
    "title": Text(), "preset": Text(what="a preset name"), "fin": Text(what="a fin type"),
    "config": Text(what="a path to a configuration file"),
    "time_limit": Number(low=0.0, low_open=True, unit="s"),
    "fixed": Table(extra=Anything(), what="a table of section.field = value"),
    "current": Table(extra=Anything(), what="a table of the configuration's current fields"),
    "start": Table({"x": Number(unit="m"), "y": Number(unit="m"),
                    "heading_deg": _ANGLE,
                    "depth": Number(low=0.0, low_open=True, unit="m")}),
    "tank": Table({"x": _INTERVAL, "y": _INTERVAL}, required=("x", "y")),
    "waypoints": ListOf(_POINT, min_len=2, max_len=MAX_POINTS,
                        what=f"a list of 2 to {MAX_POINTS} [x, y] pairs or [x, y, depth] "
                        f"triples (m)"),
    "waypoint": TableList(Table({"x": Number(unit="m"), "y": Number(unit="m"),
                                 "depth": Number(unit="m")}, required=("x", "y")),
                          min_len=2),
    "headings": ListOf(ListOf(Number(), min_len=2, max_len=2,
                              what="a pair [time s, heading deg]"), min_len=1,
                       max_len=MAX_POINTS,
                       what=f"a list of 1 to {MAX_POINTS} [time s, heading deg] pairs"),
    "guidance": GUIDANCE_TABLE,
    "controller": Table({
        "name": Text(choices=tuple(CONTROLLERS)),
        "control_period": Number(low=0.0, low_open=True, unit="s"),
        "apply": Text(choices=APPLY),
        "gains": Table(extra=Anything(), what="a table of gain = value"),
        **{key: Text(choices=values) for key, values in HEADING_OPTIONS.items()},
        "schedule": Text(choices=SCHEDULES),
        "gains_file": Text(what="a path to a gains file"),
    }, required=("name",)),
    "navigation": NAVIGATION_TABLE,
    "depth": Table({
        "actuator": Text(choices=DEPTH_ACTUATORS),
        "max_pitch_deg": Number(low=0.0, high=90.0, low_open=True, high_open=True,
                                unit="deg"),
        "schedule": ListOf(ListOf(Number(), min_len=2, max_len=2,
                                  what="a pair [time s, depth m]"), min_len=1,
                           max_len=MAX_POINTS,
                           what=f"a list of 1 to {MAX_POINTS} [time s, depth m] pairs"),
        "gains": Table(extra=Anything(), what="a table of gain = value"),
        "gains_file": Text(what="a path to a gains file of the depth loop"),
    }),
}, required=("time_limit", "controller"))
"""Every key of a COURSE.toml, typed (see the module's docstring)."""


@dataclass(frozen=True)
class Course:
    """A closed-loop task: a configuration, where the robot starts, what it must do, with
    which controller, for how long."""

    title: str
    config: Config
    time_limit: float
    """Simulated time at most, s."""
    controller: str
    """Name in :data:`foldfin.control.controllers.CONTROLLERS`."""
    gains: dict[str, float] = field(default_factory=dict)
    control_period: float | None = None
    """s; None: the controller's default."""
    apply: str | None = None
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """(x m, y m, heading rad)."""
    tank: Tank | None = None
    """The walls, or None: no walls."""
    waypoints: tuple[tuple[float, float], ...] = ()
    """(x, y) m, visited in order after the start."""
    headings: tuple[tuple[float, float], ...] = ()
    """(from time s, heading rad): the heading schedule."""
    navigation: NavigationSpec | None = None
    """The sensors and the estimator the controller reads, or None: the truth."""
    guidance: Guidance = Guidance()
    """How a path is planned and followed (:mod:`foldfin.control.planning`)."""
    options: dict[str, str] = field(default_factory=dict)
    """The heading loop's options (:data:`foldfin.control.controllers.HEADING_OPTIONS`)."""
    depth: DepthSpec | None = None
    """The depth task (the six-DOF robot), or None: the plane."""

    @property
    def kind(self) -> str:
        """``"path"`` (waypoints) or ``"heading"`` (a schedule, or neither)."""
        return "path" if self.waypoints else "heading"

    def make_controller(self) -> Controller:
        """A fresh controller of this course."""
        schedule = self.headings or ((0.0, self.start[2]),)
        return make_controller(self.controller, self.config, self.gains,
                               control_period=self.control_period, apply=self.apply,
                               schedule=schedule, waypoints=self.waypoints,
                               start=self.start[:2], plan=self.guidance,
                               options=self.options)

    def make_depth_controller(self, control_period: float) -> DepthController | None:
        """A fresh depth loop of this course deciding every ``control_period`` s (None
        without a depth task); its line of sight switches segments as the horizontal
        controller's circle of acceptance does."""
        if self.depth is None:
            return None
        acceptance = self.gains.get("acceptance", ALOS.GAINS["acceptance"])
        return DepthController(self.depth, self.config, control_period,
                               points=(self.start[:2], *self.waypoints),
                               acceptance=acceptance)

    def inside(self, x: float, y: float) -> bool:
        """Whether (x, y) m lies in the tank (always, without one)."""
        return self.tank is None or self.tank.contains(x, y)


def course_from_dict(document: dict[str, Any], where: str, folder: Path | None = None
                     ) -> Course:
    """The course of a parsed COURSE.toml; ``where`` (the file's name) starts every message;
    ``folder`` resolves a relative ``config`` and ``controller.gains_file``. Raises
    ValueError with one line naming the field."""
    doc = _waypoint_lists(validate(COURSE_FILE, document, where), where)
    points = "waypoint" if "waypoint" in document else "waypoints"
    if "waypoints" in doc and "headings" in doc:
        raise fail(where, "headings", f"give {points} or headings, not both")
    base = read_base(doc, where, folder)
    config = base.fixed_config
    if "current" in doc:  # [current]: the configuration's current.* fields
        try:
            config = config.replace_nested({"current": doc["current"]})
        except ValueError as exc:
            raise fail(where, "", str(exc)) from None
    start_doc = doc.get("start", {})
    start = (start_doc.get("x", 0.0), start_doc.get("y", 0.0),
             math.radians(start_doc.get("heading_deg", 0.0)))
    tank = None
    if "tank" in doc:
        try:
            tank = Tank(tuple(doc["tank"]["x"]), tuple(doc["tank"]["y"]))
        except ValueError as exc:
            raise fail(where, "", str(exc)) from None
    guidance = guidance_from_table(doc.get("guidance", {}), where, tank)
    depth, config = _depth_task(doc, config, where, points, folder)
    given = {**doc["controller"], "gains": {**course_gains(doc["controller"], where, folder),
                                            **doc["controller"].get("gains", {})}}
    ctl = scheduled_controller(given, base.fin, config, where)
    course = Course(
        title=doc.get("title", Path(where).stem), config=config, guidance=guidance,
        time_limit=doc["time_limit"], controller=ctl["name"],
        gains=dict(ctl["gains"]),
        control_period=ctl.get("control_period"), apply=ctl.get("apply"), start=start,
        tank=tank,
        waypoints=tuple(tuple(p[:2]) for p in doc.get("waypoints", ())) or guidance.waypoints,
        depth=depth,
        options={k: ctl[k] for k in HEADING_OPTIONS if k in ctl},
        headings=tuple((t, math.radians(h)) for t, h in doc.get("headings", ())),
        navigation=navigation_from_table(doc["navigation"], where)
        if "navigation" in doc else None)
    if course.navigation is not None and depth is not None:
        try:
            course.navigation.check_mounts(config)
        except ValueError as exc:
            raise fail(where, "navigation", str(exc)) from None
    if not course.inside(*start[:2]):
        raise fail(where, "start", f"({start[0]:g}, {start[1]:g}) m lies outside the tank "
                   f"{tank}")
    previous = start[:2]
    for k, (x, y) in enumerate(course.waypoints, 1):
        if not course.inside(x, y):
            raise fail(where, f"{points}[{k}]", f"({x:g}, {y:g}) m lies outside the tank "
                       f"{tank}")
        if (x, y) == previous:
            raise fail(where, f"{points}[{k}]", f"({x:g}, {y:g}) m repeats the point before "
                       f"it (the {'start' if k == 1 else f'waypoint {k - 1}'}): a segment "
                       f"needs two distinct ends")
        previous = (x, y)
    _check_headings(doc.get("headings", ()), course.time_limit, where)
    period = course.control_period
    if period is not None and period < config.solver.dt:
        raise fail(where, "controller.control_period",
                   f"{period:g} s is shorter than the integrator's step solver.dt = "
                   f"{config.solver.dt:g} s")
    if period is not None and course.apply == "stroke" and course.controller != "open-loop":
        ratio = config.drive.period / period
        if abs(ratio - round(ratio)) > STROKE_TOLERANCE * ratio:
            raise fail(where, "controller.control_period",
                       f"with apply = \"stroke\" it must divide the stroke period "
                       f"(T = {config.drive.period:.6g} s) so that a decision falls on every "
                       f"stroke boundary, got {period:g} s")
    if course.controller == "alos" and not course.waypoints:
        raise fail(where, "waypoints", "missing; the alos controller follows waypoints: "
                   "expected a list of at least two [x, y] pairs (m)")
    if course.controller == "heading-pid" and course.waypoints:
        raise fail(where, "controller.name", "heading-pid follows a heading schedule "
                   "(headings); a course with waypoints needs alos")
    try:
        check_size(config.with_overrides({"run.duration": course.time_limit}))
    except ValueError as exc:
        raise fail(where, "time_limit", str(exc)) from None
    try:
        controller = course.make_controller()
        course.make_depth_controller(controller.control_period)
    except ValueError as exc:
        raise fail(where, "", str(exc)) from None
    if controller.control_period > course.time_limit:
        given = "" if period is not None else f" (the {course.controller} controller's default)"
        raise fail(where, "controller.control_period",
                   f"{controller.control_period:g} s{given} is longer than the course's "
                   f"time_limit = {course.time_limit:g} s: one decision would hold for the "
                   f"whole run")
    return course


def _waypoint_lists(doc: dict[str, Any], where: str) -> dict[str, Any]:
    """``doc`` (validated) with its ``[[waypoint]]`` tables as the ``waypoints`` list they
    stand for (``[x, y]`` or ``[x, y, depth]`` each, in order): one course, whichever form
    the file wrote."""
    if "waypoint" not in doc:
        return doc
    if "waypoints" in doc:
        raise fail(where, "waypoint", "give waypoints or [[waypoint]] tables, not both")
    tables = doc.pop("waypoint")
    if len(tables) > MAX_POINTS:
        raise fail(where, "waypoint", f"expected at most {MAX_POINTS} tables, got "
                   f"{len(tables)}")
    return {**doc, "waypoints": [[w["x"], w["y"], *([w["depth"]] if "depth" in w else [])]
                                 for w in tables]}


def _depth_task(doc: dict[str, Any], config: Config, where: str, points_key: str = "waypoints",
                folder: Path | None = None) -> tuple[DepthSpec | None, Config]:
    """The course's depth task (``[depth]``, waypoint depths, ``start.depth``) and the
    configuration it runs: the six-DOF robot (``body3d.dynamics = "six-dof"``) starting at
    ``start.depth``; (None, ``config``) for a planar course. ``points_key`` names the
    waypoints in messages (``waypoint`` for the tables' form); ``folder`` resolves a relative
    ``depth.gains_file``."""
    table = doc.get("depth")
    points = doc.get("waypoints", ())
    given = {len(p) for p in points}
    if len(given) > 1:
        k = next(k for k, p in enumerate(points, 1) if len(p) != len(points[0]))
        raise fail(where, f"{points_key}[{k}]", "give a depth for every waypoint or for none")
    depths = tuple(p[2] for p in points) if given == {3} else ()
    start_depth = doc.get("start", {}).get("depth")
    if table is None and not depths:
        if start_depth is not None:
            raise fail(where, "start.depth", "a depth needs a depth task: a [depth] section "
                       "or waypoints with depths")
        for name in VERTICAL_SENSORS:
            if name in doc.get("navigation", {}):
                raise fail(where, f"navigation.{name}", "the six-DOF robot's sensor needs a "
                           "depth task: a [depth] section or waypoints with depths")
        return None, config
    table = table or {}
    if depths and "schedule" in table:
        raise fail(where, "depth.schedule", "give a schedule or waypoint depths, not both")
    if not depths and "schedule" not in table:
        raise fail(where, "depth.schedule", "missing: expected a list of [time s, depth m] "
                   "pairs, or waypoints with depths")
    try:
        config = config.with_overrides({"body3d.dynamics": "six-dof"})
        if start_depth is not None:
            config = config.with_overrides({"body3d.start_depth": start_depth})
    except ValueError as exc:
        raise fail(where, "start.depth", str(exc)) from None
    floor = config.body3d.tank_depth
    schedule = tuple((t, d) for t, d in table.get("schedule", ()))
    last = -math.inf
    for k, (t, _) in enumerate(schedule, 1):
        if not 0.0 <= t < doc["time_limit"]:
            raise fail(where, f"depth.schedule[{k}]", f"time {t:g} s lies outside "
                       f"[0, time_limit = {doc['time_limit']:g}) s")
        if t <= last:
            raise fail(where, f"depth.schedule[{k}]", f"time {t:g} s does not follow the "
                       f"time before it ({last:g} s): times must increase")
        last = t
    named = [(f"depth.schedule[{k}]", d) for k, (_, d) in enumerate(schedule, 1)]
    named += [(f"{points_key}[{k}]", d) for k, d in enumerate(depths, 1)]
    for name, d in named:
        if not 0.0 < d < floor:
            raise fail(where, name, f"depth {d:g} m lies outside the water (0, "
                       f"body3d.tank_depth = {floor:g}) m")
    filed = course_gains(table, where, folder, "depth")  # its messages name the field
    try:
        spec = DepthSpec(actuator=table.get("actuator", "slider"),
                         gains={**filed, **table.get("gains", {})},
                         max_pitch_deg=table.get("max_pitch_deg", 20.0), schedule=schedule,
                         depths=(config.body3d.start_depth, *depths) if depths else ())
    except ValueError as exc:
        raise fail(where, "", str(exc)) from None
    return spec, config


def _check_headings(headings, time_limit: float, where: str) -> None:
    """Refuse a heading schedule (the file's [time s, heading deg] pairs) whose times are
    negative, not strictly increasing or not before ``time_limit`` s, or whose headings lie
    beyond +-:data:`MAX_ANGLE_DEG`."""
    last = -math.inf
    for k, (t, heading) in enumerate(headings, 1):
        if not 0.0 <= t < time_limit:
            raise fail(where, f"headings[{k}]", f"time {t:g} s lies outside [0, time_limit = "
                       f"{time_limit:g}) s")
        if t <= last:
            raise fail(where, f"headings[{k}]", f"time {t:g} s does not follow the time "
                       f"before it ({last:g} s): times must increase")
        if not abs(heading) <= MAX_ANGLE_DEG:
            raise fail(where, f"headings[{k}]", f"heading {heading:g} deg lies beyond "
                       f"+-{MAX_ANGLE_DEG:g} deg (four turns)")
        last = t


def load_course(path: str | Path) -> Course:
    """Read and check a COURSE.toml (one-line ValueError naming the field; OSError)."""
    path = Path(path)
    document = read_study(path, "time_limit and a [controller]", "docs/control.md")
    return course_from_dict(document, str(path), path.parent)
