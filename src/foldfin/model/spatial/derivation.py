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
d^2T/dnu dbeta'`` (12 x 2), ``c`` the velocity products.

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


def centroid_kinematics(sym, side, part):
    """A panel's centroid (A7) and its derivatives in theta and gamma (3 each), body frame:
    the lever of its net weight (Eq. 7 in 3-D)."""
    par = sym["par"]
    (theta, gamma, _), _ = _fin_coordinates(sym, side, part)
    r = point(sym, side, part, par["L0"] + par["cL"], par["cd"])
    return r, r.diff(theta), r.diff(gamma)


# ---------------------------------------------------------------------------------------------
# Code generation

_HEADER = '''"""Generated by scripts/derive_eom.py (model.spatial.derivation); do not edit.

Numba-compiled rigid-body inertia of the fins in six degrees of freedom, and the strip and
centroid kinematics of their parts (docs/model.md, "Six degrees of freedom: the fins"). ``P``
is the geometry and inertia vector in the order of ``foldfin.model.layout.GEN_PARAM_NAMES``
(the planar model's).

Functions
---------
fin_mass(sin_q, cos_q, sin_b, cos_b, P, M, Mb)
    Fills ``M`` (12 x 12) and ``Mb`` (12 x 2, the columns of beta_L'', beta_R''), the fins'
    mass matrix in nu = (u, v, w, p, q, r, q_f'), kg / kg m / kg m^2.
fin_bias(sin_q, cos_q, sin_b, cos_b, nu, bd, P, c)
    Fills ``c`` (12, N / N m), the fins' velocity products: ``M nu' + Mb beta'' + c = Q``.
strip_<K><part>(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed,
                u, v, w, p, q, r, P)
    Fin K = L or R, part 0 (hinge base), 1 (upper panel), 2 (lower panel): the strips along
    the span. Every strip quantity but the normal is affine in the span coordinate ell (m),
    so the function returns each at ell = 0 and its slope, ``(vn_0, g0_0, ..., g7_0, gb_0,
    h_0, rx_0, ry_0, rz_0, vn_1, ..., rz_1, nx, ny, nz)``: the normal velocity (m/s)
    ``vn = g . (u, v, w, p, q, r, thd, gad) + gb bed``, the velocity-product part ``h`` of
    the normal acceleration (m/s^2), the strip's centre (m) and the unit normal, body frame.
centroid_<K><part>(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, P)
    Panel ``part`` (1, 2) of fin K: its centroid (m, body frame) and the derivatives of it in
    theta_K and gamma_Kpart (m/rad), 9 values.

sin_q, cos_q: sines and cosines of q_f (theta_L, gamma_L1, gamma_L2, theta_R, gamma_R1,
gamma_R2); sin_b, cos_b: of (beta_L, beta_R); bd: (beta_L', beta_R') in rad/s.
"""
# ruff: noqa
import math

from numba import njit

'''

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
    qf, qfd, nu = coordinates(sym)
    betas = [str(sym["be"][k]) for k in SIDES]
    angles = [str(q) for q in qf]
    trig = {f"math.{fn}({q})": f"{fn}_{q}" for q in angles + betas for fn in ("sin", "cos")}
    unpack = "".join(
        f"\n    {', '.join(f'{fn}_{q}' for q in angles)} = "
        + ", ".join(f"{fn}_q[{i}]" for i in range(len(angles)))
        + f"\n    {', '.join(f'{fn}_{b}' for b in betas)} = {fn}_b[0], {fn}_b[1]"
        for fn in ("sin", "cos"))
    mass, mass_beta, bias = equations_of_motion(sym)
    upper = [(i, j) for i in range(12) for j in range(i, 12)]
    exprs = [mass[i, j] for i, j in upper] + [mass_beta[i, j] for i in range(12)
                                              for j in range(2)]
    n_upper = len(upper)

    def assign_mass(k, code):
        if k < n_upper:
            return f"M[{upper[k][0]}, {upper[k][1]}] = {code}"
        i, j = divmod(k - n_upper, 2)
        return f"Mb[{i}, {j}] = {code}"

    blocks = [_HEADER]
    body = emit("fin_mass", "sin_q, cos_q, sin_b, cos_b, P, M, Mb", exprs, sym, assign_mass,
                trig)
    angles_only_through_trig("fin_mass", body, angles + betas)
    mirror = "\n".join(f"    M[{j}, {i}] = M[{i}, {j}]" for i, j in upper if i != j)
    head, rest = body.split("\n", 2)[:2], body.split("\n", 2)[2]
    blocks.append("\n".join(head) + unpack + "\n" + rest + "\n" + mirror + "\n")
    body = emit("fin_bias", "sin_q, cos_q, sin_b, cos_b, nu, bd, P, c", list(bias), sym,
                lambda k, code: f"c[{k}] = {code}", trig)
    angles_only_through_trig("fin_bias", body, angles + betas)
    head, rest = body.split("\n", 2)[:2], body.split("\n", 2)[2]
    unpack_nu = ", ".join(str(x) for x in nu) + " = " + ", ".join(f"nu[{i}]" for i in range(12))
    unpack_bd = ", ".join(str(sym["bed"][k]) for k in SIDES) + " = bd[0], bd[1]"
    blocks.append("\n".join(head) + unpack + f"\n    {unpack_nu}\n    {unpack_bd}\n" + rest
                  + "\n")
    body_args = ", ".join(BODY)
    for side in SIDES:
        for part in (0, 1, 2):
            vn, g, g_beta, h, n, r = strip_kinematics(sym, side, part)
            ren = _part_renaming(sym, side, part)
            ell = sym["ell"]
            affine = [sp.sympify(e) for e in [vn, *g, g_beta, h, *r]]
            exprs = [e.subs(ell, 0) for e in affine] + [sp.diff(e, ell) for e in affine] \
                + [sp.sympify(e) for e in n]
            # numbers as floats: the engine indexes the returned tuple, which must be uniform
            exprs = [sp.Float(e) if e.is_number else e.xreplace(ren) for e in exprs]
            name = f"strip_{side}{part}"
            body = emit(name, f"{_PART_ARGS}, thd, gad, bed, {body_args}, P", exprs, sym,
                        lambda k, code: f"{STRIP_OUTPUTS[k]} = {code}", _PART_TRIG)
            angles_only_through_trig(name, body, ["th", "ga", "be"])
            blocks.append(body + "\n    return " + ", ".join(STRIP_OUTPUTS) + "\n")
    for side in SIDES:
        for part in (1, 2):
            r, r_th, r_ga = centroid_kinematics(sym, side, part)
            ren = _part_renaming(sym, side, part)
            exprs = [sp.sympify(e).xreplace(ren) for e in [*r, *r_th, *r_ga]]
            name = f"centroid_{side}{part}"
            outs = [f"c{i}" for i in range(9)]
            body = emit(name, f"{_PART_ARGS}, P", exprs, sym,
                        lambda k, code, outs=outs: f"{outs[k]} = {code}", _PART_TRIG)
            angles_only_through_trig(name, body, ["th", "ga", "be"])
            blocks.append(body + "\n    return " + ", ".join(outs) + "\n")
    return "\n\n".join(blocks)
