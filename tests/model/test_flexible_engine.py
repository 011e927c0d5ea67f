"""The compiled engine of bending panels (:mod:`foldfin.model.flexible.engine`).

* One segment per panel is the rigid model: the right-hand side equals the generated code's
  engine at random states, both couplings, still water and a current, to round-off.
* The stiff limit: holding every bending angle at zero (the constraint that an infinite
  stiffness imposes), the planar rows and columns of M and f give the rigid model's
  accelerations at random states, for n = 2 and 4.
* The bending block of M at the straight, clamped panel without water is the beam module's
  mass matrix (so the beam checks of test_flexible_beam.py hold for the engine).
* Energy with the fluid off (no drag, no added mass, neutrally buoyant panels): kinetic
  energy plus the joints' and the bending springs' energy changes by the motors' work less
  what the rubber joints', the actuator's and the bending dampers dissipate.
* Mirror symmetry: a mirror-symmetric state has no sway or yaw acceleration and mirrored
  fin and bending accelerations.
* The right-hand side compiled for ``UNROLLED_SEGMENTS`` is the code for any n: bitwise the
  same derivative at random states, every bending mode and the first alone, both couplings,
  a current.
"""

import numpy as np
import pytest
from scipy.integrate import trapezoid

from foldfin.config import get_config
from foldfin.model import engine
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.beam import clamped_panel
from foldfin.model.flexible.packing import n_nu, n_state, pack_flexible
from foldfin.model.flexible.segments import segments
from foldfin.model.layout import N_NU, N_STATE
from foldfin.model.packing import pack
from foldfin.model.scenario import initial_discrete
from foldfin.simulation import simulate
from tests.support.energy_balance import balance, fluid_off

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

CASES = [{}, {"options.coupling": "full"},
         {"current.kind": "uniform", "current.speed": 0.05},
         {"options.coupling": "full", "current.kind": "uniform", "current.speed": 0.05}]


def random_state(rng, n):
    y = rng.normal(size=n) * 0.5
    y[3] -= np.pi / 2
    y[6] += np.pi / 2
    return y


@pytest.mark.parametrize("modes", [0, 1])
@pytest.mark.parametrize("overrides", CASES, ids=lambda o: ",".join(o) or "paper")
def test_the_unrolled_segment_count_is_the_code_for_any_count(overrides, modes, rng):
    n = fe.UNROLLED_SEGMENTS
    config = get_config("paper").with_overrides(
        {**overrides, "panel.segments": n, "panel.material": "TPU", "panel.modes": modes})
    P, D = pack_flexible(config), initial_discrete(config)
    size = n_nu(config)
    W, M, K, B = fe.new_work(size), *np.zeros((3, size, size))
    for _ in range(5):
        y = random_state(rng, n_state(config))
        unrolled, generic = np.zeros_like(y), np.zeros_like(y)
        fe.rhs(0.3, y, P, D, W, unrolled)
        # the W-method's hook: the assembly and the solve compiled for any n (and in the cache)
        fe.stiff_terms(0.3, y, P, D, W, generic, M, K, B)
        # the same operations in the same order on the same numbers: no rounding differs
        np.testing.assert_array_equal(unrolled, generic)


