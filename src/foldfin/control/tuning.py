"""A tuning problem (``TUNE.toml``): a controller's gains searched on a set of courses and
conditions, scored by course metrics (docs/control.md, "Tuning and margins").

A *candidate* is one value of every tuned gain and of every ``[[variable]]`` (co-design: a
configuration field such as the panel's span or the joint's stiffness, searched with the
gains). Its *cases* are every course under every condition: the course (its file, or written
inline) with the controller's gains and the candidate's, and its configuration changed by the
condition (:data:`CONDITIONS`: a fin type, a drive frequency, hydrodynamic coefficients
scaled; a kind acts on the whole course, so one that sets a course's world or sensors is one
more entry), then by the candidate's fields (:func:`foldfin.sweep.variables.design_config`,
the geometry through :func:`foldfin.model.inertia.with_geometry`). Each case is one closed-loop
run (:func:`run_case`, a pure function of the case), stored in a :class:`TuneStore` under
the SHA-256 of its canonical JSON, so that a tuning killed and rerun replays what was
stored, bitwise, and computes nothing twice. The search is the design optimiser's
(:func:`foldfin.design.optimize.optimize`, pymoo's NSGA-II by default), which a
:class:`TuneProblem` drives as it drives a design problem.

Format::

    title = "Heading loop on T2 and T4"
    preset = "paper"             # the base of the inline courses
    fin = "T2"

    [fixed]                      # the inline courses' configuration fields
    run.sample_rate = 20.0

    [controller]                 # the courses' controller
    name = "heading-pid"
    control_period = 0.1         # s
    [controller.gains]           # the gains not tuned (the rest: the controller's default)
    ki = 0.0

    [[gain]]                     # a tuned gain, by its name in the controller's GAINS
    name = "kp"
    low = 0.2                    # its unit (foldfin.control.controllers.GAIN_UNITS)
    high = 2.0                   # log = true: uniform in its logarithm
    start = 0.7                  # optional: the gain tuning starts from and is compared
                                 # with (default: the course's, or the controller's)
    [[gain]]                     # or a gain of the depth loop (control.depth.DEPTH_GAINS,
    name = "depth.kp_slider"     # units DEPTH_GAIN_UNITS), tuned on the courses with a
    low = 0.005                  # depth task (their [depth.gains] under it)
    high = 0.05

    [[variable]]                 # optional (co-design): a configuration field searched
    key = "panel.span"           # with the gains, as a DESIGN.toml's [[variable]]: any
    low = 0.06                   # section.field or panel.thickness, its SI unit; the
    high = 0.10                  # geometry through with_geometry

    [[course]]
    file = "heading_steps.toml"  # a COURSE.toml, relative to this file; it may run another
                                 # controller that has every tuned gain (alos: kp, kd)
    [[course]]                   # or inline: a COURSE.toml's keys but the base and controller
    title = "90 degree step"
    time_limit = 15.0
    headings = [[0.0, 0.0], [2.0, 90.0]]

    [[condition]]                # each kind of CONDITIONS at most once; no [[condition]]:
                                 # the nominal only (label alone: the nominal)
    label = "T4, C_d + 30 %"
    fin = "T4"
    frequency = 0.75             # Hz
    coefficients = {C_d = 1.3}   # factors on the nominal

    [[objective]]
    metric = "settling_s"        # OBJECTIVE_METRICS (depth_settling_s, depth_rms_m, ...: of
    goal = "min"                 # the courses with a depth task)
    aggregate = "max"            # over the cases: mean, min, max

    [algorithm]
    name = "nsga2"
    population = 8
    budget = 32                  # candidates evaluated in all
    seed = 1
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import os
import socket
import sqlite3
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from foldfin.config.files import dump_toml, read_base, read_study
from foldfin.config.params import FIELD_TYPES, Config
from foldfin.config.presets import FIN_FIELDS, FIN_TYPES, fin_joint
from foldfin.control.controllers import CONTROLLERS, GAIN_HIGH, GAIN_UNITS
from foldfin.control.course import COURSE_FILE, Course, course_from_dict, load_course
from foldfin.control.depth import DEPTH_GAIN_UNITS, DEPTH_GAINS, DepthSpec
from foldfin.control.gains_file import DEPTH_LOOP, write_gains
from foldfin.control.guidance import Tank
from foldfin.control.navigation import NAVIGATION_TABLE, NavigationSpec, navigation_from_table
from foldfin.control.planning import Guidance
from foldfin.control.run import run_course
from foldfin.control.yaw_model import heading_loop, identify_yaw_model, margins
from foldfin.formats.schema import (
    Anything,
    Boolean,
    Integer,
    Number,
    Table,
    TableList,
    Text,
    fail,
    validate,
)
from foldfin.formats.text import shown
from foldfin.model.scenario import check_size
from foldfin.sweep import sqlite as db
from foldfin.sweep.evaluations import EvaluationStore, evaluate
from foldfin.sweep.search import (
    ALGORITHMS,
    aggregate,
    minimised,
    objective_table,
    read_objectives,
)
from foldfin.sweep.spec import MAX_POINTS, canonical_json
from foldfin.sweep.variables import VARIABLE_TABLE, Variable, design_config, read_variables

__all__ = ["COEFFICIENTS", "CONDITIONS", "DEPTH_PREFIX",
           "OBJECTIVE_METRICS", "TUNE_FILE", "Condition", "ConditionKind", "GainVariable",
           "ObjectiveMetric", "TuneObjective", "TuneProblem", "TuneStore", "case_point",
           "compromise", "course_kinds", "evaluate_gains", "gain_unit", "load_tune",
           "loop_margins", "run_case", "split_depth", "with_gains",
           "tune_from_dict", "write_tuned"]


# --------------------------------------------------------------------------- conditions

COEFFICIENTS = {"C_M": "body_hydro.moment_coefficient", "C_D": "body_hydro.drag_coefficient",
                "C_L": "body_hydro.lift_coefficient", "C_a": "fin_hydro.inertia_coefficient",
                "C_d": "fin_hydro.drag_coefficient"}
"""The hydrodynamic coefficients a condition may scale (the paper's names) -> their fields."""


def _with_fin(course: Course, fin: str) -> Course:
    joint = fin_joint(fin)
    return dataclasses.replace(course, config=course.config.with_overrides(
        {key: getattr(joint, key.split(".")[1]) for key in FIN_FIELDS}))


def _with_frequency(course: Course, frequency: float) -> Course:
    return dataclasses.replace(course, config=course.config.with_overrides(
        {"drive.frequency": frequency}))


def _with_current(course: Course, current: Mapping[str, Any]) -> Course:
    return dataclasses.replace(course, config=course.config.replace_nested(
        {"current": dict(current)}))


def _with_sensors(course: Course, table: Mapping[str, Any]) -> Course:
    return dataclasses.replace(course, navigation=navigation_from_table(dict(table),
                                                                        "navigation"))


def _with_coefficients(course: Course, factors: Mapping[str, float]) -> Course:
    config = course.config
    overrides = {}
    for name, factor in factors.items():
        section, field = COEFFICIENTS[name].split(".")
        overrides[COEFFICIENTS[name]] = getattr(getattr(config, section), field) * factor
    return dataclasses.replace(course, config=config.with_overrides(overrides))


@dataclass(frozen=True)
class ConditionKind:
    """One kind of condition: how a ``[[condition]]`` writes it and what it does to a
    course (its configuration, or any other part of it: its world, its sensors)."""

    kind: Any
    """Its value's schema kind (:mod:`foldfin.formats.schema`)."""
    apply: Callable[[Course, Any], Course]
    """The course under the condition of this value."""
    sets: Callable[[Any], tuple[str, ...]] = lambda value: ()
    """The configuration fields (``section.field``) a value of it sets: a ``[[variable]]``
    may not move one of them, since the condition would decide it."""


CONDITIONS: dict[str, ConditionKind] = {
    "fin": ConditionKind(Text(choices=tuple(FIN_TYPES)), _with_fin, lambda value: FIN_FIELDS),
    "frequency": ConditionKind(Number(low=0.0, low_open=True, unit="Hz"), _with_frequency,
                               lambda value: ("drive.frequency",)),
    "coefficients": ConditionKind(Table({name: Number(low=0.0, low_open=True, high=10.0,
                                                      unit="1") for name in COEFFICIENTS},
                                        what="a table of coefficient = factor"),
                                  _with_coefficients,
                                  lambda value: tuple(COEFFICIENTS[name] for name in value)),
    "current": ConditionKind(COURSE_FILE.fields["current"], _with_current,
                             lambda value: tuple(k for k in FIELD_TYPES
                                                 if k.startswith("current."))),
    "navigation": ConditionKind(NAVIGATION_TABLE, _with_sensors),
}
"""Every kind of condition, applied in this order: a fin type (T1-T4, its joint), a drive
frequency (Hz), factors on the hydrodynamic coefficients (:data:`COEFFICIENTS`; 1.3 is
30 % above the nominal), a water current (a COURSE.toml's ``[current]`` table, the
configuration's ``current.*`` fields) and the sensors and estimator the controller reads (a
COURSE.toml's ``[navigation]`` table, in place of the course's own). A new kind is one entry
here."""


@dataclass(frozen=True)
class Condition:
    """What one ``[[condition]]`` sets: kind -> value (none: the nominal)."""

    label: str
    values: Mapping[str, Any]

    def apply(self, course: Course) -> Course:
        """``course`` under this condition."""
        for name, kind in CONDITIONS.items():
            if name in self.values:
                course = kind.apply(course, self.values[name])
        return course


NOMINAL = Condition("nominal", {})


# --------------------------------------------------------------------------- objectives

def _steps(name: str) -> Callable[[Mapping[str, Any]], float | None]:
    def worst(metrics: Mapping[str, Any]) -> float | None:
        steps = metrics.get("steps")
        if steps is None:
            return None
        values = [float(s[name]) for s in steps]
        if not values:
            return None
        return math.nan if any(math.isnan(v) for v in values) else max(values)
    return worst


def _field(name: str) -> Callable[[Mapping[str, Any]], float | None]:
    def value(metrics: Mapping[str, Any]) -> float | None:
        got = metrics.get(name)
        return None if got is None else float(got)
    return value


@dataclass(frozen=True)
class ObjectiveMetric:
    """What a tuning objective measures of one course run (None where it does not apply to
    the course: a cross-track error of a heading schedule)."""

    unit: str
    courses: tuple[str, ...]
    """The kinds of course it applies to (:attr:`foldfin.control.course.Course.kind`)."""
    read: Callable[[Mapping[str, Any]], float | None]
    """Of :meth:`foldfin.control.scoring.CourseMetrics.to_dict`."""


_HEADING, _PATH, _DEPTH = ("heading",), ("path",), ("depth",)

OBJECTIVE_METRICS: dict[str, ObjectiveMetric] = {
    "settling_s": ObjectiveMetric("s", _HEADING, _steps("settling_time_s")),
    "overshoot_pct": ObjectiveMetric("%", _HEADING, _steps("overshoot_pct")),
    "rise_time_s": ObjectiveMetric("s", _HEADING, _steps("rise_time_s")),
    "cross_track_rms_m": ObjectiveMetric("m", _PATH, _field("cross_track_rms_m")),
    "cross_track_max_m": ObjectiveMetric("m", _PATH, _field("cross_track_max_m")),
    "time_to_finish_s": ObjectiveMetric("s", _PATH, _field("time_to_finish_s")),
    "energy_j": ObjectiveMetric("J", _HEADING + _PATH, _field("energy_j")),
    "depth_settling_s": ObjectiveMetric("s", _DEPTH, _field("depth_settling_s")),
    "depth_rms_m": ObjectiveMetric("m", _DEPTH, _field("depth_rms_m")),
    "depth_max_error_m": ObjectiveMetric("m", _DEPTH, _field("depth_max_error_m")),
    "pitch_max_deg": ObjectiveMetric("deg", _DEPTH, _field("pitch_max_deg")),
}
"""The metrics an objective may name: of a heading schedule, its worst step's settling time
(s), overshoot (%) and rise time (s); of a path, the cross-track RMS and largest error (m)
and the time to finish (s); of any course, the motors' energy (J); of a course with a depth
task (``depth``), the depth's settling time (s), its RMS and largest error after it (m) and
the largest pitch (deg) (:class:`~foldfin.control.scoring.CourseMetrics`)."""

DEPTH_PREFIX = "depth."
"""A ``[[gain]]`` name with this prefix is a gain of the depth loop (``depth.kz``:
:data:`foldfin.control.depth.DEPTH_GAINS`' ``kz``), tuned on the courses with a depth task."""


def course_kinds(course: Course) -> tuple[str, ...]:
    """The kinds of course ``course`` is, for :attr:`ObjectiveMetric.courses`: its
    :attr:`~foldfin.control.course.Course.kind`, and ``"depth"`` with a depth task."""
    return (course.kind, *(_DEPTH if course.depth is not None else ()))


def gain_unit(name: str) -> str:
    """The unit of the tuned gain ``name`` (a controller's, or a depth loop's with
    :data:`DEPTH_PREFIX`)."""
    if name.startswith(DEPTH_PREFIX):
        return DEPTH_GAIN_UNITS[name.removeprefix(DEPTH_PREFIX)]
    return GAIN_UNITS[name]


def split_depth(gains: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """``(the controller's, the depth loop's)`` of the tuned ``gains``: the depth loop's by
    their names in :data:`~foldfin.control.depth.DEPTH_GAINS` (without
    :data:`DEPTH_PREFIX`)."""
    return ({k: v for k, v in gains.items() if not k.startswith(DEPTH_PREFIX)},
            {k.removeprefix(DEPTH_PREFIX): v for k, v in gains.items()
             if k.startswith(DEPTH_PREFIX)})


def with_gains(course: Course, gains: Mapping[str, float]) -> Course:
    """``course`` with the tuned ``gains`` over its own: the controller's, and the depth
    loop's (:data:`DEPTH_PREFIX`) over its depth task's where it has one."""
    heading, depth = split_depth(gains)
    course = dataclasses.replace(course, gains={**course.gains, **heading})
    if depth and course.depth is not None:
        course = dataclasses.replace(course, depth=dataclasses.replace(
            course.depth, gains={**course.depth.gains, **depth}))
    return course


@dataclass(frozen=True)
class TuneObjective:
    """A metric of :data:`OBJECTIVE_METRICS` to minimise or maximise, aggregated over the
    cases."""

    metric: str
    goal: str
    aggregate: str = "max"

    @property
    def label(self) -> str:
        unit = OBJECTIVE_METRICS[self.metric].unit
        return f"{self.goal} {self.aggregate} {self.metric} ({unit})"


# --------------------------------------------------------------------------- the file

TUNE_FILE = Table({
    "title": Text(), "preset": Text(what="a preset name"), "fin": Text(what="a fin type"),
    "fixed": Table(extra=Anything(), what="a table of section.field = value"),
    "controller": Table({
        "name": Text(choices=tuple(CONTROLLERS)),
        "control_period": Number(low=0.0, low_open=True, unit="s"),
        "apply": Text(choices=("immediate", "stroke")),
        "gains": Table(extra=Anything(), what="a table of gain = value"),
    }, required=("name",)),
    "gain": TableList(Table({"name": Text(what="a gain's name"), "low": Number(low=0.0),
                             "high": Number(low=0.0), "log": Boolean(),
                             "start": Number(low=0.0)},
                            required=("name", "low", "high")), min_len=1),
    "variable": TableList(VARIABLE_TABLE),
    "course": TableList(Table({"file": Text(what="a path to a COURSE.toml"),
                               **{k: v for k, v in COURSE_FILE.fields.items()
                                  if k not in ("preset", "fin", "config", "fixed",
                                               "controller")}}),
                        min_len=1),
    "condition": TableList(Table({"label": Text(), **{k: c.kind
                                                      for k, c in CONDITIONS.items()}})),
    "objective": objective_table(OBJECTIVE_METRICS),
    "algorithm": Table({
        "name": Text(choices=ALGORITHMS), "population": Integer(minimum=2),
        "budget": Integer(minimum=2), "seed": Integer(minimum=0, maximum=2**32 - 1)}),
}, required=("controller", "gain", "course", "objective"))
"""Every key of a TUNE.toml, typed (see the module's docstring)."""


@dataclass(frozen=True)
class GainVariable:
    """A tuned gain between ``low`` and ``high`` (its unit, :func:`gain_unit`; ``log``:
    uniform in its logarithm); ``key`` a gain of the controller, or of the depth loop with
    :data:`DEPTH_PREFIX`."""

    key: str
    low: float
    high: float
    log: bool = False
    start: float | None = None
    """The gain the tuning is compared with (None: the course's, or the controller's)."""

    def value(self, u: float) -> float:
        """The gain at ``u`` in [0, 1] (the optimiser's coordinate)."""
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)


# --------------------------------------------------------------------------- one case

def case_point(course: Course, gains: Mapping[str, float]) -> dict[str, Any]:
    """The JSON-ready description of one run: ``course`` with ``gains`` over its own (the
    store's key is its canonical JSON; :func:`run_case` runs it)."""
    return {"title": course.title, "config": course.config.to_dict(),
            "time_limit": course.time_limit, "controller": course.controller,
            "gains": {**course.gains, **{k: float(v) for k, v in gains.items()}},
            "control_period": course.control_period, "apply": course.apply,
            "start": list(course.start),
            "tank": None if course.tank is None else [list(course.tank.x),
                                                      list(course.tank.y)],
            "waypoints": [list(p) for p in course.waypoints],
            "headings": [list(h) for h in course.headings],
            "options": dict(course.options),
            "guidance": dataclasses.asdict(course.guidance),
            "navigation": None if course.navigation is None
            else dataclasses.asdict(course.navigation),
            "depth": None if course.depth is None else dataclasses.asdict(course.depth)}


def _tuples(value: Any) -> Any:
    """``value`` with every list (JSON's) back to a tuple, nested."""
    return tuple(_tuples(v) for v in value) if isinstance(value, (list, tuple)) else value


def _guidance_of(table: Mapping[str, Any]) -> Guidance:
    """The :class:`Guidance` of its :func:`dataclasses.asdict` form (its tank a table)."""
    values = {k: _tuples(v) for k, v in table.items() if k != "tank"}
    tank = table.get("tank")
    return Guidance(**values, tank=None if tank is None else Tank(tuple(tank["x"]),
                                                                 tuple(tank["y"])))


def _navigation_of(table: Mapping[str, Any] | None) -> NavigationSpec | None:
    """The :class:`NavigationSpec` of its :func:`dataclasses.asdict` form (None: none)."""
    if table is None:
        return None
    default = NavigationSpec()
    return NavigationSpec(**{
        key: type(getattr(default, key))(**value) if isinstance(value, Mapping) else value
        for key, value in table.items()})


def _depth_of(table: Mapping[str, Any] | None) -> DepthSpec | None:
    """The :class:`DepthSpec` of its :func:`dataclasses.asdict` form (None: none)."""
    if table is None:
        return None
    return DepthSpec(**{k: dict(v) if k == "gains" else _tuples(v) for k, v in table.items()})


def case_course(point: Mapping[str, Any]) -> Course:
    """The course of a case point (:func:`case_point`'s form, or its JSON)."""
    tank = point["tank"]
    return Course(title=point["title"], config=Config.from_dict(point["config"]),
                  time_limit=point["time_limit"], controller=point["controller"],
                  gains=dict(point["gains"]), control_period=point["control_period"],
                  apply=point["apply"], start=tuple(point["start"]),
                  tank=None if tank is None else Tank(tuple(tank[0]), tuple(tank[1])),
                  waypoints=tuple(tuple(p) for p in point["waypoints"]),
                  headings=tuple(tuple(h) for h in point["headings"]),
                  options=dict(point["options"]),
                  guidance=_guidance_of(point["guidance"]),
                  navigation=_navigation_of(point["navigation"]),
                  depth=_depth_of(point["depth"]))


def run_case(point: dict[str, Any]) -> dict[str, Any]:
    """Run the case ``point`` (:func:`case_point`'s form) closed loop. Never raises: an
    exception is ``status = "failed"`` with its message. ``status`` is ``"ok"`` when the
    course finished, else its outcome (``timed-out``, ``left-tank``, ``failed``);
    ``metrics`` :meth:`~foldfin.control.scoring.CourseMetrics.to_dict` (NaN: never, None:
    not applicable).
    Deterministic: all but ``wall_s`` and ``worker`` depend on ``point`` alone."""
    start = time.perf_counter()
    try:
        run = run_course(case_course(point))
        status = "ok" if run.outcome == "finished" else run.outcome
        message, metrics = run.result.message, run.metrics.to_dict()
    except Exception as exc:  # noqa: BLE001 - a failed case must not stop the tuning
        status, metrics = "failed", None
        message = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    return {"status": status, "message": message, "metrics": metrics,
            "wall_s": time.perf_counter() - start,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


class TuneStore(EvaluationStore):
    """The SQLite store of a tuning's runs (an :class:`EvaluationStore` of kind ``tune``):
    each case under the SHA-256 of its canonical JSON, with its outcome as JSON (floats
    as ``repr``: replayed bitwise)."""

    task = staticmethod(run_case)

    def __init__(self, path: str | Path | None, definition: Mapping[str, Any],
                 definition_hash: str, *, kind: str = "tune", exclusive: bool = False,
                 readonly: bool = False) -> None:
        super().__init__(path, definition, definition_hash, kind=kind, exclusive=exclusive,
                         readonly=readonly)

    def _build(self, conn: sqlite3.Connection) -> None:
        super()._build(conn)
        with db.transaction(conn):
            conn.execute("ALTER TABLE evaluations ADD COLUMN outcome TEXT")

    def record(self, key: str, config: Mapping[str, Any], outcome: Mapping[str, Any],
               run_id: int) -> None:
        """Store the outcome of the case ``config`` (``key`` its hash) with its log row."""
        finished = db.now()
        with db.transaction(self.conn) as conn:
            conn.execute("INSERT OR REPLACE INTO evaluations (key, config, status, message, "
                         "outcome, wall_s, worker, finished_at, run_id) VALUES "
                         "(?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         (key, canonical_json(config), outcome["status"],
                          outcome.get("message") or "", json.dumps(outcome, sort_keys=True),
                          outcome.get("wall_s"), outcome.get("worker"), finished, run_id))
            db.log_result(conn, run_id, key, outcome["status"], outcome.get("wall_s"),
                          outcome.get("worker"), finished)

    def outcomes(self, keys: Sequence[str] | None = None) -> dict[str, dict[str, Any]]:
        """Key -> the stored outcome (:func:`run_case`'s form), of ``keys`` where given."""
        if keys is None:
            rows = self.conn.execute("SELECT key, outcome FROM evaluations").fetchall()
        else:
            rows = []
            unique = list(dict.fromkeys(keys))
            for start in range(0, len(unique), 500):  # SQLite's bound-parameter limit
                chunk = unique[start:start + 500]
                rows += self.conn.execute(f"SELECT key, outcome FROM evaluations WHERE key "
                                          f"IN ({', '.join('?' * len(chunk))})",
                                          chunk).fetchall()
        return {key: json.loads(text) for key, text in rows}


# --------------------------------------------------------------------------- the problem

@dataclass(frozen=True)
class TuneProblem:
    """A parsed, validated TUNE.toml (see the module's docstring), in the form
    :func:`foldfin.design.optimize.optimize` drives (``variables``, ``objectives``,
    ``constraints``, the algorithm's settings, ``definition``, :meth:`evaluate`)."""

    controller: str
    courses: tuple[Course, ...]
    """Each with the controller's fixed gains."""
    variables: tuple[GainVariable | Variable, ...]
    """The tuned gains (:class:`GainVariable`), then the configuration fields
    (:class:`~foldfin.sweep.variables.Variable`) searched with them."""
    objectives: tuple[TuneObjective, ...]
    conditions: tuple[Condition, ...] = (NOMINAL,)
    algorithm: str = "nsga2"
    population: int = 8
    budget: int = 32
    seed: int = 1
    title: str = "Tuning"
    constraints: tuple[()] = ()
    """None: a candidate is feasible where no case failed (:meth:`score`)."""
    store_type: ClassVar[type[EvaluationStore]] = TuneStore

    @functools.cached_property
    def cases(self) -> tuple[Course, ...]:
        """Every course under every condition (courses outer)."""
        return tuple(k.apply(c) for c in self.courses for k in self.conditions)

    @property
    def gain_variables(self) -> tuple[GainVariable, ...]:
        """The tuned gains."""
        return tuple(v for v in self.variables if isinstance(v, GainVariable))

    @property
    def field_variables(self) -> tuple[Variable, ...]:
        """The configuration fields searched with the gains (none: a tuning of gains alone)."""
        return tuple(v for v in self.variables if isinstance(v, Variable))

    def split(self, candidate: Mapping[str, Any]) -> tuple[dict[str, float], dict[str, Any]]:
        """``(gains, fields)`` of a candidate (name -> value): its tuned gains as floats and
        its configuration fields (``section.field`` -> value; none where it sets none, as
        :attr:`start_gains` does: the courses' own configuration)."""
        names = {v.key for v in self.gain_variables}
        return ({k: float(v) for k, v in candidate.items() if k in names},
                {k: v for k, v in candidate.items() if k not in names})

    @property
    def start_gains(self) -> dict[str, float]:
        """The tuned gains' ``start`` values, else as the first course gives them (a depth
        gain: the first course with a depth task), else the controller's (the depth loop's)
        defaults."""
        own = dict(self.courses[0].gains)
        defaults = dict(CONTROLLERS[self.controller].GAINS)
        depth = next((c.depth for c in self.courses if c.depth is not None), None)
        if depth is not None:
            own.update({DEPTH_PREFIX + k: v for k, v in depth.gains.items()})
        defaults.update({DEPTH_PREFIX + k: v for k, v in DEPTH_GAINS.items()})
        return {v.key: float(v.start if v.start is not None else own.get(v.key, defaults[v.key]))
                for v in self.gain_variables}

    @property
    def definition(self) -> dict[str, Any]:
        """What determines every run and the optimiser's path (JSON-ready)."""
        return {"controller": self.controller,
                "cases": list(self.case_points),
                "variables": [dataclasses.asdict(v) for v in self.gain_variables],
                "objectives": [dataclasses.asdict(o) for o in self.objectives],
                "algorithm": self.algorithm, "population": self.population,
                "budget": self.budget, "seed": self.seed,
                **({"fields": [{k: v for k, v in dataclasses.asdict(f).items()
                                if not (isinstance(v, float) and math.isnan(v))}
                               for f in self.field_variables]}
                   if self.field_variables else {})}

    @property
    def definition_hash(self) -> str:
        """SHA-256 of the canonical JSON of :attr:`definition` (the store's identity)."""
        return hashlib.sha256(canonical_json(self.definition).encode()).hexdigest()

    @property
    def objective_columns(self) -> list[str]:
        """Each objective's column name: ``<metric>_<aggregate>``."""
        return [f"{o.metric}_{o.aggregate}" for o in self.objectives]

    def runs(self, budget: int | None = None) -> int:
        """The runs of ``budget`` candidates (default :attr:`budget`): one per case each."""
        return (self.budget if budget is None else budget) * len(self.cases)

    def check_runs(self, budget: int | None, where: str, path: str) -> None:
        """Refuse (ValueError ``where: path: ...``) ``budget`` candidates (default
        :attr:`budget`) whose runs are more than :data:`~foldfin.sweep.spec.MAX_POINTS`, the
        most a study holds (a sweep's bound)."""
        budget = self.budget if budget is None else budget
        if self.runs(budget) > MAX_POINTS:
            raise fail(where, path, f"{budget} candidates x {len(self.cases)} case(s) each "
                       f"are {self.runs(budget):,} runs, more than the {MAX_POINTS:,} a "
                       "study holds; lower it or split the tuning")

    @property
    def longest_run_s(self) -> float:
        """The longest course's time limit, s (the cost estimate's run)."""
        return max(c.time_limit for c in self.courses)

    def values(self, u: Sequence[float]) -> dict[str, Any]:
        """The candidate's gains and fields at the optimiser's coordinates ``u``."""
        return {v.key: v.value(x) for v, x in zip(self.variables, u)}

    @functools.cached_property
    def case_points(self) -> tuple[dict[str, Any], ...]:
        """:func:`case_point` of every case with its course's gains (built once)."""
        return tuple(case_point(c, {}) for c in self.cases)

    def case_config(self, case: Course, fields: Mapping[str, Any]) -> Config:
        """The configuration ``case`` runs with the candidate's ``fields`` (``section.field``
        -> value) over its own: the design's configuration of
        :func:`~foldfin.sweep.variables.design_config`."""
        return design_config(case.config, {}, fields) if fields else case.config

    def points(self, candidate: Mapping[str, Any]) -> list[dict[str, Any]]:
        """The cases of ``candidate`` (its gains, and its fields where it sets any):
        :func:`case_point` of each case with the gains over its course's, and its
        configuration with the fields (:meth:`case_config`)."""
        tuned, fields = self.split(candidate)
        heading, depth = split_depth(tuned)
        points = [{**p, "gains": {**p["gains"], **heading}} for p in self.case_points]
        if depth:
            points = [p if p["depth"] is None else
                      {**p, "depth": {**p["depth"], "gains": {**p["depth"]["gains"], **depth}}}
                      for p in points]
        if not fields:
            return points
        return [{**p, "config": self.case_config(case, fields).to_dict()}
                for p, case in zip(points, self.cases)]

    def score(self, outcomes: Sequence[Mapping[str, Any]]
              ) -> tuple[tuple[float, ...], str, str, float]:
        """(each objective's value, status, message, the share of failed cases) of one
        candidate's outcomes (one per case, in :attr:`cases`' order). A case fails where it
        did not finish or an objective that applies to it could not be measured (a step
        that never settles); the status is ``"ok"`` where none failed, else
        ``"infeasible"``, the message naming the first that did."""
        read = [OBJECTIVE_METRICS[o.metric].read for o in self.objectives]
        got = []  # per case: each objective's reading (None: does not apply)
        message = ""
        failed = 0
        for case, outcome in zip(self.cases, outcomes):
            metrics = outcome.get("metrics")
            row = [math.nan if metrics is None else r(metrics) for r in read]
            got.append(row)
            why = (f"{outcome['status']}: {outcome['message']}" if outcome["status"] != "ok"
                   else ", ".join(f"{o.metric} not measured" for o, v in
                                  zip(self.objectives, row) if v is not None and math.isnan(v)))
            if why:
                failed += 1
                message = message or f"{case.title}: {why}"
        values = []
        for j, objective in enumerate(self.objectives):
            measured = [row[j] for row in got if row[j] is not None]
            if not measured or any(math.isnan(v) for v in measured):
                values.append(math.nan)
                continue
            values.append(aggregate(measured, objective.aggregate))
        status = "ok" if failed == 0 else "infeasible"
        return tuple(values), status, message, failed / len(self.cases)

    def evaluate(self, X: np.ndarray, store: Any
                 ) -> tuple[np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Evaluate the candidates at ``X`` (n x variables, each in [0, 1]) through ``store``
        (anything with ``evaluate(points) -> outcomes``), as
        :meth:`foldfin.design.problem.DesignProblem.evaluate`: ``F`` what pymoo minimises
        (:data:`foldfin.sweep.search.BIG` where unmeasured), ``G`` = [the share of failed
        cases] (0: feasible; pymoo prefers the candidates that fail fewer), ``rows`` the gains,
        the fields by key, each objective's value, ``feasible``, ``status`` and ``message`` of
        each candidate."""
        candidates = [self.values(u) for u in X]
        outcomes = store.evaluate([p for g in candidates for p in self.points(g)])
        k = len(self.cases)
        f, g, rows = [], [], []
        for j, gains in enumerate(candidates):
            values, status, message, failed = self.score(outcomes[j * k:(j + 1) * k])
            f.append(np.array([minimised(v, o.goal) for o, v in zip(self.objectives, values)]))
            g.append(np.array([failed]))
            rows.append({**gains, **dict(zip(self.objective_columns, values)),
                         "feasible": status == "ok", "status": status, "message": message})
        return np.array(f), np.array(g), rows


def evaluate_gains(problem: TuneProblem, gains: Mapping[str, float],
                   store: str | Path | None = None, *, workers: int = 1,
                   scheduler: Any = None) -> dict[str, Any]:
    """The row (:meth:`TuneProblem.evaluate`'s form) of the candidate ``gains`` (e.g.
    :attr:`TuneProblem.start_gains`; with fields too, where it sets any), its runs through
    the store ``store`` (None: in memory)."""
    with TuneStore(store, problem.definition, problem.definition_hash,
                   exclusive=store is not None) as tune_db:
        run_id = tune_db.begin_run(workers=workers)
        outcomes = evaluate(problem.points(gains), tune_db, run_id, workers=workers,
                            scheduler=scheduler)
        tune_db.end_run(run_id)
    values, status, message, _ = problem.score(outcomes)
    tuned, fields = problem.split(gains)
    return {**tuned, **fields,
            **dict(zip(problem.objective_columns, values)), "feasible": status == "ok",
            "status": status, "message": message}


def compromise(problem: TuneProblem, rows: Sequence[Mapping[str, Any]],
               front: Sequence[int]) -> int | None:
    """The front's compromise (an index into ``rows``): each objective scaled to [0, 1] over
    the front (0 its best), the candidate whose worst scaled objective is least (ties: the
    first in ``front``); with one objective, the best. None for an empty front."""
    if not front:
        return None
    scaled = []
    for o, column in zip(problem.objectives, problem.objective_columns):
        sign = -1.0 if o.goal == "max" else 1.0
        values = [sign * float(rows[i][column]) for i in front]
        low, high = min(values), max(values)
        scaled.append([(v - low) / (high - low) if high > low else 0.0 for v in values])
    worst = [max(column[j] for column in scaled) for j in range(len(front))]
    return front[int(np.argmin(worst))]


def write_tuned(problem: TuneProblem, rows: Sequence[Mapping[str, Any]],
                front: Sequence[int], directory: str | Path) -> list[Path]:
    """Write ``tuned.toml`` (the front's :func:`compromise`) and ``front/gains_<k>.toml``
    (every candidate of the front, in the order of ``front``): gains files a course reads
    (``[controller] gains_file``). A course of another controller gets the compromise's
    gains as ``tuned_<controller>.toml`` (over that course's own). With
    :attr:`TuneProblem.field_variables`, also ``tuned_config.toml`` and
    ``front/config_<k>.toml``: the first course's configuration with the candidate's fields,
    a configuration file a course reads (``config = ...``). Returns the paths."""
    directory = Path(directory)
    written: list[Path] = []
    best = compromise(problem, rows, front)
    if best is None:
        return written
    keys = [v.key for v in problem.gain_variables if not v.key.startswith(DEPTH_PREFIX)]
    fixed = {k: v for k, v in problem.courses[0].gains.items() if k not in keys}
    written.append(write_gains(directory / "tuned.toml", problem.controller,
                               {**fixed, **{k: rows[best][k] for k in keys}},
                               header=f"{problem.title}: candidate {best}, the front's "
                                      "compromise; written by foldfin tune"))
    (directory / "front").mkdir(exist_ok=True)
    for rank, index in enumerate(front, start=1):
        written.append(write_gains(directory / "front" / f"gains_{rank}.toml",
                                   problem.controller,
                                   {**fixed, **{k: rows[index][k] for k in keys}},
                                   header=f"{problem.title}: front candidate {index}"))
    others = {c.controller: c for c in reversed(problem.courses)
              if c.controller != problem.controller}
    for name, course in sorted(others.items()):
        written.append(write_gains(directory / f"tuned_{name}.toml", name,
                                   {**course.gains, **{k: rows[best][k] for k in keys}},
                                   header=f"{problem.title}: candidate {best}, the front's "
                                          f"compromise, for {course.title}; written by "
                                          "foldfin tune"))
    depth_keys = [v.key for v in problem.gain_variables if v.key.startswith(DEPTH_PREFIX)]
    if depth_keys:
        course = next(c for c in problem.courses if c.depth is not None)
        for name, index, what in [("tuned_depth.toml", best, "the front's compromise"),
                                  *((f"front/depth_gains_{rank}.toml", index, "front candidate")
                                    for rank, index in enumerate(front, start=1))]:
            tuned = with_gains(course, {k: rows[index][k] for k in depth_keys})
            written.append(write_gains(directory / name, DEPTH_LOOP, tuned.depth.gains,
                                       header=f"{problem.title}: candidate {index}, {what}, "
                                              f"the depth loop of {course.title}; written by "
                                              "foldfin tune"))
    fields = [v.key for v in problem.field_variables]
    if fields:
        base = problem.courses[0]
        for name, index, what in [("tuned_config.toml", best, "the front's compromise"),
                                  *((f"front/config_{rank}.toml", index, "front candidate")
                                    for rank, index in enumerate(front, start=1))]:
            config = problem.case_config(base, {k: rows[index][k] for k in fields})
            written.append(dump_toml(config, directory / name,
                                     header=f"{problem.title}: candidate {index}, {what}, "
                                            f"the configuration of {base.title}; written by "
                                            "foldfin tune"))
    return written


def loop_margins(problem: TuneProblem, gain_sets: Mapping[str, Mapping[str, float]]
                 ) -> list[dict[str, Any]]:
    """The gain and phase margins of the heading loop under every condition (the first
    course's configuration under it; :func:`foldfin.control.yaw_model.identify_yaw_model`)
    with each of ``gain_sets`` (label -> the tuned gains, and the candidate's fields where it
    sets any; the rest the course's): one row each, with the fields, the yaw model's K
    (rad/s), T and tau (s). None for a controller without a heading loop (``kp``), or where
    the first course has a depth task (the yaw model is the planar robot's)."""
    course = problem.courses[0]
    if "kp" not in CONTROLLERS[problem.controller].GAINS or course.depth is not None:
        return []
    out = []
    models: dict[str, Any] = {}  # configuration JSON -> its yaw model, identified once
    for condition in problem.conditions:
        case = condition.apply(course)
        for label, candidate in gain_sets.items():
            tuned, fields = problem.split(candidate)
            config = problem.case_config(case, fields)
            key = canonical_json(config.to_dict())
            if key not in models:
                models[key] = identify_yaw_model(config)
            model = models[key]
            controller = with_gains(dataclasses.replace(course, config=config),
                                    tuned).make_controller()
            loop = heading_loop(model, controller.gains, controller.control_period)
            out.append({"condition": condition.label, "gains": label, **fields,
                        **{k: float(v) for k, v in controller.gains.items()},
                        "K_rad_s": model.gain, "T_s": model.time_constant,
                        "tau_s": model.delay, **margins(loop).to_dict()})
    return out


# --------------------------------------------------------------------------- reading

def _read_course(raw: Mapping[str, Any], k: int, doc: Mapping[str, Any], where: str,
                 folder: Path | None, tuned: Sequence[str]) -> Course:
    path = f"course[{k}]"
    if "file" in raw:
        if len(raw) > 1:
            raise fail(where, path, f"a course file takes no other keys, got "
                       f"{', '.join(sorted(set(raw) - {'file'}))}")
        file = Path(raw["file"])
        if folder is not None and not file.is_absolute():
            file = folder / file
        try:
            course = load_course(file)
        except (OSError, ValueError) as exc:
            raise fail(where, f"{path}.file", str(exc)) from None
        missing = [name for name in tuned if name not in CONTROLLERS[course.controller].GAINS]
        if course.controller != doc["controller"]["name"] and missing:
            raise fail(where, f"{path}.file", f"{file} runs {course.controller}, not "
                       f"{doc['controller']['name']}, and {course.controller} has no gain "
                       f"{', '.join(missing)}")
        return course
    if "time_limit" not in raw:
        raise fail(where, path, "missing time_limit; give file = COURSE.toml or a course's "
                   "keys (time_limit, headings or waypoints, start, ...)")
    document = {**{key: doc[key] for key in ("preset", "fin", "fixed") if key in doc},
                **raw, "controller": doc["controller"]}
    return course_from_dict(document, f"{where}: {path}", folder)


def tune_from_dict(doc: Mapping[str, Any], where: str = "tune",
                   folder: Path | None = None) -> TuneProblem:
    """A :class:`TuneProblem` from a parsed TUNE.toml; every problem raises ValueError
    ``where: section.field: ...`` before anything runs. ``folder`` resolves course files."""
    doc = validate(TUNE_FILE, doc, where)
    fixed = read_base(doc, where).fixed  # the inline courses' base, refused here once
    controller = doc["controller"]["name"]
    gains_of = CONTROLLERS[controller].GAINS
    variables: list[GainVariable] = []
    for k, raw in enumerate(doc["gain"], start=1):
        path = f"gain[{k}]"
        name = raw["name"]
        if name.startswith(DEPTH_PREFIX) and name.removeprefix(DEPTH_PREFIX) not in DEPTH_GAINS:
            raise fail(where, f"{path}.name", f"{shown(name)} is not a gain of the depth loop; "
                       f"known: {', '.join(DEPTH_PREFIX + g for g in DEPTH_GAINS)}")
        if not name.startswith(DEPTH_PREFIX) and name not in gains_of:
            raise fail(where, f"{path}.name", f"{shown(name)} is not a gain of {controller}; "
                       f"known: {', '.join(gains_of) or 'none'}")
        if any(v.key == name for v in variables):
            raise fail(where, f"{path}.name", f"{name} is tuned twice")
        if name in doc["controller"].get("gains", {}):
            raise fail(where, f"{path}.name", f"{name} is both fixed in controller.gains "
                       "and tuned")
        low, high = float(raw["low"]), float(raw["high"])
        if not low < high:
            raise fail(where, path, f"low ({shown(raw['low'])}) must be below high "
                       f"({shown(raw['high'])}) ({gain_unit(name)})")
        if name in GAIN_HIGH and high > GAIN_HIGH[name]:
            raise fail(where, f"{path}.high", f"expected at most {GAIN_HIGH[name]:g} "
                       f"({gain_unit(name)}), got {shown(raw['high'])}")
        if raw.get("log", False) and low <= 0:
            raise fail(where, f"{path}.low", f"a log scale needs low > 0, got "
                       f"{shown(raw['low'])}")
        variables.append(GainVariable(name, low, high, raw.get("log", False),
                                      raw.get("start")))
    courses = tuple(_read_course(raw, k, doc, where, folder,
                                 [v.key for v in variables
                                  if not v.key.startswith(DEPTH_PREFIX)])
                    for k, raw in enumerate(doc["course"], start=1))
    for k, variable in enumerate(variables, start=1):
        if variable.key.startswith(DEPTH_PREFIX) and all(c.depth is None for c in courses):
            raise fail(where, f"gain[{k}].name", f"{variable.key} is a gain of the depth loop, "
                       "but no course has a depth task ([depth], or waypoints with depths)")
    fixed_gains = doc["controller"].get("gains", {})
    courses = tuple(dataclasses.replace(c, gains={**c.gains, **fixed_gains})
                    if c.controller == controller else c for c in courses)
    conditions = []
    for k, raw in enumerate(doc.get("condition", []), start=1):
        values = {name: raw[name] for name in CONDITIONS if name in raw}
        if not raw:
            raise fail(where, f"condition[{k}]", f"sets nothing; give label = \"nominal\" "
                       f"for the nominal, or at least one of {', '.join(CONDITIONS)}")
        label = raw.get("label") or ", ".join(f"{n} = {shown(v)}" for n, v in values.items())
        for name, value in values.items():
            try:
                CONDITIONS[name].apply(courses[0], value)
            except ValueError as exc:
                raise fail(where, f"condition[{k}].{name}", str(exc)) from None
        conditions.append(Condition(label, values))
    fields = read_variables(doc.get("variable", []), where, fixed)
    for k, variable in enumerate(fields, start=1):
        for c, condition in enumerate(conditions, start=1):
            for name, value in condition.values.items():
                if variable.key in CONDITIONS[name].sets(value):
                    raise fail(where, f"variable[{k}].key", f"{variable.key} is set by "
                               f"condition[{c}].{name}; move it out of one of them")

    def measurable(objective: TuneObjective, path: str) -> None:
        kinds = OBJECTIVE_METRICS[objective.metric].courses
        if not any(set(course_kinds(c)) & set(kinds) for c in courses):
            what = ("none has a depth task" if kinds == _DEPTH
                    else f"all {courses[0].kind} courses")
            raise fail(where, path, f"{objective.metric} applies to none of the courses "
                       f"({what})")

    objectives = read_objectives(doc["objective"], where, TuneObjective, "max", measurable)
    algo = doc.get("algorithm", {})
    name = algo.get("name", "nsga2")
    population = algo.get("population", 8)
    budget = algo.get("budget", 4 * population)
    if budget < population:
        raise fail(where, "algorithm.budget", f"{budget} evaluations are fewer than one "
                   f"generation (population = {population})")
    if name == "nsga2" and len(objectives) > 2:
        raise fail(where, "algorithm.name", f"nsga2 is for one or two objectives, here "
                   f"{len(objectives)}: use nsga3 or smsemoa")
    problem = TuneProblem(controller=controller, courses=courses,
                          variables=(*variables, *fields),
                          objectives=tuple(objectives),
                          conditions=tuple(conditions) or (NOMINAL,), algorithm=name,
                          population=population, budget=budget, seed=algo.get("seed", 1),
                          title=doc.get("title", "Tuning"))
    problem.check_runs(None, where,
                       "algorithm.budget" if "budget" in algo else "algorithm.population")
    corners = [problem.values([u] * len(problem.variables)) for u in (0.0, 1.0)]
    for k, case in enumerate(problem.cases):
        course, condition = divmod(k, len(problem.conditions))
        for u, corner in zip(("low", "high"), corners if fields else ()):
            try:
                config = problem.case_config(case, problem.split(corner)[1])
                check_size(config.with_overrides({"run.duration": case.time_limit}))
            except ValueError as exc:
                raise fail(where, "variable", f"{case.title}: the candidate at every "
                           f"variable's {u} end cannot be built or run: {exc}") from None
        try:
            check_size(case.config.with_overrides({"run.duration": case.time_limit}))
            for gains in (*(problem.split(c)[0] for c in corners), problem.start_gains):
                tuned = with_gains(case, gains)
                tuned.make_depth_controller(tuned.make_controller().control_period)
        except ValueError as exc:
            raise fail(where, f"condition[{condition + 1}]" if doc.get("condition")
                       else f"course[{course + 1}]", f"{case.title}: {exc}") from None
    return problem


def load_tune(path: str | Path) -> TuneProblem:
    """Read and validate a TUNE.toml (course files relative to its folder)."""
    path = Path(path)
    doc = read_study(path, "a [controller], one [[gain]], one [[course]] and one "
                           "[[objective]]", "docs/control.md")
    return tune_from_dict(doc, str(path), path.parent)
