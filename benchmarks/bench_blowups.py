"""How long the runs that blow up take to fail (target: under 10 s each).

The suite asserts what is deterministic (the guard that stops each run, and the step attempts
it spent); the wall-clock figure depends on the machine and its load, so it is measured here.
Each case runs once after a warm-up run that loads numba's cache. ``--quick`` runs the same
cases with a hundredth of the step budget per stroke cycle (``solver.max_steps_per_cycle``),
so the stiff ones stop on that guard in a fraction of a second.

Prints one line per case and a last line, one JSON object: ``{"blowups_max_s": <s>,
"target_s": 10, "cases": <count>, "failed": <count that failed, as all should>}``.
Usage: python benchmarks/bench_blowups.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from simulation.test_blowups import BLOWUPS  # noqa: E402

from foldfin.config.presets import get_config  # noqa: E402
from foldfin.simulation import simulate  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="a hundredth of the step budget per stroke cycle")
    args = parser.parse_args()
    config = get_config("paper", "T2")
    simulate(config.with_overrides({"run.duration": 4 * config.drive.period}))  # warm-up
    budget = {"solver.max_steps_per_cycle": config.solver.max_steps_per_cycle // 100}
    worst, failed = 0.0, 0
    for name, (overrides, *_rest) in sorted(BLOWUPS.items()):
        case = config.with_overrides({**overrides, **(budget if args.quick else {})})
        start = time.perf_counter()
        result = simulate(case)
        wall = time.perf_counter() - start
        worst = max(worst, wall)
        failed += result.status == "failed"
        attempts = result.stats["n_steps"] + result.stats["n_rejected"]
        print(f"{name}: status={result.status} wall_s={wall:.2f} attempts={attempts} "
              f"t_end={result.time[-1]:.4g} s")
    print(json.dumps({"blowups_max_s": round(worst, 2), "target_s": 10, "cases": len(BLOWUPS),
                      "failed": failed}))


if __name__ == "__main__":
    main()
