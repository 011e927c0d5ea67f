"""One way to run many simulations: a process pool whose workers load the compiled model once.

Used by sweeps (:mod:`foldfin.sweep`), the paper's studies (:mod:`foldfin.studies`) and the
identification's evaluator (:mod:`foldfin.identification.evaluate`). What it guarantees:

1. **Start method.** ``fork`` where it is safe (Linux, and the parent has one thread: forking
   a threaded process can deadlock on a lock another thread held); otherwise ``forkserver``
   (POSIX) or ``spawn``. Forked workers need no ``if __name__ == "__main__":`` guard.
2. **Warm-up.** :func:`warm_up` runs a tiny simulation, which is what makes numba compile the
   model or load it from its on-disk cache (importing the module does not: numba loads a
   cached function at its first call). The parent warms up once before it starts the pool
   (forked workers inherit the compiled model; the others find a filled cache), and every
   worker warms up in its initializer, so no task pays for it.
3. **Workers never outlive the parent.** Each worker watches its parent and exits when the
   parent dies, however it dies (even by SIGKILL), ignores Ctrl-C (the parent handles it)
   and closes file descriptors the parent asks it to (a forked copy of a store's lock).
   Its warnings are printed by the parent's formatter (:data:`warnings.showwarning` when
   the pool was built: a command's one line ``warning: ...``), whatever the start method.
4. **Failure capture.** A worker that dies (killed, out of memory) surfaces as
   :class:`WorkerDied`, a ``RuntimeError`` naming what happened, never as a hang; an exception
   inside a task is the task's to catch (the tasks of foldfin never raise).
5. **Results do not depend on the pool.** A task's result depends on its argument alone, so
   the same items give bitwise the same results with any number of workers, in any order of
   completion.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from foldfin.config.params import Config
from foldfin.formats.text import shown
from foldfin.simulation import simulate

__all__ = ["MIN_BOUND", "WorkerDied", "WorkerPool", "check_workers", "default_workers",
           "imap_completed", "max_workers", "parallel_map", "result_of", "start_method",
           "warm_up"]

WARM_UP = {"drive.frequency": 10.0, "run.duration": 0.4, "run.sample_rate": 50.0}
"""The warm-up run: four stroke cycles at 10 Hz, 20 samples (a few milliseconds once
compiled)."""


class WorkerDied(RuntimeError):
    """A worker process of the pool died before it returned its task's result."""


def default_workers() -> int:
    """The number of cores this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


MIN_BOUND = 2
"""The fewest processes :func:`check_workers` allows whatever the cores: two processes on
one core only share it (each runs at half speed, the results are the same), and a machine
of one core can still run what asks for a pool of two."""


def max_workers() -> int:
    """The most processes :func:`check_workers` allows: the cores this process may use
    (:func:`default_workers`), at least :data:`MIN_BOUND`."""
    return max(MIN_BOUND, default_workers())


def check_workers(workers: Any, name: str = "workers") -> int:
    """``workers`` if it is a process count this machine can run: an integer (not a bool)
    from 1 to :func:`max_workers`, the cores this process may use but at least
    :data:`MIN_BOUND` (each worker runs CPU-bound simulations, so a process beyond the
    cores only waits, and costs a process's memory); a one-line ValueError naming ``name``
    and the value otherwise."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"{name}: expected an integer >= 1, got {shown(workers)}")
    bound, cores = max_workers(), default_workers()
    if workers > bound:
        raise ValueError(f"{name}: {shown(workers)} processes, more than the {bound} this "
                         f"process may run ({cores} core(s), at least {MIN_BOUND}); give "
                         f"{bound} or fewer")
    return workers


def warm_up() -> None:
    """Compile the model, or load it from numba's cache, by running a tiny simulation."""
    simulate(Config().with_overrides(WARM_UP))


def start_method() -> str:
    """``fork`` when it is safe here (Linux, one thread), else ``forkserver`` or ``spawn``."""
    if sys.platform == "linux" and threading.active_count() == 1:
        return "fork"
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def _formatter() -> Callable[..., None] | None:
    """This process's :data:`warnings.showwarning` if a worker can be handed it (a function
    its module holds by name, so that it pickles for ``spawn`` and ``forkserver``), else
    ``None``."""
    show = warnings.showwarning
    module = sys.modules.get(getattr(show, "__module__", None) or "")
    return show if getattr(module, getattr(show, "__qualname__", ""), None) is show else None


def _init_worker(parent_pid: int, inherited_fds: tuple[int, ...] = (), warm: bool = True,
                 show_warning: Callable[..., None] | None = None) -> None:
    """Pool initializer: close inherited descriptors, exit with the parent, ignore Ctrl-C,
    print warnings with the parent's ``show_warning``, warm up (rules 2 and 3 of the module
    docstring).

    A worker's parent is the submitting process (fork, spawn) or the forkserver, which exits
    with it; either way the worker is re-parented when the submitting process dies.
    """
    for fd in inherited_fds:
        try:
            os.close(fd)
        except OSError:
            pass
    parent = os.getppid()

    def orphaned() -> bool:
        if os.getppid() != parent:
            return True
        try:
            os.kill(parent_pid, 0)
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
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if show_warning is not None:
        warnings.showwarning = show_warning
    if warm:
        warm_up()


class WorkerPool:
    """A process pool of ``workers`` warmed-up workers (a context manager).

    ``inherited_fds``: descriptors a forked worker must close (a lock the parent holds).
    ``warm``: warm the model up (rule 2); off for tasks that simulate nothing (figures).
    """

    def __init__(self, workers: int, *, inherited_fds: tuple[int, ...] = (),
                 warm: bool = True) -> None:
        check_workers(workers)
        if warm:
            warm_up()
        self.method = start_method()
        self.workers = workers
        self._executor = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context(self.method),
            initializer=_init_worker,
            initargs=(os.getpid(), inherited_fds if self.method == "fork" else (), warm,
                      _formatter()))

    def submit(self, func: Callable[..., Any], *args: Any) -> Future:
        """Schedule ``func(*args)`` on a worker; ``func`` must be a module-level function."""
        return self._executor.submit(func, *args)

    def close(self, *, cancel: bool = True) -> None:
        """Cancel what has not started (``cancel``) and shut the workers down."""
        self._executor.shutdown(wait=True, cancel_futures=cancel)

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def result_of(future: Future) -> Any:
    """``future.result()``, a dead worker reported as :class:`WorkerDied`."""
    try:
        return future.result()
    except BrokenProcessPool as exc:
        raise WorkerDied(f"a worker process died ({exc})") from None


