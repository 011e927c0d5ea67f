"""The numpy reference of the six-DOF robot (:mod:`foldfin.model.spatial.robot_reference`).

* The planar special case: untilted, neutral parts and buoyancy, the centre of gravity on the
  vertical through the centre of buoyancy, the slider centred: at planar states its planar
  rows and columns are the planar reference's ``terms``; with up-down symmetric fins its
  heave, roll and pitch rows are satisfied by the planar accelerations; a 2 s swim of both
  agrees and stays in the plane.
* With the fluid off: energy conserved under gravity with the shafts tilted, momentum of the
  whole tree with gravity off while the shaft servos and the slider move.
* The panels' net weight at a level, untilted state is Eq. 7's ``m_BG g c_d sin(gamma)``.
* A tilted fin's stroke force gets the vertical share ``-sin(beta)`` of its untilted thrust.
* A uniform current is still water carried along (the hull's and the strips' relative
  velocities, Fossen's M_A nu_c').
"""

import dataclasses
import math

import numpy as np
import pytest
from robot_cases import FLUID_OFF
from scipy.integrate import solve_ivp

from foldfin.config.presets import get_config
from foldfin.model.command import Actuation
from foldfin.model.layout import (
    FIN_STRIDE,
    I_NU,
    I_PSI,
    I_X,
    I_Y,
    K_BETA_L,
    K_FIN_RATES,
    K_NU,
    K_Q_FIN,
    K_QUATERNION,
    K_SLIDER,
    K_X,
    K_Z,
    N_SPATIAL_BODY,
    N_SPATIAL_NU,
    OUTPUT_NAMES,
    SPATIAL_OUTPUT_TABLE,
)
from foldfin.model.reference import ReferenceModel
from foldfin.model.reference_forces import stroke_durations
from foldfin.model.spatial.robot_reference import PLANAR_NU, ReferenceRobot

PLANAR_CASE = {"body3d.cg_z": 0.0, "body3d.tilt_left": 0.0, "body3d.tilt_right": 0.0,
               "body3d.net_buoyancy": 0.0, "body3d.slider_mass": 0.0}
"""The planar special case (with the panels made neutral separately, see ``planar_config``)."""
TIGHT = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


def planar_config(coupling, current=True):
    base = get_config("paper")
    overrides = {**PLANAR_CASE, "options.coupling": coupling,
                 "panel.density": base.fluid.density}  # m_BG = 0
    if current:
        overrides.update({"current.kind": "shear", "current.speed": 0.04,
                          "current.direction": 0.6, "current.shear_gradient": 0.1})
    return base.with_overrides(overrides)


def drive_off(config):
    return dataclasses.replace(Actuation.of(config), amplitude_l=0.0, amplitude_r=0.0)


def random_planar_state(robot, rng, symmetric):
    """A planar state (w = p = q = 0, level, heading psi) of the robot; ``symmetric``: each
    fin's lower panel folded and folding opposite to its upper one (up-down symmetric)."""
    y = robot.start_state()
    y[K_X:K_X + 2] = rng.uniform(-0.5, 0.5, 2)
    psi = rng.uniform(-math.pi, math.pi)
    y[K_QUATERNION], y[K_QUATERNION + 3] = math.cos(psi / 2), math.sin(psi / 2)
    y[K_Q_FIN:K_Q_FIN + 6] += rng.uniform(-0.8, 0.8, 6)
    nu = np.concatenate([rng.uniform(-0.2, 0.2, N_SPATIAL_BODY), rng.uniform(-3, 3, 6)])
    nu[2:5] = 0.0
    y[K_NU:K_NU + N_SPATIAL_NU] = nu
    if symmetric:
        for fin in range(2):
            i = K_Q_FIN + FIN_STRIDE * fin
            y[i + 2] = -y[i + 1]
            y[K_FIN_RATES + FIN_STRIDE * fin + 2] = -y[K_FIN_RATES + FIN_STRIDE * fin + 1]
    return y


