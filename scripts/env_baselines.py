"""Print the baselines table of docs/control.md: each environment's scripted, straight and
random policies (:mod:`foldfin.envs.baselines`) over the seeds ``BASELINE_SEEDS``, mean and
standard deviation of the return. Usage: python scripts/env_baselines.py (a few minutes)."""

from __future__ import annotations

import gymnasium as gym

import foldfin.envs  # noqa: F401  (registers the ids)
from foldfin.envs import ENV_IDS
from foldfin.envs.baselines import BASELINE_SEEDS, evaluate

if __name__ == "__main__":
    print(f"seeds {BASELINE_SEEDS[0]}-{BASELINE_SEEDS[-1]}, one episode each")
    print("| environment | scripted | straight | random |")
    print("|---|---|---|---|")
    for env_id in ENV_IDS:
        env = gym.make(env_id).unwrapped
        cells = []
        for name in ("scripted", "straight", "random"):
            mean, std, _ = evaluate(env, name)
            cells.append(f"{mean:.1f} +- {std:.1f}")
        print(f"| `{env_id}` | " + " | ".join(cells) + " |", flush=True)
