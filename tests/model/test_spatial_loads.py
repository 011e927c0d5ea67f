"""The six-DOF body's loads as six numbers: the fused multiply-add, R(q)'s sums, C_RB(nu) nu and
C_A(nu) nu from flat parameter blocks, the hull's damping and g(eta), each against an
independent evaluation."""

from fractions import Fraction

import numpy as np
import pytest
from numba import njit

from foldfin.config.params import Config
from foldfin.model.spatial.added_mass import added_mass_coriolis, added_mass_coriolis_load
from foldfin.model.spatial.damping import hull_damping
from foldfin.model.spatial.fused import fma
from foldfin.model.spatial.kinematics import rotation
from foldfin.model.spatial.restoring import restoring
from foldfin.model.spatial.rigid_body import (
    inertia_about_origin,
    rigid_body_coriolis,
    rigid_body_coriolis_load,
)

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

RNG = np.random.default_rng(19)


@njit(cache=False)
def fused(a, b, c):
    return fma(a, b, c)


def exact_fma(a, b, c):
    """a b + c rounded once to the nearest float (Fraction is exact, float() rounds once)."""
    return float(Fraction(a) * Fraction(b) + Fraction(c))


def test_fma_rounds_once():
    a, b = 1.0 + 2.0**-30, 1.0 - 2.0**-30  # a b = 1 - 2^-60 exactly
    assert a * b - 1.0 == 0.0  # two roundings lose the product's last bits
    assert fused(a, b, -1.0) == -(2.0**-60)
    for a, b, c in RNG.normal(size=(200, 3)):
        assert fused(a, b, c) == exact_fma(a, b, c)


def test_rotation_sums_its_square_by_fused_multiply_adds():
    for q in RNG.normal(size=(50, 4)):
        q /= np.linalg.norm(q)
        s = [[0.0, -q[3], q[2]], [q[3], 0.0, -q[1]], [-q[2], q[1], 0.0]]
        r = rotation(q)
        for i in range(3):
            for j in range(3):
                acc = 0.0
                for k in range(3):
                    acc = exact_fma(s[i][k], s[k][j], acc)
                expected = ((1.0 if i == j else 0.0) + 2.0 * q[0] * s[i][j]) + 2.0 * acc
                assert r[i, j] == expected, (q, i, j)
        # and it is a rotation to round-off: q's norm is 1 to an ulp, each entry of R carries
        # a few ulps and R R^T sums three products of them (7.6 ulps of 1 at most over 2e4
        # random quaternions; 4e-15 is 18 ulps)
        assert np.allclose(r @ r.T, np.eye(3), rtol=0.0, atol=4e-15)


def test_coriolis_loads_from_flat_blocks_equal_the_matrices_times_nu():
    # non-symmetric blocks, so that a transposed index cannot pass; the matrix products sum
    # in another order, so they agree to a few ulps of the largest term (1e-15 relative)
    for _ in range(20):
        ma = RNG.normal(size=(6, 6))
        inertia = RNG.normal(size=(3, 3))
        r_g = RNG.normal(size=3)
        nu = RNG.normal(size=6)
        m = 0.5 + RNG.random()
        scale_a = np.abs(ma).max() * np.abs(nu).max() ** 2
        np.testing.assert_allclose(added_mass_coriolis_load(ma.ravel(), nu),
                                   added_mass_coriolis(ma, nu) @ nu, rtol=0.0,
                                   atol=1e-14 * scale_a)
        scale_rb = (m * (1 + np.abs(r_g).max()) + np.abs(inertia).max()) \
            * np.abs(nu).max() ** 2
        np.testing.assert_allclose(
            rigid_body_coriolis_load(m, r_g, inertia.ravel(), nu),
            rigid_body_coriolis(m, r_g, inertia, nu[3:6]) @ nu, rtol=0.0,
            atol=1e-14 * scale_rb)


def test_inertia_block_is_read_row_by_row():
    config = Config().with_overrides({"body3d.cg_x": 0.003, "body3d.cg_y": -0.002})
    inertia = inertia_about_origin(config)
    nu = np.array([0.0, 0.0, 0.0, 0.3, -0.2, 0.5])  # pure rotation: w x (I_o w) is left
    w = nu[3:6]
    expected = np.cross(w, inertia @ w)
    got = rigid_body_coriolis_load(0.0, np.zeros(3), inertia.ravel(), nu)
    np.testing.assert_allclose(got[3:6], expected, rtol=1e-15, atol=1e-18)
    assert got[:3] == (0.0, 0.0, 0.0)


def test_hull_damping_and_restoring_are_six_numbers_of_the_closed_forms():
    rho, area, cd, cl, cm, cmp, kp, kpp = 1000.0, 0.02, 0.3, 0.5, 0.01, 0.02, 1e-4, 2e-4
    u, v, w, p, q, r = 0.12, -0.03, 0.04, 0.5, -0.4, 0.3
    tau = hull_damping(np.array([u, v, w, p, q, r]), rho, area, cd, cl, cm, cmp, kp, kpp)
    assert isinstance(tau, tuple) and len(tau) == 6
    speed = np.sqrt(u * u + v * v + w * w)
    cross = np.hypot(v, w)
    lift = 0.5 * rho * area * cl * np.arctan2(cross, abs(u)) * speed
    drag = -0.5 * rho * area * cd * speed
    expected = [drag * u + lift * cross, drag * v - lift * u * v / cross,
                drag * w - lift * u * w / cross, -kp * p - kpp * p * abs(p),
                -cmp * q * abs(q), -cm * r * abs(r)]
    np.testing.assert_allclose(tau, expected, rtol=1e-14)  # the same terms, other groupings
    rot = rotation(np.array([0.9, 0.1, -0.3, 0.2]) / np.linalg.norm([0.9, 0.1, -0.3, 0.2]))
    r_g, r_b = np.array([0.001, -0.002, -0.005]), np.array([0.0, 0.0, 0.001])
    g = restoring(rot, 2.0, 2.1, r_g, r_b)
    k = rot.T @ np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(g, np.concatenate([-(2.1 - 2.0) * k,
                                                  -np.cross(2.1 * r_b - 2.0 * r_g, k)]),
                               rtol=1e-13, atol=1e-18)
