"""Symbolic derivation of the fin and body equations of motion (Eqs. 5-11, A1-A8).

Run ``python scripts/derive_eom.py`` to regenerate ``foldfin/model/_generated_eom.py``; the tests
compare the generated functions with the expressions built here at random states. Needs sympy
(the ``derive`` or ``test`` extra); the simulator itself does not import this module.

Derivation
----------
Every vector is written in the body frame ``o x_B y_B z_B``; the pose (X, Y, psi) drops out of
the kinetic energy, so the kinetic energy of the fins is ``T(q_f, nu)`` with
``nu = (v_x, v_y, omega_z, qdot_f)``. For each part (hinge base K, panel Kk) Eqs. 5-6 give

    T_i = 1/2 m_i |v_b + omega_z e_z x r_i + dr_i/dt|^2 + 1/2 Omega_i^T R_i I_i R_i^T Omega_i,

with the centroid ``r_i`` from A5-A7 and the rotations from A4; ``Omega_H = (omega_z +
theta_dot) e_z`` and ``Omega_Kk = Omega_H + gamma_dot * (hinge span axis)`` (A3). Then

* fin rows, Lagrange (Eq. 10): ``d/dt dT/dqdot_f - dT/dq_f = Q_f``;
* body rows, the Euler-Poincare (Kirchhoff) form of Eq. 11 for the quasi-velocities,
  ``d/dt p - omega_z e_z x p = F`` with ``p = dT/dv_b``, ``d/dt h + (v_b x p)_z = M_z``.

Both are written ``M(q_f) nu' + c(q_f, nu) = Q``; ``M`` is the Hessian of ``T`` in ``nu``.

The strip kinematics of Eqs. 1-2: the segment-centre point of each strip (A5-A6 with the chord
coordinate d(l)/2 on panels, the neutral axis on the hinge), its normal (A1 at psi = 0), the
normal velocity ``v_n = g . nu`` and the velocity-product part ``h`` of the normal acceleration
``a_n = g . nu' + h`` (the acceleration of the point in the inertial frame, resolved in the body
frame).
"""

from __future__ import annotations

import re
import textwrap

import sympy as sp

from foldfin.model.layout import FIN_COORDS, GEN_PARAM_NAMES, NU_NAMES, PART_NAMES

SIDES = ("L", "R")


def symbols():
    """The sympy symbols: generalised coordinates, velocities and parameters."""
    th = {k: sp.Symbol(f"theta_{k}") for k in SIDES}
    ga = {(k, i): sp.Symbol(f"gamma_{k}{i}") for k in SIDES for i in (1, 2)}
    thd = {k: sp.Symbol(f"thetad_{k}") for k in SIDES}
    gad = {(k, i): sp.Symbol(f"gammad_{k}{i}") for k in SIDES for i in (1, 2)}
    vx, vy, wz = sp.symbols("v_x v_y omega_z")
    par = {name: sp.Symbol(name) for name in GEN_PARAM_NAMES}
    ell = sp.Symbol("ell")
    return dict(th=th, ga=ga, thd=thd, gad=gad, vx=vx, vy=vy, wz=wz, par=par, ell=ell)


def rotations(side, theta, gamma1, gamma2):
    """A4: body-to-hinge rotation and hinge-to-panel rotations of fin ``side``."""
    c, s = sp.cos(theta), sp.sin(theta)
    c1, s1 = sp.cos(gamma1), sp.sin(gamma1)
    c2, s2 = sp.cos(gamma2), sp.sin(gamma2)
    if side == "L":
        r_bh = sp.Matrix([[-c, s, 0], [-s, -c, 0], [0, 0, 1]])
        r_h1 = sp.Matrix([[1, 0, 0], [0, c1, -s1], [0, s1, c1]])
        r_h2 = sp.Matrix([[1, 0, 0], [0, s2, c2], [0, -c2, s2]])
    else:
        r_bh = sp.Matrix([[-s, -c, 0], [c, -s, 0], [0, 0, 1]])
        r_h1 = sp.Matrix([[c1, 0, s1], [0, 1, 0], [-s1, 0, c1]])
        r_h2 = sp.Matrix([[-s2, 0, c2], [0, 1, 0], [-c2, 0, -s2]])
    return r_bh, r_h1, r_h2


