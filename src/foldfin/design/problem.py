"""A design problem (``DESIGN.toml``): variables over the configuration, scenarios, objectives
and constraints on the metrics, and the optimiser's settings.

A *design* is one value of every variable. Its configurations, one per scenario (mode x
frequency), are the base (preset, fin, optional configuration file, ``[fixed]``) with the
variables applied; the panel's span, chords and thickness and the hinge's root offset go
through :func:`foldfin.model.inertia.with_geometry`, so that the masses and inertias follow
the geometry. Its score is each objective's metric aggregated over the scenarios, and each
constraint's slack (``<= 0`` where it holds); a scenario whose run fails or never settles
makes the design infeasible, with its message.

Format (``docs/design.md``)::

    title = "Speed against cost of transport"
    preset = "paper"
    fin = "T2"

    [fixed]
    run.duration = 20.0

    [[variable]]
    key = "panel.span"          # any section.field, or panel.thickness
    low = 0.05
    high = 0.12                 # log = true for a log scale; integer = true for an int field

    [[variable]]
    key = "options.soft_side"
    choices = ["recovery-trailing", "power-trailing"]

    [scenarios]
    modes = ["straight"]
    frequencies = [0.75]

    [[objective]]
    metric = "mean_speed_m_s"
    goal = "max"                # or "min"
    aggregate = "mean"          # over the scenarios: mean, min, max

    [[constraint]]
    metric = "input_power_w"
    max = 0.1                   # and/or min

    [[constraint]]
    expression = "panel.tip_chord - 2 * panel.span"   # a geometry bound: + - * / of fields
    max = 0.0

    [algorithm]
    name = "nsga2"              # nsga2, nsga3, smsemoa, random
    population = 16
    budget = 160                # designs evaluated in all
    seed = 1
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import hashlib
import json
import math
import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from foldfin.config.files import read_base, read_study
from foldfin.config.params import FIELD_TYPES, MODES, Config
from foldfin.design.store_run import StoreRun
from foldfin.formats.schema import (
    Anything,
    Integer,
    ListOf,
    Number,
    Table,
    TableList,
    Text,
    fail,
    validate,
)
from foldfin.formats.text import shown
from foldfin.metrics import DEPTH_METRIC_UNITS, METRIC_UNITS
from foldfin.model.scenario import check_run
from foldfin.sweep.evaluations import EvaluationStore
from foldfin.sweep.search import (
    AGGREGATES,
    ALGORITHMS,
    BIG,
    aggregate,
    minimised,
    objective_table,
    read_objectives,
)
from foldfin.sweep.spec import MAX_POINTS
from foldfin.sweep.variables import (
    GEOMETRY_ARGS,
    VARIABLE_TABLE,
    Variable,
    design_config,
    read_variable,
    read_variables,
)

__all__ = ["AGGREGATES", "ALGORITHMS", "BIG", "DEPTH_METRICS", "DESIGN_FILE", "METRICS", "UNITS",
           "Constraint",
           "DesignProblem", "Objective", "Scenario", "Score", "Variable", "check_count",
           "check_scenarios",
           "definition_hash",
           "design_config", "load_design", "problem_from_dict", "read_variable"]

METRICS = tuple(name for name in METRIC_UNITS if name not in ("steady_from_s", "n_cycles"))
"""The planar metrics an objective or a constraint may name (:class:`foldfin.metrics.Metrics`)."""

DEPTH_METRICS = tuple(DEPTH_METRIC_UNITS)
"""The metrics of a six-DOF robot's run an objective or a constraint may name as well
(:class:`foldfin.metrics.DepthMetrics`: depth change per stroke, dive rate, heave, pitch and
roll amplitudes, mean pitch and roll), where every design is a six-DOF robot
(``body3d.dynamics = "six-dof"``)."""

UNITS = {**METRIC_UNITS, **DEPTH_METRIC_UNITS}
"""The unit of every metric of :data:`METRICS` and :data:`DEPTH_METRICS`."""

DESIGN_FILE = Table({
    "title": Text(), "preset": Text(what="a preset name"), "fin": Text(what="a fin type"),
    "config": Text(what="a path"),
    "fixed": Table(extra=Anything(), what="a table of section.field = value"),
    "variable": TableList(VARIABLE_TABLE, min_len=1),
    "scenarios": Table({"modes": ListOf(Text(choices=MODES), min_len=1),
                        "frequencies": ListOf(Number(low=0.0, low_open=True, unit="Hz"),
                                              min_len=1)}),
    "objective": objective_table(METRICS + DEPTH_METRICS),
    "constraint": TableList(Table({
        "metric": Text(choices=METRICS + DEPTH_METRICS),
        "expression": Text(what="an expression of fields"),
        "min": Number(), "max": Number(), "aggregate": Text(choices=AGGREGATES),
    })),
    "algorithm": Table({
        "name": Text(choices=ALGORITHMS), "population": Integer(minimum=2),
        "budget": Integer(minimum=2), "seed": Integer(minimum=0, maximum=2**32 - 1),
    }),
}, required=("variable", "objective"))
"""Every key of a DESIGN.toml, typed (see the module's docstring)."""


@dataclass(frozen=True)
class Scenario:
    """One operating point a design is run at."""

    mode: str
    frequency: float

    @property
    def label(self) -> str:
        return f"{self.mode}@{self.frequency:g}Hz"

    def apply(self, config: Config) -> Config:
        """``config`` driven in this scenario's mode at its frequency."""
        return config.with_overrides({"drive.mode": self.mode,
                                      "drive.frequency": self.frequency})


@dataclass(frozen=True)
class Objective:
    """A metric to minimise or maximise, aggregated over the scenarios."""

    metric: str
    goal: str
    aggregate: str = "mean"

    @property
    def label(self) -> str:
        return f"{self.goal} {self.aggregate} {self.metric} ({UNITS[self.metric]})"


@dataclass(frozen=True)
class Constraint:
    """``min <= value <= max`` of a metric (aggregated over the scenarios) or of a geometry
    expression (``+ - * /``, numbers and ``section.field`` names of the design's
    configuration)."""

    metric: str | None = None
    expression: str | None = None
    min: float | None = None
    max: float | None = None
    aggregate: str = "max"

    @property
    def label(self) -> str:
        what = self.metric or self.expression
        bounds = [f">= {self.min:g}" if self.min is not None else "",
                  f"<= {self.max:g}" if self.max is not None else ""]
        return f"{what} {' and '.join(b for b in bounds if b)}"

    def slack(self, value: float) -> float:
        """How far ``value`` is outside the bounds (``<= 0``: it holds); NaN gives +inf."""
        if not math.isfinite(value):
            return math.inf
        parts = []
        if self.max is not None:
            parts.append(value - self.max)
        if self.min is not None:
            parts.append(self.min - value)
        return max(parts)


@dataclass(frozen=True)
class Score:
    """What a design scored: each objective's value (in the metric's unit and sense: a speed
    is positive whether maximised or minimised) and each constraint's slack; ``feasible``
    where every scenario ran and settled and every slack is ``<= 0``."""

    objectives: tuple[float, ...]
    slacks: tuple[float, ...]
    status: str
    message: str
    values: tuple[float, ...] = ()
    """Each constraint's value (its metric aggregated, or its expression)."""

    @property
    def feasible(self) -> bool:
        return self.status == "ok" and all(s <= 0 for s in self.slacks)


_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv}


