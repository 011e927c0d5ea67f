"""Issue 8, class 10: what the command line would otherwise take silently is refused.

An option given twice (click keeps the last value), ``--set`` naming one key twice with
different values, a flag and a ``--set`` of one field that disagree, and an empty string for
an option or an argument: each exits 2 with one ``error: ...`` line naming the option, before
anything runs or is written. The repeat check is generic (``cli.common.check_argv``, run by
the group before click parses), so the test of every option walks the commands themselves.
"""

from __future__ import annotations

import pytest
import typer
from refusals import assert_refused as _refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli import common


def assert_refused(result, *needles: str, where=None) -> str:
    return _refused(result, *needles, quiet_stdout=True, where=where)


COMMANDS = ("simulate", "presets", "animate", "reproduce", "sweep", "identify", "bench-table",
            "optimize", "sensitivity", "run-course", "track-path", "track", "track-panel",
            "render-swim", "render-panel", "tune", "compile")


def _click_group():
    return typer.main.get_command(cli.app)


@pytest.fixture
def nothing_runs(monkeypatch, tmp_path):
    """An empty working directory, and a backend that fails the test if it is reached."""

    def forbidden(*args, **kwargs):
        raise AssertionError("the library was reached")

    for name in ("simulate", "analyse", "check_duration", "plot_run"):
        monkeypatch.setattr(common, name, forbidden)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def invoke(*args: str):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


def test_every_command_is_covered():
    assert set(_click_group().commands) == set(COMMANDS)


def _single_options():
    """(command, option name, takes a value) of every option that may be given once."""
    for name, command in _click_group().commands.items():
        for param in command.params:
            if param.param_type_name != "option" or param.multiple or "--help" in param.opts:
                continue
            takes_value = not (param.is_flag or param.count)
            for opt in (*param.opts, *param.secondary_opts):
                yield pytest.param(name, opt, takes_value, id=f"{name} {opt}")


def _arguments(command_name: str) -> list[str]:
    command = _click_group().commands[command_name]
    return ["x" for p in command.params if p.param_type_name == "argument"]


@pytest.mark.parametrize(("command", "option", "takes_value"), list(_single_options()))
def test_an_option_given_twice_is_refused(nothing_runs, command, option, takes_value):
    once = [option, "1"] if takes_value else [option]
    again = [option, "2"] if takes_value else [option]
    result = invoke(command, *_arguments(command), *once, *again)
    line = assert_refused(result, option, "given twice", where=nothing_runs)
    if takes_value:
        assert "(1, then 2)" in line


def test_both_spellings_of_an_option_count(nothing_runs):
    assert_refused(invoke("simulate", "--frequency", "1", "--frequency=2"),
                   "--frequency given twice", where=nothing_runs)
    assert_refused(invoke("sweep", "s.toml", "--out=a", "--out=b"), "--out given twice",
                   where=nothing_runs)


def test_the_same_value_twice_is_still_refused(nothing_runs):
    assert_refused(invoke("reproduce", "--preset", "paper", "--preset", "paper"),
                   "--preset given twice", where=nothing_runs)


@pytest.mark.parametrize("command", ["simulate", "animate"])
def test_set_of_one_key_with_different_values_is_refused(nothing_runs, command):
    extra = ["--out", "a.mp4"] if command == "animate" else []
    line = assert_refused(invoke(command, *extra, "--set", "body.mass=1.1", "--set",
                                 "drive.frequency=1", "--set", "drive.frequency=2"),
                          "--set", "drive.frequency=1", "drive.frequency=2",
                          where=nothing_runs)
    assert "different values" in line


def stop_at_simulate(monkeypatch) -> list:
    """The configurations that reach ``simulate``, which then ends the command (exit 0)."""
    seen: list = []

    def simulate(config, *, progress=False):
        seen.append(config)
        raise typer.Exit(0)

    monkeypatch.setattr(common, "check_duration", lambda config: None)
    monkeypatch.setattr(common, "simulate", simulate)
    return seen


def test_set_of_one_key_with_the_same_value_is_allowed(monkeypatch):
    seen = stop_at_simulate(monkeypatch)
    result = invoke("simulate", "--json", "--set", "drive.frequency=1",
                    "--set", "drive.frequency=1.0")
    assert result.exit_code == 0, result.stderr
    assert seen[0].drive.frequency == 1.0


@pytest.mark.parametrize(("flag", "value", "key", "other"), [
    ("--frequency", "1", "drive.frequency", "2"),
    ("--mode", "straight", "drive.mode", "turn-left"),
    ("--duration", "10", "run.duration", "12"),
])
@pytest.mark.parametrize("command", ["simulate", "animate"])
def test_a_flag_and_a_set_that_disagree_are_refused(nothing_runs, command, flag, value, key,
                                                    other):
    extra = ["--out", "a.mp4"] if command == "animate" else []
    result = invoke(command, *extra, flag, value, "--set", f"{key}={other}")
    line = assert_refused(result, flag, f"--set {key}={other}", where=nothing_runs)
    assert "different values" in line


def test_a_flag_and_a_set_that_agree_are_allowed(monkeypatch):
    seen = stop_at_simulate(monkeypatch)
    result = invoke("simulate", "--frequency", "1", "--set", "drive.frequency=1.0",
                    "--mode", "turn-left", "--set", "drive.mode=turn-left")
    assert result.exit_code == 0, result.stderr
    assert seen[0].drive.frequency == 1.0 and seen[0].drive.mode == "turn-left"


@pytest.mark.parametrize("args", [
    ["simulate", "--preset", ""], ["simulate", "--fin", ""], ["simulate", "--mode", ""],
    ["simulate", "--out", ""], ["simulate", "--config", ""], ["simulate", "--frequency", ""],
    ["simulate", "--duration", " "], ["simulate", "--set", ""], ["simulate", "--preset="],
    ["animate", "--out", ""], ["animate", "--out", "a.mp4", "--fin", ""],
    ["animate", "--out", "a.mp4", "--size", ""],
    ["reproduce", "--out", ""], ["reproduce", "--preset", ""], ["reproduce", "--duration", ""],
    ["sweep", "s.toml", "--out", ""], ["sweep", "s.toml", "--scheduler", ""],
    ["identify", "fit.toml", "--out", ""], ["bench-table", "folder", "--out", "\t"],
], ids=lambda args: " ".join(a or "''" for a in args))
def test_an_empty_option_is_refused_by_name(nothing_runs, args):
    option = next(a for a in reversed(args) if a.startswith("--")).rstrip("=")
    line = assert_refused(invoke(*args), f"{option}: empty value", where=nothing_runs)
    assert line.startswith(f"error: {option}:")


@pytest.mark.parametrize(("command", "name"), [
    ("sweep", "SWEEP.toml"), ("identify", "FIT.toml"), ("bench-table", "FOLDER")])
def test_an_empty_argument_is_refused_by_name(nothing_runs, command, name):
    assert_refused(invoke(command, ""), f"{name}: empty value", where=nothing_runs)


def test_help_is_not_refused():
    result = invoke("simulate", "--frequency", "1", "--frequency", "2", "--help")
    assert result.exit_code == 0 and "Usage" in result.stdout
