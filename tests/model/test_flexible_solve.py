"""The flexible engine's solve of ``M nu' = f`` by fin blocks against a dense solve.

:func:`foldfin.model.flexible.engine.solve_arrow` eliminates each fin's block of rows and
columns in turn (the fins couple only through the body) and the body's Schur complement last.
At random states (random bending angles and rates, both couplings, still water and a current,
a locked passive fin in either turn, n = 1, 2, 4 and the largest n) the accelerations of
:func:`~foldfin.model.flexible.engine.rhs` are ``numpy.linalg.solve(M, f)`` of the engine's
own ``M`` and ``f`` to round-off, and the blocks are uncoupled as the solve assumes. On the
lowest clamped modes (``panel.modes`` > 0) the same fin-block solve of the projected system
is ``T numpy.linalg.solve(T^T M T, T^T f)`` at random systems of the engine's structure
(random positive definite fin blocks over mixed scales, a locked fin in either turn).
"""

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.config.params import MAX_SEGMENTS
from foldfin.model.engine import lock_fin, locked_fin
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.modes import STRIDE
from foldfin.model.flexible.packing import F_PHI, n_nu, n_state, pack_flexible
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
        for fin in range(2):  # a panel's bending rates meet neither the other panel nor its gamma
            for k in range(2):
                own = fins[fin][k * (n - 1):(k + 1) * (n - 1)]
                other = fins[fin][(1 - k) * (n - 1):(2 - k) * (n - 1)] + [fins[fin][2 * n - k]]
                assert np.all(M[np.ix_(own, other)] == 0.0)
                assert np.all(M[np.ix_(other, own)] == 0.0)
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


def arrow_system(P, n, rng):
    """A random ``M`` (N_NU + 4 (n - 1) square) with the engine's structure: sums of parts
    ``g g^T``, each part moving with the body, one fin's theta and one panel's gamma and
    bending rates, or a hinge bar with the body and its theta (so every fin block is
    symmetric positive definite and the fins and the two panels of a fin meet only through
    the body and the fin's theta), scaled as ``S M S`` over four
    decades as the engine's mixed units are (``S`` one factor per rigid speed and one per
    panel, so that ``S T = T S_k``); a locked fin's column by the engine's
    :func:`~foldfin.model.engine.lock_fin`. Returns ``M`` and the diagonal of ``S``."""
    nb = n - 1
    size = N_NU + 4 * nb
    M = np.diag(rng.uniform(0.5, 2.0, size))
    for p in range(6):  # the four panels' parts, then the two hinge bars
        if p < 4:
            theta, gamma = fe.fin_col(P, p // 2, 2 * nb), fe.fin_col(P, p // 2, 2 * nb + 1 + p % 2)
            cols = [0, 1, 2, theta, gamma] + [N_NU + p * nb + a for a in range(nb)]
        else:
            cols = [0, 1, 2, fe.fin_col(P, p - 4, 2 * nb)]
        for _ in range(len(cols) + 2):
            g = np.zeros(size)
            g[cols] = rng.normal(size=len(cols))
            M += np.outer(g, g)
    scale = np.concatenate([10.0 ** rng.uniform(-1, 1, N_NU),
                            np.repeat(10.0 ** rng.uniform(-1, 1, 4), nb)])
    M = scale[:, None] * M * scale[None, :]
    lock_fin(P, M)
    return M, scale


def reduction(P, n, k):
    """``T``: the identity on the rigid robot's speeds, ``Phi_k`` (packed) on each panel's
    bending rates."""
    nb = n - 1
    phi = np.array([[P[F_PHI + a * STRIDE + i] for i in range(k)] for a in range(nb)])
    T = np.zeros((N_NU + 4 * nb, N_NU + 4 * k))
    T[:N_NU, :N_NU] = np.eye(N_NU)
    for p in range(4):
        T[N_NU + p * nb:N_NU + (p + 1) * nb, N_NU + p * k:N_NU + (p + 1) * k] = phi
    return T


@pytest.mark.parametrize(("n", "k"), [(2, 1), (4, 1), (4, 2), (4, 3), (6, 1), (6, 2),
                                      (MAX_SEGMENTS, 3)])
@pytest.mark.parametrize("overrides", CASES[:1] + CASES[3:],
                         ids=lambda o: ",".join(map(str, o.values())) or "paper")
def test_reduced_block_solve_is_the_dense_reduced_solve(n, k, overrides, rng):
    config = get_config("paper").with_overrides(
        {**overrides, "panel.segments": n, "panel.material": "TPU", "panel.modes": k})
    P = pack_flexible(config)
    T = reduction(P, n, k)
    for _ in range(10):
        M, scale = arrow_system(P, n, rng)
        f = rng.normal(size=M.shape[0])
        A = T.T @ M @ T
        expected = T @ np.linalg.solve(A, T.T @ f)
        x = np.zeros_like(f)
        fe.solve(P, M.copy(), f.copy(), x, n - 1)
        # two backward-stable eliminations of A; elimination without exchanges (the fin
        # blocks' pivots: positive definite, or the lock's -1) does not see a diagonal
        # scaling, so each solution is within a small multiple of size * eps * cond(D A D)
        # of the exact one in the scaled speeds S x = T S_k z (D the Jacobi scaling;
        # cond(D A D) here 3 to 5e3). Measured: at most 4.5 times that over 450 draws
        # (n = 2 .. 12, a locked fin); 100 leaves room, and stays below 1e-8, far under the
        # error of any wrong entry of the reduced system
        d = 1.0 / np.sqrt(np.abs(np.diag(A)))
        tol = 100 * A.shape[0] * np.finfo(float).eps * np.linalg.cond(d[:, None] * A * d)
        assert tol < 1e-8
        np.testing.assert_allclose(scale * x, scale * expected, rtol=0,
                                   atol=tol * np.max(np.abs(scale * expected)))
