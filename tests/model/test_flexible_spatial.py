"""Bending panels on the six-degree-of-freedom robot (:mod:`foldfin.model.flexible.spatial`).

* One segment per panel is the six-DOF robot (its generated fins): the right-hand side at
  random states, with tilted shafts moving under their servos, the slider, ballast and a
  current, in both couplings, to round-off.
* The stiff limit: every bending angle held at zero, the robot's rows and columns of M and f
  give the six-DOF robot's accelerations.
* The planar flexible robot is its special case: untilted, neutral, the centre of gravity
  under the centre of buoyancy, the slider centred, at up-down symmetric fin and bending
  states the planar rows' accelerations are the planar flexible engine's and heave, roll and
  pitch stay at rest, under either ``panel.added_mass``.
* A short 3-D run with bending panels: it swims, the bending channels move, and with the
  shafts untilted it stays at its depth.
"""

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.model import layout as L
from foldfin.model.flexible import engine as planar_flexible
from foldfin.model.flexible import spatial as fs
from foldfin.model.flexible.packing import n_nu as planar_n_nu
from foldfin.model.flexible.packing import n_state as planar_n_state
from foldfin.model.flexible.packing import pack_flexible
from foldfin.model.scenario import initial_discrete
from foldfin.model.spatial import robot
from foldfin.simulation import simulate
from tests.model.test_spatial_robot import random_state as robot_state

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

CASES = {
    "paper coupling": {},
    "full coupling, ballast, slider, tilt servos, shear current": {
        "options.coupling": "full", "body3d.cg_z": -0.008, "body3d.cg_x": 0.002,
        "body3d.net_buoyancy": 0.05, "body3d.slider_mass": 0.15, "body3d.tilt_left": 0.3,
        "body3d.tilt_right": -0.2, "current.kind": "shear", "current.speed": 0.05,
        "current.shear_gradient": 0.1, "current.direction": 0.6},
    "locked passive fin turning": {"drive.mode": "turn-left", "options.passive_fin": "locked"},
}
PLANAR_ROWS = [0, 1, 5, 6, 7, 8, 9, 10, 11]
"""The robot's rows of the planar model's v_x, v_y, omega_z and fin rates."""


def random_state(rng, size):
    """A random state of ``size`` entries: the six-DOF robot's (any pose and attitude, the
    shafts tilted by up to 0.4 rad) and the bending angles and rates at zero."""
    y = np.zeros(size)
    y[:L.N_SPATIAL_STATE] = robot_state(rng)
    return y


@pytest.mark.parametrize("name", list(CASES))
def test_one_segment_is_the_six_dof_robot(name, rng):
    config = get_config("paper").with_overrides({"body3d.dynamics": "six-dof", **CASES[name]})
    P, PF, D = robot.pack_robot(config), fs.pack_spatial_flexible(config), \
        initial_discrete(config)
    W, WF = robot.new_work(), fs.new_work(fs.n_nu(config))
    for _ in range(8):
        y = random_state(rng, L.N_SPATIAL_STATE)
        rigid, flexible = np.zeros(y.size), np.zeros(y.size)
        robot.rhs(0.3, y, P, D, W, rigid)
        fs.rhs(0.3, y, PF, D, WF, flexible)
        # generated Lagrange against vector Kane, then a 12 x 12 solve: round-off, measured
        # up to 3e-13 of a rate
        np.testing.assert_allclose(flexible, rigid, rtol=1e-10, atol=1e-11)


@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_stiff_limit_is_the_six_dof_robot(coupling, rng):
    over = {"body3d.dynamics": "six-dof",
            **CASES["full coupling, ballast, slider, tilt servos, shear current"],
            "options.coupling": coupling}
    rigid_config = get_config("paper").with_overrides(over)
    config = rigid_config.with_overrides({"panel.segments": 3})
    P, PF, D = robot.pack_robot(rigid_config), fs.pack_spatial_flexible(config), \
        initial_discrete(config)
    size = fs.n_nu(config)
    W, WF = robot.new_work(), fs.new_work(size)
    for _ in range(8):
        y = random_state(rng, len(fs.spatial_flexible_state_table(config)))
        M, f = np.zeros((size, size)), np.zeros(size)
        fs.terms(0.3, y, PF, D, WF, M, f)
        out = np.zeros(L.N_SPATIAL_STATE)
        robot.rhs(0.3, y[:L.N_SPATIAL_STATE], P, D, W, out)
        reduced = np.linalg.solve(M[:L.N_SPATIAL_NU, :L.N_SPATIAL_NU], f[:L.N_SPATIAL_NU])
        np.testing.assert_allclose(reduced, out[L.K_NU:L.K_NU + L.N_SPATIAL_NU], rtol=1e-10,
                                   atol=1e-11)


