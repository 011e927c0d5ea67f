"""The whole identification from one file, ``FIT.toml`` (``foldfin identify FIT.toml``).

Stages run in the paper's order (Sec. 4): bench tests set the joint (k_f, k_b, b_f), the drop
test sets C_D, the added masses come from the configuration or Lamb's spheroid, then each
``[[stage]]`` fits its parameters to the free-swimming records it selects, starting from the
configuration the previous stages left. A final validation simulates every experiment with the
fitted configuration. Paths in the file are relative to it. The format::

    config = "robot.toml"      # base configuration (foldfin simulate --config format), or:
    preset = "paper"           #   a preset and a fin type (defaults: paper, T2)
    fin = "T2"
    truth = "truth.toml"       # optional: known values (synthetic data), shown in the report

    [bench]                    # optional
    records = ["bench"]        # folders, globs or sidecars
    fin = "A"                  # the fin type whose Table I row sets the joint

    [body]                     # optional
    drop_test = "drop/drop_test.toml"
    added_mass = "config"      # or "spheroid" (Lamb's k-factors of body.semi_axis_a/b)

    [records]
    swim = ["swim"]            # the free-swimming records

    [objective]                # weights and options of swim.Objective
    radius = 1.0
    speed = 1.0
    hinge = 1.0
    panels = 0.0

    [fit]                      # optional: workers (0 = all cores), seed, confidence, fd_step,
    workers = 0                #   max_nfev, max_rel_se, max_corr, max_condition

    [[stage]]
    name = "hydrodynamics"
    modes = ["turn-left", "turn-right"]    # optional filters: modes, frequencies, experiments
    method = "multistart"                  # multistart | de | local
    starts = 8
    [stage.parameters]
    "body_hydro.lift_coefficient" = { initial = 9.8875, lower = 2.0, upper = 30.0 }
    "actuator.damping" = { frozen = true } # initial defaults to the current value

    [report]
    frequency_hz = 0.75        # the experiment shown in the Table III columns
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foldfin.formats.jsonable import jsonable
from foldfin.config.params import Config
from foldfin.identification.bench import BenchRow, bench_table
from foldfin.identification.body import AddedMass, DropFit, fit_drop_test, spheroid_added_mass
from foldfin.identification.fit import FitResult, Parameter, fit_parameters
from foldfin.identification.parallel import Evaluator, SimData
from foldfin.identification.records import Record, RecordError, load_record, load_records
from foldfin.identification.swim import Experiment, Objective, SwimProblem, group_experiments

__all__ = ["FitSpec", "IdentificationResult", "StageSpec", "identify", "load_fit_spec"]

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
        raise ValueError(f"{where}: [{key}]: expected a table, got {value!r}")
    unknown = set(value) - allowed
    if unknown:
        raise ValueError(f"{where}: [{key}] {sorted(unknown)[0]}: unknown key; known: "
                         f"{', '.join(sorted(allowed))}")
    return dict(value)


def _str_list(value: Any, where: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        return [value]
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return list(value)
    raise ValueError(f"{where}: expected a path or a list of paths, got {value!r}")


def load_fit_spec(path: str | Path) -> FitSpec:
    """Parse and check a FIT.toml; every problem raises ValueError naming file and key."""
    from foldfin.config.files import build_config, read_toml

    path = Path(path)
    doc = read_toml(path)
    where = str(path)
    unknown = set(doc) - _TOP
    if unknown:
        raise ValueError(f"{where}: {sorted(unknown)[0]}: unknown key; known: "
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
                         f"{added!r}")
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
            raise ValueError(f"{sw}: {sorted(bad)[0]}: unknown key; known: "
                             f"{', '.join(sorted(_STAGE))}")
        params = st.get("parameters")
        if not isinstance(params, Mapping) or not params:
            raise ValueError(f"{sw}: parameters: give at least one parameter")
        for key, spec in params.items():
            if not isinstance(spec, Mapping):
                raise ValueError(f"{sw}: parameters.{key}: expected a table such as "
                                 "{ initial = 1.0, lower = 0.1, upper = 10 }")
            badp = set(spec) - _PARAM
            if badp:
                raise ValueError(f"{sw}: parameters.{key}.{sorted(badp)[0]}: unknown key; "
                                 f"known: {', '.join(sorted(_PARAM))}")
        obj = st.get("objective", {})
        if not isinstance(obj, Mapping) or set(obj) - _OBJECTIVE:
            raise ValueError(f"{sw}: objective: expected a table of "
                             f"{', '.join(sorted(_OBJECTIVE))}")
        method = st.get("method", "multistart")
        if method not in ("multistart", "de", "local"):
            raise ValueError(f"{sw}: method: must be multistart, de or local; got {method!r}")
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
        _objective(spec.objective)
        for st in spec.stages:
            _objective({**spec.objective, **st.objective})
            for key in st.parameters:
                from foldfin.config.files import check_key

                check_key(key)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{where}: {exc}") from None
    return spec


def _objective(values: Mapping[str, Any]) -> Objective:
    kwargs = dict(values)
    if "hinge_channels" in kwargs:
        kwargs["hinge_channels"] = tuple(kwargs["hinge_channels"])
    if "offset_bounds_s" in kwargs:
        kwargs["offset_bounds_s"] = tuple(float(v) for v in kwargs["offset_bounds_s"])
    return Objective(**kwargs)


@dataclass
class IdentificationResult:
    """Everything :func:`identify` found."""

    spec: FitSpec
    initial_config: Config
    config: Config
    bench_rows: list[BenchRow]
    bench_row: BenchRow | None
    drop_fit: DropFit | None
    drop_record: Record | None
    spheroid: AddedMass
    stages: list[FitResult]
    experiments: list[Experiment]
    validation: SwimProblem | None
    validation_sims: list[SimData]
    validation_infos: list[dict[str, Any]]
    applied: dict[str, dict[str, float]]
    n_simulations: int
    wall_s: float
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return jsonable({
            "fit_file": str(self.spec.path), "base": self.spec.base_label,
            "bench": [r.to_dict() for r in self.bench_rows],
            "bench_fin": self.spec.bench_fin,
            "drop_test": None if self.drop_fit is None else {
                "drag_coefficient": self.drop_fit.drag_coefficient,
                "se": self.drop_fit.drag_coefficient_se, "ci95": self.drop_fit.ci95,
                "release_time_s": self.drop_fit.release_time,
                "terminal_speed_m_s": self.drop_fit.terminal_speed,
                "rms_residual_m": self.drop_fit.rms_residual},
            "spheroid_added_mass": {"m_x": self.spheroid.m_x, "m_y": self.spheroid.m_y,
                                    "J_z": self.spheroid.j_z, "k1": self.spheroid.k1,
                                    "k2": self.spheroid.k2, "k_rot": self.spheroid.k_rot},
            "added_mass_used": self.spec.added_mass,
            "applied": self.applied,
            "stages": [s.to_dict() for s in self.stages],
            "n_simulations": self.n_simulations, "wall_s": self.wall_s,
            "warnings": self.warnings,
        })


def _select(experiments: list[Experiment], st: StageSpec) -> list[Experiment]:
    out = []
    for e in experiments:
        if st.modes is not None and e.mode not in st.modes:
            continue
        if st.frequencies is not None and not any(abs(e.frequency - f) < 1e-9
                                                  for f in st.frequencies):
            continue
        if st.experiments is not None and e.name not in st.experiments:
            continue
        out.append(e)
    return out


def _parameters(st: StageSpec, config: Config) -> list[Parameter]:
    from foldfin.config.files import flatten

    flat = flatten(config)
    out = []
    for key, spec in st.parameters.items():
        initial = spec.get("initial", flat.get(key))
        out.append(Parameter(key, float(initial), float(spec.get("lower", -math.inf)),
                             float(spec.get("upper", math.inf)),
                             bool(spec.get("frozen", False)), spec.get("scale"),
                             spec.get("label")))
    return out


def _upstream(row: BenchRow | None, drop: DropFit | None,
              stages: list[FitResult]) -> dict[str, tuple[float, float]]:
    """Values and standard errors that earlier stages fixed (propagated into intervals)."""
    out: dict[str, tuple[float, float]] = {}
    if row is not None:
        for key, (v, e) in {"joint.k_soft": (row.k_soft, row.k_soft_se),
                            "joint.k_stiff": (row.k_stiff, row.k_stiff_se),
                            "joint.damping": (row.damping, row.damping_se)}.items():
            if math.isfinite(v) and math.isfinite(e):
                out[key] = (v, e)
    if drop is not None:
        out["body_hydro.drag_coefficient"] = (drop.drag_coefficient, drop.drag_coefficient_se)
    for st in stages:
        for e in st.estimates:
            if not e.frozen and math.isfinite(e.se):
                out[e.name] = (e.value, e.se)
    return out


def identify(fit_file: str | Path | FitSpec, out: str | Path | None = None, *,
             workers: int | None = None,
             progress: bool | Callable[[int, str], None] = False,
             report: bool = True, log: Callable[[str], None] | None = None
             ) -> IdentificationResult:
    """Run the pipeline of ``fit_file`` (see the module docstring); write the outputs into
    ``out`` when given: ``fit.json``, ``fitted.toml`` (reloadable with ``foldfin simulate
    --config``), ``table_I.md``/``.csv`` and, with ``report``, ``report.md``, ``report.html``
    and ``figures/``. ``workers`` overrides ``[fit] workers``. Bad input raises ValueError
    (RecordError for records) with one line naming the file, the column or key, the problem.
    """
    t0 = time.perf_counter()
    spec = fit_file if isinstance(fit_file, FitSpec) else load_fit_spec(fit_file)
    say = log or (lambda _msg: None)
    config = spec.base
    applied: dict[str, dict[str, float]] = {}
    warnings_out: list[str] = []

    # ---- bench (Sec. 4.2)
    rows: list[BenchRow] = []
    row = None
    if spec.bench_records:
        rows = bench_table(load_records([spec.resolve(p) for p in spec.bench_records],
                                        kinds=("load_deflection", "free_decay")))
        if spec.bench_fin is not None:
            row = next((r for r in rows if r.fin == spec.bench_fin), None)
            if row is None:
                raise ValueError(f"{spec.path}: [bench] fin: no bench records of fin "
                                 f"{spec.bench_fin!r} (found: {', '.join(r.fin for r in rows)})")
            if spec.bench_apply:
                over = row.joint_overrides()
                config = config.with_overrides(over)
                applied["bench"] = over
        say(f"bench: {len(rows)} fin type(s)")

    # ---- body (Sec. 4.4)
    sph = spheroid_added_mass(config.body.semi_axis_a, config.body.semi_axis_b,
                              config.fluid.density)
    if spec.added_mass == "spheroid":
        config = config.with_overrides(sph.overrides())
        applied["added_mass"] = sph.overrides()
    drop = drop_rec = None
    if spec.drop_test is not None:
        drop_rec = load_record(spec.resolve(spec.drop_test))
        if drop_rec.kind != "drop_test":
            raise RecordError(f"{drop_rec.sidecar_path}: kind: [body] drop_test needs a "
                              f"drop_test record, got {drop_rec.kind!r}")
        c = drop_rec.conditions.extra
        try:
            drop = fit_drop_test(
                drop_rec.time, drop_rec["x"], falling_mass=c["falling_mass_kg"],
                body_mass=c["body_mass_kg"],
                added_mass=c.get("added_mass_kg", config.body_hydro.added_mass_x),
                wetted_area=c["wetted_area_m2"],
                density=c.get("water_density_kg_m3", config.fluid.density),
                gravity=c.get("gravity_m_s2", config.fluid.gravity))
        except ValueError as exc:
            raise RecordError(f"{drop_rec.data_path}: column 'x': {exc}") from None
        if spec.apply_drag:
            config = config.with_overrides({"body_hydro.drag_coefficient":
                                            drop.drag_coefficient})
            applied["drop_test"] = {"body_hydro.drag_coefficient": drop.drag_coefficient}
        say(f"drop test: C_D = {drop.drag_coefficient:.5g} ± {drop.drag_coefficient_se:.2g}")

    # ---- swimming records and the fit stages
    experiments: list[Experiment] = []
    if spec.swim_records:
        records = load_records([spec.resolve(p) for p in spec.swim_records],
                               kinds=("encoder", "imu", "camera"))
        experiments = group_experiments(records)
    if spec.stages and not experiments:
        raise ValueError(f"{spec.path}: [records] swim: no free-swimming records to fit")
    fitcfg = spec.fit
    n_workers = workers if workers is not None else int(fitcfg.get("workers", 0))
    stages: list[FitResult] = []
    validation = None
    vsims: list[SimData] = []
    vinfos: list[dict[str, Any]] = []
    initial_config = config
    with Evaluator(n_workers, progress=progress) as evaluator:
        for st in spec.stages:
            chosen = _select(experiments, st)
            if not chosen:
                raise ValueError(f"{spec.path}: [[stage]] {st.name!r}: no experiment matches "
                                 "its modes/frequencies/experiments")
            problem = SwimProblem(config, chosen, _objective({**spec.objective,
                                                              **st.objective}))
            params = _parameters(st, config)
            upstream = _upstream(row if spec.bench_apply else None,
                                 drop if spec.apply_drag else None, stages)
            say(f"stage {st.name}: {len(chosen)} experiment(s), "
                f"{sum(not p.frozen for p in params)} free parameter(s)")
            result = fit_parameters(
                problem, params, evaluator=evaluator, method=st.method, starts=st.starts,
                refine=st.refine, seed=int(fitcfg.get("seed", 0)),
                fd_step=float(fitcfg.get("fd_step", 5e-3)),
                max_nfev=int(fitcfg.get("max_nfev", 40)),
                confidence=float(fitcfg.get("confidence", 0.95)), stage=st.name,
                de_popsize=st.de_popsize, de_maxiter=st.de_maxiter,
                max_rel_se=float(fitcfg.get("max_rel_se", 0.5)),
                max_corr=float(fitcfg.get("max_corr", 0.95)),
                max_condition=float(fitcfg.get("max_condition", 1e4)), upstream=upstream)
            stages.append(result)
            warnings_out += [f"{st.name}: {w}" for w in result.warnings]
            config = config.with_overrides(result.values)
            applied[st.name] = result.values
        # ---- validation: every experiment at the fitted configuration
        if experiments:
            evaluator.set_description("validation")
            # the driven hinges time the records; the report compares every channel
            vobj = _objective({**spec.objective, "hinge": 1.0, "panels": 1.0})
            validation = SwimProblem(config, experiments, vobj)
            vsims = validation.prepare(evaluator, {})
            _, vinfos = validation.residuals(vsims)
        n_sims = evaluator.n_simulations
    result = IdentificationResult(
        spec=spec, initial_config=initial_config, config=config, bench_rows=rows,
        bench_row=row, drop_fit=drop, drop_record=drop_rec, spheroid=sph, stages=stages,
        experiments=experiments, validation=validation, validation_sims=vsims,
        validation_infos=vinfos, applied=applied, n_simulations=n_sims,
        wall_s=time.perf_counter() - t0, warnings=warnings_out)
    if out is not None:
        write_outputs(result, Path(out), report=report)
    return result


def write_outputs(result: IdentificationResult, out: Path, *, report: bool = True
                  ) -> list[Path]:
    """Write fit.json, fitted.toml, table_I.md/.csv and the report into ``out``."""
    from foldfin.config.files import dump_toml
    from foldfin.identification.bench import table_csv, table_markdown

    out.mkdir(parents=True, exist_ok=True)
    written = []
    (out / "fit.json").write_text(json.dumps(result.to_dict(), indent=2, allow_nan=False)
                                  + "\n", encoding="utf-8")
    written.append(out / "fit.json")
    written.append(dump_toml(result.config, out / "fitted.toml",
                             header=f"foldfin identify {result.spec.path.name}: the fitted "
                                    "configuration (load with foldfin simulate --config)"))
    if result.bench_rows:
        (out / "table_I.md").write_text(table_markdown(result.bench_rows), encoding="utf-8")
        (out / "table_I.csv").write_text(table_csv(result.bench_rows), encoding="utf-8")
        written += [out / "table_I.md", out / "table_I.csv"]
    if report:
        from foldfin.identification.report import write_report

        written += write_report(result, out)
    return written


