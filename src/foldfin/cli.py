"""Command-line interface: ``foldfin simulate``, ``foldfin presets``, ``foldfin --version``.

Bad input (unknown key, invalid value, malformed TOML, unknown preset, fin or mode, a run
too short to reach a steady cycle, a usage error) exits with status 2 and one line
``error: ...`` on stderr. A run that fails numerically writes its outputs, reports its
status and exits with status 1. The CLI holds no physics: it builds a
:class:`~foldfin.config.params.Config`, calls :func:`foldfin.simulation.simulate` and
:func:`foldfin.metrics.performance.analyse`, and writes what they return.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from foldfin import __version__
from foldfin.cli_options import (
    ConfigOption,
    DurationOption,
    FinOption,
    FrequencyOption,
    ModeOption,
    PresetOption,
    SetOption,
)
from foldfin.config.files import build_config, dump_toml, parse_set, parse_value
from foldfin.formats.jsonable import jsonable
from foldfin.config.params import Config
from foldfin.config.presets import FIN_TYPES, PRESETS

# Click's exception base class, whether typer vendors click (typer._click) or depends on it.
_ClickException: type[Exception] = next(
    c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")

EXIT_FAILED = 1
"""Exit status of a run that failed numerically."""
EXIT_USAGE = 2
"""Exit status of bad input."""

_DEFAULT = Config()

PRESET_HELP = {
    "paper": "the literal reading plus calibrated values the paper never gives (default)",
    "literal": "the paper read literally, fixed only where it cannot run",
}


# --------------------------------------------------------------------------- error handling

def _one_line(message: str) -> str:
    return " ".join(str(message).split())


def _error(message: str) -> None:
    """Print ``error: message`` as one line on stderr."""
    sys.stderr.write(f"error: {_one_line(message)}\n")
    sys.stderr.flush()


def _os_message(exc: OSError) -> str:
    if exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return str(exc)


class _Group(TyperGroup):
    """Typer group whose usage errors print one ``error: ...`` line and exit with 2."""

    def main(self, args: Any = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             **extra: Any) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `foldfin`: show the help
                exc.show()
                sys.exit(exc.exit_code)
            _error(exc.format_message())
            sys.exit(exc.exit_code)
        except typer.Abort:
            _error("aborted")
            sys.exit(EXIT_FAILED)
        sys.exit(rv if isinstance(rv, int) and not isinstance(rv, bool) else 0)


app = typer.Typer(
    cls=_Group,
    name="foldfin",
    help="Simulate a robotic fish propelled by two rowing, folding pectoral fins.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


# --------------------------------------------------------------------------- the back end
# Thin, lazily importing wrappers: `foldfin --version` / `presets` stay fast, and tests
# replace these module attributes with fakes.

def check_duration(config: Config) -> None:
    """Raise ValueError when ``config.run.duration`` cannot reach a steady cycle."""
    from foldfin.simulation import check_duration as _check_duration

    _check_duration(config)


def simulate(config: Config, *, progress: bool = False) -> Any:
    """Run the simulation of ``config`` (see :func:`foldfin.simulation.simulate`)."""
    from foldfin.simulation import simulate as _simulate

    return _simulate(config, progress=progress)


def analyse(result: Any) -> Any:
    """Metrics of ``result`` (see :func:`foldfin.metrics.performance.analyse`)."""
    from foldfin.metrics import analyse as _analyse

    return _analyse(result)


def metric_units() -> dict[str, str]:
    """Units of the metrics, ``{name: unit}`` (empty if unavailable)."""
    try:
        from foldfin.metrics import METRIC_UNITS
    except ImportError:
        return {}
    return dict(METRIC_UNITS)


def plot_run(result: Any, path: Path, **kwargs: Any) -> Any:
    """Draw ``result`` into the PNG ``path`` (see :func:`foldfin.views.plots.plot_run`)."""
    from foldfin.views.plots import plot_run as _plot_run

    return _plot_run(result, path, **kwargs)


# --------------------------------------------------------------------------- helpers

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


def _run_simulation(config: Config, show_progress: bool) -> Any:
    if not show_progress:
        return simulate(config, progress=False)
    from rich.console import Console

    # a progress bar (simulated seconds, time left) on a terminal only: none in logs and pipes
    return simulate(config, progress=Console(stderr=True).is_terminal)


def _fail(message: str) -> typer.Exit:
    _error(message)
    return typer.Exit(EXIT_USAGE)


# --------------------------------------------------------------------------- commands

def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"foldfin {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", callback=_version_callback, is_eager=True,
        help="Print the version and exit.")] = False,
) -> None:
    """Simulate a robotic fish propelled by two rowing, folding pectoral fins."""


@app.command("simulate")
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
        config, used_preset, used_fin = build_config(config_file, preset=preset, fin=fin)
        options = {"drive.mode": mode, "drive.frequency": frequency, "run.duration": duration}
        config = config.with_overrides({key: value if key == "drive.mode" else
                                        parse_value(value)
                                        for key, value in options.items() if value is not None})
        config = config.with_overrides(parse_set(set_items))
        check_duration(config)
    except ValueError as exc:
        raise _fail(str(exc)) from None
    except OSError as exc:
        raise _fail(_os_message(exc)) from None
    if out is not None and out.exists() and not out.is_dir():
        raise _fail(f"--out: {out} exists and is not a directory")

    # ---- simulation
    result = _run_simulation(config, show_progress=not json_output)
    failed = getattr(result, "status", "success") != "success"
    try:
        metrics = _metrics_dict(analyse(result))
    except Exception:
        if not failed:
            raise
        metrics = {"status": getattr(result, "status", "failed")}
    summary = jsonable({**metrics, "preset": used_preset, "fin": used_fin,
                        "mode": config.drive.mode, "frequency_hz": config.drive.frequency})

    # ---- outputs
    written: list[Path] = []
    try:
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            result.save(out)
            result.to_csv(out / "timeseries.csv")
            (out / "summary.json").write_text(
                json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
            dump_toml(config, out / "config.toml", preset=used_preset, fin=used_fin,
                      header=f"foldfin {__version__}: the configuration of this run "
                             "(load with foldfin simulate --config)")
            written += [out / name for name in ("timeseries.parquet", "result.json",
                                                "timeseries.csv", "summary.json",
                                                "config.toml")]
        if plot:
            png = (out if out is not None else Path.cwd()) / "run.png"
            mean_speed = summary.get("mean_speed_m_s")
            plot_run(result, png, mean_speed=mean_speed if isinstance(
                mean_speed, (int, float)) else None, preset=used_preset, fin=used_fin)
            written.append(png)
    except OSError as exc:
        _error(f"cannot write outputs: {_os_message(exc)}")
        raise typer.Exit(EXIT_FAILED) from None

    # ---- report
    if json_output:
        sys.stdout.write(json.dumps(summary, allow_nan=False) + "\n")
    else:
        from rich.console import Console

        console = Console()
        console.print(_metrics_table(summary, metric_units()))
        for path in written:
            console.print(f"wrote {path}", highlight=False)
    metric_status = summary.get("status")
    if not failed and metric_status not in (None, "ok", "success"):
        sys.stderr.write(f"warning: metrics {metric_status}: "
                         f"{_one_line(summary.get('message') or '')}\n")
    if failed:
        _error(f"run {getattr(result, 'status', 'failed')}: "
               f"{getattr(result, 'message', '') or 'no message'}")
        raise typer.Exit(EXIT_FAILED)


@app.command("presets")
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


def _register_commands() -> None:
    """Commands that live in their own modules (each exposes ``register(app)``)."""
    from foldfin.identification.cli import register as register_identification
    from foldfin.studies_cli import register as register_studies
    from foldfin.sweep_cli import register as register_sweep

    register_studies(app)
    register_sweep(app)
    register_identification(app)


_register_commands()


def main() -> None:
    """Entry point of the ``foldfin`` script."""
    app(prog_name="foldfin")


if __name__ == "__main__":  # pragma: no cover
    main()
