"""Behaviour the mutation campaign found untested in ``design/``."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest
from test_problem import GOOD
from test_sensitivity import MORRIS

from foldfin.design import problem_from_dict, sensitivity
from foldfin.design.sensitivity import (
    SensitivityResult,
    run_sensitivity,
    sensitivity_from_dict,
)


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


def test_the_indices_figure_puts_each_index_on_its_own_side_of_the_parameter(tmp_path,
                                                                             monkeypatch):
    # Morris' mu* left of each parameter's tick and sigma right of it, each bar as tall as
    # its index (values that differ, so that swapped or stacked bars show)
    problem = sensitivity_from_dict(MORRIS)
    keys = [p.key for p in problem.parameters]
    metric = "mean_speed_m_s"
    rows = [{"metric": metric, "parameter": key, "index": index, "value": value,
             "confidence": 0.0}
            for key, (mu, sigma) in zip(keys, [(0.1, 0.3), (0.2, 0.4)])
            for index, value in (("mu_star", mu), ("sigma", sigma))]
    result = SensitivityResult(problem, rows, {metric: 0}, np.full((2, len(keys)), 0.5),
                               {metric: np.array([0.1, 0.2])}, 2, 0)
    figures = []

    def keep(fig, dpi):
        figures.append(fig)
        return b""

    monkeypatch.setattr(sensitivity, "png_bytes", keep)
    result.export(tmp_path)
    bars = figures[0].axes[0].patches
    centres = [b.get_x() + b.get_width() / 2 for b in bars]
    # exact up to the few additions of the bar's placement (1e-12 of a unit spacing)
    assert centres == pytest.approx([-0.19, 0.81, 0.19, 1.19], abs=1e-12)
    assert [b.get_height() for b in bars] == [0.1, 0.2, 0.3, 0.4]
    figures[0].clf()


def test_the_optimiser_seed_is_bounded_by_what_numpy_takes():
    # 2**32 - 1 is the largest seed numpy's legacy generator takes: accepted; one more
    # refused in one line naming the field
    top = {**GOOD, "algorithm": {**GOOD["algorithm"], "seed": 2**32 - 1}}
    assert problem_from_dict(top).seed == 2**32 - 1
    over = {**GOOD, "algorithm": {**GOOD["algorithm"], "seed": 2**32}}
    with pytest.raises(ValueError, match=r"algorithm\.seed.*4294967296"):
        problem_from_dict(over)
