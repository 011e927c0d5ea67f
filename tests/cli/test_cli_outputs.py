"""Outputs and inputs that are not foldfin's (issue 8, class 9): every command refuses an
``--out`` folder of files it did not write, leaving them byte-identical, reuses its own
output folders, never writes through a link, and the record loaders refuse a FIFO, a device,
a folder or a system file in one line, without hanging and without quoting it."""

from __future__ import annotations

import importlib.util
import os
import shutil
from importlib import resources
from pathlib import Path

import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli import common
from foldfin.formats.paths import MARKER
from foldfin.identification.record_format import RecordError
from foldfin.identification.record_load import load_record, load_records

pytestmark = pytest.mark.usefixtures("no_hang")  # a FIFO must not block a test

BENCH = Path(str(resources.files("foldfin.data") / "example_tank" / "bench"))
SWEEP = 'name = "small"\n[fixed]\nrun.duration = 6.0\n[grid]\ndrive.frequency = [1.5, 2.0]\n'




@pytest.fixture
def no_runs(monkeypatch):
    """Nothing may simulate: a refusal comes before any run."""
    def refuse(*args, **kwargs):
        raise AssertionError("ran a simulation")
    monkeypatch.setattr(common, "simulate", refuse)


def invoke(*args) -> object:
    return CliRunner().invoke(cli.app, [str(a) for a in args], prog_name="foldfin")


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def foreign(tmp_path: Path) -> Path:
    """A folder holding files foldfin did not write (names it might write, too)."""
    out = tmp_path / "mine"
    (out / "data").mkdir(parents=True)
    (out / "notes.txt").write_text("my notes\n")
    (out / "summary.json").write_text('{"mine": true}\n')
    (out / "table_I.md").write_text("my table\n")
    (out / "data" / "runs.csv").write_text("a,b\n1,2\n")
    return out


def commands(tmp_path: Path, out: Path) -> dict[str, list]:
    sweep = tmp_path / "small.toml"
    sweep.write_text(SWEEP)
    return {
        "simulate": ["simulate", "--out", out],
        "reproduce": ["reproduce", "--quick", "--out", out],
        "sweep": ["sweep", sweep, "--out", out, "--workers", 1, "--no-progress"],
        "identify": ["identify", tmp_path / "FIT.toml", "--out", out],
        "bench-table": ["bench-table", BENCH, "--out", out],
        # the video commands check --out before they read their video or sidecar
        "track": ["track", tmp_path / "tank.mp4", "--out", out],
        "track-panel": ["track-panel", tmp_path / "bench.mp4", "--out", out],
        "render-swim": ["render-swim", "--out", out],
        "render-panel": ["render-panel", "--out", out],
    }


# --------------------------------------------------------------------------- outputs

VIDEO_COMMANDS = ["track", "track-panel", "render-swim", "render-panel"]
if importlib.util.find_spec("cv2") is None:  # the [video] extra: refused before --out
    VIDEO_COMMANDS = []


@pytest.mark.parametrize("command", ["simulate", "reproduce", "sweep", "identify",
                                     "bench-table", *VIDEO_COMMANDS])
def test_every_command_refuses_a_folder_of_files_it_did_not_write(tmp_path, command, no_runs):
    out = foreign(tmp_path)
    before = snapshot(out)
    line = assert_refused(invoke(*commands(tmp_path, out)[command]), str(out),
                          "not a foldfin output", MARKER)
    assert "Traceback" not in line
    assert snapshot(out) == before  # byte-identical, and no marker added
    assert sorted(p.name for p in out.iterdir()) == ["data", "notes.txt", "summary.json",
                                                      "table_I.md"]


@pytest.mark.parametrize("command", ["simulate", "reproduce", "sweep", "identify",
                                     "bench-table", *VIDEO_COMMANDS])
def test_every_command_refuses_an_output_folder_holding_a_link(tmp_path, command, no_runs):
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("foldfin output folder written by: foldfin simulate\n")
    target = tmp_path / "precious.txt"
    target.write_text("keep me\n")
    (out / "summary.json").symlink_to(target)
    (out / "table_I.md").symlink_to(target)
    assert_refused(invoke(*commands(tmp_path, out)[command]), "symbolic link")
    assert target.read_text() == "keep me\n"
    assert (out / "summary.json").is_symlink()


