"""The store of a sweep: one SQLite file that holds the definition and every result.

Why SQLite: it is one ordinary file that any tool opens (``sqlite3 sweep.sqlite "select *
from sweep"``, pandas, DBeaver, ...); each result is committed in its own ACID transaction,
so a process killed at any instant (SIGKILL, power loss aside) leaves the file holding
exactly the results committed before it, never a torn row or a half-written file, which an
append-only Parquet folder or a rewritten CSV cannot promise without extra machinery; the
point key is a PRIMARY KEY, so no point can be stored twice; and REAL columns are 8-byte
IEEE doubles, so results read back bitwise. WAL journal mode lets readers (a notebook, the
tests) look at a store while a sweep writes it. Only the process that runs the sweep writes.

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

import dataclasses
import datetime as _dt
import json
import os
import sqlite3
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any, Self

from foldfin.metrics import Metrics
from foldfin.sweep.spec import Point, Sweep
from foldfin.version import __version__

__all__ = ["METRIC_COLUMNS", "RUN_COLUMNS", "SCHEMA_VERSION", "SweepStore", "read_definition"]

SCHEMA_VERSION = 1


def _sql_type(annotation: str) -> str:
    if annotation.startswith("float"):
        return "REAL"
    if annotation.startswith("int"):
        return "INTEGER"
    return "TEXT"


METRIC_COLUMNS: dict[str, str] = {f.name: _sql_type(str(f.type))
                                  for f in dataclasses.fields(Metrics)}
"""Metric field -> SQL type of its column in ``results`` (``status``, ``message`` included)."""

_RESULT_EXTRA = {"wall_s": "REAL", "attempts": "INTEGER NOT NULL", "worker": "TEXT",
                 "finished_at": "TEXT NOT NULL", "run_id": "INTEGER"}

RUN_COLUMNS = {"run_status": "TEXT", "run_message": "TEXT"}
"""The simulation's own status and message of each result (added by foldfin 0.2; a store
written before has them added, empty, when it is opened)."""


def _q(name: str) -> str:
    """``name`` as a quoted SQL identifier."""
    return '"' + name.replace('"', '""') + '"'


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


def _connect(path: str | Path) -> sqlite3.Connection:
    """A connection for writing ``path`` (WAL journal); call only once :func:`_inspect` has
    found ``path`` a store (or for a file this process creates)."""
    conn = sqlite3.connect(str(path), isolation_level=None, timeout=30.0)
    try:
        if str(path) != ":memory:":
            conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")  # WAL + NORMAL: durable across crashes
        conn.execute("PRAGMA foreign_keys=ON")
    except sqlite3.DatabaseError as exc:
        conn.close()
        raise ValueError(f"{path}: not a foldfin sweep store ({exc})") from None
    return conn


_TABLES = {"meta": "table", "points": "table", "results": "table", "runs": "table",
           "log": "table", "sweep": "view"}
"""Every schema object of a store (:meth:`SweepStore._create`), by type."""


def _refuse(path: Path, problem: str) -> ValueError:
    return ValueError(f"{path}: {problem}")


def _target(path: Path, *, must_exist: bool) -> Path | None:
    """The file to open for the store ``path``, checked without opening it: a regular file
    (a symbolic link only to one in the same folder), or ``None`` where nothing is there
    yet (a ValueError with ``must_exist``). A FIFO, a device or a directory is refused
    before anything opens it: SQLite would block on a FIFO."""
    if path.is_symlink():
        target = path.resolve()
        if target.parent != path.parent.resolve():
            raise _refuse(path, f"is a symbolic link to {target}, outside its folder; "
                                "give the file itself")
    else:
        target = path
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        if must_exist or path.is_symlink():  # a dangling link: SQLite would create its target
            raise _refuse(path, "no such sweep store") from None
        return None
    except OSError as exc:
        raise _refuse(path, f"cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise _refuse(path, "is a directory, not a sweep store")
    if not stat.S_ISREG(mode):
        raise _refuse(path, "is not a regular file (a FIFO, socket or device), not a sweep "
                            "store")
    return target


def _read_only(path: Path) -> sqlite3.Connection:
    """A connection that cannot write ``path`` (``mode=ro``: no journal switch, no
    migration, the file's bytes stay as they are)."""
    try:
        return sqlite3.connect(path.resolve().as_uri() + "?mode=ro", uri=True,
                               isolation_level=None, timeout=30.0)
    except sqlite3.Error as exc:
        raise _refuse(path, f"cannot be opened as a sweep store ({exc})") from None


def _inspect(path: Path, conn: sqlite3.Connection) -> dict[str, str]:
    """The ``meta`` of the store ``path`` read through ``conn``, once it is found to be a
    whole foldfin store of this schema; a ValueError naming the problem otherwise."""
    if os.path.getsize(path) == 0:
        raise _refuse(path, "not a foldfin sweep store (an empty file)")
    try:
        objects = dict(conn.execute("SELECT name, type FROM sqlite_master").fetchall())
    except sqlite3.DatabaseError as exc:
        if getattr(exc, "sqlite_errorname", "") == "SQLITE_NOTADB":
            raise _refuse(path, "not a foldfin sweep store (not a SQLite database)") from None
        raise _refuse(path, f"a damaged sweep store ({exc})") from None
    if "meta" not in objects:
        what = (f"a SQLite database with other tables: {', '.join(sorted(objects)[:5])}"
                if objects else "an empty SQLite database")
        raise _refuse(path, f"not a foldfin sweep store ({what}, no meta table)")
    try:
        meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
        missing = [n for n, t in _TABLES.items() if objects.get(n) != t]
        if missing:
            raise _refuse(path, f"a damaged sweep store (missing {', '.join(missing)})")
        if meta.get("schema_version") != str(SCHEMA_VERSION):
            raise _refuse(path, f"store schema version {meta.get('schema_version')} is not "
                                f"{SCHEMA_VERSION}")
        for key in ("definition_hash", "definition"):
            if not meta.get(key):
                raise _refuse(path, f"a damaged sweep store (no {key} in its meta table)")
        check = conn.execute("PRAGMA quick_check").fetchall()
    except sqlite3.DatabaseError as exc:
        raise _refuse(path, f"a damaged sweep store ({exc})") from None
    if check != [("ok",)]:
        raise _refuse(path, f"a damaged sweep store (quick_check: {str(check[0][0])[:80]})")
    return meta


def _check_definition(path: Path, meta: dict[str, str], sweep: Sweep) -> None:
    stored = meta["definition_hash"]
    if stored != sweep.definition_hash:
        raise _refuse(path, f"the store was written by a different sweep definition (hash "
                            f"{stored[:12]}, this sweep {sweep.definition_hash[:12]}); use "
                            "another output directory or delete the store")


def read_definition(path: str | Path) -> tuple[dict[str, Any], str]:
    """``(definition document, definition hash)`` stored in the store ``path``; reads only
    (the file is opened read-only), a ValueError for anything that is not a foldfin store."""
    path = Path(path)
    target = _target(path, must_exist=True)
    assert target is not None
    conn = _read_only(target)
    try:
        meta = _inspect(path, conn)
    finally:
        conn.close()
    try:
        definition = json.loads(meta["definition"])
    except ValueError:
        raise _refuse(path, "a damaged sweep store (its definition is not JSON)") from None
    if not isinstance(definition, dict):
        raise _refuse(path, "a damaged sweep store (its definition is not a table)")
    return definition, meta["definition_hash"]


class SweepStore:
    """The SQLite store of ``sweep`` at ``path`` (``None``: in memory), created if absent.

    An existing file is first opened read-only and checked to be a whole foldfin store of
    this schema and of this very sweep definition; anything else (garbage, a truncated
    store, another program's database, an empty file, a directory, a FIFO, a link out of
    its folder, a store of another definition) raises ValueError (one line, naming the file
    and the problem) and is left byte-identical. Only then is it opened for writing (WAL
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
            self.conn = _connect(":memory:")
            self._create_in(self.conn)
            return
        target = _target(self.path, must_exist=readonly)
        if target is None:
            target = self._create_file(self.path)
        conn = _read_only(target)
        try:
            meta = _inspect(self.path, conn)
            _check_definition(self.path, meta, sweep)
        except BaseException:
            conn.close()
            raise
        if not readonly:  # now known to be ours: open it for writing
            conn.close()
            conn = _connect(target)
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
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no lock
            return
        # kept open until after the connection closes: closing another descriptor of the
        # file earlier would drop SQLite's own POSIX locks
        self.lock_fd = os.open(self.path, os.O_RDONLY | os.O_CLOEXEC)
        try:
            fcntl.flock(self.lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(f"{self.path}: another sweep is running on this store; wait for "
                             "it to finish or stop it") from None

    # ------------------------------------------------------------------ set-up
    def _create_file(self, path: Path) -> Path:
        """Build the store in a temporary file next to ``path`` and link it into place
        (never over a file that appeared meanwhile: that one is then inspected)."""
        fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".creating",
                                        dir=path.parent)
        os.close(fd)
        tmp = Path(tmp_name)
        try:
            conn = _connect(tmp)
            try:
                self._create_in(conn)
            finally:
                conn.close()  # the last connection: SQLite folds the WAL into the file
            try:
                os.link(tmp, path)
            except FileExistsError:
                pass
        finally:
            tmp.unlink(missing_ok=True)
            for side in ("-wal", "-shm"):
                Path(tmp_name + side).unlink(missing_ok=True)
        target = _target(path, must_exist=True)
        assert target is not None
        return target

    def _create_in(self, conn: sqlite3.Connection) -> None:
        self.conn = conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            self._create()
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise

    def _upgrade(self) -> None:
        """Add the ``results`` columns a later foldfin added (only when writing); the
        definition is checked again inside the transaction, against a file swapped since."""
        conn = self.conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
            _check_definition(self.path, meta, self.sweep)
            have = self._columns()
            for name, kind in {**METRIC_COLUMNS, **RUN_COLUMNS}.items():
                if name not in have:
                    conn.execute(f"ALTER TABLE results ADD COLUMN {_q(name)} {kind}")
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise

    def _columns(self) -> set[str]:
        return {row[1] for row in self.conn.execute("PRAGMA table_info(results)")}

    def _create(self) -> None:
        conn, sweep = self.conn, self.sweep
        swept = "".join(f", {_q(k)}" for k in sweep.keys)
        conn.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        conn.execute(f"CREATE TABLE points (idx INTEGER PRIMARY KEY, key TEXT NOT NULL "
                     f"UNIQUE{swept})")
        metric_cols = ", ".join(f"{_q(n)} {t}" for n, t in METRIC_COLUMNS.items()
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
                         + [f"r.{_q(n)}" for n in _RESULT_EXTRA])
        conn.execute(f"CREATE VIEW sweep AS SELECT {cols} FROM points p "
                     "LEFT JOIN results r ON r.key = p.key ORDER BY p.idx")
        meta = {"schema_version": str(SCHEMA_VERSION),
                "definition_hash": sweep.definition_hash,
                "definition": json.dumps(sweep.to_dict(), allow_nan=False),  # grid order kept
                "foldfin_version": __version__, "created_at": _now()}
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
            (_now(), __version__, workers, scheduler, int(retry_failed), n_pending))
        return int(cur.lastrowid)

    def end_run(self, run_id: int) -> None:
        """Log the end of an invocation."""
        self.conn.execute("UPDATE runs SET finished_at = ? WHERE run_id = ?", (_now(), run_id))

    def record(self, point: Point, outcome: dict[str, Any], run_id: int) -> None:
        """Store the outcome of ``point`` (see :func:`foldfin.sweep.task.run_point`) in one
        transaction: its ``results`` row (replacing an earlier attempt) and a ``log`` row."""
        metrics = outcome.get("metrics") or {}
        row: dict[str, Any] = {n: metrics.get(n) for n in METRIC_COLUMNS}
        row["status"] = outcome["status"]
        row["message"] = outcome.get("message") or ""
        row.update({n: outcome.get(n) for n in RUN_COLUMNS})
        now = _now()
        row.update(key=point.key, wall_s=outcome.get("wall_s"), attempts=1,
                   worker=outcome.get("worker"), finished_at=now, run_id=run_id)
        names = list(row)
        cols = ", ".join(_q(n) for n in names)
        marks = ", ".join("?" * len(names))
        update = ", ".join(f"{_q(n)} = excluded.{_q(n)}" for n in names
                           if n not in ("key", "attempts"))
        conn = self.conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            conn.execute(f"INSERT INTO results ({cols}) VALUES ({marks}) ON CONFLICT(key) DO "
                         f"UPDATE SET {update}, attempts = results.attempts + 1",
                         [row[n] for n in names])
            conn.execute("INSERT INTO log (run_id, key, status, wall_s, worker, finished_at) "
                         "VALUES (?, ?, ?, ?, ?, ?)",
                         (run_id, point.key, row["status"], row["wall_s"], row["worker"], now))
            conn.execute("UPDATE runs SET n_recorded = n_recorded + 1 WHERE run_id = ?",
                         (run_id,))
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise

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
        cols = ["key", "status", "message", *names, *RUN_COLUMNS, "wall_s", "worker"]
        out: dict[str, dict[str, Any]] = {}
        have = self._columns()  # a store read-only from an older foldfin lacks some
        query = "SELECT " + ", ".join(_q(c) if c in have else f"NULL AS {_q(c)}"
                                      for c in cols) + " FROM results"
        for row in self.conn.execute(query):
            values = dict(zip(cols, row))
            metrics = None
            if any(values[n] is not None for n in names):
                metrics = {n: values[n] for n in METRIC_COLUMNS}  # Metrics' field order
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

    def close(self) -> None:
        """Close the connection (and release the lock)."""
        self.conn.close()
        if self.lock_fd is not None:
            os.close(self.lock_fd)
            self.lock_fd = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
