"""The work of a sweep: the task of one point, and running points on the shared pool.

:func:`run_point` is a pure function of a point's configuration (the task, here and on Dask).
:func:`pool_outcomes` runs points on :mod:`foldfin.parallel.pool`, whose workers each load the
compiled simulator once, ignore Ctrl-C (the sweep process handles it), and exit when the sweep
process dies, however it dies.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Iterator, Sequence
from typing import Any

from foldfin.config.params import Config
from foldfin.metrics import analyse
from foldfin.parallel.pool import WorkerDied, imap_completed
from foldfin.simulation import simulate
from foldfin.sweep.spec import Point

__all__ = ["Outcome", "pool_outcomes", "run_point"]

Outcome = dict[str, Any]
"""What :func:`run_point` returns: ``status`` ("ok", "not-steady" or "failed": the metrics'
status), ``message``, ``metrics`` (``Metrics.to_dict()``, or None when the run raised),
``run_status`` and ``run_message`` (the simulation's own: "success" or "failed" and what
happened, "error" when it raised), ``wall_s`` and ``worker`` (``host:pid``)."""


# --------------------------------------------------------------------------- the task

def run_point(config: dict[str, Any]) -> Outcome:
    """Simulate and analyse the configuration ``config`` (``Config.to_dict()`` form).

    Never raises: an exception becomes ``status = "failed"`` (``run_status = "error"``) with
    its message. Idempotent and deterministic: the statuses, messages and metrics depend on
    ``config`` alone (bitwise, in any process); only ``wall_s`` and ``worker`` describe the
    execution.
    """
    start = time.perf_counter()
    try:
        result = simulate(Config.from_dict(config))
        metrics = analyse(result).to_dict()
        status, message = metrics["status"], metrics["message"]
        run_status, run_message = result.status, result.message
    except Exception as exc:  # noqa: BLE001 - a failed point must not stop the sweep
        metrics, status, run_status = None, "failed", "error"
        message = run_message = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    return {"status": status, "message": message, "metrics": metrics,
            "run_status": run_status, "run_message": run_message,
            "wall_s": time.perf_counter() - start,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


# --------------------------------------------------------------------------- executors

def pool_outcomes(points: Sequence[Point], workers: int, inherited_fds: tuple[int, ...] = ()
                  ) -> Iterator[tuple[Point, Outcome]]:
    """``(point, outcome)`` of every point as they complete, on the shared process pool
    (:mod:`foldfin.parallel.pool`) or in this process (``workers == 1``).

    The pool is started (and its first tasks submitted) before this function returns, so
    that the workers are forked before any other thread (the progress bar) exists. A dead
    worker raises :class:`RuntimeError` saying that the results recorded so far are kept.
    """
    completed = imap_completed(run_point, [point.config().to_dict() for point in points],
                               workers, inherited_fds=inherited_fds)
    return _Outcomes(points, completed)


class _Outcomes:
    """``(point, outcome)`` pairs of an :func:`imap_completed` iterator; ``close()`` stops it."""

    def __init__(self, points: Sequence[Point], completed: Iterator[tuple[int, Outcome]]):
        self.points, self.completed = points, completed

    def __iter__(self) -> _Outcomes:
        return self

    def __next__(self) -> tuple[Point, Outcome]:
        try:
            index, outcome = next(self.completed)
        except WorkerDied as exc:
            raise RuntimeError(f"{exc}; the results recorded so far are kept: rerun the sweep "
                               "to resume") from None
        return self.points[index], outcome

    def close(self) -> None:
        close = getattr(self.completed, "close", None)
        if close is not None:
            close()
