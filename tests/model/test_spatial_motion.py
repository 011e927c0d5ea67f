"""The six-degree-of-freedom body in motion: small oscillations, conservation laws, the Munk
moment, the quaternion.

Every integration uses scipy's ``solve_ivp`` (DOP853) on the compiled right-hand side; the
energy and the impulses are those of :class:`foldfin.model.spatial.ReferenceBody`, which
shares no kernel with it.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from foldfin.config.params import Config
from foldfin.model.spatial import ReferenceBody, SpatialBody, state
from foldfin.model.spatial.kinematics import euler_angles, quaternion_from_euler, rotation

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

FLUID_OFF = {"body_hydro.drag_coefficient": 0.0, "body_hydro.lift_coefficient": 0.0,
             "body_hydro.moment_coefficient": 0.0, "body3d.pitch_moment_coefficient": 0.0,
             "body3d.roll_damping": 0.0}
"""The fluid's damping off; its added mass (Table II) stays."""
BALLASTED = Config().with_overrides(FLUID_OFF)
"""The default body (centre of gravity 5 mm below the centre of buoyancy), undamped."""
TIGHT = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-13}


def period(config, axis):
    """The measured period (s) of a small free oscillation about ``axis`` (1 roll, 2 pitch)
    from rest at 0.01 rad, by the zero crossings of that quaternion component."""
    angles = [0.0, 0.0, 0.0]
    angles[axis - 1] = 0.01
    x0 = state((0, 0, -0.5), quaternion_from_euler(*angles))

    def crossing(t, x):
        return x[3 + axis]

    sol = solve_ivp(SpatialBody(config).rhs, (0, 9.0), x0, events=crossing, **TIGHT)
    times = sol.t_events[0]
    assert len(times) >= 6
    return 2 * np.mean(np.diff(times))


def closed_form(config, axis):
    """T = 2 pi sqrt(I / (W BG)) with I the linearised inertia: I_o + A of the axis less the
    share the coupled translation (surge for pitch, sway for roll, through m z_g) takes, and
    the naive T with I = I_g + A about the centre of gravity."""
    mass = SpatialBody(config).mass
    k = 2 + axis  # nu index of roll (3) or pitch (4)
    j = 1 if axis == 1 else 0  # the translation it couples to
    effective = mass[k, k] - mass[k, j] ** 2 / mass[j, j]
    b3 = config.body3d
    bh = config.body_hydro
    naive = (b3.inertia_x, b3.inertia_y)[axis - 1] + (0.0, bh.added_inertia_z)[axis - 1]
    stiffness = config.body.mass * config.fluid.gravity * config.body3d.metacentric_height
    return 2 * math.pi * math.sqrt(effective / stiffness), \
        2 * math.pi * math.sqrt(naive / stiffness)


@pytest.mark.parametrize("axis", [1, 2], ids=["roll", "pitch"])
def test_small_oscillations_have_the_closed_form_period(axis):
    measured = period(BALLASTED, axis)
    exact, naive = closed_form(BALLASTED, axis)
    # 0.01 rad lengthens a pendulum's period by theta_0^2/16 = 6e-6; the event times are
    # roots of the solver's dense output (rtol 1e-11): 1e-4 leaves 15x room; a wrong inertia,
    # added mass or restoring arm moves T by their relative error over two (BG, I: > 1e-2)
    assert measured == pytest.approx(exact, rel=1e-4)
    if axis == 2:  # the target: pitch within 2 % of T with I_g + A
        assert measured == pytest.approx(naive, rel=2e-2)


def test_a_heavier_ballast_shortens_the_period_as_its_square_root():
    deeper = BALLASTED.with_overrides({"body3d.cg_z": -0.02})
    ratio = period(BALLASTED, 2) / period(deeper, 2)
    exact = closed_form(BALLASTED, 2)[0] / closed_form(deeper, 2)[0]
    assert ratio == pytest.approx(exact, rel=2e-4)  # two measurements at 1e-4 each
    assert ratio > 1.9  # BG 4x: about sqrt(4), less the larger m z_g^2 in I_o


def tumbling_state():
    return state((0.1, -0.2, -0.4), quaternion_from_euler(0.3, -0.5, 1.0),
                 (0.12, -0.05, 0.04, 2.0, -1.5, 1.0))


def test_energy_is_conserved_with_the_fluid_damping_off():
    config = BALLASTED.with_overrides({"body3d.cg_x": 0.01, "body3d.cg_y": -0.004,
                                       "body3d.net_buoyancy": 0.05,
                                       "body3d.added_mass": "spheroid"})
    reference = ReferenceBody(config)
    sol = solve_ivp(SpatialBody(config).rhs, (0, 4), tumbling_state(), **TIGHT)
    energies = np.array([reference.energy(x) for x in sol.y.T])
    kinetic = 0.5 * tumbling_state()[7:] @ reference.mass_matrix() @ tumbling_state()[7:]
    # solver error at rtol 1e-11 over 4 s of tumbling: ~1e-10 of the energy; a wrong C(nu)
    # (not skew-symmetric) or restoring moment trades energy at the rate of the motion (~1)
    assert np.ptp(energies) <= 1e-8 * kinetic
    assert np.ptp(sol.y[2]) > 1e-3  # it moved vertically: the potential took part