MAX_EXPRESSION_CHARS = 500
"""The longest constraint expression accepted (characters): a geometry bound of a dozen
fields takes well under 200, and the bound keeps the parser's stack and memory small (Python's
parser runs out of memory on some 20 000 nested signs)."""

MAX_EXPRESSION_DEPTH = 32
"""The deepest expression tree accepted (nested operators and signs): far more than any
bound written by hand, and far below Python's recursion limit, which the evaluation walks."""

MAX_LITERAL = 1e12
"""The largest magnitude of a number written in an expression: the configuration's fields
are SI values (metres, kilograms, seconds) well below it, and a larger constant is a typo or
an overflow (a 400-digit integer fits no float)."""


def _depth(node: ast.AST) -> int:
    """The height of the expression tree under ``node`` (iterative, so a deep tree cannot
    exhaust the recursion limit while it is measured)."""
    height, stack = 0, [(node, 1)]
    while stack:
        item, level = stack.pop()
        height = max(height, level)
        stack.extend((child, level + 1) for child in ast.iter_child_nodes(item)
                     if not isinstance(child, (ast.Load, ast.operator, ast.unaryop)))
    return height


def _expression(text: str, where: str, path: str) -> ast.Expression:
    """The parsed geometry expression, refused unless it holds only numbers (of magnitude
    at most :data:`MAX_LITERAL`), field names and ``+ - * /``, in at most
    :data:`MAX_EXPRESSION_CHARS` characters and :data:`MAX_EXPRESSION_DEPTH` levels (never
    evaluated as Python)."""
    if len(text) > MAX_EXPRESSION_CHARS:
        raise fail(where, path, f"{len(text)} characters, more than {MAX_EXPRESSION_CHARS}; "
                   "write the bound with fewer terms")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, MemoryError, RecursionError):
        raise fail(where, path, f"cannot parse {shown(text)}; write e.g. "
                   "'panel.tip_chord - 2 * panel.span'") from None
    depth = _depth(tree.body)
    if depth > MAX_EXPRESSION_DEPTH:
        raise fail(where, path, f"nested {depth} levels deep, more than "
                   f"{MAX_EXPRESSION_DEPTH}; write the bound with fewer signs and brackets")
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            key = _dotted(node)
            if key is None or key not in FIELD_TYPES and key not in GEOMETRY_ARGS:
                raise fail(where, path, f"{shown(key or ast.unparse(node))} is not a "
                           "section.field of the configuration")
            if FIELD_TYPES.get(key, "float") not in ("float", "int"):
                raise fail(where, path, f"{key} is not a number")
        elif not isinstance(node, (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Constant,
                                   ast.Name, ast.Load, ast.USub, ast.UAdd, *_OPS)):
            raise fail(where, path, f"only numbers, section.field names and + - * / are "
                       f"allowed, got {shown(ast.unparse(node))}")
        elif isinstance(node, ast.Constant) and (not isinstance(node.value, (int, float))
                                                 or isinstance(node.value, bool)):
            raise fail(where, path, f"only numbers are allowed, got {shown(node.value)}")
        elif isinstance(node, ast.Constant) and not abs(node.value) <= MAX_LITERAL:
            raise fail(where, path, f"the number {shown(node.value)} is beyond "
                       f"{MAX_LITERAL:g} in magnitude (write SI values)")
        elif isinstance(node, ast.Name) and not isinstance(getattr(node, "ctx", None),
                                                           ast.Load):
            raise fail(where, path, f"unexpected {shown(node.id)}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and not _inside_attribute(tree, node):
            raise fail(where, path, f"{shown(node.id)} is not a section.field of the "
                       "configuration")
    return tree


@functools.lru_cache(maxsize=256)
def _tree(text: str) -> ast.Expression:
    """The parsed form of an expression :func:`_expression` has checked at load time (parsed
    once, not once per design)."""
    return ast.parse(text, mode="eval")


def _inside_attribute(tree: ast.AST, name: ast.Name) -> bool:
    return any(isinstance(n, ast.Attribute) and n.value is name for n in ast.walk(tree))


def _dotted(node: ast.Attribute) -> str | None:
    if isinstance(node.value, ast.Name):
        return f"{node.value.id}.{node.attr}"
    return None


def _field_value(config: Config, key: str) -> float:
    section, name = key.split(".")
    return float(getattr(getattr(config, section), name))


def _evaluate(node: ast.AST, config: Config) -> float:
    if isinstance(node, ast.Expression):
        return _evaluate(node.body, config)
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Attribute):
        return _field_value(config, _dotted(node) or "")
    if isinstance(node, ast.UnaryOp):
        value = _evaluate(node.operand, config)
        return -value if isinstance(node.op, ast.USub) else value
    assert isinstance(node, ast.BinOp)
    left, right = _evaluate(node.left, config), _evaluate(node.right, config)
    try:
        return _OPS[type(node.op)](left, right)
    except ZeroDivisionError:
        return math.nan


