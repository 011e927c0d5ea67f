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
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from foldfin.cli import common

if TYPE_CHECKING:
    from foldfin.control import CourseMetrics

__all__ = ["DEPRECATED_ALIAS", "metric_lines", "parse_seed", "register",
           "run_course_command", "track_path_command"]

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
        "--plot", help="Also draw path.png and heading.png.")] = False,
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
            from foldfin.control.figures import plot_heading, plot_path

            written.append(plot_path(run, out / "path.png"))
            written.append(plot_heading(run, out / "heading.png"))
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


def register(app: typer.Typer) -> None:
    """Add ``foldfin run-course`` and its hidden alias ``track-path`` to ``app`` (once)."""
    if any(c.name == "run-course" for c in app.registered_commands):
        return
    app.command("run-course")(run_course_command)
    app.command(DEPRECATED_ALIAS, hidden=True)(track_path_command)
