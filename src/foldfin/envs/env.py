"""The Gymnasium environment: a task (:mod:`foldfin.envs.tasks`) on the plant, stepped one
control period per action.

Action: ``Box(-1, 1, (2,), float32)``, ``[turn, throttle]``. ``throttle`` sets the amplitude
of the stronger fin, b = (1 + throttle) / 2 in [0, 1]; ``turn`` = u in [-1, 1] weakens one fin
(:func:`foldfin.control.differential_amplitudes`: u > 0 turns left). An action outside the
Box is clipped to it (a non-finite one is refused with ValueError). The amplitudes take
effect at once; the stroke (frequency, eps_T, eps_P) is the configuration's.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from foldfin.config.params import Config
from foldfin.config.presets import get_config
from foldfin.control.controllers import differential_amplitudes
from foldfin.control.plant import Plant
from foldfin.control.run import start_state
from foldfin.envs.tasks import HeadingHold, PathFollow, SwimToTarget, Task
from foldfin.model.scenario import STROKE_TOLERANCE

__all__ = ["CONTROL_PERIOD", "FinEnv", "HeadingHoldEnv", "PathFollowEnv", "SwimToTargetEnv",
           "amplitudes_of"]

CONTROL_PERIOD = 0.1
"""The environments' control period, s (an action every 0.1 s, 13 per stroke at 0.75 Hz)."""


def amplitudes_of(action: np.ndarray) -> tuple[float, float]:
    """(a_L, a_R) of an action ``[turn, throttle]``, clipped to the Box; ValueError for a
    non-finite one."""
    turn, throttle = _clipped(action)
    return differential_amplitudes(turn, 0.5 * (1.0 + throttle))


def _clipped(action) -> tuple[float, float]:
    try:
        turn, throttle = (float(v) for v in np.asarray(action).reshape(-1))
    except (TypeError, ValueError):
        turn = throttle = math.nan
    if not (math.isfinite(turn) and math.isfinite(throttle)):
        raise ValueError(f"action: expected 2 finite numbers [turn, throttle], got {action!r}")
    return min(1.0, max(-1.0, turn)), min(1.0, max(-1.0, throttle))


class FinEnv(gym.Env):
    """A :class:`~foldfin.envs.tasks.Task` on the robot of ``config`` (default: the paper
    preset, T2). ``reset(seed=...)`` draws the task from ``self.np_random``; the physics is
    deterministic, so one seed gives bitwise one episode for one action sequence."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, task: Task, config: Config | None = None,
                 control_period: float = CONTROL_PERIOD):
        self.config = get_config("paper", "T2") if config is None else config
        self.task = task
        if not control_period >= self.config.solver.dt:
            raise ValueError(f"control_period: {control_period!r} s is shorter than the "
                             f"integrator's step solver.dt = {self.config.solver.dt:g} s")
        self.control_period = control_period
        self.max_steps = math.ceil(task.episode_time / control_period - STROKE_TOLERANCE)
        self.plant = Plant(self.config)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(task.size,),
                                                dtype=np.float32)
        self.steps = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        pose = self.task.reset(self.np_random)
        self.plant.reset(start_state(self.config, pose))
        self.steps = 0
        return self.task.observe(self.plant.observe()), {"t": 0.0}

    def step(self, action):
        turn, throttle = _clipped(action)
        self.plant.set_amplitudes(*differential_amplitudes(turn, 0.5 * (1.0 + throttle)))
        self.steps += 1
        ok = self.plant.advance(self.steps * self.control_period)
        o = self.plant.observe()
        reward, terminated, info = self.task.step(o, (turn, throttle))
        info["t"] = o.t
        if not ok:  # a failed integration ends the episode (never with the presets)
            terminated = True
            info["outcome"] = "failed"
            info["message"] = self.plant.message
        truncated = not terminated and self.steps >= self.max_steps
        return self.task.observe(o), float(reward), terminated, truncated, info


class HeadingHoldEnv(FinEnv):
    """``foldfin/HeadingHold-v0``: :class:`~foldfin.envs.tasks.HeadingHold`."""

    def __init__(self, config: Config | None = None, control_period: float = CONTROL_PERIOD,
                 **task: Any):
        super().__init__(HeadingHold(**task), config, control_period)


class SwimToTargetEnv(FinEnv):
    """``foldfin/SwimToTarget-v0``: :class:`~foldfin.envs.tasks.SwimToTarget`."""

    def __init__(self, config: Config | None = None, control_period: float = CONTROL_PERIOD,
                 **task: Any):
        super().__init__(SwimToTarget(**task), config, control_period)


class PathFollowEnv(FinEnv):
    """``foldfin/PathFollow-v0``: :class:`~foldfin.envs.tasks.PathFollow`."""

    def __init__(self, config: Config | None = None, control_period: float = CONTROL_PERIOD,
                 **task: Any):
        super().__init__(PathFollow(**task), config, control_period)
