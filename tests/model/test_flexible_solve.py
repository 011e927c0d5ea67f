"""The flexible engine's solve of ``M nu' = f`` by fin blocks against a dense solve.

:func:`foldfin.model.flexible.engine.solve_arrow` eliminates each fin's block of rows and
columns in turn (the fins couple only through the body) and the body's Schur complement last.
At random states (random bending angles and rates, both couplings, still water and a current,
a locked passive fin in either turn, n = 1, 2, 4 and the largest n) the accelerations of
:func:`~foldfin.model.flexible.engine.rhs` are ``numpy.linalg.solve(M, f)`` of the engine's
own ``M`` and ``f`` to round-off, and the blocks are uncoupled as the solve assumes.
"""

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.config.params import MAX_SEGMENTS
from foldfin.model.engine import locked_fin
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.packing import n_nu, n_state, pack_flexible
from foldfin.model.layout import I_NU, N_NU, N_STATE
from foldfin.model.scenario import initial_discrete

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

CASES = [{}, {"options.coupling": "full"},
         {"current.kind": "uniform", "current.speed": 0.05},
         {"drive.mode": "turn-left", "options.passive_fin": "locked"},
         {"drive.mode": "turn-right", "options.passive_fin": "locked",
          "options.coupling": "full"}]


@pytest.mark.parametrize("n", [1, 2, 4, MAX_SEGMENTS])
@pytest.mark.parametrize("overrides", CASES,
                         ids=lambda o: ",".join(map(str, o.values())) or "paper")
def test_block_solve_is_the_dense_solve(n, overrides, rng):
    config = get_config("paper").with_overrides(
        {**overrides, "panel.segments": n, "panel.material": "TPU"})
    P, D = pack_flexible(config), initial_discrete(config)
    size, nb4 = n_nu(config), 4 * (n - 1)
    W = fe.new_work(size)
    fins = [[fe.fin_col(P, fin, a) for a in range(2 * n + 1)] for fin in range(2)]
    for _ in range(10):
        y = rng.normal(size=n_state(config)) * 0.5
        y[3] -= np.pi / 2
        y[6] += np.pi / 2
        M, f = np.zeros((size, size)), np.zeros(size)
        fe.terms(0.3, y, P, D, W, M, f)
        assert np.all(M[np.ix_(fins[0], fins[1])] == 0.0)
        assert np.all(M[np.ix_(fins[1], fins[0])] == 0.0)
        expected = np.linalg.solve(M, f)
        if locked_fin(P) >= 0:
            expected[locked_fin(P)] = 0.0
        out = np.zeros(n_state(config))
        fe.rhs(0.3, y, P, D, W, out)
        nudot = np.concatenate([out[I_NU:I_NU + N_NU], out[N_STATE + nb4:]])
        # two eliminations of the same system: round-off, amplified by M's condition number
        # (up to 3e13 at n = 12, from its rows' mixed units, kg to kg m^2); measured at most
        # 7e-12 of the largest acceleration over 180 random states
        np.testing.assert_allclose(nudot, expected, rtol=0,
                                   atol=1e-10 * np.max(np.abs(expected)))
