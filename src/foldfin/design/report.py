"""The report of an optimisation: the front, the Pareto designs, the paper's fins beside them.

:func:`write_report` writes ``report.md`` and a self-contained ``report.html`` (the one
renderer, :mod:`foldfin.formats.document`) with the figures under ``figures/``:

* the front: every design evaluated (feasible in grey, infeasible as crosses), the Pareto
  designs, the base fin at the problem's scenarios, and the paper's fin types T1-T4 each at
  its best frequency, on the objectives' axes (pairwise for three or more);
* the Pareto designs in parallel coordinates (each variable over its range);
* a table of chosen designs (the knee point, the best of each objective) against the base.

The reference runs (the base, T1-T4 over a few frequencies) are evaluated through the same
store as the optimisation, so a rerun replays them too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.presets import FIN_TYPES, get_config
from foldfin.design.optimize import DesignResult
from foldfin.design.problem import UNITS, DesignProblem, Score
from foldfin.formats.document import Document, to_html, to_markdown
from foldfin.formats.paths import write_bytes_atomic, write_text_atomic
from foldfin.sweep.evaluations import EvaluationStore, evaluate
from foldfin.views.figure_files import png_bytes, pyplot

DPI = 110
"""Resolution of the report's PNG figures, dots per inch."""

__all__ = ["REFERENCE_FREQUENCIES", "Reference", "knee_point", "reference_designs",
           "reference_runs", "write_report"]

REFERENCE_FREQUENCIES = (0.5, 0.75, 1.0, 1.25, 1.5)
"""Hz: the frequencies at which each of the paper's fin types is run for the report (the
range of the paper's Figs. 15-18); the best of them, by the first objective, is drawn."""


@dataclass(frozen=True)
class Reference:
    """A reference design of the report: its label and its score."""

    label: str
    score: Score
    frequency: float | None = None


def knee_point(objectives: np.ndarray) -> int:
    """The index of the knee of a front (rows: designs, columns: minimised objectives): the
    design nearest the ideal point once each objective is scaled to [0, 1] over the front
    (for two objectives, the usual trade-off choice; a front of one design is its own
    knee)."""
    lo, hi = objectives.min(axis=0), objectives.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    scaled = (objectives - lo) / span
    return int(np.argmin(np.sqrt(np.sum(scaled**2, axis=1))))


def _score_at(problem: DesignProblem, configs: Sequence[Any], db: EvaluationStore,
              run_id: int, workers: int, scheduler: Any) -> Score:
    outcomes = evaluate([c.to_dict() for c in configs], db, run_id, workers=workers,
                        scheduler=scheduler)
    return problem.score({}, outcomes, configs[0])


def reference_runs(problem: DesignProblem) -> int:
    """The runs of :func:`reference_designs`: the base at each scenario, and each fin type
    at each of :data:`REFERENCE_FREQUENCIES` in each of the problem's modes."""
    modes = dict.fromkeys(s.mode for s in problem.scenarios)
    return len(problem.scenarios) + len(FIN_TYPES) * len(REFERENCE_FREQUENCIES) * len(modes)


def reference_designs(problem: DesignProblem, store: str | Path | None, *, workers: int = 1,
                      scheduler: Any = None) -> list[Reference]:
    """The base (the problem's own fin, no variable applied) at the problem's scenarios,
    and each fin type of Table I at its best frequency of :data:`REFERENCE_FREQUENCIES`
    (the problem's modes, its ``[fixed]`` values), scored as the designs are."""
    refs = []
    with EvaluationStore(store, problem.definition, problem.definition_hash,
                         exclusive=store is not None) as db:
        run_id = db.begin_run(workers=workers)
        base = problem.base.with_overrides(dict(problem.fixed))
        configs = [s.apply(base) for s in problem.scenarios]
        refs.append(Reference(f"base ({problem.base_label})",
                              _score_at(problem, configs, db, run_id, workers, scheduler)))
        first = problem.objectives[0]
        modes = list(dict.fromkeys(s.mode for s in problem.scenarios))
        for fin in sorted(FIN_TYPES):
            fin_base = get_config(problem.preset, fin).with_overrides(dict(problem.fixed))
            best: Reference | None = None
            for f in REFERENCE_FREQUENCIES:
                configs = [fin_base.with_overrides({"drive.mode": m, "drive.frequency": f})
                           for m in modes]
                score = _score_at(problem, configs, db, run_id, workers, scheduler)
                value = score.objectives[0]
                if not math.isfinite(value):
                    continue
                better = best is None or (value > best.score.objectives[0]
                                          if first.goal == "max"
                                          else value < best.score.objectives[0])
                if better:
                    best = Reference(f"{fin} at {f:g} Hz", score, f)
            if best is not None:
                refs.append(best)
        db.end_run(run_id)
    return refs


def _front_figure(result: DesignResult, refs: Sequence[Reference]) -> bytes:
    plt = pyplot()

    problem = result.problem
    columns = problem.objective_columns
    values = np.array([[r[c] for c in columns] for r in result.rows], dtype=float)
    feasible = np.array([r["feasible"] for r in result.rows])
    pairs = [(i, j) for i in range(len(columns)) for j in range(i + 1, len(columns))] or [(0, 0)]
    fig, axes = plt.subplots(1, len(pairs), figsize=(6.2 * len(pairs), 4.6), squeeze=False)
    for ax, (i, j) in zip(axes[0], pairs):
        ax.scatter(values[feasible, i], values[feasible, j], s=10, c="0.75",
                   label="feasible designs")
        if (~feasible).any():
            ax.scatter(values[~feasible, i], values[~feasible, j], s=12, marker="x",
                       c="0.55", label="infeasible")
        front = values[result.front]
        order = np.argsort(front[:, i])
        ax.plot(front[order, i], front[order, j], "o-", c="C0", ms=4, lw=1,
                label="Pareto designs")
        for k, ref in enumerate(refs):
            ax.scatter(ref.score.objectives[i], ref.score.objectives[j], s=60,
                       marker="*" if k == 0 else "s", c=f"C{k + 1}", label=ref.label,
                       edgecolors="k", linewidths=0.5, zorder=5)
        oi, oj = problem.objectives[i], problem.objectives[j]
        ax.set(xlabel=f"{columns[i]} ({UNITS[oi.metric]}, {oi.goal})",
               ylabel=f"{columns[j]} ({UNITS[oj.metric]}, {oj.goal})")
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize="small", loc="best")
    fig.suptitle(problem.title)
    return png_bytes(fig, DPI)