def span_axis(side):
    """Unit span axis of the hinge frame: x_HL for the left fin, y_HR for the right (A3)."""
    return sp.Matrix([1, 0, 0]) if side == "L" else sp.Matrix([0, 1, 0])


def local_point(side, panel, radius, chord):
    """A6: a point at distance ``radius`` from the shaft and ``chord`` from the joint line."""
    if side == "L":
        return sp.Matrix([radius, 0, chord]) if panel == 1 else sp.Matrix([radius, chord, 0])
    return sp.Matrix([0, radius, chord]) if panel == 1 else sp.Matrix([chord, radius, 0])


def part_position(side, part, theta, gamma, radius, chord, par):
    """Body-frame position of a point of part ``part`` (0 hinge, 1 upper, 2 lower panel)."""
    sy = par["b1"] if side == "L" else -par["b1"]
    shaft = sp.Matrix([par["a1"], sy, 0])
    r_bh, r_h1, r_h2 = rotations(side, theta, gamma if part == 1 else 0, gamma if part == 2 else 0)
    if part == 0:
        return shaft + r_bh * (radius * span_axis(side))
    offset = sp.Matrix([0, 0, par["bH"] / 2 if part == 1 else -par["bH"] / 2])
    r_hp = r_h1 if part == 1 else r_h2
    return shaft + r_bh * (offset + r_hp * local_point(side, part, radius, chord))


def part_rotation(side, part, theta, gamma):
    """Body-to-part rotation (A4)."""
    r_bh, r_h1, r_h2 = rotations(side, theta, gamma, gamma)
    if part == 0:
        return r_bh
    return r_bh * (r_h1 if part == 1 else r_h2)


def normal(side, part, theta, gamma):
    """A1 at psi = 0: unit normal of a hinge (part 0) or panel strip, body frame."""
    c, s = sp.cos(theta), sp.sin(theta)
    if part == 0:
        return sp.Matrix([s, -c, 0])
    cg, sg = sp.cos(gamma), sp.sin(gamma)
    if part == 1:
        return sp.Matrix([-s * cg, c * cg, -sg])
    return sp.Matrix([s * cg, -c * cg, sg])


def _cross_z(w, r):
    """(w e_z) x r."""
    return sp.Matrix([-w * r[1], w * r[0], 0])


def kinetic_energy(sym):
    """Kinetic energy of the four panels and two hinge bases (Eqs. 5, 6), body frame."""
    par, vx, vy, wz = sym["par"], sym["vx"], sym["vy"], sym["wz"]
    vb = sp.Matrix([vx, vy, 0])
    total = 0
    for side in SIDES:
        theta, thd = sym["th"][side], sym["thd"][side]
        for part in (0, 1, 2):
            name = PART_NAMES[(0 if side == "L" else 3) + part]
            gamma = sym["ga"][(side, part)] if part else sp.Integer(0)
            gad = sym["gad"][(side, part)] if part else sp.Integer(0)
            if part == 0:
                r = part_position(side, 0, theta, 0, par["cH"], 0, par)
                mass = par["mH"]
            else:
                r = part_position(side, part, theta, gamma, par["L0"] + par["cL"], par["cd"], par)
                mass = par["mF"]
            rdot = r.diff(theta) * thd + (r.diff(gamma) * gad if part else sp.zeros(3, 1))
            v = vb + _cross_z(wz, r) + rdot
            omega = sp.Matrix([0, 0, wz + thd])
            if part:
                r_bh = part_rotation(side, 0, theta, 0)
                omega = omega + gad * (r_bh * span_axis(side))
            rot = part_rotation(side, part, theta, gamma)
            inertia = inertia_matrix(par, name)
            w_local = rot.T * omega
            total += sp.Rational(1, 2) * mass * (v.T * v)[0] \
                + sp.Rational(1, 2) * (w_local.T * inertia * w_local)[0]
    return total


