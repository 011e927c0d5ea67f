"""The mechanism of every foldfin store: one SQLite file, checked before it is written.

A store (a sweep's :class:`~foldfin.sweep.store.SweepStore`, a design's
:class:`~foldfin.sweep.evaluations.EvaluationStore`) is one ordinary SQLite file whose every
result is its own ACID transaction, so a process killed at any instant leaves exactly the
results committed before it. What they share lives here, once:

* :func:`target` -- the file to open, checked without opening it (a FIFO would block SQLite;
  a link out of its folder is refused);
* :func:`open_read_only` and :func:`inspect` -- an existing file is opened ``mode=ro`` and
  found to be a whole foldfin store of the right kind and schema before anything writes it
  (a foreign or damaged file is refused and left byte-identical);
* :func:`connect` -- the connection that writes (WAL journal, ``synchronous=NORMAL``);
* :func:`create_whole` -- a new store is built in a temporary file and linked into place,
  so that no killed process leaves half a store;
* :func:`lock` -- an exclusive ``flock`` against a second process writing the same store;
* :func:`transaction` -- one write transaction (``BEGIN IMMEDIATE`` ... ``COMMIT``, rolled back
  on any exception, a ``KeyboardInterrupt`` included), and :func:`log_result`, the log row
  and run count every recorded result adds inside it.

A file another program holds locked (a SQLite shell inside a write transaction) is waited
for :data:`BUSY_TIMEOUT_S` seconds, then refused in one line naming it (:func:`locked`).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import os
import sqlite3
import stat
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Self

from foldfin.formats.paths import default_file_mode
from foldfin.metrics import DepthMetrics, Metrics

__all__ = ["BUSY_TIMEOUT_S", "DEPTH_COLUMNS", "METRIC_COLUMNS", "RUN_COLUMNS", "StoreFile",
           "connect", "create_whole", "inspect", "is_busy", "lock", "locked", "log_result", "now",
           "open_read_only", "quote", "refuse", "target", "transaction"]

BUSY_TIMEOUT_S = 5.0
"""Seconds a store waits for a lock another program holds on its file before refusing
(a foldfin transaction holds it for milliseconds)."""


def _sql_type(annotation: str) -> str:
    if annotation.startswith("float"):
        return "REAL"
    if annotation.startswith("int"):
        return "INTEGER"
    return "TEXT"


METRIC_COLUMNS: dict[str, str] = {f.name: _sql_type(str(f.type))
                                  for f in dataclasses.fields(Metrics)}
"""Metric field -> SQL type of its column (``status``, ``message`` included)."""

DEPTH_COLUMNS: dict[str, str] = {f.name: _sql_type(str(f.type))
                                 for f in dataclasses.fields(DepthMetrics)}
"""The depth metrics of a six-degree-of-freedom run -> SQL type of its column (NULL in the
rows of planar runs, which have none)."""

RUN_COLUMNS = {"run_status": "TEXT", "run_message": "TEXT"}
"""The simulation's own status and message of each result."""


def quote(name: str) -> str:
    """``name`` as a quoted SQL identifier."""
    return '"' + name.replace('"', '""') + '"'


def now() -> str:
    """The current UTC time, ISO 8601 to the millisecond."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


def refuse(path: Path, problem: str) -> ValueError:
    """The one-line error ``path: problem``."""
    return ValueError(f"{path}: {problem}")


def is_busy(exc: BaseException) -> bool:
    """Whether ``exc`` is SQLite's answer to a lock held by another connection."""
    return isinstance(exc, sqlite3.OperationalError) and (
        getattr(exc, "sqlite_errorname", "") in ("SQLITE_BUSY", "SQLITE_LOCKED")
        or "database is locked" in str(exc))


def locked(path: str | Path, what: str = "store") -> ValueError:
    """The one-line error for the file ``path`` that another program held locked longer
    than :data:`BUSY_TIMEOUT_S`."""
    return refuse(Path(path), f"the {what} is locked by another program (held for more "
                              f"than {BUSY_TIMEOUT_S:g} s); close what has it open for "
                              "writing (a SQLite shell in a transaction) and rerun")


