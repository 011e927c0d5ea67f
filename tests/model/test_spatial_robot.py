"""The compiled six-DOF robot (foldfin.model.spatial.robot) against its numpy reference
(foldfin.model.spatial.robot_reference, written apart: Kane's equations from frames, no
compiled kernel) and against the planar engine in the plane.

docs/model.md, "Six degrees of freedom: the fins"."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from robot_cases import FLUID_OFF

from foldfin.config.params import Config
from foldfin.config.presets import get_config
from foldfin.model import engine, packing
from foldfin.model import layout as L
from foldfin.model.scenario import initial_discrete
from foldfin.model.spatial import robot as robot_module
from foldfin.model.spatial.robot import Robot
from foldfin.model.spatial.robot_reference import ReferenceRobot

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")


def random_state(rng, tilt=0.4):
    """A random robot state: any pose and attitude, fin angles within a radian, body
    velocities of the robot's scale, the shafts tilted by up to ``tilt`` rad."""
    y = np.zeros(L.N_SPATIAL_STATE)
    y[L.K_X:L.K_X + 3] = rng.normal(size=3) * [1.0, 1.0, 0.1] - [0, 0, 0.3]
    q = rng.normal(size=4)
    y[L.K_QUATERNION:L.K_QUATERNION + 4] = q / np.linalg.norm(q)
    y[L.K_Q_FIN:L.K_Q_FIN + 6] = rng.uniform(-1, 1, 6)
    y[L.K_NU:L.K_NU + 6] = rng.normal(size=6) * [0.2, 0.1, 0.1, 0.5, 0.5, 0.5]
    y[L.K_FIN_RATES:L.K_FIN_RATES + 6] = rng.normal(size=6) * 3.0
    y[L.K_SLIDER] = rng.uniform(-0.02, 0.02)
    y[L.K_BETA_L:L.K_BETA_L + 2] = rng.uniform(-tilt, tilt, 2)
    return y


CASES = {
    "paper coupling": {},
    "full coupling, ballast, slider, tilt servos, shear current": {
        "options.coupling": "full", "body3d.cg_z": -0.008, "body3d.cg_x": 0.002,
        "body3d.net_buoyancy": 0.05, "body3d.slider_mass": 0.15, "body3d.tilt_left": 0.3,
        "body3d.tilt_right": -0.2, "current.kind": "shear", "current.speed": 0.05,
        "current.shear_gradient": 0.1, "current.direction": 0.6},
    "spheroid added mass, locked passive fin turning": {
        "body3d.added_mass": "spheroid", "drive.mode": "turn-left",
        "options.passive_fin": "locked"},
}


@pytest.mark.parametrize("name", list(CASES))
def test_compiled_robot_is_its_reference_at_random_states(name, rng):
    config = get_config("paper", "T2").with_overrides(CASES[name])
    compiled = Robot(config)
    reference = ReferenceRobot(config, quaternion_gain=10.0)
    worst_m = worst_f = worst_rhs = 0.0
    for _ in range(20):
        y = random_state(rng)
        t = rng.uniform(0.0, 2.0)
        m1, f1 = compiled.terms(t, y)
        m2, f2 = reference.terms(t, y)
        worst_m = max(worst_m, np.max(np.abs(m1 - m2)) / np.max(np.abs(m2)))
        worst_f = max(worst_f, np.max(np.abs(f1 - f2)) / np.max(np.abs(f2)))
        d1, d2 = compiled.rhs(t, y), reference.rhs(t, y)
        scale = np.maximum(np.abs(d2), 1e-3 * np.max(np.abs(d2)))
        worst_rhs = max(worst_rhs, np.max(np.abs(d1 - d2) / scale))
    # two derivations (sympy Lagrange-Kirchhoff with generated code; Kane from frames in
    # numpy) of the same sums: round-off of a few hundred terms (measured 1e-15 .. 1e-13);
    # the accelerations go through a solve of M (condition about 1e6: 1e-7 kg m^2 panels
    # against a 1 kg body), so 1e-9 of the largest rate
    assert worst_m < 1e-10 and worst_f < 1e-10, (worst_m, worst_f)
    assert worst_rhs < 1e-8, worst_rhs


@njit(cache=True)  # the planar assembly inlined: a worker that comes second may load it
def _planar_terms(t, y, P, D, M, f, W):
    engine.assemble(t, y, P, D, M, f, W, False)


PLANAR_ROWS = [0, 1, 5, 6, 7, 8, 9, 10, 11]
"""The robot's rows of the planar model's v_x, v_y, omega_z and fin rates."""