def inertia_matrix(par, name):
    """Symbolic centroidal inertia tensor of part ``name`` in its own frame."""
    g = {ij: par[f"I{name}_{ij}"] for ij in ("xx", "yy", "zz", "xy", "xz", "yz")}
    return sp.Matrix([[g["xx"], g["xy"], g["xz"]],
                      [g["xy"], g["yy"], g["yz"]],
                      [g["xz"], g["yz"], g["zz"]]])


def coordinates(sym):
    """(q_f, nu) as sympy lists in the layout order."""
    qf = [sym["th"]["L"], sym["ga"][("L", 1)], sym["ga"][("L", 2)],
          sym["th"]["R"], sym["ga"][("R", 1)], sym["ga"][("R", 2)]]
    qfd = [sym["thd"]["L"], sym["gad"][("L", 1)], sym["gad"][("L", 2)],
           sym["thd"]["R"], sym["gad"][("R", 1)], sym["gad"][("R", 2)]]
    nu = [sym["vx"], sym["vy"], sym["wz"], *qfd]
    return qf, qfd, nu


def equations_of_motion(sym):
    """Mass matrix M (9x9) and velocity-product vector c (9) of the fins' rigid-body inertia.

    ``M nu' + c`` is the left-hand side of Eq. 10 (fin rows 3-8) and the fins' share of the
    Kirchhoff equations (body rows 0-2).
    """
    qf, qfd, nu = coordinates(sym)
    energy = kinetic_energy(sym)
    momenta = [sp.diff(energy, v) for v in nu]
    mass = sp.Matrix(9, 9, lambda i, j: sp.diff(momenta[i], nu[j]))
    # time derivative of the momenta at nu' = 0: they depend on q_f and nu only
    pdot = [sum(sp.diff(p, q) * qd for q, qd in zip(qf, qfd)) for p in momenta]
    vx, vy, wz = sym["vx"], sym["vy"], sym["wz"]
    px, py = momenta[0], momenta[1]
    bias = [pdot[0] - wz * py, pdot[1] + wz * px, pdot[2] + vx * py - vy * px]
    bias += [pdot[3 + i] - sp.diff(energy, qf[i]) for i in range(6)]
    return mass, sp.Matrix(bias)


def strip_kinematics(sym, side, part):
    """Strip point kinematics for Eqs. 1-2: returns (v_n, g, h, n) for fin ``side``.

    ``g`` (5 entries) are the coefficients of (v_x, v_y, omega_z, theta_dot, gamma_dot) in
    ``v_n``; ``h`` the velocity-product part of the normal acceleration; ``n`` the normal.
    """
    par, ell = sym["par"], sym["ell"]
    theta, thd = sym["th"][side], sym["thd"][side]
    gamma = sym["ga"][(side, part)] if part else sp.Integer(0)
    gad = sym["gad"][(side, part)] if part else sp.Integer(0)
    vx, vy, wz = sym["vx"], sym["vy"], sym["wz"]
    if part == 0:
        r = part_position(side, 0, theta, 0, ell, 0, par)
    else:
        chord = par["ds"] + ell * (par["dp"] - par["ds"]) / par["L"]
        r = part_position(side, part, theta, gamma, par["L0"] + ell, chord / 2, par)
    rdot = r.diff(theta) * thd + (r.diff(gamma) * gad if part else sp.zeros(3, 1))
    v = sp.Matrix([vx, vy, 0]) + _cross_z(wz, r) + rdot
    n = normal(side, part, theta, gamma)
    speeds = [vx, vy, wz, thd, gad]
    vn = (n.T * v)[0]
    g = [sp.diff(vn, s) if s != 0 else sp.Integer(0) for s in speeds]
    coords = [(theta, thd)] + ([(gamma, gad)] if part else [])
    accel = sum((v.diff(q) * qd for q, qd in coords), sp.zeros(3, 1)) + _cross_z(wz, v)
    h = (n.T * accel)[0]
    return vn, g, h, n


