"""Fitting (Secs. 4.4, 5.2): intervals, identifiability and the synthetic round trip."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from foldfin.identification.evaluate import Evaluator
from foldfin.identification.fit import FitParameter, fit_parameters
from foldfin.identification.fit_methods import DifferentialEvolution, Local, Multistart
from foldfin.identification.fit_stats import IdentifiabilityWarning
from foldfin.identification.record_load import load_records
from foldfin.identification.swim import SwimObjective, SwimProblem, group_experiments
from foldfin.identification.synthetic import TRUTH, make_example_tank, truth_config

HYDRO = ("body_hydro.lift_coefficient", "body_hydro.moment_coefficient",
         "fin_hydro.inertia_coefficient", "fin_hydro.drag_coefficient")


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="outside"):
        FitParameter("body_hydro.lift_coefficient", 50.0, 1.0, 30.0)
    with pytest.raises(ValueError, match="no field"):
        FitParameter("body_hydro.lift", 1.0)
    p = FitParameter("body_hydro.moment_coefficient", 0.01, 0.001, 0.1)
    assert p.display == "C_M" and p.log_sampling


class FakeProblem:
    """The interface fit_parameters needs, on an analytic model (no simulations): two
    residual groups; p = (2, 0.5) fits exactly, and near p0 = -1.5 lies a local minimum."""

    labels = ["a"] * 2 + ["b"] * 30
    group_kind = {"a": "series", "b": "series"}
    setups: list = []

    def __init__(self, noise=0.0):
        self.t = np.linspace(0, 1, 30)
        self.noise = np.random.default_rng(5).normal(0, noise, 30)

    def _r(self, v):
        p, q = v["p"], v["q"]
        return np.r_[(p - 2) * (p + 1), 0.3 * (p - 2), q * np.exp(-self.t) - 0.5 *
                     np.exp(-self.t) - self.noise]

    def prepare(self, evaluator, values):
        return [dict(values)]

    def residuals(self, sims):
        return self._r(sims[0]), [{}]

    def evaluate(self, evaluator, values_list):
        return [(self._r(v), [{}], [dict(v)]) for v in values_list]


def _fake_params(p0=-1.5):
    # FitParameter validates its key against the configuration: borrow two real field names
    return [FitParameter("body_hydro.lift_coefficient", p0, -3.0, 4.0, label="p"),
            FitParameter("body_hydro.moment_coefficient", 0.3, 0.0, 1.0, label="q"),
            FitParameter("actuator.damping", 2e-4, frozen=True)]


class _Names:
    """Map the borrowed keys to the fake model's names."""

    def __init__(self, problem):
        self.problem = problem
        self.labels, self.group_kind, self.setups = problem.labels, problem.group_kind, []

    def _v(self, v):
        return {"p": v["body_hydro.lift_coefficient"], "q": v["body_hydro.moment_coefficient"]}

    def prepare(self, evaluator, values):
        return [self._v(values)]

    def residuals(self, sims):
        return self.problem.residuals(sims)

    def evaluate(self, evaluator, values_list):
        return self.problem.evaluate(evaluator, [self._v(v) for v in values_list])


@pytest.mark.parametrize("method", [Local(), Multistart(starts=8),
                                    DifferentialEvolution(popsize=4, maxiter=5)])
def test_optimisers_global_start_frozen_and_bounds(method):
    problem = _Names(FakeProblem(noise=1e-3))
    with Evaluator(1) as ev:
        result = fit_parameters(problem, _fake_params(), evaluator=ev, method=method,
                                warn=False)
    p, q = result.estimate("p"), result.estimate("q")
    assert result.method == method.name
    assert result.estimate("b_M").frozen and result.estimate("b_M").value == 2e-4
    assert q.value == pytest.approx(0.5, abs=3 * q.se + 1e-9)  # the noisy, linear part
    if method == Local():  # from -1.5 the local fit stops in the wrong basin, near -1
        assert p.value == pytest.approx(-1.0, abs=0.1)
    else:  # a global start finds the exact fit
        assert p.value == pytest.approx(2.0, abs=1e-4)
        assert result.cost < 1e-4


# --------------------------------------------------------------------------- round trip

