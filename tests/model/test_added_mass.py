"""The fins' strip added mass in the mass matrix and the panels' weight-buoyancy, by hand.

Added mass (Eqs. 1-2): each strip of width d and length dl adds mu = C_a (pi/4) rho d^2 dl
times g g^T to M, where g = d v_n / d nu is the strip centre's normal velocity per unit of
each generalised velocity. With the fins at their reference angles and the panels flat
(gamma = 0), g is known by hand for the right fin (n_H = +x): along the hinge base
(n = n_H) g_theta = r, the radius; on the upper panel (n = -n_H) g_theta = -(L_0 + l) and
g_gamma1 = d(l)/2 (the chord centre, A6); on the lower panel (n = +n_H) g_theta = L_0 + l
and g_gamma2 = d(l)/2; for surge g_vx = n_x. The integrals over the trapezoid chord
d(l) = d_s + l (d_p - d_s)/L are taken with scipy's adaptive quad (independent of the
engine's Gauss-Legendre rule, which is exact for these polynomials of degree <= 4).
The engine's added mass is M(C_a) - M(C_a = 0) at the same state.

Weight-buoyancy (Eq. 7): a panel denser than water (PLA, 1209 kg/m^3) is pulled down: the
joint torque from gravity does positive work when the panel's centroid goes down; a panel
lighter than water (here 900 kg/m^3) floats up. The upper panel's centroid is at height
b_H/2 + c_d cos(gamma_1), the lower's at -b_H/2 - c_d cos(gamma_2).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from foldfin.config.presets import get_config
from foldfin.model import engine, packing
from foldfin.model.layout import (
    I_GAMMA_L1,
    I_GAMMA_L2,
    I_GAMMA_R1,
    I_GAMMA_R2,
    J_GAMMA_L1_DOT,
    J_GAMMA_L2_DOT,
    J_GAMMA_R1_DOT,
    J_GAMMA_R2_DOT,
    J_OMEGA_Z,
    J_THETA_L_DOT,
    J_THETA_R_DOT,
    J_V_X,
    J_V_Y,
)
from foldfin.model.reference import ReferenceModel

# same integrals, exact Gauss rule vs adaptive quad (1e-13): round-off of the sums only
RTOL = 1e-10


def assembled(config, y, t=0.0):
    ref = ReferenceModel(config)
    M, f = np.zeros((9, 9)), np.zeros(9)
    engine.assemble(t, y, packing.pack(config), ref.D0.copy(), M, f, engine.new_work(), False)
    return M, f


def rest(config):
    return ReferenceModel(config).y0.copy()


@pytest.mark.parametrize("coupling", ["full", "paper"])
@pytest.mark.parametrize("c_a", [0.15, 1.0])
def test_fin_added_mass_equals_hand_integrals(coupling, c_a):
    base = get_config("literal").with_overrides({"options.coupling": coupling,
                                                "fin_hydro.inertia_coefficient": 0.0})
    with_am = base.with_overrides({"fin_hydro.inertia_coefficient": c_a})
    y = rest(base)
    added = assembled(with_am, y)[0] - assembled(base, y)[0]
    p, h = base.panel, base.hinge
    l0, span, bh = h.root_offset, p.span, h.width
    k = c_a * math.pi / 4 * base.fluid.density
    d = p.chord  # d(l) of the trapezoid
    theta_theta = k * (bh**2 * quad(lambda r: r**2, 0, l0 + span)[0]
                       + 2 * quad(lambda s: d(s)**2 * (l0 + s)**2, 0, span)[0])
    gamma_gamma = k * quad(lambda s: d(s)**2 * (d(s) / 2)**2, 0, span)[0]
    theta_gamma = k * quad(lambda s: d(s)**2 * (l0 + s) * d(s) / 2, 0, span)[0]
    surge = k * (bh**2 * (l0 + span) + 2 * quad(lambda s: d(s)**2, 0, span)[0])
    for j_th, j_1, j_2 in ((J_THETA_R_DOT, J_GAMMA_R1_DOT, J_GAMMA_R2_DOT),
                           (J_THETA_L_DOT, J_GAMMA_L1_DOT, J_GAMMA_L2_DOT)):
        assert added[j_th, j_th] == pytest.approx(theta_theta, rel=RTOL)
        assert added[j_1, j_1] == pytest.approx(gamma_gamma, rel=RTOL)
        assert added[j_2, j_2] == pytest.approx(gamma_gamma, rel=RTOL)
        # the upper panel's normal is -n_H, the lower's +n_H: opposite couplings, which
        # cancel in a rigid feathering (gamma_1 = gamma_2 turns the flat fin as one plate)
        assert abs(added[j_th, j_1]) == pytest.approx(theta_gamma, rel=RTOL)
        assert added[j_th, j_2] == pytest.approx(-added[j_th, j_1], rel=RTOL)
        assert added[j_1, j_2] == 0.0  # no strip moves with both panels
    assert added[J_THETA_R_DOT, J_GAMMA_R1_DOT] == pytest.approx(-theta_gamma, rel=RTOL)
    # both fins' strips move with surge: the body row feels them with either coupling
    assert added[J_V_X, J_V_X] == pytest.approx(2 * surge, rel=RTOL)
    if coupling == "full":  # the multibody's added mass is symmetric
        np.testing.assert_allclose(added, added.T, rtol=0, atol=1e-14 * np.abs(added).max())
    # C_a enters linearly: nothing else of M depends on it
    doubled = base.with_overrides({"fin_hydro.inertia_coefficient": 2 * c_a})
    np.testing.assert_allclose(assembled(doubled, y)[0] - assembled(base, y)[0], 2 * added,
                               rtol=1e-12, atol=1e-15)


def test_added_mass_of_a_turning_panel_matches_the_reference():
    """Away from the flat state too (gamma, theta arbitrary): the engine's added mass block
    equals the reference's (the same integrals from vectors)."""
    c0 = get_config("literal").with_overrides({"fin_hydro.inertia_coefficient": 0.0,
                                              "options.coupling": "full"})
    c1 = c0.with_overrides({"fin_hydro.inertia_coefficient": 0.4})
    y = rest(c0)
    y[[I_GAMMA_L1, I_GAMMA_L2, I_GAMMA_R1, I_GAMMA_R2]] = [-0.6, 0.3, 0.9, -0.2]
    y[3] += 0.4
    y[6] -= 0.7
    added = assembled(c1, y)[0] - assembled(c0, y)[0]
    want = ReferenceModel(c1).terms(0.0, y)[0] - ReferenceModel(c0).terms(0.0, y)[0]
    np.testing.assert_allclose(added, want, rtol=0, atol=1e-12 * np.abs(want).max())
    assert np.abs(added[J_V_Y, J_V_Y]) > 0 and np.abs(added[J_OMEGA_Z, J_OMEGA_Z]) > 0


