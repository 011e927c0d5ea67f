"""A store of evaluations keyed by configuration, for studies whose points are not known in
advance (an optimiser's generations, a sensitivity sample), and the resumable evaluation of
a batch of configurations on the shared pool.

Where a :class:`~foldfin.sweep.store.SweepStore` holds the fixed points of one sweep, an
:class:`EvaluationStore` holds whatever configurations a study asked for, each under
:func:`config_key` (the SHA-256 of its canonical JSON), with the outcome of
:func:`foldfin.sweep.task.run_point`. :func:`evaluate` looks every configuration of a batch
up first and runs only the missing ones, recording each as it completes; a study killed at
any instant and rerun therefore replays what was stored (bitwise: REAL columns are IEEE
doubles) and computes nothing twice. The file is checked, created and locked by
:mod:`foldfin.sweep.sqlite`, as a sweep store is.

Schema: ``meta(key, value)`` (``schema_version``, ``kind``, ``definition_hash``,
``definition``, ``foldfin_version``, ``created_at``); ``evaluations(key, config, status,
message, <metrics>..., <depth metrics>..., run_status, run_message, wall_s, worker,
finished_at, run_id)`` (the depth metrics NULL for a planar run; a store written without
them holds planar runs only, and is read and written without them);
``runs(run_id, started_at, finished_at, foldfin_version, workers, n_recorded)``;
``log(id, run_id, key, status, wall_s, worker, finished_at)``.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, ClassVar

from foldfin.parallel.pool import WorkerDied, WorkerPool, imap_completed
from foldfin.sweep import sqlite as db
from foldfin.sweep.dask_run import config_outcomes
from foldfin.sweep.spec import canonical_json
from foldfin.sweep.sqlite import DEPTH_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS
from foldfin.sweep.task import Outcome, run_point
from foldfin.version import __version__

__all__ = ["SCHEMA_VERSION", "EvaluationStore", "config_key", "evaluate", "shared_pool"]

SCHEMA_VERSION = 1

_TABLES = {"meta": "table", "evaluations": "table", "runs": "table", "log": "table"}
_METRICS = [n for n in METRIC_COLUMNS if n not in ("status", "message")]
_COLUMNS = ["key", "config", "status", "message", *_METRICS, *DEPTH_COLUMNS, *RUN_COLUMNS,
            "wall_s", "worker", "finished_at", "run_id"]


def config_key(config: Mapping[str, Any]) -> str:
    """The identity of a configuration (``Config.to_dict()`` form): SHA-256 of its canonical
    JSON (sorted keys, floats as ``repr``: equal configurations, equal keys, bitwise)."""
    return hashlib.sha256(canonical_json(config).encode()).hexdigest()


class EvaluationStore(db.StoreFile):
    """The SQLite store of a study's evaluations at ``path`` (``None``: in memory).

    ``definition`` (JSON-ready) and ``definition_hash`` say which study wrote it; ``kind``
    (``"design"``, ``"sensitivity"``) names it in messages ("design store"). An existing
    file is first opened read-only and checked to be a whole store of this kind and of this
    very definition; anything else raises ValueError (one line) and is left byte-identical.
    With ``exclusive``, the store is locked against a second process running the same study.
    """

    task: ClassVar[Callable[[dict[str, Any]], Outcome]] = staticmethod(run_point)
    """What computes the outcome of one of its entries (a pure function of it, picklable:
    it runs on the pool's workers and on Dask's)."""

    def __init__(self, path: str | Path | None, definition: Mapping[str, Any],
                 definition_hash: str, *, kind: str = "design", exclusive: bool = False,
                 readonly: bool = False) -> None:
        self.path = Path(path) if path is not None else None
        self.definition, self.definition_hash, self.kind = definition, definition_hash, kind
        self.what = f"{kind} store"
        self.lock_fd: int | None = None
        if self.path is None:
            self.conn = db.connect(":memory:", self.what)
            self._build(self.conn)
            self.columns = list(_COLUMNS)
            return
        target = db.target(self.path, must_exist=readonly, what=self.what)
        if target is None:
            target = db.create_whole(self.path, self._build, self.what)
        conn = db.open_read_only(target, self.what)
        try:
            meta = db.inspect(self.path, conn, tables=_TABLES, schema_version=SCHEMA_VERSION,
                              required_meta=("kind", "definition_hash", "definition"),
                              what=self.what)
            self._check(meta)
        except BaseException:
            conn.close()
            raise
        if not readonly:
            conn.close()
            conn = db.connect(target, self.what)
        self.conn = conn
        present = {row[1] for row in conn.execute("PRAGMA table_info(evaluations)")}
        self.columns = [c for c in _COLUMNS if c not in DEPTH_COLUMNS or c in present]
        if exclusive:
            try:
                self.lock_fd = db.lock(self.path, f"another {kind} study is running on this "
                                                  "store; wait for it to finish or stop it")
            except BaseException:
                self.close()
                raise

    def _check(self, meta: Mapping[str, str]) -> None:
        if meta["kind"] != self.kind:
            raise db.refuse(self.path, f"a {meta['kind']} store, not a {self.what}")
        if meta["definition_hash"] != self.definition_hash:
            raise db.refuse(self.path, f"the store was written by a different {self.kind} "
                            f"problem (hash {meta['definition_hash'][:12]}, this one "
                            f"{self.definition_hash[:12]}); use another output directory or "
                            "delete the store")

    def _build(self, conn: sqlite3.Connection) -> None:
        q = db.quote
        metric_cols = ", ".join(f"{q(n)} {t}" for n, t in [
            *((n, METRIC_COLUMNS[n]) for n in _METRICS), *DEPTH_COLUMNS.items()])
        run_cols = ", ".join(f"{q(n)} {t}" for n, t in RUN_COLUMNS.items())
        with db.transaction(conn):
            conn.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
            conn.execute("CREATE TABLE evaluations (key TEXT PRIMARY KEY, config TEXT NOT NULL, "
                         f"status TEXT NOT NULL, message TEXT NOT NULL, {metric_cols}, "
                         f"{run_cols}, wall_s REAL, worker TEXT, finished_at TEXT NOT NULL, "
                         "run_id INTEGER)")
            conn.execute("CREATE TABLE runs (run_id INTEGER PRIMARY KEY AUTOINCREMENT, "
                         "started_at TEXT NOT NULL, finished_at TEXT, foldfin_version TEXT, "
                         "workers INTEGER, n_recorded INTEGER)")
            conn.execute("CREATE TABLE log (id INTEGER PRIMARY KEY AUTOINCREMENT, "
                         "run_id INTEGER, key TEXT NOT NULL, status TEXT NOT NULL, "
                         "wall_s REAL, worker TEXT, finished_at TEXT NOT NULL)")
            meta = {"schema_version": str(SCHEMA_VERSION), "kind": self.kind,
                    "definition_hash": self.definition_hash,
                    "definition": json.dumps(self.definition, sort_keys=True),
                    "foldfin_version": __version__, "created_at": db.now()}
            conn.executemany("INSERT INTO meta VALUES (?, ?)", meta.items())

    # ------------------------------------------------------------------ runs
    def begin_run(self, *, workers: int | None) -> int:
        """Log the start of an invocation; returns its ``run_id``."""
        cur = self.conn.execute("INSERT INTO runs (started_at, foldfin_version, workers, "
                                "n_recorded) VALUES (?, ?, ?, 0)",
                                (db.now(), __version__, workers))
        return int(cur.lastrowid)

    def end_run(self, run_id: int) -> None:
        """Log the end of an invocation."""
        self.conn.execute("UPDATE runs SET finished_at = ? WHERE run_id = ?",
                          (db.now(), run_id))

    def record(self, key: str, config: Mapping[str, Any], outcome: Outcome,
               run_id: int) -> None:
        """Store the outcome of the configuration ``config`` (``key = config_key(config)``)
        in one transaction, with its ``log`` row."""
        metrics = outcome.get("metrics") or {}
        finished = db.now()
        row = {"key": key, "config": canonical_json(config), "status": outcome["status"],
               "message": outcome.get("message") or "",
               **{n: metrics.get(n) for n in (*_METRICS, *DEPTH_COLUMNS)},
               **{n: outcome.get(n) for n in RUN_COLUMNS},
               "wall_s": outcome.get("wall_s"), "worker": outcome.get("worker"),
               "finished_at": finished, "run_id": run_id}
        cols = ", ".join(db.quote(n) for n in self.columns)
        with db.transaction(self.conn) as conn:
            conn.execute(f"INSERT OR REPLACE INTO evaluations ({cols}) VALUES "
                         f"({', '.join('?' * len(self.columns))})",
                         [row[n] for n in self.columns])
            db.log_result(conn, run_id, key, row["status"], row["wall_s"], row["worker"],
                          finished)

    # ------------------------------------------------------------------ reading
    def outcomes(self, keys: Sequence[str] | None = None) -> dict[str, Outcome]:
        """Key -> the stored outcome (:func:`~foldfin.sweep.task.run_point`'s form; metrics
        bitwise as computed, with the depth metrics where a six-DOF run measured any), of
        ``keys`` where given (those not stored are left out)."""
        names = [c for c in self.columns if c != "config"]
        select = ", ".join(db.quote(c) for c in names)
        out: dict[str, Outcome] = {}
        if keys is None:
            rows = self.conn.execute(f"SELECT {select} FROM evaluations").fetchall()
        else:
            rows = []
            unique = list(dict.fromkeys(keys))
            for start in range(0, len(unique), 500):  # SQLite's bound-parameter limit
                chunk = unique[start:start + 500]
                rows += self.conn.execute(f"SELECT {select} FROM evaluations WHERE key IN "
                                          f"({', '.join('?' * len(chunk))})", chunk).fetchall()
        for row in rows:
            values = dict(zip(names, row))
            metrics = None
            if any(values[n] is not None for n in _METRICS):
                metrics = {n: values.get(n) for n in METRIC_COLUMNS}  # Metrics' field order
                metrics["status"], metrics["message"] = values["status"], values["message"]
                if any(values.get(n) is not None for n in DEPTH_COLUMNS):
                    metrics.update({n: values[n] for n in DEPTH_COLUMNS})
            out[values["key"]] = {"status": values["status"], "message": values["message"],
                                  "metrics": metrics, "run_status": values["run_status"],
                                  "run_message": values["run_message"],
                                  "wall_s": values["wall_s"], "worker": values["worker"]}
        return out

    def n_stored(self) -> int:
        """How many configurations the store holds an outcome of (every invocation's)."""
        return int(self.conn.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def n_recorded(self, run_id: int) -> int:
        """How many computations the invocation ``run_id`` has recorded."""
        return int(self.conn.execute("SELECT n_recorded FROM runs WHERE run_id = ?",
                                     (run_id,)).fetchone()[0])

    def log(self, run_id: int | None = None) -> list[tuple[Any, ...]]:
        """``(run_id, key, status)`` of every recorded computation (of ``run_id`` if given)."""
        if run_id is None:
            return self.conn.execute("SELECT run_id, key, status FROM log ORDER BY id").fetchall()
        return self.conn.execute("SELECT run_id, key, status FROM log WHERE run_id = ? "
                                 "ORDER BY id", (run_id,)).fetchall()



@contextmanager
def shared_pool(workers: int, scheduler: Any = None) -> Iterator[WorkerPool | None]:
    """The one pool that a study evaluating batch after batch (:func:`evaluate` with
    ``pool=``) holds open for all of them: ``workers`` warmed-up processes, or ``None``
    where :func:`evaluate` needs none (one worker, or a Dask ``scheduler``)."""
    if workers <= 1 or scheduler is not None:
        yield None
        return
    with WorkerPool(workers) as pool:
        yield pool


def evaluate(configs: Sequence[Mapping[str, Any]], store: EvaluationStore, run_id: int, *,
             workers: int = 1, scheduler: Any = None,
             on_done: Callable[[int, int], None] | None = None,
             pool: WorkerPool | None = None) -> list[Outcome]:
    """The outcome of every configuration of ``configs`` (``Config.to_dict()`` form), in
    their order: those in ``store`` are replayed, the others run on the shared pool
    (``workers`` processes; 1: in this process) or, with ``scheduler`` (an address or a
    ``distributed.Client``), as Dask tasks, and recorded as each completes, each distinct
    configuration once. ``on_done(done, total)`` reports progress over the distinct
    configurations run. ``pool``: an open :class:`~foldfin.parallel.pool.WorkerPool` to run
    on (left open), for a caller that evaluates batch after batch (:func:`shared_pool`).
    The outcomes do not depend on ``workers``, the pool or on what was stored
    (:func:`~foldfin.sweep.task.run_point` is a pure function of its configuration)."""
    keys = [config_key(c) for c in configs]
    known = set(store.outcomes(keys))
    todo: dict[str, Mapping[str, Any]] = {}
    for key, config in zip(keys, configs):
        if key not in known and key not in todo:
            todo[key] = config
    if todo:
        order = list(todo)
        batch = [dict(todo[k]) for k in order]
        completed = (config_outcomes(batch, scheduler, task=store.task)
                     if scheduler is not None
                     else imap_completed(store.task, batch, workers, pool=pool))
        try:
            for done, (index, outcome) in enumerate(completed, start=1):
                store.record(order[index], todo[order[index]], outcome, run_id)
                if on_done is not None:
                    on_done(done, len(order))
        except WorkerDied as exc:
            raise RuntimeError(f"{exc}; the evaluations recorded so far are kept: rerun to "
                               "resume") from None
        finally:
            close = getattr(completed, "close", None)
            if close is not None:
                close()
    # every outcome is read back from the store, so that a fresh run and a resumed one hand
    # the study the very same numbers in the very same form (IEEE doubles, bitwise)
    stored = store.outcomes(keys)
    return [stored[k] for k in keys]
