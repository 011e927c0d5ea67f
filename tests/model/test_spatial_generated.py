"""The six-DOF robot's generated part kinematics equal the sympy expressions they were printed
from, and the Newton-Euler assembly of the fins' inertia from them equals the Lagrangian
(Kirchhoff's body rows, Lagrange's fin rows) of :mod:`foldfin.model.spatial.derivation`, at
random states (the Kane tree of ``test_spatial_kane`` is the cheap, independent twin of the
second check)."""

import numpy as np
import pytest

from foldfin.config.params import Config
from foldfin.model.layout import GEN_PARAM_NAMES, N_GEN, N_SPATIAL_BODY, N_SPATIAL_NU
from foldfin.model.packing import pack
from foldfin.model.spatial import generated_fins as gen
from foldfin.model.spatial import robot

sp = pytest.importorskip("sympy")
from foldfin.model.spatial import derivation  # noqa: E402  (needs sympy)

P = pack(Config().with_overrides({"panel.material": "TPU"}))
"""The default robot's parameters (its panels' inertia tensors have off-diagonal terms)."""

# The generated code and sympy's lambdified expressions evaluate the same formulas in a
# different order (common subexpressions); each value is a sum of at most a few dozen
# products of O(1) trigonometric factors and parameters, so float64 round-off (2.2e-16) leaves
# them within 1e-13 of the largest value of their kind; 1e-12 keeps a decade of margin and
# fails a wrong sign or a missing term (of order the value itself).
RTOL_SAME_FORMULA = 1e-12


def part_state(rng):
    """(sin, cos) of theta, gamma, beta anywhere, and their rates up to 5 rad/s."""
    angles = rng.uniform(-np.pi, np.pi, 3)
    return np.sin(angles), np.cos(angles), rng.uniform(-5.0, 5.0, 3), angles


@pytest.mark.parametrize("side", derivation.SIDES)
@pytest.mark.parametrize("part", [0, 1, 2])
def test_generated_part_kinematics_equal_symbolic(side, part, rng):
    sym = derivation.symbols()
    (theta, gamma, beta), rates = coordinates(sym, side, part)
    exprs = derivation.part_kinematics(sym, side, part)
    params = [sym["par"][n] for n in GEN_PARAM_NAMES]
    symbolic = sp.lambdify([theta, gamma, beta, *rates, *params], exprs, "numpy")
    compiled = getattr(gen, f"part_{side}{part}")
    for _ in range(20):
        sin, cos, speeds, angles = part_state(rng)
        if part == 0:
            sin[1], cos[1], speeds[1], angles[1] = 0.0, 1.0, 0.0, 0.0
        got = np.array(compiled(sin[0], cos[0], sin[1], cos[1], sin[2], cos[2], *speeds, P))
        want = np.array(symbolic(*angles, *speeds, *P[:N_GEN]), dtype=float)
        assert got.shape == (len(derivation.PART_OUTPUTS),)
        for block in (slice(0, 15), slice(15, 21), slice(21, 27)):  # lengths, inertia, rates
            scale = np.max(np.abs(want[block]))
            np.testing.assert_allclose(got[block], want[block], rtol=0,
                                       atol=RTOL_SAME_FORMULA * scale)


def coordinates(sym, side, part):
    """The part's (theta, gamma, beta) and rates; the hinge base's gamma a placeholder."""
    gamma = sym["ga"][(side, part)] if part else sp.Symbol("gamma_unused")
    gad = sym["gad"][(side, part)] if part else sp.Symbol("gammad_unused")
    return (sym["th"][side], gamma, sym["be"][side]), (sym["thd"][side], gad, sym["bed"][side])


@pytest.mark.slow
def test_newton_euler_fin_inertia_equals_the_lagrangian(rng):
    """The compiled Newton-Euler assembly (:func:`robot.fin_inertia`, every row) equals
    ``M``, ``M_beta beta''`` and ``c`` of :func:`derivation.equations_of_motion` at random
    states, tilts, tilt rates and accelerations; the paper's coupling's fin rows are the same
    rows. About a minute of sympy."""
    sym = derivation.symbols()
    qf, _, nu = derivation.coordinates(sym)
    betas = [sym["be"][k] for k in derivation.SIDES]
    beta_rates = [sym["bed"][k] for k in derivation.SIDES]
    mass, mass_beta, bias = derivation.equations_of_motion(sym)
    params = [sym["par"][n] for n in GEN_PARAM_NAMES]
    args = [*qf, *betas, *nu, *beta_rates, *params]
    f_mass, f_beta, f_bias = (sp.lambdify(args, e, "numpy") for e in (mass, mass_beta, bias))
    got = {0: [], N_SPATIAL_BODY: []}
    want = []
    for _ in range(10):
        q, beta = rng.uniform(-np.pi, np.pi, 6), rng.uniform(-0.8, 0.8, 2)
        speeds = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-2, 2, 3),
                                 rng.uniform(-5, 5, 6)])
        bd, bdd = rng.uniform(-3, 3, 2), rng.uniform(-20, 20, 2)
        values = (*q, *beta, *speeds, *bd, *P[:N_GEN])
        want.append((np.array(f_mass(*values), dtype=float),
                     np.array(f_bias(*values), dtype=float).ravel()
                     + np.array(f_beta(*values), dtype=float) @ bdd))
        for first, terms in got.items():
            M, minus_c = np.zeros((N_SPATIAL_NU, N_SPATIAL_NU)), np.zeros(N_SPATIAL_NU)
            robot.fin_inertia(np.sin(q), np.cos(q), np.sin(beta), np.cos(beta), speeds, bd, bdd,
                              P, M, minus_c, first, np.zeros((6, robot.N_PART_OUT)),
                              np.zeros((2, 3, 6)))
            terms.append((M, -minus_c))
    # entries at their natural scales as in test_spatial_kane: M_ij against sqrt(M_ii M_jj),
    # c_i against the largest |c_i| of the sample (the fin rows are 1e-5 of the body's).
    # Kane's and Lagrange's sums of the same products agree to round-off of a few hundred
    # terms (1e-14); 1e-12 fails a velocity product or an inertia entry 1e-10 off
    c_scale = np.max([np.abs(c) for _, c in want], axis=0)
    for first, terms in got.items():
        rows = slice(first, N_SPATIAL_NU)
        for (m_got, c_got), (m_want, c_want) in zip(terms, want, strict=True):
            d = np.sqrt(np.diag(m_want))
            assert np.max(np.abs(m_got - m_want)[rows] / np.outer(d, d)[rows]) < 1e-12
            assert np.max(np.abs(c_got - c_want)[rows] / c_scale[rows]) < 1e-12
            assert not m_got[:first].any() and not c_got[:first].any()
