"""Running a sweep's points on an existing Dask cluster (``dask.distributed``, optional).

Each point is one task, :func:`foldfin.sweep.task.run_point` of the point's configuration
dict, submitted with ``pure=True`` under a key derived from that configuration alone
(``foldfin-point-<sha256>``): the task is idempotent, so the scheduler may rerun it on
another worker when one is lost, and two clients asking for the same configuration share one
computation. Results come back to the submitting process as they complete
(``distributed.as_completed``) and are written there to the store, so a lost worker or a
restarted client loses nothing that was recorded. The workers need foldfin installed.

Install with ``pip install "dask[distributed]"``; without it, asking for a scheduler raises
ImportError with that advice. An address is checked before anything connects
(:func:`check_address`: a known scheme, a host, a port), and connecting gives up after
:data:`CONNECT_TIMEOUT_S` where nothing answers.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from foldfin.formats.text import shown
from foldfin.sweep.spec import Point, canonical_json
from foldfin.sweep.task import Outcome, run_point

__all__ = ["CONNECT_TIMEOUT_S", "WINDOW", "check_address", "config_outcomes", "connect",
           "dask_outcomes", "require_distributed", "task_key"]

CONNECT_TIMEOUT_S = 5.0
"""Seconds to wait for a scheduler to answer before an address is given up as unreachable
(a reachable one answers in well under a second)."""

WINDOW = 1000
"""Most tasks in flight at once (the rest are submitted as those complete)."""


def require_distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise ImportError('running a sweep on a Dask scheduler needs dask.distributed: '
                          'pip install "dask[distributed]"') from None
    return distributed


def task_key(config: dict[str, Any]) -> str:
    """The Dask key of the task of ``config``: a hash of its canonical JSON."""
    return "foldfin-point-" + hashlib.sha256(canonical_json(config).encode()).hexdigest()[:40]


def check_address(scheduler: Any, name: str = "--scheduler") -> None:
    """Refuse (one-line ValueError naming ``name``) a scheduler address that no scheduler
    can have: not a string, an unknown scheme, no host, a port outside 1-65535. A
    ``distributed.Client`` passes. Connects to nothing."""
    distributed = require_distributed()
    if isinstance(scheduler, distributed.Client):
        return
    if not isinstance(scheduler, str):
        raise ValueError(f"{name}: expected an address such as tcp://host:8786, got "
                         f"{shown(scheduler)}")
    from distributed.comm import get_address_host_port

    try:
        host, port = get_address_host_port(scheduler)
    except ValueError as exc:
        raise ValueError(f"{name}: {shown(scheduler)} is not a scheduler address ({exc}); "
                         "give one such as tcp://host:8786") from None
    if not host or not 1 <= port <= 65535:
        raise ValueError(f"{name}: {shown(scheduler)} is not a scheduler address (it needs a "
                         "host and a port from 1 to 65535); give one such as tcp://host:8786")


def connect(scheduler: str, timeout: float | None = None) -> Any:
    """A ``distributed.Client`` connected to the address ``scheduler`` (checked by
    :func:`check_address`); OSError naming it where no scheduler answers within ``timeout``
    seconds (default: :data:`CONNECT_TIMEOUT_S`, or dask's
    ``distributed.comm.timeouts.connect`` where that is shorter). The caller closes it."""
    check_address(scheduler)
    distributed = require_distributed()
    if timeout is None:
        import dask
        from dask.utils import parse_timedelta

        configured = parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"))
        timeout = min(CONNECT_TIMEOUT_S, configured or CONNECT_TIMEOUT_S)
    try:
        return distributed.Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        reason = " ".join(str(exc).split())
        raise OSError(f"--scheduler {scheduler}: cannot connect to the Dask scheduler: none "
                      f"answered within {timeout:g} s ({type(exc).__name__}: {reason})") from None


def _client(scheduler: Any, timeout: float | None) -> tuple[Any, Any, bool]:
    """``(distributed, client, own)``: ``scheduler`` if it is a client, else a client
    :func:`connect` ed here to the address, which ``own`` says is to be closed."""
    distributed = require_distributed()
    if isinstance(scheduler, distributed.Client):
        return distributed, scheduler, False
    return distributed, connect(scheduler, timeout), True


def dask_outcomes(points: Sequence[Point], scheduler: Any, *, timeout: float | None = None
                  ) -> Iterator[tuple[Point, Outcome]]:
    """Run ``points`` on ``scheduler`` (an address, or a ``distributed.Client``).

    Connects before returning (see :func:`config_outcomes`); yields ``(point, outcome)`` as
    the tasks complete.
    """
    points = list(points)
    completed = config_outcomes([p.config().to_dict() for p in points], scheduler,
                                timeout=timeout)
    return ((points[index], outcome) for index, outcome in completed)


def config_outcomes(configs: Sequence[dict[str, Any]], scheduler: Any, *,
                    timeout: float | None = None,
                    task: Callable[[dict[str, Any]], Outcome] = run_point
                    ) -> Iterator[tuple[int, Outcome]]:
    """Run ``task`` (:func:`~foldfin.sweep.task.run_point` by default) of each configuration
    on ``scheduler``; yields ``(index, outcome)`` as the tasks complete.

    Connects before returning (an unreachable address raises OSError). A task that errors in
    Dask itself (e.g. its workers kept dying: ``KilledWorker``) yields a failed outcome with
    the error as its message; any other error of the cluster (a lost scheduler) raises
    RuntimeError, and a study resumes from its store when rerun.
    """
    distributed, client, own = _client(scheduler, timeout)
    return _results(distributed, client, own, list(configs), task)


def _results(distributed: Any, client: Any, own: bool, configs: list[dict[str, Any]],
             task: Callable[[dict[str, Any]], Outcome]) -> Iterator[tuple[int, Outcome]]:
    todo = iter(enumerate(configs))
    futures: dict[Any, int] = {}

    def submit(n: int) -> list[Any]:
        new = []
        for index, config in todo:
            future = client.submit(task, config, key=task_key(config), pure=True)
            futures[future] = index
            new.append(future)
            if len(new) >= n:
                break
        return new

    try:
        first = submit(WINDOW)
        if not first:
            return
        completed = distributed.as_completed(first, loop=client.loop)
        for future in completed:
            index = futures.pop(future)
            try:
                outcome = future.result()
            except distributed.KilledWorker as exc:  # the point kept killing its workers
                outcome = {"status": "failed", "metrics": None, "wall_s": None,
                           "worker": None,
                           "message": f"dask: {type(exc).__name__}: "
                                      f"{' '.join(str(exc).split())}"}
            except Exception as exc:  # noqa: BLE001 - the cluster failed, not the point
                raise RuntimeError(
                    f"dask: {type(exc).__name__}: {' '.join(str(exc).split())}; the results "
                    "recorded so far are kept: rerun to resume") from None
            future.release()
            yield index, outcome
            for new in submit(1):
                completed.add(new)
    finally:
        for future in futures:
            future.cancel()
        if own:
            client.close()
