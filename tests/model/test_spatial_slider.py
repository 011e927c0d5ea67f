"""The centre-variation mechanism (:mod:`foldfin.model.spatial.slider`) and Lamb's one formula.

* Static trim: the slider at x_s pitches the ballasted body until the centre of mass of body and
  slider is under the centre of buoyancy, m_s x_s cos(theta) = m BG sin(theta).
* The reaction: with the fluid and gravity off, body and slider conserve their linear and
  angular momentum while the slider moves, and their centre of mass drifts at the constant
  velocity P / m (stays put from rest).
* The servo: a small step follows 1 - exp(-omega_s t) (63.2 % at t = 1/omega_s); a large one
  ramps at the speed limit and stops at the travel.
* The slider at its centre at rest gives the body's right-hand side bitwise.
* Compiled against :class:`foldfin.model.spatial.ReferenceSliderBody` at random states.
"""

import math

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from foldfin.config.params import Config
from foldfin.model.spatial import (
    ReferenceSliderBody,
    SliderBody,
    SpatialBody,
    slider_state,
    state,
)
from foldfin.model.spatial.added_mass import lamb_k_factors
from foldfin.model.spatial.kinematics import QUATERNION_GAIN, euler_angles, quaternion_from_euler
from foldfin.model.spatial.slider import I_SLIDER, pack_slider

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

SLIDER = {"body3d.slider_mass": 0.2, "body3d.slider_z": -0.01}
"""A 0.2 kg slider 1 cm below the axis in the default (ballasted) body."""
FLUID_AND_GRAVITY_OFF = {
    "body_hydro.drag_coefficient": 0.0, "body_hydro.lift_coefficient": 0.0,
    "body_hydro.moment_coefficient": 0.0, "body3d.pitch_moment_coefficient": 0.0,
    "body3d.roll_damping": 0.0, "body_hydro.added_mass_x": 0.0, "body_hydro.added_mass_y": 0.0,
    "body_hydro.added_inertia_z": 0.0, "fluid.gravity": 0.0}


def pitch_acceleration(config, theta, x_s):
    """q' of the body at rest at pitch ``theta`` with the slider held at ``x_s``."""
    x = slider_state(state((0, 0, -0.3), quaternion_from_euler(0.0, theta, 0.0)), x_s)
    return SliderBody(config, command=x_s).rhs(0.0, x)[11]


@pytest.mark.parametrize("x_s", [0.004, -0.01, 0.02])
def test_static_trim_pitch_balances_the_moved_weight(x_s):
    config = Config().with_overrides(SLIDER)
    m, m_s, bg = config.body.mass, config.body3d.slider_mass, config.body3d.metacentric_height
    # the centre of mass (m_s x_s / m, 0, -BG) under the centre of buoyancy: tan = m_s x_s/(m BG)
    want = math.atan2(m_s * x_s, m * bg)
    got = brentq(lambda th: pitch_acceleration(config, th, x_s), -1.2, 1.2, xtol=1e-15)
    # brentq to 1e-15 on a moment of slope W BG / cos(theta) ~ 0.05 N m/rad evaluated to
    # round-off (1e-17 N m): the root is good to ~1e-14 rad; a wrong lever arm (z_s in it, or
    # the slider's weight missing) moves it by >= 1e-3 rad
    assert got == pytest.approx(want, abs=1e-12)
    # and at the trim every acceleration vanishes (neutral buoyancy: no net force)
    x = slider_state(state((0, 0, -0.3), quaternion_from_euler(0.0, got, 0.0)), x_s)
    assert np.abs(SliderBody(config, command=x_s).rhs(0.0, x)).max() < 1e-12
    # and in the reference, whose weight moment is written apart (same round-off bound)
    assert np.abs(ReferenceSliderBody(config, command=x_s).rhs(0.0, x)).max() < 1e-12


def test_the_slider_pitches_the_nose_down_when_it_moves_forward():
    config = Config().with_overrides(SLIDER)
    # a positive pitch puts the nose down (z up): a forward slider gives theta > 0
    assert pitch_acceleration(config, 0.0, 0.01) > 0.0
    assert pitch_acceleration(config, 0.0, -0.01) < 0.0


