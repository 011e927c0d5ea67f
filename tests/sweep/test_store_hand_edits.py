"""A store edited or held by another program: refused in one line, before anything runs.

A point deleted (or changed) by hand in the ``points`` table, or a result of no point, would
make the next result fail SQLite's foreign key mid-run, or read back for the wrong point:
the store is refused when it is opened, by the library and the command, and left
byte-identical. A store another program holds locked for writing is waited for
:data:`foldfin.sweep.sqlite.BUSY_TIMEOUT_S` (a few seconds), then refused naming it; this
holds for every store, the design store included, because the check is in the connection
every store opens.
"""

from __future__ import annotations

import sqlite3
import textwrap
import time
from pathlib import Path

import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli.sweep import STORE_NAME, register
from foldfin.sweep import Sweep, SweepStore, load_results, run_sweep
from foldfin.sweep import sqlite as db
from foldfin.sweep.evaluations import EvaluationStore

register(cli.app)  # idempotent

SWEEP_TOML = """
name = "edits"
[fixed]
run.duration = 4.0
run.sample_rate = 50.0
[grid]
drive.frequency = [1.5, 2.0, 2.5]
"""

FAILED = {"status": "failed", "message": "recorded by the test", "metrics": None,
          "wall_s": 0.0, "worker": "test"}


def _store(tmp_path: Path) -> tuple[Path, Sweep, Path]:
    """A sweep file, its sweep and a store under ``out/`` holding a result for point 0."""
    sweep_file = tmp_path / "edits.toml"
    sweep_file.write_text(textwrap.dedent(SWEEP_TOML))
    sweep = Sweep.from_toml(sweep_file)
    out = tmp_path / "out"
    out.mkdir()
    store = out / STORE_NAME
    with SweepStore(store, sweep) as s:
        s.record(sweep.points[0], FAILED, s.begin_run(workers=1, scheduler=None,
                                                      retry_failed=False, n_pending=3))
    return sweep_file, sweep, store


def _edit(store: Path, sql: str) -> bytes:
    """Run ``sql`` as another program would (foreign keys off, SQLite's default); returns
    the file's bytes afterwards."""
    conn = sqlite3.connect(store)
    conn.execute(sql)
    conn.commit()
    conn.close()
    return store.read_bytes()


def sweep_cli(*args) -> object:
    return CliRunner().invoke(cli.app, ["sweep", *map(str, args)], prog_name="foldfin")


@pytest.mark.parametrize("sql, needle", [
    ("DELETE FROM points WHERE idx = 1", "1 missing or changed, the first point 1"),
    ("UPDATE points SET key = 'x' WHERE idx = 2", "the first point 2"),
    ("INSERT INTO points (idx, key) VALUES (7, 'extra')", "holds 4 row(s)"),
    ("UPDATE results SET key = 'gone'", "1 result(s) of no point"),
])
def test_a_store_edited_by_hand_is_refused_by_name_and_left_as_it_is(tmp_path, sql, needle):
    sweep_file, sweep, store = _store(tmp_path)
    before = _edit(store, sql)
    for opens in (lambda: SweepStore(store, sweep), lambda: load_results(store),
                  lambda: run_sweep(sweep, store, workers=1, progress=False)):
        with pytest.raises(ValueError, match="a damaged sweep store") as info:
            opens()
        assert str(store) in str(info.value) and needle in str(info.value)
    result = sweep_cli(sweep_file, "--out", store.parent, "--workers", 1, "--no-progress")
    assert_refused(result, str(store), "a damaged sweep store", needle)
    assert store.read_bytes() == before
    # nothing but the store (and SQLite's own -wal/-shm beside a WAL file it read)
    assert {p.name for p in store.parent.iterdir()} <= {STORE_NAME, f"{STORE_NAME}-wal",
                                                        f"{STORE_NAME}-shm"}


@pytest.fixture
def held(monkeypatch):
    """Hold a store's write lock from another connection (a SQLite shell's ``BEGIN
    EXCLUSIVE``), with the busy timeout cut to 0.2 s so the test waits little."""
    monkeypatch.setattr(db, "BUSY_TIMEOUT_S", 0.2)
    conns = []

    def hold(path: Path) -> None:
        conn = sqlite3.connect(path, isolation_level=None)
        conn.execute("BEGIN EXCLUSIVE")
        conns.append(conn)

    yield hold
    for conn in conns:
        conn.execute("ROLLBACK")
        conn.close()


def test_the_busy_timeout_is_a_few_seconds():
    assert 0 < db.BUSY_TIMEOUT_S <= 10


def test_a_sweep_store_locked_by_another_program_is_refused_not_waited_on(tmp_path, held):
    sweep_file, sweep, store = _store(tmp_path)
    before = store.read_bytes()
    held(store)
    started = time.monotonic()
    with pytest.raises(ValueError, match="locked by another program") as info:
        run_sweep(sweep, store, workers=1, progress=False)
    assert str(store) in str(info.value)
    result = sweep_cli(sweep_file, "--out", store.parent, "--workers", 1, "--no-progress")
    assert_refused(result, str(store), "the sweep store is locked by another program")
    # two opens at a 0.2 s timeout; 10 s leaves room for a loaded machine, far below a hang
    assert time.monotonic() - started < 10
    assert store.read_bytes() == before


def test_a_design_store_locked_by_another_program_is_refused(tmp_path, held):
    path = tmp_path / "design.sqlite"
    EvaluationStore(path, {"a": 1}, "h1").close()
    held(path)
    with pytest.raises(ValueError, match="the design store is locked by another program"):
        EvaluationStore(path, {"a": 1}, "h1")
