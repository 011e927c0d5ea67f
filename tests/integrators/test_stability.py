"""The explicit methods' stability polynomials, radii and step limits against known values and
against the methods' own stages applied to ``y' = lambda y``."""

import math

import numpy as np
import pytest

from foldfin.integrators import DOPRI5, RK4
from foldfin.integrators.stability import stability_polynomial, stability_radius, step_limit


def stage_growth(tableau, z):
    """One step of ``tableau`` on ``y' = lambda y`` from ``y = 1``, ``z = h lambda``, stage by
    stage (independent of :func:`stability_polynomial`)."""
    k = np.zeros(tableau.stages, dtype=complex)
    for i in range(tableau.stages):
        k[i] = z * (1.0 + tableau.a[i, :i] @ k[:i])
    return 1.0 + tableau.b @ k


def test_the_polynomials_are_the_known_ones():
    # RK4: the Taylor polynomial of e^z to degree 4; DOPRI5: degree 5, then z^6 / 600 (its
    # 5th-order weights; HNW I, Sec. II.5), and no z^7 (b_7 = 0). Exact rationals: 1e-15
    np.testing.assert_allclose(stability_polynomial(RK4),
                               [1 / math.factorial(k) for k in range(5)], rtol=1e-15)
    np.testing.assert_allclose(stability_polynomial(DOPRI5),
                               [*(1 / math.factorial(k) for k in range(6)), 1 / 600, 0.0],
                               rtol=1e-14, atol=1e-17)


@pytest.mark.parametrize("tableau", [RK4, DOPRI5], ids=lambda t: t.name)
def test_the_polynomial_is_one_step_of_the_stages(tableau, rng):
    z = rng.normal(size=20) + 1j * rng.normal(size=20)
    np.testing.assert_allclose(np.polynomial.polynomial.polyval(z, stability_polynomial(tableau)),
                               [stage_growth(tableau, w) for w in z], rtol=1e-13)


def test_the_radii_are_the_known_ones():
    # RK4 on the imaginary axis: |R(iy)|^2 = 1 - y^6/72 + y^8/576, = 1 at y = sqrt(8); the real
    # axis: -2.7853 (HNW I, Sec. IV.2, Table 2.1: 2.785); DOPRI5's real axis: 3.3066 (ibid.).
    # The bisection stops at 1e-12; the tabulated values are given to 4-5 figures
    assert stability_radius(RK4, math.pi / 2) == pytest.approx(math.sqrt(8), abs=1e-9)
    assert stability_radius(RK4, math.pi) == pytest.approx(2.7853, abs=1e-4)
    assert stability_radius(DOPRI5, math.pi) == pytest.approx(3.3066, abs=1e-4)
    for tableau in (RK4, DOPRI5):  # every ray into the right half-plane leaves at once
        assert stability_radius(tableau, 0.3) == 0.0
        assert stability_radius(tableau, -0.3) == 0.0


@pytest.mark.parametrize("tableau", [RK4, DOPRI5], ids=lambda t: t.name)
@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3, 1.0])
def test_a_damped_mode_stays_bounded_below_the_limit_and_grows_above(tableau, zeta):
    omega = 6000.0
    lam = omega * complex(-zeta, math.sqrt(1.0 - zeta ** 2))
    h, which = step_limit(tableau, np.array([lam, lam.conjugate(), 0.0, -10.0]))
    assert which in (lam, lam.conjugate())
    # one step of the stages 1 % either side of the limit: |R| <= 1 below, > 1 above (a radius
    # wrong by more than 1 % puts both on one side)
    assert abs(stage_growth(tableau, 0.99 * h * lam)) <= 1.0
    assert abs(stage_growth(tableau, 1.01 * h * lam)) > 1.0


def test_only_decaying_modes_bound_the_step():
    assert step_limit(RK4, np.array([0.0, 5.0 + 100j, 1e9])) == (math.inf, pytest.approx(
        complex(math.nan, math.nan), nan_ok=True))
    h, which = step_limit(RK4, np.array([-1.0, -100.0, 3.0 + 1e6j]))
    assert which == -100.0 and h == pytest.approx(2.785293563405 / 100.0, rel=1e-10)