def robot_state(y):
    """The robot's state of a planar state: level at the planar heading."""
    y3 = np.zeros(L.N_SPATIAL_STATE)
    y3[L.K_X:L.K_X + 2] = y[L.I_X:L.I_PSI]
    y3[L.K_QUATERNION] = np.cos(y[L.I_PSI] / 2)
    y3[L.K_QUATERNION + 3] = np.sin(y[L.I_PSI] / 2)
    y3[L.K_Q_FIN:L.K_Q_FIN + 6] = y[L.I_Q_FIN:L.I_NU]
    y3[L.K_NU + np.array(PLANAR_ROWS)] = y[L.I_NU:L.I_MOD]
    return y3


@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_the_planar_engine_is_the_robots_special_case(coupling, rng):
    """Untilted shafts, neutral parts and body, the centre of gravity under the centre of
    buoyancy, the slider centred: on the planar rows and columns the robot's M and f are the
    planar engine's at any planar state, in a current too; at up-down symmetric fin states
    (each lower panel mirroring its upper one, as a run from the start keeps them) the
    accelerations are the planar ones and heave, roll and pitch stay at rest."""
    base = get_config("paper", "T2")
    config = base.with_overrides({"options.coupling": coupling, "body3d.cg_z": 0.0,
                                  "panel.density": base.fluid.density,
                                  "current.kind": "vortex", "current.circulation": 0.05,
                                  "current.core_radius": 0.3})
    compiled = Robot(config)
    P, D, W = packing.pack(config), initial_discrete(config), engine.new_work()
    worst_mf = worst_acc = worst_vertical = 0.0
    for _ in range(30):
        y = np.zeros(L.N_STATE)
        y[L.I_X:L.I_PSI + 1] = rng.normal(size=3)
        y[L.I_Q_FIN:L.I_NU] = rng.uniform(-1, 1, 6)
        y[L.I_NU:L.I_MOD] = rng.normal(size=9) * 0.3
        M, f = np.zeros((L.N_NU, L.N_NU)), np.zeros(L.N_NU)
        _planar_terms(0.3, y, P, D, M, f, W)
        m3, f3 = compiled.terms(0.3, robot_state(y))
        worst_mf = max(worst_mf, np.max(np.abs(m3[np.ix_(PLANAR_ROWS, PLANAR_ROWS)] - M))
                       / np.max(np.abs(M)), np.max(np.abs(f3[PLANAR_ROWS] - f))
                       / np.max(np.abs(f)))
        for upper, lower in ((L.I_GAMMA_L1, L.I_GAMMA_L2), (L.I_GAMMA_R1, L.I_GAMMA_R2)):
            y[lower] = -y[upper]
            y[lower + L.DOT_OFFSET] = -y[upper + L.DOT_OFFSET]
        planar = np.zeros(L.N_STATE)
        engine.rhs(0.3, y, P, D, W, planar)
        spatial = compiled.rhs(0.3, robot_state(y))
        acc = spatial[L.K_NU:L.K_NU + L.N_SPATIAL_NU]
        worst_acc = max(worst_acc, np.max(np.abs(acc[PLANAR_ROWS] - planar[L.I_NU:L.I_MOD]))
                        / np.max(np.abs(planar[L.I_NU:L.I_MOD])))
        worst_vertical = max(worst_vertical, np.max(np.abs(acc[2:5]))
                             / np.max(np.abs(planar[L.I_NU:L.I_MOD])))
    # the same sums in another order (the generated 3-D code, the 12 x 12 solve): round-off,
    # measured 1e-15 .. 1e-13 of the largest entry
    assert worst_mf < 1e-12, worst_mf
    assert worst_acc < 1e-11 and worst_vertical < 1e-11, (worst_acc, worst_vertical)


def test_default_configuration_is_planar():
    assert Config().body3d.dynamics == "planar"


def tumbling(robot, rng):
    """A start with the body tumbling and the fins swinging."""
    y = robot.start_state()
    q = rng.normal(size=4)
    y[L.K_QUATERNION:L.K_QUATERNION + 4] = q / np.linalg.norm(q)
    y[L.K_Q_FIN:L.K_Q_FIN + 6] += rng.uniform(-0.3, 0.3, 6)
    y[L.K_NU:L.K_NU + 12] = np.concatenate([rng.uniform(-0.1, 0.1, 6), rng.uniform(-2, 2, 6)])
    return y


