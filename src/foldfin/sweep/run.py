"""Running a sweep: :func:`run_sweep` and its :class:`SweepResult`.

:func:`run_sweep` validates the sweep, opens (or creates) its store, and runs every point the
store does not hold yet, on a local process pool (:mod:`foldfin.sweep.task`) or on a Dask
cluster (:mod:`foldfin.sweep.dask_run`); the submitting process records each result in the store
as it arrives, one transaction each, so a sweep killed at any moment resumes where it
stopped. The task, :func:`foldfin.sweep.task.run_point`, is a pure function of the point's
configuration: the same configuration gives bitwise the same metrics in any process.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foldfin.parallel.pool import check_workers, default_workers
from foldfin.progress import Progress
from foldfin.sweep.dask_run import dask_outcomes
from foldfin.sweep.spec import Point, Sweep
from foldfin.sweep.store import SweepStore, read_definition
from foldfin.sweep.table import export, tidy_table, to_xarray
from foldfin.sweep.task import Outcome, pool_outcomes

__all__ = ["SECONDS_PER_SIMULATED_SECOND", "SweepResult", "estimate_hours", "load_results",
           "run_sweep", "simulated_hours"]

SECONDS_PER_SIMULATED_SECOND = 0.01
"""Wall seconds one worker spends per simulated second of a run, for :func:`estimate_hours`.

A documented constant rather than a timed run: the paper preset runs at about 4-5 ms per
simulated second on one core of the reference machine (a 20 s run in 0.1 s, numba's cache
warm); this is twice that, to err towards warning. Timing a short run before every sweep
would cost a numba compilation on a cold cache (seconds to minutes, longer than the check
is worth), would vary with the load of the machine, and would make the refusal differ from
one invocation to the next; the estimate only needs its order of magnitude, to tell a
sweep of minutes from one of weeks."""


def estimate_hours(points: Sequence[Point], workers: int) -> float:
    """Hours that running ``points`` on ``workers`` local processes would take: their
    simulated seconds times :data:`SECONDS_PER_SIMULATED_SECOND`, shared by the workers."""
    return simulated_hours(sum(point.duration for point in points), workers)


def simulated_hours(simulated_s: float, workers: int) -> float:
    """Hours that runs of ``simulated_s`` simulated seconds in all would take on ``workers``
    local processes, at :data:`SECONDS_PER_SIMULATED_SECOND`: the one cost estimate of a
    sweep, an optimisation and a sensitivity study."""
    return simulated_s * SECONDS_PER_SIMULATED_SECOND / max(1, workers) / 3600.0


# --------------------------------------------------------------------------- the result

@dataclass
class SweepResult:
    """The outcome of :func:`run_sweep`: the sweep's table and what this invocation did.

    ``table`` is tidy: one row per recorded point (``point``, the swept keys, ``status``,
    ``message``, every metric, ``wall_s``, ``attempts``), in point order; it is read back
    from the store, so a resumed sweep's table equals an uninterrupted one's.
    """

    sweep: Sweep
    table: Any
    """pandas.DataFrame (see :func:`foldfin.sweep.table.tidy_table`)."""
    store_path: Path | None
    n_pending: int
    """Points this invocation set out to run."""
    n_computed: int
    """Points this invocation ran and recorded."""
    n_skipped: int
    """Points already in the store (not rerun)."""
    elapsed_s: float
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def n_failed(self) -> int:
        """Points of the table whose status is ``failed``."""
        return int((self.table["status"] == "failed").sum())

    @property
    def runs_per_s(self) -> float:
        """Computed points per second of this invocation's wall time."""
        return self.n_computed / self.elapsed_s if self.elapsed_s > 0 else float("nan")

    def to_xarray(self) -> Any:
        """The table as an ``xarray.Dataset`` (see :func:`foldfin.sweep.table.to_xarray`)."""

        return to_xarray(self.sweep, self.table)

    def export(self, directory: str | Path, formats: Sequence[str] = ("csv", "parquet",
                                                                      "netcdf"),
               stem: str = "results") -> list[Path]:
        """Write ``stem.csv`` / ``.parquet`` / ``.nc`` into ``directory``; returns the paths."""

        return export(self.sweep, self.table, directory, formats=formats, stem=stem)


# --------------------------------------------------------------------------- run_sweep