class _Completed:
    """Iterator of ``(index, result)`` in order of completion, at most ``window`` tasks in
    flight; the pool is started and the first tasks submitted when it is created."""

    def __init__(self, func: Callable[[Any], Any], items: Sequence[Any], pool: WorkerPool,
                 window: int, owned: bool = True) -> None:
        self.func, self.pool, self.window, self.owned = func, pool, window, owned
        self.todo = iter(enumerate(items))
        self.inflight: dict[Future, int] = {}
        self.ready: list[tuple[int, Any]] = []
        self.submit(window)

    def submit(self, n: int) -> None:
        for index, item in self.todo:
            self.inflight[self.pool.submit(self.func, item)] = index
            n -= 1
            if n <= 0:
                return

    def __iter__(self) -> _Completed:
        return self

    def __next__(self) -> tuple[int, Any]:
        while not self.ready:
            if not self.inflight:
                self.close()
                raise StopIteration
            done, _ = wait(self.inflight, return_when=FIRST_COMPLETED)
            for future in done:
                index = self.inflight.pop(future)
                self.ready.append((index, result_of(future)))
            self.submit(len(done))
        return self.ready.pop(0)

    def close(self) -> None:
        """Stop: shut an owned pool down; on a pool of the caller's, cancel what has not
        started and wait for what has (the pool stays open for the caller's next batch)."""
        if self.owned:
            self.pool.close(cancel=True)
            return
        for future in self.inflight:
            future.cancel()
        wait(self.inflight)
        self.inflight.clear()


def imap_completed(func: Callable[[Any], Any], items: Sequence[Any], workers: int, *,
                   inherited_fds: tuple[int, ...] = (), window: int | None = None,
                   warm: bool = True, pool: WorkerPool | None = None
                   ) -> Iterator[tuple[int, Any]]:
    """``(index, func(items[index]))`` for every item, as they complete.

    With ``workers <= 1`` (or one item) in this process, in order. Otherwise on a
    :class:`WorkerPool`, started (and its first ``window`` tasks, default ``2 * workers``,
    submitted) before this returns, so that the workers fork before the caller starts other
    threads (a progress bar). Call the iterator's ``close()`` to stop early.

    ``pool``: an open :class:`WorkerPool` of the caller's to run on instead (``workers`` is
    then its size), left open at the end: a study that hands its batches over one by one
    (an optimiser's generations) starts and warms its workers once, not once per batch.
    """
    items = list(items)
    if pool is not None:
        return _Completed(func, items, pool, window or 2 * pool.workers, owned=False)
    if workers <= 1 or len(items) <= 1:
        return ((i, func(item)) for i, item in enumerate(items))
    workers = min(workers, len(items))
    pool = WorkerPool(workers, inherited_fds=inherited_fds, warm=warm)
    try:
        return _Completed(func, items, pool, window or 2 * workers)
    except BaseException:
        pool.close()
        raise


def parallel_map(func: Callable[[Any], Any], items: Sequence[Any], workers: int = 1,
                 on_done: Callable[[int, int], None] | None = None, *,
                 warm: bool = True) -> list[Any]:
    """``[func(item) for item in items]`` on ``workers`` processes, in the order of ``items``.

    ``on_done(done, total)`` is called after each item; ``warm`` as for :class:`WorkerPool`.
    """
    items = list(items)
    results: list[Any] = [None] * len(items)
    completed = imap_completed(func, items, workers, warm=warm)
    try:
        for done, (index, value) in enumerate(completed, start=1):
            results[index] = value
            if on_done is not None:
                on_done(done, len(items))
    finally:
        close = getattr(completed, "close", None)
        if close is not None:
            close()
    return results