def undriven(robot):
    robot.P[packing.P_AMPLITUDE_L] = robot.P[packing.P_AMPLITUDE_R] = 0.0
    return robot


def test_compiled_energy_is_conserved_with_the_fluid_off_and_the_shafts_tilted(rng):
    """Weight, buoyancy off the centre, tilted shafts, the joints' springs: the compiled
    robot's energy (the reference's kinetic, elastic and potential energy of its states)
    stays put."""
    from scipy.integrate import solve_ivp

    base = get_config("paper")
    config = base.with_overrides({
        **FLUID_OFF, "body3d.tilt_left": 0.3, "body3d.tilt_right": -0.2,
        "body3d.cg_x": 0.003, "body3d.net_buoyancy": 0.05, "joint.k_stiff": base.joint.k_soft})
    robot = undriven(Robot(config))
    meter = ReferenceRobot(config)
    y0 = tumbling(robot, rng)
    sol = solve_ivp(robot.rhs, (0.0, 0.5), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    dense_output=True)
    assert sol.success
    e0, scale = meter.energy(y0), meter.kinetic_energy(y0)
    drift = max(abs(meter.energy(sol.sol(t)) - e0) for t in np.linspace(0, 0.5, 11))
    # the integrator's drift at rtol 1e-10 (about 1e-10 of the kinetic energy in 0.5 s); a
    # wrong velocity product or weight lever moves it by 1e-4 or more
    assert drift < 1e-8 * scale, drift / scale
    assert abs(sol.y[L.K_Z, -1] - y0[L.K_Z]) > 1e-3  # it rose: the test is not of a body at rest


def test_compiled_momentum_is_conserved_while_the_servos_move(rng):
    """Gravity and fluid off, the shafts swinging at their servos' speed and the slider
    running: the tree's inertial momenta (measured by the reference) are constant."""
    from scipy.integrate import solve_ivp

    base = get_config("paper")
    config = base.with_overrides({
        **FLUID_OFF, "fluid.gravity": 0.0, "body3d.slider_mass": 0.2, "body3d.cg_x": 0.003,
        "body3d.cg_z": -0.004, "joint.k_stiff": base.joint.k_soft})
    robot = undriven(Robot(config))
    robot.P[robot_module.R_TILT_CMD_L] = 0.4
    robot.P[robot_module.R_TILT_CMD_R] = -0.5
    robot.P[robot_module.R_SLIDER_CMD] = 0.015
    # the momenta carry the servos' rates: the meter is told the same commands
    meter = ReferenceRobot(config, tilt_command=(0.4, -0.5), slider_command=0.015)
    y0 = tumbling(robot, rng)
    sol = solve_ivp(robot.rhs, (0.0, 0.6), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    dense_output=True)
    p0, h0 = meter.momentum(y0)
    for t in np.linspace(0, 0.6, 7):
        p, h = meter.momentum(sol.sol(t))
        # the integrator keeps them to about 1e-11; the servos' terms left out of the
        # fins' or the slider's reaction move them by 1e-4 within 0.3 s
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-9)
        np.testing.assert_allclose(h, h0, rtol=0, atol=1e-9)
    assert sol.y[L.K_BETA_L, -1] == pytest.approx(0.4, abs=1e-2)  # the servos moved
    assert sol.y[L.K_SLIDER, -1] > 0.01


def test_a_planar_run_is_the_planar_models_run():
    """The issue's special case as a whole run: untilted, neutral, the centre of gravity on
    the vertical through the centre of buoyancy, slider centred: the planar channels equal
    the planar model's and heave, roll and pitch stay at round-off."""
    from foldfin.simulation import simulate

    base = get_config("paper", "T2")
    # the same fixed steps (rk4) for both: the runs then differ by round-off alone, not by two
    # adaptive step sequences (whose error norms see different states)
    config = base.with_overrides({"body3d.cg_z": 0.0, "panel.density": base.fluid.density,
                                  "drive.frequency": 1.5, "run.duration": 2.7,
                                  "solver.method": "rk4", "solver.dt": 5e-4,
                                  "drive.mode": "turn-left"})  # every planar channel moves
    planar = simulate(config)
    spatial = simulate(config.with_overrides({"body3d.dynamics": "six-dof"}))
    assert spatial.status == "success"
    for name in ("X", "Y", "psi", "v_x", "v_y", "omega_z", "theta_L", "gamma_R1", "thrust_x",
                 "power_in"):
        a, b = planar[name], spatial[name]
        # the 1e-9 of the channel's scale: the same steps of the same equations written
        # apart (the generated 3-D code, a 30-slot state whose extra slots stay at zero) leave
        # round-off alone, grown over 5400 steps
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a)), name
    for name in ("Z", "roll", "pitch", "v_z", "omega_x", "omega_y"):
        drift = spatial[name] - spatial[name][0]
        assert np.max(np.abs(drift)) < 1e-12, (name, np.max(np.abs(drift)))


