"""The ``foldfin run-course`` command; :func:`register` adds it to the ``foldfin`` app.

``foldfin run-course COURSE.toml --out DIR [--plot] [--json] [--seed N]`` runs the course of
``COURSE.toml`` (format: ``docs/control.md``) closed loop and writes into ``DIR``: ``run/``
(the record, :meth:`foldfin.Result.save`: every channel with the actuation the controller
set), ``control.csv`` (what the loop did at each control instant), ``metrics.json`` and, with
``--plot``, ``path.png`` (the path, the waypoints and the tank's walls) and ``heading.png``.
It prints the metrics (``--json``: as one JSON document on stdout). ``--seed N`` (an integer
>= 0, default 0) seeds the sensors' noise of a ``[navigation]``: one seed gives one run,
bitwise.

Exit status: 0 when the course ran (whether the robot finished it is the ``outcome``
metric), 1 when the integration failed (the record is written), 2 on bad input (one
``error: ...`` line, before anything runs or is written).

``foldfin track-path`` is a deprecated alias: one ``warning: ...`` line on stderr, then the
same run, outputs and exit status.

``foldfin tune TUNE.toml --out DIR [--workers N] [--scheduler ADDRESS] [--budget N]
[--no-progress] [--max-hours H] [--yes]`` searches the gains of ``TUNE.toml`` (format:
``docs/control.md``, :mod:`foldfin.control.tuning`) into ``DIR``: the store ``tune.sqlite``
(every run, keyed by its case), ``candidates.csv`` (every candidate), ``front.csv`` (the
feasible non-dominated ones), ``convergence.csv``, ``start.csv`` (the starting gains'
scores), ``margins.csv`` (the heading loop's gain and phase margins under each condition,
start and tuned: :func:`foldfin.control.tuning.loop_margins`), ``tuned.toml`` (the front's
compromise, :func:`foldfin.control.tuning.compromise`: a gains file a course reads with
``[controller] gains_file``) and ``front/gains_<k>.toml``; a course of another controller
gets ``tuned_<controller>.toml``, and a tuning with ``[[variable]]`` (co-design: the fin with
the gains) ``tuned_config.toml`` and ``front/config_<k>.toml``, configuration files a course
reads (``config = ...``); a tuning of the depth loop's gains (``depth.<gain>``)
``tuned_depth.toml`` and ``front/depth_gains_<k>.toml``, gains files a course reads with
``[depth] gains_file``. Rerunning resumes from the store, bitwise. Exit status as
``foldfin optimize``'s: 0 when it ran, 1 when no candidate is feasible, 2 on bad input
(before anything runs or is written).
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from foldfin.cli import common, design
from foldfin.cli.sweep import MAX_HOURS
from foldfin.cli.workers import check_parallel

if TYPE_CHECKING:
    from foldfin.control import CourseMetrics

__all__ = ["DEPRECATED_ALIAS", "TUNE_STORE", "metric_lines", "parse_seed", "register",
           "run_course_command", "track_path_command", "tune_command"]

TUNE_STORE = "tune.sqlite"
"""File name of the tuning's store inside ``--out``."""

DEPRECATED_ALIAS = "track-path"
"""The old name of ``run-course``, still accepted."""


def metric_lines(metrics: CourseMetrics) -> list[str]:
    """The metrics as printed, one line each (units from :meth:`CourseMetrics.units`)."""
    units = metrics.units()
    lines = []
    for key, value in metrics.to_dict().items():
        if key == "steps":
            for k, step in enumerate(value, 1):
                lines.append(
                    f"step {k} at {step['start_s']:g} s ({step['nominal_deg']:+.0f} deg): "
                    f"rise {step['rise_time_s']:.2f} s, settling {step['settling_time_s']:.2f} "
                    f"s, overshoot {step['overshoot_pct']:.1f} %")
        elif key == "gains":
            lines.append("gains: " + ", ".join(f"{k} = {v:g}" for k, v in value.items()))
        elif isinstance(value, float):
            text = "nan" if math.isnan(value) else f"{value:.4g}"
            lines.append(f"{key}: {text} {units.get(key, '')}".rstrip())
        else:
            lines.append(f"{key}: {value}")
    return lines


def parse_seed(text: str) -> int:
    """The seed that ``--seed`` was given as ``text``: an integer >= 0 in decimal digits;
    anything else raises ValueError ``--seed: must be an integer >= 0, got 'text'``."""
    value = text.strip()
    if not value.isdigit() or not value.isascii():
        raise ValueError(f"--seed: must be an integer >= 0, got {text!r}")
    return int(value)