@pytest.fixture(scope="module")
def turning_records(tmp_path_factory):
    """Three turning experiments, 12 s each, from TRUTH with every defect of the dataset."""
    root = tmp_path_factory.mktemp("tank")
    make_example_tank(root, seed=7, frequencies=(0.75, 1.25, 2.0), straight=(), duration=12.0,
                      with_bench=False, with_drop=False)
    return group_experiments(load_records(root / "swim"))


def test_round_trip_recovers_the_hydrodynamic_coefficients(turning_records):
    # Kept fast: 3 frequencies of 12 s (the paper: 8 of 20 s, see benchmarks/bench_identify.py),
    # a fixed steady window from 6 s, and a local least-squares fit from a start 7-19 % off.
    # Everything else of the model is at the truth (the staged pipeline, with bench and drop
    # test estimates upstream, is exercised in test_example_tank.py).
    problem = SwimProblem(truth_config(), turning_records, SwimObjective(steady_from_s=6.0))
    start = {"body_hydro.lift_coefficient": 9.0, "body_hydro.moment_coefficient": 0.0132,
             "fin_hydro.inertia_coefficient": 0.25, "fin_hydro.drag_coefficient": 1.65}
    bounds = {"body_hydro.lift_coefficient": (2, 30), "body_hydro.moment_coefficient":
              (0.002, 0.06), "fin_hydro.inertia_coefficient": (0.02, 1.0),
              "fin_hydro.drag_coefficient": (0.4, 4.0)}
    params = [FitParameter(k, start[k], *bounds[k]) for k in HYDRO]
    with warnings.catch_warnings():
        warnings.simplefilter("error", IdentifiabilityWarning)  # all four are identifiable
        with Evaluator(1) as ev:
            result = fit_parameters(problem, params, evaluator=ev, method=Local())
    # the tolerances: C_L, C_M within 5 %, C_a, C_d within 15 %; and each truth inside
    # its 95 % interval (with these seeds the errors are far smaller: C_L is the weakest, its
    # relative standard error is ~3 %)
    for key, tol in zip(HYDRO, (0.05, 0.05, 0.15, 0.15)):
        est = result.estimate(key)
        truth = TRUTH[key]
        assert abs(est.value / truth - 1) < tol, (key, est.value, truth)
        assert est.ci[0] <= truth <= est.ci[1], (key, est.ci, truth)
        assert est.se > 0 and est.rel_se < 0.1
    assert result.cost < 0.01 * result.initial_cost
    assert result.identifiability.warnings == []
    # the profiled clock offsets of the on-board logger (drawn in 0.4-1.0 s) are found
    for row in result.experiments:
        assert 0.4 <= row["offsets_s"]["hinge"] <= 1.0
        assert row["nrmse_theta_R"] < 0.003  # quantisation noise only: 0.9 mrad / ~0.8 rad


def test_an_unidentifiable_parameter_is_flagged(tmp_path):
    # Straight swimming has no sideslip and no yaw: C_M (the yaw drag moment) cannot be seen.
    make_example_tank(tmp_path, seed=3, frequencies=(), straight=(1.0,), duration=8.0,
                      with_bench=False, with_drop=False)
    exps = group_experiments(load_records(tmp_path / "swim"))
    problem = SwimProblem(truth_config(), exps, SwimObjective(steady_from_s=4.0))
    params = [FitParameter("body_hydro.moment_coefficient", 0.0145, 0.002, 0.06),
              FitParameter("fin_hydro.drag_coefficient", 1.85, 0.4, 4.0)]
    with pytest.warns(IdentifiabilityWarning, match="C_M: not identifiable"):
        with Evaluator(1) as ev:
            result = fit_parameters(problem, params, evaluator=ev, method=Local(), max_nfev=3)
    assert any("C_M" in w for w in result.warnings)
    assert not any(w.startswith("C_d") for w in result.identifiability.warnings)


def test_parallel_evaluator_matches_serial():
    base = truth_config().with_overrides({"drive.mode": "turn-left", "run.duration": 6.0,
                                          "run.sample_rate": 50.0})
    configs = [base.with_overrides({"drive.frequency": f}) for f in (1.0, 2.0)]
    with Evaluator(1) as one:
        serial = one.run(configs)
    with Evaluator(2) as two:
        parallel = two.run(configs)
        assert two.n_simulations == 2
    for a, b in zip(serial, parallel):
        assert a.ok and b.ok
        np.testing.assert_array_equal(a["X"], b["X"])  # deterministic, bitwise
