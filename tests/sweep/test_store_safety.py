"""A store that is not ours, or is damaged, is refused with one line and left untouched.

Every bad store below is given to :func:`run_sweep`, :func:`load_results` and the
``foldfin sweep`` command; each must refuse it with one line that names the file, and the
file's bytes must be the same afterwards (no WAL switch, no added column, no new tables).
A good store read by :func:`load_results` or :func:`read_definition` is not written either.
"""

from __future__ import annotations

import os
import random
import shutil
import sqlite3
import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli.sweep import STORE_NAME, register
from foldfin.sweep import Sweep, SweepStore, load_results, read_definition, run_sweep

register(cli.app)  # idempotent

SWEEP_TOML = """
name = "safety"
[fixed]
run.duration = 4.0
run.sample_rate = 50.0
[grid]
drive.frequency = [1.5, 2.0]
"""
OTHER_TOML = SWEEP_TOML.replace("[1.5, 2.0]", "[1.5, 2.25]")


def sweep_of(text: str, tmp: Path) -> Path:
    path = tmp / "sweep.toml"
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture(scope="module")
def real_store(tmp_path_factory) -> Path:
    """A whole store of SWEEP_TOML (its two points run)."""
    tmp = tmp_path_factory.mktemp("real")
    store = tmp / "real.sqlite"
    run_sweep(sweep_of(SWEEP_TOML, tmp), store, workers=1, progress=False)
    return store


@pytest.fixture(scope="module")
def other_store(tmp_path_factory) -> Path:
    """A whole store of another definition (one swept value differs)."""
    tmp = tmp_path_factory.mktemp("other")
    store = tmp / "other.sqlite"
    SweepStore(store, Sweep.from_toml(sweep_of(OTHER_TOML, tmp))).close()
    return store


