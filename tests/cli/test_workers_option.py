"""``--workers`` and ``--scheduler``: one bound and one pair rule for every command.

The commands are found by walking the app for a ``--workers`` option, so a new command that
takes one is covered without a line here. Each refusal exits 2 with one ``error:`` line
naming the option, before any input is read or anything is written (the required arguments
name files that do not exist: the check comes first).
"""

from __future__ import annotations

import pytest
import typer
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.parallel import check_workers, max_workers


def _commands_with(option: str) -> dict[str, object]:
    group = typer.main.get_command(cli.app)
    return {name: command for name, command in group.commands.items()
            if any(option in p.opts for p in command.params)}


def _minimal_args(command, tmp_path) -> list[str]:
    """The command's required arguments and options, each a path that does not exist."""
    args: list[str] = []
    for param in command.params:
        if not param.required:
            continue
        if param.param_type_name == "argument":
            args.append(str(tmp_path / "missing.toml"))
        else:
            args += [param.opts[0], str(tmp_path / "out")]
    return args


def invoke(*args: str):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


WORKERS = _commands_with("--workers")
SCHEDULER = _commands_with("--scheduler")


def test_the_walk_finds_every_command_that_runs_in_parallel():
    assert {"sweep", "optimize", "sensitivity", "identify", "reproduce"} <= set(WORKERS)
    assert {"sweep", "optimize", "sensitivity"} <= set(SCHEDULER)


def test_check_workers_takes_one_to_the_bound_and_refuses_the_rest():
    cores = max_workers()
    assert check_workers(1) == 1 and check_workers(cores) == cores
    for bad in (0, -1, True, 1.0, "2", None, cores + 1, 100_000, 2**31, 10**400):
        with pytest.raises(ValueError, match="^--workers: "):
            check_workers(bad, "--workers")


@pytest.mark.parametrize("name", sorted(WORKERS))
@pytest.mark.parametrize("value", [str(max_workers() + 1), "100000", "1" * 400])
def test_a_worker_count_the_machine_cannot_run_is_refused(name, value, tmp_path,
                                                          monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke(name, *_minimal_args(WORKERS[name], tmp_path), "--workers", value)
    line = assert_refused(result, "--workers", where=tmp_path)
    assert "core" in line and len(line) < 300, line


@pytest.mark.parametrize("name", sorted(SCHEDULER))
def test_scheduler_with_workers_is_refused_as_a_pair(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke(name, *_minimal_args(SCHEDULER[name], tmp_path), "--workers", "1",
                    "--scheduler", "tcp://127.0.0.1:9")
    assert_refused(result, "--scheduler and --workers 1 given together", where=tmp_path)


@pytest.mark.parametrize("name", sorted(SCHEDULER))
@pytest.mark.parametrize("address", ["nonsense", "http://host:8786", "tcp://:8786",
                                     "tcp://host:99999999"])
def test_an_address_no_scheduler_can_have_is_refused(name, address, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.chdir(tmp_path)
    result = invoke(name, *_minimal_args(SCHEDULER[name], tmp_path), "--scheduler", address)
    assert_refused(result, f"--scheduler: '{address}' is not a scheduler address",
                   where=tmp_path)
