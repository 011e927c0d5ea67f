"""Train a PPO agent of stable-baselines3 on a randomised, sensed foldfin environment and score
it against the tuned heading loop on the same worlds (not run by the tests).

Needs the optional packages: ``pip install -e ".[gym,rl]"``. The environment is the paper
preset, T2, at 0.75 Hz (docs/control.md, "Environments"), with the world of
:data:`WORLD` drawn at every reset (the coefficients C_M, C_d, C_D, C_L, C_a off by up to
+-30 %, a uniform current of up to 0.05 m/s in any direction, a start pose off by up to
0.1 m and 0.3 rad) and the agent observing the EKF's estimate from a camera and a gyro with
noise of up to the issue's 5 cm, 5 degrees and 0.05 rad/s, up to 10 % of the frames lost
and up to 0.1 s of latency (``observe = "sensors"``). The reward is the truth's.

After training (``--minutes`` of wall time at most, or ``TIMESTEPS`` steps), the PPO policy,
the scripted heading loop (:mod:`foldfin.envs.baselines`) and straight swimming are scored on
seeds 0-9 of the same randomised, sensed environment (one seed draws one world, the same for
every policy), then on the nominal one (no randomisation, the truth observed). Figures:
docs/control.md, "Environments for sim-to-real".

Usage: python examples/train_sb3.py [ENV_ID] [TIMESTEPS] [--minutes M] [--truth | --nominal]
(``--truth``: the randomised world, the true state observed; ``--nominal``: the nominal
world, the true state observed).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

import foldfin.envs  # noqa: F401  (registers the ids)
from foldfin.config.presets import get_config
from foldfin.envs import Randomisation
from foldfin.envs.baselines import BASELINE_SEEDS, scripted_policy

WORLD = Randomisation(C_M=(0.7, 1.3), C_d=(0.7, 1.3), C_D=(0.7, 1.3), C_L=(0.7, 1.3),
                      C_a=(0.7, 1.3), current="uniform", current_speed=(0.0, 0.05),
                      current_direction=(-math.pi, math.pi), start_x=(-0.1, 0.1),
                      start_y=(-0.1, 0.1), start_heading=(-0.3, 0.3))
"""The randomised plant and start pose."""

SENSORS = dataclasses.replace(WORLD, camera_position_noise=(0.0, 0.05),
                              camera_heading_noise=(0.0, math.radians(5.0)),
                              gyro_noise=(0.0, 0.05), dropout=(0.0, 0.1), latency=(0.0, 0.1))
"""And the randomised sensors."""


class StopAfter(BaseCallback):
    """Ends training once ``seconds`` of wall time have passed."""

    def __init__(self, seconds: float):
        super().__init__()
        self.seconds, self.start = seconds, time.perf_counter()

    def _on_step(self) -> bool:
        return time.perf_counter() - self.start < self.seconds


def score(env: gym.Env, act) -> tuple[float, float]:
    """Mean and standard deviation of the returns of ``act(obs)`` over BASELINE_SEEDS."""
    returns = []
    for seed in BASELINE_SEEDS:
        if hasattr(act, "reset"):
            act.reset()
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs))
            total += reward
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns)), float(np.std(returns))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("env_id", nargs="?", default="foldfin/HeadingHold-v0")
    parser.add_argument("timesteps", nargs="?", type=int, default=10_000_000)
    parser.add_argument("--minutes", type=float, default=14.0)
    parser.add_argument("--truth", action="store_true")
    parser.add_argument("--nominal", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)  # the plant, not the network, is the cost
    observe, randomise = ("truth", WORLD) if args.truth else ("truth", None) \
        if args.nominal else ("sensors", SENSORS)
    conditions = {"randomise": randomise, "observe": observe}
    # rtol 1e-5 doubles the steps per second (docs/control.md, "Speed")
    config = get_config("paper", "T2").with_overrides({"solver.rtol": 1e-5})
    # stable-baselines3 steps its own VecEnv, not Gymnasium's vector environments; given an
    # id it would ask for render_mode="rgb_array", which the environments do not render
    vec = make_vec_env(functools.partial(gym.make, args.env_id), n_envs=4, seed=0,
                       env_kwargs={"config": config, **conditions})
    model = PPO("MlpPolicy", vec, n_steps=512, batch_size=256, seed=0, verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, callback=StopAfter(60.0 * args.minutes))
    trained = time.perf_counter() - start
    print(f"trained {model.num_timesteps} steps in {trained:.0f} s", flush=True)
    world = "nominal" if args.nominal else "randomised"
    model.save(f"ppo_{args.env_id.split('/')[-1]}_{world}_{observe}")

    def ppo(obs):
        return model.predict(obs, deterministic=True)[0]

    # scored as the baselines were: at the preset's own tolerance
    trials = [(f"{world}, {observe}", conditions)] + ([] if args.nominal else
                                                       [("nominal, truth", {})])
    for label, kwargs in trials:
        env = gym.make(args.env_id, **kwargs)
        for name, act in (("ppo", ppo),
                          ("scripted", scripted_policy(env.unwrapped, "scripted")),
                          ("straight", scripted_policy(env.unwrapped, "straight"))):
            mean, std = score(env, act)
            print(f"{args.env_id} {label}: {name} return {mean:.1f} +- {std:.1f} over seeds "
                  f"{BASELINE_SEEDS[0]}-{BASELINE_SEEDS[-1]}", flush=True)


if __name__ == "__main__":
    main()
