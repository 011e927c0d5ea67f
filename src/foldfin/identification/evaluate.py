"""Evaluating a fit's candidates: batches of simulations on the shared process pool.

:class:`Evaluator` maps configurations to :class:`SimData` (the channels a fit needs, plus the
run's steady-state metrics), on all cores with :class:`foldfin.parallel.WorkerPool` (each
worker loads the compiled model once, at start-up) or in this process (``workers=1``). It
counts the simulations it ran and reports them through :class:`foldfin.progress.Progress`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.formats.text import shown
from foldfin.metrics import analyse
from foldfin.parallel.pool import WorkerDied, WorkerPool, default_workers, result_of
from foldfin.progress import Progress
from foldfin.simulation import simulate

__all__ = ["CHANNELS", "Evaluator", "SimData", "run_simulation"]

CHANNELS = ("X", "Y", "psi", "v_x", "v_y", "omega_z", "theta_L", "gamma_L1", "gamma_L2",
            "theta_R", "gamma_R1", "gamma_R2")
"""The channels a :class:`SimData` keeps."""


@dataclass
class SimData:
    """What one simulation returns to a fit: time, channels, status and steady metrics."""

    ok: bool
    message: str
    time: np.ndarray = field(default_factory=lambda: np.empty(0))
    channels: dict[str, np.ndarray] = field(default_factory=dict)
    metrics: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]


def run_simulation(config: Config) -> SimData:
    """Simulate ``config`` and keep :data:`CHANNELS` and the metrics of :func:`analyse`."""
    start = time.perf_counter()
    try:
        result = simulate(config)
    except Exception as exc:  # a config the model cannot run is a failed evaluation
        return SimData(False, f"{type(exc).__name__}: {exc}", wall_s=time.perf_counter() - start)
    if result.status != "success":
        return SimData(False, result.message, wall_s=time.perf_counter() - start)
    channels = {name: np.asarray(result[name], dtype=np.float64) for name in CHANNELS}
    try:
        metrics = analyse(result).to_dict()
    except Exception as exc:  # pragma: no cover - analyse does not raise for runs that ran
        metrics = {"status": "failed", "message": str(exc)}
    return SimData(True, result.message, np.asarray(result.time, dtype=np.float64), channels,
                   metrics, time.perf_counter() - start)


class Evaluator:
    """Run batches of simulations, in parallel when ``workers != 1``.

    ``workers``: number of processes (``None`` or 0: every core this process may use; 1: run
    in this process). ``progress``: True for a rich progress bar on stderr (only when stderr
    is a terminal), or a callable ``(n_done_total, description)``. Use as a context manager,
    or call :meth:`close`.
    """

    def __init__(self, workers: int | None = None, *,
                 progress: bool | Callable[[int, str], None] = False) -> None:
        self.workers = default_workers() if not workers else int(workers)
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {shown(workers)}")
        self.n_simulations = 0
        self.sim_seconds = 0.0
        self._pool: Any = None
        self._progress_arg = progress
        self._bar: Any = None
        self._task: Any = None
        self.description = "simulations"

    # ----------------------------------------------------------------- lifecycle
    def __enter__(self) -> Evaluator:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _ensure_pool(self) -> WorkerPool | None:
        if self._pool is None and self.workers > 1:
            self._pool = WorkerPool(self.workers)
        return self._pool

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None

    # ----------------------------------------------------------------- progress
    def set_description(self, text: str) -> None:
        self.description = text
        self._report()

    def _report(self) -> None:
        progress = self._progress_arg
        if callable(progress):
            progress(self.n_simulations, self.description)
            return
        if progress is not True:
            return
        if self._bar is None:
            self._bar = Progress(self.description, None, unit="simulations").__enter__()
            if not self._bar.active:
                self._progress_arg = False
                self._bar = None
                return
        self._bar.update(self.n_simulations, description=self.description)

    # ----------------------------------------------------------------- running
    def run(self, configs: Sequence[Config]) -> list[SimData]:
        """Simulate every configuration; results in the order given."""
        configs = list(configs)
        if not configs:
            return []
        out: list[SimData | None] = [None] * len(configs)
        pool = self._ensure_pool() if len(configs) > 1 else None
        if pool is None:
            for i, config in enumerate(configs):
                out[i] = run_simulation(config)
                self._count(out[i])
        else:
            try:
                futures = {pool.submit(run_simulation, c): i for i, c in enumerate(configs)}
                for future in as_completed(futures):
                    out[futures[future]] = result_of(future)
                    self._count(out[futures[future]])
            except WorkerDied as exc:
                self.close()
                raise RuntimeError(
                    f"{exc}; a script that fits in parallel where fork is not safe must guard "
                    "its top level with `if __name__ == \"__main__\":` (spawned workers import "
                    "it), or use workers=1") from None
        return [o for o in out if o is not None]

    def _count(self, sim: SimData | None) -> None:
        self.n_simulations += 1
        if sim is not None and math.isfinite(sim.wall_s):
            self.sim_seconds += sim.wall_s
        self._report()
