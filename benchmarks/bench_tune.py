"""Benchmark: ``tune`` on the shipped example (``examples/tune_heading.toml``).

Figures:

* ``evals_per_s``: closed-loop runs per second of a tuning into a fresh store, end to end
  (pymoo, the store, the pool's start included), on ``--workers`` processes.
* ``hv``: the hypervolume of the tuned front (:func:`foldfin.design.optimize.optimize`'s
  convergence, against the worst feasible value of each objective plus a tenth of its
  range).
* ``improvement``: the starting gains' first objective over the tuned front's best (> 1:
  the tuning improved on the start; NaN where the start cannot be measured, shown as 0).

``--quick`` runs one 4 s course of the example's controller, 2 candidates, 1 worker: the
same code in a few seconds (its figures have no weight). On a shared machine the rate
varies with the other load.

Last line, one JSON object: ``{"evals_per_s": <r>, "hv": <h>, "improvement": <x>}``; the line
before it ``evals_per_s=<r> hv=<h>``.

Usage: python benchmarks/bench_tune.py [--quick] [--budget N] [--workers N]
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
import tomllib
from pathlib import Path

from foldfin.control.tuning import evaluate_gains, tune_from_dict
from foldfin.design.optimize import optimize

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "tune_heading.toml"

QUICK = {"course": [{"title": "30 degree step", "time_limit": 4.0,
                     "headings": [[0.0, 0.0], [0.5, 30.0]]}],
         "condition": [{"label": "nominal"}],
         "algorithm": {"name": "nsga2", "population": 2, "budget": 2, "seed": 1}}
"""What ``--quick`` changes in the example."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one short course, 2 candidates")
    parser.add_argument("--budget", type=int, default=None, help="candidates to evaluate")
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    args = parser.parse_args()
    doc = tomllib.loads(EXAMPLE.read_text())
    workers = args.workers
    if args.quick:
        doc.update(QUICK)
        workers = 1
    problem = tune_from_dict(doc, str(EXAMPLE), EXAMPLE.parent)
    with tempfile.TemporaryDirectory() as tmp:
        store = Path(tmp) / "tune.sqlite"
        start = time.perf_counter()
        result = optimize(problem, store, workers=workers, budget=args.budget)
        wall = time.perf_counter() - start
        first = evaluate_gains(problem, problem.start_gains, store, workers=workers)
    column = problem.objective_columns[0]
    sign = -1.0 if problem.objectives[0].goal == "max" else 1.0
    best = min((sign * result.rows[i][column] for i in result.front), default=math.nan)
    improvement = sign * first[column] / best if best else math.nan
    if not math.isfinite(improvement):
        improvement = 0.0
    evals_per_s = result.n_computed / wall
    hv = result.convergence[-1][1] if result.convergence else 0.0
    print(f"{problem.title}: {len(result.rows)} candidates, {result.n_computed} runs in "
          f"{wall:.1f} s on {workers} worker(s); {column}: start {first[column]:.4g}, "
          f"tuned {sign * best:.4g}")
    print(f"evals_per_s={evals_per_s:.3g} hv={hv:.6g}")
    print(json.dumps({"evals_per_s": round(evals_per_s, 3), "hv": hv,
                      "improvement": round(improvement, 4)}))


if __name__ == "__main__":
    main()