@pytest.mark.parametrize("velocity", [(0.0,) * 6, (0.1, 0.03, -0.02, 0.8, -0.5, 0.6)])
def test_the_reaction_conserves_momentum_and_the_centre_of_mass(velocity):
    config = Config().with_overrides({**SLIDER, **FLUID_AND_GRAVITY_OFF,
                                      "body3d.cg_x": 0.004, "body3d.slider_speed": 0.08})
    x0 = slider_state(state((0.1, 0.0, -0.3), quaternion_from_euler(0.1, -0.2, 0.3), velocity),
                      -0.005)
    body = SliderBody(config, command=0.018)  # 0.18 m/s asked: speed-limited, then the lag
    sol = solve_ivp(body.rhs, (0.0, 1.5), x0, method="DOP853", rtol=1e-11, atol=1e-13,
                    dense_output=True)
    assert sol.success
    reference = ReferenceSliderBody(config, command=0.018)
    linear0, angular0 = reference.momentum(x0)
    total = config.body.mass
    centre0 = reference.centre_of_mass(x0)
    for t in np.linspace(0.0, 1.5, 16):
        x = sol.sol(t)
        linear, angular = reference.momentum(x)
        # DOP853 at rtol 1e-11 over 1.5 s: the drift is ~1e-10 of the scale (m_s x_s' = 0.016
        # kg m/s, ~0.1 kg m/s of the body's motion); a lost reaction term (x_s'', 2 omega x
        # x_s') or a slider left out of M leaves an error of order m_s x_s' = 1e-2
        np.testing.assert_allclose(linear, linear0, atol=1e-9)
        np.testing.assert_allclose(angular, angular0, atol=1e-9)
        np.testing.assert_allclose(reference.centre_of_mass(x), centre0 + linear0 / total * t,
                                   atol=1e-9)
    assert sol.y[I_SLIDER, -1] == pytest.approx(0.018, abs=1e-4)  # the slider did move
    if not any(velocity):  # from rest the body recoils: it pitches and moves back
        assert abs(euler_angles(sol.y[3:7, -1])[1] - euler_angles(x0[3:7])[1]) > 1e-3


def servo_run(config, command, span, x0=0.0):
    body = SliderBody(config, command=command)
    return solve_ivp(body.rhs, (0.0, span), slider_state(state((0, 0, -0.3)), x0),
                     method="DOP853", rtol=1e-11, atol=1e-14, dense_output=True)


def test_a_small_step_follows_the_first_order_lag():
    config = Config().with_overrides(SLIDER)
    omega = config.body3d.slider_bandwidth
    step = 0.002  # omega step = 0.02 m/s < the 0.05 m/s limit: the lag is linear throughout
    sol = servo_run(config, step, 5.0 / omega)
    t = np.linspace(0.0, 5.0 / omega, 41)
    # the servo is x_s alone (the body's motion does not load it): the closed form to the
    # integrator's tolerance (1e-11 of 2 mm); a wrong bandwidth by 1 % is 7e-6 m off at 1/omega
    np.testing.assert_allclose(sol.sol(t)[I_SLIDER], step * (1.0 - np.exp(-omega * t)),
                               atol=1e-12)
    assert sol.sol(1.0 / omega)[I_SLIDER] / step == pytest.approx(1.0 - math.exp(-1.0),
                                                                  abs=1e-9)


def test_a_large_step_ramps_at_the_speed_limit_and_stops_at_the_travel():
    config = Config().with_overrides(SLIDER)
    b3 = config.body3d
    omega, speed, travel = b3.slider_bandwidth, b3.slider_speed, b3.slider_travel
    # 3 cm asked beyond the 2 cm travel: the target is 2 cm; the ramp at 5 cm/s ends where
    # omega (travel - x) = speed, then the lag
    x_knee = travel - speed / omega
    t_knee = x_knee / speed
    sol = servo_run(config, 0.03, 1.0)
    t = np.linspace(0.0, 1.0, 51)
    want = np.where(t < t_knee, speed * t,
                    travel - (travel - x_knee) * np.exp(-omega * (t - t_knee)))
    # the right-hand side's kink at the knee costs the adaptive step a few digits: 1e-9 m of
    # 2 cm; a missed speed limit is 0.15 m/s x 0.1 s = 1.5 cm off
    np.testing.assert_allclose(sol.sol(t)[I_SLIDER], want, atol=1e-9)
    assert np.abs(sol.y[I_SLIDER]).max() <= travel


