"""Behaviour the mutation campaign found untested in ``design/``."""

from __future__ import annotations

import sqlite3

from test_sensitivity import MORRIS

from foldfin.design.sensitivity import run_sensitivity, sensitivity_from_dict


def test_a_sensitivity_run_without_workers_runs_in_this_process_and_says_so(tmp_path):
    # two Morris trajectories (the method's least size) of 3 s runs (the four strokes at
    # 1.5 Hz a steady cycle needs): the store's run record says one process, the default
    doc = {**MORRIS, "fixed": {"run": {"duration": 3.0, "sample_rate": 20.0}},
           "method": {**MORRIS["method"], "samples": 2}}
    store = tmp_path / "s.sqlite"
    result = run_sensitivity(sensitivity_from_dict(doc), store)
    assert result.n_runs == 2 * 3
    with sqlite3.connect(store) as conn:
        assert [w for (w,) in conn.execute("SELECT workers FROM runs")] == [1]
