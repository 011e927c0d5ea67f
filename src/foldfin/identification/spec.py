"""``FIT.toml``: the identification's input file, read and validated into a :class:`FitSpec`.

See ``docs/identification.md`` for the format; every problem is reported as one line naming
the file and the field before anything is fitted.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foldfin.config.files import build_config, check_key
from foldfin.config.params import Config
from foldfin.formats.text import shown
from foldfin.formats.toml import read_toml
from foldfin.identification.swim import Objective

__all__ = ["FitSpec", "StageSpec", "load_fit_spec", "objective_from"]

_TOP = {"config", "preset", "fin", "truth", "bench", "body", "records", "objective", "fit",
        "stage", "report", "title"}
_BENCH = {"records", "fin", "apply"}
_BODY = {"drop_test", "added_mass", "apply_drag"}
_RECORDS = {"swim"}
_OBJECTIVE = {"radius", "speed", "hinge", "panels", "hinge_channels", "steady_from_s",
              "pre_drive_s", "offset_bounds_s", "sample_rate_hz"}
_FIT = {"workers", "seed", "confidence", "fd_step", "max_nfev", "max_rel_se", "max_corr",
        "max_condition"}
_STAGE = {"name", "modes", "frequencies", "experiments", "method", "starts", "refine",
          "parameters", "objective", "de_popsize", "de_maxiter"}
_PARAM = {"initial", "lower", "upper", "frozen", "scale", "label"}
_REPORT = {"frequency_hz", "title"}


@dataclass
class StageSpec:
    """One ``[[stage]]`` of a FIT.toml."""

    name: str
    parameters: dict[str, dict[str, Any]]
    modes: tuple[str, ...] | None = None
    frequencies: tuple[float, ...] | None = None
    experiments: tuple[str, ...] | None = None
    method: str = "multistart"
    starts: int = 8
    refine: int = 1
    objective: dict[str, Any] = field(default_factory=dict)
    de_popsize: int = 5
    de_maxiter: int = 8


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

    def resolve(self, relative: str) -> Path:
        p = Path(relative)
        return p if p.is_absolute() else self.path.parent / p


def _table(doc: Mapping[str, Any], key: str, allowed: set[str], where: str) -> dict[str, Any]:
    value = doc.get(key, {})
    if not isinstance(value, Mapping):
        raise ValueError(f"{where}: [{key}]: expected a table, got {shown(value)}")
    unknown = set(value) - allowed
    if unknown:
        raise ValueError(f"{where}: [{key}] {shown(sorted(unknown)[0], quoted=False)}: "
                         "unknown key; known: "
                         f"{', '.join(sorted(allowed))}")
    return dict(value)


def _str_list(value: Any, where: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        return [value]
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return list(value)
    raise ValueError(f"{where}: expected a path or a list of paths, got {shown(value)}")


def load_fit_spec(path: str | Path) -> FitSpec:
    """Parse and check a FIT.toml; every problem raises ValueError naming file and key."""

    path = Path(path)
    doc = read_toml(path)
    where = str(path)
    unknown = set(doc) - _TOP
    if unknown:
        raise ValueError(f"{where}: {shown(sorted(unknown)[0], quoted=False)}: unknown key; known: "
                         f"{', '.join(sorted(_TOP))}")
    if "config" in doc:
        cfg_path = Path(doc["config"]) if Path(str(doc["config"])).is_absolute() \
            else path.parent / str(doc["config"])
        base, preset, fin = build_config(cfg_path, preset=doc.get("preset"),
                                         fin=doc.get("fin"))
        label = f"{doc['config']} ({preset}, {fin})"
    else:
        base, preset, fin = build_config(None, preset=doc.get("preset"), fin=doc.get("fin"))
        label = f"preset {preset}, fin {fin}"
    truth = None
    if "truth" in doc:
        tpath = path.parent / str(doc["truth"])
        truth = read_toml(tpath)
    bench = _table(doc, "bench", _BENCH, where)
    body = _table(doc, "body", _BODY, where)
    records = _table(doc, "records", _RECORDS, where)
    objective = _table(doc, "objective", _OBJECTIVE, where)
    fit = _table(doc, "fit", _FIT, where)
    report = _table(doc, "report", _REPORT, where)
    added = body.get("added_mass", "config")
    if added not in ("config", "spheroid"):
        raise ValueError(f"{where}: [body] added_mass: must be 'config' or 'spheroid', got "
                         f"{shown(added)}")
    raw_stages = doc.get("stage", [])
    if not isinstance(raw_stages, list):
        raise ValueError(f"{where}: stage: expected [[stage]] tables")
    stages = []
    for k, st in enumerate(raw_stages, start=1):
        sw = f"{where}: [[stage]] {k}"
        if not isinstance(st, Mapping):
            raise ValueError(f"{sw}: expected a table")
        bad = set(st) - _STAGE
        if bad:
            raise ValueError(f"{sw}: {shown(sorted(bad)[0], quoted=False)}: unknown key; known: "
                             f"{', '.join(sorted(_STAGE))}")
        params = st.get("parameters")
        if not isinstance(params, Mapping) or not params:
            raise ValueError(f"{sw}: parameters: give at least one parameter")
        for key, spec in params.items():
            if not isinstance(spec, Mapping):
                raise ValueError(f"{sw}: parameters.{shown(key, quoted=False)}: expected a "
                                 "table such as "
                                 "{ initial = 1.0, lower = 0.1, upper = 10 }")
            badp = set(spec) - _PARAM
            if badp:
                raise ValueError(f"{sw}: parameters.{shown(key, quoted=False)}."
                                 f"{shown(sorted(badp)[0], quoted=False)}: unknown key; "
                                 f"known: {', '.join(sorted(_PARAM))}")
        obj = st.get("objective", {})
        if not isinstance(obj, Mapping) or set(obj) - _OBJECTIVE:
            raise ValueError(f"{sw}: objective: expected a table of "
                             f"{', '.join(sorted(_OBJECTIVE))}")
        method = st.get("method", "multistart")
        if method not in ("multistart", "de", "local"):
            raise ValueError(f"{sw}: method: must be multistart, de or local; got {shown(method)}")
        stages.append(StageSpec(
            name=str(st.get("name", f"stage {k}")),
            parameters={str(key): dict(v) for key, v in params.items()},
            modes=tuple(st["modes"]) if "modes" in st else None,
            frequencies=tuple(float(f) for f in st["frequencies"]) if "frequencies" in st
            else None,
            experiments=tuple(st["experiments"]) if "experiments" in st else None,
            method=method, starts=int(st.get("starts", 8)), refine=int(st.get("refine", 1)),
            objective=dict(obj), de_popsize=int(st.get("de_popsize", 5)),
            de_maxiter=int(st.get("de_maxiter", 8))))
    spec = FitSpec(
        path=path, base=base, base_label=label, truth=truth,
        bench_records=_str_list(bench.get("records"), f"{where}: [bench] records"),
        bench_fin=bench.get("fin"), bench_apply=bool(bench.get("apply", True)),
        drop_test=body.get("drop_test"), added_mass=added,
        apply_drag=bool(body.get("apply_drag", True)),
        swim_records=_str_list(records.get("swim"), f"{where}: [records] swim"),
        objective=objective, fit=fit, stages=stages, report=report,
        title=str(doc.get("title", report.get("title", f"Identification: {path.name}"))))
    # validate the objective and the parameter keys now, not after the bench stage
    try:
        objective_from(spec.objective)
        for st in spec.stages:
            objective_from({**spec.objective, **st.objective})
            for key in st.parameters:

                check_key(key)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{where}: {exc}") from None
    return spec


def objective_from(values: Mapping[str, Any]) -> Objective:
    """The :class:`Objective` of an ``[objective]`` table (lists become tuples)."""
    kwargs = dict(values)
    if "hinge_channels" in kwargs:
        kwargs["hinge_channels"] = tuple(kwargs["hinge_channels"])
    if "offset_bounds_s" in kwargs:
        kwargs["offset_bounds_s"] = tuple(float(v) for v in kwargs["offset_bounds_s"])
    return Objective(**kwargs)


