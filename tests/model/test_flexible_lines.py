"""The flexible engine's per-segment kinematic lines against the point-by-point reference.

:mod:`foldfin.model.flexible.engine` evaluates each segment's kinematics once and combines
them, affinely in span radius and chord, at the centroids and the strip portions;
tests/support/flexible_reference.py evaluates every point directly. At random states (random
bending angles and rates, both couplings, still water and a current, a locked passive fin,
n = 1, 2, 4 and the largest n; the engine solves M nu' = f fin block by fin block, the
reference in one dense elimination) the mass matrix, the forces, the right-hand side and
the output channels agree to round-off.
"""

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.config.params import MAX_SEGMENTS
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.packing import n_nu, n_state, pack_flexible
from foldfin.model.layout import N_OUT
from foldfin.model.scenario import initial_discrete
from tests.support import flexible_reference as ref

CASES = [{}, {"options.coupling": "full"},
         {"current.kind": "uniform", "current.speed": 0.05},
         {"options.coupling": "full", "current.kind": "uniform", "current.speed": 0.05},
         {"drive.mode": "turn-left", "options.passive_fin": "locked"},
         {"drive.mode": "turn-right", "options.passive_fin": "locked",
          "options.coupling": "full"}]


def random_state(rng, config):
    y = rng.normal(size=n_state(config)) * 0.5
    y[3] -= np.pi / 2
    y[6] += np.pi / 2
    return y


@pytest.mark.parametrize("n", [1, 2, 4, MAX_SEGMENTS])
@pytest.mark.parametrize("overrides", CASES, ids=lambda o: ",".join(o) or "paper")
def test_lines_are_the_pointwise_kinematics(n, overrides, rng):
    config = get_config("paper").with_overrides(
        {**overrides, "panel.segments": n, "panel.material": "TPU"})
    P, D = pack_flexible(config), initial_discrete(config)
    size = n_nu(config)
    W, WR = fe.new_work(size), ref.new_work(size)
    for _ in range(10):
        y = random_state(rng, config)
        M, f, MR, fR = np.zeros((size, size)), np.zeros(size), np.zeros((size, size)), \
            np.zeros(size)
        fe.terms(0.3, y, P, D, W, M, f)
        ref.terms(0.3, y, P, D, WR, MR, fR)
        # the same sums regrouped (a point's terms as line value + r slope + x slope): a few
        # ulps of the largest term of each matrix
        np.testing.assert_allclose(M, MR, rtol=0, atol=1e-13 * np.max(np.abs(MR)))
        np.testing.assert_allclose(f, fR, rtol=0, atol=1e-13 * np.max(np.abs(fR)))
        out, outR = np.zeros(n_state(config)), np.zeros(n_state(config))
        fe.rhs(0.3, y, P, D, W, out)
        ref.rhs(0.3, y, P, D, WR, outR)
        # through the solve of M nu' = f: the round-off above times M's condition number
        np.testing.assert_allclose(out, outR, rtol=1e-9, atol=1e-9 * np.max(np.abs(outR)))
        nudot, nudotR = np.zeros(size), np.zeros(size)
        chans, chansR = np.zeros(N_OUT), np.zeros(N_OUT)
        fe.evaluate(0.3, y, P, D, W, nudot, chans)
        ref.evaluate(0.3, y, P, D, WR, nudotR, chansR)
        np.testing.assert_allclose(chans, chansR, rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(chansR)))
