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

    [objective]                # weights and options of swim.SwimObjective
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
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from foldfin.config.files import dump_toml
from foldfin.config.params import Config
from foldfin.config.provenance import flatten
from foldfin.formats.paths import claim_output_folder, write_text_atomic
from foldfin.formats.text import shown
from foldfin.identification.align import UnalignedRecordWarning, warn_time_zero_assumed
from foldfin.identification.bench import BenchRow, bench_table, table_csv, table_markdown
from foldfin.identification.body import AddedMass, DropFit, fit_drop_test, spheroid_added_mass
from foldfin.identification.evaluate import Evaluator, SimData
from foldfin.identification.fit import FitParameter, FitResult, fit_parameters
from foldfin.identification.record_format import Record, RecordError
from foldfin.identification.record_load import load_record, load_records
from foldfin.identification.report import write_report
from foldfin.identification.result import IdentificationResult
from foldfin.identification.spec import FitSpec, StageSpec, load_fit_spec, objective_from
from foldfin.identification.swim import (
    Experiment,
    SwimProblem,
    group_experiments,
    require_camera_time_zero,
)

__all__ = ["identify", "write_outputs"]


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


def _parameters(st: StageSpec, config: Config) -> list[FitParameter]:

    flat = flatten(config)
    out = []
    for key, spec in st.parameters.items():
        initial = spec.get("initial", flat.get(key))
        out.append(FitParameter(key, float(initial), float(spec.get("lower", -math.inf)),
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


def _bench_stage(spec: FitSpec, config: Config, applied: dict[str, dict[str, float]],
                 say: Callable[[str], None]) -> tuple[Config, list[BenchRow], BenchRow | None]:
    """Sec. 4.2: Table I from the bench records; the chosen fin's joint applied if asked."""
    rows: list[BenchRow] = []
    row = None
    if spec.bench_records:
        paths = [spec.resolve(p) for p in spec.bench_records]
        rows = bench_table(load_records(paths, kinds=("load_deflection", "free_decay")),
                           source=f"{spec.path}: [bench] records "
                                  f"({', '.join(str(p) for p in paths)})")
        if spec.bench_fin is not None:
            row = next((r for r in rows if r.fin == spec.bench_fin), None)
            if row is None:
                raise ValueError(f"{spec.path}: [bench] fin: no bench records of fin "
                                 f"{shown(spec.bench_fin)} (found: "
                                 f"{', '.join(r.fin for r in rows)})")
            if spec.bench_apply:
                over = row.joint_overrides()
                config = config.with_overrides(over)
                applied["bench"] = over
        say(f"bench: {len(rows)} fin type(s)")
    return config, rows, row


def _body_hydro_stage(spec: FitSpec, config: Config, applied: dict[str, dict[str, float]],
                      say: Callable[[str], None]
                      ) -> tuple[Config, AddedMass, DropFit | None, Record | None]:
    """Sec. 4.4: the spheroid's added masses and the drop-test C_D, applied if asked."""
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
                              f"drop_test record, got {shown(drop_rec.kind)}")
        c = drop_rec.conditions.extra
        try:
            drop = fit_drop_test(
                drop_rec.time, drop_rec["x"], falling_mass=c["falling_mass_kg"],
                body_mass=c["body_mass_kg"],
                added_mass=c.get("added_mass_kg", config.body_hydro.added_mass_x),
                wetted_area=c["wetted_area_m2"],
                density=c.get("water_density_kg_m3", config.fluid.density),
                gravity=c.get("gravity_m_s2", config.fluid.gravity),
                where=str(drop_rec.sidecar_path),
                check=not drop_rec.sidecar.get("allow_implausible", False))
        except RecordError:
            raise
        except ValueError as exc:
            raise RecordError(f"{drop_rec.data_path}: column 'x': {exc}") from None
        if spec.apply_drag:
            config = config.with_overrides({"body_hydro.drag_coefficient":
                                            drop.drag_coefficient})
            applied["drop_test"] = {"body_hydro.drag_coefficient": drop.drag_coefficient}
        say(f"drop test: C_D = {drop.drag_coefficient:.5g} ± {drop.drag_coefficient_se:.2g}")
    return config, sph, drop, drop_rec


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

    # ---- swimming records: loaded, and a camera's missing time zero refused, before any fit
    experiments: list[Experiment] = []
    if spec.swim_records:
        with warnings.catch_warnings():  # said below: refused, or warned of once
            warnings.simplefilter("ignore", UnalignedRecordWarning)
            records = load_records([spec.resolve(p) for p in spec.swim_records],
                                   kinds=("encoder", "imu", "camera"))
        experiments = group_experiments(records)
    for objective, chosen in [(spec.objective, experiments)] + [
            ({**spec.objective, **st.objective}, _select(experiments, st)) for st in spec.stages]:
        for exp in chosen:
            require_camera_time_zero(exp, objective_from(objective))
    for exp in experiments:
        if exp.camera is not None and exp.camera.align_assumed:
            warn_time_zero_assumed(exp.camera.sidecar_path)

    config, rows, row = _bench_stage(spec, config, applied, say)
    config, sph, drop, drop_rec = _body_hydro_stage(spec, config, applied, say)

    # ---- the fit stages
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
                raise ValueError(f"{spec.path}: [[stage]] {shown(st.name)}: no experiment matches "
                                 "its modes/frequencies/experiments")
            problem = SwimProblem(config, chosen, objective_from({**spec.objective,
                                                              **st.objective}))
            params = _parameters(st, config)
            upstream = _upstream(row if spec.bench_apply else None,
                                 drop if spec.apply_drag else None, stages)
            say(f"stage {st.name}: {len(chosen)} experiment(s), "
                f"{sum(not p.frozen for p in params)} free parameter(s)")
            result = fit_parameters(
                problem, params, method=st.method, evaluator=evaluator,
                seed=int(fitcfg.get("seed", 0)), fd_step=float(fitcfg.get("fd_step", 5e-3)),
                max_nfev=int(fitcfg.get("max_nfev", 40)),
                confidence=float(fitcfg.get("confidence", 0.95)), stage=st.name,
                upstream=upstream, limits=spec.limits)
            stages.append(result)
            warnings_out += [f"{st.name}: {w}" for w in result.warnings]
            config = config.with_overrides(result.values)
            applied[st.name] = result.values
        # ---- validation: every experiment at the fitted configuration
        if experiments:
            evaluator.set_description("validation")
            # the driven hinges time the records; the report compares every channel
            vobj = objective_from({**spec.objective, "hinge": 1.0, "panels": 1.0})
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

    claim_output_folder(out, "identify")  # refuses a folder of files foldfin did not write
    written = []
    write_text_atomic(out / "fit.json",
                      json.dumps(result.to_dict(), indent=2, allow_nan=False) + "\n")
    written.append(out / "fit.json")
    written.append(dump_toml(result.config, out / "fitted.toml",
                             header=f"foldfin identify {result.spec.path.name}: the fitted "
                                    "configuration (load with foldfin simulate --config)"))
    if result.bench_rows:
        write_text_atomic(out / "table_I.md", table_markdown(result.bench_rows))
        write_text_atomic(out / "table_I.csv", table_csv(result.bench_rows))
        written += [out / "table_I.md", out / "table_I.csv"]
    if report:

        written += write_report(result, out)
    return written


