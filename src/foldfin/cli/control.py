"""The ``foldfin track-path`` command; :func:`register` adds it to the ``foldfin`` app.

``foldfin track-path COURSE.toml --out DIR [--plot] [--json]`` runs the course of
``COURSE.toml`` (format: ``docs/control.md``) closed loop and writes into ``DIR``: ``run/``
(the record, :meth:`foldfin.Result.save`: every channel with the actuation the controller
set), ``control.csv`` (what the loop did at each control instant), ``metrics.json`` and, with
``--plot``, ``path.png`` (the path, the waypoints and the tank's walls) and ``heading.png``.
It prints the metrics (``--json``: as one JSON document on stdout).

Exit status: 0 when the course ran (whether the robot finished it is the ``outcome``
metric), 1 when the integration failed (the record is written), 2 on bad input (one
``error: ...`` line, before anything runs or is written).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer

from foldfin.cli import common

__all__ = ["register", "track_path_command"]

UNITS = {"control_period_s": "s", "duration_s": "s", "energy_j": "J", "distance_m": "m",
         "time_to_finish_s": "s", "cross_track_rms_m": "m", "cross_track_max_m": "m",
         "settling_time_90deg_s": "s"}


def _lines(metrics: dict[str, Any]) -> list[str]:
    lines = []
    for key, value in metrics.items():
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
            lines.append(f"{key}: {text} {UNITS.get(key, '')}".rstrip())
        else:
            lines.append(f"{key}: {value}")
    return lines


def track_path_command(
    course_file: Annotated[Path, typer.Argument(
        metavar="COURSE.toml", help="The course (see docs/control.md).")],
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR",
        help="Output directory: run/ (the record), control.csv, metrics.json.")],
    plot: Annotated[bool, typer.Option(
        "--plot", help="Also draw path.png and heading.png.")] = False,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print the metrics as JSON on stdout.")] = False,
) -> None:
    """Run a course closed loop: heading steps or waypoints, with a controller."""
    from foldfin.control import load_course, run_course
    from foldfin.formats.jsonable import jsonable
    from foldfin.formats.paths import write_text_atomic

    with common.reading_input():
        course = load_course(course_file)
    common.check_out(out)
    run = run_course(course)
    common.claim_out(out, "track-path")
    written = []
    with common.writing_outputs():
        written.append(run.result.save(out / "run"))
        import pandas as pd

        csv = out / "control.csv"
        write_text_atomic(csv, pd.DataFrame(run.log).to_csv(index=False))
        written.append(csv)
        metrics_file = out / "metrics.json"
        write_text_atomic(metrics_file, json.dumps(jsonable(run.metrics), indent=2,
                                                   allow_nan=False) + "\n")
        written.append(metrics_file)
        if plot:
            from foldfin.control.figures import plot_heading, plot_path

            written.append(plot_path(run, out / "path.png"))
            written.append(plot_heading(run, out / "heading.png"))
    if as_json:
        typer.echo(json.dumps(jsonable(run.metrics), allow_nan=False))
    else:
        typer.echo(f"{course.title}: {run.outcome}")
        for line in _lines(run.metrics):
            typer.echo(f"  {line}")
        for path in written:
            typer.echo(f"wrote {path}")
    if run.outcome == "failed":
        common.error(f"the run failed: {run.result.message}")
        raise typer.Exit(common.EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add ``foldfin track-path`` to ``app`` (once)."""
    if any(c.name == "track-path" for c in app.registered_commands):
        return
    app.command("track-path")(track_path_command)