def gravity_torques(density, gammas):
    """The gamma rows' generalised force of the weight-buoyancy alone (f with gravity minus f
    without), the fins at their reference angles, at rest."""
    over = {"panel.density": density, "fin_hydro.inertia_coefficient": 0.0}
    on = get_config("literal").with_overrides(over)
    off = on.with_overrides({"fluid.gravity": 0.0})
    y = rest(on)
    y[[I_GAMMA_L1, I_GAMMA_L2, I_GAMMA_R1, I_GAMMA_R2]] = gammas
    rows = [J_GAMMA_L1_DOT, J_GAMMA_L2_DOT, J_GAMMA_R1_DOT, J_GAMMA_R2_DOT]
    return on, assembled(on, y)[1][rows] - assembled(off, y)[1][rows]


@pytest.mark.parametrize("density,sinks", [(1209.0, True), (900.0, False)])
def test_denser_panels_sink_lighter_panels_float(density, sinks):
    gammas = np.array([-0.5, 0.4, 0.7, -0.3])  # L1, L2, R1, R2 (rad)
    config, q = gravity_torques(density, gammas)
    p = config.panel
    c_d = p.centroid_chord
    # d(height of the centroid)/d(gamma): upper panels -c_d sin(g), lower +c_d sin(g)
    dz = np.array([-c_d * math.sin(gammas[0]), c_d * math.sin(gammas[1]),
                   -c_d * math.sin(gammas[2]), c_d * math.sin(gammas[3])])
    net_weight = (density - config.fluid.density) * p.mass / density * config.fluid.gravity
    # virtual work of the net weight -m_BG g e_z: Q = -m_BG g dz/dgamma
    np.testing.assert_allclose(q, -net_weight * dz, rtol=1e-12)
    power = q * np.sign(gammas) * 1.0  # the torque's power for a panel folding further
    lowering = -dz * np.sign(gammas)    # > 0 when folding further lowers the centroid
    if sinks:  # the torque drives each panel where its centroid goes down
        assert np.all(power * lowering > 0)
    else:
        assert np.all(power * lowering < 0)
    # the upper panel stands above its joint, the lower hangs below it: a dense upper panel
    # falls over (the torque folds it further), a dense lower one is pulled back to hang
    assert (q[2] * gammas[2] > 0) == sinks and (q[3] * gammas[3] < 0) == sinks
