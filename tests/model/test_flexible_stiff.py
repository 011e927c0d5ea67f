"""The linearly implicit driver's hook of both bending-panel engines (``stiff_terms``,
``stiff_slots``) and runs with the Rosenbrock-W method (``solver.method = "ros34pw2"``).

* The hook's derivative is the right-hand side's, bitwise; its mass matrix is the assembled
  one (a locked fin's row and column the identity's); the slots name each rate's state.
* The springs' block captures the stiff modes: the largest eigenvalues of the approximate
  Jacobian ``[[0, I], [-M^-1 K, -M^-1 B]]`` are those of the right-hand side's numerical
  Jacobian (the chain's tip mode, ~6100 rad/s for TPU).
* A short run with the W-method agrees with DOPRI5 at a tight tolerance on the speed and fin
  channels, planar and six-DOF.
"""

import re

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible import spatial as fs
from foldfin.model.flexible.packing import n_nu, pack_flexible
from foldfin.model.scenario import break_times
from foldfin.simulation import Stepper, state_table

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

ENGINES = {
    "planar": (fe, {}),
    "six-dof": (fs, {"body3d.dynamics": "six-dof"}),
}


def _setup(kind, overrides):
    module, extra = ENGINES[kind]
    config = get_config("paper").with_overrides(
        {"panel.segments": 4, "panel.material": "TPU", **extra, **overrides})
    if kind == "planar":
        P, N = pack_flexible(config), n_nu(config)
        W = fe.new_work(N)
    else:
        P, N = fs.pack_spatial_flexible(config), fs.n_nu(config)
        W = fs.new_work(N)
    return module, config, P, N, W


def _state(config):
    """The state 0.6 s into a DOPRI5 run (the fins folding, the panels bent and ringing)."""
    stepper = Stepper(config)
    breaks = break_times(config)
    stepper.advance(0.6, breaks[breaks <= 0.6], np.array([0.6]))
    return stepper.y.copy(), stepper.D.copy()


@pytest.mark.parametrize("kind", list(ENGINES))
@pytest.mark.parametrize("overrides", [{}, {"drive.mode": "turn-left",
                                            "options.passive_fin": "locked"}],
                         ids=["paper", "locked fin"])
def test_the_hook_is_the_rhs_and_the_assembled_mass_matrix(kind, overrides, rng):
    module, config, P, N, W = _setup(kind, overrides)
    y, D = _state(config)
    n = y.size
    vel, pos = module.stiff_slots(P)
    names = [slot.name for slot in state_table(config)]
    for c in range(N):  # each rate's state is the rate of the position pos names
        if pos[c] >= 0:
            assert names[vel[c]] == names[pos[c]] + "_dot"
    assert sorted(pos[pos >= 0]) == [i for i, nm in enumerate(names)
                                     if re.fullmatch(r"beta_[LR][12]_[0-9]", nm)]
    locked = -1
    for _ in range(3):
        y_k = y + rng.normal(size=n) * 1e-3
        out, want = np.zeros(n), np.zeros(n)
        M, K, B = np.full((N, N), np.nan), np.full((N, N), np.nan), np.full((N, N), np.nan)
        module.stiff_terms(0.6, y_k, P, D, W, out, M, K, B)
        module.rhs(0.6, y_k, P, D, W, want)
        assert np.array_equal(out, want)  # bitwise: the driver's f at a step's start
        M_a, f_a = np.zeros((N, N)), np.zeros(N)
        module.terms(0.6, y_k, P, D, W, M_a, f_a)
        locked = next((j for j in range(N) if M_a[j, j] == -1.0), -1)
        if locked >= 0:
            assert np.all(M[locked] == np.eye(N)[locked]) and np.all(M[:, locked] ==
                                                                    np.eye(N)[locked])
            M_a[locked], M_a[:, locked] = M[locked], M[:, locked]
        assert np.array_equal(M, M_a)
        # the springs and dampers only on the bending rows and columns
        rigid = pos < 0
        assert not np.any(K[rigid]) and not np.any(K[:, rigid]) and not np.any(B[rigid])
        assert np.all(np.diag(K)[~rigid] > 0)
    assert (locked >= 0) == bool(overrides)


