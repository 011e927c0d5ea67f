"""Benchmark: ``optimize`` on the shipped example (``examples/design_speed_cot.toml``).

Figures, each against a baseline measured in the same run on the same machine:

* ``evals_per_s``: simulations per second of an optimisation into a fresh store, end to end
  (pymoo, the store, the pool's start included), against the very same configurations run
  on the same pool without the optimiser or a store (``parallel_map`` of ``run_point``).
  The ratio is the optimiser's share of the throughput (goal: >= 0.9 of a sweep's
  rate). Each generation waits for its slowest run, which the pool alone does not.
* ``efficiency``: the same optimisation on 1 worker and on ``--workers``, fresh stores:
  ``(wall_1 / wall_n) / n`` (goal: >= 0.85 on 2 workers).
* ``overhead_ms``: everything but the simulations, per design evaluated: the same
  optimisation replayed from its filled store (nothing is computed), divided by the designs.
  Goal: < 0.1 ms. ``pymoo_ms`` is the share of it spent in pymoo's own ``ask`` and ``tell``
  (timed by wrapping them), which no bookkeeping of foldfin's can remove.
* ``hv``, ``hv_random``, ``hv_ratio``: the hypervolume of NSGA-II's front and that of a
  Latin-hypercube random search with the same budget (``--budget``, 2,000 by default) and
  seed, against one reference point (the worst feasible value of each objective over both,
  plus a tenth of its range).

The rates are measured on ``--rate-budget`` designs (320 by default), the fronts on
``--budget``. The numba cache is warmed first in another process, so that no rate counts a
compilation. On a shared machine the rates vary with the other load. ``--quick`` takes a
population of 4 and 4 designs for both and leaves the other process out (its figures have no
weight, and each pool warms the cache itself): the same code in a few seconds.

Last line, one JSON object: ``{"evals_per_s": <r>, "overhead_ms": <m>, "pymoo_ms": <m>,
"efficiency": <e>, "ratio_to_pool": <x>, "hv": <h>, "hv_random": <h>, "hv_ratio": <x>}``.

Usage: python benchmarks/bench_optimize.py [--quick] [--budget N] [--rate-budget N]
[--workers N]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "design_speed_cot.toml"


def _timed(cls: type, names: tuple[str, ...], spent: list[float]) -> None:
    """Wrap the methods ``names`` of ``cls`` so that their wall time adds up in ``spent``."""
    for name in names:
        method = getattr(cls, name)

        def wrapper(self, *args, __method=method, **kwargs):
            start = time.perf_counter()
            try:
                return __method(self, *args, **kwargs)
            finally:
                spent[0] += time.perf_counter() - start

        setattr(cls, name, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=2000,
                        help="designs of each optimisation whose fronts are compared")
    parser.add_argument("--rate-budget", type=int, default=320,
                        help="designs of the optimisations that measure the rates")
    parser.add_argument("--workers", type=int, default=None, help="worker processes")
    parser.add_argument("--quick", action="store_true", help="population 4, 4 designs each")
    args = parser.parse_args()
    if args.quick:
        args.budget = args.rate_budget = 4
    if not args.quick:
        subprocess.run([sys.executable, "-c",
                        "from foldfin.parallel import warm_up; warm_up()"], check=True)
    from pymoo.core.algorithm import Algorithm
    from pymoo.indicators.hv import HV

    from foldfin.design import load_design
    from foldfin.design.optimize import optimize, pareto_mask
    from foldfin.parallel.pool import default_workers, parallel_map
    from foldfin.sweep.evaluations import config_key
    from foldfin.sweep.task import run_point

    workers = args.workers or default_workers()
    example = load_design(EXAMPLE)
    if args.quick:
        example = dataclasses.replace(example, population=4)
    problem = dataclasses.replace(example, budget=args.rate_budget)
    pymoo_s = [0.0]
    with tempfile.TemporaryDirectory() as tmp:
        store = Path(tmp) / "design.sqlite"
        start = time.perf_counter()
        result = optimize(problem, store, workers=workers)
        wall = time.perf_counter() - start
        _timed(Algorithm, ("ask", "tell"), pymoo_s)
        start = time.perf_counter()
        replay = optimize(problem, store, workers=workers)
        replay_wall = time.perf_counter() - start
        start = time.perf_counter()
        single = optimize(problem, Path(tmp) / "single.sqlite", workers=1)
        single_wall = time.perf_counter() - start
    assert replay.n_computed == 0 and replay.rows == result.rows
    assert single.rows == result.rows  # the worker count changes nothing but the time
    evals_per_s = result.n_computed / wall
    overhead_ms = 1e3 * replay_wall / len(replay.rows)
    pymoo_ms = 1e3 * pymoo_s[0] / len(replay.rows)
    efficiency = single_wall / wall / workers
    # the same configurations on the same pool, without the optimiser or a store (a sweep
    # cannot hold them: its points are overrides checked one by one, and a geometry's mass
    # and inertias change together)
    configs = list({config_key(c): c for c in (
        problem.config({v.key: r[v.key] for v in problem.variables}, s).to_dict()
        for r in result.rows for s in problem.scenarios)}.values())
    start = time.perf_counter()
    outcomes = parallel_map(run_point, configs, workers)
    pool_wall = time.perf_counter() - start
    assert len(outcomes) == result.n_computed
    pool_rate = len(configs) / pool_wall
    print(f"rates: {len(result.rows)} designs, {result.n_computed} runs in {wall:.1f} s on "
          f"{workers} worker(s), {single_wall:.1f} s on 1 (parallel efficiency "
          f"{efficiency:.2f}); replay {replay_wall:.2f} s, of which pymoo {pymoo_s[0]:.2f} s")
    print(f"the same {len(configs)} configurations on the pool alone: {pool_wall:.1f} s "
          f"({pool_rate:.2f} runs/s); optimiser/pool ratio {evals_per_s / pool_rate:.2f}",
          flush=True)

    fronts = dataclasses.replace(example, budget=args.budget)
    start = time.perf_counter()
    nsga = optimize(fronts, None, workers=workers)
    lhs = optimize(dataclasses.replace(fronts, algorithm="random"), None, workers=workers)
    fronts_wall = time.perf_counter() - start
    both = [np.array([[-r["mean_speed_m_s"], r["cost_of_transport_j_kg_m"]]
                      for r in res.rows]) for res in (nsga, lhs)]
    feasible = [np.array([r["feasible"] for r in res.rows]) for res in (nsga, lhs)]
    pooled = np.vstack([f[m] for f, m in zip(both, feasible)])
    worst, best = pooled.max(axis=0), pooled.min(axis=0)
    reference = worst + 0.1 * np.where(worst > best, worst - best, 1.0)
    hv = [float(HV(ref_point=reference)(f[pareto_mask(f, m)])) for f, m in zip(both, feasible)]
    print(f"fronts: {len(nsga.rows)} designs each in {fronts_wall:.0f} s; "
          f"{len(nsga.front)} on NSGA-II's front, {int(pareto_mask(both[1], feasible[1]).sum())}"
          f" on the random search's")
    print(json.dumps({"evals_per_s": round(evals_per_s, 2), "overhead_ms": round(overhead_ms, 3),
                      "pymoo_ms": round(pymoo_ms, 3), "efficiency": round(efficiency, 3),
                      "ratio_to_pool": round(evals_per_s / pool_rate, 3),
                      "hv": float(f"{hv[0]:.6g}"), "hv_random": float(f"{hv[1]:.6g}"),
                      "hv_ratio": round(hv[0] / hv[1], 3) if hv[1] else None}))


if __name__ == "__main__":
    main()
