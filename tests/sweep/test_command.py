"""``foldfin sweep``: outputs, resume, exit statuses, and bad input refused with one line."""

from __future__ import annotations

import sqlite3

import pandas as pd
import pytest
from refusals import assert_refused
from sweep_app import SMALL as GOOD
from sweep_app import invoke, write

from foldfin import cli
from foldfin.cli.sweep import register

register(cli.app)  # idempotent: a no-op once the lead wires it into cli.py



def test_register_is_idempotent():
    register(cli.app)
    assert [c.name for c in cli.app.registered_commands].count("sweep") == 1


def test_sweep_writes_store_and_exports_and_resumes(tmp_path):
    study = write(tmp_path, GOOD)
    out = tmp_path / "out"
    first = invoke(study, "--out", out, "--workers", 1, "--no-progress")
    assert first.exit_code == 0, (first.stdout, first.stderr)
    for name in ("sweep.sqlite", "sweep.toml", "results.csv", "results.parquet",
                 "results.nc"):
        assert (out / name).is_file(), name
    assert "ran 4" in first.stdout and "4 ok" in first.stdout
    table = pd.read_parquet(out / "results.parquet")
    assert table[["fin", "drive.frequency"]].values.tolist() == [
        ["T1", 1.5], ["T1", 2.0], ["T2", 1.5], ["T2", 2.0]]
    second = invoke(study, "--out", out, "--workers", 2, "--no-progress")
    assert second.exit_code == 0 and "ran 0" in second.stdout and "4 already done" in \
        second.stdout
    # the canonical copy of the definition is itself a valid sweep file for the same store
    third = invoke(out / "sweep.toml", "--out", out, "--no-progress")
    assert third.exit_code == 0 and "ran 0" in third.stdout


def test_default_out_is_the_file_stem(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    study = write(tmp_path, GOOD.replace("[1.5, 2.0]", "[2.0]").replace('["T1", "T2"]',
                                                                         '["T1"]'))
    result = invoke(study, "--workers", 1)
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "study" / "sweep.sqlite").is_file()


def test_a_failed_point_exits_1_and_is_retried_only_on_request(tmp_path):
    study = write(tmp_path, """
        [fixed]
        run.duration = 6.0
        drive.frequency = 2.0
        [grid]
        solver.max_steps = [10, 5000000]
        """)
    out = tmp_path / "out"
    result = invoke(study, "--out", out, "--workers", 1)
    assert result.exit_code == 1
    assert result.stderr.splitlines() == [
        "error: 1 point(s) failed (see the message column); rerun with --retry-failed to "
        "retry them"]
    again = invoke(study, "--out", out, "--workers", 1)
    assert again.exit_code == 1 and "ran 0" in again.stdout
    retried = invoke(study, "--out", out, "--workers", 1, "--retry-failed")
    assert retried.exit_code == 1 and "ran 1" in retried.stdout
    with sqlite3.connect(out / "sweep.sqlite") as conn:
        assert conn.execute("SELECT count(*) FROM log").fetchone()[0] == 3


BAD_FILES = {
    "unknown key": ("[grid]\ndrive.freqency = [1.0]\n", ["unknown key", "drive.freqency"]),
    "empty grid": ("[grid]\n", ["empty grid"]),
    "empty values": ("[grid]\ndrive.frequency = []\n", ["empty list"]),
    "wrong type": ('[grid]\ndrive.frequency = [1.0, "x"]\n', ["drive.frequency", "'x'"]),
    "wrong type of fixed": ('[fixed]\nrun.duration = "long"\n[grid]\nfin = ["T1"]\n',
                            ["run.duration", "'long'"]),
    "malformed": ("[grid\n", ["malformed TOML"]),
    "unknown top level": ('[grid]\nfin = ["T1"]\n[extra]\n', ["extra: unknown key; known:"]),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_sweep_files_exit_2_with_one_line_before_any_run(tmp_path, case):
    text, words = BAD_FILES[case]
    study = write(tmp_path, text)
    out = tmp_path / "out"
    assert_refused(invoke(study, "--out", out), str(study), *words)
    assert not (out / "sweep.sqlite").exists()


def test_other_bad_input_exits_2(tmp_path):
    study = write(tmp_path, GOOD)
    out = tmp_path / "out"
    assert invoke(study, "--out", out, "--workers", 1, "--no-progress").exit_code == 0
    changed = write(tmp_path, GOOD.replace("[1.5, 2.0]", "[1.5, 1.75]"), "changed.toml")
    assert_refused(invoke(changed, "--out", out), "different sweep definition")
    with sqlite3.connect(out / "sweep.sqlite") as conn:
        assert conn.execute("SELECT count(*) FROM log").fetchone()[0] == 4  # nothing ran
    assert_refused(invoke(tmp_path / "missing.toml"), "missing.toml")
    assert_refused(invoke(study, "--workers", 0), "--workers")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert_refused(invoke(study, "--out", blocker), "not a directory")
