"""Symbolic derivation of the fins in six degrees of freedom (docs/model.md, "Six degrees of
freedom: the fins").

Run ``python scripts/derive_eom.py`` to regenerate ``foldfin/model/spatial/generated_fins.py``;
the tests compare the generated functions with the expressions built here at random states.
Needs sympy (the ``derive`` or ``test`` extra); the simulator does not import this module.

Derivation
----------
The planar derivation's parts (:mod:`foldfin.model.derivation`: A4-A7, the points, rotations and
normals of the hinge bases and panels) turned by the directional angle ``beta_K`` about the
axis through the shaft ``s_K = (a_1, +-b_1, 0)`` parallel to ``y_B``:

    r = s_K + R_beta (r_planar - s_K),   R_part = R_beta R_planar,   n = R_beta n_planar.

Every vector is in the body frame; with the body's velocity ``(u, v, w)`` and angular velocity
``omega = (p, q, r)`` the kinetic energy of the six parts is

    T = sum 1/2 m_i |v_b + omega x r_i + dr_i/dt|^2 + 1/2 W_i^T I_i W_i,
    W_i = R_i^T (omega + beta' e_y + R_beta (theta' e_z + gamma' u_K)),

``u_K`` the hinge's span axis in the hinge frame turned by A4. ``beta`` is prescribed (its
servo), so its rate ``beta'`` is a known velocity: ``nu = (u, v, w, p, q, r, q_f')`` (12)
are the generalised velocities, ``beta'`` enters ``T`` beside them. Then, with the momenta
``pi = dT/dnu`` and their time derivative at ``nu' = 0``, ``beta'' = 0``,

* body rows, Kirchhoff's equations: ``P' + omega x P``, ``H' + omega x H + v x P``
  (``P``, ``H`` the momenta of ``(u, v, w)`` and ``omega``);
* fin rows, Lagrange: ``pi_f' - dT/dq_f``;

written ``M nu' + M_beta beta'' + c = Q``: ``M = d^2T/dnu^2`` (12 x 12), ``M_beta =
d^2T/dnu dbeta'`` (12 x 2), ``c`` the velocity products (:func:`equations_of_motion`).

What is generated is the same inertia in Newton-Euler form, part by part
(:func:`part_kinematics`): each part's mass point, its partial velocities in theta, gamma and
beta, its hinge axis, its body-frame inertia tensor and the velocity-product accelerations of
its motion relative to the body; :func:`foldfin.model.spatial.robot.fin_inertia` assembles
Kane's equations from them numerically, which equal the Lagrangian above at round-off
(``tests/model/test_spatial_generated.py``), from a sixth of its generated code.

Strips (Eqs. 1-2): the segment-centre point of each strip and its normal as the planar
derivation's, turned; the normal velocity ``v_n = g . nu + g_beta beta'`` and the
velocity-product part ``h`` of the normal acceleration ``a_n = g . nu' + g_beta beta'' + h``
(the point's inertial acceleration resolved in the body frame, ``dV/dt + omega x V``).
"""

from __future__ import annotations

import sympy as sp

from foldfin.model.derivation import (
    SIDES,
    angles_only_through_trig,
    emit,
    inertia_matrix,
    normal,
    part_position,
    part_rotation,
    span_axis,
)
from foldfin.model.layout import GEN_PARAM_NAMES, PART_NAMES

BODY = ("u", "v", "w", "p", "q", "r")
"""The body's generalised velocities, in the layout's order (v_x ... omega_z)."""


