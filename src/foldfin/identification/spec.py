"""``FIT.toml``: the identification's input file, read and validated into a :class:`FitSpec`.

See ``docs/identification.md`` for the format; every problem is reported as one line naming
the file and the field before anything is fitted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foldfin.config.files import check_key, read_base, read_study
from foldfin.config.params import MODES, Config
from foldfin.formats.schema import (
    Boolean,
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
from foldfin.formats.toml import read_toml
from foldfin.identification.fit_methods import (
    METHODS,
    DifferentialEvolution,
    FitMethod,
    Local,
    Multistart,
)
from foldfin.identification.fit_stats import IdentifiabilityLimits
from foldfin.identification.swim import SwimObjective
from foldfin.parallel.pool import check_workers

__all__ = ["FIT_FILE", "OBJECTIVE", "PARAMETER", "STAGE", "TRUTH_FILE", "FitSpec", "StageSpec",
           "load_fit_spec", "method_from", "objective_from"]

_PATH = Text(what="a path")
_PATHS = ListOf(_PATH, single=True, what="a path or a list of paths")
_NAME = Text(what="a name")
_WEIGHT = Number(low=0.0)

OBJECTIVE = Table({
    "radius": _WEIGHT, "speed": _WEIGHT, "hinge": _WEIGHT, "panels": _WEIGHT,
    "hinge_channels": ListOf(_NAME, min_len=1),
    "steady_from_s": Number(unit="s"),
    "pre_drive_s": Number(low=0.0, unit="s"),
    "offset_bounds_s": ListOf(Number(unit="s"), min_len=2, max_len=2,
                              what="a list of two numbers [lower, upper] (s)"),
    "sample_rate_hz": Number(low=0.0, low_open=True, unit="Hz"),
})
"""``[objective]`` and a stage's ``objective``: the fields of :class:`SwimObjective`."""

PARAMETER = Table({
    "initial": Number(), "lower": Number(), "upper": Number(), "frozen": Boolean(),
    "scale": Number(low=0.0, low_open=True), "label": Text(empty=True),
}, what="a table such as { initial = 1.0, lower = 0.1, upper = 10 }")
"""One entry of a stage's ``parameters``."""

STAGE = Table({
    "name": Text(), "modes": ListOf(Text(choices=MODES), min_len=1),
    "frequencies": ListOf(Number(low=0.0, low_open=True, unit="Hz"), min_len=1),
    "experiments": ListOf(_NAME, min_len=1),
    "method": Text(choices=tuple(METHODS)),
    "starts": Integer(minimum=1), "refine": Integer(minimum=1),
    "parameters": Table(extra=PARAMETER, nonempty=True,
                        what="a table of parameters (section.field = { initial, lower, "
                             "upper })"),
    "objective": OBJECTIVE,
    "de_popsize": Integer(minimum=1), "de_maxiter": Integer(minimum=1),
}, required=("parameters",))
"""One ``[[stage]]``."""

_BENCH_TRUTH = Table({"k_soft": Number(low=0.0, low_open=True),
                      "k_stiff": Number(low=0.0, low_open=True),
                      "damping": Number(low=0.0)})
TRUTH_FILE = Table({
    "note": Text(empty=True), "seed": Integer(minimum=0),
    "values": Table(extra=Number(), what="a table of section.field = value"),
    "drop_test": Table(extra=Number(), what="a table of name = number"),
    "bench": Table(extra=_BENCH_TRUTH, what="a table of [bench.FIN] tables"),
})
"""The ``truth`` file of a FIT.toml (synthetic data: the values the records were made with,
shown beside the estimates in the report); typed before anything is fitted."""

