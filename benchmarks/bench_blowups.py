"""How long the runs that blow up take to fail (issue 8, class 4: under 10 s each).

The suite asserts what is deterministic (the guard that stops each run, and the step attempts
it spent); the wall-clock figure depends on the machine and its load, so it is measured here.
Each case runs once after a warm-up run that loads numba's cache. Prints one line per case and
a last line ``blowups_max_s=<s> target_s=10``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from simulation.test_blowups import BLOWUPS  # noqa: E402

from foldfin.config.presets import get_config  # noqa: E402
from foldfin.simulation import simulate  # noqa: E402


def main() -> None:
    config = get_config("paper", "T2")
    simulate(config.with_overrides({"run.duration": 4 * config.drive.period}))  # warm-up
    worst = 0.0
    for name, (overrides, *_rest) in sorted(BLOWUPS.items()):
        case = config.with_overrides(overrides)
        start = time.perf_counter()
        result = simulate(case)
        wall = time.perf_counter() - start
        worst = max(worst, wall)
        attempts = result.stats["n_steps"] + result.stats["n_rejected"]
        print(f"{name}: status={result.status} wall_s={wall:.2f} attempts={attempts} "
              f"t_end={result.time[-1]:.4g} s")
    print(f"blowups_max_s={worst:.2f} target_s=10")


if __name__ == "__main__":
    main()