def test_the_centred_slider_gives_the_bodys_equations_bitwise():
    rng = np.random.default_rng(3)
    config = Config().with_overrides({**SLIDER, "body3d.cg_x": 0.003,
                                      "body3d.added_mass": "spheroid"})
    tau = rng.uniform(-0.05, 0.05, 6)
    for _ in range(10):
        q = rng.normal(size=4)
        x = state(rng.uniform(-1, 0, 3), q / np.linalg.norm(q), rng.uniform(-1, 1, 6))
        with_slider = SliderBody(config, tau, command=0.0).rhs(0.0, slider_state(x, 0.0))
        # the slider's terms are exact zeros at its centre at rest: the body's sums unchanged
        np.testing.assert_array_equal(with_slider[:13], SpatialBody(config, tau).rhs(0.0, x))
        assert with_slider[I_SLIDER] == 0.0


def random_slider_body(rng):
    return Config().with_overrides({
        "body3d.cg_x": rng.uniform(-0.02, 0.02), "body3d.cg_y": rng.uniform(-0.01, 0.01),
        "body3d.cg_z": rng.uniform(-0.02, 0.01), "body3d.net_buoyancy": rng.uniform(-1, 1),
        "body3d.added_mass": str(rng.choice(["table", "spheroid"])),
        "body3d.slider_mass": rng.uniform(0.05, 0.5), "body3d.slider_z": rng.uniform(-0.02, 0.02),
        "body3d.slider_travel": rng.uniform(0.01, 0.04),
        "body3d.slider_bandwidth": rng.uniform(2, 30),
        "body3d.slider_speed": rng.uniform(0.01, 0.2)})


def test_compiled_slider_matches_the_reference_at_random_states():
    rng = np.random.default_rng(23)
    for _ in range(20):
        config = random_slider_body(rng)
        travel = config.body3d.slider_travel
        tau = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.02, 0.02, 3)])
        command = rng.uniform(-1.5, 1.5) * travel  # saturated at the travel in some
        compiled = SliderBody(config, tau, command)
        reference = ReferenceSliderBody(config, tau, command, quaternion_gain=QUATERNION_GAIN)
        for _ in range(5):
            q = rng.normal(size=4)
            x = slider_state(state(rng.uniform(-1, 1, 3), q / np.linalg.norm(q),
                                   np.concatenate([rng.uniform(-0.3, 0.3, 3),
                                                   rng.uniform(-3, 3, 3)])),
                             rng.uniform(-travel, travel))
            got, want = compiled.rhs(0.0, x), reference.rhs(0.0, x)
            # as the body's own check: the same equations in another order, round-off times
            # the condition of M (~1e4); a lost or wrong-signed slider term is of the order of
            # m_s x_s' omega / m ~ 1e-3 of the rates
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-11 * np.abs(want).max())


def test_a_slider_heavier_than_the_body_is_refused():
    with pytest.raises(ValueError, match="body3d.slider_mass: expected at most body.mass"):
        pack_slider(Config().with_overrides({"body3d.slider_mass": 2.0}))
    with pytest.raises(ValueError, match="body3d.slider_bandwidth"):
        Config().with_overrides({"body3d.slider_bandwidth": 0.0})


def lamb_exact(b):
    """Lamb's closed forms of the spheroid (1, ``b``) in 50-digit arithmetic (mpmath)."""
    mp.mp.dps = 50
    e2 = 1 - mp.mpf(b) ** 2
    e = mp.sqrt(e2)
    log = mp.log((1 + e) / (1 - e))
    alpha0 = 2 * (1 - e2) / e**3 * (log / 2 - e)
    beta0 = 1 / e2 - (1 - e2) / (2 * e**3) * log
    k_rot = e2**2 * (beta0 - alpha0) / ((2 - e2) * (2 * e2 - (2 - e2) * (beta0 - alpha0)))
    return [float(alpha0 / (2 - alpha0)), float(beta0 / (2 - beta0)), float(k_rot)]


@pytest.mark.parametrize("e", [1e-6, 1e-3, 2e-3, 0.01, 0.0199, 0.0201, 0.05, 0.3, 0.987])
def test_lambs_k_factors_near_the_sphere_against_50_digits(e):
    # the series below e = 0.02 leaves O(e^6) = 6.4e-11, the closed forms above it lose
    # eps / e^3 = 2.8e-11: 1e-10 holds on both sides of the switch (measured: 1.4e-11 at
    # 0.0201); the closed forms alone are 8e-10 off at e = 2e-3 (2.5e-7 just above 1e-3), a
    # series without its e^4 term 2e-8 off at 0.0199
    b = math.sqrt(1.0 - e * e)
    np.testing.assert_allclose(lamb_k_factors(1.0, b), lamb_exact(b), atol=1e-10)


def test_the_sphere_is_exact():
    assert lamb_k_factors(1.0, 1.0) == (0.5, 0.5, 0.0)
