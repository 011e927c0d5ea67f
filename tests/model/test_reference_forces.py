"""The reference's force laws (written again from the paper) against the engine's kernels.

Two independent codings of each law of Eqs. 1-2, 7, 9, 12, 14, 16, 17 (the kernels: scalar
branches compiled by numba; :mod:`foldfin.model.reference_forces`: vector and piecewise
numpy) must agree at random arguments for every option that selects a reading. A planted bug
in either shows here in milliseconds, before any run. Both evaluate the same formula in a
different order, so agreement is to round-off: 1e-12 relative (float64 eps 2.2e-16 times a few
tens of operations, with four decades to spare).
"""

import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from foldfin.config.presets import FIN_TYPES, get_config
from foldfin.model import reference_forces as law
from foldfin.model.inertia import part_inertias
from foldfin.model.kernels.actuation import (
    hinge_stop_torque,
    modulated_torque,
    servo_torque,
    stroke_torque,
)
from foldfin.model.kernels.body_hydro import body_fluid_forces
from foldfin.model.kernels.joints import buoyancy_torque, joint_energy, joint_torque
from foldfin.model.kernels.morison import strip_coefficients, strip_drag
from foldfin.model.packing import MODULATION_SIGNS, SOFT_SIDE_SIGNS, SOFT_SIGNS

RTOL = 1e-12  # same formula, different order of operations (see the module docstring)


@pytest.mark.parametrize("eps", [(1.0, 3.0), (0.4, 2.0), (2.5, 4.0)])
def test_stroke_waveform_equals_kernel(eps, rng):
    c = get_config("literal").with_overrides({"drive.eps_t": eps[0], "drive.eps_p": eps[1]})
    d = c.drive
    t_rec, t_pow = law.stroke_durations(c)
    p_rec, p_pow = law.stroke_peaks(c)
    # the reference's own reading of Sec. 4.3 against the config's
    assert (t_rec, t_pow, p_rec, p_pow) == pytest.approx(
        (d.recovery_time, d.power_time, d.recovery_peak, d.power_peak), rel=RTOL)
    for t in rng.uniform(0, 10 * d.period, 200):
        want = stroke_torque(t, d.period, d.recovery_time, d.power_time, d.recovery_peak,
                             d.power_peak)
        assert law.stroke_waveform(c, t) == pytest.approx(want, rel=RTOL, abs=1e-15)


@pytest.mark.parametrize("sign", ["stabilising", "printed"])
def test_modulation_equals_kernel(sign, rng):
    c = get_config("literal").with_overrides({"options.modulation_sign": sign})
    s = MODULATION_SIGNS[sign]
    for tau, e_l, e_r in rng.normal(size=(100, 3)) * [0.02, 0.5, 0.5]:
        tau_l, tau_r = law.modulated_drive(c, tau, e_l, e_r)
        assert tau_r == pytest.approx(modulated_torque(tau, e_r, c.drive.k_delta, s, 1.0),
                                      rel=RTOL)
        assert tau_l == pytest.approx(modulated_torque(tau, e_l, c.drive.k_delta, s, -1.0),
                                      rel=RTOL)


@pytest.mark.parametrize("ramp", [0.0, 0.05])
def test_servo_and_stops_equal_kernels(rng, ramp):
    # a ramp of 0.05 rad: a good share of the random angles past a stop fall inside it
    c = get_config("literal").with_overrides({"actuator.stop_damping_depth": ramp})
    a = c.actuator
    m = a.stop_margin
    for th, thd in rng.normal(size=(300, 2)) * [2.0, 5.0]:
        assert law.servo_hold(c, th, thd, 0.3) == pytest.approx(
            servo_torque(th, thd, 0.3, a.servo_kp, a.servo_kd), rel=RTOL, abs=1e-15)
        right = hinge_stop_torque(th, thd, m, math.pi - m, a.stop_stiffness, a.stop_damping,
                                  ramp)
        left = hinge_stop_torque(th, thd, -math.pi + m, -m, a.stop_stiffness, a.stop_damping,
                                 ramp)
        assert law.stop_torque(c, th, thd, +1) == pytest.approx(right, rel=RTOL, abs=1e-15)
        assert law.stop_torque(c, th, thd, -1) == pytest.approx(left, rel=RTOL, abs=1e-15)