def make_bad(kind: str, path: Path, real_store: Path, other_store: Path) -> str:
    """Put a bad store of ``kind`` at ``path``; return a word the refusal must hold."""
    if kind == "garbage":
        path.write_bytes(random.Random(8).randbytes(20_000))  # fixed seed: reproducible
        return "not a SQLite database"
    if kind == "truncated":
        data = real_store.read_bytes()
        # the first page (the schema) is whole, the pages of the tables are cut off
        path.write_bytes(data[: len(data) // 2])
        return "damaged"
    if kind == "foreign":
        with sqlite3.connect(path) as conn:  # a rollback-journal database of another program
            conn.execute("CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)")
            conn.execute("INSERT INTO notes (text) VALUES ('mine')")
        conn.close()
        return "not a foldfin sweep store"
    if kind == "other-definition":
        shutil.copy(other_store, path)
        return "different sweep definition"
    if kind == "future-schema":  # a store of a later foldfin's schema: not read as ours
        shutil.copy(real_store, path)
        with sqlite3.connect(path) as conn:
            conn.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
        conn.close()
        return "schema version 99"
    if kind == "empty-sqlite":  # a SQLite database with no table at all
        sqlite3.connect(path).execute("PRAGMA user_version = 7").connection.close()
        return "an empty SQLite database"
    if kind == "empty":
        path.write_bytes(b"")
        return "empty file"
    if kind == "directory":
        path.mkdir()
        (path / "inside.txt").write_text("kept")
        return "is a directory"
    if kind == "fifo":
        os.mkfifo(path)  # SQLite would block opening it: it must be refused before
        return "not a regular file"
    if kind == "link-outside":
        outside = path.parent.parent / f"outside-{path.parent.name}.sqlite"
        shutil.copy(real_store, outside)
        path.symlink_to(outside)
        return "outside its folder"
    raise AssertionError(kind)


def snapshot(path: Path) -> object:
    """What must not change: the bytes of a file, the listing and bytes of a folder, the
    kind and target of a link or FIFO."""
    if path.is_symlink():
        return ("link", os.readlink(path), Path(os.path.realpath(path)).read_bytes())
    if path.is_dir():
        return sorted((p.name, p.read_bytes()) for p in path.iterdir())
    if path.is_fifo():
        return "fifo"
    return path.read_bytes()


def assert_one_line(message: str, path: Path, word: str) -> None:
    assert "\n" not in message, message
    assert str(path) in message, message
    assert word in message, (word, message)


KINDS = ["garbage", "truncated", "foreign", "future-schema", "other-definition", "empty-sqlite",
         "empty", "directory", "fifo", "link-outside"]
# load_results reads the definition the store holds: another sweep's store is readable
READ_KINDS = [k for k in KINDS if k != "other-definition"]


@pytest.mark.parametrize("kind", KINDS)
def test_run_sweep_refuses_a_bad_store_and_leaves_it_unchanged(tmp_path, kind, real_store,
                                                               other_store, monkeypatch):
    calls = []
    monkeypatch.setattr("foldfin.sweep.task.run_point", lambda c: calls.append(c))
    store = tmp_path / "store.sqlite"
    word = make_bad(kind, store, real_store, other_store)
    before = snapshot(store)
    with pytest.raises(ValueError) as info:
        run_sweep(sweep_of(SWEEP_TOML, tmp_path), store, workers=1, progress=False)
    assert_one_line(str(info.value), store, word)
    assert snapshot(store) == before
    assert calls == []


@pytest.mark.parametrize("kind", READ_KINDS)
def test_load_results_refuses_a_bad_store_and_leaves_it_unchanged(tmp_path, kind,
                                                                  real_store, other_store):
    store = tmp_path / "store.sqlite"
    word = make_bad(kind, store, real_store, other_store)
    before = snapshot(store)
    for read in (load_results, read_definition):
        with pytest.raises(ValueError) as info:
            read(store)
        assert_one_line(str(info.value), store, word)
        assert snapshot(store) == before


@pytest.mark.parametrize("kind", KINDS)
def test_the_sweep_command_refuses_a_bad_store_with_one_line(tmp_path, kind, real_store,
                                                             other_store):
    out = tmp_path / "out"
    out.mkdir()
    store = out / STORE_NAME
    word = make_bad(kind, store, real_store, other_store)
    before = snapshot(store)
    result = CliRunner().invoke(cli.app, ["sweep", str(sweep_of(SWEEP_TOML, tmp_path)),
                                          "--out", str(out), "--workers", "1", "--no-progress"],
                                prog_name="foldfin")
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert_one_line(lines[0], store, word)
    assert snapshot(store) == before
    assert not (out / "results.csv").exists()


def test_reading_a_store_of_an_older_foldfin_writes_nothing(tmp_path):
    # the fixture store lacks the run_status/run_message columns: reading must not add them
    # (only a sweep that resumes it, opening it for writing, does)
    old = Path(__file__).with_name("data") / "store_0.1.0_a325358.sqlite"
    store = tmp_path / "old.sqlite"
    shutil.copy(old, store)
    before = store.read_bytes()
    definition, digest = read_definition(store)
    table = load_results(store).table
    with SweepStore(store, Sweep.from_dict(definition), readonly=True) as db:
        outcomes = db.outcomes()
    assert len(table) == 2 and len(outcomes) == 2
    assert all(o["run_status"] is None for o in outcomes.values())  # absent: read as empty
    assert store.read_bytes() == before
    with sqlite3.connect(f"file:{store}?mode=ro", uri=True) as conn:
        columns = {row[1] for row in conn.execute("PRAGMA table_info(results)")}
    conn.close()
    assert "run_status" not in columns


def test_a_good_store_is_not_written_by_reading_it(tmp_path, real_store):
    store = tmp_path / "copy.sqlite"
    shutil.copy(real_store, store)
    before = store.read_bytes()
    assert len(load_results(store).table) == 2
    read_definition(store)
    assert store.read_bytes() == before


def test_a_link_to_a_store_in_its_own_folder_is_followed(tmp_path, real_store):
    # only a link out of its folder is refused: one beside it is the file itself
    shutil.copy(real_store, tmp_path / "real.sqlite")
    link = tmp_path / "latest.sqlite"
    link.symlink_to("real.sqlite")
    assert len(load_results(link).table) == 2
    resumed = run_sweep(sweep_of(SWEEP_TOML, tmp_path), link, workers=1, progress=False)
    assert resumed.n_computed == 0 and resumed.n_skipped == 2


def test_a_new_store_appears_whole_and_leaves_no_temporary_file(tmp_path):
    store = tmp_path / "new.sqlite"
    SweepStore(store, Sweep.from_toml(sweep_of(SWEEP_TOML, tmp_path))).close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.sqlite", "sweep.toml"]
    definition, _ = read_definition(store)
    assert definition["name"] == "safety"
