"""Fit statistics: the sandwich covariance and the identifiability diagnostics, on linear
models whose answers are known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.identification.fit_stats import (
    IdentifiabilityLimits,
    covariance_from_jacobian,
    identifiability,
)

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




def test_a_direction_the_jacobian_does_not_see_has_infinite_variance():
    x = np.column_stack([np.linspace(0, 1, 20), np.zeros(20)])
    cov, _, _ = covariance_from_jacobian(x, np.linspace(-1, 1, 20), ["g"] * 20,
                                         {"g": "scalar"})
    assert math.isinf(cov[1, 1]) and np.isnan(cov[0, 1])
    assert math.isfinite(cov[0, 0]) and cov[0, 0] > 0


def test_the_limits_decide_what_warns():
    # two independent random columns: condition number just above 1, relative standard
    # errors ~ 1/sqrt(200) = 7 %, correlation ~ 0.07; the defaults see nothing, tight limits
    # each flag their own diagnostic
    rng = np.random.default_rng(2)
    jac = rng.normal(size=(200, 2))
    cov, var, _ = covariance_from_jacobian(jac, rng.normal(size=200), ["g"] * 200,
                                           {"g": "scalar"})

    def warned(limits):
        return identifiability(jac, np.sqrt(var), [1.0, 1.0], ["p", "q"], cov, limits=limits,
                               warn=False).warnings

    assert warned(IdentifiabilityLimits()) == []
    assert any("ill-conditioned" in w for w in warned(IdentifiabilityLimits(max_condition=1)))
    rel = warned(IdentifiabilityLimits(max_rel_se=0.01))
    assert len(rel) == 2 and all("relative standard error" in w for w in rel)
    assert any("collinear" in w for w in warned(IdentifiabilityLimits(max_corr=1e-6)))


@pytest.mark.parametrize(("field", "value", "need"), [
    ("max_rel_se", 0.0, "> 0"), ("max_rel_se", True, "> 0"), ("max_corr", 1.5, "in (0, 1]"),
    ("max_corr", math.nan, "in (0, 1]"), ("max_condition", 0.5, ">= 1"),
    ("max_condition", "1e4", ">= 1")])
def test_limits_refuse_a_bad_value_naming_the_field(field, value, need):
    with pytest.raises(ValueError) as info:
        IdentifiabilityLimits(**{field: value})
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{field}: must be a number {need}, got "), text
