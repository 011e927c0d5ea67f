"""The ``foldfin`` command line: the app, and every command module registered on it.

Commands (each module exposes ``register(app)``; this is the only place that wires them):

* :mod:`~foldfin.cli.run` -- ``foldfin simulate``, ``foldfin presets``;
* :mod:`~foldfin.cli.studies` -- ``foldfin reproduce``, ``foldfin animate``;
* :mod:`~foldfin.cli.sweep` -- ``foldfin sweep``;
* :mod:`~foldfin.cli.identify` -- ``foldfin identify``, ``foldfin bench-table``;
* :mod:`~foldfin.cli.design` -- ``foldfin optimize``, ``foldfin sensitivity``;
* :mod:`~foldfin.cli.control` -- ``foldfin run-course``;
* :mod:`~foldfin.cli.video` -- ``foldfin track``, ``foldfin track-panel``,
  ``foldfin render-swim``, ``foldfin render-panel``;
* :mod:`~foldfin.cli.precompile` -- ``foldfin compile``.

:mod:`~foldfin.cli.common` holds the conventions they share (exit statuses, one-line errors,
the seam to the library); :mod:`~foldfin.cli.options` the options of a run. Command modules
import the library lazily, inside the command, so that ``foldfin --version`` starts in well
under 0.5 s.

Layer 11: may import every layer below; nothing imports it.
"""

from __future__ import annotations

from typing import Annotated

import typer

from foldfin.cli import control, design, identify, precompile, run, studies, sweep, video
from foldfin.cli.common import Group
from foldfin.version import __version__

__all__ = ["app", "main"]

app = typer.Typer(
    cls=Group,
    name="foldfin",
    help="Simulate a robotic fish propelled by two rowing, folding pectoral fins.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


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


for _module in (run, studies, sweep, identify, design, control, video, precompile):
    _module.register(app)


def main() -> None:
    """Entry point of the ``foldfin`` script."""
    app(prog_name="foldfin")
