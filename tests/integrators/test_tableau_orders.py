"""``order_of`` decides every one of the 17 order conditions (rooted trees up to order 5).

The shipped tableaus (RK4, DOPRI5) fail their first unmet condition at the first tree of the
next order, so a wrong entry in the table of tree orders or of the gammas (1/gamma = the
condition's value) for any later tree would never show with them. Here, for each tree k in
turn, a random explicit tableau with 18 stages (enough for the 17 elementary weights to be
independent) gets weights b that meet the conditions of trees 0..k-1 exactly and miss tree
k by 1e-6 (far above order_of's 1e-10 tolerance): its order must be (order of tree k) - 1.
The same for the error weights e (conditions e . phi = 0). The elementary weights are written
here from their definitions (Butcher), independently of the tableau module.
"""

import numpy as np
import pytest

from foldfin.integrators import order_of

TREES = (  # (order of the tree, gamma of the tree)
    (1, 1), (2, 2), (3, 3), (3, 6), (4, 4), (4, 8), (4, 12), (4, 24),
    (5, 5), (5, 10), (5, 15), (5, 30), (5, 20), (5, 20), (5, 40), (5, 60), (5, 120))


def elementary_weights(a, c):
    """Phi (17 x s): b . Phi[k] = 1 / gamma_k is tree k's condition."""
    ac = a @ c
    ac2 = a @ c**2
    aac = a @ ac
    return np.array([np.ones_like(c), c, c**2, ac, c**3, c * ac, ac2, aac, c**4, c**2 * ac,
                     c * ac2, c * aac, ac**2, a @ c**3, a @ (c * ac), a @ ac2, a @ aac])


@pytest.fixture(scope="module")
def tableau():
    rng = np.random.default_rng(17)
    s = 18
    a = np.tril(rng.uniform(0.0, 0.25, size=(s, s)), -1)
    c = a.sum(axis=1)
    return a, c, elementary_weights(a, c)


@pytest.mark.parametrize("k", range(len(TREES)))
def test_first_unmet_condition_sets_the_order(tableau, k):
    a, c, phi = tableau
    target = np.array([1.0 / g for _, g in TREES[:k + 1]])
    target[k] += 1e-6  # tree k missed, every earlier one met
    b = np.linalg.lstsq(phi[:k + 1], target, rcond=None)[0]
    # solvable: 17 independent weights of 18 stages; the weights grow to ~500 for the last
    # trees, so round-off leaves ~1e-12, a decade below order_of's tolerance 1e-10 (the missed
    # condition is 1e-6 off, four decades above it)
    assert np.max(np.abs(phi[:k + 1] @ b - target)) < 1e-11
    miss = np.zeros(k + 1)
    miss[k] = 1e-6
    e = np.linalg.lstsq(phi[:k + 1], miss, rcond=None)[0]
    order, err_order = order_of(a, b, c, e)
    assert (order, err_order) == (TREES[k][0] - 1, TREES[k][0] - 1)


def test_all_conditions_met_is_order_5(tableau):
    a, c, phi = tableau
    b = np.linalg.lstsq(phi, [1.0 / g for _, g in TREES], rcond=None)[0]
    e = np.zeros_like(b)
    e[-1] = 1e-30  # non-zero but below every tolerance: an embedded pair of order 5
    assert order_of(a, b, c, e) == (5, 5)