@pytest.mark.parametrize("soft_side", ["recovery-trailing", "power-trailing"])
@pytest.mark.parametrize("fin", FIN_TYPES)
def test_joint_laws_equal_kernels(soft_side, fin, rng):
    c = get_config("literal", fin).with_overrides({"options.soft_side": soft_side,
                                                  "joint.rest_angle": 0.15})
    j = c.joint
    soft = law.fold_directions(c)
    np.testing.assert_array_equal(soft, SOFT_SIDE_SIGNS[soft_side] * SOFT_SIGNS)
    # exactly at the rest angle (where every run starts): no elastic torque or energy, on
    # either side of the switch
    for fin_i in range(2):
        for k in range(2):
            s = soft[fin_i, k]
            g0 = s * j.rest_angle
            assert joint_torque(g0, 0.0, s, j.k_soft, j.k_stiff, j.damping, j.rest_angle) == 0.0
            assert joint_energy(g0, s, j.k_soft, j.k_stiff, j.rest_angle) == 0.0
            assert law.joint_law(c, g0, 0.0, s) == 0.0 and law.joint_potential(c, g0, s) == 0.0
    weight_moment = c.net_panel_mass * c.fluid.gravity * c.panel.centroid_chord
    for g, gd in rng.normal(size=(100, 2)) * [0.8, 3.0]:
        for fin_i in range(2):
            for k in range(2):
                s = soft[fin_i, k]
                assert law.joint_law(c, g, gd, s) == pytest.approx(
                    joint_torque(g, gd, s, j.k_soft, j.k_stiff, j.damping, j.rest_angle),
                    rel=RTOL, abs=1e-18)
                assert law.joint_potential(c, g, s) == pytest.approx(
                    joint_energy(g, s, j.k_soft, j.k_stiff, j.rest_angle), rel=RTOL, abs=1e-18)
        # Eq. 7's weight term: the net weight F_z at the upper centroid, height c_d cos(gamma),
        # does the virtual work F_z d(c_d cos g) = -F_z c_d sin(g) dg
        force = law.panel_weight_force(c)[2]
        assert -force * c.panel.centroid_chord * math.sin(g) == pytest.approx(
            buoyancy_torque(g, 1, weight_moment), rel=RTOL, abs=1e-18)


@pytest.mark.parametrize("body_drag", ["opposing-velocity", "printed"])
def test_body_fluid_load_equals_kernel(body_drag, rng):
    c = get_config("literal").with_overrides({"options.body_drag": body_drag})
    bh = c.body_hydro
    for vx, vy, wz in rng.normal(size=(200, 3)) * [0.2, 0.05, 0.5]:
        want = body_fluid_forces(vx, vy, wz, c.fluid.density, bh.wetted_area,
                                 bh.drag_coefficient, bh.lift_coefficient,
                                 bh.moment_coefficient, body_drag == "printed")
        got = law.body_fluid_load(c, vx, vy, wz)
        np.testing.assert_allclose(got, want, rtol=RTOL, atol=1e-15)
    np.testing.assert_array_equal(law.body_fluid_load(c, 0.0, 0.0, 0.0), np.zeros(3))


def test_morison_strips_equal_kernel(rng):
    c = get_config("literal")
    widths, lengths, vn = rng.uniform(0.005, 0.04, 50), rng.uniform(1e-3, 0.03, 50), \
        rng.normal(size=50)
    mu = law.morison_added_mass(c, widths, lengths)
    drag = law.morison_drag(c, widths, lengths, vn)
    for i in range(50):
        m, delta = strip_coefficients(widths[i], lengths[i], c.fluid.density,
                                      c.fin_hydro.inertia_coefficient,
                                      c.fin_hydro.drag_coefficient)
        assert mu[i] == pytest.approx(m, rel=RTOL)
        assert drag[i] == pytest.approx(strip_drag(vn[i], delta), rel=RTOL)


@pytest.mark.parametrize("inertia", ["geometry", "table"])
def test_part_inertias_equal_engine_and_hand_integrals(inertia):
    """Closed-form moments (reference) = Gauss quadrature (engine) = scipy's dblquad over the
    trapezoid (adaptive, tolerance 1e-12 relative: far below the 1e-9 asked here; the closed
    form and the exact 8-point Gauss rule differ by round-off, 1e-12)."""
    c = get_config("literal").with_overrides({"options.inertia": inertia})
    ref, eng = law.part_inertias(c), part_inertias(c)
    for part in ("hinge", "panel"):
        np.testing.assert_allclose(ref[part], eng[part], rtol=1e-12)
    if inertia == "table":
        return
    p = c.panel
    area = p.area
    density = p.mass / area  # kg/m^2 of the plate
    top = p.chord

    def moment(fn):
        return density * dblquad(lambda ch, s: fn(s, ch), 0, p.span, 0, top,
                                 epsabs=0, epsrel=1e-12)[0]

    s_bar, c_bar = p.centroid_span, p.centroid_chord
    thick2 = p.thickness**2 / 12
    about_span = moment(lambda s, ch: (ch - c_bar)**2) + p.mass * thick2
    about_chord = moment(lambda s, ch: (s - s_bar)**2) + p.mass * thick2
    product = -moment(lambda s, ch: (s - s_bar) * (ch - c_bar))
    np.testing.assert_allclose(ref["panel"], [about_span, about_chord,
                                              about_span + about_chord - 2 * p.mass * thick2,
                                              product], rtol=1e-9)


@pytest.mark.parametrize("overrides", [
    {}, {"options.soft_side": "power-trailing", "joint.rest_angle": 0.2},
    {"joint.rest_angle": -0.1, "run.initial_surge": 0.05, "drive.theta_ref": 1.4,
     "drive.frequency": 1.25}])
def test_start_state_equals_the_scenario(overrides):
    """The reference writes its own start (fins at +-theta_ref, panels at their rest angles
    towards the soft side, the initial surge, the first cycle boundary at T_w): it must be the
    scenario's, exactly (the same few assignments)."""
    from foldfin.model.reference import ReferenceModel
    from foldfin.model.scenario import initial_discrete, initial_state, reference_angles

    c = get_config("literal").with_overrides(overrides)
    ref = ReferenceModel(c)
    np.testing.assert_array_equal(ref.y0, initial_state(c))
    np.testing.assert_array_equal(ref.D0, initial_discrete(c))
    assert ref.theta_ref == reference_angles(c)