FIT_FILE = Table({
    "title": Text(), "config": _PATH, "preset": _NAME, "fin": _NAME, "truth": _PATH,
    "bench": Table({"records": _PATHS, "fin": _NAME, "apply": Boolean()}),
    "body": Table({"drop_test": _PATH, "added_mass": Text(choices=("config", "spheroid")),
                   "apply_drag": Boolean()}),
    "records": Table({"swim": _PATHS}),
    "objective": OBJECTIVE,
    "fit": Table({
        "workers": Integer(minimum=0), "seed": Integer(minimum=0),
        "confidence": Number(low=0.0, high=1.0, low_open=True, high_open=True),
        "fd_step": Number(low=0.0, low_open=True), "max_nfev": Integer(minimum=1),
        "max_rel_se": Number(low=0.0, low_open=True),
        "max_corr": Number(low=0.0, high=1.0, low_open=True),
        "max_condition": Number(low=1.0),
    }),
    "stage": TableList(STAGE),
    "report": Table({"frequency_hz": Number(low=0.0, low_open=True, unit="Hz"),
                     "title": Text()}),
})
"""The whole of a FIT.toml (docs/identification.md); every field is typed here and nowhere
else."""
_LIMIT_KEYS = ("max_rel_se", "max_corr", "max_condition")


@dataclass
class StageSpec:
    """One ``[[stage]]`` of a FIT.toml."""

    name: str
    parameters: dict[str, dict[str, Any]]
    modes: tuple[str, ...] | None = None
    frequencies: tuple[float, ...] | None = None
    experiments: tuple[str, ...] | None = None
    method: FitMethod = field(default_factory=Multistart)
    """The stage's method, from ``method`` and its options (:func:`method_from`)."""
    objective: dict[str, Any] = field(default_factory=dict)


def method_from(stage: Mapping[str, Any]) -> FitMethod:
    """The method of a ``[[stage]]`` table (typed by :data:`STAGE`): ``method`` (default
    ``"multistart"``) with its own options, ``starts`` and ``refine`` for a multistart,
    ``de_popsize`` and ``de_maxiter`` for differential evolution; an option of another
    method (:attr:`stage_keys` of each) is refused, naming it and the method it belongs to."""
    name = stage.get("method", Multistart.name)
    for other in METHODS.values():
        for key in other.stage_keys if other.name != name else ():
            if key in stage:
                raise ValueError(f"{key}: an option of method {shown(other.name)}, not of "
                                 f"method {shown(name)}; remove it or set method = "
                                 f"{shown(other.name)}")
    if name == Multistart.name:
        method: FitMethod = Multistart(starts=stage.get("starts", 8),
                                       refine=stage.get("refine", 1))
    elif name == DifferentialEvolution.name:
        method = DifferentialEvolution(popsize=stage.get("de_popsize", 5),
                                       maxiter=stage.get("de_maxiter", 8))
    else:
        method = Local()
    method.check_cost(sum(not p.get("frozen", False)
                          for p in stage.get("parameters", {}).values()))
    return method


_METHOD_KEYS = {"multistart.starts": "starts", "multistart.refine": "refine",
                "de.popsize": "de_popsize", "de.maxiter": "de_maxiter"}
"""A method's field -> its key in a ``[[stage]]``."""


def _method(stage: Mapping[str, Any], where: str, k: int) -> FitMethod:
    """:func:`method_from`, its refusal naming the stage's key."""
    try:
        return method_from(stage)
    except ValueError as exc:
        field_name, _, problem = str(exc).partition(": ")
        raise fail(where, f"stage[{k}].{_METHOD_KEYS.get(field_name, field_name)}",
                   problem) from None


@dataclass
class FitSpec:
    """A parsed FIT.toml."""

    path: Path
    base: Config
    base_label: str
    truth: dict[str, Any] | None
    bench_records: list[str]
    bench_fin: str | None
    bench_apply: bool
    drop_test: str | None
    added_mass: str
    apply_drag: bool
    swim_records: list[str]
    objective: dict[str, Any]
    fit: dict[str, Any]
    stages: list[StageSpec]
    report: dict[str, Any]
    title: str
    limits: IdentifiabilityLimits = field(default_factory=IdentifiabilityLimits)
    """Where the stages' identifiability diagnostics warn (``[fit] max_rel_se``, ``max_corr``,
    ``max_condition``)."""

    def resolve(self, relative: str) -> Path:
        p = Path(relative)
        return p if p.is_absolute() else self.path.parent / p


