"""``foldfin compile``: compile the numba kernels into the on-disk cache ahead of the first run.

A fresh install pays numba's compilation on each engine's first run (minutes of one core in
all: :mod:`foldfin.parallel.warm`); this command pays it once, each group of kernels in its own
process, and prints each group's time as it ends. A group already cached loads in seconds.
"""

from __future__ import annotations

import json
import sys
from typing import Annotated

import typer

from foldfin.cli import common


def compile_command(
    groups: Annotated[list[str] | None, typer.Argument(
        help="Kernel groups to compile (default: all): robot, flexible-3d, flexible, body, "
             "planar.", show_default=False)] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="Groups compiled at once, each in its own process "
        "(default: the cores this process may use).", show_default=False)] = None,
    json_output: Annotated[bool, typer.Option(
        "--json", help="Print one JSON object {group: seconds} instead of the lines.")] = False,
) -> None:
    """Compile foldfin's numba kernels into the on-disk cache (once per install)."""
    from foldfin.parallel.pool import check_workers
    from foldfin.parallel.warm import KERNEL_GROUPS, check_groups, compile_groups

    try:
        names = check_groups(groups or list(KERNEL_GROUPS))
        if workers is not None:
            check_workers(workers, "--workers")
    except ValueError as exc:
        raise common.fail(str(exc)) from None

    def report(outcome) -> None:
        state = "ready" if outcome.ok else "FAILED"
        sys.stdout.write(f"{outcome.name:12s} {outcome.seconds:7.1f} s  {state}  "
                         f"({KERNEL_GROUPS[outcome.name]})\n")
        sys.stdout.flush()

    if not json_output:
        sys.stdout.write(f"compiling {len(names)} kernel group(s) into numba's cache...\n")
        sys.stdout.flush()
    outcomes = compile_groups(names, workers=workers, on_done=None if json_output else report)
    if json_output:
        sys.stdout.write(json.dumps({o.name: round(o.seconds, 2) for o in outcomes}) + "\n")
    failed = [o for o in outcomes if not o.ok]
    if failed:
        last = failed[0].error.strip().splitlines()
        common.error(f"kernel group {failed[0].name!r} failed to compile: "
                     f"{last[-1] if last else 'no message'}")
        raise typer.Exit(common.EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add ``compile`` to ``app``."""
    app.command("compile")(compile_command)
