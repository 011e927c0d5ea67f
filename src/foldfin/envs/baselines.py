"""Scripted baselines of the environments: the controllers of :mod:`foldfin.control` as
policies of the observation (read by the tasks' ``OBS_NAMES``), and their evaluation over
fixed seeds.

* ``HeadingHold``: :class:`~foldfin.control.HeadingPID` on the observed heading error;
* ``SwimToTarget``: the same loop on the bearing of the target in the body frame;
* ``PathFollow``: line-of-sight guidance on the observed cross-track error and path angle,
  psi_d - psi = pi_p - psi - atan(e / Delta) (:class:`~foldfin.control.ALOS` without
  the adaptation, which needs the absolute heading), on the heading loop (which wraps it);
* ``DepthHold``: a PD loop on the observed depth error with pitch feedback
  (:func:`depth_command`), the one command to every depth actuator of the action;
* ``straight``: full throttle, no turn, the depth actuators centred (the open-loop
  baseline), on every environment;
* ``random``: uniform actions from the action space, seeded.

The policies read only the observation: with ``observe = "sensors"`` they steer on the
navigation's estimate, as the agent does.

``python scripts/env_baselines.py`` writes the table of ``docs/control.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from foldfin.control.controllers import ALOS, HeadingPID
from foldfin.control.plant import Observation
from foldfin.envs.env import FinEnv
from foldfin.envs.tasks import DepthHold, HeadingHold, PathFollow, SwimToTarget

__all__ = ["BASELINE_SEEDS", "DEPTH_GAINS", "Policy", "depth_command", "evaluate",
           "scripted_policy"]

BASELINE_SEEDS = tuple(range(10))
"""The seeds of the baselines in docs/control.md."""

Policy = Callable[[np.ndarray], np.ndarray]
"""A policy: observation -> action (the task's ``action_names``)."""

DEPTH_GAINS = {"kp": 3.0, "kd": 1.0, "k_pitch": 0.7}
"""The DepthHold baseline's gains: per m of depth error, per m/s of depth rate, per rad of
pitch (a full command at 0.33 m of error). Tuned by hand on seeds 0-2: a larger ``kd`` or
``kp`` (5-10) limit-cycles through the slider's and the pitch's lag, the stroke's heave
making the depth rate noisy; the pitch term damps the loop with the attitude that sets the
dive rate."""


def depth_command(named: dict[str, float]) -> float:
    """The DepthHold baseline's command in [-1, 1] of the observation ``named``: u =
    -(kp e + kd e' + k_pitch theta), e the depth error (m), e' = v_x sin theta - v_z cos theta
    cos phi the depth rate (m/s; the sway's share left out), theta the pitch (rad)."""
    pitch, roll = float(named["pitch"]), float(named["roll"])
    rate = float(named["v_x"]) * math.sin(pitch) - float(named["v_z"]) * math.cos(pitch) \
        * math.cos(roll)
    u = -(DEPTH_GAINS["kp"] * float(named["depth_error"]) + DEPTH_GAINS["kd"] * rate
          + DEPTH_GAINS["k_pitch"] * pitch)
    return min(1.0, max(-1.0, u))


def _depth_policy(env: FinEnv) -> Policy:
    names, actions = env.task.OBS_NAMES, env.task.action_names

    def policy(obs: np.ndarray) -> np.ndarray:
        u = depth_command(dict(zip(names, obs)))
        chosen = {"tilt": u, "slider": u, "turn": 0.0, "throttle": 1.0}
        return np.array([chosen[name] for name in actions], dtype=np.float32)

    return policy


def _heading_policy(env: FinEnv, error_of: Callable[[dict[str, Any]], float]) -> Policy:
    gains = {k: ALOS.GAINS[k] for k in HeadingPID.GAINS} if isinstance(env.task, PathFollow) \
        else HeadingPID.GAINS
    pid = HeadingPID(env.config, gains, control_period=env.control_period)
    names = env.task.OBS_NAMES

    def policy(obs: np.ndarray) -> np.ndarray:
        named = dict(zip(names, obs))
        # the loop gets the error as the reference of psi = 0 (it wraps it), and the
        # observed velocities
        o = Observation(0.0, 0.0, 0.0, 0.0, float(named["v_x"]), float(named["v_y"]),
                        float(named["omega_z"]))
        pid.step(error_of(named), o)
        return np.array([pid.state.command, 1.0], dtype=np.float32)

    policy.reset = pid.reset  # type: ignore[attr-defined]
    return policy


def scripted_policy(env: FinEnv, name: str = "scripted", seed: int = 0) -> Policy:
    """The baseline ``name`` (``"scripted"``, ``"straight"``, ``"random"``) for ``env``'s
    task."""
    actions = env.task.action_names
    if name == "straight":
        straight = np.array([1.0 if a == "throttle" else 0.0 for a in actions],
                            dtype=np.float32)
        return lambda obs: straight.copy()
    if name == "random":
        rng = np.random.default_rng(seed)
        return lambda obs: rng.uniform(-1.0, 1.0, size=len(actions)).astype(np.float32)
    if name != "scripted":
        raise ValueError(f"name: expected scripted, straight or random, got {name!r}")
    task = env.task
    if isinstance(task, HeadingHold):
        return _heading_policy(env, lambda o: math.atan2(o["sin_error"], o["cos_error"]))
    if isinstance(task, SwimToTarget):
        return _heading_policy(env, lambda o: math.atan2(o["target_y"], o["target_x"]))
    if isinstance(task, PathFollow):
        delta = ALOS.GAINS["lookahead"]
        return _heading_policy(env, lambda o: math.atan2(
            o["sin_path_angle"], o["cos_path_angle"]) - math.atan(o["cross_track"] / delta))
    if isinstance(task, DepthHold):
        return _depth_policy(env)
    raise ValueError(f"no scripted policy for the task {type(task).__name__}")


def evaluate(env: FinEnv, name: str, seeds: Sequence[int] = BASELINE_SEEDS
             ) -> tuple[float, float, list[float]]:
    """(mean, standard deviation, returns) of the baseline ``name`` over one episode per
    seed (the undiscounted sum of rewards)."""
    returns = []
    for seed in seeds:
        policy = scripted_policy(env, name, seed)
        if hasattr(policy, "reset"):
            policy.reset()
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            total += reward
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns)), float(np.std(returns)), returns