def symbols():
    """The sympy symbols: the planar derivation's fin coordinates and parameters, the body's
    six velocities, the directional angles and their rates."""
    th = {k: sp.Symbol(f"theta_{k}") for k in SIDES}
    ga = {(k, i): sp.Symbol(f"gamma_{k}{i}") for k in SIDES for i in (1, 2)}
    thd = {k: sp.Symbol(f"thetad_{k}") for k in SIDES}
    gad = {(k, i): sp.Symbol(f"gammad_{k}{i}") for k in SIDES for i in (1, 2)}
    be = {k: sp.Symbol(f"beta_{k}") for k in SIDES}
    bed = {k: sp.Symbol(f"betad_{k}") for k in SIDES}
    body = {name: sp.Symbol(name) for name in BODY}
    par = {name: sp.Symbol(name) for name in GEN_PARAM_NAMES}
    ell = sp.Symbol("ell")
    return dict(th=th, ga=ga, thd=thd, gad=gad, be=be, bed=bed, body=body, par=par, ell=ell)


def tilt(beta):
    """R_beta: rotation by ``beta`` about y_B."""
    c, s = sp.cos(beta), sp.sin(beta)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def shaft(side, par):
    """s_K: the shaft's point in the body frame."""
    return sp.Matrix([par["a1"], par["b1"] if side == "L" else -par["b1"], 0])


def body_velocity(sym):
    """(v_b, omega) as sympy column vectors."""
    b = sym["body"]
    return sp.Matrix([b["u"], b["v"], b["w"]]), sp.Matrix([b["p"], b["q"], b["r"]])


def coordinates(sym):
    """(q_f, q_f', nu) as sympy lists in the layout's order."""
    qf = [sym["th"]["L"], sym["ga"][("L", 1)], sym["ga"][("L", 2)],
          sym["th"]["R"], sym["ga"][("R", 1)], sym["ga"][("R", 2)]]
    qfd = [sym["thd"]["L"], sym["gad"][("L", 1)], sym["gad"][("L", 2)],
           sym["thd"]["R"], sym["gad"][("R", 1)], sym["gad"][("R", 2)]]
    nu = [sym["body"][name] for name in BODY] + qfd
    return qf, qfd, nu


def _fin_coordinates(sym, side, part):
    """(theta, gamma, beta) of a part with their rates; the hinge base's gamma is 0."""
    gamma = sym["ga"][(side, part)] if part else sp.Integer(0)
    gad = sym["gad"][(side, part)] if part else sp.Integer(0)
    return (sym["th"][side], gamma, sym["be"][side]), (sym["thd"][side], gad, sym["bed"][side])


def point(sym, side, part, radius, chord):
    """Body-frame point of a part at ``radius`` from the shaft and ``chord`` from the joint,
    turned by the directional angle."""
    (theta, gamma, beta), _ = _fin_coordinates(sym, side, part)
    s = shaft(side, sym["par"])
    planar = part_position(side, part, theta, gamma, radius, chord, sym["par"])
    return s + tilt(beta) * (planar - s)


def point_rate(sym, side, part, r):
    """dr/dt of a point ``r`` fixed in a part, relative to the body."""
    coords, rates = _fin_coordinates(sym, side, part)
    return sum((r.diff(q) * qd for q, qd in zip(coords, rates) if q != 0), sp.zeros(3, 1))


def part_omega(sym, side, part):
    """Angular velocity of a part relative to the body, body frame."""
    (theta, _, beta), (thd, gad, bed) = _fin_coordinates(sym, side, part)
    relative = sp.Matrix([0, 0, thd])
    if part:
        relative = relative + gad * (part_rotation(side, 0, theta, 0) * span_axis(side))
    return tilt(beta) * relative + sp.Matrix([0, bed, 0])


def kinetic_energy(sym):
    """Kinetic energy of the four panels and two hinge bases (Eqs. 5-6 in 3-D), J."""
    par = sym["par"]
    vb, omega = body_velocity(sym)
    total = 0
    for side in SIDES:
        for part in (0, 1, 2):
            name = PART_NAMES[(0 if side == "L" else 3) + part]
            (theta, gamma, beta), _ = _fin_coordinates(sym, side, part)
            if part == 0:
                r = point(sym, side, 0, par["cH"], 0)
                mass = par["mH"]
            else:
                r = point(sym, side, part, par["L0"] + par["cL"], par["cd"])
                mass = par["mF"]
            v = vb + omega.cross(r) + point_rate(sym, side, part, r)
            rot = tilt(beta) * part_rotation(side, part, theta, gamma)
            w_local = rot.T * (omega + part_omega(sym, side, part))
            total += sp.Rational(1, 2) * mass * (v.T * v)[0] \
                + sp.Rational(1, 2) * (w_local.T * inertia_matrix(par, name) * w_local)[0]
    return total