def load_fit_spec(path: str | Path) -> FitSpec:
    """Parse and check a FIT.toml; every problem raises ValueError naming file and field
    (:data:`FIT_FILE` types every field; the configuration keys, the objective and the
    configuration are checked after it)."""

    path = Path(path)
    where = str(path)
    doc = read_study(path, "[bench] records, [body] drop_test or [records] swim with a "
                     "[[stage]]", "docs/identification.md")
    doc = validate(FIT_FILE, doc, where)
    study = read_base(doc, where, path.parent)
    base, label = study.config, study.label
    truth = None
    if "truth" in doc:
        truth_path = path.parent / doc["truth"]
        truth = validate(TRUTH_FILE, read_toml(truth_path), str(truth_path))
        for key in truth.get("values", {}):
            try:
                check_key(key, echo=False)
            except ValueError as exc:
                raise fail(str(truth_path), f"values.{shown(key, quoted=False)}",
                           str(exc)) from None
    bench, body, records = doc.get("bench", {}), doc.get("body", {}), doc.get("records", {})
    report, fit = doc.get("report", {}), doc.get("fit", {})
    if fit.get("workers", 0):
        try:
            check_workers(fit["workers"], "workers")
        except ValueError as exc:
            raise fail(where, "fit.workers", str(exc).partition(": ")[2]) from None
    stages = [StageSpec(
        name=st.get("name", f"stage {k}"), parameters=st["parameters"],
        modes=tuple(st["modes"]) if "modes" in st else None,
        frequencies=tuple(st["frequencies"]) if "frequencies" in st else None,
        experiments=tuple(st["experiments"]) if "experiments" in st else None,
        method=_method(st, where, k), objective=st.get("objective", {}))
        for k, st in enumerate(doc.get("stage", []), start=1)]
    spec = FitSpec(
        path=path, base=base, base_label=label, truth=truth,
        bench_records=bench.get("records", []), bench_fin=bench.get("fin"),
        bench_apply=bench.get("apply", True), drop_test=body.get("drop_test"),
        added_mass=body.get("added_mass", "config"), apply_drag=body.get("apply_drag", True),
        swim_records=records.get("swim", []), objective=doc.get("objective", {}),
        fit=fit, stages=stages, report=report,
        title=doc.get("title", report.get("title", f"Identification: {path.name}")),
        limits=IdentifiabilityLimits(**{k: float(fit[k]) for k in _LIMIT_KEYS if k in fit}))
    # what the schema cannot say: the parameters are configuration fields, the weights of an
    # objective are not all zero, a stage's bounds enclose its initial value
    for k, st in enumerate(spec.stages, start=1):
        for key, par in st.parameters.items():
            at = f"stage[{k}].parameters.{shown(key, quoted=False)}"
            try:
                check_key(key, echo=False)
            except ValueError as exc:
                raise fail(where, at, str(exc)) from None
            lo, hi = par.get("lower", -math.inf), par.get("upper", math.inf)
            if not lo < hi:
                raise fail(where, at, f"lower ({shown(lo)}) must be below upper ({shown(hi)})")
    for at, values in [("objective", spec.objective)] + [
            (f"stage[{k}].objective", {**spec.objective, **st.objective})
            for k, st in enumerate(spec.stages, start=1)]:
        try:
            objective_from(values)
        except (ValueError, TypeError) as exc:
            raise fail(where, at, str(exc).removeprefix("objective").lstrip(".: ")) from None
    if not (spec.bench_records or spec.drop_test or spec.stages):
        raise ValueError(f"{where}: nothing to identify: give [bench] records, [body] "
                         "drop_test or a [[stage]] (docs/identification.md)")
    return spec


def objective_from(values: Mapping[str, Any]) -> SwimObjective:
    """The :class:`SwimObjective` of an ``[objective]`` table (lists become tuples)."""
    kwargs = dict(values)
    if "hinge_channels" in kwargs:
        kwargs["hinge_channels"] = tuple(kwargs["hinge_channels"])
    if "offset_bounds_s" in kwargs:
        kwargs["offset_bounds_s"] = tuple(float(v) for v in kwargs["offset_bounds_s"])
    return SwimObjective(**kwargs)