@pytest.mark.parametrize("coupling", ["full", "paper"])
def test_planar_rows_are_the_planar_references_terms(coupling, rng):
    config = planar_config(coupling)
    planar, robot = ReferenceModel(config), ReferenceRobot(config)
    rows = np.ix_(PLANAR_NU, PLANAR_NU)
    for k in range(50):
        symmetric = k % 2 == 0
        y = random_planar_state(robot, rng, symmetric)
        t = rng.uniform(0.0, 2.0)
        m_p, f_p, *_ = planar.terms(t, robot.planar_state(y))
        M, f = robot.terms(t, y)
        # the same sums of the same products, reordered: round-off of the largest entry
        np.testing.assert_allclose(M[rows], m_p, rtol=0, atol=1e-10 * np.abs(m_p).max())
        np.testing.assert_allclose(f[PLANAR_NU], f_p, rtol=0, atol=1e-10 * np.abs(f_p).max())
        if symmetric:
            # the planar accelerations satisfy the heave, roll and pitch rows: every vertical
            # force and roll and pitch moment cancels in pairs (round-off of terms ~1e-2)
            nudot = np.linalg.solve(m_p, f_p)
            residual = f[2:5] - M[2:5][:, PLANAR_NU] @ nudot
            assert np.abs(residual).max() < 1e-12, residual


@pytest.mark.parametrize("coupling", ["full", "paper"])
def test_a_locked_passive_fin_is_the_planar_references(coupling, rng):
    """The locked fin's column holds its torque, and with "paper" its reaction on yaw."""
    config = planar_config(coupling).with_overrides({"options.passive_fin": "locked",
                                                    "drive.mode": "turn-left"})
    planar, robot = ReferenceModel(config), ReferenceRobot(config)
    for _ in range(5):
        y = random_planar_state(robot, rng, symmetric=True)
        y[K_FIN_RATES] = 0.0  # the locked fin at rest
        p = robot.planar_state(y)
        m_p, f_p, *_ = planar.terms(0.4, p)
        M, f = robot.terms(0.4, y)
        np.testing.assert_allclose(M[np.ix_(PLANAR_NU, PLANAR_NU)], m_p, rtol=0,
                                   atol=1e-10 * np.abs(m_p).max())
        nudot, tau_l, _ = robot.accelerations(0.4, y)
        nudot_p, tau_l_p, _ = planar.accelerations(0.4, p)
        # solved from M and f that agree to round-off (condition number ~1e4)
        np.testing.assert_allclose(nudot[PLANAR_NU], nudot_p, rtol=0, atol=1e-9)
        assert nudot[N_SPATIAL_BODY] == 0.0 and tau_l == pytest.approx(tau_l_p, abs=1e-12)


@pytest.mark.parametrize("duration", [0.25, pytest.param(2.0, marks=pytest.mark.slow)])
def test_a_planar_swim_is_the_planar_references(duration):
    """The paper's T2 at 0.75 Hz from rest, piecewise between the stroke's kinks (2 s: 17 min
    of the planar reference's right-hand side on a shared machine)."""
    config = planar_config("paper", current=False)
    planar, robot = ReferenceModel(config), ReferenceRobot(config)
    t_rec, t_pow = stroke_durations(config)
    breaks = [t for t in (0.0, t_rec, t_rec + t_pow) if t < duration] + [duration]
    y_p, y_r = planar.y0, robot.start_state()
    for a, b in zip(breaks[:-1], breaks[1:]):
        y_p = solve_ivp(planar.rhs, (a, b), y_p, **TIGHT).y[:, -1]
        y_r = solve_ivp(robot.rhs, (a, b), y_r, **TIGHT).y[:, -1]
    got = robot.planar_state(y_r)
    # the same equations (to 1e-16, the terms test), each integrated to rtol 1e-10: in
    # 0.25 s they differ by 4e-12 m in X and 7e-11 m/s in v_x
    for i in (I_X, I_Y, I_PSI):
        assert abs(got[i] - y_p[i]) < 1e-7, i
    assert abs(got[I_NU] - y_p[I_NU]) < 1e-7
    assert abs(y_p[I_X]) > 1e-3  # it swam (backwards first, in the recovery stroke)
    heave = np.concatenate([[y_r[K_Z] + config.body3d.start_depth],
                            y_r[K_QUATERNION + 1:K_QUATERNION + 3], y_r[K_NU + 2:K_NU + 5]])
    # Z, roll and pitch stay zero to round-off accumulated by the integrator
    assert np.abs(heave).max() < 1e-9, heave


