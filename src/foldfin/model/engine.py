"""The compiled engine: the assembled equations of motion ``M(q) nu' = f(q, nu, t)``.

Pieces (all numba, ``cache=True``):

* rigid-body inertia of the fins from the generated code (Eqs. 5-10; body rows of the
  Kirchhoff form of Eq. 11 with ``coupling = "full"``);
* the body's own Kirchhoff equations with added mass (Eq. 11) and fluid load (Eqs. 12, 14);
* Morison strips on both panels and the hinge base of each fin, Gauss-Legendre along the span
  (Eqs. 1-4, 13); the C_a term enters ``M``, never as a lagged force;
* joints (Eq. 7, Table I), actuator damping b_M, drive (Eqs. 16-17), hinge stops, passive fin;
* the kinematics of Eq. 15.

The state layout is :mod:`foldfin.model.layout`; ``P`` comes from :func:`foldfin.model.packing.pack`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.model import _generated_eom as gen
from foldfin.model.kernels.actuation import hinge_stop_torque, modulated_torque, servo_torque, stroke_torque
from foldfin.model.kernels.body_hydro import body_fluid_forces
from foldfin.model.kernels.joints import buoyancy_torque, joint_torque
from foldfin.model.packing import (
    P_BF,
    P_BM,
    P_BSTOP,
    P_CA,
    P_CD,
    P_CDB,
    P_CLB,
    P_CMB,
    P_FULL,
    P_JB,
    P_JZ,
    P_KB,
    P_KD,
    P_KDELTA,
    P_KF,
    P_KP,
    P_KSTOP,
    P_MB,
    P_MODAVG,
    P_MODE,
    P_MODSIGN,
    P_MX,
    P_MY,
    P_NG,
    P_NODES,
    P_PASSIVE,
    P_PERIOD,
    P_PP,
    P_PR,
    P_PRINTED_DRAG,
    P_REST,
    P_RHO,
    P_S,
    P_SOFT,
    P_STOP_MARGIN,
    P_STOPS,
    P_THREF,
    P_TP,
    P_TR,
    P_WEIGHT,
    P_WEIGHTS,
)
from foldfin.model.kernels.morison import strip_coefficients, strip_drag

# generated-parameter slots used here (layout.GEOMETRY_NAMES order)
_A1, _B1, _L0, _L, _DS, _DP, _BH = 0, 1, 2, 3, 4, 5, 6

N_OUT = 15
"""Length of the ``outputs`` vector of :func:`evaluate`."""
OUTPUT_NAMES = ("tau_L", "tau_R", "thrust_L", "thrust_R", "thrust_x", "power_in", "power_out",
                "power_mech", "drag_power_HL", "drag_power_L1", "drag_power_L2",
                "drag_power_HR", "drag_power_R1", "drag_power_R2", "drag_power_body")


@njit(cache=True)
def _strip(fin, part, ell, th, ga, thd, gad, vx, vy, wz, P):
    if fin == 0:
        if part == 0:
            return gen.strip_L0(ell, th, ga, thd, gad, vx, vy, wz, P)
        if part == 1:
            return gen.strip_L1(ell, th, ga, thd, gad, vx, vy, wz, P)
        return gen.strip_L2(ell, th, ga, thd, gad, vx, vy, wz, P)
    if part == 0:
        return gen.strip_R0(ell, th, ga, thd, gad, vx, vy, wz, P)
    if part == 1:
        return gen.strip_R1(ell, th, ga, thd, gad, vx, vy, wz, P)
    return gen.strip_R2(ell, th, ga, thd, gad, vx, vy, wz, P)


@njit(cache=True)
def morison_pass(y, P, M, f, nudot, out, assemble):
    """Loop over every strip of every fin part (Eqs. 1-4, 13, A11).

    ``assemble`` true: add the strip forces' generalised forces to ``f`` and their added mass to
    ``M``. Otherwise, with the solved accelerations ``nudot``, add each fin's thrust T_K
    (Eq. 13, N) to ``out[2 + K]``, the power the fins give the fluid (A11 integrand, W) to
    ``out[7]`` and each part's drag power (W, never positive) to ``out[8 + 3K + part]``.
    """
    full = P[P_FULL] > 0.5
    n_g = int(P[P_NG])
    rho, c_a, c_d = P[P_RHO], P[P_CA], P[P_CD]
    vx, vy, wz = y[9], y[10], y[11]
    span = P[_L]
    hinge_len = P[_L0] + span
    for fin in range(2):
        sy = P[_B1] if fin == 0 else -P[_B1]
        th = y[3 + 3 * fin]
        thd = y[12 + 3 * fin]
        i_th = 3 + 3 * fin
        for part in range(3):
            ga = y[3 + 3 * fin + part] if part > 0 else 0.0
            gad = y[12 + 3 * fin + part] if part > 0 else 0.0
            length = hinge_len if part == 0 else span
            for i in range(n_g):
                ell = P[P_NODES + i] * length
                dl = P[P_WEIGHTS + i] * length
                vn, g0, g1, g2, g3, g4, h, nx, ny, nz = _strip(
                    fin, part, ell, th, ga, thd, gad, vx, vy, wz, P)
                if part == 0:
                    width = P[_BH]
                else:
                    width = P[_DS] + ell * (P[_DP] - P[_DS]) / span
                mu, delta = strip_coefficients(width, dl, rho, c_a, c_d)
                drag = strip_drag(vn, delta)
                if assemble:
                    # projection of the strip force on the body rows
                    if full:
                        b0, b1, b2 = g0, g1, g2
                    else:  # applied at the shaft (Eq. 12)
                        b0, b1, b2 = nx, ny, P[_A1] * ny - sy * nx
                    base = drag - mu * h
                    cols = (0, 1, 2, i_th, i_th + part)
                    accel = (g0, g1, g2, g3, g4)
                    proj = (b0, b1, b2, g3, g4)
                    n = 5 if part > 0 else 4
                    for r in range(n):
                        f[cols[r]] += proj[r] * base
                        for c in range(n):
                            M[cols[r], cols[c]] += mu * proj[r] * accel[c]
                else:
                    an = (g0 * nudot[0] + g1 * nudot[1] + g2 * nudot[2] + g3 * nudot[i_th]
                          + h)
                    if part > 0:
                        an += g4 * nudot[i_th + part]
                    force = drag - mu * an
                    # component along the hinge normal n_H = (sin th, -cos th, 0)
                    out[2 + fin] += force * (nx * math.sin(th) - ny * math.cos(th))
                    out[7] -= force * vn
                    out[8 + 3 * fin + part] += drag * vn


@njit(cache=True)
def drive_torques(t, y, P, D):
    """(tau_L, tau_R, stop_L, stop_R): motor torques (Eqs. 16-17, passive fin) and hinge-stop
    torques, N m. Locked passive fins get 0 here; their torque is a constraint force."""
    tau = stroke_torque(t, P[P_PERIOD], P[P_TR], P[P_TP], P[P_PR], P[P_PP])
    th_ref = P[P_THREF]
    th_l, th_r = y[3], y[6]
    if P[P_MODAVG] > 0.5:
        e_l, e_r = D[0], D[1]
    else:
        e_l, e_r = th_l + th_ref, th_r - th_ref
    k, s = P[P_KDELTA], P[P_MODSIGN]
    mode = int(P[P_MODE])
    passive = int(P[P_PASSIVE])
    tau_l = modulated_torque(tau, e_l, k, s, -1.0)
    tau_r = modulated_torque(tau, e_r, k, s, 1.0)
    if mode == 1:  # turn-left: right fin driven, left fin passive
        tau_l = servo_torque(th_l, y[12], -th_ref, P[P_KP], P[P_KD]) if passive == 2 else 0.0
    elif mode == 2:
        tau_r = servo_torque(th_r, y[15], th_ref, P[P_KP], P[P_KD]) if passive == 2 else 0.0
    stop_l = 0.0
    stop_r = 0.0
    if P[P_STOPS] > 0.5:
        m = P[P_STOP_MARGIN]
        stop_l = hinge_stop_torque(th_l, y[12], -math.pi + m, -m, P[P_KSTOP], P[P_BSTOP])
        stop_r = hinge_stop_torque(th_r, y[15], m, math.pi - m, P[P_KSTOP], P[P_BSTOP])
    return tau_l, tau_r, stop_l, stop_r


@njit(cache=True)
def locked_fin(P):
    """Index of the nu component held by a locked passive fin (3 or 6), or -1."""
    if int(P[P_PASSIVE]) != 1:
        return -1
    mode = int(P[P_MODE])
    return 3 if mode == 1 else (6 if mode == 2 else -1)


@njit(cache=True)
def assemble(t, y, P, D, M, f):
    """Fill ``M`` (9x9, kg / kg m / kg m^2) and ``f`` (9, N / N m) of ``M nu' = f``.

    Returns (tau_L, tau_R) (N m). A locked passive fin's column of ``M`` is replaced by minus
    its torque's input column, so that the solution's entry there is that torque and the fin's
    acceleration is zero.
    """
    M[:, :] = 0.0
    f[:] = 0.0
    qf = y[3:9]
    nu = y[9:18]
    vx, vy, wz = y[9], y[10], y[11]
    full = P[P_FULL] > 0.5
    # body, Kirchhoff form of Eq. 11
    mxx = P[P_MB] + P[P_MX]
    myy = P[P_MB] + P[P_MY]
    M[0, 0] = mxx
    M[1, 1] = myy
    M[2, 2] = P[P_JB] + P[P_JZ]
    f[0] = myy * vy * wz
    f[1] = -mxx * vx * wz
    f[2] = (P[P_MX] - P[P_MY]) * vx * vy
    fx, fy, mz = body_fluid_forces(vx, vy, wz, P[P_RHO], P[P_S], P[P_CDB], P[P_CLB], P[P_CMB],
                                   P[P_PRINTED_DRAG] > 0.5)
    f[0] += fx
    f[1] += fy
    f[2] += mz
    # rigid-body inertia of the fins (Eqs. 5-10)
    mr = np.empty((9, 9))
    cr = np.empty(9)
    gen.rigid_mass(qf, P, mr)
    gen.rigid_bias(qf, nu, P, cr)
    first = 0 if full else 3
    for i in range(first, 9):
        f[i] -= cr[i]
        for j in range(9):
            M[i, j] += mr[i, j]
    morison_pass(y, P, M, f, nu, f, True)
    # drive, actuator damping and stops on the hinge rows
    tau_l, tau_r, stop_l, stop_r = drive_torques(t, y, P, D)
    f[3] += tau_l + stop_l - P[P_BM] * y[12]
    f[6] += tau_r + stop_r - P[P_BM] * y[15]
    if not full:  # the body feels the motor (and stop) reaction torques
        f[2] -= tau_l + tau_r + stop_l + stop_r
    # joints and weight-buoyancy (Eq. 7)
    for fin in range(2):
        for k in range(2):
            i = 4 + 3 * fin + k
            soft = P[P_SOFT] * (-1.0 if (fin == 0) == (k == 0) else 1.0)
            f[i] += joint_torque(y[i], y[i + 9], soft, P[P_KF], P[P_KB], P[P_BF], P[P_REST])
            f[i] += buoyancy_torque(y[i], k + 1, P[P_WEIGHT])
    j = locked_fin(P)
    if j >= 0:
        for r in range(9):
            M[r, j] = 0.0
        M[j, j] = -1.0
        if not full:
            M[2, j] = 1.0
    return tau_l, tau_r


@njit(cache=True)
def solve_linear(A, b, x):
    """Solve ``A x = b`` (n x n) by Gaussian elimination with partial pivoting; A, b kept."""
    n = b.size
    a = A.copy()
    r = b.copy()
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            r[k], r[p] = r[p], r[k]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            m = a[i, k] * inv
            if m != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= m * a[k, j]
                r[i] -= m * r[k]
    for i in range(n - 1, -1, -1):
        s = r[i]
        for j in range(i + 1, n):
            s -= a[i, j] * x[j]
        x[i] = s / a[i, i]


@njit(cache=True)
def rhs(t, y, P, D, out):
    """dy/dt of the full state (layout in :mod:`foldfin.model.layout`), Eqs. 1-17."""
    M = np.empty((9, 9))
    f = np.empty(9)
    assemble(t, y, P, D, M, f)
    nudot = np.empty(9)
    solve_linear(M, f, nudot)
    j = locked_fin(P)
    if j >= 0:
        nudot[j] = 0.0
    psi = y[2]
    c, s = math.cos(psi), math.sin(psi)
    out[0] = y[9] * c - y[10] * s  # Eq. 15
    out[1] = y[9] * s + y[10] * c
    out[2] = y[11]
    for i in range(6):
        out[3 + i] = y[12 + i]
    for i in range(9):
        out[9 + i] = nudot[i]
    out[18] = y[3] + P[P_THREF]
    out[19] = y[6] - P[P_THREF]


@njit(cache=True)
def evaluate(t, y, P, D, nudot, outputs):
    """Accelerations ``nudot`` (9) and the derived channels ``outputs`` (``OUTPUT_NAMES``)."""
    M = np.empty((9, 9))
    f = np.empty(9)
    tau_l, tau_r = assemble(t, y, P, D, M, f)
    solve_linear(M, f, nudot)
    j = locked_fin(P)
    if j >= 0:
        if j == 3:
            tau_l = nudot[j]
        else:
            tau_r = nudot[j]
        nudot[j] = 0.0
    outputs[:] = 0.0
    outputs[0] = tau_l
    outputs[1] = tau_r
    morison_pass(y, P, M, f, nudot, outputs, False)
    outputs[4] = outputs[3] * math.sin(y[6]) + outputs[2] * math.sin(y[3])  # F_Tx (A9)
    outputs[5] = tau_r * y[15] + tau_l * y[12]  # A10
    outputs[6] = outputs[4] * y[9]  # A9
    fx, fy, mz = body_fluid_forces(y[9], y[10], y[11], P[P_RHO], P[P_S], P[P_CDB], P[P_CLB],
                                   P[P_CMB], P[P_PRINTED_DRAG] > 0.5)
    outputs[14] = fx * y[9] + fy * y[10] + mz * y[11]


@njit(cache=True)
def on_break(t, y, P, D):
    """At a cycle boundary: store each fin's mean direction error over the finished cycle
    (Eq. 17, ``modulation_error = "cycle-average"``) and restart the integrals."""
    if t >= D[2] - 1e-9 * P[P_PERIOD]:
        D[0] = y[18] / P[P_PERIOD]
        D[1] = y[19] / P[P_PERIOD]
        y[18] = 0.0
        y[19] = 0.0
        D[2] += P[P_PERIOD]