@pytest.mark.parametrize("command", ["simulate", "sweep", "bench-table"])
def test_every_command_refuses_an_output_folder_holding_a_pipe(tmp_path, command, no_runs):
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("foldfin output folder written by: foldfin simulate\n")
    os.mkfifo(out / "summary.json")
    os.mkfifo(out / "table_I.md")
    assert_refused(invoke(*commands(tmp_path, out)[command]), "pipe")


def test_bench_table_writes_its_marker_and_reuses_its_own_folder(tmp_path):
    out = tmp_path / "table"
    first = invoke("bench-table", BENCH, "--out", out)
    assert first.exit_code == 0, first.output
    assert "foldfin bench-table" in (out / MARKER).read_text()
    table = (out / "table_I.md").read_bytes()
    again = invoke("bench-table", BENCH, "--out", out)
    assert again.exit_code == 0, again.output
    assert (out / "table_I.md").read_bytes() == table
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "table_I.csv", "table_I.md"]


def test_an_empty_folder_is_accepted(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    result = invoke("bench-table", BENCH, "--out", out)
    assert result.exit_code == 0, result.output
    assert (out / MARKER).is_file() and (out / "table_I.csv").is_file()


def test_simulate_plot_refuses_a_run_png_that_is_a_link(tmp_path, no_runs, monkeypatch):
    monkeypatch.chdir(tmp_path)
    target = tmp_path / "precious.png"
    target.write_bytes(b"keep")
    (tmp_path / "run.png").symlink_to(target)
    assert_refused(invoke("simulate", "--plot"), "run.png", "symbolic link")
    assert target.read_bytes() == b"keep"


@pytest.mark.parametrize("kind", ["link", "fifo"])
def test_animate_refuses_an_output_file_that_is_a_link_or_a_pipe(tmp_path, kind, no_runs):
    out = tmp_path / "run.gif"
    target = tmp_path / "precious.gif"
    target.write_bytes(b"keep")
    if kind == "link":
        out.symlink_to(target)
    else:
        os.mkfifo(out)
    assert_refused(invoke("animate", "--out", out), str(out))
    assert target.read_bytes() == b"keep"


# --------------------------------------------------------------------------- inputs

def bench_record(folder: Path, data: str) -> Path:
    """A copy of the example's free-decay sidecar whose data file is ``data``."""
    folder.mkdir(parents=True, exist_ok=True)
    text = (BENCH / "A_free_decay.toml").read_text()
    text = text.replace('data = "A_free_decay.csv"', f"data = {data!r}".replace("'", '"'))
    sidecar = folder / "A_free_decay.toml"
    sidecar.write_text(text)
    return sidecar


def system_words() -> list[str]:
    text = Path("/etc/passwd").read_text()
    return sorted({w for line in text.splitlines() for w in line.split(":")[:1] if w})


def data_cases(tmp_path: Path) -> dict[str, tuple[str, str]]:
    """name -> (the sidecar's data value, a word of the refusal)."""
    os.mkfifo(tmp_path / "pipe.csv")
    (tmp_path / "folder.csv").mkdir()
    (tmp_path / "passwd.csv").symlink_to("/etc/passwd")
    return {"fifo": (str(tmp_path / "pipe.csv"), "pipe"),
            "device": ("/dev/null", "unknown data format"),
            "device-csv": (str(tmp_path / "null.csv"), "device"),
            "directory": (str(tmp_path / "folder.csv"), "directory"),
            "passwd": ("/etc/passwd", "unknown data format"),
            "passwd-csv": (str(tmp_path / "passwd.csv"), "passwd.csv")}  # unparsable or 1 column


@pytest.mark.skipif(not Path("/etc/passwd").is_file(), reason="no /etc/passwd")
def test_a_record_data_file_that_is_not_a_regular_table_is_refused_unquoted(tmp_path):
    (tmp_path / "null.csv").symlink_to("/dev/null")
    for name, (data, word) in data_cases(tmp_path).items():
        sidecar = bench_record(tmp_path / name, data)
        with pytest.raises(RecordError) as info:
            load_record(sidecar)
        message = str(info.value)
        assert "\n" not in message and word in message, (name, message)
        said = message.replace(str(tmp_path), "TMP")
        for w in system_words():
            assert f"{w}:" not in said, (name, message)


@pytest.mark.skipif(not Path("/etc/passwd").is_file(), reason="no /etc/passwd")
def test_a_sidecar_that_is_not_a_regular_toml_file_is_refused_unquoted(tmp_path):
    os.mkfifo(tmp_path / "pipe.toml")
    (tmp_path / "folder.toml").mkdir()
    (tmp_path / "passwd.toml").symlink_to("/etc/passwd")
    (tmp_path / "null.toml").symlink_to("/dev/null")
    cases = {tmp_path / "pipe.toml": "pipe", tmp_path / "null.toml": "device",
             tmp_path / "passwd.toml": "malformed TOML", Path("/etc/passwd"): "no sidecar",
             Path("/dev/null"): "no sidecar"}
    for path, word in cases.items():
        with pytest.raises(RecordError) as info:
            load_record(path)
        message = str(info.value)
        assert "\n" not in message and word in message, (path, message)
        said = message.replace(str(tmp_path), "TMP")
        for w in system_words():
            assert f"{w}:" not in said, (path, message)
    with pytest.raises(RecordError):  # a folder named like a sidecar: nothing in it
        load_records([tmp_path / "pipe.toml"])


@pytest.mark.parametrize("kind", ["fifo", "device", "passwd-csv"])
def test_bench_table_refuses_a_record_that_is_not_a_table_in_one_line(tmp_path, kind):
    folder = tmp_path / "bench"
    shutil.copytree(BENCH, folder)
    if kind == "fifo":
        os.mkfifo(tmp_path / "pipe.csv")
        data, word = str(tmp_path / "pipe.csv"), "pipe"
    elif kind == "device":
        (tmp_path / "null.csv").symlink_to("/dev/null")
        data, word = str(tmp_path / "null.csv"), "device"
    else:
        (tmp_path / "passwd.csv").symlink_to("/etc/passwd")
        data, word = str(tmp_path / "passwd.csv"), "passwd.csv"
    bench_record(folder, data)  # replaces A_free_decay.toml
    (folder / "A_free_decay.csv").unlink()  # its sidecar now names another file: not a record
    line = assert_refused(invoke("bench-table", folder), word)
    said = line.replace(str(tmp_path), "TMP")
    for w in system_words():
        assert f"{w}:" not in said, line


def test_a_one_column_text_file_read_as_a_record_is_refused_without_its_header(tmp_path):
    secret = "root:x:0:0:root:/root:/bin/bash"
    (tmp_path / "data.csv").write_text(f"{secret}\ndaemon:x:1:1\n")
    sidecar = bench_record(tmp_path / "rec", str(tmp_path / "data.csv"))
    with pytest.raises(RecordError, match="not a record table: 1 column") as info:
        load_record(sidecar)
    assert secret not in str(info.value) and "/bin/bash" not in str(info.value)


def test_the_result_writers_refuse_a_link_and_leave_no_partial_file(tmp_path, monkeypatch):
    import numpy as np

    from foldfin.config.presets import get_config
    from foldfin.formats import paths
    from foldfin.result import Result

    t = np.linspace(0.0, 1.0, 11)
    result = Result(t, {"X": 0.1 * t}, status="success", message="",
                    config=get_config("paper", "T1"))
    target = tmp_path / "precious.csv"
    target.write_text("keep")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "timeseries.csv").symlink_to(target)
    with pytest.raises(ValueError, match="symbolic link"):
        result.to_csv(tmp_path / "out" / "timeseries.csv")
    assert target.read_text() == "keep"

    def interrupted(fd):
        raise KeyboardInterrupt
    monkeypatch.setattr(paths.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        result.save(tmp_path / "saved")
    assert list((tmp_path / "saved").iterdir()) == []  # no partial parquet, no temporary


def test_a_link_that_appears_during_the_run_is_not_written_through(tmp_path, monkeypatch):
    out = tmp_path / "out"
    target = tmp_path / "precious.json"
    target.write_text("keep")

    class Quiet:
        status = "success"

        def save(self, directory):
            (Path(directory) / "summary.json").symlink_to(target)  # after the first check

        def to_csv(self, path):
            pass

    monkeypatch.setattr(common, "simulate", lambda config, **kw: Quiet())
    monkeypatch.setattr(common, "analyse", lambda result: {"status": "ok"})
    line = assert_refused(invoke("simulate", "--out", out), "cannot write outputs",
                          "symbolic link", code=1)
    assert "summary.json" in line
    assert target.read_text() == "keep"
