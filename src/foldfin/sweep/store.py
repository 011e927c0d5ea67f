"""The store of a sweep: one SQLite file that holds the definition and every result.

Why SQLite: it is one ordinary file that any tool opens (``sqlite3 sweep.sqlite "select *
from sweep"``, pandas, DBeaver, ...); each result is committed in its own ACID transaction,
so a process killed at any instant (SIGKILL, power loss aside) leaves the file holding
exactly the results committed before it, never a torn row or a half-written file, which an
append-only Parquet folder or a rewritten CSV cannot promise without extra machinery; the
point key is a PRIMARY KEY, so no point can be stored twice; and REAL columns are 8-byte
IEEE doubles, so results read back bitwise. WAL journal mode lets readers (a notebook, the
tests) look at a store while a sweep writes it. Only the process that runs the sweep writes.
The file mechanism (checked read-only before it is written, created whole, locked) is
:mod:`foldfin.sweep.sqlite`'s, shared with the design store.

Schema (``docs/sweeps.md``):

* ``meta(key, value)``: ``schema_version``, ``definition_hash``, ``definition`` (JSON),
  ``foldfin_version``, ``created_at``.
* ``points(idx, key, <swept keys>...)``: every point of the sweep, written when the store is
  created; ``key`` is the canonical JSON of the point's swept values.
* ``results(key, status, message, <metrics>..., wall_s, attempts, worker, finished_at,
  run_id)``: one row per finished point (the latest attempt).
* ``runs(run_id, ...)``: one row per invocation; ``log(id, run_id, key, status, wall_s,
  worker, finished_at)``: one row per result recorded, i.e. per computation.
* view ``sweep``: points joined with their results, in point order.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from foldfin.sweep import sqlite as db
from foldfin.sweep.spec import Point, Sweep
from foldfin.sweep.sqlite import DEPTH_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS
from foldfin.version import __version__

__all__ = ["METRIC_COLUMNS", "RUN_COLUMNS", "SCHEMA_VERSION", "SweepStore", "read_definition"]

SCHEMA_VERSION = 1

WHAT = "sweep store"

_RESULT_EXTRA = {"wall_s": "REAL", "attempts": "INTEGER NOT NULL", "worker": "TEXT",
                 "finished_at": "TEXT NOT NULL", "run_id": "INTEGER"}

_TABLES = {"meta": "table", "points": "table", "results": "table", "runs": "table",
           "log": "table", "sweep": "view"}
"""Every schema object of a store (:meth:`SweepStore._create`), by type."""

_q = db.quote


def _inspect(path: Path, conn: sqlite3.Connection) -> dict[str, str]:
    return db.inspect(path, conn, tables=_TABLES, schema_version=SCHEMA_VERSION,
                      required_meta=("definition_hash", "definition"), what=WHAT)


def _check_definition(path: Path, meta: dict[str, str], sweep: Sweep) -> None:
    stored = meta["definition_hash"]
    if stored != sweep.definition_hash:
        raise db.refuse(path, f"the store was written by a different sweep definition (hash "
                              f"{stored[:12]}, this sweep {sweep.definition_hash[:12]}); use "
                              "another output directory or delete the store")


def _check_points(path: Path, conn: sqlite3.Connection, sweep: Sweep) -> None:
    """Refuse a store whose ``points`` table is not its definition's points, index for index
    (a row deleted or edited by hand), or whose ``results`` hold a key of no point: a
    result would then be recorded against no point (SQLite's foreign key) or read back for
    the wrong one."""
    try:
        stored = conn.execute("SELECT idx, key FROM points ORDER BY idx").fetchall()
        orphans = conn.execute("SELECT COUNT(*) FROM results WHERE key NOT IN "
                               "(SELECT key FROM points)").fetchone()[0]
    except sqlite3.DatabaseError as exc:
        if db.is_busy(exc):
            raise db.locked(path, WHAT) from None
        raise db.refuse(path, f"a damaged {WHAT} ({exc})") from None
    expected = [(p.index, p.key) for p in sweep.points]
    if stored != expected:
        have = dict(stored)
        wrong = [i for i, key in expected if have.get(i) != key]
        first = f"point {wrong[0]}" if wrong else f"{len(stored) - len(expected)} extra row(s)"
        raise db.refuse(path, f"a damaged {WHAT}: its points table holds {len(stored)} row(s), "
                              f"its definition {len(expected)} points ({len(wrong)} missing or "
                              f"changed, the first {first}); restore the file, or delete it to "
                              "run the sweep afresh")
    if orphans:
        raise db.refuse(path, f"a damaged {WHAT}: {orphans} result(s) of no point of its "
                              "points table; restore the file, or delete it to run the sweep "
                              "afresh")


def read_definition(path: str | Path) -> tuple[dict[str, Any], str]:
    """``(definition document, definition hash)`` stored in the store ``path``; reads only
    (the file is opened read-only), a ValueError for anything that is not a foldfin store."""
    path = Path(path)
    target = db.target(path, must_exist=True, what=WHAT)
    assert target is not None
    conn = db.open_read_only(target, WHAT)
    try:
        meta = _inspect(path, conn)
    finally:
        conn.close()
    try:
        definition = json.loads(meta["definition"])
    except ValueError:
        raise db.refuse(path, "a damaged sweep store (its definition is not JSON)") from None
    if not isinstance(definition, dict):
        raise db.refuse(path, "a damaged sweep store (its definition is not a table)")
    return definition, meta["definition_hash"]


class SweepStore(db.StoreFile):
    """The SQLite store of ``sweep`` at ``path`` (``None``: in memory), created if absent.

    An existing file is first opened read-only and checked to be a whole foldfin store of
    this schema and of this very sweep definition; anything else (garbage, a truncated
    store, another program's database, an empty file, a directory, a FIFO, a link out of
    its folder, a store of another definition, one whose points table is not the
    definition's, a point deleted by hand) raises ValueError (one line, naming the file and
    the problem) and is left byte-identical. Only then is it opened for writing (WAL
    journal; columns a later foldfin added are added). With ``readonly``, it is never
    opened for writing: nothing is created, switched or added (what
    :func:`foldfin.sweep.run.load_results` uses). A new store is built in a temporary file
    of the same folder and linked into place whole, so that no process killed while
    creating it leaves a half-made store behind.

    Every :meth:`record` is one transaction. With ``exclusive`` (what
    :func:`foldfin.sweep.run.run_sweep` asks for), the store is also locked (``flock``,
    POSIX) against a second sweep running on it at the same time, which would compute its
    points twice; the lock goes with the process, however it ends.
    """

    def __init__(self, path: str | Path | None, sweep: Sweep, *, exclusive: bool = False,
                 readonly: bool = False) -> None:
        self.path = Path(path) if path is not None else None
        self.sweep = sweep
        self.readonly = readonly
        self.lock_fd: int | None = None
        if self.path is None:
            if readonly:
                raise ValueError("a read-only sweep store needs a file")
            self.conn = db.connect(":memory:", WHAT)
            self._create_in(self.conn)
            return
        target = db.target(self.path, must_exist=readonly, what=WHAT)
        if target is None:
            target = db.create_whole(self.path, self._create_in, WHAT)
        conn = db.open_read_only(target, WHAT)
        try:
            meta = _inspect(self.path, conn)
            _check_definition(self.path, meta, sweep)
            _check_points(self.path, conn, sweep)
        except BaseException:
            conn.close()
            raise
        if not readonly:  # now known to be ours: open it for writing
            conn.close()
            conn = db.connect(target, WHAT)
        self.conn = conn
        try:
            if not readonly:
                self._upgrade()
            if exclusive:
                self._lock()
        except BaseException:
            self.close()
            raise

    def _lock(self) -> None:
        self.lock_fd = db.lock(self.path, "another sweep is running on this store; wait for "
                                          "it to finish or stop it")

    def _create_in(self, conn: sqlite3.Connection) -> None:
        self.conn = conn
        with db.transaction(conn):
            self._create()

    def _upgrade(self) -> None:
        """Add the ``results`` columns a later foldfin added (only when writing); the
        definition is checked again inside the transaction, against a file swapped since."""
        conn = self.conn
        with db.transaction(conn):
            meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
            _check_definition(self.path, meta, self.sweep)
            have = self._columns()
            for name, kind in {**METRIC_COLUMNS, **DEPTH_COLUMNS, **RUN_COLUMNS}.items():
                if name not in have:
                    conn.execute(f"ALTER TABLE results ADD COLUMN {_q(name)} {kind}")

    def _columns(self) -> set[str]:
        return {row[1] for row in self.conn.execute("PRAGMA table_info(results)")}

    def _create(self) -> None:
        conn, sweep = self.conn, self.sweep
        swept = "".join(f", {_q(k)}" for k in sweep.keys)
        conn.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        conn.execute(f"CREATE TABLE points (idx INTEGER PRIMARY KEY, key TEXT NOT NULL "
                     f"UNIQUE{swept})")
        metric_cols = ", ".join(f"{_q(n)} {t}" for n, t in {**METRIC_COLUMNS,
                                                             **DEPTH_COLUMNS}.items()
                                if n not in ("status", "message"))
        extra = ", ".join(f"{_q(n)} {t}" for n, t in {**_RESULT_EXTRA, **RUN_COLUMNS}.items())
        conn.execute("CREATE TABLE results (key TEXT PRIMARY KEY REFERENCES points(key), "
                     f"status TEXT NOT NULL, message TEXT NOT NULL, {metric_cols}, {extra})")
        conn.execute("CREATE TABLE runs (run_id INTEGER PRIMARY KEY AUTOINCREMENT, "
                     "started_at TEXT NOT NULL, finished_at TEXT, foldfin_version TEXT, "
                     "workers INTEGER, scheduler TEXT, retry_failed INTEGER, "
                     "n_pending INTEGER, n_recorded INTEGER)")
        conn.execute("CREATE TABLE log (id INTEGER PRIMARY KEY AUTOINCREMENT, run_id INTEGER, "
                     "key TEXT NOT NULL, status TEXT NOT NULL, wall_s REAL, worker TEXT, "
                     "finished_at TEXT NOT NULL)")
        cols = ", ".join(["p.idx AS point"] + [f"p.{_q(k)}" for k in sweep.keys]
                         + ["r.status", "r.message"]
                         + [f"r.{_q(n)}" for n in METRIC_COLUMNS if n not in
                            ("status", "message")]
                         + [f"r.{_q(n)}" for n in DEPTH_COLUMNS]
                         + [f"r.{_q(n)}" for n in _RESULT_EXTRA])
        conn.execute(f"CREATE VIEW sweep AS SELECT {cols} FROM points p "
                     "LEFT JOIN results r ON r.key = p.key ORDER BY p.idx")
        meta = {"schema_version": str(SCHEMA_VERSION),
                "definition_hash": sweep.definition_hash,
                "definition": json.dumps(sweep.to_dict(), allow_nan=False),  # grid order kept
                "foldfin_version": __version__, "created_at": db.now()}
        conn.executemany("INSERT INTO meta VALUES (?, ?)", meta.items())
        marks = ", ".join("?" * (2 + len(sweep.keys)))
        conn.executemany(f"INSERT INTO points VALUES ({marks})",
                         ([p.index, p.key, *(p.values[k] for k in sweep.keys)]
                          for p in sweep.points))

    # ------------------------------------------------------------------ runs
    def statuses(self) -> dict[str, str]:
        """Point key -> status of every recorded result."""
        return dict(self.conn.execute("SELECT key, status FROM results").fetchall())

    def pending(self, retry_failed: bool = False) -> list[Point]:
        """The points without a result (and, with ``retry_failed``, those that failed)."""
        done = self.statuses()
        return [p for p in self.sweep.points if p.key not in done
                or (retry_failed and done[p.key] == "failed")]

    def begin_run(self, *, workers: int | None, scheduler: str | None, retry_failed: bool,
                  n_pending: int) -> int:
        """Log the start of an invocation; returns its ``run_id``."""
        cur = self.conn.execute(
            "INSERT INTO runs (started_at, foldfin_version, workers, scheduler, retry_failed, "
            "n_pending, n_recorded) VALUES (?, ?, ?, ?, ?, ?, 0)",
            (db.now(), __version__, workers, scheduler, int(retry_failed), n_pending))
        return int(cur.lastrowid)

    def end_run(self, run_id: int) -> None:
        """Log the end of an invocation."""
        self.conn.execute("UPDATE runs SET finished_at = ? WHERE run_id = ?", (db.now(), run_id))

    def record(self, point: Point, outcome: dict[str, Any], run_id: int) -> None:
        """Store the outcome of ``point`` (see :func:`foldfin.sweep.task.run_point`) in one
        transaction: its ``results`` row (replacing an earlier attempt) and a ``log`` row."""
        metrics = outcome.get("metrics") or {}
        row: dict[str, Any] = {n: metrics.get(n) for n in {**METRIC_COLUMNS, **DEPTH_COLUMNS}}
        row["status"] = outcome["status"]
        row["message"] = outcome.get("message") or ""
        row.update({n: outcome.get(n) for n in RUN_COLUMNS})
        now = db.now()
        row.update(key=point.key, wall_s=outcome.get("wall_s"), attempts=1,
                   worker=outcome.get("worker"), finished_at=now, run_id=run_id)
        names = list(row)
        cols = ", ".join(_q(n) for n in names)
        marks = ", ".join("?" * len(names))
        update = ", ".join(f"{_q(n)} = excluded.{_q(n)}" for n in names
                           if n not in ("key", "attempts"))
        with db.transaction(self.conn) as conn:
            conn.execute(f"INSERT INTO results ({cols}) VALUES ({marks}) ON CONFLICT(key) DO "
                         f"UPDATE SET {update}, attempts = results.attempts + 1",
                         [row[n] for n in names])
            db.log_result(conn, run_id, point.key, row["status"], row["wall_s"], row["worker"],
                          now)

    # ------------------------------------------------------------------ reading
    def rows(self) -> tuple[list[str], list[tuple[Any, ...]]]:
        """``(column names, rows)`` of the recorded results, in point order."""
        cur = self.conn.execute("SELECT * FROM sweep WHERE status IS NOT NULL")
        return [d[0] for d in cur.description], cur.fetchall()

    def outcomes(self) -> dict[str, dict[str, Any]]:
        """Point key -> the recorded outcome, in :func:`foldfin.sweep.task.run_point`'s form
        (``status``, ``message``, ``metrics``, ``run_status``, ``run_message``, ``wall_s``,
        ``worker``); the metrics read back bitwise (REAL columns are IEEE doubles)."""
        names = [n for n in METRIC_COLUMNS if n not in ("status", "message")]
        cols = ["key", "status", "message", *names, *DEPTH_COLUMNS, *RUN_COLUMNS, "wall_s",
                "worker"]
        out: dict[str, dict[str, Any]] = {}
        have = self._columns()  # a store read-only from an older foldfin lacks some
        query = "SELECT " + ", ".join(_q(c) if c in have else f"NULL AS {_q(c)}"
                                      for c in cols) + " FROM results"
        six_dof = {p.key for p in self.sweep.points if p.six_dof}
        for row in self.conn.execute(query):
            values = dict(zip(cols, row))
            metrics = None
            if any(values[n] is not None for n in names):
                metrics = {n: values[n] for n in METRIC_COLUMNS}  # Metrics' field order
                if values["key"] in six_dof:  # a six-DOF run's (SpatialMetrics.to_dict)
                    metrics.update({n: values[n] for n in DEPTH_COLUMNS})
            out[values["key"]] = {"status": values["status"], "message": values["message"],
                                  "metrics": metrics, "run_status": values["run_status"],
                                  "run_message": values["run_message"],
                                  "wall_s": values["wall_s"], "worker": values["worker"]}
        return out

    def log(self, run_id: int | None = None) -> list[tuple[Any, ...]]:
        """``(run_id, key, status)`` of every recorded computation (of ``run_id`` if given)."""
        sql = "SELECT run_id, key, status FROM log"
        args: Iterable[Any] = ()
        if run_id is not None:
            sql, args = sql + " WHERE run_id = ?", (run_id,)
        return self.conn.execute(sql + " ORDER BY id", tuple(args)).fetchall()

