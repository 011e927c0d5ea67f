"""Bench estimators (Sec. 4.2): stiffness, free-decay damping, Table I."""

from __future__ import annotations

import math

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from foldfin.cli.identify import register
from foldfin.config.params import FinPanel
from foldfin.identification.bench import (
    bench_table,
    damped_oscillation,
    fit_free_decay,
    fit_stiffness,
    table_markdown,
)
from foldfin.identification.synthetic import BENCH_FINS, write_bench_records

J_P = FinPanel().inertia_about_joint  # 8.5e-7 kg m^2
K_F, K_B, B_F = 0.36e-3, 8.8e-3, 4.9e-6  # N m/rad, N m/rad, N m s/rad


def load_test(rng, noise=2e-6):
    theta = np.radians(np.arange(-25.0, 25.01, 2.5))
    tau = np.where(theta >= 0, K_F * theta, K_B * theta) + rng.normal(0, noise, theta.size)
    return theta, tau


def decay_trace(rng, noise_deg=0.1, k=K_F, b=B_F):
    t = np.arange(0.0, 2.0, 1 / 240)
    x = damped_oscillation(t, stiffness=k, damping=b, inertia=J_P, amplitude=math.radians(15),
                           baseline=math.radians(3))
    return t, x + rng.normal(0.0, math.radians(noise_deg), t.size)


def test_damped_oscillation_is_the_analytic_solution():
    t = np.linspace(0, 1, 2001)
    x = damped_oscillation(t, stiffness=K_F, damping=B_F, inertia=J_P, amplitude=0.2)
    v = np.gradient(x, t)
    a = np.gradient(v, t)
    resid = J_P * a[5:-5] + B_F * v[5:-5] + K_F * x[5:-5]
    assert np.max(np.abs(resid)) < 1e-3 * K_F * 0.2  # finite differences only
    h = t[1] - t[0]
    v0 = (-3 * x[0] + 4 * x[1] - x[2]) / (2 * h)  # second-order one-sided: released from rest
    assert x[0] == pytest.approx(0.2) and v0 == pytest.approx(0.0, abs=1e-4)


def test_stiffness_within_5_percent_and_standard_errors_cover():
    # Coverage: over 200 noisy repetitions the 95 % interval (1.96 se) must contain the truth
    # in 88-100 % of them (binomial sd of the rate at 95 % and n = 200 is 1.5 %, so 88 % is
    # ~4.5 sd below): the standard errors are neither too small nor wildly too large
    # (a too-large se would also pass, so the mean |error|/se is checked to be ~0.8 too).
    hits = {"soft": 0, "stiff": 0}
    ratios = []
    for seed in range(200):
        theta, tau = load_test(np.random.default_rng(seed))
        est = fit_stiffness(theta, tau)
        for side, k, se in (("soft", K_F, est.k_soft_se), ("stiff", K_B, est.k_stiff_se)):
            hits[side] += abs(getattr(est, f"k_{side}") - k) <= 1.96 * se
            ratios.append(abs(getattr(est, f"k_{side}") - k) / se)
        if seed == 0:
            assert est.k_soft == pytest.approx(K_F, rel=0.05)
            assert est.k_stiff == pytest.approx(K_B, rel=0.05)
    assert all(0.88 <= h / 200 <= 1.0 for h in hits.values()), hits
    # E|z| = sqrt(2/pi) = 0.80 for a normal z; a 20 % band allows for the t-distribution
    assert 0.64 < float(np.mean(ratios)) < 0.96


def test_free_decay_damping_within_5_percent_and_se_covers():
    # b_f from 100 noisy traces (0.1 deg noise on 15 deg): each within 5 %, and the interval
    # (1.96 se, k known exactly here) covers the truth in 85-100 % of them (binomial sd 2.2 %
    # at n = 100, so 85 % is ~4.5 sd below 95 %).
    hits = 0
    for seed in range(100):
        t, x = decay_trace(np.random.default_rng(seed))
        est = fit_free_decay(t, x, inertia=J_P, stiffness=K_F)
        assert est.damping == pytest.approx(B_F, rel=0.05)
        hits += abs(est.damping - B_F) <= 1.96 * est.damping_se
    assert 0.85 <= hits / 100 <= 1.0, hits


def test_free_decay_exact_relation_and_the_paper_approximation():
    t, x = decay_trace(np.random.default_rng(1), noise_deg=0.0)
    est = fit_free_decay(t, x, inertia=J_P, stiffness=K_F)
    zeta = B_F / (2 * math.sqrt(K_F * J_P))
    # noise-free: the extreme refinement is the only error (a local parabola): 0.2 %
    assert est.zeta == pytest.approx(zeta, rel=2e-3)
    assert est.delta == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=2e-3)
    # the paper's b_f ~ sqrt(kJ) delta / pi is high by exactly 1/sqrt(1 - zeta^2) - 1
    assert est.approximation_bias == pytest.approx(1 / math.sqrt(1 - est.zeta**2) - 1,
                                                   rel=1e-9)
    assert est.damping_paper > est.damping
    # the frequency alone gives k back (J_p w_n^2): a consistency check on the stiffness
    assert est.stiffness_dynamic == pytest.approx(K_F, rel=5e-3)


def test_free_decay_refuses_a_trace_without_decay():
    t = np.arange(0, 2, 1 / 240)
    with pytest.raises(ValueError, match="peak-to-peak|decay"):
        fit_free_decay(t, 1e-4 * np.random.default_rng(0).normal(size=t.size), inertia=J_P)


def test_table_i_from_a_folder_of_records(tmp_path):
    rng = np.random.default_rng(11)
    for fin, joint in BENCH_FINS.items():
        write_bench_records(tmp_path, fin, joint, rng)
    rows = {r.fin: r for r in bench_table(tmp_path)}
    assert set(rows) == set(BENCH_FINS)
    for fin, (k, kb, b) in BENCH_FINS.items():
        r = rows[fin]
        assert r.k_soft == pytest.approx(k, rel=0.05)
        assert r.k_stiff == pytest.approx(kb, rel=0.05)
        assert r.damping == pytest.approx(b, rel=0.05)
        assert r.joint_overrides()["joint.k_soft"] == r.k_soft
    text = table_markdown(list(rows.values()))
    assert "| A |" in text and "k_f (10⁻³ N m/rad)" in text
    app = typer.Typer()
    register(app)
    out = CliRunner().invoke(app, ["bench-table", str(tmp_path), "--out", str(tmp_path / "o")])
    assert out.exit_code == 0, out.output
    assert (tmp_path / "o" / "table_I.csv").read_text().count("\n") == 3