@pytest.mark.parametrize("coupling", ["full", "paper"])
def test_a_uniform_current_is_still_water_carried_along(coupling, rng):
    """Galilean: the robot at any state plus the current's velocity (body frame) accelerates as
    in still water, less the turning frame's -omega x v_c."""
    still = get_config("paper").with_overrides({
        "options.coupling": coupling, "body3d.tilt_left": 0.25, "body3d.tilt_right": -0.3,
        "body3d.slider_mass": 0.1})
    flowing = still.with_overrides({"current.kind": "uniform", "current.speed": 0.07,
                                    "current.direction": 2.2})
    calm, carried = ReferenceRobot(still, slider_command=0.01), \
        ReferenceRobot(flowing, slider_command=0.01)
    u_c = 0.07 * np.array([math.cos(2.2), math.sin(2.2), 0.0])
    for _ in range(5):
        y = tumbling_state(calm, rng)
        y[K_SLIDER] = 0.004
        w = y[K_NU + 3:K_NU + 6]
        v_c = calm.rotation(y).inv().apply(u_c)
        y_c = y.copy()
        y_c[K_NU:K_NU + 3] += v_c
        want = calm.accelerations(0.3, y)[0]
        want[:3] -= np.cross(w, v_c)
        got = carried.accelerations(0.3, y_c)[0]
        # round-off of accelerations ~10 m/s^2 (the fins' rates) solved with M's condition
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-10 * np.abs(want).max())


def tumbling_state(robot, rng):
    y = robot.start_state()
    q = rng.normal(size=4)
    y[K_QUATERNION:K_QUATERNION + 4] = q / np.linalg.norm(q)
    y[K_Q_FIN:K_Q_FIN + 6] += rng.uniform(-0.3, 0.3, 6)
    y[K_NU:K_NU + N_SPATIAL_NU] = np.concatenate([rng.uniform(-0.1, 0.1, 6),
                                                  rng.uniform(-2, 2, 6)])
    return y


@pytest.mark.parametrize("duration", [0.25, pytest.param(2.0, marks=pytest.mark.slow)])
def test_energy_is_conserved_with_the_fluid_off_and_the_shafts_tilted(duration, rng):
    base = get_config("paper")
    # one joint stiffness: Eq. 7's switch at the rest angle is C^1 only and costs DOP853
    # thousands of steps at each crossing (the planar reference's energy tests hold it)
    config = base.with_overrides({
        **FLUID_OFF, "body3d.tilt_left": 0.3, "body3d.tilt_right": -0.2,
        "body3d.cg_x": 0.003, "body3d.net_buoyancy": 0.05, "joint.k_stiff": base.joint.k_soft})
    robot = ReferenceRobot(config, drive_off(config))
    y0 = tumbling_state(robot, rng)
    sol = solve_ivp(robot.rhs, (0.0, duration), y0, dense_output=True, **TIGHT)
    assert sol.success
    e0 = robot.energy(y0)
    scale = robot.kinetic_energy(y0)
    drift = max(abs(robot.energy(sol.sol(t)) - e0) for t in np.linspace(0, duration, 21))
    # the drift is the integrator's (1.2e-11 in 0.25 s at rtol 1e-10, 7e-11 in 0.5 s); a wrong
    # velocity product or weight Jacobian moves it by >= 1e-4 of the kinetic energy (the
    # panels' net weight 1 % too large in their loads only: 2.7e-4 within 0.25 s)
    assert drift < 1e-8 * scale, drift / scale
    assert scale > 1e-4 and abs(sol.y[K_Z, -1] - y0[K_Z]) > 1e-3  # it moved and sank/rose


@pytest.mark.parametrize("duration", [0.2, pytest.param(0.8, marks=pytest.mark.slow)])
def test_momentum_is_conserved_while_the_servos_move(duration, rng):
    base = get_config("paper")
    config = base.with_overrides({
        **FLUID_OFF, "fluid.gravity": 0.0, "body3d.slider_mass": 0.2,
        "body3d.cg_x": 0.003, "body3d.cg_z": -0.004, "joint.k_stiff": base.joint.k_soft})
    robot = ReferenceRobot(config, drive_off(config), tilt_command=(0.4, -0.5),
                           slider_command=0.015)
    y0 = tumbling_state(robot, rng)
    sol = solve_ivp(robot.rhs, (0.0, duration), y0, dense_output=True, **TIGHT)
    p0, h0 = robot.momentum(y0)
    for t in np.linspace(0, duration, 9):
        p, h = robot.momentum(sol.sol(t))
        # the integrator keeps them to ~3e-11; dropping beta'' from the fins' accelerations
        # moves them by 4e-4 kg m/s and 7e-5 kg m^2/s within 0.2 s
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-9)
        np.testing.assert_allclose(h, h0, rtol=0, atol=1e-9)
    # the servos moved: both tilts past their speed-limited phase (3 rad/s, where beta'' is
    # zero) into the first-order approach, where beta'' is not; the slider towards 15 mm
    if duration >= 0.8:
        assert sol.y[K_BETA_L, -1] == pytest.approx(0.4, abs=1e-3)
        assert sol.y[K_BETA_L + 1, -1] == pytest.approx(-0.5, abs=1e-3)
        assert sol.y[K_SLIDER, -1] > 0.01
    else:
        assert 0.3 < sol.y[K_BETA_L, -1] < 0.4 and -0.5 < sol.y[K_BETA_L + 1, -1] < -0.4
        assert sol.y[K_SLIDER, -1] > 0.008


