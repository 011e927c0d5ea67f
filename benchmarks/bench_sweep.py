"""Benchmark: a sweep of 20 s runs (frequency 0.5-2.25 Hz x fin T1-T4 x two modes, paper
preset) on a local process pool, into a fresh SQLite store.

The rate is end to end: from ``run_sweep`` to its table, with the pool's start and the
load of the compiled simulator included (the numba cache is warmed first, in a separate
process, so a cold compile is not counted). A second, resumed call must run nothing
(checked). "workers busy" is the share of the workers' wall time spent in runs: what is left
is the sweep's own overhead. On a shared machine the rate varies with the other load; the
best of ``--repeat`` sweeps is reported. ``--quick`` sweeps 4 runs of 6 s (T1, T2 at 1.5
and 2 Hz, straight) once: the same code in a few seconds.

Last line, one JSON object: ``{"runs_per_s": <r>, "cores": <n>, "runs": <count>, "busy":
<share of the workers' time spent in runs>}``.
Usage: python benchmarks/bench_sweep.py [--quick] [--workers N] [--repeat K]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes (default: every available core)")
    parser.add_argument("--repeat", type=int, default=3,
                        help="sweeps to time; the best is reported")
    parser.add_argument("--quick", action="store_true", help="4 runs of 6 s, one sweep")
    args = parser.parse_args()
    # warm the numba cache in another process (a cold compile is not what we measure)
    subprocess.run([sys.executable, "-c", "from foldfin.parallel import warm_up; warm_up()"],
                   check=True)
    from foldfin.sweep import Sweep, default_workers, run_sweep

    if args.quick:
        args.repeat, duration = 1, 6.0
        grid = {"fin": ["T1", "T2"], "drive.frequency": [1.5, 2.0]}
    else:
        duration = 20.0
        grid = {"drive.mode": ["straight", "turn-left"], "fin": ["T1", "T2", "T3", "T4"],
                "drive.frequency": [0.5 + 0.25 * k for k in range(8)]}
    sweep = Sweep(grid=grid, fixed={"run.duration": duration}, name="bench")
    workers = args.workers or default_workers()
    rates, busies = [], []
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            store = Path(tmp) / "bench.sqlite"
            start = time.perf_counter()
            result = run_sweep(sweep, store, workers=workers, progress=False)
            wall = time.perf_counter() - start
            again = run_sweep(sweep, store, workers=workers, progress=False)
        assert result.n_computed == len(sweep) and again.n_computed == 0
        per_run = result.table["wall_s"]
        statuses = result.table["status"].value_counts().to_dict()
        busy = per_run.sum() / (wall * workers)  # time the workers spent simulating
        print(f"{len(sweep)} runs of {duration:g} s in {wall:.2f} s on {workers} workers: "
              f"{len(sweep) / wall:.2f} runs/s; per run {per_run.median():.3f} s median, "
              f"{per_run.max():.3f} s max; workers busy {busy:.0%}; statuses {statuses}")
        rates.append(len(sweep) / wall)
        busies.append(busy)
    best = max(range(len(rates)), key=rates.__getitem__)
    print(json.dumps({"runs_per_s": round(rates[best], 2), "cores": workers, "runs": len(sweep),
                      "busy": round(float(busies[best]), 3)}))


if __name__ == "__main__":
    main()
