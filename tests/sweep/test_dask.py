"""A sweep on a Dask LocalCluster of two worker processes, started here, equals the local
run bitwise; resuming through the scheduler computes only what the store lacks.

Skipped when dask.distributed is not installed (it is an optional extra).
"""

from __future__ import annotations

import logging
import sqlite3

import pytest
from bitwise import bits

from foldfin.sweep import Sweep, SweepStore, run_sweep
from foldfin.sweep.dask_run import task_key

distributed = pytest.importorskip("distributed")

SWEEP = Sweep(grid={"fin": ["T1", "T4"], "drive.frequency": [1.5, 2.0],
                    "solver.max_steps": [10, 5_000_000]}, fixed={"run.duration": 6.0})




@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=":0", silence_logs=logging.ERROR) as cluster:
        yield cluster


def test_dask_sweep_equals_local_and_resumes(tmp_path, cluster):
    local = run_sweep(SWEEP, None, workers=1, progress=False)
    assert set(local.table["status"]) == {"ok", "failed"}
    store = tmp_path / "dask.sqlite"
    with distributed.Client(cluster) as client:
        on_dask = run_sweep(SWEEP, store, scheduler=client, progress=False)
        workers = {w for w in client.scheduler_info()["workers"]}
    assert on_dask.n_computed == len(SWEEP)
    assert bits(on_dask.table) == bits(local.table)
    with SweepStore(store, SWEEP) as db:
        used = {row[0] for row in db.conn.execute("SELECT DISTINCT worker FROM results")}
    assert len(workers) == 2 and len(used) >= 1

    # a restarted client: drop two results, rerun through the scheduler's address
    with sqlite3.connect(store) as conn:
        conn.execute("DELETE FROM results WHERE key IN (SELECT key FROM points "
                     "WHERE idx IN (1, 6))")
    resumed = run_sweep(SWEEP, store, scheduler=cluster.scheduler_address, progress=False)
    assert resumed.n_computed == 2 and resumed.n_skipped == len(SWEEP) - 2
    with SweepStore(store, SWEEP) as db:
        assert len(db.log(resumed.stats["run_id"])) == 2
    assert bits(resumed.table) == bits(local.table)


def test_task_keys_depend_on_the_configuration_alone():
    configs = [p.config().to_dict() for p in SWEEP.points]
    assert len({task_key(c) for c in configs}) == len(configs)
    assert task_key(SWEEP.points[0].config().to_dict()) == task_key(configs[0])


def test_an_unreachable_scheduler_is_an_oserror():
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}), \
            pytest.raises(OSError, match="cannot connect to the Dask scheduler"):
        run_sweep(SWEEP, None, scheduler="tcp://127.0.0.1:9", progress=False)