# ---------------------------------------------------------------------------------------------
# Code generation

def _header() -> str:
    """The generated module's docstring and imports: what every argument and slot is."""
    params = "\n".join(f"    {f'P[{i}]':7s}{name}" for i, name in enumerate(GEN_PARAM_NAMES))
    qf = textwrap.fill(", ".join(FIN_COORDS), 92, initial_indent="    ",
                       subsequent_indent="    ")
    nu = textwrap.fill(", ".join(NU_NAMES), 92, initial_indent="    ", subsequent_indent="    ")
    return f'''"""Generated by scripts/derive_eom.py from foldfin.model.derivation -- do not edit.

Numba-compiled rigid-body mass matrix and velocity-product terms of the fins (Eqs. 5-11) and
the strip kinematics of the Morison model (Eqs. 1-2, A1-A6). ``P`` is the geometry and inertia
vector in the order of ``foldfin.model.layout.GEN_PARAM_NAMES``.

Functions
---------
rigid_mass(sin_q, cos_q, P, M)
    Fills ``M`` (9 x 9, kg / kg m / kg m^2), the fins' mass matrix in nu.
rigid_bias(sin_q, cos_q, nu, P, c)
    Fills ``c`` (9, N / N m), the fins' velocity-product terms: ``M nu' + c = Q``.
strip_<K><part>(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad, v_x, v_y, omega_z, P)
    Fin K = L or R, part 0 (hinge base), 1 (upper panel) or 2 (lower panel): the strip at
    ``ell`` (m) along the span, with the sine and cosine of the hinge angle theta_K and of the
    panel angle gamma_Kpart (unused for part 0), their rates ``thd``, ``gad`` (rad/s) and the
    body velocities. Returns ``(vn, g0, g1, g2, g3, g4, h, nx, ny, nz)``: normal velocity
    (m/s) ``vn = g . (v_x, v_y, omega_z, thd, gad)``, the velocity-product part ``h`` of the
    normal acceleration (m/s^2) and the unit normal (body frame).

Arguments
---------
sin_q, cos_q : sines and cosines of the fin coordinates qf (rad), in this order:
{qf}
nu : the generalised velocities (m/s, rad/s), in this order:
{nu}
P : the generated-code parameters (m, kg, kg m^2):

{params}
"""
# ruff: noqa
import math

from numba import njit

'''


def printer(expr):
    return sp.printing.pycode(expr, fully_qualified_modules=True, standard="python3")


def emit(name, args, exprs, sym, assign, rename=None):
    """One njit function: cse'd ``exprs`` written by ``assign(i, code)`` lines; ``rename``
    replaces pieces of the printed code (e.g. ``math.sin(th)`` by an argument holding it)."""
    par_index = {sym["par"][n]: i for i, n in enumerate(GEN_PARAM_NAMES)}
    subs_par = {s: sp.Symbol(f"P[{i}]") for s, i in par_index.items()}
    replacements, reduced = sp.cse([e.xreplace(subs_par) for e in exprs],
                                   symbols=sp.numbered_symbols("x"), optimizations="basic")

    def code(e):
        text = printer(e)
        for old, new in (rename or {}).items():
            text = text.replace(old, new)
        return text

    lines = ["@njit(cache=True, fastmath=False)", f"def {name}({args}):"]
    lines += [f"    {s} = {code(e)}" for s, e in replacements]
    lines += [f"    {assign(i, code(e))}" for i, e in enumerate(reduced)]
    return "\n".join(lines)


_STRIP_TRIG = {"math.sin(th)": "sin_th", "math.cos(th)": "cos_th", "math.sin(ga)": "sin_ga",
               "math.cos(ga)": "cos_ga"}
