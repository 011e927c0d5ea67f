"""Test helper: a typer app holding only the studies commands, and a CliRunner call on it."""

import typer
from typer.testing import CliRunner

from foldfin.cli import common
from foldfin.cli.studies import register


def make_app() -> typer.Typer:
    app = typer.Typer(cls=common.Group, add_completion=False, pretty_exceptions_enable=False)

    @app.callback()
    def _root() -> None:
        """test app"""

    register(app)
    return app


def invoke(*args: str):
    return CliRunner().invoke(make_app(), list(args), prog_name="foldfin")