@pytest.mark.parametrize("law", ["strip", "potential"])
@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_the_planar_flexible_robot_is_its_special_case(coupling, law, rng):
    base = get_config("paper")
    config = base.with_overrides({"options.coupling": coupling, "body3d.cg_z": 0.0,
                                  "panel.added_mass": law,
                                  "panel.density": base.fluid.density,
                                  "panel.segments": 3, "panel.material": "custom",
                                  "body3d.dynamics": "six-dof"})
    planar = config.with_overrides({"body3d.dynamics": "planar"})
    PF3, D = fs.pack_spatial_flexible(config), initial_discrete(config)
    PF2 = pack_flexible(planar)
    W3, W2 = fs.new_work(fs.n_nu(config)), planar_flexible.new_work(planar_n_nu(planar))
    nb4 = 4 * (config.panel.segments - 1)
    worst = worst_vertical = 0.0
    for _ in range(10):
        y = np.zeros(planar_n_state(planar))
        y[L.I_X:L.I_PSI + 1] = rng.normal(size=3)
        y[L.I_Q_FIN:L.I_NU] = rng.uniform(-1, 1, 6)
        y[L.I_NU:L.I_MOD] = rng.normal(size=9) * 0.3
        y[L.N_STATE:] = rng.normal(size=2 * nb4) * 0.1
        for upper, lower in ((L.I_GAMMA_L1, L.I_GAMMA_L2), (L.I_GAMMA_R1, L.I_GAMMA_R2)):
            y[lower] = -y[upper]
            y[lower + L.DOT_OFFSET] = -y[upper + L.DOT_OFFSET]
        nb = nb4 // 4
        for base_slot in (L.N_STATE, L.N_STATE + nb4):  # each lower panel mirrors its upper
            for fin in range(2):
                upper = base_slot + 2 * fin * nb
                y[upper + nb:upper + 2 * nb] = -y[upper:upper + nb]
        y3 = np.zeros(len(fs.spatial_flexible_state_table(config)))
        y3[L.K_X:L.K_X + 2] = y[L.I_X:L.I_PSI]
        y3[L.K_X + 2] = -0.3
        y3[L.K_QUATERNION] = np.cos(y[L.I_PSI] / 2)
        y3[L.K_QUATERNION + 3] = np.sin(y[L.I_PSI] / 2)
        y3[L.K_Q_FIN:L.K_Q_FIN + 6] = y[L.I_Q_FIN:L.I_NU]
        y3[L.K_NU + np.array(PLANAR_ROWS)] = y[L.I_NU:L.I_MOD]
        y3[L.N_SPATIAL_STATE:] = y[L.N_STATE:]
        out2, out3 = np.zeros(y.size), np.zeros(y3.size)
        planar_flexible.rhs(0.3, y, PF2, D, W2, out2)
        fs.rhs(0.3, y3, PF3, D, W3, out3)
        acc3 = np.concatenate([out3[L.K_NU:L.K_NU + L.N_SPATIAL_NU][PLANAR_ROWS],
                               out3[L.N_SPATIAL_STATE + nb4:]])
        acc2 = np.concatenate([out2[L.I_NU:L.I_MOD], out2[L.N_STATE + nb4:]])
        scale = np.max(np.abs(acc2))
        worst = max(worst, np.max(np.abs(acc3 - acc2)) / scale)
        worst_vertical = max(worst_vertical,
                             np.max(np.abs(out3[L.K_NU + 2:L.K_NU + 5])) / scale)
    # the same sums in another order and a 24 x 24 against a 21 x 21 solve: round-off
    assert worst < 1e-11 and worst_vertical < 1e-11, (worst, worst_vertical)


def test_a_3d_run_with_bending_panels_swims_and_holds_its_depth():
    config = get_config("paper").with_overrides({
        "body3d.dynamics": "six-dof", "panel.segments": 3, "panel.material": "TPU",
        "run.duration": 5.4})
    result = simulate(config)
    assert result.status == "success", result.message
    assert result["X"][-1] > 0.5  # about 0.15 m/s for 5.4 s, as the rigid robot swims
    assert np.max(np.abs(result["beta_L1_2"])) > 1e-3  # the TPU panels bend (~0.01 rad)
    # untilted shafts and a trimmed hull: the depth moves by the stroke's heave only
    assert np.ptp(result["depth"]) < 0.01