def equations_of_motion(sym):
    """(M (12 x 12), M_beta (12 x 2), c (12)) of the fins' rigid-body inertia:
    ``M nu' + M_beta beta'' + c`` is the fins' share of the body rows (Kirchhoff) and the
    left-hand side of the fin rows (Lagrange)."""
    qf, qfd, nu = coordinates(sym)
    betas = [sym["be"][k] for k in SIDES]
    beta_rates = [sym["bed"][k] for k in SIDES]
    energy = kinetic_energy(sym)
    momenta = [sp.diff(energy, x) for x in nu]
    mass = sp.Matrix(12, 12, lambda i, j: sp.diff(momenta[i], nu[j]))
    mass_beta = sp.Matrix(12, 2, lambda i, j: sp.diff(momenta[i], beta_rates[j]))
    coords = qf + betas
    rates = qfd + beta_rates
    pdot = [sum(sp.diff(m, q) * qd for q, qd in zip(coords, rates)) for m in momenta]
    vb, omega = body_velocity(sym)
    lin = sp.Matrix(momenta[0:3])
    ang = sp.Matrix(momenta[3:6])
    lin_rows = sp.Matrix(pdot[0:3]) + omega.cross(lin)
    ang_rows = sp.Matrix(pdot[3:6]) + omega.cross(ang) + vb.cross(lin)
    bias = list(lin_rows) + list(ang_rows)
    bias += [pdot[6 + i] - sp.diff(energy, qf[i]) for i in range(6)]
    return mass, mass_beta, sp.Matrix(bias)


def strip_kinematics(sym, side, part):
    """Strip kinematics of Eqs. 1-2 in 3-D for fin ``side``: ``(v_n, g, g_beta, h, n)``.

    ``g`` (8 entries) are the coefficients of ``(u, v, w, p, q, r, theta', gamma')`` in
    ``v_n``, ``g_beta`` that of the fin's ``beta'``; ``h`` the velocity-product part of the
    normal acceleration; ``n`` the unit normal and ``r`` the strip's centre (body frame)."""
    par, ell = sym["par"], sym["ell"]
    (theta, gamma, beta), (thd, gad, bed) = _fin_coordinates(sym, side, part)
    if part == 0:
        r = point(sym, side, 0, ell, 0)
    else:
        chord = par["ds"] + ell * (par["dp"] - par["ds"]) / par["L"]
        r = point(sym, side, part, par["L0"] + ell, chord / 2)
    vb, omega = body_velocity(sym)
    velocity = vb + omega.cross(r) + point_rate(sym, side, part, r)
    n = tilt(beta) * normal(side, part, theta, gamma)
    vn = (n.T * velocity)[0]
    speeds = [sym["body"][name] for name in BODY] + [thd, gad]
    g = [sp.diff(vn, s) if s != 0 else sp.Integer(0) for s in speeds]
    g_beta = sp.diff(vn, bed)
    coords = [(theta, thd), (beta, bed)] + ([(gamma, gad)] if part else [])
    accel = sum((velocity.diff(q) * qd for q, qd in coords), sp.zeros(3, 1)) \
        + omega.cross(velocity)
    h = (n.T * accel)[0]
    return vn, g, g_beta, h, n, r


