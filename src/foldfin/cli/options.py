"""The simulate options shared by ``foldfin simulate`` and ``foldfin animate`` (typer types)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from foldfin.config.params import MODES, Config
from foldfin.config.presets import FIN_TYPES, PRESETS

_DEFAULT = Config()

PresetOption = Annotated[str | None, typer.Option(
    "--preset", metavar="NAME",
    help=f"Model preset: {', '.join(PRESETS)} \\[default: paper, or the --config file's].")]
FinOption = Annotated[str | None, typer.Option(
    "--fin", metavar="TYPE",
    help=f"Fin type of Table I: {', '.join(FIN_TYPES)} \\[default: T2, or the --config "
         "file's].")]
ModeOption = Annotated[str | None, typer.Option(
    "--mode", metavar="MODE",
    help=f"Swimming mode (drive.mode): {', '.join(MODES)} "
         f"\\[default: {_DEFAULT.drive.mode}].")]
FrequencyOption = Annotated[str | None, typer.Option(
    "--frequency", metavar="HZ",
    help=f"Stroke frequency (drive.frequency), Hz \\[default: {_DEFAULT.drive.frequency:g}].")]
DurationOption = Annotated[str | None, typer.Option(
    "--duration", metavar="S",
    help=f"Simulated time (run.duration), s \\[default: {_DEFAULT.run.duration:g}].")]
ConfigOption = Annotated[Path | None, typer.Option(
    "--config", metavar="FILE.toml",
    help="Base configuration file (e.g. a config.toml written by --out).")]
SetOption = Annotated[list[str] | None, typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override one field, e.g. --set body.mass=1.1 (repeatable; applied last).")]
