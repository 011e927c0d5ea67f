"""The corpus of bad files (``tests/data/bad/``) through the command line.

Each case of ``cases*.toml`` is a file (or a records folder) with one mistake of a kind users
make: a quoted number, a list for a number, a scalar for a list, a word for a count, an
unknown key, a missing one, a unit that cannot be right, a grid too large. Each must exit 2
with one line ``error: FILE: ...`` on stderr holding each expected text, with no traceback,
leaving an existing output folder (a foldfin output holding an earlier file) and the input
byte-identical.

Every case runs in-process through :data:`foldfin.cli.app` (click's runner, stdout and stderr
captured apart, the exit status the one the command exits with). One case of each input-file
kind (the name's first word: config, fit, sidecar, sweep) also runs as a subprocess, the whole
path from ``python -m foldfin.cli`` down, and must print and exit exactly as in-process: that
proves the in-process runs stand for the real command line. By default only the config kind's
runs so (a fresh process that loads the command line alone); the other kinds' commands import
the simulators before they refuse, about a second each, and are marked slow.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import NamedTuple

import pytest
from typer.testing import CliRunner

from foldfin import cli

BAD = Path(__file__).resolve().parents[1] / "data" / "bad"
CASE_FILES = sorted(BAD.glob("cases*.toml"))
"""``cases.toml`` and one ``cases_<area>.toml`` per area that added cases (each case once)."""
CASES = {name: case for f in CASE_FILES for name, case in tomllib.loads(f.read_text()).items()}
KINDS = {name.split("_")[0] for name in CASES}
SUBPROCESS = sorted({name.split("_")[0]: name for name in sorted(CASES, reverse=True)}.values())
"""The first case of each kind (in name order), also run as a subprocess."""
DEFAULT_SUBPROCESS = "config"
"""The kind whose subprocess runs by default: its command refuses before loading a simulator."""
ENV = {"COLUMNS": "200"}


class Outcome(NamedTuple):
    code: int
    stdout: str
    stderr: str


class Prepared(NamedTuple):
    source: Path
    target: Path
    out: Path
    before: dict[str, bytes]
    args: list[str]


def _source(name: str) -> Path:
    folder = BAD / name
    return folder if folder.is_dir() else BAD / f"{name}.toml"


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _prepare(tmp_path: Path, name: str) -> Prepared:
    """The case's input copied into ``tmp_path`` and an earlier foldfin output beside it."""
    source = _source(name)
    target = tmp_path / source.name
    if source.is_dir():
        shutil.copytree(source, target)
    else:
        shutil.copy(source, target)
    out = tmp_path / "out"
    out.mkdir()
    (out / ".foldfin-output").write_text("foldfin\n")
    (out / "earlier.csv").write_text("a,b\n1,2\n")
    args = [a.replace("{file}", str(target)).replace("{out}", str(out))
            for a in CASES[name]["run"]]
    return Prepared(source, target, out, _snapshot(out), args)


def _in_process(args: list[str]) -> Outcome:
    result = CliRunner().invoke(cli.app, args, prog_name="foldfin", env=ENV)
    # the command's own exit (sys.exit; the runner keeps a non-zero one as the exception),
    # never another exception the runner caught
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    return Outcome(result.exit_code, result.stdout, result.stderr)


def _check_refused(name: str, case: Prepared, outcome: Outcome) -> None:
    assert outcome.code == 2, (outcome.code, outcome.stderr[-2000:])
    lines = outcome.stderr.splitlines()
    assert len(lines) == 1, outcome.stderr[-2000:]
    assert lines[0].startswith(f"error: {case.target}"), lines[0]
    for text in CASES[name]["expect"]:
        assert text in lines[0], (text, lines[0])
    assert "Traceback" not in outcome.stderr + outcome.stdout
    assert _snapshot(case.out) == case.before
    # the input itself is never touched either
    assert _snapshot(case.target) == _snapshot(case.source) if case.source.is_dir() else \
        case.target.read_bytes() == case.source.read_bytes()


def test_every_file_of_the_corpus_has_a_case_and_every_case_a_file():
    assert sum(len(tomllib.loads(f.read_text())) for f in CASE_FILES) == len(CASES)  # no twin
    names = {p.stem for p in BAD.glob("*.toml") if p not in CASE_FILES}
    names |= {p.name for p in BAD.iterdir() if p.is_dir()}
    assert names == set(CASES)


def test_every_kind_of_input_file_runs_once_as_a_subprocess():
    assert {"config", "fit", "sidecar", "sweep"} <= KINDS  # and each area's own kinds
    assert {name.split("_")[0] for name in SUBPROCESS} == KINDS and len(SUBPROCESS) == len(KINDS)


def test_the_runner_keeps_stderr_apart_and_the_exit_status_of_the_command():
    """What the in-process runs rely on: an error line goes to stderr alone, and the status
    is the command's (2 for bad input, 0 for success), not the runner's."""
    bad = _in_process(["simulate", "--set", "nosuch.key=1"])
    assert bad.code == 2 and bad.stdout == "" and bad.stderr.startswith("error: "), bad
    good = _in_process(["--version"])
    assert good.code == 0 and good.stderr == "" and good.stdout.startswith("foldfin "), good


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_bad_file_is_refused_in_one_line_and_nothing_is_written(tmp_path, monkeypatch, name):
    case = _prepare(tmp_path, name)
    monkeypatch.chdir(tmp_path)
    _check_refused(name, case, _in_process(case.args))


def test_the_default_subprocess_kind_is_one_of_the_kinds():
    assert sum(name.split("_")[0] == DEFAULT_SUBPROCESS for name in SUBPROCESS) == 1


# slow (but the config kind's): the cheaper twin is the config kind's case, the same
# ``python -m foldfin.cli`` path (entry point, real streams, exit status) in a fresh process,
# with every kind's refusal checked in-process by test_a_bad_file_is_refused_in_one_line_...
@pytest.mark.parametrize("name", [
    name if name.split("_")[0] == DEFAULT_SUBPROCESS else pytest.param(name, marks=pytest.mark.slow)
    for name in SUBPROCESS])
def test_python_m_foldfin_cli_refuses_as_in_process(tmp_path, monkeypatch, name):
    case = _prepare(tmp_path, name)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), **ENV}
    proc = subprocess.run([sys.executable, "-m", "foldfin.cli", *case.args],
                          capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    real = Outcome(proc.returncode, proc.stdout, proc.stderr)
    _check_refused(name, case, real)
    monkeypatch.chdir(tmp_path)
    assert _in_process(case.args) == real
