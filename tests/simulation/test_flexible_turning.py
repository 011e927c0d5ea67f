"""Bending panels in the turning modes (``drive.mode = turn-left/right``, ``panel.segments`` 3,
TPU): the locked passive fin is held by a constraint torque that its channel reports, and a turn
goes the rigid robot's way at about its rate."""

import math

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.packing import n_nu
from foldfin.model.layout import J_OMEGA_Z, J_THETA_L_DOT, N_OUT, O_TAU_L
from foldfin.model.packing import P_PASSIVE_FIN, PASSIVE_FREE
from foldfin.model.scenario import break_times
from foldfin.simulation import Stepper, simulate

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

BASE = {"panel.material": "TPU", "run.duration": 6.0}


def turning(mode, passive, segments=3):
    return get_config("paper").with_overrides({**BASE, "panel.segments": segments,
                                               "drive.mode": mode,
                                               "options.passive_fin": passive})


@pytest.fixture(scope="module")
def locked_run():
    return simulate(turning("turn-left", "locked"))


def test_a_locked_passive_fin_is_held_at_its_reference(locked_run):
    r = locked_run
    assert r.status == "success"
    assert np.all(r["theta_L"] == -math.pi / 2)
    assert np.all(r["theta_L_dot"] == 0.0)
    assert np.max(np.abs(r["beta_L1_1"])) > 0.0  # its panels still bend in the flow


def test_the_locked_fins_torque_is_its_constraint_torque():
    """At states along a run, the free fin's equations M nu' = f + b tau with the hinge's
    acceleration set to zero give the torque the engine reports (b: the motor's input column,
    +1 on the hinge, -1 on yaw with the paper's coupling)."""
    config = turning("turn-left", "locked")
    stepper = Stepper(config)
    P_free = stepper.P.copy()
    P_free[P_PASSIVE_FIN] = PASSIVE_FREE  # the same tree, the hinge left free and unloaded
    size = n_nu(config)
    W = fe.new_work(size)
    breaks = break_times(config)
    torques = []
    for t1 in np.linspace(0.5, 5.0, 10):
        stepper.advance(t1, breaks[(breaks > stepper.t) & (breaks <= t1)], np.zeros(0))
        assert stepper.status == 0
        t, y, D = stepper.t, stepper.y, stepper.D
        nudot, outputs = np.zeros(size), np.zeros(N_OUT)
        fe.evaluate(t, y, stepper.P, D, W, nudot, outputs)
        M, f = np.zeros((size, size)), np.zeros(size)
        fe.terms(t, y, P_free, D, W, M, f)
        M[:, J_THETA_L_DOT] = 0.0
        M[J_THETA_L_DOT, J_THETA_L_DOT] = -1.0  # the unknown there is tau_L
        M[J_OMEGA_Z, J_THETA_L_DOT] = 1.0
        torques.append((outputs[O_TAU_L], np.linalg.solve(M, f)[J_THETA_L_DOT]))
    engine_tau, solved = np.array(torques).T
    scale = np.max(np.abs(solved))
    assert scale > 1e-4  # N m: the water holds against the fin a torque of the drive's order
    # the same linear system solved twice (in-place Gauss in the engine, LAPACK here): round-off
    # amplified by the condition of M (~1e5 with the bending rows), far below 1e-8 of the torque
    np.testing.assert_allclose(engine_tau, solved, rtol=0, atol=1e-8 * scale)


@pytest.mark.parametrize("passive", ["free", "locked", "servo"])
def test_a_flexible_turn_goes_the_rigid_way(passive):
    left, right = (simulate(turning(m, passive)) for m in ("turn-left", "turn-right"))
    rigid = simulate(turning("turn-left", passive, segments=1))
    assert left.status == right.status == rigid.status == "success"
    assert left["psi"][-1] > 0.5 > -0.5 > right["psi"][-1]  # rad in 6 s: left is positive
    # mirror images: the same turn to round-off of the integration (rtol 1e-8, atol 1e-10)
    assert abs(left["psi"][-1] + right["psi"][-1]) < 1e-5 * abs(left["psi"][-1])
    # TPU panels of 1 mm bend by a few degrees under the stroke's load: the heading after
    # 6 s is the rigid one's to within 2 %
    assert left["psi"][-1] == pytest.approx(rigid["psi"][-1], rel=0.02)