def _file_of(conn: sqlite3.Connection) -> str:
    """The file of ``conn``'s main database (``:memory:`` for none)."""
    try:
        return conn.execute("PRAGMA database_list").fetchone()[2] or ":memory:"
    except sqlite3.Error:  # pragma: no cover - a closed or broken connection
        return "the store"


def connect(path: str | Path, what: str = "store") -> sqlite3.Connection:
    """A connection for writing ``path`` (WAL journal); call only once :func:`inspect` has
    found ``path`` a store of ours (or for a file this process creates)."""
    conn = sqlite3.connect(str(path), isolation_level=None, timeout=BUSY_TIMEOUT_S)
    try:
        if str(path) != ":memory:":
            conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")  # WAL + NORMAL: durable across crashes
        conn.execute("PRAGMA foreign_keys=ON")
        conn.execute("BEGIN IMMEDIATE")  # the write lock is free (or refused, see locked)
        conn.execute("ROLLBACK")
    except sqlite3.DatabaseError as exc:
        conn.close()
        if is_busy(exc):
            raise locked(path, what) from None
        raise ValueError(f"{path}: not a foldfin {what} ({exc})") from None
    return conn


def target(path: Path, *, must_exist: bool, what: str = "store") -> Path | None:
    """The file to open for the store ``path``, checked without opening it: a regular file
    (a symbolic link only to one in the same folder), or ``None`` where nothing is there
    yet (a ValueError with ``must_exist``). A FIFO, a device or a directory is refused
    before anything opens it: SQLite would block on a FIFO."""
    if path.is_symlink():
        resolved = path.resolve()
        if resolved.parent != path.parent.resolve():
            raise refuse(path, f"is a symbolic link to {resolved}, outside its folder; "
                               "give the file itself")
    else:
        resolved = path
    try:
        mode = os.stat(resolved).st_mode
    except FileNotFoundError:
        if must_exist or path.is_symlink():  # a dangling link: SQLite would create its target
            raise refuse(path, f"no such {what}") from None
        return None
    except OSError as exc:
        raise refuse(path, f"cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise refuse(path, f"is a directory, not a {what}")
    if not stat.S_ISREG(mode):
        raise refuse(path, f"is not a regular file (a FIFO, socket or device), not a {what}")
    return resolved


def open_read_only(path: Path, what: str = "store") -> sqlite3.Connection:
    """A connection that cannot write ``path`` (``mode=ro``: no journal switch, no
    migration, the file's bytes stay as they are)."""
    try:
        return sqlite3.connect(path.resolve().as_uri() + "?mode=ro", uri=True,
                               isolation_level=None, timeout=BUSY_TIMEOUT_S)
    except sqlite3.Error as exc:
        raise refuse(path, f"cannot be opened as a {what} ({exc})") from None


def inspect(path: Path, conn: sqlite3.Connection, *, tables: Mapping[str, str],
            schema_version: int, required_meta: tuple[str, ...], what: str = "store"
            ) -> dict[str, str]:
    """The ``meta`` of the store ``path`` read through ``conn``, once it is found to be a
    whole foldfin store with ``tables`` (name -> "table" or "view") of ``schema_version``
    and every ``required_meta`` key; a ValueError naming the problem otherwise."""
    if os.path.getsize(path) == 0:
        raise refuse(path, f"not a foldfin {what} (an empty file)")
    try:
        objects = dict(conn.execute("SELECT name, type FROM sqlite_master").fetchall())
    except sqlite3.DatabaseError as exc:
        if getattr(exc, "sqlite_errorname", "") == "SQLITE_NOTADB":
            raise refuse(path, f"not a foldfin {what} (not a SQLite database)") from None
        if is_busy(exc):
            raise locked(path, what) from None
        raise refuse(path, f"a damaged {what} ({exc})") from None
    if "meta" not in objects:
        found = (f"a SQLite database with other tables: {', '.join(sorted(objects)[:5])}"
                 if objects else "an empty SQLite database")
        raise refuse(path, f"not a foldfin {what} ({found}, no meta table)")
    try:
        meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
        missing = [n for n, t in tables.items() if objects.get(n) != t]
        if missing:
            raise refuse(path, f"a damaged {what} (missing {', '.join(missing)})")
        if meta.get("schema_version") != str(schema_version):
            raise refuse(path, f"store schema version {meta.get('schema_version')} is not "
                               f"{schema_version}")
        for key in required_meta:
            if not meta.get(key):
                raise refuse(path, f"a damaged {what} (no {key} in its meta table)")
        check = conn.execute("PRAGMA quick_check").fetchall()
    except sqlite3.DatabaseError as exc:
        if is_busy(exc):
            raise locked(path, what) from None
        raise refuse(path, f"a damaged {what} ({exc})") from None
    if check != [("ok",)]:
        raise refuse(path, f"a damaged {what} (quick_check: {str(check[0][0])[:80]})")
    return meta


def create_whole(path: Path, build: Callable[[sqlite3.Connection], None],
                 what: str = "store") -> Path:
    """Build a new store with ``build(conn)`` in a temporary file next to ``path`` and link
    it into place (never over a file that appeared meanwhile: that one is then returned, to
    be inspected like any existing file)."""
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".creating",
                                    dir=path.parent)
    try:
        os.fchmod(fd, default_file_mode())  # a store is as readable as any file written
    finally:
        os.close(fd)
    tmp = Path(tmp_name)
    try:
        conn = connect(tmp, what)
        try:
            build(conn)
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
    resolved = target(path, must_exist=True, what=what)
    assert resolved is not None
    return resolved


