"""A native vector environment: N environments stepped together, their integrations in threads.

:class:`FinVectorEnv` holds ``num_envs`` single environments (:class:`foldfin.envs.env.FinEnv`)
and steps them in a pool of ``workers`` threads: the compiled integration
(:func:`foldfin.simulation.integrate_model`) releases the GIL, so the threads integrate at
once on as many cores (the process pool of :mod:`foldfin.parallel` would pay a pickle of
every observation and action per step, far more than a 0.1 s step costs). The numbers do not
depend on the threads: each environment is the single one, so a vector environment gives,
env by env, the episodes of single environments with the same seeds and actions
(``tests/envs/test_vector.py``).

Autoreset: ``NEXT_STEP`` (Gymnasium's default): the step after an episode ends resets that
environment (its action is ignored; reward 0, neither terminated nor truncated). Seeds: an
int ``seed`` seeds environment i with ``seed + i``, a list seeds each.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from foldfin.envs.env import FinEnv

__all__ = ["MAX_ENVS", "FinVectorEnv"]


MAX_ENVS = 4096
"""The most environments (and threads) a vector environment holds: each is a plant and its
integrator's buffers; beyond a few thousand no machine has the cores to step them together."""


def _check_count(name: str, value: Any) -> None:
    """Refuse a count of environments or threads that is not an integer in [1, MAX_ENVS]."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer in [1, {MAX_ENVS}], got {value!r}")
    if not 1 <= value <= MAX_ENVS:
        raise ValueError(f"{name}: expected an integer in [1, {MAX_ENVS}], got {value!r}")


class FinVectorEnv(VectorEnv):
    """``num_envs`` copies of ``FinEnv(**kwargs)`` stepped in ``workers`` threads (default:
    the usable cores, at most ``num_envs``); the vector entry point of every registered
    id."""

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int, workers: int | None = None, **kwargs: Any):
        _check_count("num_envs", num_envs)
        if workers is not None:
            _check_count("workers", workers)
        self.envs = [FinEnv(**kwargs) for _ in range(num_envs)]
        self.num_envs = num_envs
        self.single_observation_space = self.envs[0].observation_space
        self.single_action_space = self.envs[0].action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else \
            (os.cpu_count() or 1)
        self.workers = min(num_envs, usable if workers is None else workers)
        self._pool = ThreadPoolExecutor(self.workers) if self.workers > 1 else None
        self._ended = np.zeros(num_envs, dtype=bool)

    def _map(self, fn, items):
        """``[fn(*item) for item in items]``, in ``workers`` contiguous chunks (one task
        per thread and call: the pool's overhead is paid once per chunk, not per env)."""
        if self._pool is None:
            return [fn(*item) for item in items]
        bounds = np.linspace(0, len(items), self.workers + 1).round().astype(int)
        chunks = [items[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
        done = self._pool.map(lambda chunk: [fn(*item) for item in chunk], chunks)
        return [out for chunk in done for out in chunk]

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict | None = None):
        if seed is None or isinstance(seed, int):
            seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
        out = self._map(lambda env, s: env.reset(seed=s, options=options),
                        list(zip(self.envs, seeds)))
        self._ended[:] = False
        infos: dict[str, Any] = {}
        for i, (_, info) in enumerate(out):
            infos = self._add_info(infos, info, i)
        return np.stack([o for o, _ in out]), infos

    def step(self, actions):
        if any(env.state is None for env in self.envs):
            raise ResetNeeded("step: call reset() before the first step")
        actions = self.check_actions(actions)

        def one(i, env):
            if self._ended[i]:
                obs, info = env.reset()
                return obs, 0.0, False, False, info
            return env.step(actions[i])

        out = self._map(one, list(enumerate(self.envs)))
        obs = np.stack([o[0] for o in out])
        rewards = np.array([o[1] for o in out], dtype=np.float64)
        terminated = np.array([o[2] for o in out], dtype=bool)
        truncated = np.array([o[3] for o in out], dtype=bool)
        infos: dict[str, Any] = {}
        for i, o in enumerate(out):
            infos = self._add_info(infos, o[4], i)
        self._ended = terminated | truncated
        return obs, rewards, terminated, truncated, infos

    def check_actions(self, actions: Any) -> np.ndarray:
        """``actions`` as a float64 array of shape (num_envs, n), n the task's action size,
        every entry finite, or one line of ValueError naming the first bad row; nothing is
        stepped before this holds."""
        names = self.envs[0].task.action_names
        shape, listed = (self.num_envs, len(names)), ", ".join(names)
        try:
            array = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"actions: expected an array of shape {shape} of numbers, got "
                             f"{actions!r}") from None
        if array.shape != shape:
            raise ValueError(f"actions: expected shape {shape} ([{listed}] per env), got "
                             f"{array.shape}")
        bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
        if bad.size:
            raise ValueError(f"actions[{bad[0]}]: expected {len(names)} finite numbers "
                             f"[{listed}], got {array[bad[0]].tolist()}")
        return array

    def close_extras(self, **kwargs: Any) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

