"""Conformance over every preset: finite, deterministic, well-posed mass matrices."""

import itertools

import numpy as np
import pytest

from foldfin.config.presets import FIN_TYPES, PRESETS, get_config
from foldfin.model import engine, packing, scenario
from foldfin.model.reference import ReferenceModel
from foldfin.paper_values import get as paper_value
from foldfin.simulation import simulate

CASES = list(itertools.product(PRESETS, FIN_TYPES))


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        y = rng.normal(size=20) * 0.8
        y[3] -= np.pi / 2
        y[6] += np.pi / 2
        yield y


@pytest.mark.parametrize("preset,fin", CASES)
def test_mass_matrices_positive_definite(preset, fin):
    """The multibody mass matrix (body with added mass + fins) is symmetric positive definite at
    every state; the fully coupled assembled matrix, with the Morison added mass, is too; the
    paper's one-way coupling gives a non-symmetric but well-conditioned matrix whose fin block is
    symmetric positive definite."""
    config = get_config(preset, fin)
    full = config.with_overrides({"options.coupling": "full"})
    ref = ReferenceModel(config)
    P_paper, P_full = packing.pack(config), packing.pack(full)
    D = scenario.initial_discrete(config)
    W = engine.new_work()
    for y in random_states(10, hash((preset, fin)) % 2**32):
        m_sys = ref.system_mass(y)
        assert np.allclose(m_sys, m_sys.T, rtol=0, atol=1e-15)  # symmetric to round-off
        assert np.linalg.eigvalsh(m_sys).min() > 0
        M, f = np.empty((9, 9)), np.empty(9)
        engine.assemble(0.3, y, P_full, D, M, f, W, False)
        assert np.max(np.abs(M - M.T)) <= 1e-14 * np.max(np.abs(M))
        assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() > 0
        engine.assemble(0.3, y, P_paper, D, M, f, W, False)
        fin_block = M[3:, 3:]
        assert np.max(np.abs(fin_block - fin_block.T)) <= 1e-14 * np.max(np.abs(fin_block))
        assert np.linalg.eigvalsh(0.5 * (fin_block + fin_block.T)).min() > 0
        # body (~1 kg) vs fin panel (~1e-6 kg m^2): condition ~1e7 is the physics, 1e10 a bug
        assert np.linalg.cond(M) < 1e10
        assert np.all(np.isfinite(f))


@pytest.mark.parametrize("preset,fin", CASES)
def test_runs_are_finite_and_deterministic(preset, fin):
    config = get_config(preset, fin).with_overrides({"run.duration": 6.0})
    a, b = simulate(config), simulate(config)
    assert a.ok and b.ok, (a.message, b.message)
    for name in a.names:
        assert np.all(np.isfinite(a[name])), name
        assert np.array_equal(a[name], b[name]), name  # bitwise
    # every fin type swims forwards, at a speed of the paper's order: not above its highest
    # (0.231 m/s, T2 at 0.75 Hz, Sec. 5.1) and not below 0.4 of it. The model's slowest
    # steady case at 0.75 Hz (literal T4) is 0.48 of it, over t = 3-6 s 0.11 m/s; a
    # wrong soft side (power-trailing) gives 0.21 of it (docs/model.md)
    top = paper_value("straight_speed_max").value
    assert 0.4 * top < np.mean(a["v_x"][a.time > 3]) < top
