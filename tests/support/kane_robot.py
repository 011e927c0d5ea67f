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

The derivation runs once per process (symbolic in every parameter) and is cached.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp
from sympy.physics import mechanics as me

from foldfin.config.params import Config
from foldfin.model import reference_forces
from foldfin.model.layout import K_BETA_L, K_BETA_R, K_NU, K_Q_FIN, N_SPATIAL_NU

PARAMETERS = ("m_b", "I_x", "I_y", "I_z", "x_g", "y_g", "z_g", "a_1", "b_1", "b_H",
              "m_H", "r_H", "I_Hs", "I_Hz", "I_Hn", "m_F", "r_F", "c_d",
              "I_Fs", "I_Fc", "I_Fn", "I_Fsc")
"""The symbols of the derivation, in the order :func:`parameter_values` gives them."""


def parameter_values(config: Config) -> list[float]:
    """The values of :data:`PARAMETERS` for a configuration (SI units)."""
    b, b3, h, p = config.body, config.body3d, config.hinge, config.panel
    ins = reference_forces.part_inertias(config)
    return [b.mass, b3.inertia_x, b3.inertia_y, b.inertia_z, b3.cg_x, b3.cg_y, b3.cg_z,
            b.hinge_x, b.hinge_y, h.width,
            h.mass, config.hinge_length / 2, *ins["hinge"],
            p.mass, h.root_offset + p.centroid_span, p.centroid_chord, *ins["panel"]]


@functools.cache
def derived():
    """The lambdified ``(M, forcing)`` of Kane's equations ``M nu' = forcing``, as functions
    of ``(q_f (6), nu (12), beta (2), beta' (2), beta'' (2), parameters)``."""
    par = dict(zip(PARAMETERS, sp.symbols(PARAMETERS)))
    t = me.dynamicsymbols._t
    q_f = me.dynamicsymbols("theta_L gamma_L1 gamma_L2 theta_R gamma_R1 gamma_R2")
    speeds = me.dynamicsymbols("u v w p q r")
    rates = me.dynamicsymbols("dtheta_L dgamma_L1 dgamma_L2 dtheta_R dgamma_R1 dgamma_R2")
    beta = me.dynamicsymbols("beta_L beta_R")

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

    for fin, side in enumerate((1, -1)):  # left fin at +b_1, right at -b_1
        theta, gamma1, gamma2 = q_f[3 * fin:3 * fin + 3]
        shaft = origin.locatenew(f"S{fin}", par["a_1"] * body.x + side * par["b_1"] * body.y)
        shaft.v2pt_theory(origin, n_frame, body)
        tilt = me.ReferenceFrame(f"T{fin}")
        tilt.orient_axis(body, body.y, beta[fin])
        hinge = me.ReferenceFrame(f"H{fin}")
        hinge.orient_axis(tilt, tilt.z, theta)
        span = -hinge.x          # u: shaft to tip
        normal = -hinge.y        # n_H = e_z x u
        axis = hinge.z           # the shaft's axis, R_beta e_z
        base = shaft.locatenew(f"C{fin}", par["r_H"] * span)
        base.v2pt_theory(shaft, n_frame, hinge)
        base_inertia = (par["I_Hs"] * (span | span) + par["I_Hz"] * (axis | axis)
                        + par["I_Hn"] * (normal | normal))
        parts.append(me.RigidBody(f"hinge{fin}", base, hinge, par["m_H"],
                                  (base_inertia, base)))
        for k, (gamma, up) in enumerate(((gamma1, 1), (gamma2, -1)), start=1):
            panel = me.ReferenceFrame(f"P{fin}{k}")
            panel.orient_axis(hinge, span, gamma)
            joint = shaft.locatenew(f"J{fin}{k}", par["r_F"] * span
                                    + up * par["b_H"] / 2 * axis)
            joint.v2pt_theory(shaft, n_frame, hinge)
            # the panel's axes in its own frame: u = -x (the turning axis), the chord
            # e_1 = -sin(g) n_H + cos(g) e_z above, e_2 = -e_1 below, its normal u x e_k
            along, chord = -panel.x, up * panel.z
            plate_normal = along.cross(chord)
            centroid = joint.locatenew(f"F{fin}{k}", par["c_d"] * chord)
            centroid.v2pt_theory(joint, n_frame, panel)
            plate = (par["I_Fs"] * (along | along) + par["I_Fc"] * (chord | chord)
                     + par["I_Fn"] * (plate_normal | plate_normal)
                     + par["I_Fsc"] * ((along | chord) + (chord | along)))
            parts.append(me.RigidBody(f"panel{fin}{k}", centroid, panel, par["m_F"],
                                      (plate, centroid)))

    kane = me.KanesMethod(n_frame, q_ind=q_f, u_ind=[*speeds, *rates],
                          kd_eqs=[c.diff(t) - d for c, d in zip(q_f, rates)])
    kane.kanes_equations(parts, [])
    # the prescribed angles and their derivatives as plain symbols
    b, bd, bdd = sp.symbols("b0:2"), sp.symbols("bd0:2"), sp.symbols("bdd0:2")
    plain = {x.diff(t, 2): y for x, y in zip(beta, bdd)}
    plain |= {x.diff(t): y for x, y in zip(beta, bd)}
    plain |= {x: y for x, y in zip(beta, b)}
    qs, us = sp.symbols("q0:6"), sp.symbols("nu0:12")
    plain |= dict(zip(q_f, qs)) | dict(zip([*speeds, *rates], us))
    mass = me.msubs(kane.mass_matrix, plain)
    forcing = me.msubs(kane.forcing, plain)
    args = (qs, us, b, bd, bdd, [par[name] for name in PARAMETERS])
    return (sp.lambdify(args, mass, modules="numpy", cse=True),
            sp.lambdify(args, forcing, modules="numpy", cse=True))


def kane_terms(config: Config, y, beta_rate=(0.0, 0.0), beta_accel=(0.0, 0.0)):
    """``(M, c)`` of the free tree, ``M nu' + c = 0``, at the robot's 30-slot state ``y``
    (``layout.SPATIAL_STATE_TABLE``: q_f in rad, nu in m/s and rad/s, beta_L, beta_R in rad;
    the pose does not enter), with the directional angles' rates (rad/s) and accelerations
    (rad/s^2) ``(left, right)``. ``M`` is 12 x 12 (kg, kg m, kg m^2), ``c`` (12) the
    velocity-product and prescribed-motion terms (N, N m)."""
    y = np.asarray(y, dtype=float)
    mass, forcing = derived()
    args = (y[K_Q_FIN:K_Q_FIN + 6], y[K_NU:K_NU + N_SPATIAL_NU], (y[K_BETA_L], y[K_BETA_R]),
            tuple(beta_rate), tuple(beta_accel), parameter_values(config))
    return (np.array(mass(*args), dtype=float),
            -np.array(forcing(*args), dtype=float).reshape(N_SPATIAL_NU))
