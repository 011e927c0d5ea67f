"""Test helper: ``foldfin sweep`` in-process (typer's CliRunner) and sweep files to feed it."""

import textwrap
from pathlib import Path

from typer.testing import CliRunner

from foldfin import cli

SMALL = """
name = "small"
[fixed]
run.duration = 6.0
[grid]
fin = ["T1", "T2"]
drive.frequency = [1.5, 2.0]
"""
"""Four short points (two fins x two frequencies): seconds, not minutes."""


def invoke(*args):
    """``foldfin sweep ARGS...``; returns the CliRunner result."""
    return CliRunner().invoke(cli.app, ["sweep", *map(str, args)], prog_name="foldfin")


def write(folder: Path, text: str, name: str = "study.toml") -> Path:
    """``text`` (dedented) as ``folder/name``; returns the path."""
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path
