"""The ``foldfin optimize`` command; :func:`register` adds it to the ``foldfin`` app.

``foldfin optimize DESIGN.toml --out DIR [--workers N] [--scheduler ADDRESS] [--budget N]
[--no-progress]``
optimises the design problem of ``DESIGN.toml`` (format: ``docs/design.md``) into ``DIR``:
the store ``design.sqlite`` (every run, keyed by its configuration), ``designs.csv`` (every
design evaluated), ``pareto.csv`` (the feasible non-dominated designs), ``convergence.csv``
(hypervolume against evaluations), ``pareto/design_<k>.toml`` (each Pareto design's
configuration, which ``foldfin simulate --config`` reloads) and ``report.md`` /
``report.html`` with ``figures/`` (the front beside the base and the paper's fin types).
Rerunning resumes: what the store holds is replayed, nothing is computed twice, and the
front is the same, bitwise.

Exit status: 0 when the optimisation ran (infeasible designs are results, not failures), 1
when no design is feasible, 2 on bad input (one ``error: ...`` line, before anything runs
or is written): among it a store written by a different design problem.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from foldfin.cli import common
from foldfin.formats.paths import claim_output_folder, output_folder

__all__ = ["STORE_NAME", "optimize_command", "register"]

STORE_NAME = "design.sqlite"
"""File name of the store inside ``--out``."""


def optimize_command(
    design_file: Annotated[Path, typer.Argument(
        metavar="DESIGN.toml", help="The design problem (see docs/design.md).")],
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: design.sqlite (the store), designs.csv, pareto.csv, "
             "convergence.csv, pareto/design_<k>.toml.")],
    workers: Annotated[int | None, typer.Option(
        "--workers", metavar="N", min=1,
        help="Local worker processes \\[default: every available core].")] = None,
    budget: Annotated[int | None, typer.Option(
        "--budget", metavar="N", min=2,
        help="Designs to evaluate \\[default: the file's algorithm.budget].")] = None,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", metavar="ADDRESS",
        help="Run the simulations on this dask.distributed scheduler (e.g. tcp://host:8786).")
    ] = None,
    no_progress: Annotated[bool, typer.Option(
        "--no-progress", help="Do not draw the progress bar.")] = False,
    no_report: Annotated[bool, typer.Option(
        "--no-report", help="Skip report.md/report.html (and the reference runs of the base "
                            "and of the fin types T1-T4).")] = False,
) -> None:
    """Optimise a fin design: Pareto front of the objectives under the constraints."""
    from foldfin.design.optimize import optimize
    from foldfin.design.problem import load_design
    from foldfin.parallel.pool import default_workers
    from foldfin.progress import Progress
    from foldfin.sweep.evaluations import EvaluationStore

    try:
        problem = load_design(design_file)
        if budget is not None and budget < problem.population:
            raise ValueError(f"--budget: {budget} designs are fewer than one generation "
                             f"(algorithm.population = {problem.population})")
        output_folder(out, own=(STORE_NAME,))
        store = out / STORE_NAME
        if store.exists():  # refuses a store of another problem, or one in use
            EvaluationStore(store, problem.definition, problem.definition_hash,
                            exclusive=True).close()
        import pymoo  # noqa: F401 - the optional extra, checked before anything is written
        if scheduler is not None:
            from foldfin.sweep.dask_run import require_distributed

            require_distributed()
    except ImportError as exc:
        message = str(exc) if scheduler is not None and "dask" in str(exc) else \
            "foldfin optimize needs pymoo: pip install -e '.[design]'"
        raise common.fail(message) from None
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None
    try:
        claim_output_folder(out, "optimize", own=(STORE_NAME,))
    except ValueError as exc:  # changed since the check above
        raise common.fail(str(exc)) from None
    use = workers or default_workers()
    total = budget or problem.budget
    try:
        with Progress("designs", total, enabled=not no_progress) as bar:
            result = optimize(problem, store, workers=use, scheduler=scheduler,
                              budget=budget, progress=bar)
    except OSError as exc:  # an unreachable scheduler: nothing ran
        raise common.fail(common.os_message(exc)) from None
    except ValueError as exc:  # another process took the store since the check above
        raise common.fail(str(exc)) from None
    except RuntimeError as exc:
        common.error(str(exc))
        raise typer.Exit(common.EXIT_FAILED) from None
    with common.writing_outputs():
        written = result.export(out)
    if not no_report:
        from foldfin.design.report import reference_designs, write_report

        try:
            refs = reference_designs(problem, store, workers=use, scheduler=scheduler)
        except RuntimeError as exc:
            common.error(str(exc))
            raise typer.Exit(common.EXIT_FAILED) from None
        with common.writing_outputs():
            written += write_report(result, out, refs)

    from rich.console import Console

    console = Console()
    feasible = sum(r["feasible"] for r in result.rows)
    console.print(f"{problem.title}: {len(result.rows)} designs ({feasible} feasible), "
                  f"{len(result.front)} on the front; {result.n_runs} runs, "
                  f"{result.n_computed} computed, {result.n_runs - result.n_computed} from "
                  "the store or repeated", highlight=False)
    for path in [store, *written]:
        console.print(f"wrote {path}", highlight=False)
    if not result.front:
        common.error("no design is feasible: widen the variables' bounds or relax the "
                     "constraints (see the status and message columns of designs.csv)")
        raise typer.Exit(common.EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add ``foldfin optimize`` to ``app`` (once; a second call does nothing)."""
    if any(c.name == "optimize" for c in app.registered_commands):
        return
    app.command("optimize")(optimize_command)
