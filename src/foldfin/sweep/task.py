"""The work of a sweep: the task of one point, and the local process pool that runs them.

:func:`run_point` is a pure function of a point's configuration (the task, here and on Dask).
:func:`pool_outcomes` runs points on worker processes that each load the compiled simulator
once, ignore Ctrl-C (the sweep process handles it), and exit when the sweep process dies,
however it dies.
"""

from __future__ import annotations

import os
import signal
import socket
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from foldfin.sweep.spec import Point

__all__ = ["Outcome", "default_workers", "pool_outcomes", "run_point"]

Outcome = dict[str, Any]
"""What :func:`run_point` returns: ``status`` ("ok", "not-steady" or "failed"),
``message``, ``metrics`` (``Metrics.to_dict()``, or None when the run raised), ``wall_s``
and ``worker`` (``host:pid``)."""


# --------------------------------------------------------------------------- the task

def run_point(config: dict[str, Any]) -> Outcome:
    """Simulate and analyse the configuration ``config`` (``Config.to_dict()`` form).

    Never raises: an exception becomes ``status = "failed"`` with its message. Idempotent
    and deterministic: the status, message and metrics depend on ``config`` alone (bitwise,
    in any process); only ``wall_s`` and ``worker`` describe the execution.
    """
    start = time.perf_counter()
    try:
        from foldfin.metrics import analyse
        from foldfin.config.params import Config
        from foldfin.simulation import simulate

        metrics = analyse(simulate(Config.from_dict(config))).to_dict()
        status, message = metrics["status"], metrics["message"]
    except Exception as exc:  # noqa: BLE001 - a failed point must not stop the sweep
        metrics, status = None, "failed"
        message = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    return {"status": status, "message": message, "metrics": metrics,
            "wall_s": time.perf_counter() - start,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _warm_up() -> None:
    """Load the compiled (numba-cached) simulator once, with a tiny run."""
    from foldfin.config.params import Config
    from foldfin.simulation import simulate

    simulate(Config().with_overrides({"drive.frequency": 10.0, "run.duration": 0.4,
                                      "run.sample_rate": 50.0}))


def _init_worker(sweep_pid: int, inherited_fds: tuple[int, ...] = ()) -> None:
    """Pool initializer: exit when the sweep process dies (even by SIGKILL), load the
    simulator.

    A worker's parent is the sweep process (fork, spawn) or the forkserver, which exits with
    the sweep process; either way the worker is re-parented when the sweep dies.
    """
    for fd in inherited_fds:  # a forked copy of the store's lock: not this worker's to hold
        try:
            os.close(fd)
        except OSError:
            pass
    parent = os.getppid()

    def orphaned() -> bool:
        if os.getppid() != parent:
            return True
        try:
            os.kill(sweep_pid, 0)
        except ProcessLookupError:
            return True
        except PermissionError:  # pragma: no cover - alive, another user's pid
            pass
        return False

    def watch() -> None:
        while not orphaned():
            time.sleep(0.2)
        os._exit(1)

    threading.Thread(target=watch, name="foldfin-parent-watch", daemon=True).start()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the sweep process's to handle
    _warm_up()


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


# --------------------------------------------------------------------------- executors

def pool_outcomes(points: Sequence[Point], workers: int, inherited_fds: tuple[int, ...] = ()
                    ) -> Iterator[tuple[Point, Outcome]]:
    """Run ``points`` in this process (``workers == 1``) or on a process pool.

    The pool is started (and its first tasks submitted) before this function returns, so
    that the workers are forked before any other thread (the progress bar) exists.
    """
    if workers <= 1 or len(points) <= 1:
        return ((point, run_point(point.config().to_dict())) for point in points)
    import multiprocessing as mp

    workers = min(workers, len(points))
    # compile (or load from numba's cache) here, once: forked workers inherit the compiled
    # simulator, the others load the cache this fills rather than each compiling it
    _warm_up()
    # fork is fastest and needs no `if __name__ == "__main__"` guard, but is safe only in a
    # single-threaded parent; elsewhere forkserver (POSIX) or spawn.
    if sys.platform == "linux" and threading.active_count() == 1:
        method = "fork"
    else:
        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context(method),
                               initializer=_init_worker,
                               initargs=(os.getpid(),
                                         inherited_fds if method == "fork" else ()))
    outcomes = _PoolOutcomes(pool, points, window=2 * workers)
    try:
        outcomes.submit(outcomes.window)
    except BaseException:
        outcomes.close()
        raise
    return outcomes


class _PoolOutcomes:
    """Iterator of ``(point, outcome)`` as a process pool completes them; at most ``window``
    tasks are in flight. :meth:`close` cancels what is left and shuts the pool down."""

    def __init__(self, pool: ProcessPoolExecutor, points: Sequence[Point], window: int):
        self.pool, self.todo, self.window = pool, iter(points), window
        self.inflight: dict[Future[Outcome], Point] = {}
        self.ready: list[tuple[Point, Outcome]] = []

    def submit(self, n: int) -> None:
        for point in self.todo:
            self.inflight[self.pool.submit(run_point, point.config().to_dict())] = point
            n -= 1
            if n <= 0:
                return

    def __iter__(self) -> _PoolOutcomes:
        return self

    def __next__(self) -> tuple[Point, Outcome]:
        while not self.ready:
            if not self.inflight:
                self.close()
                raise StopIteration
            done, _ = wait(self.inflight, return_when=FIRST_COMPLETED)
            for future in done:
                point = self.inflight.pop(future)
                try:
                    outcome = future.result()
                except BrokenProcessPool as exc:
                    raise RuntimeError(
                        f"a worker process died ({exc}); the results recorded so far are "
                        "kept: rerun the sweep to resume") from None
                self.ready.append((point, outcome))
            self.submit(len(done))
        return self.ready.pop(0)

    def close(self) -> None:
        self.pool.shutdown(wait=not self.inflight, cancel_futures=True)