def lock(path: Path, busy: str) -> int | None:
    """An exclusive ``flock`` on ``path`` (POSIX), held by the returned descriptor until it
    is closed (after the store's connection: closing another descriptor of the file earlier
    would drop SQLite's own POSIX locks); ``busy`` is the error when another process holds
    it. ``None`` where there is no ``flock``."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        return None
    fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise ValueError(f"{path}: {busy}") from None
    return fd


@contextmanager
def transaction(conn: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
    """One write transaction on ``conn`` (opened with ``isolation_level=None`` by
    :func:`connect`): ``BEGIN IMMEDIATE`` takes the write lock at once, the body runs,
    ``COMMIT``; any exception (``BaseException``: an interrupt too) rolls it back whole. A
    write lock another program holds past :data:`BUSY_TIMEOUT_S` is :func:`locked`."""
    try:
        conn.execute("BEGIN IMMEDIATE")
    except sqlite3.OperationalError as exc:
        if is_busy(exc):
            raise locked(_file_of(conn)) from None
        raise
    try:
        yield conn
        conn.execute("COMMIT")
    except BaseException:
        conn.execute("ROLLBACK")
        raise


def log_result(conn: sqlite3.Connection, run_id: int, key: str, status: str,
               wall_s: float | None, worker: str | None, finished_at: str) -> None:
    """Inside a :func:`transaction` that records a result: its row in ``log`` and one more
    in its run's ``n_recorded`` (the tables every store has)."""
    conn.execute("INSERT INTO log (run_id, key, status, wall_s, worker, finished_at) "
                 "VALUES (?, ?, ?, ?, ?, ?)", (run_id, key, status, wall_s, worker, finished_at))
    conn.execute("UPDATE runs SET n_recorded = n_recorded + 1 WHERE run_id = ?", (run_id,))


class StoreFile:
    """What every store object is: an open connection ``conn`` and, when it holds the store
    exclusively, the descriptor ``lock_fd`` of its :func:`lock`; closing closes both (the
    connection first); a context manager."""

    conn: sqlite3.Connection
    lock_fd: int | None = None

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
