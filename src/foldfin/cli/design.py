"""The ``foldfin optimize`` and ``foldfin sensitivity`` commands; :func:`register` adds them
to the ``foldfin`` app.

``foldfin optimize DESIGN.toml --out DIR [--workers N] [--scheduler ADDRESS] [--budget N]
[--no-progress] [--max-hours H] [--yes]``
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
or is written): among it a store written by a different design problem, a ``--scheduler``
where no scheduler answers within seconds, and a study estimated to run longer than
``--max-hours`` (as ``foldfin sweep`` estimates) without ``--yes``. ``foldfin sensitivity``
takes the same ``--max-hours``, ``--yes`` and ``--scheduler`` check.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from foldfin.cli import common
from foldfin.cli.sweep import MAX_HOURS
from foldfin.cli.workers import check_parallel
from foldfin.formats.paths import claim_output_folder, output_folder

__all__ = ["SENSITIVITY_STORE", "STORE_NAME", "optimize_command", "register",
           "sensitivity_command"]

STORE_NAME = "design.sqlite"
"""File name of the store inside ``--out``."""

Workers = Annotated[int | None, typer.Option(
    "--workers", metavar="N", min=1,
    help="Local worker processes \\[default: every available core].")]
Scheduler = Annotated[str | None, typer.Option(
    "--scheduler", metavar="ADDRESS",
    help="Run the simulations on this dask.distributed scheduler (e.g. tcp://host:8786).")]
NoProgress = Annotated[bool, typer.Option("--no-progress", help="Do not draw the progress bar.")]
MaxHours = Annotated[float, typer.Option(
    "--max-hours", metavar="H", min=0.0,
    help="Refuse a study estimated to run longer than this many hours (see docs/errors.md) "
         "unless --yes.")]
Yes = Annotated[bool, typer.Option(
    "--yes", help="Run a study estimated to take longer than --max-hours anyway.")]

def check_budget(problem: Any, budget: int | None, what: str) -> None:
    """Refuse (exit 2, one line) a ``--budget`` of fewer ``what`` (candidates) than one
    generation of ``problem``'s algorithm, or of more runs than a study may hold (the
    problem's ``check_runs``); None: the file's own budget, checked when it was read."""
    if budget is None:
        return
    if budget < problem.population:
        raise common.fail(f"--budget: {budget} {what} are fewer than one generation "
                          f"(algorithm.population = {problem.population})")
    try:
        problem.check_runs(budget, "--budget", "")
    except ValueError as exc:
        raise common.fail(str(exc)) from None


def stored_runs(store: Path, problem: Any, kind: str) -> int:
    """The runs an existing store of ``problem`` at ``store`` holds (0 where there is
    none), opened as :func:`prepared_study` opens it (its bytes stay as they are, and closing
    it leaves no journal beside it); exit 2 with one line for a store of another problem
    or one in use."""
    from foldfin.sweep.evaluations import EvaluationStore

    if not store.is_file():
        return 0
    try:
        with EvaluationStore(store, problem.definition, problem.definition_hash, kind=kind,
                             exclusive=True) as db:
            return db.n_stored()
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None


def check_cost(what: str, runs: int, run_s: float, stored: int, workers: int,
                max_hours: float, yes: bool, scheduler: str | None) -> None:
    """Refuse (exit 2, one line) a study of ``runs`` runs of at most ``run_s`` simulated
    seconds each, ``stored`` of which its store already holds (a resumed study replays
    them, so only the others count), estimated as a sweep is
    (:func:`foldfin.sweep.run.simulated_hours`) on ``workers`` local processes (at most
    the cores there are), above ``max_hours`` unless ``yes``; a cluster's size is not
    known here, so ``scheduler`` skips the estimate."""
    from foldfin.parallel.pool import default_workers
    from foldfin.sweep.run import SECONDS_PER_SIMULATED_SECOND, simulated_hours

    if scheduler is not None or yes:
        return
    use = min(workers, default_workers())
    to_run = max(0, runs - stored)
    hours = simulated_hours(to_run * run_s, use)
    if hours > max_hours:
        about = f"{hours:,.1f}" if hours >= 1 else f"{hours:.2g}"
        held = f" ({stored:,} of {runs:,} already stored)" if stored else ""
        raise common.fail(
            f"{what}: {to_run:,} run(s) to run{held} would take about {about} hours on {use} "
            f"worker(s) (at {SECONDS_PER_SIMULATED_SECOND:g} s per simulated second), more "
            f"than --max-hours {max_hours:g}; give --yes to run it anyway, or make it smaller")


@contextmanager
def prepared_study(out: Path, store_name: str, problem: Any, kind: str, extra: str,
              scheduler: str | None) -> Iterator[tuple[Path, Any]]:
    """Everything a study refuses before it writes: the output folder, a store of another
    problem (or one in use), the optional extra ``extra`` (a module name), and for
    ``--scheduler`` dask.distributed and a scheduler that answers
    (:func:`foldfin.sweep.dask_run.connect`, within seconds); then claims the folder.
    Yields the store's path and the connected client (``None`` without ``--scheduler``),
    closed after the block; exit 2 with one line, nothing written, otherwise."""
    from foldfin.sweep.evaluations import EvaluationStore

    client = None
    try:
        output_folder(out, own=(store_name,))
        store = out / store_name
        if store.exists():  # refuses a store of another problem, or one in use
            EvaluationStore(store, problem.definition, problem.definition_hash, kind=kind,
                            exclusive=True).close()
        try:
            importlib.import_module(extra)
        except ImportError:
            raise ImportError(f"foldfin {'optimize' if kind == 'design' else kind} needs "
                              f"{extra}: pip install -e '.[design]'") from None
        if scheduler is not None:
            from foldfin.sweep.dask_run import connect

            client = connect(scheduler)
        claim_output_folder(out, "optimize" if kind == "design" else kind, own=(store_name,))
    except (ImportError, ValueError, OSError) as exc:
        if client is not None:
            client.close()
        if isinstance(exc, OSError):
            raise common.fail(common.os_message(exc)) from None
        raise common.fail(str(exc)) from None
    try:
        yield store, client
    finally:
        if client is not None:
            client.close()


@contextmanager
def running_study() -> Iterator[None]:
    """The run of a study: an unreachable scheduler or a store taken since the check exits 2
    (nothing ran); a lost worker or cluster exits 1, what was recorded being kept."""
    try:
        yield
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    except RuntimeError as exc:
        common.error(str(exc))
        raise typer.Exit(common.EXIT_FAILED) from None


def optimize_command(
    design_file: Annotated[Path, typer.Argument(
        metavar="DESIGN.toml", help="The design problem (see docs/design.md).")],
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: design.sqlite (the store), designs.csv, pareto.csv, "
             "convergence.csv, pareto/design_<k>.toml.")],
    workers: Workers = None,
    budget: Annotated[int | None, typer.Option(
        "--budget", metavar="N", min=2,
        help="Designs to evaluate \\[default: the file's algorithm.budget].")] = None,
    scheduler: Scheduler = None,
    no_progress: NoProgress = False,
    no_report: Annotated[bool, typer.Option(
        "--no-report", help="Skip report.md/report.html (and the reference runs of the base "
                            "and of the fin types T1-T4).")] = False,
    max_hours: MaxHours = MAX_HOURS,
    yes: Yes = False,
) -> None:
    """Optimise a fin design: Pareto front of the objectives under the constraints."""
    from foldfin.design.optimize import optimize
    from foldfin.design.problem import load_design
    from foldfin.parallel.pool import default_workers
    from foldfin.progress import Progress

    check_parallel(workers, scheduler)
    with common.reading_input():
        problem = load_design(design_file)
    check_budget(problem, budget, "designs")
    use = workers or default_workers()
    from foldfin.design.report import reference_runs

    runs = problem.runs(budget) + (0 if no_report else reference_runs(problem))
    check_cost(str(design_file), runs, problem.longest_run_s,
                stored_runs(out / STORE_NAME, problem, "design"), use, max_hours, yes, scheduler)
    with prepared_study(out, STORE_NAME, problem, "design", "pymoo", scheduler) as (store, client):
        with running_study(), Progress("designs", budget or problem.budget,
                                  enabled=not no_progress) as bar:
            result = optimize(problem, store, workers=use, scheduler=client, budget=budget,
                              progress=bar)
        with common.writing_outputs():
            written = result.export(out)
        if not no_report:
            from foldfin.design.report import reference_designs, write_report

            with running_study():
                refs = reference_designs(problem, store, workers=use, scheduler=client)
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


SENSITIVITY_STORE = "sensitivity.sqlite"
"""File name of the sensitivity store inside ``--out``."""


def sensitivity_command(
    sens_file: Annotated[Path, typer.Argument(
        metavar="SENS.toml", help="Parameters, metrics and method (see docs/design.md).")],
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: sensitivity.sqlite (the store), indices.csv, samples.csv, "
             "figures/indices.png, report.md, report.html.")],
    workers: Workers = None,
    scheduler: Scheduler = None,
    no_progress: NoProgress = False,
    max_hours: MaxHours = MAX_HOURS,
    yes: Yes = False,
) -> None:
    """Global sensitivity of metrics to parameters: Sobol' indices or Morris screening."""
    from foldfin.design.sensitivity import load_sensitivity, run_sensitivity
    from foldfin.parallel.pool import default_workers
    from foldfin.progress import Progress

    check_parallel(workers, scheduler)
    with common.reading_input():
        problem = load_sensitivity(sens_file)
    use = workers or default_workers()
    runs = problem.n_samples * problem.runs_each
    check_cost(str(sens_file), runs, problem.longest_run_s,
                stored_runs(out / SENSITIVITY_STORE, problem, "sensitivity"), use, max_hours, yes,
                scheduler)
    with prepared_study(out, SENSITIVITY_STORE, problem, "sensitivity", "SALib",
                   scheduler) as (store, client):
        with running_study(), Progress("runs", None, enabled=not no_progress) as bar:
            result = run_sensitivity(problem, store, workers=use, scheduler=client,
                                     progress=bar)
        with common.writing_outputs():
            written = result.export(out)

    from rich.console import Console

    console = Console()
    console.print(f"{problem.title}: {len(result.sample)} samples, {result.n_runs} runs, "
                  f"{result.n_computed} computed", highlight=False)
    for path in [store, *written]:
        console.print(f"wrote {path}", highlight=False)
    unmeasured = {m: n for m, n in result.failed.items() if n}
    if unmeasured:
        common.error("no indices for " + ", ".join(f"{m} ({n} sample(s) failed or not "
                                                   "steady)" for m, n in unmeasured.items()))
        raise typer.Exit(common.EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add ``foldfin optimize`` and ``foldfin sensitivity`` to ``app`` (once)."""
    if any(c.name == "optimize" for c in app.registered_commands):
        return
    app.command("optimize")(optimize_command)
    app.command("sensitivity")(sensitivity_command)
