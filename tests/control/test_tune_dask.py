"""``foldfin tune`` on a Dask LocalCluster started here: the same candidates as a local run,
bitwise, and a resume through the scheduler computes nothing. Skipped without
dask.distributed; slow (the cluster's start)."""

from __future__ import annotations

import logging
import tomllib

import pytest

from foldfin.control.tuning import tune_from_dict
from foldfin.design.optimize import optimize

distributed = pytest.importorskip("distributed")

TUNE = """
preset = "paper"
fin = "T2"
[fixed]
run.sample_rate = 20.0
[controller]
name = "heading-pid"
[[gain]]
name = "kp"
low = 0.3
high = 1.5
[[course]]
time_limit = 3.0
headings = [[0.0, 0.0], [0.5, 20.0]]
[[condition]]
label = "nominal"
[[condition]]
fin = "T4"
[[objective]]
metric = "overshoot_pct"
goal = "min"
[algorithm]
population = 2
budget = 4
seed = 2
"""


@pytest.mark.slow  # the cheaper twin: test_tune.py, the same tuning path on the local pool
def test_a_tuning_on_dask_equals_the_local_one_and_resumes(tmp_path):
    problem = tune_from_dict(tomllib.loads(TUNE))
    local = optimize(problem, None, workers=1)
    store = tmp_path / "tune.sqlite"
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=":0", silence_logs=logging.ERROR) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = optimize(problem, store, scheduler=client)
        assert on_dask.n_computed == on_dask.n_runs == 8  # 4 candidates x 2 conditions
        again = optimize(problem, store, scheduler=client)
    assert on_dask.rows == local.rows and on_dask.front == local.front  # bitwise floats
    assert again.n_computed == 0 and again.rows == local.rows
