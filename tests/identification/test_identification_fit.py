"""Fitting (Secs. 4.4, 5.2): intervals, identifiability and the synthetic round trip."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from foldfin.identification.evaluate import Evaluator
from foldfin.identification.fit import (
    IdentifiabilityWarning,
    Parameter,
    covariance_from_jacobian,
    fit_parameters,
    identifiability,
)
from foldfin.identification.record_load import load_records
from foldfin.identification.swim import Objective, SwimProblem, group_experiments
from foldfin.identification.synthetic import TRUTH, make_example_tank, truth_config

HYDRO = ("body_hydro.lift_coefficient", "body_hydro.moment_coefficient",
         "fin_hydro.inertia_coefficient", "fin_hydro.drag_coefficient")


# --------------------------------------------------------------------------- statistics

def test_sandwich_equals_ols_for_one_group():
    rng = np.random.default_rng(0)
    x = np.column_stack([np.ones(50), np.linspace(0, 1, 50)])
    y = x @ [1.0, 2.0] + rng.normal(0, 0.1, 50)
    beta = np.linalg.lstsq(x, y, rcond=None)[0]
    r = x @ beta - y
    cov, _, groups = covariance_from_jacobian(x, r, ["g"] * 50, {"g": "scalar"})
    s2 = float(r @ r) / (50 - 2)
    np.testing.assert_allclose(cov, s2 * np.linalg.inv(x.T @ x), rtol=1e-10)
    assert groups["g"]["dof"] == pytest.approx(48.0)


def test_group_variances_give_honest_coverage():
    # Two groups with 20x different noise share one slope. One pooled variance would make
    # the intervals wrong; per-group variances (with the hat-matrix dof) must cover the truth
    # in ~95 % of 300 repetitions: 90-99 % allows 3.7 binomial sd (1.26 %) either way.
    hits = 0
    t = np.linspace(0, 1, 40)
    x = np.column_stack([np.r_[np.ones(40), np.ones(40)], np.r_[t, t]])
    sig = np.r_[np.full(40, 0.01), np.full(40, 0.2)]
    w = 1.0 / np.r_[np.full(40, 1.0), np.full(40, 1.0)]
    labels = ["a"] * 40 + ["b"] * 40
    for seed in range(300):
        y = x @ [0.5, 1.5] + np.random.default_rng(seed).normal(0, sig)
        jw = x * w[:, None]
        beta = np.linalg.lstsq(jw, y * w, rcond=None)[0]
        cov, _, _ = covariance_from_jacobian(jw, jw @ beta - y * w, labels,
                                             {"a": "scalar", "b": "scalar"})
        hits += abs(beta[1] - 1.5) <= 1.96 * math.sqrt(cov[1, 1])
    assert 0.90 <= hits / 300 <= 0.99, hits


def test_identifiability_flags_flat_and_collinear_parameters():
    rng = np.random.default_rng(1)
    a = rng.normal(size=200)
    b = rng.normal(size=200)

    def check(jac, names):
        cov, var, _ = covariance_from_jacobian(jac, rng.normal(size=200), ["g"] * 200,
                                               {"g": "scalar"})
        return identifiability(jac, np.sqrt(var), [1.0] * len(names), names, cov, warn=False)

    good = check(np.column_stack([a, b]), ["p", "q"])
    assert good.warnings == [] and good.condition_number < 2
    flat = check(np.column_stack([a, np.zeros(200)]), ["p", "q"])
    assert any("q: not identifiable" in w and "zero sensitivity" in w for w in flat.warnings)
    coll = check(np.column_stack([a, a + 1e-4 * b]), ["p", "q"])
    assert any("collinear" in w for w in coll.warnings)
    assert any("ill-conditioned" in w for w in coll.warnings)


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="outside"):
        Parameter("body_hydro.lift_coefficient", 50.0, 1.0, 30.0)
    with pytest.raises(ValueError, match="no field"):
        Parameter("body_hydro.lift", 1.0)
    p = Parameter("body_hydro.moment_coefficient", 0.01, 0.001, 0.1)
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
    # Parameter validates its key against the configuration: borrow two real field names
    return [Parameter("body_hydro.lift_coefficient", p0, -3.0, 4.0, label="p"),
            Parameter("body_hydro.moment_coefficient", 0.3, 0.0, 1.0, label="q"),
            Parameter("actuator.damping", 2e-4, frozen=True)]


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


@pytest.mark.parametrize("method", ["local", "multistart", "de"])
def test_optimisers_global_start_frozen_and_bounds(method):
    problem = _Names(FakeProblem(noise=1e-3))
    with Evaluator(1) as ev:
        result = fit_parameters(problem, _fake_params(), evaluator=ev, method=method,
                                starts=8, de_popsize=4, de_maxiter=5, warn=False)
    p, q = result.estimate("p"), result.estimate("q")
    assert result.estimate("b_M").frozen and result.estimate("b_M").value == 2e-4
    assert q.value == pytest.approx(0.5, abs=3 * q.se + 1e-9)  # the noisy, linear part
    if method == "local":  # from -1.5 the local fit stops in the wrong basin, near -1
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
    # test estimates upstream, is exercised in test_identification_dataset.py).
    problem = SwimProblem(truth_config(), turning_records, Objective(steady_from_s=6.0))
    start = {"body_hydro.lift_coefficient": 9.0, "body_hydro.moment_coefficient": 0.0132,
             "fin_hydro.inertia_coefficient": 0.25, "fin_hydro.drag_coefficient": 1.65}
    bounds = {"body_hydro.lift_coefficient": (2, 30), "body_hydro.moment_coefficient":
              (0.002, 0.06), "fin_hydro.inertia_coefficient": (0.02, 1.0),
              "fin_hydro.drag_coefficient": (0.4, 4.0)}
    params = [Parameter(k, start[k], *bounds[k]) for k in HYDRO]
    with warnings.catch_warnings():
        warnings.simplefilter("error", IdentifiabilityWarning)  # all four are identifiable
        with Evaluator(1) as ev:
            result = fit_parameters(problem, params, evaluator=ev, method="local")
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
    problem = SwimProblem(truth_config(), exps, Objective(steady_from_s=4.0))
    params = [Parameter("body_hydro.moment_coefficient", 0.0145, 0.002, 0.06),
              Parameter("fin_hydro.drag_coefficient", 1.85, 0.4, 4.0)]
    with pytest.warns(IdentifiabilityWarning, match="C_M: not identifiable"):
        with Evaluator(1) as ev:
            result = fit_parameters(problem, params, evaluator=ev, method="local", max_nfev=3)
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
