"""Test helper: the six-degree-of-freedom robot's rigid tree as a Kane multibody.

An independent check of the robot's inertia (docs/model.md, "Six degrees of freedom: the
fins"), built with :class:`sympy.physics.mechanics.KanesMethod` from frames and points only:
no code of :mod:`foldfin.model.derivation` or of the robot's 3-D derivation. Fluid, gravity,
springs and drive are off; the tree is

* the body: mass ``body.mass`` at the centre of gravity ``(cg_x, cg_y, cg_z)`` of
  ``[body3d]``, centroidal inertia ``diag(inertia_x, inertia_y, body.inertia_z)``, no added
  mass; its generalised speeds are the body-frame velocity ``(u, v, w)`` of the origin (the
  centre of buoyancy) and the body-frame angular velocity ``(p, q, r)``;
* per fin K (left, right): the tilt frame, the body turned by the prescribed directional angle
  ``beta_K(t)`` about ``y_B`` through the shaft point ``s_K = (a_1, +-b_1, 0)``; the hinge
  base, the tilt frame turned by ``theta_K`` about its ``z``; panel k (1 above, 2 below), the
  hinge turned by ``gamma_Kk`` about the span axis ``u = -(cos theta, sin theta, 0)``
  (hinge frame).

The parts' masses and centroidal inertias are those the planar numpy reference takes from the
configuration (:func:`foldfin.model.reference_forces.part_inertias`), at the centroids of A7:
the hinge base's at ``(L_0 + L)/2`` along ``u``, a panel's at ``L_0 + c_L`` along ``u``,
``+-b_H/2`` along the shaft and ``c_d`` along its chord ``+-e_k``.

Kane's generalised inertia forces are sums over the parts, and a fin's parts move with the
body's six speeds and their own fin's three rates only. So one tree is derived, the body and
a fin whose shaft sits at ``(a_1, y_s, 0)`` (symbolic in every parameter, once per process,
cached); the robot's 12 x 12 equations are that tree at the left fin (``y_s = +b_1``) plus
that tree at the right fin (``y_s = -b_1``) with the body's mass and inertia zero, each placed
on its own fin's rates.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp
from sympy.physics import mechanics as me

from foldfin.config.params import Config
from foldfin.model import reference_forces
from foldfin.model.layout import K_BETA_L, K_BETA_R, K_NU, K_Q_FIN, N_SPATIAL_NU

BODY = ("m_b", "I_x", "I_y", "I_z", "x_g", "y_g", "z_g")
"""The body's symbols, in the order :func:`body_values` gives them."""
FIN = ("a_1", "y_s", "b_H", "m_H", "r_H", "I_Hs", "I_Hz", "I_Hn", "m_F", "r_F", "c_d",
       "I_Fs", "I_Fc", "I_Fn", "I_Fsc")
"""A fin's symbols, in the order :func:`fin_values` gives them."""


def body_values(config: Config) -> list[float]:
    """The values of :data:`BODY` for a configuration (kg, kg m^2, m)."""
    b, b3 = config.body, config.body3d
    return [b.mass, b3.inertia_x, b3.inertia_y, b.inertia_z, b3.cg_x, b3.cg_y, b3.cg_z]


def fin_values(config: Config, side: int) -> list[float]:
    """The values of :data:`FIN` for the left (``side = +1``) or right (-1) fin (m, kg,
    kg m^2)."""
    b, h, p = config.body, config.hinge, config.panel
    ins = reference_forces.part_inertias(config)
    return [b.hinge_x, side * b.hinge_y, h.width, h.mass, config.hinge_length / 2,
            *ins["hinge"], p.mass, h.root_offset + p.centroid_span, p.centroid_chord,
            *ins["panel"]]


