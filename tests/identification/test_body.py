"""Body coefficients (Sec. 4.4): Lamb's k-factors and the drop-test drag fit."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.identification.body import (
    LAMB_TABLE,
    drop_position,
    fit_drop_test,
    spheroid_added_mass,
    spheroid_k_factors,
)


@pytest.mark.parametrize("ratio, k1, k2, kr", LAMB_TABLE)
def test_k_factors_match_lambs_table(ratio, k1, k2, kr):
    # Lamb (1918) computed the table by hand from hyperbolic tables: 3 decimals (rounding
    # 5e-4) at axis ratios given to two decimals (dk/d(a/b) <= 0.25 near a/b = 1.5: a ratio
    # rounded by 0.005 moves k by <= 1.3e-3). The largest deviation of the closed forms from
    # the table is 2.2e-3 (k2 at a/b = 2.00: 0.7042 against 0.702); 3e-3 allows for it and
    # still catches a wrong formula (adjacent rows differ by >= 0.006, the k's by far more).
    got = spheroid_k_factors(ratio, 1.0)
    assert got == pytest.approx((k1, k2, kr), abs=3e-3)


def test_k_factors_limits():
    assert spheroid_k_factors(1.0, 1.0) == pytest.approx((0.5, 0.5, 0.0), abs=1e-6)
    assert spheroid_k_factors(1.0 + 1e-8, 1.0) == pytest.approx((0.5, 0.5, 0.0), abs=1e-6)
    # a slender body: no axial added mass, a cylinder's transverse (k2 = 1) and rotary (k' = 1)
    k1, k2, kr = spheroid_k_factors(1000.0, 1.0)
    assert k1 < 1e-4 and k2 == pytest.approx(1.0, abs=1e-4) and kr == pytest.approx(1.0,
                                                                                    abs=1e-3)
    with pytest.raises(ValueError):
        spheroid_k_factors(1.0, 2.0)


def test_added_mass_of_the_paper_body_versus_table_ii():
    am = spheroid_added_mass(0.160, 0.026, 1000.0)
    # a/b = 6.15: k1 = 0.0435, k2 = 0.920, k' = 0.770; displaced mass 0.453 kg
    assert am.displaced_mass == pytest.approx(1000 * 4 / 3 * np.pi * 0.16 * 0.026**2)
    assert (am.k1, am.k2, am.k_rot) == pytest.approx((0.0435, 0.9199, 0.7701), abs=1e-4)
    assert (am.m_x, am.m_y, am.j_z) == pytest.approx((0.01971, 0.4168, 0.001834), rel=1e-3)
    # Table II prints m_x = 0.0749, m_y = 0.9145, J_z = 0.0036: 3.8x, 2.2x and 2.0x the
    # spheroid's. Pinned here, documented in docs/identification.md: the paper's values
    # correspond to a displaced mass of ~1 kg (the neutrally buoyant 1.06 kg robot), not to
    # the (a, b) = (0.16, 0.026) m spheroid of the same table, whose volume is 0.45 L.
    assert 0.0749 / am.m_x > 3 and 0.9145 / am.m_y > 2 and 0.0036 / am.j_z > 1.9


MODEL = dict(falling_mass=0.05, body_mass=1.059, added_mass=0.0749, wetted_area=0.0722,
             density=1000.0, gravity=9.81)


def test_drop_position_solves_the_drop_test_equation():
    t = np.linspace(0.0, 3.0, 30001)
    x = drop_position(t, 0.021, 0.5, 0.1, **MODEL)
    v = np.gradient(x, t)
    a = np.gradient(v, t)
    m_tot = MODEL["body_mass"] + MODEL["added_mass"] + MODEL["falling_mass"]
    rhs = MODEL["falling_mass"] * 9.81 - 0.5 * 1000 * 0.0722 * 0.021 * v**2
    moving = t > 0.6
    assert np.max(np.abs(m_tot * a[moving][2:-2] - rhs[moving][2:-2])) < 1e-4
    assert np.all(x[t < 0.5] == 0.1)


def test_drop_test_recovers_a_known_drag_coefficient_within_its_interval():
    # 40 noisy records (0.5 mm at 60 fps): each C_D within 2 % and its 95 % interval covers
    # the truth in 85-100 % of them (binomial sd 3.4 % at n = 40; 85 % is 3 sd below 95 %)
    true_cd, hits = 0.021, 0
    t = np.arange(0.0, 3.4, 1 / 60)
    for seed in range(40):
        rng = np.random.default_rng(seed)
        x = drop_position(t, true_cd, 0.6, 0.12, **MODEL) + rng.normal(0, 5e-4, t.size)
        fit = fit_drop_test(t, x, **MODEL)
        assert fit.drag_coefficient == pytest.approx(true_cd, rel=0.02)
        hits += fit.ci95[0] <= true_cd <= fit.ci95[1]
        assert fit.release_time == pytest.approx(0.6, abs=0.01)
    assert hits >= 34, hits