def part_kinematics(sym, side, part):
    """Newton-Euler kinematics of one part (``part`` 0 hinge base, 1, 2 panels of fin
    ``side``), body frame: its mass point ``r`` (the hinge base's at radius ``c_H``, a panel's
    centroid A7), the partial velocities ``dr/dtheta``, ``dr/dgamma`` (0 for the hinge base),
    ``dr/dbeta``, the panel's hinge axis ``a_gamma = R_beta R_H u_K`` (0 for the hinge base),
    the centroidal inertia tensor ``R I R^T`` (xx, yy, zz, xy, xz, yz), and the
    velocity-product parts of the relative motion's accelerations,
    ``sum_jk d^2 r/dq_j dq_k q_j' q_k'`` and ``d/dt (omega_rel)`` at zero coordinate
    accelerations (``q`` over theta, gamma, beta)."""
    par = sym["par"]
    (theta, gamma, beta), (thd, gad, bed) = _fin_coordinates(sym, side, part)
    name = PART_NAMES[(0 if side == "L" else 3) + part]
    if part == 0:
        r = point(sym, side, 0, par["cH"], 0)
    else:
        r = point(sym, side, part, par["L0"] + par["cL"], par["cd"])
    rot = tilt(beta) * part_rotation(side, part, theta, gamma)
    inertia = rot * inertia_matrix(par, name) * rot.T
    coords = [(theta, thd), (beta, bed)] + ([(gamma, gad)] if part else [])
    rate = point_rate(sym, side, part, r)
    r_ga = r.diff(gamma) if part else sp.zeros(3, 1)
    axis_ga = tilt(beta) * part_rotation(side, 0, theta, 0) * span_axis(side) if part \
        else sp.zeros(3, 1)
    omega_rel = part_omega(sym, side, part)
    accel = sum((rate.diff(q) * qd for q, qd in coords), sp.zeros(3, 1))
    spin = sum((omega_rel.diff(q) * qd for q, qd in coords), sp.zeros(3, 1))
    tensor = [inertia[i, j] for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))]
    return [*r, *r.diff(theta), *r_ga, *r.diff(beta), *axis_ga, *tensor, *accel, *spin]


# ---------------------------------------------------------------------------------------------
# Code generation

_HEADER = '''"""Generated by scripts/derive_eom.py (model.spatial.derivation); do not edit.

Numba-compiled kinematics of the six fin parts in six degrees of freedom: the Newton-Euler
quantities of each part's rigid-body inertia and the strip kinematics (docs/model.md, "Six
degrees of freedom: the fins"). ``P`` is the geometry and inertia vector in the order of
``foldfin.model.layout.GEN_PARAM_NAMES`` (the planar model's).

Functions
---------
part_<K><part>(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)
    Fin K = L or R, part 0 (hinge base), 1 (upper panel), 2 (lower panel): the part's
    ``PART_OUTPUTS`` (27 values, body frame): its mass point (m; a panel's centroid, the
    lever of its net weight), the partial velocities of that point in theta, gamma and beta
    (m/rad; gamma's 0 for the hinge base), the panel's hinge axis (gamma's angular partial;
    0 for the hinge base), the centroidal inertia tensor (kg m^2: xx, yy, zz, xy, xz, yz),
    and the velocity-product parts of the point's acceleration relative to the body (m/s^2)
    and of the part's angular acceleration relative to the body (rad/s^2).
strip_<K><part>(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed,
                u, v, w, p, q, r, P)
    The strips along the span of part ``part`` of fin K. Every strip quantity but the normal
    is affine in the span coordinate ell (m), so the function returns each at ell = 0 and
    its slope, ``(vn_0, g0_0, ..., g7_0, gb_0, h_0, rx_0, ry_0, rz_0, vn_1, ..., rz_1, nx,
    ny, nz)``: the normal velocity (m/s) ``vn = g . (u, v, w, p, q, r, thd, gad) + gb bed``,
    the velocity-product part ``h`` of the normal acceleration (m/s^2), the strip's centre
    (m) and the unit normal, body frame.

sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be: sines and cosines of the fin's theta_K, the
part's gamma_Kpart (0 for the hinge base) and the fin's beta_K; thd, gad, bed their rates
(rad/s).
"""
# ruff: noqa
import math

from numba import njit

'''

