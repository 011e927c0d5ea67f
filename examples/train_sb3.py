"""Train a PPO agent of stable-baselines3 on a foldfin environment (not run by the tests).

Needs the optional packages: ``pip install -e ".[gym]" stable-baselines3``. The environment
is the paper preset, T2, at 0.75 Hz (docs/control.md, "Environments"); the scripted heading
loop scores -38.6 +- 20.5 on ``foldfin/HeadingHold-v0`` (seeds 0-9), straight swimming
-149.3 +- 41.9: the numbers to beat. Measured with this script: -59.4 +- 26.0 after 100,000
steps (2 min 22 s on 2 cores), -44.4 +- 24.0 after 400,000 (7 min 36 s); docs/control.md.

Usage: python examples/train_sb3.py [ENV_ID] [TIMESTEPS]
"""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import foldfin.envs  # noqa: F401  (registers the ids)
from foldfin.config.presets import get_config
from foldfin.envs.baselines import BASELINE_SEEDS


def main() -> None:
    env_id = sys.argv[1] if len(sys.argv) > 1 else "foldfin/HeadingHold-v0"
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 200_000
    # rtol 1e-5 doubles the steps per second (docs/control.md, "Speed")
    config = get_config("paper", "T2").with_overrides({"solver.rtol": 1e-5})
    # stable-baselines3 steps its own VecEnv, not Gymnasium's vector environments
    vec = make_vec_env(env_id, n_envs=4, seed=0, env_kwargs={"config": config})
    model = PPO("MlpPolicy", vec, n_steps=512, batch_size=256, seed=0, verbose=1)
    model.learn(total_timesteps=steps)
    model.save(f"ppo_{env_id.split('/')[-1]}")

    env = gym.make(env_id)  # scored as the baselines were: at the preset's own tolerance
    returns = []
    for seed in BASELINE_SEEDS:
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            done = terminated or truncated
        returns.append(total)
    print(f"{env_id}: return {np.mean(returns):.1f} +- {np.std(returns):.1f} "
          f"over seeds {BASELINE_SEEDS[0]}-{BASELINE_SEEDS[-1]}")


if __name__ == "__main__":
    main()
