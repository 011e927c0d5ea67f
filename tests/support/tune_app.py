"""Running ``foldfin tune`` in process and reading its tables, for the tuning's tests; and
killing a tuning in mid-run, for the resume tests."""

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time

from typer.testing import CliRunner

from foldfin import cli


def invoke(*args):
    """``foldfin tune ARGS`` through Typer's runner (arguments turned into strings)."""
    return CliRunner().invoke(cli.app, ["tune", *map(str, args)], prog_name="foldfin")


def rows(path):
    """The rows of a CSV table as dictionaries."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def kill_after_evaluations(tune, out, count=2, timeout=240.0):
    """Run ``foldfin tune TUNE --workers 1 --out OUT`` in a child process, SIGKILL it once
    its store holds ``count`` evaluations (or after ``timeout`` s, or when it ends on its
    own), and return how many the store holds then."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen([sys.executable, "-m", "foldfin.cli", "tune", str(tune),
                             "--workers", "1", "--no-progress", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with sqlite3.connect(f"file:{out / 'tune.sqlite'}?mode=ro", uri=True) as conn:
                if conn.execute("SELECT count(*) FROM evaluations").fetchone()[0] >= count:
                    break
        except sqlite3.Error:
            pass
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    with sqlite3.connect(out / "tune.sqlite") as conn:
        return conn.execute("SELECT count(*) FROM evaluations").fetchone()[0]


def write_tune(folder, text, name="TUNE.toml"):
    """Write ``text`` as ``folder/name`` and return its path."""
    path = folder / name
    path.write_text(text)
    return path


def whole_tuning(folder, text):
    """The output folder of one uninterrupted tuning of ``text`` (one worker) in ``folder``."""
    out = folder / "out"
    result = invoke(write_tune(folder, text), "--out", out, "--workers", 1, "--no-progress")
    assert result.exit_code == 0, result.output
    return out
