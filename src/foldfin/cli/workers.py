"""``--workers`` and ``--scheduler``, checked alike by every command that takes them.

:func:`check_parallel` is called first in each such command, before anything runs or is
written: a worker count this machine cannot run (:func:`foldfin.parallel.check_workers`),
an address no Dask scheduler can have (:func:`foldfin.sweep.dask_run.check_address`), and
the two options together (a scheduler's own workers run the simulations, so ``--workers``
would mean nothing) exit 2 with one ``error: ...`` line.
"""

from __future__ import annotations

from foldfin.cli import common

__all__ = ["check_parallel"]


def check_parallel(workers: int | None, scheduler: str | None = None, *,
                   zero_is_all: bool = False) -> None:
    """Exit 2 with one line unless ``--workers`` (``None``: not given; 0 allowed with
    ``zero_is_all``, meaning every core) and ``--scheduler`` can be honoured together."""
    try:
        if workers is not None and not (zero_is_all and workers == 0):
            from foldfin.parallel.pool import check_workers

            check_workers(workers, "--workers")
        if scheduler is not None:
            if workers is not None:
                raise ValueError(f"--scheduler and --workers {workers} given together: the "
                                 "scheduler's own workers run the simulations; leave "
                                 "--workers out, or run locally without --scheduler")
            from foldfin.sweep.dask_run import check_address

            check_address(scheduler)
    except (ValueError, ImportError) as exc:
        raise common.fail(str(exc)) from None