def test_kirchhoff_impulses_are_conserved_without_restoring():
    config = BALLASTED.with_overrides({"fluid.gravity": 0.0, "body3d.cg_x": 0.01,
                                       "body3d.cg_z": -0.01, "body3d.added_mass": "spheroid"})
    reference = ReferenceBody(config)
    sol = solve_ivp(SpatialBody(config).rhs, (0, 4), tumbling_state(), **TIGHT)
    linear, angular = zip(*(reference.impulse(x) for x in sol.y.T))
    linear, angular = np.array(linear), np.array(angular)
    # the same solver error as the energy's; the impulses turn with the body at ~2 rad/s, so
    # a missing omega x P term moves them by their own size within the run
    for impulse in (linear, angular):
        assert np.abs(impulse - impulse[0]).max() <= 1e-9 * np.abs(impulse[0]).max()
    body_frame = np.array([x[7:10] for x in sol.y.T])
    assert np.ptp(body_frame[:, 0]) > 1e-2  # while the body-frame velocities change


def test_munk_moment_in_a_yawed_translation():
    config = BALLASTED.with_overrides({"body3d.cg_z": 0.0, "fluid.gravity": 0.0})
    u, w = 0.2, 0.05
    body = SpatialBody(config)
    rates = body.rhs(0.0, state((0, 0, -0.5), (1, 0, 0, 0), (u, 0, w, 0, 0, 0)))
    bh = config.body_hydro
    moment = (bh.added_mass_y - bh.added_mass_x) * u * w  # (m_z - m_x) u w, heave = sway
    np.testing.assert_allclose(rates[11] * body.mass[4, 4], moment, rtol=1e-13)
    assert rates[11] > 0  # about +y: nose down, away from the velocity, which points above it
    sol = solve_ivp(body.rhs, (0, 0.5), state((0, 0, -0.5), (1, 0, 0, 0), (u, 0, w, 0, 0, 0)),
                    **TIGHT)
    x = sol.y[:, -1]
    assert math.atan2(x[9], x[7]) > math.atan2(w, u) * 1.05  # the angle of attack grows


def test_quaternion_norm_is_conserved_and_restored():
    x0 = tumbling_state()
    free = solve_ivp(SpatialBody(BALLASTED, quaternion_gain=0.0).rhs, (0, 5), x0, **TIGHT)
    norms = np.linalg.norm(free.y[3:7], axis=0)
    assert np.abs(norms - 1).max() <= 1e-9  # T(q) omega is tangent to the sphere
    x0[3:7] *= 1.01
    drifted = solve_ivp(SpatialBody(BALLASTED).rhs, (0, 1.5), x0, **TIGHT)
    norm = np.linalg.norm(drifted.y[3:7], axis=0)
    # gamma = 10 1/s: 1 - |q|^2 decays as exp(-gamma t) near the sphere, 2e-2 -> 6e-9 in 1.5 s
    assert abs(norm[-1] - 1) <= 1e-7
    kept = solve_ivp(SpatialBody(BALLASTED, quaternion_gain=0.0).rhs, (0, 1.5), x0, **TIGHT)
    assert abs(np.linalg.norm(kept.y[3:7, -1]) - 1.01) <= 1e-9  # without the term, it stays


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["up", "down"])
@pytest.mark.parametrize("axis", [3, 4], ids=["roll", "pitch"])
def test_rotation_through_ninety_degrees_has_no_singularity(axis, sign):
    config = BALLASTED.with_overrides({"body3d.cg_z": 0.0, "fluid.gravity": 0.0})
    nu = np.zeros(6)
    nu[axis] = sign  # 1 rad/s about a principal axis: a pure spin, angle = sign t
    times = np.linspace(0, math.pi, 181)
    sol = solve_ivp(SpatialBody(config).rhs, (0, math.pi), state((0, 0, -0.5), velocity=nu),
                    t_eval=times, **TIGHT)
    spin = np.zeros((len(times), 4))
    spin[:, 0], spin[:, axis - 2] = np.cos(times / 2), sign * np.sin(times / 2)
    # the closed form q = (cos t/2, sin t/2 e_axis): the solver's error only
    np.testing.assert_allclose(sol.y[3:7].T, spin, atol=1e-9)
    for q in sol.y[3:7].T:
        angles = euler_angles(q)
        # the Euler angles, singular at +-90 deg pitch, rebuild the attitude everywhere
        np.testing.assert_allclose(rotation(quaternion_from_euler(*angles)), rotation(q),
                                   atol=1e-7)
    pitch = np.array([euler_angles(q)[1] for q in sol.y[3:7].T])
    if axis == 4:  # through +-90 deg
        assert np.abs(pitch).max() == pytest.approx(math.pi / 2, abs=1e-6)
        assert np.sign(pitch[1:-1]).min() == np.sign(pitch[1:-1]).max() == sign