def definition_hash(definition: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no spaces) of a study's ``definition``:
    the identity of its evaluation store."""
    text = json.dumps(definition, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class DesignProblem:
    """A parsed, validated DESIGN.toml (see the module's docstring)."""

    base: Config
    variables: tuple[Variable, ...]
    objectives: tuple[Objective, ...]
    scenarios: tuple[Scenario, ...]
    constraints: tuple[Constraint, ...] = ()
    fixed: Mapping[str, Any] = field(default_factory=dict)
    algorithm: str = "nsga2"
    population: int = 16
    budget: int = 160
    seed: int = 1
    title: str = "Design"
    base_label: str = ""
    preset: str = "paper"
    """The preset of the base (the report runs the paper's fin types on it)."""
    store_type: ClassVar[type[EvaluationStore]] = EvaluationStore
    """The store its evaluations go to (:func:`foldfin.design.optimize.optimize` opens it)."""

    @property
    def definition(self) -> dict[str, Any]:
        """What determines every evaluation and the optimiser's path (JSON-ready)."""
        return {"base": self.base.to_dict(), "fixed": dict(self.fixed),
                "variables": [dataclasses.asdict(v) for v in self.variables],
                "objectives": [dataclasses.asdict(o) for o in self.objectives],
                "constraints": [dataclasses.asdict(c) for c in self.constraints],
                "scenarios": [dataclasses.asdict(s) for s in self.scenarios],
                "algorithm": self.algorithm, "population": self.population,
                "budget": self.budget, "seed": self.seed}

    @property
    def definition_hash(self) -> str:
        """:func:`definition_hash` of :attr:`definition` (a store's identity)."""
        return definition_hash(self.definition)

    def runs(self, budget: int | None = None) -> int:
        """The simulations of ``budget`` designs (default :attr:`budget`): one per scenario
        each."""
        return (self.budget if budget is None else budget) * len(self.scenarios)

    def check_runs(self, budget: int | None, where: str, path: str) -> None:
        """Refuse (ValueError ``where: path: ...``) ``budget`` designs (default
        :attr:`budget`) whose runs are more than :data:`~foldfin.sweep.spec.MAX_POINTS`,
        the most that a study builds and holds in memory (a sweep's bound)."""
        check_count(self.budget if budget is None else budget, len(self.scenarios), where,
                    path)

    @property
    def longest_run_s(self) -> float:
        """The simulated time of the longest run at the design space's corners (the cost
        estimate's run), s."""
        return max(float(self.config(self.values([corner] * len(self.variables)))
                         .run.duration) for corner in (0.0, 1.0))

    def values(self, u: Sequence[float]) -> dict[str, Any]:
        """The design at the optimiser's coordinates ``u`` (one in [0, 1] per variable)."""
        if len(u) != len(self.variables):
            raise ValueError(f"expected {len(self.variables)} coordinates, got {len(u)}")
        return {v.key: v.value(x) for v, x in zip(self.variables, u)}

    def config(self, values: Mapping[str, Any], scenario: Scenario | None = None) -> Config:
        """The configuration of the design ``values`` (key -> value) at ``scenario`` (the
        base's drive where ``None``): base, ``[fixed]``, the plain variables, then the
        geometry through :func:`~foldfin.model.inertia.with_geometry`."""
        config = design_config(self.base, self.fixed, values)
        return config if scenario is None else scenario.apply(config)

    @property
    def objective_columns(self) -> list[str]:
        """The column of each objective in a result's table: its metric, or
        ``<aggregate>_<metric>`` where one metric is aggregated two ways."""
        metrics = [o.metric for o in self.objectives]
        return [o.metric if metrics.count(o.metric) == 1 else f"{o.aggregate}_{o.metric}"
                for o in self.objectives]

    def evaluate(self, X: np.ndarray, store: StoreRun
                 ) -> tuple[np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Evaluate the designs at the optimiser's coordinates ``X`` (n x variables, each in
        [0, 1]) through ``store``, in the shape of pymoo's ``Problem._evaluate(x, out)``.

        Returns ``(F, G, rows)``: ``F`` (n x objectives) what pymoo minimises, each
        objective with the sign of its goal (a speed to maximise is ``-speed``), :data:`BIG`
        where unmeasured; ``G`` (n x (constraints + 1)) the constraints ``g <= 0``, every
        slack (at most :data:`BIG`) and ``g_run`` = 0 when every scenario ran and settled (1
        otherwise); ``rows`` one dict per design: the variables by key, each objective's
        value by :attr:`objective_columns`, each constraint's value and slack as
        ``constraint_<k>`` and ``slack_<k>``, ``feasible``, ``status`` and ``message``."""
        designs = [self.values(u) for u in X]
        built = [self.config(v, s) for v in designs for s in self.scenarios]
        outcomes = store.evaluate([c.to_dict() for c in built])
        columns = self.objective_columns
        k = len(self.scenarios)
        f, g, rows = [], [], []
        for j, values in enumerate(designs):
            score = self.score(values, outcomes[j * k:(j + 1) * k], built[j * k])
            f.append(np.array([minimised(v, o.goal)
                               for o, v in zip(self.objectives, score.objectives)]))
            g.append(np.array([*(min(s, BIG) for s in score.slacks),
                               0.0 if score.status == "ok" else 1.0]))
            rows.append({**values, **dict(zip(columns, score.objectives)),
                         **{f"constraint_{i + 1}": v for i, v in enumerate(score.values)},
                         **{f"slack_{i + 1}": s for i, s in enumerate(score.slacks)},
                         "feasible": score.feasible, "status": score.status,
                         "message": score.message})
        return np.array(f), np.array(g), rows

    def score(self, values: Mapping[str, Any], outcomes: Sequence[Mapping[str, Any]],
              config: Config | None = None) -> Score:
        """The :class:`Score` of design ``values`` from one outcome per scenario (in
        :attr:`scenarios`' order; :func:`foldfin.sweep.task.run_point`'s form); ``config``
        is the design's configuration at any scenario, where already built (the geometry
        constraints read it; the scenario sets only the drive)."""
        if len(outcomes) != len(self.scenarios):
            raise ValueError(f"expected {len(self.scenarios)} outcomes, got {len(outcomes)}")
        status, message = "ok", ""
        for scenario, outcome in zip(self.scenarios, outcomes):
            if outcome["status"] != "ok":
                status = "infeasible"
                message = f"{scenario.label}: {outcome['status']}: {outcome['message']}"
                break

        def metric(name: str, how: str) -> float:
            got = []
            for outcome in outcomes:
                value = (outcome.get("metrics") or {}).get(name)
                got.append(math.nan if value is None else float(value))
            if any(math.isnan(g) for g in got):
                return math.nan
            return aggregate(got, how)

        objectives = tuple(metric(o.metric, o.aggregate) for o in self.objectives)
        if config is None and any(c.expression is not None for c in self.constraints):
            config = self.config(values)
        values = tuple(metric(c.metric, c.aggregate) if c.metric is not None
                       else _evaluate(_tree(c.expression or ""), config)
                       for c in self.constraints)
        slacks = tuple(c.slack(v) for c, v in zip(self.constraints, values))
        if status == "ok" and any(math.isnan(v) for v in objectives):
            status, message = "infeasible", "an objective could not be measured"
        return Score(objectives, slacks, status, message, values)


def check_scenarios(config: Config, scenarios: Sequence[Scenario], where: str,
                    path: str = "scenarios") -> None:
    """Refuse (ValueError ``where: path: ...``) a scenario in which the run of
    ``config`` (the base with ``[fixed]``) cannot run (:func:`~foldfin.model.scenario.
    check_run`: too short to settle, too large to hold), once, before any design is built."""
    for scenario in scenarios:
        try:
            check_run(scenario.apply(config))
        except ValueError as exc:
            raise fail(where, path, f"{scenario.label}: {exc}") from None


def check_count(samples: int, runs_each: int, where: str, path: str,
                what: str = "designs") -> None:
    """Refuse (ValueError ``where: path: ...``) a study of ``samples`` designs (or samples:
    ``what``) of ``runs_each`` runs each whose runs are more than
    :data:`~foldfin.sweep.spec.MAX_POINTS`: the most a study builds and holds in memory, a
    sweep's bound (each run's configuration is built and validated before the first
    starts)."""
    if samples * runs_each > MAX_POINTS:
        raise fail(where, path, f"{shown(samples)} {what} x {runs_each} run(s) each are "
                   f"{samples * runs_each:,} runs, more than the {MAX_POINTS:,} a study "
                   "holds; lower it or split the study")


def problem_from_dict(doc: Mapping[str, Any], where: str = "design",
                      folder: Path | None = None) -> DesignProblem:
    """A :class:`DesignProblem` from a parsed DESIGN.toml; every problem raises ValueError
    ``where: section.field: ...`` before anything runs. ``folder`` resolves ``config``."""
    for key in ("controller", "gain", "course"):
        if key in doc:
            raise fail(where, key, "a DESIGN.toml runs no controller; searching gains and fin "
                       "together is a TUNE.toml with [[variable]] (foldfin tune, "
                       "docs/control.md)")
    doc = validate(DESIGN_FILE, doc, where)
    study = read_base(doc, where, folder)
    base, preset, label, fixed = study.config, study.preset, study.label, study.fixed
    variables = read_variables(doc["variable"], where, fixed)
    objectives = read_objectives(doc["objective"], where, Objective, "mean")
    constraints = []
    for k, raw in enumerate(doc.get("constraint", []), start=1):
        path = f"constraint[{k}]"
        if ("metric" in raw) == ("expression" in raw):
            raise fail(where, path, "give a metric or an expression (exactly one)")
        if "min" not in raw and "max" not in raw:
            raise fail(where, path, "give min, max or both")
        if "min" in raw and "max" in raw and not raw["min"] < raw["max"]:
            raise fail(where, path, f"min ({shown(raw['min'])}) must be below max "
                       f"({shown(raw['max'])})")
        if "expression" in raw:
            _expression(raw["expression"], where, f"{path}.expression")
        constraints.append(Constraint(raw.get("metric"), raw.get("expression"),
                                      raw.get("min"), raw.get("max"),
                                      raw.get("aggregate", "max")))
    scenarios_doc = doc.get("scenarios", {})
    modes = scenarios_doc.get("modes", [base.drive.mode])
    frequencies = scenarios_doc.get("frequencies", [base.drive.frequency])
    scenarios = tuple(Scenario(m, float(f)) for m in modes for f in frequencies)
    if len(set(scenarios)) != len(scenarios):
        raise fail(where, "scenarios", "a mode or a frequency appears twice")
    algo = doc.get("algorithm", {})
    name = algo.get("name", "nsga2")
    population = algo.get("population", 16)
    budget = algo.get("budget", 10 * population)
    if budget < population:
        raise fail(where, "algorithm.budget", f"{budget} evaluations are fewer than one "
                   f"generation (population = {population})")
    check_count(budget, len(scenarios), where,
                "algorithm.budget" if "budget" in algo else "algorithm.population")
    if name == "nsga2" and len(objectives) > 2:
        raise fail(where, "algorithm.name", f"nsga2 is for one or two objectives, here "
                   f"{len(objectives)}: use nsga3 or smsemoa")
    problem = DesignProblem(base=base, variables=tuple(variables),
                            objectives=tuple(objectives), scenarios=scenarios,
                            constraints=tuple(constraints), fixed=fixed, algorithm=name,
                            population=population, budget=budget, seed=algo.get("seed", 1),
                            title=doc.get("title", "Design"), base_label=label,
                            preset=preset)
    # every corner of the design space and every choice builds and can run in every
    # scenario, and every expression can be evaluated somewhere: a bad bound or choice shows
    # now, not once per design
    check_scenarios(base.with_overrides(fixed), scenarios, where)
    corners = []
    for corner in (0.0, 1.0):
        values = problem.values([corner] * len(variables))
        try:
            for scenario in scenarios:
                check_run(problem.config(values, scenario))
        except ValueError as exc:
            raise fail(where, "variable", f"the design at every variable's "
                       f"{'low' if corner == 0 else 'high'} end cannot be built or run: {exc}") \
                from None
        corners.append(problem.config(values))
    low = problem.values([0.0] * len(variables))
    for i, variable in enumerate(variables):
        for j, choice in enumerate(variable.choices, start=1):
            try:
                for scenario in scenarios:
                    check_run(problem.config({**low, variable.key: choice}, scenario))
            except ValueError as exc:
                raise fail(where, f"variable[{i + 1}].choices[{j}]", f"{shown(choice)}: the "
                           f"design with it (the other variables at their low end) cannot be "
                           f"built or run: {exc}") from None
    corners.append(problem.config(problem.values([0.5] * len(variables))))
    planar = next((c for c in corners if c.body3d.dynamics != "six-dof"), None)
    for k, item in enumerate([*objectives, *constraints]):
        if planar is not None and item.metric in DEPTH_METRICS:
            path = (f"objective[{k + 1}].metric" if k < len(objectives)
                    else f"constraint[{k - len(objectives) + 1}].metric")
            raise fail(where, path, f"{item.metric} is a metric of the six-DOF robot, but "
                       f"the designs run body3d.dynamics = {shown(planar.body3d.dynamics)}; "
                       "set body3d.dynamics = \"six-dof\" in [fixed]")
    for k, constraint in enumerate(constraints, start=1):
        if constraint.expression is not None and not any(
                math.isfinite(_evaluate(_tree(constraint.expression), c)) for c in corners):
            raise fail(where, f"constraint[{k}].expression", f"{shown(constraint.expression)} "
                       "has no finite value at the low, middle or high end of every "
                       "variable (a division by zero?)")
    return problem


def load_design(path: str | Path) -> DesignProblem:
    """Read and validate a DESIGN.toml (relative paths from its folder)."""
    path = Path(path)
    doc = read_study(path, "one [[variable]] and one [[objective]]", "docs/design.md")
    return problem_from_dict(doc, str(path), path.parent)
