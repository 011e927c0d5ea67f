"""Running ``foldfin tune`` in process and reading its tables, for the tuning's tests."""

import csv

from typer.testing import CliRunner

from foldfin import cli


def invoke(*args):
    """``foldfin tune ARGS`` through Typer's runner (arguments turned into strings)."""
    return CliRunner().invoke(cli.app, ["tune", *map(str, args)], prog_name="foldfin")


def rows(path):
    """The rows of a CSV table as dictionaries."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