def test_a_run_reports_when_the_hull_meets_the_floor():
    """A heavy robot started just above the floor sinks onto it: the run's message and its
    meta say when (the tank is a limit reported, not a wall), and a level run deep in the
    tank reports nothing."""
    from foldfin.simulation import simulate

    base = get_config("paper", "T2").with_overrides({
        "body3d.dynamics": "six-dof", "drive.frequency": 1.5, "run.duration": 2.7})
    sinking = simulate(base.with_overrides({"body3d.tank_depth": 0.4,
                                            "body3d.start_depth": 0.36,
                                            "body3d.net_buoyancy": -1.0}))
    assert sinking.status == "success"
    assert "the hull met the floor at t = " in sinking.message
    tank = sinking.meta["tank"]
    # the lowest point starts 0.04 - b = 14 mm above the floor and sinks under 1 N
    assert 0.0 < tank["floor_time"] < 2.7 and tank["floor_clearance"] < 0.0
    assert np.isnan(tank["surface_time"])
    level = simulate(base)
    assert "hull" not in level.message and np.isnan(level.meta["tank"]["floor_time"])


@pytest.mark.parametrize("name", list(CASES))
def test_the_outputs_assemble_their_own_strips_whatever_the_rhs_left(name, rng):
    """The right-hand side's assembly stores no strips (``keep`` False); the outputs store
    and read their own, so they are the same, bit for bit, on a fresh work space and on one
    that the right-hand side has just used at another state, and the terms ``M`` and ``f``
    of either assembly are the same."""
    config = get_config("paper", "T2").with_overrides(CASES[name])
    used, fresh = Robot(config), Robot(config)
    for _ in range(5):
        y, other = random_state(rng), random_state(rng)
        t = rng.uniform(0.0, 2.0)
        fresh.W = robot_module.new_work()
        used.rhs(t, other)  # an assembly at another state, strips not stored
        nudot_used, out_used = used.outputs(t, y)
        nudot_fresh, out_fresh = fresh.outputs(t, y)
        assert np.array_equal(out_used, out_fresh) and np.array_equal(nudot_used, nudot_fresh)
        used.rhs(t, other)
        for keep in (True, False):
            M, f = np.zeros((L.N_SPATIAL_NU,) * 2), np.zeros(L.N_SPATIAL_NU)
            robot_module.assemble(t, y, used.P, used.D, M, f, used.W, np.bool_(keep))
            M_t, f_t = fresh.terms(t, y)
            assert np.array_equal(M, M_t) and np.array_equal(f, f_t)
        # the thrust reads the strips: zero only if they were never stored
        assert np.any(out_fresh[[L.O_THRUST_L, L.O_THRUST_L + 1]] != 0.0)


def test_the_outputs_roll_and_pitch_are_the_quaternions_euler_angles(rng):
    from foldfin.model.spatial.kinematics import euler_angles
    robot = Robot(get_config("paper", "T2").with_overrides({"body3d.dynamics": "six-dof"}))
    for _ in range(5):
        y = random_state(rng)
        _, out = robot.outputs(0.3, y)
        roll, pitch, _ = euler_angles(y[L.K_QUATERNION:L.K_QUATERNION + 4].copy())
        # the same R(q) of the same quaternion: the same bits
        assert out[L.SPATIAL_OUTPUT_INDEX["roll"]] == roll
        assert out[L.SPATIAL_OUTPUT_INDEX["pitch"]] == pitch


def test_the_restoring_vector_is_fossens_formula(rng):
    """g(eta) = -[(B - W) k; (r_b B - r_g W) x k], k = R^T e_z, element by element in the
    same order of operations as numpy's: the same bits."""
    from foldfin.model.spatial.restoring import restoring
    for _ in range(20):
        rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        weight, buoyancy = rng.uniform(1.0, 20.0, 2)
        r_g, r_b = rng.normal(size=3) * 0.01, rng.normal(size=3) * 0.01
        k = rot[2, :]
        expected = np.concatenate([-(buoyancy - weight) * k,
                                   -np.cross(buoyancy * r_b - weight * r_g, k)])
        assert np.array_equal(restoring(rot, weight, buoyancy, r_g, r_b), expected)
