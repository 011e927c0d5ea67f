"""``foldfin optimize`` on a Dask LocalCluster started here: the same front as a local run,
bitwise; a resume through the scheduler computes nothing. Skipped without dask.distributed."""

from __future__ import annotations

import logging

import pytest

from foldfin.design import problem_from_dict
from foldfin.design.optimize import optimize

distributed = pytest.importorskip("distributed")

DESIGN = {
    "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 6.0}},
    "variable": [{"key": "drive.eps_p", "low": 1.0, "high": 4.0},
                 {"key": "joint.k_soft", "low": 1e-4, "high": 1e-3, "log": True}],
    "scenarios": {"frequencies": [1.5, 2.0]},
    "objective": [{"metric": "mean_speed_m_s", "goal": "max"},
                  {"metric": "cost_of_transport_j_kg_m", "goal": "min"}],
    "algorithm": {"population": 4, "budget": 8, "seed": 5},
}


@pytest.fixture(scope="module")
def cluster():
    # one worker process: the results' way back through the scheduler is the sweep's
    # (foldfin.sweep.dask_run), whose out-of-order completion on two workers
    # tests/sweep/test_dask.py checks; a second worker here only paid its own start
    with distributed.LocalCluster(n_workers=1, processes=True, threads_per_worker=1,
                                  dashboard_address=":0", silence_logs=logging.ERROR) as cluster:
        yield cluster


def test_an_optimisation_on_dask_equals_the_local_one_and_resumes(tmp_path, cluster):
    problem = problem_from_dict(DESIGN)
    local = optimize(problem, None, workers=1)
    store = tmp_path / "design.sqlite"
    with distributed.Client(cluster) as client:
        on_dask = optimize(problem, store, scheduler=client)
        assert on_dask.n_computed == on_dask.n_runs == 16  # 8 designs x 2 scenarios
        again = optimize(problem, store, scheduler=client)
    assert on_dask.rows == local.rows and on_dask.front == local.front  # bitwise floats
    assert again.n_computed == 0 and again.rows == local.rows
