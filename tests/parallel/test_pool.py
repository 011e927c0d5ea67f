"""``foldfin.parallel``: the process pool returns what a plain loop returns, prints its
workers' warnings as the parent does, and bounds its size by the cores (at least two)."""

from __future__ import annotations

import os
import warnings

import pytest

from foldfin.cli import common
from foldfin.config.presets import get_config
from foldfin.identification.record_load import ImplausibleRecordWarning
from foldfin.parallel import parallel_map, pool
from foldfin.sweep import run_point


def test_parallel_map_matches_a_plain_loop():
    # 6 s: the shortest run that reaches a steady cycle at 0.75 Hz (four strokes, 5.33 s)
    configs = [get_config("paper", fin).with_overrides({"run.duration": 6.0}).to_dict()
               for fin in ("T1", "T2")]
    serial = parallel_map(run_point, configs, workers=1)
    parallel = parallel_map(run_point, configs, workers=2)
    assert [a["metrics"] for a in serial] != [serial[0]["metrics"]] * 2  # two different runs
    for a, b in zip(serial, parallel):
        assert a["metrics"] == b["metrics"]  # bitwise: the same numbers in every process


def warn_in_worker(text: str) -> int:
    """A task that warns (module level: a spawned worker imports it by name)."""
    warnings.warn(f"{text}\nsecond line", ImplausibleRecordWarning, stacklevel=1)
    return os.getpid()


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_a_workers_warning_is_the_parents_one_line(method, capfd, monkeypatch):
    # the formatter is handed to the worker, not inherited: spawn starts a fresh interpreter
    monkeypatch.setattr(pool, "start_method", lambda: method)
    with common.one_line_warnings(), pool.WorkerPool(2, warm=False) as workers:
        pid = pool.result_of(workers.submit(warn_in_worker, f"from {method}"))
    assert pid != os.getpid()
    err = capfd.readouterr().err
    assert f"warning: from {method} second line\n" in err, err
    assert ".py" not in err and "warnings.warn" not in err, err


def test_a_formatter_no_worker_can_import_leaves_a_spawned_pool_working(monkeypatch):
    # a lambda pickles for no spawned worker: the pool starts without it and still runs
    monkeypatch.setattr(pool, "start_method", lambda: "spawn")
    monkeypatch.setattr(warnings, "showwarning", lambda *a, **k: None)
    with pool.WorkerPool(2, warm=False) as workers:
        assert pool.result_of(workers.submit(warn_in_worker, "quiet")) != os.getpid()


def _cores(monkeypatch, n: int) -> None:
    monkeypatch.setattr(os, "sched_getaffinity", lambda _pid: set(range(n)), raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: n)


@pytest.mark.parametrize("cores, bound", [(1, 2), (2, 2), (3, 3), (16, 16)])
def test_the_worker_bound_is_the_cores_but_never_below_two(cores, bound, monkeypatch):
    _cores(monkeypatch, cores)
    assert pool.default_workers() == cores and pool.max_workers() == bound
    assert pool.check_workers(bound) == bound
    with pytest.raises(ValueError, match=rf"^w: {bound + 1} processes, more than the {bound} "
                                         rf"this process may run \({cores} core\(s\)"):
        pool.check_workers(bound + 1, "w")