def run_sweep(sweep: Sweep | dict[str, Any] | str | Path, store: str | Path | None = None, *,
              workers: int | None = None, retry_failed: bool = False, progress: bool = True,
              scheduler: Any = None,
              on_result: Callable[[Point, Outcome], None] | None = None) -> SweepResult:
    """Run every point of ``sweep`` that ``store`` does not hold yet; return the table.

    Parameters
    ----------
    sweep:
        A :class:`~foldfin.sweep.spec.Sweep`, its document form, or a TOML file path.
    store:
        The SQLite file (created if absent; ``None``: in memory, nothing persists). A store
        written by a different sweep definition raises ValueError before anything runs.
    workers:
        Local processes (default: every core this process may use; 1 runs in this process).
        Ignored with ``scheduler``.
    retry_failed:
        Rerun the points recorded as failed (otherwise they are kept as they are).
    progress:
        Show a progress bar on stderr (only when it is a terminal).
    scheduler:
        A Dask scheduler address or a ``distributed.Client``: run the points there
        (:mod:`foldfin.sweep.dask_run`); results are still written here, by this process.
    on_result:
        Called as ``on_result(point, outcome)`` after each result is committed.
    """
    sweep = Sweep.coerce(sweep)
    if workers is not None and scheduler is None:
        check_workers(workers)
    start = time.perf_counter()
    store_path = Path(store) if store is not None else None
    # nothing can have failed in a store that does not exist yet, or holds no point (the
    # CLI creates it empty first): a mistyped path, most likely, which would otherwise start
    # the whole sweep afresh
    missing = "an in-memory store" if store_path is None else \
        f"the store {store_path}"
    if retry_failed and (store_path is None or not store_path.exists()):
        raise ValueError(f"retry_failed: {missing} does not exist, so it holds no failed "
                         "points to retry; check the path, or run without retrying")
    with SweepStore(store_path, sweep, exclusive=True) as db:
        if retry_failed and not db.statuses():
            raise ValueError(f"retry_failed: {missing} holds no recorded point (new or never "
                             "run), so it holds no failed points to retry; check the path, "
                             "or run without retrying")
        pending = db.pending(retry_failed)
        n_skipped = len(sweep) - len(pending)
        use = workers or default_workers()
        label = None if scheduler is None else _scheduler_label(scheduler)
        run_id = db.begin_run(workers=None if scheduler is not None else use,
                              scheduler=label, retry_failed=retry_failed,
                              n_pending=len(pending))
        if scheduler is not None:

            outcomes: Iterator[tuple[Point, Outcome]] = dask_outcomes(pending, scheduler)
        else:
            lock = () if db.lock_fd is None else (db.lock_fd,)
            outcomes = pool_outcomes(pending, use, inherited_fds=lock)
        n_computed = 0
        label = "sweep" + (f" ({n_skipped} done before)" if n_skipped else "")
        with Progress(label, len(pending), enabled=progress, transient=False, failed=True,
                      rate="runs/s") as bar:
            try:
                for point, outcome in outcomes:
                    db.record(point, outcome, run_id)
                    n_computed += 1
                    bar.update(advance=1, failed=outcome["status"] == "failed")
                    if on_result is not None:
                        on_result(point, outcome)
            finally:
                close = getattr(outcomes, "close", None)
                if close is not None:
                    close()
        db.end_run(run_id)

        table = tidy_table(sweep, *db.rows())
    return SweepResult(sweep=sweep, table=table, store_path=store_path,
                       n_pending=len(pending), n_computed=n_computed, n_skipped=n_skipped,
                       elapsed_s=time.perf_counter() - start,
                       stats={"run_id": run_id, "workers": use, "scheduler": label})


def _scheduler_label(scheduler: Any) -> str:
    if isinstance(scheduler, str):
        return scheduler
    return str(getattr(scheduler, "scheduler_info", dict)().get("address", scheduler))


def load_results(store: str | Path) -> SweepResult:
    """The :class:`SweepResult` of the store file ``store`` (nothing is run).

    Reading only: the file is opened read-only (no journal switch, no added column), so a
    store is left byte-identical, and anything that is not a foldfin store is refused with
    a one-line ValueError naming it."""

    definition, _ = read_definition(store)
    # the store holds a sweep already accepted (perhaps with a raised --max-points)
    sweep = Sweep.from_dict(definition, source=str(store), max_points=sys.maxsize)
    with SweepStore(store, sweep, readonly=True) as db:
        table = tidy_table(sweep, *db.rows())
    return SweepResult(sweep=sweep, table=table, store_path=Path(store), n_pending=0,
                       n_computed=0, n_skipped=len(table), elapsed_s=0.0)