def _parallel_figure(result: DesignResult) -> bytes:
    plt = pyplot()

    problem = result.problem
    first = problem.objective_columns[0]
    fig, ax = plt.subplots(figsize=(max(6.0, 1.4 * len(problem.variables) + 2), 4.2))
    colour = np.array([result.rows[i][first] for i in result.front], dtype=float)
    lo, hi = (colour.min(), colour.max()) if colour.size else (0.0, 1.0)
    cmap = plt.get_cmap("viridis")
    for k, index in enumerate(result.front):
        row = result.rows[index]
        ys = []
        for v in problem.variables:
            if v.choices:
                ys.append((v.choices.index(row[v.key]) + 0.5) / len(v.choices))
            elif v.log:
                ys.append(math.log(row[v.key] / v.low) / math.log(v.high / v.low))
            else:
                ys.append((row[v.key] - v.low) / (v.high - v.low))
        shade = (colour[k] - lo) / (hi - lo) if hi > lo else 0.5
        ax.plot(range(len(ys)), ys, "-o", ms=3, lw=1, c=cmap(shade))
    ax.set_xticks(range(len(problem.variables)),
                  [f"{v.key}\n[{v.low:g}, {v.high:g}]" if not v.choices else v.key
                   for v in problem.variables], fontsize="small", rotation=20)
    ax.set(ylabel="position in the variable's range", ylim=(-0.05, 1.05),
           title=f"Pareto designs, coloured by {first}")
    ax.grid(True, alpha=0.3)
    return png_bytes(fig, DPI)


def write_report(result: DesignResult, directory: str | Path, refs: Sequence[Reference]
                 ) -> list[Path]:
    """Write ``report.md``, ``report.html`` and ``figures/*.png`` into ``directory``."""
    problem, directory = result.problem, Path(directory)
    columns = problem.objective_columns
    doc = Document()
    doc.h(1, f"foldfin optimize: {problem.title}")
    feasible = sum(r["feasible"] for r in result.rows)
    doc.p(f"{len(result.rows)} designs evaluated ({feasible} feasible) with "
          f"{problem.algorithm} (population {problem.population}, seed {problem.seed}), "
          f"{len(problem.scenarios)} scenario(s): "
          f"{', '.join(s.label for s in problem.scenarios)}; {len(result.front)} on the "
          f"front. Base: {problem.base_label}.")
    doc.ul([f"objective: {o.label}" for o in problem.objectives]
           + [f"constraint: {c.label}" for c in problem.constraints])
    figures = {"figures/front.png": _front_figure(result, refs),
               "figures/pareto_parallel.png": _parallel_figure(result)}
    doc.figure("figures/front.png", "The front", png=figures["figures/front.png"],
               caption="Every design evaluated; the Pareto designs; the base and the paper's "
                       "fin types at their best frequency (squares).")
    doc.figure("figures/pareto_parallel.png", "Pareto designs",
               png=figures["figures/pareto_parallel.png"],
               caption="The Pareto designs' variables, each over its declared range.")
    doc.h(2, "Chosen designs against the base")
    limits = [f"{c.metric or 'constraint ' + str(k)}" for k, c in
              enumerate(problem.constraints, start=1)]
    header = ["design", *columns, *limits, "feasible", *[v.key for v in problem.variables]]
    rows = []
    if result.front:
        front = np.array([[(-1 if o.goal == "max" else 1) * result.rows[i][c]
                           for o, c in zip(problem.objectives, columns)]
                          for i in result.front])
        chosen = {"knee point": result.front[knee_point(front)]}
        for k, c in enumerate(columns):
            chosen[f"best {c}"] = result.front[int(np.argmin(front[:, k]))]
        for label, index in chosen.items():
            row = result.rows[index]
            rows.append([label, *[f"{row[c]:.4g}" for c in columns],
                         *[f"{row[f'constraint_{k}']:.4g}"
                           for k in range(1, len(problem.constraints) + 1)], "yes",
                         *[f"{row[v.key]:.4g}" if isinstance(row[v.key], float)
                           else str(row[v.key]) for v in problem.variables]])
    for ref in refs:
        rows.append([ref.label, *[f"{v:.4g}" for v in ref.score.objectives],
                     *[f"{v:.4g}" for v in ref.score.values],
                     "yes" if ref.score.feasible else "no", *["" for _ in problem.variables]])
    doc.table(header, rows, verdicts="feasible")
    doc.h(2, "Convergence")
    doc.table(["designs evaluated", "hypervolume"],
              [[str(n), f"{hv:.6g}"] for n, hv in result.convergence])
    (directory / "figures").mkdir(parents=True, exist_ok=True)
    written = [write_bytes_atomic(directory / src, png) for src, png in figures.items()]
    written.append(write_text_atomic(directory / "report.md", to_markdown(doc.blocks)))
    written.append(write_text_atomic(directory / "report.html",
                                     to_html(doc.blocks, problem.title, root=directory)))
    return written