@functools.cache
def derived():
    """The lambdified ``(M, forcing)`` (9 x 9, 9) of Kane's equations ``M nu' = forcing`` of
    the body and one fin, as one function of ``(q (3), nu (9), beta, beta', beta'', body
    parameters, fin parameters)``; ``nu`` is (u, v, w, p, q, r, theta', gamma_1', gamma_2')."""
    par = {name: sp.Symbol(name) for name in BODY + FIN}
    t = me.dynamicsymbols._t
    coords = me.dynamicsymbols("theta gamma_1 gamma_2")
    speeds = me.dynamicsymbols("u v w p q r")
    rates = me.dynamicsymbols("dtheta dgamma_1 dgamma_2")
    beta = me.dynamicsymbols("beta")

    n_frame = me.ReferenceFrame("N")
    body = me.ReferenceFrame("B")
    u, v, w, p, q, r = speeds
    body.set_ang_vel(n_frame, p * body.x + q * body.y + r * body.z)
    origin = me.Point("O")
    origin.set_vel(n_frame, u * body.x + v * body.y + w * body.z)
    centre = origin.locatenew("G", par["x_g"] * body.x + par["y_g"] * body.y
                              + par["z_g"] * body.z)
    centre.v2pt_theory(origin, n_frame, body)
    parts = [me.RigidBody("body", centre, body, par["m_b"],
                          (me.inertia(body, par["I_x"], par["I_y"], par["I_z"]), centre))]

    theta, gamma1, gamma2 = coords
    shaft = origin.locatenew("S", par["a_1"] * body.x + par["y_s"] * body.y)
    shaft.v2pt_theory(origin, n_frame, body)
    tilt = me.ReferenceFrame("T")
    tilt.orient_axis(body, body.y, beta)
    hinge = me.ReferenceFrame("H")
    hinge.orient_axis(tilt, tilt.z, theta)
    span = -hinge.x          # u: shaft to tip
    normal = -hinge.y        # n_H = e_z x u
    axis = hinge.z           # the shaft's axis, R_beta e_z
    base = shaft.locatenew("C", par["r_H"] * span)
    base.v2pt_theory(shaft, n_frame, hinge)
    base_inertia = (par["I_Hs"] * (span | span) + par["I_Hz"] * (axis | axis)
                    + par["I_Hn"] * (normal | normal))
    parts.append(me.RigidBody("hinge", base, hinge, par["m_H"], (base_inertia, base)))
    for k, (gamma, up) in enumerate(((gamma1, 1), (gamma2, -1)), start=1):
        panel = me.ReferenceFrame(f"P{k}")
        panel.orient_axis(hinge, span, gamma)
        joint = shaft.locatenew(f"J{k}", par["r_F"] * span + up * par["b_H"] / 2 * axis)
        joint.v2pt_theory(shaft, n_frame, hinge)
        # the panel's axes in its own frame: u = -x (the turning axis), the chord
        # e_1 = -sin(g) n_H + cos(g) e_z above, e_2 = -e_1 below, its normal u x e_k
        along, chord = -panel.x, up * panel.z
        plate_normal = along.cross(chord)
        centroid = joint.locatenew(f"F{k}", par["c_d"] * chord)
        centroid.v2pt_theory(joint, n_frame, panel)
        plate = (par["I_Fs"] * (along | along) + par["I_Fc"] * (chord | chord)
                 + par["I_Fn"] * (plate_normal | plate_normal)
                 + par["I_Fsc"] * ((along | chord) + (chord | along)))
        parts.append(me.RigidBody(f"panel{k}", centroid, panel, par["m_F"],
                                  (plate, centroid)))

    kane = me.KanesMethod(n_frame, q_ind=coords, u_ind=[*speeds, *rates],
                          kd_eqs=[c.diff(t) - d for c, d in zip(coords, rates)])
    kane.kanes_equations(parts, [])
    # the prescribed angle, its derivatives and the dynamic symbols as plain symbols
    b, bd, bdd = sp.symbols("b bd bdd")
    qs, us = sp.symbols("q0:3"), sp.symbols("nu0:9")
    plain = {beta.diff(t, 2): bdd, beta.diff(t): bd, beta: b}
    plain |= dict(zip(coords, qs)) | dict(zip([*speeds, *rates], us))
    args = (qs, us, b, bd, bdd, [par[name] for name in BODY], [par[name] for name in FIN])
    return sp.lambdify(args, [kane.mass_matrix.xreplace(plain), kane.forcing.xreplace(plain)],
                       modules="numpy", cse=True)


def kane_terms(config: Config, y, beta_rate=(0.0, 0.0), beta_accel=(0.0, 0.0)):
    """``(M, c)`` of the free tree, ``M nu' + c = 0``, at the robot's 30-slot state ``y``
    (``layout.SPATIAL_STATE_TABLE``: q_f in rad, nu in m/s and rad/s, beta_L, beta_R in rad;
    the pose does not enter), with the directional angles' rates (rad/s) and accelerations
    (rad/s^2) ``(left, right)``. ``M`` is 12 x 12 (kg, kg m, kg m^2), ``c`` (12) the
    velocity-product and prescribed-motion terms (N, N m)."""
    y = np.asarray(y, dtype=float)
    tree = derived()
    q_f, nu = y[K_Q_FIN:K_Q_FIN + 6], y[K_NU:K_NU + N_SPATIAL_NU]
    beta = (y[K_BETA_L], y[K_BETA_R])
    body = body_values(config)
    mass, forcing = np.zeros((N_SPATIAL_NU, N_SPATIAL_NU)), np.zeros(N_SPATIAL_NU)
    for fin, side in enumerate((1, -1)):
        # the body's six speeds, then this fin's three rates
        rows = [*range(6), *range(6 + 3 * fin, 9 + 3 * fin)]
        m, f = tree(q_f[3 * fin:3 * fin + 3], nu[rows], beta[fin], beta_rate[fin],
                    beta_accel[fin], body if fin == 0 else [0.0] * len(BODY),
                    fin_values(config, side))
        mass[np.ix_(rows, rows)] += np.array(m, dtype=float)
        forcing[rows] += np.array(f, dtype=float).reshape(len(rows))
    return mass, -forcing
