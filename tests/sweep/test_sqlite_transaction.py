"""``sweep.sqlite.transaction`` and ``log_result``: the one write transaction of every store."""

from __future__ import annotations

import pytest

from foldfin.sweep import sqlite as db


def _store(tmp_path):
    conn = db.connect(tmp_path / "s.sqlite")
    conn.execute("CREATE TABLE runs (run_id INTEGER PRIMARY KEY, n_recorded INTEGER)")
    conn.execute("CREATE TABLE log (id INTEGER PRIMARY KEY AUTOINCREMENT, run_id INTEGER, "
                 "key TEXT, status TEXT, wall_s REAL, worker TEXT, finished_at TEXT)")
    conn.execute("INSERT INTO runs VALUES (1, 0)")
    return conn


def test_a_committed_result_adds_its_log_row_and_counts_once(tmp_path):
    conn = _store(tmp_path)
    with db.transaction(conn):
        db.log_result(conn, 1, "k1", "ok", 0.5, "w0", "now")
    assert conn.execute("SELECT run_id, key, status, wall_s, worker FROM log").fetchall() == [
        (1, "k1", "ok", 0.5, "w0")]
    assert conn.execute("SELECT n_recorded FROM runs").fetchone() == (1,)


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_an_exception_inside_rolls_the_whole_transaction_back(tmp_path, error):
    # An interrupt is a BaseException: a Ctrl-C between the two statements must not leave a
    # log row whose run count was never incremented.
    conn = _store(tmp_path)
    with pytest.raises(error), db.transaction(conn):
        conn.execute("INSERT INTO log (run_id, key, status, finished_at) "
                     "VALUES (1, 'k', 'ok', 'now')")
        raise error
    assert conn.execute("SELECT COUNT(*) FROM log").fetchone() == (0,)
    assert not conn.in_transaction
