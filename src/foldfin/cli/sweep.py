"""The ``foldfin sweep`` command; :func:`register` adds it to the ``foldfin`` app.

``foldfin sweep SWEEP.toml [--out DIR] [--workers N] [--retry-failed] [--scheduler ADDRESS]
[--max-points N] [--max-hours H] [--yes]`` runs the sweep of ``SWEEP.toml`` (format:
``docs/sweeps.md``) into ``DIR`` (default: the file's stem, in the current directory): the
store ``sweep.sqlite``, the canonical definition ``sweep.toml``, and ``results.csv``,
``results.parquet``, ``results.nc``. Rerunning resumes.

Exit status: 0 when every point ran (``ok`` or ``not-steady``), 1 when a point failed, 2 on
bad input (one ``error: ...`` line on stderr, before any run starts and before any file is
written): among it a sweep of more than ``--max-points`` points (refused before any point is
built), one estimated to run longer than ``--max-hours`` without ``--yes``, a store held
by another running sweep (answered at once, without waiting) or locked by another program
(answered after SQLite's busy timeout), more ``--workers`` than this machine's cores,
``--workers`` with ``--scheduler``, and a scheduler that does not answer within
:data:`foldfin.sweep.dask_run.CONNECT_TIMEOUT_S` (connected to before any file is written).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Annotated

import typer

from foldfin.cli import common
from foldfin.cli.workers import check_parallel
from foldfin.formats.paths import (
    claim_output_folder,
    output_folder,
    write_text_atomic,
)

MAX_POINTS = 100_000
"""Default of ``--max-points``: :data:`foldfin.sweep.spec.MAX_POINTS`, restated so that
loading the command line imports no numpy (a test holds the two equal)."""

__all__ = ["STORE_NAME", "register", "sweep_command"]

STORE_NAME = "sweep.sqlite"
"""File name of the store inside ``--out``."""

MAX_HOURS = 24.0
"""Default of ``--max-hours``: the longest estimated run accepted without ``--yes``."""


def sweep_command(
    sweep_file: Annotated[Path, typer.Argument(
        metavar="SWEEP.toml", help="The sweep definition (see docs/sweeps.md).")],
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: sweep.sqlite (the store), sweep.toml, results.csv, "
             "results.parquet, results.nc \\[default: ./<SWEEP file stem>].")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", metavar="N", min=1,
        help="Local worker processes \\[default: every available core].")] = None,
    retry_failed: Annotated[bool, typer.Option(
        "--retry-failed", help="Rerun the points recorded as failed.")] = False,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", metavar="ADDRESS",
        help="Run the points on this dask.distributed scheduler (e.g. tcp://host:8786).")
    ] = None,
    no_progress: Annotated[bool, typer.Option(
        "--no-progress", help="Do not draw the progress bar.")] = False,
    max_points: Annotated[int, typer.Option(
        "--max-points", metavar="N", min=1,
        help="Refuse a sweep of more points than this, before building any.")] = MAX_POINTS,
    max_hours: Annotated[float, typer.Option(
        "--max-hours", metavar="H", min=0.0,
        help="Refuse a sweep estimated to run longer than this many hours (see "
             "docs/errors.md) unless --yes.")] = MAX_HOURS,
    yes: Annotated[bool, typer.Option(
        "--yes", help="Run a sweep estimated to take longer than --max-hours anyway.")
    ] = False,
) -> None:
    """Run a sweep (a grid or a list of points), resuming from its store."""
    from foldfin.parallel.pool import default_workers
    from foldfin.sweep.run import SECONDS_PER_SIMULATED_SECOND, estimate_hours, run_sweep
    from foldfin.sweep.spec import Sweep
    from foldfin.sweep.store import SweepStore

    # ---- everything that can be refused is checked before any run, or any file written
    check_parallel(workers, scheduler)
    client = None
    try:
        sweep = Sweep.from_toml(sweep_file, max_points=max_points)
        out = out if out is not None else Path(sweep_file.stem)
        # refused: not a folder, files of another program, a link inside
        output_folder(out, own=(STORE_NAME,))
        store = out / STORE_NAME
        if store.exists():  # refuses a store of another definition, or one in use
            with SweepStore(store, sweep, exclusive=True) as db:
                pending = db.pending(retry_failed)
        else:
            pending = list(sweep.points)
        if scheduler is None and not yes:  # a cluster's size is not known here
            use = workers or default_workers()
            hours = estimate_hours(pending, use)
            if hours > max_hours:
                about = f"{hours:,.1f}" if hours >= 1 else f"{hours:.2g}"
                raise ValueError(
                    f"{sweep_file}: {len(pending):,} point(s) to run would take about "
                    f"{about} hours on {use} worker(s) (at "
                    f"{SECONDS_PER_SIMULATED_SECOND:g} s per simulated second), more than "
                    f"--max-hours {max_hours:g}; give --yes to run it anyway, or split it")
        if scheduler is not None:
            from foldfin.sweep.dask_run import connect

            client = connect(scheduler)
        claim_output_folder(out, "sweep", own=(STORE_NAME,))
        SweepStore(store, sweep).close()
    except (ValueError, ImportError, OSError) as exc:
        if client is not None:
            client.close()
        if isinstance(exc, OSError):
            raise common.fail(common.os_message(exc)) from None
        raise common.fail(str(exc)) from None

    try:
        write_text_atomic(out / "sweep.toml", sweep.to_toml())
        result = run_sweep(sweep, store, workers=workers, retry_failed=retry_failed,
                           progress=not no_progress,
                           scheduler=scheduler if client is None else client)
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None
    except ValueError as exc:  # another sweep took the store since the check above
        raise common.fail(str(exc)) from None
    except RuntimeError as exc:
        common.error(str(exc))
        raise typer.Exit(common.EXIT_FAILED) from None
    finally:
        if client is not None:
            client.close()
    formats = ["csv", "parquet"]
    if importlib.util.find_spec("xarray") is not None:
        formats.append("netcdf")
    else:
        sys.stderr.write("warning: xarray is not installed: no results.nc "
                         "(pip install xarray)\n")
    with common.writing_outputs():
        written = result.export(out, formats=formats)

    from rich.console import Console

    console = Console()
    statuses = result.table["status"].value_counts().to_dict()
    console.print(
        f"{sweep.name}: {len(sweep)} points; ran {result.n_computed} in "
        f"{result.elapsed_s:.1f} s ({result.runs_per_s:.1f} runs/s), {result.n_skipped} "
        f"already done; " + ", ".join(f"{n} {s}" for s, n in sorted(statuses.items())),
        highlight=False)
    for path in [store, out / "sweep.toml", *written]:
        console.print(f"wrote {path}", highlight=False)
    if result.n_failed:
        common.error(f"{result.n_failed} point(s) failed (see the message column); rerun with "
                   "--retry-failed to retry them")
        raise typer.Exit(common.EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add ``foldfin sweep`` to ``app`` (once; a second call does nothing)."""
    if any(c.name == "sweep" for c in app.registered_commands):
        return
    app.command("sweep")(sweep_command)