def test_the_plant_records_a_3d_run_with_bending_panels_as_simulate_does():
    from foldfin.control.controllers import OpenLoop
    from foldfin.control.plant import Plant
    from foldfin.control.run import closed_loop

    config = get_config("paper").with_overrides({
        "body3d.dynamics": "six-dof", "panel.segments": 2, "panel.material": "TPU",
        "run.duration": 5.4})
    want = simulate(config)
    plant = Plant(config, record=True)
    assert closed_loop(plant, OpenLoop(config, control_period=config.drive.period),
                       config.run.duration) == "timed-out"
    got = plant.result()
    assert got.units["beta_L1_1"] == "rad" and got.units["beta_L1_1_dot"] == "rad/s"
    for name in want.names:  # the same steps: the same numbers, no tolerance
        assert np.array_equal(got[name], want[name]), name


def test_a_panel_point_is_the_chains_walk_on_the_tilted_shaft(rng):
    """Every centroid's position and fold columns from its panel's kinematics
    (:func:`~foldfin.model.flexible.spatial.panel_kinematics`, ``sums[i] - sums[j] + c n_j``)
    are ``chain_walk.fin_point``'s walk of the chain, tilted by
    R_y(beta) and offset to the shaft, at random bent states with tilted shafts (n = 2 .. 6)."""
    from chain_walk import fin_point

    from foldfin.model.flexible.packing import F_CHORD_C, F_SPAN_C

    for n in (2, 4, 6):
        config = get_config("paper").with_overrides({
            "body3d.dynamics": "six-dof", "panel.segments": n, "panel.material": "TPU"})
        P, nb = fs.pack_spatial_flexible(config), n - 1
        W, R = fs.new_work(fs.n_nu(config)), fs.new_work(fs.n_nu(config))
        for _ in range(4):
            y = random_state(rng, L.N_SPATIAL_STATE + 8 * nb)
            y[L.N_SPATIAL_STATE:] = rng.normal(size=8 * nb) * np.repeat([0.3, 3.0], 4 * nb)
            fs.panel_kinematics(y, P, W)
            for fin in range(2):
                th, be = y[L.K_Q_FIN + 3 * fin], y[L.K_BETA_L + fin]
                cb, sb = np.cos(be), np.sin(be)
                tilt = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])
                shaft = np.array([P[L.G_A1], P[L.G_B1] if fin == 0 else -P[L.G_B1], 0.0])
                for k in range(2):
                    p = 2 * fin + k
                    frame, rates = R[fs.WORK_FRAME][p], R[fs.WORK_RATES][p]
                    fs.panel_frames(y, P, fin, k, frame, rates)
                    for j in range(n):
                        radius = P[L.G_L0] + fs.flex(P, F_SPAN_C + j)
                        chord = fs.flex(P, F_CHORD_C + j)
                        walk = fin_point(-np.cos(th), -np.sin(th), k, j, radius, chord, P,
                                         fs.OFF_FLEX, frame, rates, R[fs.WORK_COLS], 7,
                                         fs.J_THETA + 3 * fin + 1 + k,
                                         L.N_SPATIAL_NU + p * nb, R[fs.WORK_JV], R[fs.WORK_JW])
                        got = fs.point_kinematics(
                            y, P, fin, k, j, radius, chord, W[fs.WORK_FRAME][p],
                            W[fs.WORK_RATES][p], W[fs.WORK_EDGES][p], W[fs.WORK_SUMS][p],
                            W[fs.WORK_COLS], W[fs.WORK_JV], W[fs.WORK_JW], (0.0, 0.0))
                        nc = got[0]
                        assert nc == 7 + walk[10] == 8 + j
                        folds = slice(7, nc)
                        assert np.array_equal(W[fs.WORK_COLS][folds], R[fs.WORK_COLS][folds])
                        # sums of a few 0.01 m levers in another order: round-off, 1e-15 m
                        np.testing.assert_allclose(np.array(got[1:4]),
                                                   shaft + tilt @ np.array(walk[:3]),
                                                   rtol=0, atol=1e-15)
                        np.testing.assert_allclose(W[fs.WORK_JV][:, folds],
                                                   tilt @ R[fs.WORK_JV][:, folds],
                                                   rtol=0, atol=1e-15)
                        np.testing.assert_allclose(W[fs.WORK_JW][:, folds],
                                                   tilt @ R[fs.WORK_JW][:, folds],
                                                   rtol=0, atol=1e-15)
