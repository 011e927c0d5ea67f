"""The bending panels' eigenvalues at a state: the Schur complement of the springs' modes
against a system solved by hand, and against the eigenvalues of the engine's own Jacobian."""

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.integrators import DOPRI5
from foldfin.integrators.stability import step_limit
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.spectrum import bending_eigenvalues, eigenvalues_of
from foldfin.simulation import Stepper

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")


def test_one_joint_on_a_free_body_is_the_quadratic_of_its_schur_mass():
    # a free body (no spring) carrying one spring-damper joint: its rate follows the joint's
    # inertially, so the joint sees the mass m_b - c^2 / m_r; two roots of S l^2 + b l + k
    config = get_config("paper").with_overrides({"panel.segments": 2})
    m_r, c, m_b, k, b = 2.0, 0.3, 0.1, 50.0, 0.4
    M = np.array([[m_r, c], [c, m_b]])
    S = m_b - c * c / m_r
    expected = np.roots([S, b, k])
    # one bending column (the second), its spring and damper
    got = eigenvalues_of(config, M, np.array([1]), np.array([[k]]), np.array([[b]]))
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), rtol=1e-13)


def jacobian_eigenvalues(stepper, t):
    """The eigenvalues (rad/s) of the engine's whole right-hand side's Jacobian at the
    stepper's state, by central differences."""
    y, n = stepper.y, stepper.y.size
    J = np.zeros((n, n))
    for i in range(n):
        e = 1e-7 * max(1.0, abs(y[i]))
        fp, fm = np.zeros(n), np.zeros(n)
        yp, ym = y.copy(), y.copy()
        yp[i] += e
        ym[i] -= e
        fe.rhs(t, yp, stepper.P, stepper.D, stepper.W, fp)
        fe.rhs(t, ym, stepper.P, stepper.D, stepper.W, fm)
        J[:, i] = (fp - fm) / (2 * e)
    return np.linalg.eigvals(J)


@pytest.mark.parametrize("overrides", [{}, {"options.coupling": "full"},
                                       {"panel.material": "PET", "panel.segments": 3}],
                         ids=["TPU n=4", "full coupling", "PET n=3"])
def test_the_fastest_mode_is_the_engines_own(overrides):
    config = get_config("paper").with_overrides(
        {"panel.segments": 4, "panel.material": "TPU", **overrides})
    stepper = Stepper(config)
    ours = bending_eigenvalues(config, 0.0, stepper.y, stepper.P, stepper.D, stepper.W)
    assert ours.size == 2 * 4 * (config.panel.segments - 1)
    theirs = jacobian_eigenvalues(stepper, 0.0)
    # the springs' fastest mode is the whole robot's: the servo, the fold joints' springs and
    # the body are tens of rad/s against thousands, and the fluid's drag adds damping of
    # ~0.5 % of |lambda| to it (measured); |lambda| to 1e-3, and the limit DOPRI5 takes from it
    # (its radius turns with the damping) to 2 %
    assert np.max(np.abs(ours)) == pytest.approx(np.max(np.abs(theirs)), rel=1e-3)
    assert step_limit(DOPRI5, ours)[0] == pytest.approx(step_limit(DOPRI5, theirs)[0], rel=0.02)


def test_one_kept_mode_is_slower_than_the_whole_chain():
    # the lowest clamped mode alone: 8 eigenvalues, far below the chain's fastest, and above
    # its lowest (Rayleigh-Ritz: a constraint raises the frequencies; measured 796 and 584
    # rad/s against the chain's fastest 6148)
    base = get_config("paper").with_overrides({"panel.segments": 4, "panel.material": "TPU"})
    one = base.with_overrides({"panel.modes": 1})
    chain = Stepper(base)
    reduced = Stepper(one)
    full = bending_eigenvalues(base, 0.0, chain.y, chain.P, chain.D, chain.W)
    kept = bending_eigenvalues(one, 0.0, reduced.y, reduced.P, reduced.D, reduced.W)
    assert kept.size == 8
    assert np.max(np.abs(kept)) < 0.2 * np.max(np.abs(full))
    assert np.min(np.abs(kept)) >= np.min(np.abs(full)) * (1 - 1e-9)