def run_course_command(
    course_file: Annotated[Path, typer.Argument(
        metavar="COURSE.toml", help="The course (see docs/control.md).")],
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: run/ (the record), control.csv, metrics.json.")],
    plot: Annotated[bool, typer.Option(
        "--plot", help="Also draw path.png and heading.png (and depth.png).")] = False,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print the metrics as JSON on stdout.")] = False,
    seed: Annotated[str, typer.Option(
        "--seed", metavar="N", help="Seed of the sensors' noise (an integer >= 0).")] = "0",
) -> None:
    """Run a course closed loop: heading steps or waypoints, with a controller."""
    from foldfin.control import load_course, run_course
    from foldfin.formats.jsonable import jsonable
    from foldfin.formats.paths import write_text_atomic

    with common.reading_input():
        sensor_seed = parse_seed(seed)
        course = load_course(course_file)
    common.check_out(out)
    run = run_course(course, sensor_seed)
    common.claim_out(out, "run-course")
    written = []
    with common.writing_outputs():
        written.append(run.result.save(out / "run"))
        import pandas as pd

        csv = out / "control.csv"
        write_text_atomic(csv, pd.DataFrame(run.log).to_csv(index=False))
        written.append(csv)
        metrics_file = out / "metrics.json"
        write_text_atomic(metrics_file, json.dumps(jsonable(run.metrics.to_dict()), indent=2,
                                                   allow_nan=False) + "\n")
        written.append(metrics_file)
        if plot:
            from foldfin.control.figures import plot_depth, plot_heading, plot_path

            written.append(plot_path(run, out / "path.png"))
            written.append(plot_heading(run, out / "heading.png"))
            if course.depth is not None:
                written.append(plot_depth(run, out / "depth.png"))
    if as_json:
        typer.echo(json.dumps(jsonable(run.metrics.to_dict()), allow_nan=False))
    else:
        typer.echo(f"{course.title}: {run.outcome}")
        for line in metric_lines(run.metrics):
            typer.echo(f"  {line}")
        for path in written:
            typer.echo(f"wrote {path}")
    if run.outcome == "failed":
        common.error(f"the run failed: {run.result.message}")
        raise typer.Exit(common.EXIT_FAILED)


@functools.wraps(run_course_command, assigned=("__module__", "__annotations__"))
def track_path_command(*args: Any, **kwargs: Any) -> None:
    """Deprecated: the old name of run-course (the same options, outputs and exit status)."""
    sys.stderr.write(f"warning: foldfin {DEPRECATED_ALIAS} is deprecated; use foldfin "
                     f"run-course\n")
    sys.stderr.flush()
    run_course_command(*args, **kwargs)


def tune_command(
    tune_file: Annotated[Path, typer.Argument(
        metavar="TUNE.toml", help="The tuning problem (see docs/control.md).")],
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: tune.sqlite (the store), candidates.csv, front.csv, "
             "convergence.csv, start.csv, tuned.toml, front/gains_<k>.toml (with "
             "[[variable]]: tuned_config.toml; with depth gains: tuned_depth.toml).")],
    workers: design.Workers = None,
    budget: Annotated[int | None, typer.Option(
        "--budget", metavar="N", min=2,
        help="Candidates to evaluate \\[default: the file's algorithm.budget].")] = None,
    scheduler: design.Scheduler = None,
    no_progress: design.NoProgress = False,
    max_hours: design.MaxHours = MAX_HOURS,
    yes: design.Yes = False,
) -> None:
    """Tune a controller's gains (and, with [[variable]], the fin with them) on courses and
    conditions: the Pareto front of the objectives, and the gains file of the best."""
    from foldfin.control.tuning import (
        compromise,
        evaluate_gains,
        load_tune,
        loop_margins,
        write_tuned,
    )
    from foldfin.design.optimize import optimize
    from foldfin.formats.paths import write_text_atomic
    from foldfin.parallel.pool import default_workers
    from foldfin.progress import Progress

    check_parallel(workers, scheduler)
    with common.reading_input():
        problem = load_tune(tune_file)
    design.check_budget(problem, budget, "candidates")
    use = workers or default_workers()
    runs = problem.runs(budget) + len(problem.cases)
    design.check_cost(str(tune_file), runs, problem.longest_run_s,
                      design.stored_runs(out / TUNE_STORE, problem, "tune"), use, max_hours,
                      yes, scheduler)
    with design.prepared_study(out, TUNE_STORE, problem, "tune", "pymoo",
                               scheduler) as (store, client):
        with design.running_study(), Progress("candidates", budget or problem.budget,
                                              enabled=not no_progress) as bar:
            result = optimize(problem, store, workers=use, scheduler=client, budget=budget,
                              progress=bar)
        with design.running_study():
            start = evaluate_gains(problem, problem.start_gains, store, workers=use,
                                   scheduler=client)
        best = compromise(problem, result.rows, result.front)
        with common.writing_outputs():
            written = result.export_tables(out, ("candidates", "front"))
            import pandas as pd

            written.append(write_text_atomic(out / "start.csv", pd.DataFrame([start]).to_csv(
                index=False, float_format="%.17g", lineterminator="\n")))
            written += write_tuned(problem, result.rows, result.front, out)
        gain_sets = {"start": problem.start_gains}
        if best is not None:
            gain_sets["tuned"] = {v.key: result.rows[best][v.key] for v in problem.variables}
        with design.running_study():
            margin_rows = loop_margins(problem, gain_sets)
        if margin_rows:
            with common.writing_outputs():
                written.append(write_text_atomic(out / "margins.csv", pd.DataFrame(
                    margin_rows).to_csv(index=False, float_format="%.6g",
                                        lineterminator="\n")))
    feasible = sum(r["feasible"] for r in result.rows)
    typer.echo(f"{problem.title}: {len(result.rows)} candidates ({feasible} feasible), "
               f"{len(result.front)} on the front; {result.n_runs} runs, "
               f"{result.n_computed} computed")
    if best is not None:
        for column in problem.objective_columns:
            typer.echo(f"{column}: start {start[column]:.4g}, tuned "
                       f"{result.rows[best][column]:.4g}")
    for path in [store, *written]:
        typer.echo(f"wrote {path}")
    if not result.front:
        common.error("no candidate is feasible: widen the gains' bounds (see the status and "
                     "message columns of candidates.csv)")
        raise typer.Exit(common.EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add ``foldfin run-course``, its hidden alias ``track-path`` and ``foldfin tune`` to
    ``app`` (once)."""
    if any(c.name == "run-course" for c in app.registered_commands):
        return
    app.command("run-course")(run_course_command)
    app.command("tune")(tune_command)
    app.command(DEPRECATED_ALIAS, hidden=True)(track_path_command)
