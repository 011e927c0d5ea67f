"""Every warning a command prints is one line ``warning: ...`` on stderr, without the source
file's path or code under it (``cli.common.one_line_warnings``, installed by the commands'
``Group``), and Python's own formatter is back after the command."""

from __future__ import annotations

import io
import subprocess
import sys
import warnings

from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli import common
from foldfin.identification.record_load import ImplausibleRecordWarning


class FailedRun:
    status = "diverged"
    message = "a made-up failure"


def warn_then_fail(*_args, **_kwargs):
    warnings.warn("body.mass: 1e+03 kg is implausible\nfor a robot of 0.4 m",
                  ImplausibleRecordWarning, stacklevel=2)
    warnings.warn("overflow encountered in exp", RuntimeWarning, stacklevel=2)
    return FailedRun()


def test_a_commands_warnings_are_one_line_each(monkeypatch):
    monkeypatch.setattr(common, "simulate", warn_then_fail)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        result = CliRunner().invoke(cli.app, ["simulate"], prog_name="foldfin")
    assert result.exit_code == common.EXIT_FAILED, (result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert lines[:2] == [
        "warning: body.mass: 1e+03 kg is implausible for a robot of 0.4 m",
        "warning: RuntimeWarning: overflow encountered in exp"], result.stderr
    assert lines[2].startswith("error: run diverged: a made-up failure")
    assert len(lines) == 3
    assert ".py" not in result.stderr and "warnings.warn" not in result.stderr


def test_the_formatter_is_restored_after_the_command(monkeypatch):
    monkeypatch.setattr(common, "simulate", warn_then_fail)
    before = warnings.showwarning
    CliRunner().invoke(cli.app, ["simulate"], prog_name="foldfin")
    assert warnings.showwarning is before


def test_show_warning_writes_to_the_file_given():
    stream = io.StringIO()
    common.show_warning(ImplausibleRecordWarning("a\n  b"), ImplausibleRecordWarning,
                        "/x/y.py", 3, stream, "warnings.warn(...)")
    assert stream.getvalue() == "warning: a b\n"


def test_the_installed_command_prints_one_line_in_a_real_process(tmp_path):
    # the formatter as a user's shell sees it: a fresh interpreter, Python's default filters
    code = ("import warnings, foldfin.cli as c, foldfin.cli.common as m\n"
            "def fake(*a, **k):\n"
            "    warnings.warn('w1', UserWarning)\n"
            "    raise SystemExit(0)\n"
            "m.simulate = fake\n"
            "c.app(['simulate'], prog_name='foldfin')\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert done.stderr.splitlines() == ["warning: UserWarning: w1"], done.stderr
