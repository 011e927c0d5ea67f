"""Global sensitivity of the metrics to the parameters (``foldfin sensitivity SENS.toml``),
with SALib: Sobol' indices (first and total order, bootstrap confidence intervals) or Morris
screening, on the evaluation store and the shared pool (resumable, Dask).

Format (``docs/design.md``, *Sensitivity*)::

    title = "What the paper never gives"
    preset = "paper"
    fin = "T2"
    [fixed]
    run.duration = 20.0

    [[parameter]]
    key = "actuator.damping"    # any numeric section.field
    low = 5e-5
    high = 5e-4                 # log = true: sampled uniformly in the logarithm

    [[metric]]
    name = "mean_speed_m_s"     # a metric of foldfin.metrics.Metrics (or DepthMetrics: six-DOF)
    mode = "straight"           # the swimming mode it is measured in
    frequencies = [0.75]        # averaged over these (default: the base's)

    [method]
    name = "sobol"              # or "morris"
    samples = 64                # Sobol': N (N (D + 2) runs per mode); Morris: trajectories
    seed = 1
    confidence = 0.95
    resamples = 200             # bootstrap resamples of the intervals

A parameter is a :class:`~foldfin.design.problem.Variable`, read and mapped as a DESIGN.toml's
variable is: SALib samples every parameter on [0, 1] and :meth:`Variable.value
<foldfin.design.problem.Variable.value>` maps that coordinate onto ``[low, high]`` (uniformly
in the logarithm where ``log = true``), so that one mapping serves the optimiser and the
sensitivity and a log-uniform parameter needs no distribution of SALib's. The indices are
therefore per full range: a Morris ``mu_star`` is the metric's change over the whole range
``[low, high]`` (in the metric's unit, not per unit of the parameter), and Sobol' shares are
of the variance over that range. A sample's configurations are built by
:func:`~foldfin.design.problem.design_config`, as a design's are: a geometry key
(``panel.span``, the chords, ``panel.thickness``, ``hinge.root_offset``) moves the panel's
mass and inertias with it.

Each sample is one configuration per (mode, frequency) that a metric needs; a sample whose
run fails or never settles leaves its metric unmeasured, and a metric with any unmeasured
sample gets no indices (its row says how many failed) rather than indices of a biased sample.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.files import read_base, read_study
from foldfin.config.params import FIELD_TYPES, MODES, Config
from foldfin.design.problem import (
    DEPTH_METRICS,
    METRICS,
    UNITS,
    Scenario,
    Variable,
    check_count,
    check_scenarios,
    definition_hash,
    design_config,
    read_variable,
)
from foldfin.design.report import DPI
from foldfin.design.store_run import StoreRun
from foldfin.formats.document import Document, to_html, to_markdown
from foldfin.formats.paths import write_bytes_atomic, write_text_atomic
from foldfin.formats.schema import (
    Anything,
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
from foldfin.model.scenario import check_run
from foldfin.sweep.evaluations import EvaluationStore
from foldfin.views.figure_files import png_bytes, pyplot

__all__ = ["METHODS", "SENSITIVITY_FILE", "SensitivityProblem", "SensitivityResult",
           "load_sensitivity", "run_sensitivity"]

METHODS = ("sobol", "morris")

SENSITIVITY_FILE = Table({
    "title": Text(), "preset": Text(what="a preset name"), "fin": Text(what="a fin type"),
    "config": Text(what="a path"),
    "fixed": Table(extra=Anything(), what="a table of section.field = value"),
    "parameter": TableList(Table({
        "key": Text(what="a section.field"), "low": Number(), "high": Number(),
        "log": Boolean(),
    }, required=("key", "low", "high")), min_len=1),
    "metric": TableList(Table({
        "name": Text(choices=METRICS + DEPTH_METRICS), "mode": Text(choices=MODES),
        "frequencies": ListOf(Number(low=0.0, low_open=True, unit="Hz"), min_len=1),
    }, required=("name",)), min_len=1),
    "method": Table({
        "name": Text(choices=METHODS), "samples": Integer(minimum=2, maximum=100_000),
        "seed": Integer(minimum=0, maximum=2**32 - 1),
        "confidence": Number(low=0.0, high=1.0, low_open=True, high_open=True),
        "resamples": Integer(minimum=10, maximum=100_000),
    }),
}, required=("parameter", "metric"))
"""Every key of a SENS.toml, typed (see the module's docstring)."""


@dataclass(frozen=True)
class MetricSpec:
    name: str
    mode: str
    frequencies: tuple[float, ...]

    @property
    def label(self) -> str:
        freqs = ", ".join(f"{f:g}" for f in self.frequencies)
        return f"{self.name} ({UNITS[self.name]}), {self.mode} at {freqs} Hz"


@dataclass(frozen=True)
class SensitivityProblem:
    """A parsed, validated SENS.toml."""

    base: Config
    parameters: tuple[Variable, ...]
    metrics: tuple[MetricSpec, ...]
    fixed: Mapping[str, Any] = field(default_factory=dict)
    method: str = "sobol"
    samples: int = 64
    seed: int = 1
    confidence: float = 0.95
    resamples: int = 200
    title: str = "Sensitivity"
    base_label: str = ""

    @property
    def definition(self) -> dict[str, Any]:
        """What determines every run and the indices (JSON-ready)."""
        return {"base": self.base.to_dict(), "fixed": dict(self.fixed),
                "parameters": [dataclasses.asdict(p) for p in self.parameters],
                "metrics": [m.__dict__ | {"frequencies": list(m.frequencies)}
                            for m in self.metrics],
                "method": self.method, "samples": self.samples, "seed": self.seed}

    @property
    def definition_hash(self) -> str:
        """:func:`~foldfin.design.problem.definition_hash` of :attr:`definition`."""
        return definition_hash(self.definition)

    @property
    def salib_problem(self) -> dict[str, Any]:
        """SALib's problem: each parameter on [0, 1], the coordinate that
        :meth:`Variable.value <foldfin.design.problem.Variable.value>` maps onto its range
        (see the module's docstring)."""
        return {"num_vars": len(self.parameters), "names": [p.key for p in self.parameters],
                "bounds": [[0.0, 1.0]] * len(self.parameters)}

    @property
    def n_samples(self) -> int:
        """The rows of :meth:`sample`: N (D + 2) for Sobol' (first and total order), and
        N (D + 1) for Morris (N trajectories), D parameters."""
        extra = 2 if self.method == "sobol" else 1
        return self.samples * (len(self.parameters) + extra)

    @property
    def runs_each(self) -> int:
        """The runs of one sample: one per (mode, frequency) the metrics need."""
        return len({(m.mode, f) for m in self.metrics for f in m.frequencies})

    @property
    def longest_run_s(self) -> float:
        """The simulated time of the longest run at the parameters' corners (the cost
        estimate's run), s."""
        return max(float(config.run.duration) for corner in (0.0, 1.0)
                   for _, _, config in self.configs([corner] * len(self.parameters)))

    def sample(self) -> np.ndarray:
        """The sample in [0, 1] per parameter (rows: samples), SALib's design."""
        if self.method == "sobol":
            from SALib.sample import sobol as sobol_sample

            return sobol_sample.sample(self.salib_problem, self.samples,
                                       calc_second_order=False, seed=self.seed)
        from SALib.sample import morris as morris_sample

        return morris_sample.sample(self.salib_problem, self.samples, seed=self.seed)

    def configs(self, u: Sequence[float]) -> list[tuple[str, float, Config]]:
        """``(mode, frequency, configuration)`` of every run sample ``u`` needs."""
        values = {p.key: p.value(x) for p, x in zip(self.parameters, u)}
        config = design_config(self.base, self.fixed, values)
        points = dict.fromkeys((m.mode, f) for m in self.metrics for f in m.frequencies)
        return [(mode, f, Scenario(mode, f).apply(config)) for mode, f in points]


@dataclass
class SensitivityResult:
    """The indices: ``rows`` of a tidy table (metric, parameter, index, value, confidence
    half-width), ``failed`` samples per metric, the sample and its metric values."""

    problem: SensitivityProblem
    rows: list[dict[str, Any]]
    failed: dict[str, int]
    sample: np.ndarray
    values: dict[str, np.ndarray]
    n_runs: int
    n_computed: int

    def export(self, directory: str | Path) -> list[Path]:
        """Write ``indices.csv``, ``samples.csv``, ``figures/indices.png``, ``report.md``
        and ``report.html``."""
        import pandas as pd

        directory = Path(directory)
        written = [write_text_atomic(directory / "indices.csv", pd.DataFrame(
            self.rows, columns=["metric", "parameter", "index", "value", "confidence"]).to_csv(
                index=False, float_format="%.17g", lineterminator="\n"))]
        samples = pd.DataFrame({p.key: [p.value(u) for u in self.sample[:, k]]
                                for k, p in enumerate(self.problem.parameters)})
        for name, values in self.values.items():
            samples[name] = values
        written.append(write_text_atomic(directory / "samples.csv", samples.to_csv(
            index=False, float_format="%.17g", lineterminator="\n")))
        (directory / "figures").mkdir(parents=True, exist_ok=True)
        png = _figure(self)
        written.append(write_bytes_atomic(directory / "figures" / "indices.png", png))
        doc = Document()
        doc.h(1, f"foldfin sensitivity: {self.problem.title}")
        doc.p(f"{self.problem.method} with {len(self.sample)} samples of "
              f"{len(self.problem.parameters)} parameters ({self.n_runs} runs, "
              f"{self.n_computed} computed); base {self.problem.base_label}; intervals at "
              f"{self.problem.confidence:g} confidence, {self.problem.resamples} bootstrap "
              "resamples.")
        doc.ul([f"{p.key} in [{p.low:g}, {p.high:g}]{' (log)' if p.log else ''}"
                for p in self.problem.parameters])
        doc.figure("figures/indices.png", "Indices", png=png,
                   caption="Each metric's indices with their confidence intervals.")
        doc.table(["metric", "parameter", "index", "value", "+-"],
                  [[r["metric"], r["parameter"], r["index"], f"{r['value']:.3g}",
                    f"{r['confidence']:.2g}"] for r in self.rows])
        if any(self.failed.values()):
            doc.ul([f"{m}: {n} sample(s) unmeasured (failed or not steady): no indices"
                    for m, n in self.failed.items() if n])
        written.append(write_text_atomic(directory / "report.md", to_markdown(doc.blocks)))
        written.append(write_text_atomic(directory / "report.html",
                                         to_html(doc.blocks, self.problem.title,
                                                 root=directory)))
        return written


def _figure(result: SensitivityResult) -> bytes:
    plt = pyplot()

    metrics = list(result.values)
    names = [p.key for p in result.problem.parameters]
    kinds = ("S1", "ST") if result.problem.method == "sobol" else ("mu_star", "sigma")
    fig, axes = plt.subplots(1, len(metrics), figsize=(max(5.0, 0.7 * len(names) + 2)
                                                       * len(metrics), 4.2), squeeze=False)
    x = np.arange(len(names))
    for ax, metric in zip(axes[0], metrics):
        for k, kind in enumerate(kinds):
            rows = {r["parameter"]: r for r in result.rows
                    if r["metric"] == metric and r["index"] == kind}
            heights = [rows[n]["value"] if n in rows else np.nan for n in names]
            errors = [rows[n]["confidence"] if n in rows else 0.0 for n in names]
            ax.bar(x + (k - 0.5) * 0.38, heights, 0.38, yerr=errors, capsize=2, label=kind)
        ax.set_xticks(x, names, rotation=35, ha="right", fontsize="small")
        ax.set_title(metric, fontsize="medium")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(result.problem.title)
    return png_bytes(fig, DPI)


def sensitivity_from_dict(doc: Mapping[str, Any], where: str = "sensitivity",
                          folder: Path | None = None) -> SensitivityProblem:
    """A :class:`SensitivityProblem` from a parsed SENS.toml; every problem raises
    ValueError naming the file and the field before anything runs."""
    doc = validate(SENSITIVITY_FILE, doc, where)
    study = read_base(doc, where, folder)
    base, label, fixed = study.config, study.label, study.fixed
    parameters: list[Variable] = []
    for k, raw in enumerate(doc["parameter"], start=1):
        at = f"parameter[{k}]"
        key = raw["key"]
        if FIELD_TYPES.get(key, "float") != "float":
            raise fail(where, f"{at}.key", f"{key} is not a real number field")
        parameter = read_variable(raw, where, at)
        if any(p.key == key for p in parameters):
            raise fail(where, f"{at}.key", f"{key} is declared twice")
        if key in fixed:
            raise fail(where, f"{at}.key", f"{key} is both fixed and a parameter")
        parameters.append(parameter)
    metrics = []
    for raw in doc["metric"]:
        metrics.append(MetricSpec(raw["name"], raw.get("mode", base.drive.mode),
                                  tuple(raw.get("frequencies", [base.drive.frequency]))))
    dynamics = base.with_overrides(fixed).body3d.dynamics
    for k, metric in enumerate(metrics, start=1):
        if metric.name in DEPTH_METRICS and dynamics != "six-dof":
            raise fail(where, f"metric[{k}].name", f"{metric.name} is a metric of the six-DOF "
                       f"robot, but the samples run body3d.dynamics = {dynamics!r}; set "
                       "body3d.dynamics = \"six-dof\" in [fixed]")
    seen = [(m.name, m.mode) for m in metrics]
    for k, key in enumerate(seen, start=1):
        if key in seen[:k - 1]:
            raise fail(where, f"metric[{k}]", f"{key[0]} in {key[1]} is declared twice")
    method = doc.get("method", {})
    problem = SensitivityProblem(
        base=base, parameters=tuple(parameters), metrics=tuple(metrics), fixed=fixed,
        method=method.get("name", "sobol"), samples=method.get("samples", 64),
        seed=method.get("seed", 1), confidence=method.get("confidence", 0.95),
        resamples=method.get("resamples", 200), title=doc.get("title", "Sensitivity"),
        base_label=label)
    points = dict.fromkeys((m.mode, f) for m in metrics for f in m.frequencies)
    check_scenarios(base.with_overrides(fixed), [Scenario(*p) for p in points], where,
                    "metric")
    check_count(problem.n_samples, problem.runs_each, where,
                "method.samples" if "samples" in method else "parameter",
                f"samples ({problem.samples} x {problem.n_samples // problem.samples} for "
                f"{len(parameters)} parameter(s))")
    for corner in (0.0, 1.0):
        try:
            for _, _, config in problem.configs([corner] * len(parameters)):
                check_run(config)
        except ValueError as exc:
            raise fail(where, "parameter", f"the configuration at every parameter's "
                       f"{'low' if corner == 0 else 'high'} end cannot be built or run: {exc}") \
                from None
    return problem


def load_sensitivity(path: str | Path) -> SensitivityProblem:
    """Read and validate a SENS.toml (relative paths from its folder)."""
    path = Path(path)
    doc = read_study(path, "one [[parameter]] and one [[metric]]", "docs/design.md")
    return sensitivity_from_dict(doc, str(path), path.parent)


def run_sensitivity(problem: SensitivityProblem, store: str | Path | None = None, *,
                    workers: int = 1, scheduler: Any = None, progress: Any = None
                    ) -> SensitivityResult:
    """Sample, evaluate (resumably, on ``workers`` processes or Dask) and analyse."""
    sample = problem.sample()
    per_sample = [problem.configs(u) for u in sample]
    configs = [c.to_dict() for runs in per_sample for _, _, c in runs]
    with EvaluationStore(store, problem.definition, problem.definition_hash,
                         kind="sensitivity", exclusive=store is not None) as db:
        run = StoreRun(db, db.begin_run(workers=workers), workers, scheduler,
                       on_done=progress)
        outcomes = run.evaluate(configs)
        db.end_run(run.run_id)
    n = len(per_sample[0])
    values: dict[str, np.ndarray] = {}
    failed: dict[str, int] = {}
    for metric in problem.metrics:
        column = f"{metric.name}@{metric.mode}"
        ys = []
        for s, runs in enumerate(per_sample):
            got = []
            for j, (mode, f, _) in enumerate(runs):
                if mode == metric.mode and f in metric.frequencies:
                    outcome = outcomes[s * n + j]
                    value = (outcome.get("metrics") or {}).get(metric.name)
                    ok = outcome["status"] == "ok" and value is not None
                    got.append(float(value) if ok else math.nan)
            ys.append(math.fsum(got) / len(got))
        values[column] = np.array(ys)
        failed[column] = int(np.isnan(values[column]).sum())
    rows = []
    for column, y in values.items():
        if failed[column]:
            continue
        rows += _indices(problem, sample, y, column)
    return SensitivityResult(problem, rows, failed, sample, values, run.n_runs,
                             run.n_computed)


def _indices(problem: SensitivityProblem, sample: np.ndarray, y: np.ndarray, column: str
             ) -> list[dict[str, Any]]:
    names = [p.key for p in problem.parameters]
    rows = []
    if problem.method == "sobol":
        from SALib.analyze import sobol

        si = sobol.analyze(problem.salib_problem, y, calc_second_order=False,
                           num_resamples=problem.resamples, conf_level=problem.confidence,
                           seed=problem.seed)
        for kind in ("S1", "ST"):
            for k, name in enumerate(names):
                rows.append({"metric": column, "parameter": name, "index": kind,
                             "value": float(si[kind][k]),
                             "confidence": float(si[f"{kind}_conf"][k])})
    else:
        from SALib.analyze import morris

        si = morris.analyze(problem.salib_problem, sample, y, num_resamples=problem.resamples,
                            conf_level=problem.confidence, seed=problem.seed)
        for k, name in enumerate(names):
            rows.append({"metric": column, "parameter": name, "index": "mu_star",
                         "value": float(si["mu_star"][k]),
                         "confidence": float(si["mu_star_conf"][k])})
            rows.append({"metric": column, "parameter": name, "index": "sigma",
                         "value": float(si["sigma"][k]), "confidence": 0.0})
    return rows
