"""Multi-objective optimisation of a :class:`~foldfin.design.problem.DesignProblem` with pymoo,
resumable from its store.

The loop is pymoo's ask-and-tell: each generation's candidates are asked for, evaluated as
one batch by :meth:`DesignProblem.evaluate <foldfin.design.problem.DesignProblem.evaluate>`
(their configurations, one per scenario, through a
:class:`~foldfin.design.store_run.StoreRun` on the shared pool: what the store holds is
replayed, the rest run and recorded as each completes), and their scores told back. The
random search asks a Latin hypercube instead and evaluates the same way. pymoo's
randomness is its own seeded generator, and every score is read back from the store as IEEE
doubles, so a run killed at any point and rerun with the same problem retraces the same
generations, computes only what was not stored, and ends on a bitwise-identical front; the
worker count changes nothing.

What pymoo minimises and the constraints it keeps are :meth:`DesignProblem.evaluate
<foldfin.design.problem.DesignProblem.evaluate>`'s ``F`` and ``G``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.files import dump_toml
from foldfin.design.problem import DesignProblem
from foldfin.design.store_run import StoreRun
from foldfin.formats.paths import write_bytes_atomic, write_text_atomic
from foldfin.sweep.evaluations import shared_pool

__all__ = ["DesignResult", "optimize", "pareto_mask", "running_fronts"]


@dataclass
class DesignResult:
    """Every design evaluated (in the order asked), its front and the convergence.

    ``rows``: one dict per design (``generation``, ``evaluation``, the variables by key, each
    objective's value by its metric, each constraint's value and slack as
    ``constraint_<k>`` and ``slack_<k>``, ``feasible``, ``status``, ``message``);
    ``front``: the indices into ``rows`` of the feasible, non-dominated designs;
    ``convergence``: ``(evaluations, hypervolume)`` after each generation, against
    :attr:`reference_point`.
    """

    problem: DesignProblem
    rows: list[dict[str, Any]]
    front: list[int]
    convergence: list[tuple[int, float]]
    reference_point: tuple[float, ...]
    n_runs: int
    n_computed: int

    def table(self, which: Sequence[int] | None = None) -> Any:
        """The rows (of ``which``) as a pandas DataFrame."""
        import pandas as pd

        rows = self.rows if which is None else [self.rows[i] for i in which]
        return pd.DataFrame(rows)

    def export_tables(self, directory: str | Path,
                      stems: tuple[str, str] = ("designs", "pareto")) -> list[Path]:
        """Write ``<stems[0]>.csv`` (every design), ``<stems[1]>.csv`` (the front), each also
        as ``.parquet`` (the same columns and doubles), and ``convergence.csv``. Returns the
        paths written."""
        directory = Path(directory)
        written = []
        for stem, frame in zip(stems, (self.table(), self.table(self.front))):
            written.append(write_text_atomic(directory / f"{stem}.csv",
                                             frame.to_csv(index=False, float_format="%.17g",
                                                          lineterminator="\n")))
            written.append(write_bytes_atomic(directory / f"{stem}.parquet",
                                              frame.to_parquet(None, index=False)))
        lines = ["evaluations,hypervolume"] + [f"{n},{hv!r}" for n, hv in self.convergence]
        written.append(write_text_atomic(directory / "convergence.csv", "\n".join(lines) + "\n"))
        return written

    def export(self, directory: str | Path) -> list[Path]:
        """Write ``designs.csv`` (every design), ``pareto.csv`` (the front), each also as
        ``.parquet`` (the same columns and doubles),
        ``convergence.csv``, and ``pareto/design_<k>.toml``: each Pareto design's
        configuration at each scenario, which ``foldfin simulate --config`` reloads and
        reproduces bitwise. Returns the paths written."""
        directory = Path(directory)
        written = self.export_tables(directory)
        folder = directory / "pareto"
        folder.mkdir(exist_ok=True)
        problem = self.problem
        for rank, index in enumerate(self.front, start=1):
            values = {v.key: self.rows[index][v.key] for v in problem.variables}
            for scenario in problem.scenarios:
                suffix = "" if len(problem.scenarios) == 1 else \
                    f"_{scenario.mode}_{scenario.frequency:g}Hz"
                header = (f"Pareto design {rank} of {problem.title!r} (design "
                          f"{index}, generation {self.rows[index]['generation']}) at "
                          f"{scenario.label}; written by foldfin optimize")
                written.append(dump_toml(problem.config(values, scenario),
                                         folder / f"design_{rank}{suffix}.toml",
                                         header=header))
        return written


def pareto_mask(objectives: np.ndarray, feasible: np.ndarray) -> np.ndarray:
    """Which rows of ``objectives`` (minimised, n x m) are feasible and not dominated by
    another feasible row (a duplicate keeps only its first occurrence)."""
    n = objectives.shape[0]
    keep = feasible.copy()
    for i in range(n):
        if not keep[i]:
            continue
        others = feasible & (np.arange(n) != i)
        le = np.all(objectives[others] <= objectives[i], axis=1)
        lt = np.any(objectives[others] < objectives[i], axis=1)
        if np.any(le & lt):
            keep[i] = False
    # the same point twice: the first stands for both
    seen: set[bytes] = set()
    for i in np.flatnonzero(keep):
        tag = objectives[i].tobytes()
        if tag in seen:
            keep[i] = False
        seen.add(tag)
    return keep


def running_fronts(objectives: np.ndarray, feasible: np.ndarray, ends: Sequence[int]
                   ) -> list[list[int]]:
    """The front (row indices, ascending) of the first ``end`` rows, for each of ``ends``
    (ascending): each from the previous front and the rows added since, which is the front of
    all of them (a row dominated once stays dominated, through the front row that dominates
    it) at a fraction of :func:`pareto_mask` over every row each time."""
    fronts: list[list[int]] = []
    front: list[int] = []
    start = 0
    for end in ends:
        candidates = front + list(range(start, end))
        mask = pareto_mask(objectives[candidates], feasible[candidates])
        front = [candidates[i] for i in np.flatnonzero(mask)]
        fronts.append(front)
        start = end
    return fronts


def _algorithm(problem: DesignProblem) -> Any:
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.algorithms.moo.nsga3 import NSGA3
        from pymoo.algorithms.moo.sms import SMSEMOA
        from pymoo.util.ref_dirs import get_reference_directions
    except ImportError:
        raise ImportError("foldfin optimize needs pymoo: pip install -e '.[design]'") from None
    if problem.algorithm == "nsga2":
        return NSGA2(pop_size=problem.population, eliminate_duplicates=True)
    if problem.algorithm == "smsemoa":
        return SMSEMOA(pop_size=problem.population, eliminate_duplicates=True)
    n_obj = len(problem.objectives)
    partitions = 1
    while math.comb(partitions + 1 + n_obj - 1, n_obj - 1) <= problem.population:
        partitions += 1
    ref_dirs = get_reference_directions("das-dennis", n_obj, n_partitions=partitions)
    return NSGA3(ref_dirs=ref_dirs, pop_size=problem.population, eliminate_duplicates=True)


def _hypervolume(front: np.ndarray, reference: np.ndarray) -> float:
    if front.size == 0:
        return 0.0
    from pymoo.indicators.hv import HV

    inside = front[np.all(front < reference, axis=1)]
    return float(HV(ref_point=reference)(inside)) if inside.size else 0.0


def optimize(problem: DesignProblem, store: str | Path | None = None, *, workers: int = 1,
             scheduler: Any = None, budget: int | None = None,
             progress: Callable[[int, int], None] | None = None) -> DesignResult:
    """Optimise ``problem`` (its algorithm, population, seed; ``budget`` designs, the
    problem's by default), evaluating on ``workers`` processes (or as Dask tasks on
    ``scheduler``, an address or a ``distributed.Client``) and storing every run in the
    SQLite file ``store`` (``None``: in memory). ``progress(done, budget)`` is called after
    each generation. Rerun on the same store, it replays what is stored and goes on."""
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    budget = problem.budget if budget is None else budget
    n_var, n_obj = len(problem.variables), len(problem.objectives)
    space = Problem(n_var=n_var, n_obj=n_obj, n_ieq_constr=len(problem.constraints) + 1,
                    xl=0.0, xu=1.0)
    rows: list[dict[str, Any]] = []
    minimised: list[np.ndarray] = []
    after: list[int] = []  # the number of rows after each generation
    with problem.store_type(store, problem.definition, problem.definition_hash,
                            exclusive=store is not None) as db, \
            shared_pool(workers, scheduler) as pool:
        run = StoreRun(db, db.begin_run(workers=workers), workers, scheduler, pool)

        def evaluate(x: np.ndarray, generation: int) -> tuple[np.ndarray, np.ndarray]:
            """``problem.evaluate``, its rows numbered and kept."""
            f, g, new = problem.evaluate(x, run)
            start = len(rows)
            rows.extend({"generation": generation, "evaluation": start + j, **row}
                        for j, row in enumerate(new))
            minimised.extend(f)
            after.append(len(rows))
            if progress is not None:
                progress(min(len(rows), budget), budget)
            return f, g

        generation = 0
        if problem.algorithm == "random":
            from scipy.stats import qmc

            sampler = qmc.LatinHypercube(d=n_var, seed=problem.seed)
            while len(rows) < budget:
                evaluate(sampler.random(min(problem.population, budget - len(rows))),
                         generation)
                generation += 1
        else:
            algorithm = _algorithm(problem)
            algorithm.setup(space, termination=("n_eval", budget), seed=problem.seed,
                            verbose=False)
            while algorithm.has_next():
                pop = algorithm.ask()
                if len(pop) == 0:  # the space holds no new design (duplicates eliminated)
                    break
                f, g = evaluate(pop.get("X"), generation)
                # the algorithm's own evaluator: it counts the evaluations its termination reads
                algorithm.evaluator.eval(StaticProblem(space, F=f, G=g), pop)
                algorithm.tell(infills=pop)
                generation += 1
        db.end_run(run.run_id)
    objectives = np.array(minimised)
    feasible = np.array([r["feasible"] for r in rows])
    fronts = running_fronts(objectives, feasible, after)
    front = fronts[-1] if fronts else []
    reference = _reference_point(objectives[feasible])
    convergence = [(end, _hypervolume(objectives[f], reference)) for end, f in zip(after, fronts)]
    return DesignResult(problem, rows, front, convergence, tuple(float(r) for r in reference),
                        run.n_runs, run.n_computed)


def _reference_point(feasible: np.ndarray) -> np.ndarray:
    """The hypervolume's reference: the worst feasible value of each objective plus a tenth
    of its range (a unit where the range is 0), so that every feasible design counts."""
    if feasible.size == 0:
        return np.zeros(0)
    worst, best = feasible.max(axis=0), feasible.min(axis=0)
    span = np.where(worst > best, worst - best, 1.0)
    return worst + 0.1 * span
