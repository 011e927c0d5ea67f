"""``foldfin simulate`` (one run and its metrics) and ``foldfin presets``."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from foldfin.cli import common
from foldfin.cli.options import (
    ConfigOption,
    DurationOption,
    FinOption,
    FrequencyOption,
    ModeOption,
    PresetOption,
    SetOption,
)
from foldfin.config.files import dump_toml
from foldfin.config.presets import FIN_TYPES, PRESETS
from foldfin.formats.jsonable import jsonable
from foldfin.formats.paths import write_text_atomic
from foldfin.version import __version__

__all__ = ["presets_command", "register", "simulate_command"]

PRESET_HELP = {
    "paper": "the literal reading plus calibrated values the paper never gives (default)",
    "literal": "the paper read literally, fixed only where it cannot run",
}


def _metrics_dict(metrics: Any) -> dict[str, Any]:
    if hasattr(metrics, "to_dict"):
        metrics = metrics.to_dict()
    return dict(metrics)


def _format_value(value: Any) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}" if math.isfinite(value) else str(value)
    if isinstance(value, dict):
        return ", ".join(f"{k}: {_format_value(v)}" for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return ", ".join(_format_value(v) for v in value)
    return str(value)


def _metrics_table(summary: dict[str, Any], units: dict[str, str]) -> Any:
    from rich.table import Table

    table = Table(title="foldfin run", title_justify="left")
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in summary.items():
        table.add_row(key, _format_value(value), units.get(key, ""))
    return table


def _write_outputs(result: Any, config: Any, summary: dict[str, Any], out: Path | None,
                   plot: bool, preset: str | None, fin: str | None) -> list[Path]:
    """Write the run's files (``--out``, ``--plot``); an OSError exits with status 1."""
    written: list[Path] = []
    with common.writing_outputs():
        if out is not None:
            common.claim_out(out, "simulate")
            result.save(out)
            result.to_csv(out / "timeseries.csv")
            write_text_atomic(out / "summary.json",
                              json.dumps(summary, indent=2, allow_nan=False) + "\n")
            dump_toml(config, out / "config.toml", preset=preset, fin=fin,
                      header=f"foldfin {__version__}: the configuration of this run "
                             "(load with foldfin simulate --config)")
            written += [out / name for name in ("timeseries.parquet", "result.json",
                                                "timeseries.csv", "summary.json",
                                                "config.toml")]
        if plot:
            png = (out if out is not None else Path.cwd()) / "run.png"
            mean_speed = summary.get("mean_speed_m_s")
            common.plot_run(result, png, mean_speed=mean_speed if isinstance(
                mean_speed, (int, float)) else None, preset=preset, fin=fin)
            written.append(png)
    return written


def _report(summary: dict[str, Any], written: list[Path], json_output: bool) -> None:
    """The metrics: one JSON object on stdout (``--json``), else a table and the files."""
    if json_output:
        sys.stdout.write(json.dumps(summary, allow_nan=False) + "\n")
        return
    from rich.console import Console

    console = Console()
    console.print(_metrics_table(summary, common.metric_units()))
    for path in written:
        console.print(f"wrote {path}", highlight=False)


def simulate_command(
    preset: PresetOption = None,
    fin: FinOption = None,
    mode: ModeOption = None,
    frequency: FrequencyOption = None,
    duration: DurationOption = None,
    config_file: ConfigOption = None,
    set_items: SetOption = None,
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="DIR",
        help="Write timeseries.parquet/.csv, result.json, summary.json, config.toml here.")
    ] = None,
    plot: Annotated[bool, typer.Option(
        "--plot", help="Write run.png (into --out, else the current directory).")] = False,
    json_output: Annotated[bool, typer.Option(
        "--json", help="Print only one JSON object of the metrics on stdout.")] = False,
) -> None:
    """Simulate one run and report its metrics.

    Configuration order: the --config file, then --preset/--fin when given, then
    --mode/--frequency/--duration, then every --set.
    """
    # ---- configuration: every bad input exits 2 with one line
    try:
        config, used_preset, used_fin = common.config_from_options(
            config_file, preset, fin, mode, frequency, duration, set_items)
    except ValueError as exc:
        raise common.fail(str(exc)) from None
    except OSError as exc:
        raise common.fail(common.os_message(exc)) from None
    common.check_out(out)
    if plot:
        common.check_output_file((out if out is not None else Path.cwd()) / "run.png",
                                 "--plot")

    # ---- simulation
    result = common.run_simulation(config, show_progress=not json_output)
    failed = getattr(result, "status", "success") != "success"
    try:
        metrics = _metrics_dict(common.analyse(result))
    except Exception:
        if not failed:
            raise
        metrics = {"status": getattr(result, "status", "failed")}
    summary = jsonable({**metrics, "preset": used_preset, "fin": used_fin,
                        "mode": config.drive.mode, "frequency_hz": config.drive.frequency})

    written = _write_outputs(result, config, summary, out, plot, used_preset, used_fin)
    _report(summary, written, json_output)
    metric_status = summary.get("status")
    if not failed and metric_status not in (None, "ok", "success"):
        sys.stderr.write(f"warning: metrics {metric_status}: "
                         f"{common.one_line(summary.get('message') or '')}\n")
    if failed:
        common.error(f"run {getattr(result, 'status', 'failed')}: "
                     f"{getattr(result, 'message', '') or 'no message'}")
        raise typer.Exit(common.EXIT_FAILED)


def presets_command() -> None:
    """List the model presets and the fin types (Table I)."""
    from rich.console import Console
    from rich.table import Table

    console = Console()
    table = Table(title="presets", title_justify="left")
    table.add_column("preset")
    table.add_column("description")
    for name in PRESETS:
        table.add_row(name, PRESET_HELP.get(name, ""))
    console.print(table)
    fins = Table(title="fin types (Table I)", title_justify="left")
    fins.add_column("fin")
    fins.add_column("k_f soft (N m/rad)", justify="right")
    fins.add_column("k_b stiff (N m/rad)", justify="right")
    fins.add_column("b_f (N m s/rad)", justify="right")
    for name, joint in FIN_TYPES.items():
        fins.add_row(name, f"{joint.k_soft:.3g}", f"{joint.k_stiff:.3g}",
                     f"{joint.damping:.3g}")
    console.print(fins)


def register(app: typer.Typer) -> None:
    """Add ``simulate`` and ``presets`` to ``app``."""
    app.command("simulate")(simulate_command)
    app.command("presets")(presets_command)