@pytest.mark.parametrize("overrides", CASES, ids=lambda o: ",".join(o) or "paper")
def test_one_segment_is_the_rigid_model(overrides, rng):
    config = get_config("paper").with_overrides(overrides)
    P, PF, D = pack(config), pack_flexible(config), initial_discrete(config)
    W, WF = engine.new_work(), fe.new_work(n_nu(config))
    for _ in range(10):
        y = random_state(rng, N_STATE)
        rigid, flexible = np.zeros(N_STATE), np.zeros(N_STATE)
        engine.rhs(0.3, y, P, D, W, rigid)
        fe.rhs(0.3, y, PF, D, WF, flexible)
        # two derivations (generated Lagrange, vector Kane) of the same tree: round-off of the
        # 9 x 9 solve, about 1e-14 of each rate
        np.testing.assert_allclose(flexible, rigid, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize("n", [2, 4])
@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_stiff_limit_is_the_rigid_model(n, coupling, rng):
    rigid_config = get_config("paper").with_overrides({"options.coupling": coupling})
    config = rigid_config.with_overrides({"panel.segments": n})
    P, PF, D = pack(rigid_config), pack_flexible(config), initial_discrete(config)
    W, WF = engine.new_work(), fe.new_work(n_nu(config))
    size = n_nu(config)
    for _ in range(10):
        y = random_state(rng, n_state(config))
        y[N_STATE:] = 0.0  # every panel straight and not bending
        M, f = np.zeros((size, size)), np.zeros(size)
        fe.terms(0.3, y, PF, D, WF, M, f)
        out = np.zeros(N_STATE)
        engine.rhs(0.3, y[:N_STATE], P, D, W, out)
        # the constraint beta = 0 removes the bending rows and columns (their constraint forces
        # are the springs' reactions); the rest is the rigid model's M nu' = f
        reduced = np.linalg.solve(M[:N_NU, :N_NU], f[:N_NU])
        np.testing.assert_allclose(reduced, out[9:18], rtol=1e-11, atol=1e-12)


def test_bending_block_of_the_engine_is_the_clamped_panel():
    config = get_config("paper").with_overrides({"panel.segments": 4,
                                                 "fin_hydro.inertia_coefficient": 0.0})
    PF, D = pack_flexible(config), initial_discrete(config)
    size = n_nu(config)
    M, f = np.zeros((size, size)), np.zeros(size)
    y = np.zeros(n_state(config))
    fe.terms(0.0, y, PF, D, fe.new_work(size), M, f)
    nb = config.panel.segments - 1
    block = M[N_NU:N_NU + nb, N_NU:N_NU + nb]  # panel L1's bending rows
    expected = clamped_panel(segments(config)).mass
    np.testing.assert_allclose(block, expected, rtol=1e-12)


@pytest.fixture(scope="module")
def conservative_run():
    config = fluid_off(**{"panel.segments": 3, "run.duration": 5.4})
    return config, simulate(config)


def test_energy_is_conserved_with_the_fluid_off(conservative_run):
    config, result = conservative_run
    assert result.status == "success"
    energy, work, dissipated, bending = balance(config, result)
    assert dissipated[-1] > 0.01 * work[-1]  # the dampers take a share worth checking
    drift = energy - energy[0] - (work - dissipated)
    # rtol 1e-10 makes the integration error negligible; what is left is the trapezoid rule
    # on the 400 Hz samples of power_in and of the dampers' power (smooth signals at 0.75 Hz
    # with the 30-300 Hz bending in them): 2.3e-5 of the work done, measured, a property of
    # the samples, not of the platform's round-off. The bending dampers' power is 1.5e-3 of
    # it (asserted), so the bound catches an error of 7 % in it (left out, it fails)
    assert bending[-1] > 1.4e-3 * work[-1]
    assert np.max(np.abs(drift)) < 1e-4 * np.max(np.abs(work))
    assert trapezoid(result["power_in"], result.time) > 0  # the motors did work


@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_mirrored_flexible_fins_push_straight(coupling, rng):
    config = get_config("paper").with_overrides({"panel.segments": 3,
                                                 "options.coupling": coupling})
    PF, D = pack_flexible(config), initial_discrete(config)
    W = fe.new_work(n_nu(config))
    nb = config.panel.segments - 1
    for _ in range(10):
        y = random_state(rng, n_state(config))
        y[1] = y[2] = y[10] = y[11] = 0.0  # on the x axis, heading 0, no sway or yaw
        for left, right in ((3, 6), (4, 7), (5, 8), (12, 15), (13, 16), (14, 17)):
            y[left] = -y[right]  # theta_L = -theta_R, gamma_Lk = -gamma_Rk and their rates
        for base in (N_STATE, N_STATE + 4 * nb):
            y[base:base + 2 * nb] = -y[base + 2 * nb:base + 4 * nb]  # beta_L = -beta_R
        out = np.zeros_like(y)
        fe.rhs(0.3, y, PF, D, W, out)
        scale = np.max(np.abs(out))
        # the mirror image of the state is itself: no sway or yaw acceleration, and mirrored
        # fin accelerations, up to round-off of sums of opposite terms
        assert abs(out[10]) < 1e-12 * scale and abs(out[11]) < 1e-12 * scale
        np.testing.assert_allclose(out[15:18], -out[12:15], rtol=0, atol=1e-12 * scale)
        rates = out[N_STATE + 4 * nb:]
        np.testing.assert_allclose(rates[:2 * nb], -rates[2 * nb:], rtol=0, atol=1e-12 * scale)