def test_the_panels_net_weight_is_eq7(rng):
    config = get_config("paper")
    neutral = config.with_overrides({"panel.density": config.fluid.density})
    robot, without = ReferenceRobot(config), ReferenceRobot(neutral)
    p = config.panel
    m_bg = (p.density - config.fluid.density) * p.mass / p.density
    lever = m_bg * config.fluid.gravity * p.centroid_chord
    for _ in range(10):
        y = random_planar_state(robot, rng, symmetric=False)
        y[K_QUATERNION:K_QUATERNION + 4] = (1.0, 0.0, 0.0, 0.0)
        q = robot.panel_loads(y) - without.panel_loads(y)  # the joints' torques cancel
        want = np.zeros(N_SPATIAL_NU)
        want[2] = -4 * m_bg * config.fluid.gravity  # the parts' net weight on the heave row
        for fin in range(2):
            j = N_SPATIAL_BODY + FIN_STRIDE * fin
            g1, g2 = y[K_Q_FIN + FIN_STRIDE * fin + 1], y[K_Q_FIN + FIN_STRIDE * fin + 2]
            # -d/dgamma of m_BG g c_d (cos gamma_1 - cos gamma_2)
            want[j + 1], want[j + 2] = lever * math.sin(g1), -lever * math.sin(g2)
        assert lever > 1e-5
        # body rows: roll and pitch moments of the weight at the centroids are not Eq. 7's
        rows = [0, 1, 2, 5, *range(N_SPATIAL_BODY, N_SPATIAL_NU)]
        np.testing.assert_allclose(q[rows], want[rows], rtol=0, atol=1e-12)


def test_a_tilted_fin_pushes_down_by_sin_beta(rng):
    """Body at rest, no added mass (so the stroke force is the drag of the fins' own motion,
    which the tilt only rotates), tilts held: F_z = -sin(beta) F_x of the untilted fin."""
    base = get_config("paper").with_overrides({"fin_hydro.inertia_coefficient": 0.0})
    tilts = (0.35, -0.2)
    tilted = base.with_overrides({"body3d.tilt_left": tilts[0], "body3d.tilt_right": tilts[1]})
    flat, robot = ReferenceRobot(base), ReferenceRobot(tilted)
    for _ in range(10):
        y = robot.start_state()
        y[K_Q_FIN:K_Q_FIN + 6] += rng.uniform(-0.8, 0.8, 6)
        y[K_FIN_RATES:K_FIN_RATES + 6] = rng.uniform(-3, 3, 6)
        y_flat = y.copy()
        y_flat[K_BETA_L:K_BETA_L + 2] = 0.0
        up, down = flat.channels(0.2, y_flat), robot.channels(0.2, y)
        share = [up[f"thrust_{s}"] * math.sin(y[K_Q_FIN + FIN_STRIDE * k])
                 for k, s in enumerate("LR")]
        assert abs(up["thrust_x"] - sum(share)) < 1e-12
        assert abs(up["thrust_z"]) < 1e-12
        assert down["thrust_z"] == pytest.approx(
            -sum(math.sin(b) * x for b, x in zip(tilts, share)), rel=0, abs=1e-12)
        assert down["thrust_x"] == pytest.approx(
            sum(math.cos(b) * x for b, x in zip(tilts, share)), rel=0, abs=1e-12)
        assert abs(down["thrust_z"]) > 1e-4


def test_channels_are_the_spatial_output_table():
    robot = ReferenceRobot(get_config("paper"))
    out = robot.channels(0.1, robot.start_state())
    assert set(out) == {s.name for s in SPATIAL_OUTPUT_TABLE}
    assert set(OUTPUT_NAMES) < set(out)
    assert out["depth"] == robot.config.body3d.start_depth
