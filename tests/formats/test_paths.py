"""Where foldfin may write and what it may read (``foldfin.formats.paths``; issue 8, class 9).

Outputs: a folder of files foldfin did not write is refused, a marked one reused, a link is
never written through, and an interrupted write leaves no partial file. Inputs: a FIFO, a
device, a folder or a missing file is refused before it is opened (a FIFO would block), and
no message quotes the file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from foldfin.formats import paths
from foldfin.formats.paths import (
    MARKER,
    PathError,
    atomic_path,
    claim_output_folder,
    output_folder,
    regular_input,
    write_bytes_atomic,
    write_text_atomic,
)
from foldfin.formats.toml import read_toml

pytestmark = pytest.mark.usefixtures("no_hang")  # a FIFO must not block a test




def listing(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and not p.is_symlink()}


# --------------------------------------------------------------------------- output folders

def test_a_missing_or_empty_folder_is_accepted_and_nothing_is_written(tmp_path):
    assert output_folder(tmp_path / "new") == tmp_path / "new"
    assert not (tmp_path / "new").exists()
    (tmp_path / "empty").mkdir()
    assert output_folder(tmp_path / "empty") == tmp_path / "empty"
    assert list((tmp_path / "empty").iterdir()) == []


def test_a_folder_of_other_files_is_refused_and_left_alone(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "data.csv").write_text("1,2")
    before = listing(tmp_path)
    for call in (lambda: output_folder(tmp_path), lambda: claim_output_folder(tmp_path, "x")):
        with pytest.raises(PathError) as info:
            call()
        message = str(info.value)
        assert "\n" not in message and str(tmp_path) in message
        assert "not a foldfin output" in message and MARKER in message
    assert listing(tmp_path) == before
    assert not (tmp_path / MARKER).exists()


def test_a_file_as_the_folder_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(PathError, match="exists and is not a directory"):
        output_folder(tmp_path / "f", option="--out")


def test_claiming_writes_the_marker_naming_the_command_and_reuse_is_accepted(tmp_path):
    out = claim_output_folder(tmp_path / "out", "simulate")
    assert "foldfin simulate" in (out / MARKER).read_text()
    (out / "summary.json").write_text("{}")
    assert claim_output_folder(out, "simulate") == out  # reused
    assert "foldfin simulate" in (out / MARKER).read_text()


def test_a_link_inside_an_output_folder_is_refused_and_its_target_untouched(tmp_path):
    out = claim_output_folder(tmp_path / "out", "simulate")
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    (out / "summary.json").symlink_to(target)
    with pytest.raises(PathError, match="symbolic link") as info:
        output_folder(out)
    assert "summary.json" in str(info.value)
    (out / "summary.json").unlink()
    (out / "data").mkdir()
    (out / "data" / "runs.csv").symlink_to(target)  # deeper in the tree, too
    with pytest.raises(PathError, match="symbolic link"):
        output_folder(out)
    assert target.read_text() == "keep me"


def test_a_pipe_inside_an_output_folder_is_refused(tmp_path):
    out = claim_output_folder(tmp_path / "out", "simulate")
    os.mkfifo(out / "summary.json")
    with pytest.raises(PathError, match="pipe") as info:
        output_folder(out)
    assert "summary.json" in str(info.value)


def test_names_a_command_checks_itself_mark_a_folder_as_its_own(tmp_path):
    (tmp_path / "sweep.sqlite").write_text("an older sweep's store")
    (tmp_path / "sweep.sqlite-wal").symlink_to(tmp_path / "elsewhere")
    with pytest.raises(PathError):
        output_folder(tmp_path)
    assert output_folder(tmp_path, own=("sweep.sqlite",)) == tmp_path


# --------------------------------------------------------------------------- atomic writes

def test_an_atomic_write_writes_the_bytes_and_leaves_no_temporary(tmp_path):
    write_text_atomic(tmp_path / "a.txt", "héllo\n")
    write_bytes_atomic(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "a.txt").read_text(encoding="utf-8") == "héllo\n"
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    write_text_atomic(tmp_path / "a.txt", "again")  # replaces
    assert (tmp_path / "a.txt").read_text() == "again"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.bin"]


def test_an_atomic_write_refuses_a_link_and_leaves_its_target(tmp_path):
    target = tmp_path / "outside" / "passwd"
    target.parent.mkdir()
    target.write_text("root:x:0:0")
    (tmp_path / "out").mkdir()
    link = tmp_path / "out" / "summary.json"
    link.symlink_to(target)
    for write in (lambda: write_text_atomic(link, "{}"),
                  lambda: write_bytes_atomic(link, b"{}")):
        with pytest.raises(PathError, match="symbolic link"):
            write()
    with pytest.raises(PathError, match="symbolic link"), atomic_path(link):
        pass
    assert target.read_text() == "root:x:0:0"
    assert link.is_symlink()
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["summary.json"]


def test_an_atomic_write_refuses_a_fifo_without_opening_it(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(PathError, match="pipe"):
        write_text_atomic(fifo, "x")


@pytest.mark.parametrize("existing", [True, False])
def test_an_interrupted_write_leaves_no_partial_file(tmp_path, monkeypatch, existing):
    path = tmp_path / "timeseries.csv"
    if existing:
        path.write_text("the previous, complete file\n")

    def interrupted(fd):
        raise KeyboardInterrupt  # a Ctrl-C (or a full disk) after part of the data

    monkeypatch.setattr(paths.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_text_atomic(path, "t,X\n" * 100_000)
    names = sorted(p.name for p in tmp_path.iterdir())
    if existing:
        assert names == ["timeseries.csv"]
        assert path.read_text() == "the previous, complete file\n"
    else:
        assert names == []


def test_atomic_path_renames_on_success_and_removes_on_failure(tmp_path):
    path = tmp_path / "run.gif"
    with atomic_path(path) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".gif" and tmp != path
        tmp.write_bytes(b"GIF89a")
    assert path.read_bytes() == b"GIF89a"
    with pytest.raises(RuntimeError), atomic_path(path) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("the writer failed")
    assert path.read_bytes() == b"GIF89a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.gif"]


# --------------------------------------------------------------------------- inputs

def test_regular_input_accepts_a_file_and_a_link_to_one(tmp_path):
    (tmp_path / "a.csv").write_text("t,x\n")
    (tmp_path / "b.csv").symlink_to(tmp_path / "a.csv")
    assert regular_input(tmp_path / "a.csv") == tmp_path / "a.csv"
    assert regular_input(tmp_path / "b.csv") == tmp_path / "b.csv"


def test_regular_input_refuses_what_is_not_a_regular_file(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    cases = {fifo: "pipe", Path("/dev/null"): "device", tmp_path: "directory",
             tmp_path / "missing.csv": "not found"}
    for path, word in cases.items():
        with pytest.raises(PathError) as info:
            regular_input(path, "data file")
        message = str(info.value)
        assert "\n" not in message and str(path) in message and word in message, message


def test_read_toml_refuses_a_fifo_a_device_and_a_folder_without_hanging(tmp_path):
    fifo = tmp_path / "fit.toml"
    os.mkfifo(fifo)
    for path, word in ((fifo, "pipe"), (Path("/dev/null"), "device"),
                       (tmp_path, "directory")):
        with pytest.raises(ValueError, match=word) as info:
            read_toml(path)
        assert str(path) in str(info.value)
    with pytest.raises(FileNotFoundError):  # a missing file: unchanged
        read_toml(tmp_path / "missing.toml")


@pytest.mark.skipif(not Path("/etc/passwd").is_file(), reason="no /etc/passwd")
def test_read_toml_never_echoes_a_file_that_is_not_toml(tmp_path):
    (tmp_path / "config.toml").symlink_to("/etc/passwd")
    with pytest.raises(ValueError, match="malformed TOML") as info:
        read_toml(tmp_path / "config.toml")
    message = str(info.value)
    assert "\n" not in message
    said = message.replace(str(tmp_path / "config.toml"), "PATH")  # the path holds "root"
    first = Path("/etc/passwd").read_text().split(":")[0]
    assert said.startswith("PATH: ") and f"{first}" not in said, message


def test_an_atomic_write_gets_the_permissions_of_a_plain_write(tmp_path):
    # mkstemp makes 0o600 files: an output must be as readable as open(path, "w") makes it
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "a.txt", "x")
        plain = tmp_path / "b.txt"
        plain.write_text("x")
        mode = stat.S_IMODE((tmp_path / "a.txt").stat().st_mode)
        assert mode == stat.S_IMODE(plain.stat().st_mode) == 0o644
        os.umask(0o077)
        write_text_atomic(tmp_path / "c.txt", "x")
        assert stat.S_IMODE((tmp_path / "c.txt").stat().st_mode) == 0o600
    finally:
        os.umask(old)