"""Every generated function takes the angles as their sines and cosines, which the engine
computes once per right-hand side instead of once per function and strip (the same values)."""
_STRIP_ARGS = "ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad, v_x, v_y, omega_z, P"
_RIGID_MASS_ARGS = "sin_q, cos_q, P, M"
_RIGID_BIAS_ARGS = "sin_q, cos_q, nu, P, c"


_STRIP_OUTPUTS = ("vn", "g0", "g1", "g2", "g3", "g4", "h", "nx", "ny", "nz")


def angles_only_through_trig(name, body, angles):
    """Raise unless every angle in ``angles`` is used in ``body`` only through its sine and
    cosine (which the generated functions receive as arguments)."""
    code = body.split("\n", 2)[2]
    if re.search(r"\b(" + "|".join(angles) + r")\b", code):
        raise ValueError(f"{name}: an angle is used other than through its sine and cosine")


def generate_module() -> str:
    """Python source of ``foldfin/model/_generated_eom.py``."""
    sym = symbols()
    qf, qfd, nu = coordinates(sym)
    mass, bias = equations_of_motion(sym)
    angles = [str(q) for q in qf]
    trig = {f"math.{fn}({q})": f"{fn}_{q}" for q in angles for fn in ("sin", "cos")}
    unpack_trig = "".join(
        f"\n    {', '.join(f'{fn}_{q}' for q in angles)} = "
        + ", ".join(f"{fn}_q[{i}]" for i in range(len(angles))) for fn in ("sin", "cos"))
    unpack_nu = ", ".join(str(v) for v in nu)
    upper = [(i, j) for i in range(9) for j in range(i, 9)]
    blocks = [_header()]
    body = emit("rigid_mass", _RIGID_MASS_ARGS, [mass[i, j] for i, j in upper], sym,
                 lambda k, code: f"M[{upper[k][0]}, {upper[k][1]}] = {code}", trig)
    angles_only_through_trig("rigid_mass", body, angles)
    mirror = "\n".join(f"    M[{j}, {i}] = M[{i}, {j}]" for i, j in upper if i != j)
    head, rest = body.split("\n", 2)[:2], body.split("\n", 2)[2]
    blocks.append("\n".join(head) + unpack_trig + "\n" + rest + "\n" + mirror + "\n")
    body = emit("rigid_bias", _RIGID_BIAS_ARGS, list(bias), sym,
                 lambda k, code: f"c[{k}] = {code}", trig)
    angles_only_through_trig("rigid_bias", body, angles)
    head, rest = body.split("\n", 2)[:2], body.split("\n", 2)[2]
    blocks.append("\n".join(head) + unpack_trig + f"\n    {unpack_nu} = "
                  + ", ".join(f"nu[{i}]" for i in range(9)) + "\n" + rest + "\n")
    for side in SIDES:
        for part in (0, 1, 2):
            vn, g, h, n = strip_kinematics(sym, side, part)
            theta = sym["th"][side]
            thd = sym["thd"][side]
            gamma = sym["ga"][(side, part)] if part else sp.Symbol("gamma_unused")
            gad = sym["gad"][(side, part)] if part else sp.Symbol("gammad_unused")
            exprs = [vn, *g, h, *n]
            ren = {theta: sp.Symbol("th"), thd: sp.Symbol("thd"), gamma: sp.Symbol("ga"),
                   gad: sp.Symbol("gad")}
            exprs = [sp.sympify(e).xreplace(ren) for e in exprs]
            name = f"strip_{side}{part}"
            body = emit(name, _STRIP_ARGS, exprs, sym,
                         lambda k, code: f"{_STRIP_OUTPUTS[k]} = {code}", _STRIP_TRIG)
            angles_only_through_trig(name, body, ["th", "ga"])
            blocks.append(body + "\n    return " + ", ".join(_STRIP_OUTPUTS) + "\n")
    return "\n\n".join(blocks)
