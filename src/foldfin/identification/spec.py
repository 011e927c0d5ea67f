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


def _bool(table: Mapping[str, Any], key: str, default: bool, where: str) -> bool:
    """A TOML boolean: a string such as "false" is refused (``bool("false")`` is True)."""
    value = table.get(key, default)
    if not isinstance(value, bool):
        raise ValueError(f"{where} {key}: expected true or false (unquoted), got {shown(value)}")
    return value


def _int(table: Mapping[str, Any], key: str, default: int, where: str, *,
         minimum: int) -> int:
    """A TOML integer >= ``minimum``: no string, bool or fractional float is coerced."""
    value = table.get(key, default)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{where} {key}: expected an integer, got {shown(value)}")
    if value < minimum:
        raise ValueError(f"{where} {key}: must be >= {minimum}, got {shown(value)}")
    return value


def _number(table: Mapping[str, Any], key: str, default: float, where: str, *,
            low: float = -math.inf, high: float = math.inf, low_open: bool = False,
            high_open: bool = False) -> float:
    """A finite TOML number in [low, high] (an end open where told); no string is coerced."""
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise ValueError(f"{where} {key}: expected a finite number, got {shown(value)}")
    if value < low or (low_open and value == low) or value > high \
            or (high_open and value == high):
        lo, hi = "(" if low_open else "[", ")" if high_open else "]"
        raise ValueError(f"{where} {key}: must be in {lo}{low:g}, {high:g}{hi}, "
                         f"got {shown(value)}")
    return float(value)


def _check_fit(fit: Mapping[str, Any], where: str) -> None:
    """The ``[fit]`` values, typed and in range (confidence and max_corr are fractions)."""
    w = f"{where}: [fit]"
    _int(fit, "workers", 0, w, minimum=0)
    _int(fit, "seed", 0, w, minimum=0)
    _int(fit, "max_nfev", 40, w, minimum=1)
    _number(fit, "confidence", 0.95, w, low=0.0, high=1.0, low_open=True, high_open=True)
    _number(fit, "max_corr", 0.95, w, low=0.0, high=1.0, low_open=True)
    _number(fit, "fd_step", 5e-3, w, low=0.0, low_open=True)
    _number(fit, "max_rel_se", 0.5, w, low=0.0, low_open=True)
    _number(fit, "max_condition", 1e4, w, low=1.0)


def _check_parameter(spec: Mapping[str, Any], where: str) -> None:
    for key in ("initial", "lower", "upper"):
        if key in spec:
            _number(spec, key, 0.0, where)
    if "scale" in spec and spec["scale"] is not None:
        _number(spec, "scale", 1.0, where, low=0.0, low_open=True)
    _bool(spec, "frozen", False, where)
    if "label" in spec and not isinstance(spec["label"], str):
        raise ValueError(f"{where} label: expected a string, got {shown(spec['label'])}")


def _names(st: Mapping[str, Any], key: str, where: str) -> tuple[str, ...] | None:
    if key not in st:
        return None
    value = st[key]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"{where}: {key}: expected a list of names, got {shown(value)}")
    return tuple(value)


def load_fit_spec(path: str | Path) -> FitSpec:
    """Parse and check a FIT.toml; every problem raises ValueError naming file and key."""

    path = Path(path)
    doc = read_toml(path)
    where = str(path)
    if not doc:
        raise ValueError(f"{where}: the file is empty; give at least [bench] records, "
                         "[body] drop_test or [records] swim with a [[stage]] "
                         "(docs/identification.md)")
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
        for key, spec in params.items():
            _check_parameter(spec, f"{sw}: parameters.{shown(key, quoted=False)}")
        method = st.get("method", "multistart")
        if method not in ("multistart", "de", "local"):
            raise ValueError(f"{sw}: method: must be multistart, de or local; got {shown(method)}")
        name = st.get("name", f"stage {k}")
        if not isinstance(name, str):
            raise ValueError(f"{sw}: name: expected a string, got {shown(name)}")
        frequencies = None
        if "frequencies" in st:
            raw = st["frequencies"]
            if not isinstance(raw, list):
                raise ValueError(f"{sw}: frequencies: expected a list of numbers in Hz, got "
                                 f"{shown(raw)}")
            frequencies = tuple(_number({"frequencies": f}, "frequencies", 0.0, sw + ":",
                                        low=0.0, low_open=True) for f in raw)
        stages.append(StageSpec(
            name=name,
            parameters={str(key): dict(v) for key, v in params.items()},
            modes=_names(st, "modes", sw), frequencies=frequencies,
            experiments=_names(st, "experiments", sw),
            method=method, starts=_int(st, "starts", 8, sw + ":", minimum=1),
            refine=_int(st, "refine", 1, sw + ":", minimum=1),
            objective=dict(obj), de_popsize=_int(st, "de_popsize", 5, sw + ":", minimum=1),
            de_maxiter=_int(st, "de_maxiter", 8, sw + ":", minimum=1)))
    _check_fit(fit, where)
    for key in ("fin",):
        if key in bench and not isinstance(bench[key], str):
            raise ValueError(f"{where}: [bench] {key}: expected a string, got {shown(bench[key])}")
    if "drop_test" in body and not isinstance(body["drop_test"], str):
        raise ValueError(f"{where}: [body] drop_test: expected a path, got "
                         f"{shown(body['drop_test'])}")
    if "frequency_hz" in report:
        _number(report, "frequency_hz", 0.0, f"{where}: [report]", low=0.0, low_open=True)
    spec = FitSpec(
        path=path, base=base, base_label=label, truth=truth,
        bench_records=_str_list(bench.get("records"), f"{where}: [bench] records"),
        bench_fin=bench.get("fin"), bench_apply=_bool(bench, "apply", True, f"{where}: [bench]"),
        drop_test=body.get("drop_test"), added_mass=added,
        apply_drag=_bool(body, "apply_drag", True, f"{where}: [body]"),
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
    if not (spec.bench_records or spec.drop_test or spec.stages):
        raise ValueError(f"{where}: nothing to identify: give [bench] records, [body] "
                         "drop_test or a [[stage]] (docs/identification.md)")
    return spec


def objective_from(values: Mapping[str, Any]) -> Objective:
    """The :class:`Objective` of an ``[objective]`` table (lists become tuples)."""
    kwargs = dict(values)
    if "hinge_channels" in kwargs:
        kwargs["hinge_channels"] = tuple(kwargs["hinge_channels"])
    if "offset_bounds_s" in kwargs:
        kwargs["offset_bounds_s"] = tuple(float(v) for v in kwargs["offset_bounds_s"])
    return Objective(**kwargs)