PART_OUTPUTS = ("rx", "ry", "rz", "r_th_x", "r_th_y", "r_th_z", "r_ga_x", "r_ga_y", "r_ga_z",
                "r_be_x", "r_be_y", "r_be_z", "a_ga_x", "a_ga_y", "a_ga_z", "Ixx", "Iyy",
                "Izz", "Ixy", "Ixz", "Iyz", "acc_x", "acc_y", "acc_z", "spin_x", "spin_y",
                "spin_z")
"""What each generated part function returns, in order (:func:`part_kinematics`)."""

STRIP_AFFINE = ("vn", "g0", "g1", "g2", "g3", "g4", "g5", "g6", "g7", "gb", "h", "rx", "ry",
                "rz")
"""The strip quantities that are affine in the span coordinate ell (the strip's centre is,
since the chord is linear in ell, and so is everything linear in it)."""
STRIP_OUTPUTS = tuple(f"{name}_0" for name in STRIP_AFFINE) \
    + tuple(f"{name}_1" for name in STRIP_AFFINE) + ("nx", "ny", "nz")
"""What each generated strip function returns, in order: the affine quantities at ell = 0,
their slopes d/d(ell), and the unit normal (which does not depend on ell)."""

_PART_ARGS = "sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be"
_PART_TRIG = {"math.sin(th)": "sin_th", "math.cos(th)": "cos_th", "math.sin(ga)": "sin_ga",
              "math.cos(ga)": "cos_ga", "math.sin(be)": "sin_be", "math.cos(be)": "cos_be"}


def _part_renaming(sym, side, part):
    """The part's own symbols renamed to the generated functions' argument names."""
    gamma = sym["ga"][(side, part)] if part else sp.Symbol("gamma_unused")
    gad = sym["gad"][(side, part)] if part else sp.Symbol("gammad_unused")
    ren = {sym["th"][side]: sp.Symbol("th"), sym["thd"][side]: sp.Symbol("thd"),
           gamma: sp.Symbol("ga"), gad: sp.Symbol("gad"), sym["be"][side]: sp.Symbol("be"),
           sym["bed"][side]: sp.Symbol("bed")}
    return ren


def generate_module() -> str:
    """Python source of ``foldfin/model/spatial/generated_fins.py``."""
    sym = symbols()
    blocks = [_HEADER]
    body_args = ", ".join(BODY)
    for side in SIDES:
        for part in (0, 1, 2):
            ren = _part_renaming(sym, side, part)
            # numbers as floats: the engine indexes the returned tuple, which must be uniform
            exprs = [sp.Float(e) if e.is_number else e.xreplace(ren)
                     for e in map(sp.sympify, part_kinematics(sym, side, part))]
            name = f"part_{side}{part}"
            body = emit(name, f"{_PART_ARGS}, thd, gad, bed, P", exprs, sym,
                        lambda k, code: f"{PART_OUTPUTS[k]} = {code}", _PART_TRIG)
            angles_only_through_trig(name, body, ["th", "ga", "be"])
            blocks.append(body + "\n    return " + ", ".join(PART_OUTPUTS) + "\n")
    for side in SIDES:
        for part in (0, 1, 2):
            vn, g, g_beta, h, n, r = strip_kinematics(sym, side, part)
            ren = _part_renaming(sym, side, part)
            ell = sym["ell"]
            affine = [sp.sympify(e) for e in [vn, *g, g_beta, h, *r]]
            exprs = [e.subs(ell, 0) for e in affine] + [sp.diff(e, ell) for e in affine] \
                + [sp.sympify(e) for e in n]
            exprs = [sp.Float(e) if e.is_number else e.xreplace(ren) for e in exprs]
            name = f"strip_{side}{part}"
            body = emit(name, f"{_PART_ARGS}, thd, gad, bed, {body_args}, P", exprs, sym,
                        lambda k, code: f"{STRIP_OUTPUTS[k]} = {code}", _PART_TRIG)
            angles_only_through_trig(name, body, ["th", "ga", "be"])
            blocks.append(body + "\n    return " + ", ".join(STRIP_OUTPUTS) + "\n")
    return "\n\n".join(blocks)