@pytest.mark.parametrize("kind", list(ENGINES))
def test_the_springs_block_captures_the_stiff_modes(kind):
    module, config, P, N, W = _setup(kind, {})
    y, D = _state(config)
    n = y.size
    vel, pos = module.stiff_slots(P)
    out, M, K, B = np.zeros(n), np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))
    module.stiff_terms(0.6, y, P, D, W, out, M, K, B)
    J = np.zeros((n, n))
    Mi = np.linalg.inv(M)
    b = pos >= 0
    J[np.ix_(vel, pos[b])] = -(Mi @ K)[:, b]
    J[np.ix_(vel, vel[b])] = -(Mi @ B)[:, b]
    J[pos[b], vel[b]] = 1.0
    Jn = np.zeros((n, n))
    fa, fb = np.zeros(n), np.zeros(n)
    for i in range(n):
        d = 1e-7 * max(1.0, abs(y[i]))
        yp, ym = y.copy(), y.copy()
        yp[i] += d
        ym[i] -= d
        module.rhs(0.6, yp, P, D, W, fa)
        module.rhs(0.6, ym, P, D, W, fb)
        Jn[:, i] = (fa - fb) / (2 * d)
    top = np.sort(np.abs(np.linalg.eigvals(J)))[-8:]
    top_n = np.sort(np.abs(np.linalg.eigvals(Jn)))[-8:]
    # the eight largest: the tip mode of the four panels, a complex pair each (~6147 rad/s,
    # measured within 0.01 % of the numerical Jacobian's; the fluid, the hinges and M(q)'s
    # variation move it by < 1 rad/s): the springs' block is the stiff part of the Jacobian
    assert top_n[0] > 5000.0
    np.testing.assert_allclose(top, top_n, rtol=0.01)


@pytest.mark.parametrize("kind", list(ENGINES))
def test_a_w_method_run_agrees_with_dopri5(kind):
    _, config, _, _, _ = _setup(kind, {})
    t_end = 0.7  # past the first break (2/3 s): the drive's modulation updates on the way
    breaks = break_times(config)
    breaks = breaks[breaks <= t_end]
    t_out = np.linspace(0.05, t_end, 14)
    runs = {}
    for method, rtol in (("ros34pw2", 1e-6), ("dopri5", 1e-10)):
        stepper = Stepper(config.with_overrides({"solver.method": method, "solver.rtol": rtol,
                                                 "solver.atol": rtol * 1e-2,
                                                 "solver.max_steps_per_cycle": 10**7,
                                                 "solver.min_step": 1e-15,
                                                 "solver.min_step_per_period": 1e-14}))
        Y, _, n_done = stepper.advance(t_end, breaks, t_out)
        assert n_done == t_out.size and stepper.status == 0, stepper.guard
        runs[method] = (Y, stepper.stats)
    names = [slot.name for slot in state_table(config)]
    (Y_w, stats_w), (Y_d, _) = runs["ros34pw2"], runs["dopri5"]
    assert stats_w["method"] == "ros34pw2"
    speed = [i for i, nm in enumerate(names) if nm.startswith(("v_", "omega_"))]
    fins = [i for i, nm in enumerate(names) if nm.startswith(("theta_", "gamma_"))]
    # the W-method's global error at rtol 1e-6 over 0.7 s, against DOPRI5 at 1e-10 (its floors
    # lowered: at that tolerance the hinge stops' kinks take steps below the default floor).
    # Measured: speeds within 7.5e-12 m/s (planar) and 4.8e-11 (six-DOF), fin angles within
    # 6e-9 rad, fin rates within 1.9e-7 rad/s; the bounds are 20x those, far below what
    # the channels resolve at the default tolerance (v_x ~ 0.2 m/s, rtol 1e-6: 2e-7 m/s)
    np.testing.assert_allclose(Y_w[:, speed], Y_d[:, speed], rtol=0, atol=1e-9)
    angles = [i for i in fins if not names[i].endswith("_dot")]
    rates = [i for i in fins if names[i].endswith("_dot")]
    np.testing.assert_allclose(Y_w[:, angles], Y_d[:, angles], rtol=0, atol=1.2e-7)
    np.testing.assert_allclose(Y_w[:, rates], Y_d[:, rates], rtol=0, atol=4e-6)


def test_the_w_method_needs_bending_panels():
    config = get_config("paper").with_overrides({"solver.method": "ros34pw2"})
    with pytest.raises(ValueError, match="solver.method: 'ros34pw2' needs bending panels"):
        Stepper(config)
    with pytest.raises(ValueError, match="ros34pw2"):  # and an unknown name lists it
        get_config("paper").with_overrides({"solver.method": "ros3p"})
