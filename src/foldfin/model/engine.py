"""The compiled engine: the assembled equations of motion ``M(q) nu' = f(q, nu, t)``.

Pieces (all numba, ``cache=True``; the helpers of :func:`rhs` and :func:`evaluate` are also
``inline="always"``, see below):

* rigid-body inertia of the fins from the generated code (Eqs. 5-10; body rows of the
  Kirchhoff form of Eq. 11 with ``coupling = "full"``);
* the body's own Kirchhoff equations with added mass (Eq. 11) and fluid load (Eqs. 12, 14);
* Morison strips on both panels and the hinge base of each fin, Gauss-Legendre along the span
  (Eqs. 1-4, 13); the C_a term enters ``M``, never as a lagged force;
* joints (Eq. 7, Table I), actuator damping b_M, drive (Eqs. 16-17), hinge stops, passive fin;
* the kinematics of Eq. 15;
* a steady water current (:mod:`foldfin.model.kernels.current`): every fluid force reads the
  velocity relative to the water, the body's nu_r = nu - nu_c at its origin (Fossen 2021,
  Sec. 10.3) and each strip's normal velocity relative to the water at the strip's centre;
  still water (``current.kind = "none"``) skips that arithmetic altogether.

Every slot is addressed by name, never by a literal number: the state ``y`` (``I_*``), the
rows and columns of ``M`` and ``f`` and the entries of ``nu'`` (``J_*``), the ``outputs``
(``O_*``), the discrete state ``D`` (``D_*``) and the generated code's geometry (``G_*``) come
from the tables of :mod:`foldfin.model.layout`; the slots of ``P`` (``P_*``) and the option
codes (``MODE_*``, ``PASSIVE_*``, ...) from :mod:`foldfin.model.packing`, whose
:func:`~foldfin.model.packing.pack` builds ``P``. They are module-level ints, which numba folds
into the compiled code.

Speed (measured on the paper preset, 2 cores): the right-hand side allocates nothing (its
scratch memory is the work space ``W`` of :func:`new_work`, allocated once per run), and the
sines and cosines of the fin angles are computed once per call. Every call of a compiled
function increments and decrements the reference count of each array it receives (an atomic
operation each), which in the Morison loop cost about a third of the run time; so the helpers
that take arrays (:func:`assemble`, :func:`morison_pass`, :func:`drive_torques`, ...) are
inlined into :func:`rhs` and :func:`evaluate` by numba (``inline="always"``), and the strip loop
calls the generated kinematics directly. None of this changes an operation or its order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.model import _generated_eom as gen
from foldfin.model.kernels.actuation import (
    hinge_stop_torque,
    modulated_torque,
    servo_torque,
    stroke_torque,
)
from foldfin.model.kernels.body_hydro import body_fluid_forces
from foldfin.model.kernels.current import CURRENT_NONE, water_velocity
from foldfin.model.kernels.joints import buoyancy_torque, joint_torque
from foldfin.model.kernels.morison import strip_coefficients, strip_drag
from foldfin.model.layout import (
    D_ERR_L,
    D_ERR_R,
    D_NEXT_CYCLE,
    DOT_OFFSET,
    FIN_STRIDE,
    G_A1,
    G_B1,
    G_BH,
    G_DP,
    G_DS,
    G_L,
    G_L0,
    I_GAMMA_L1,
    I_MOD_INT_L,
    I_MOD_INT_R,
    I_NU,
    I_OMEGA_Z,
    I_PSI,
    I_Q_FIN,
    I_THETA_L,
    I_THETA_L_DOT,
    I_THETA_R,
    I_THETA_R_DOT,
    I_V_X,
    I_V_Y,
    I_X,
    I_Y,
    J_GAMMA_L1_DOT,
    J_OMEGA_Z,
    J_THETA_L_DOT,
    J_THETA_R_DOT,
    J_V_X,
    J_V_Y,
    N_BODY,
    N_NU,
    N_Q_FIN,
    O_DRAG_POWER_BODY,
    O_DRAG_POWER_HL,
    O_POWER_IN,
    O_POWER_MECH,
    O_POWER_OUT,
    O_TAU_L,
    O_TAU_R,
    O_THRUST_L,
    O_THRUST_R,
    O_THRUST_X,
)
from foldfin.model.packing import (
    BODY_DRAG_PRINTED,
    COUPLING_FULL,
    MAX_GAUSS,
    MODE_TURN_LEFT,
    MODE_TURN_RIGHT,
    MODULATION_CYCLE_AVERAGE,
    P_ADDED_INERTIA_Z,
    P_ADDED_MASS_X,
    P_ADDED_MASS_Y,
    P_AMPLITUDE_L,
    P_AMPLITUDE_R,
    P_AREA,
    P_BODY_DRAG,
    P_C_DRAG,
    P_C_DRAG_BODY,
    P_C_INERTIA,
    P_C_LIFT_BODY,
    P_C_MOMENT_BODY,
    P_COUPLING,
    P_CURRENT_CIRCULATION,
    P_CURRENT_CORE,
    P_CURRENT_CX,
    P_CURRENT_CY,
    P_CURRENT_EX,
    P_CURRENT_EY,
    P_CURRENT_GRADIENT,
    P_CURRENT_KIND,
    P_CURRENT_SPEED,
    P_CURRENT_WIDTH,
    P_HINGE_STOPS,
    P_J_BODY,
    P_JOINT_DAMPING,
    P_K_DELTA,
    P_K_SOFT,
    P_K_STIFF,
    P_M_BODY,
    P_MODE,
    P_MODULATION_ERROR,
    P_MODULATION_SIGN,
    P_MOTOR_DAMPING,
    P_N_GAUSS,
    P_NODES,
    P_PASSIVE_FIN,
    P_PEAK_POWER,
    P_PEAK_POWER_R,
    P_PEAK_RECOVERY,
    P_PEAK_RECOVERY_R,
    P_PERIOD,
    P_REST_ANGLE,
    P_RHO,
    P_SERVO_KD,
    P_SERVO_KP,
    P_SOFT_SIGN,
    P_STOP_DAMPING,
    P_STOP_DAMPING_DEPTH,
    P_STOP_MARGIN,
    P_STOP_STIFFNESS,
    P_STROKE_START,
    P_T_POWER,
    P_T_POWER_R,
    P_T_RECOVERY,
    P_T_RECOVERY_R,
    P_THETA_REF,
    P_WEIGHT_MOMENT,
    P_WEIGHTS,
    PASSIVE_LOCKED,
    PASSIVE_SERVO,
    SOFT_SIGNS,
    STOPS_SPRING_DAMPER,
)
from foldfin.model.scenario import STROKE_TOLERANCE

PARTS_PER_FIN = 3
"""Hinge base (part 0), upper panel (1), lower panel (2)."""

# --- columns of the Morison strip cache (one row per strip, SI units) ----------------------
S_VN, S_G0, S_G1, S_G2, S_G3, S_G4, S_H, S_NX, S_NY, S_MU, S_DRAG = range(11)
"""Normal velocity relative to the water (m/s); g = d v_n / d nu (m/s per unit of nu);
velocity-product part h of the normal acceleration (m/s^2); normal (x, y); added mass mu (kg);
drag force (N)."""
N_STRIP_VALUES = S_DRAG + 1
N_STRIPS = 2 * PARTS_PER_FIN * MAX_GAUSS
"""Rows of the strip cache: every strip of every part of both fins at the most Gauss points."""

# --- the work space W of rhs / evaluate / assemble: a tuple of arrays ------------------------
(WORK_M, WORK_F, WORK_NUDOT, WORK_M_RIGID, WORK_C_RIGID, WORK_SIN_Q, WORK_COS_Q,
 WORK_STRIPS) = range(8)
"""Positions in W: ``M`` (N_NU x N_NU) and ``f`` (N_NU) of ``M nu' = f``, the solution
``nu'`` (N_NU), the fins' rigid mass matrix and velocity-product vector, the sines and cosines
of the fin coordinates (N_Q_FIN), the strip cache."""


def new_work() -> tuple[np.ndarray, ...]:
    """The work space W of :func:`rhs`, :func:`evaluate` and :func:`assemble`: scratch float64
    arrays (contents in SI units, meaningless between calls), allocated once per run so that
    the right-hand side allocates nothing."""
    return (np.zeros((N_NU, N_NU)), np.zeros(N_NU), np.zeros(N_NU), np.zeros((N_NU, N_NU)),
            np.zeros(N_NU), np.zeros(N_Q_FIN), np.zeros(N_Q_FIN),
            np.zeros((N_STRIPS, N_STRIP_VALUES)))


@njit(cache=True, inline="always")
def current_at(P, x, y):
    """The water current (u_x, u_y) (m/s, inertial frame) at the inertial point (x, y) (m),
    from the ``P_CURRENT_*`` slots."""
    return water_velocity(x, y, int(P[P_CURRENT_KIND]), P[P_CURRENT_SPEED], P[P_CURRENT_EX],
                          P[P_CURRENT_EY], P[P_CURRENT_GRADIENT], P[P_CURRENT_CX],
                          P[P_CURRENT_CY], P[P_CURRENT_WIDTH], P[P_CURRENT_CIRCULATION],
                          P[P_CURRENT_CORE])


@njit(cache=True, inline="always")
def current_in_body(y, P, px, py, c, s):
    """The current (m/s) at the body-frame point (px, py) (m), resolved in the body frame;
    ``c``, ``s``: cosine and sine of the heading psi."""
    ux, uy = current_at(P, y[I_X] + c * px - s * py, y[I_Y] + s * px + c * py)
    return c * ux + s * uy, c * uy - s * ux


@njit(cache=True, inline="always")
def morison_pass(y, P, sin_q, cos_q, M, f, strips, keep):
    """Add every strip's Morison force of every fin part (Eqs. 1-4, 13) to ``M nu' = f``.

    ``sin_q``, ``cos_q``: sines and cosines of the fin coordinates ``y[I_Q_FIN:I_NU]``.

    The strip forces' generalised forces (N, N m) go to ``f`` and their added mass (kg, kg m,
    kg m^2) to ``M``. In a current, each strip's drag reads its normal velocity relative to
    the water at the strip's centre (stored as ``S_VN``); its added-mass force keeps the
    strip's own acceleration (docs/model.md, "Currents"). With ``keep`` true, each strip's
    kinematics and coefficients are also stored in the rows of ``strips`` (columns ``S_*``,
    SI units), for :func:`morison_outputs`.
    """
    full = int(P[P_COUPLING]) == COUPLING_FULL
    n_g = int(P[P_N_GAUSS])
    rho, c_a, c_d = P[P_RHO], P[P_C_INERTIA], P[P_C_DRAG]
    vx, vy, wz = y[I_V_X], y[I_V_Y], y[I_OMEGA_Z]
    span = P[G_L]
    hinge_len = P[G_L0] + span
    flowing = int(P[P_CURRENT_KIND]) != CURRENT_NONE
    c_psi, s_psi = math.cos(y[I_PSI]), math.sin(y[I_PSI])
    for fin in range(2):
        sy = P[G_B1] if fin == 0 else -P[G_B1]
        i_th = I_THETA_L + FIN_STRIDE * fin  # state slot of theta_K
        j_th = J_THETA_L_DOT + FIN_STRIDE * fin  # its row of M
        q_th = i_th - I_Q_FIN  # index of theta_K in q_f
        sin_th, cos_th = sin_q[q_th], cos_q[q_th]
        thd = y[i_th + DOT_OFFSET]
        for part in range(PARTS_PER_FIN):
            if part > 0:
                sin_ga, cos_ga = sin_q[q_th + part], cos_q[q_th + part]
                gad = y[i_th + part + DOT_OFFSET]
            else:  # the hinge base does not fold
                sin_ga, cos_ga, gad = 0.0, 1.0, 0.0
            length = hinge_len if part == 0 else span
            for i in range(n_g):
                ell = P[P_NODES + i] * length
                dl = P[P_WEIGHTS + i] * length
                # the generated kinematics of this part, called directly (not through a
                # dispatching helper, whose array argument would cost a reference count)
                if fin == 0:
                    if part == 0:
                        strip = gen.strip_L0(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad,
                                             vx, vy, wz, P)
                    elif part == 1:
                        strip = gen.strip_L1(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad,
                                             vx, vy, wz, P)
                    else:
                        strip = gen.strip_L2(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad,
                                             vx, vy, wz, P)
                elif part == 0:
                    strip = gen.strip_R0(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad, vx, vy,
                                         wz, P)
                elif part == 1:
                    strip = gen.strip_R1(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad, vx, vy,
                                         wz, P)
                else:
                    strip = gen.strip_R2(ell, sin_th, cos_th, sin_ga, cos_ga, thd, gad, vx, vy,
                                         wz, P)
                vn, g0, g1, g2, g3, g4, h, nx, ny, nz = strip
                if part == 0:
                    width = P[G_BH]
                else:
                    width = P[G_DS] + ell * (P[G_DP] - P[G_DS]) / span
                if flowing:  # the strip centre: shaft + radius u - chord offset n_H
                    radius = ell if part == 0 else P[G_L0] + ell
                    half = 0.0 if part == 0 else (0.5 if part == 1 else -0.5) * width * sin_ga
                    ubx, uby = current_in_body(y, P, P[G_A1] - radius * cos_th - half * sin_th,
                                               sy - radius * sin_th + half * cos_th, c_psi,
                                               s_psi)
                    vn = vn - (nx * ubx + ny * uby)
                mu, delta = strip_coefficients(width, dl, rho, c_a, c_d)
                drag = strip_drag(vn, delta)
                if keep:
                    row = strips[(PARTS_PER_FIN * fin + part) * n_g + i]
                    row[S_VN] = vn
                    row[S_G0] = g0
                    row[S_G1] = g1
                    row[S_G2] = g2
                    row[S_G3] = g3
                    row[S_G4] = g4
                    row[S_H] = h
                    row[S_NX] = nx
                    row[S_NY] = ny
                    row[S_MU] = mu
                    row[S_DRAG] = drag
                # projection of the strip force on the body rows
                if full:
                    b0, b1, b2 = g0, g1, g2
                else:  # applied at the shaft (Eq. 12)
                    b0, b1, b2 = nx, ny, P[G_A1] * ny - sy * nx
                base = drag - mu * h
                cols = (J_V_X, J_V_Y, J_OMEGA_Z, j_th, j_th + part)
                accel = (g0, g1, g2, g3, g4)
                proj = (b0, b1, b2, g3, g4)
                n = 5 if part > 0 else 4
                for r in range(n):
                    f[cols[r]] += proj[r] * base
                    for c in range(n):
                        M[cols[r], cols[c]] += mu * proj[r] * accel[c]


@njit(cache=True, inline="always")
def morison_outputs(P, sin_q, cos_q, strips, nudot, out):
    """The Morison channels from the strips stored by :func:`morison_pass` and the solved
    accelerations ``nudot`` (Eqs. 13, A11); ``sin_q``, ``cos_q`` as for :func:`morison_pass`.

    Adds each fin's thrust T_K (N) to ``out[O_THRUST_L + K]``, the power the fins give the
    fluid (A11 integrand, W) to ``out[O_POWER_MECH]`` and each part's drag power (W, never
    positive) to ``out[O_DRAG_POWER_HL + 3K + part]``.
    """
    n_g = int(P[P_N_GAUSS])
    for fin in range(2):
        q_th = I_THETA_L + FIN_STRIDE * fin - I_Q_FIN
        sin_th, cos_th = sin_q[q_th], cos_q[q_th]
        j_th = J_THETA_L_DOT + FIN_STRIDE * fin
        for part in range(PARTS_PER_FIN):
            for i in range(n_g):
                row = strips[(PARTS_PER_FIN * fin + part) * n_g + i]
                an = (row[S_G0] * nudot[J_V_X] + row[S_G1] * nudot[J_V_Y]
                      + row[S_G2] * nudot[J_OMEGA_Z] + row[S_G3] * nudot[j_th] + row[S_H])
                if part > 0:
                    an += row[S_G4] * nudot[j_th + part]
                force = row[S_DRAG] - row[S_MU] * an
                # component along the hinge normal n_H = (sin th, -cos th, 0)
                out[O_THRUST_L + fin] += force * (row[S_NX] * sin_th - row[S_NY] * cos_th)
                out[O_POWER_MECH] -= force * row[S_VN]
                out[O_DRAG_POWER_HL + PARTS_PER_FIN * fin + part] += row[S_DRAG] * row[S_VN]


@njit(cache=True, inline="always")
def drive_torques(t, y, P, D):
    """(tau_L, tau_R, stop_L, stop_R) of :func:`hinge_drive` at the state ``y``."""
    return hinge_drive(t, y[I_THETA_L], y[I_THETA_R], y[I_THETA_L_DOT], y[I_THETA_R_DOT], P, D)


@njit(cache=True, inline="always")
def hinge_drive(t, th_l, th_r, thd_l, thd_r, P, D):
    """(tau_L, tau_R, stop_L, stop_R): motor torques (Eqs. 16-17, passive fin) and hinge-stop
    torques, N m, at the hinge angles ``th_l``, ``th_r`` (rad) and rates ``thd_l``, ``thd_r``
    (rad/s). Locked passive fins get 0 here; their torque is a constraint force.

    Each fin has its own Eq. 16 timing and peaks (``P_T_RECOVERY`` ... for the left,
    ``P_T_RECOVERY_R`` ... for the right; equal open loop), the phase counts from
    ``P_STROKE_START``, and each fin's Eq. 17 torque is scaled by its amplitude
    (``P_AMPLITUDE_L``, ``P_AMPLITUDE_R``; 1 open loop): docs/model.md, "Actuation a
    controller can set"."""
    phase_t = t - P[P_STROKE_START]  # t itself open loop (stroke_start = 0)
    tau = stroke_torque(phase_t, P[P_PERIOD], P[P_T_RECOVERY], P[P_T_POWER],
                        P[P_PEAK_RECOVERY], P[P_PEAK_POWER])
    tau_right = stroke_torque(phase_t, P[P_PERIOD], P[P_T_RECOVERY_R], P[P_T_POWER_R],
                              P[P_PEAK_RECOVERY_R], P[P_PEAK_POWER_R])
    th_ref = P[P_THETA_REF]
    if int(P[P_MODULATION_ERROR]) == MODULATION_CYCLE_AVERAGE:
        e_l, e_r = D[D_ERR_L], D[D_ERR_R]
    else:
        e_l, e_r = th_l + th_ref, th_r - th_ref
    k, s = P[P_K_DELTA], P[P_MODULATION_SIGN]
    mode = int(P[P_MODE])
    servo = int(P[P_PASSIVE_FIN]) == PASSIVE_SERVO
    # each fin's Eq. 17 torque scaled by its amplitude (exactly itself at amplitude 1)
    tau_l = P[P_AMPLITUDE_L] * modulated_torque(tau, e_l, k, s, -1.0)
    tau_r = P[P_AMPLITUDE_R] * modulated_torque(tau_right, e_r, k, s, 1.0)
    if mode == MODE_TURN_LEFT:  # right fin driven, left fin passive
        tau_l = servo_torque(th_l, thd_l, -th_ref, P[P_SERVO_KP], P[P_SERVO_KD]) if servo \
            else 0.0
    elif mode == MODE_TURN_RIGHT:
        tau_r = servo_torque(th_r, thd_r, th_ref, P[P_SERVO_KP], P[P_SERVO_KD]) if servo \
            else 0.0
    stop_l = 0.0
    stop_r = 0.0
    if int(P[P_HINGE_STOPS]) == STOPS_SPRING_DAMPER:
        m = P[P_STOP_MARGIN]
        stop_l = hinge_stop_torque(th_l, thd_l, -math.pi + m, -m, P[P_STOP_STIFFNESS],
                                   P[P_STOP_DAMPING], P[P_STOP_DAMPING_DEPTH])
        stop_r = hinge_stop_torque(th_r, thd_r, m, math.pi - m, P[P_STOP_STIFFNESS],
                                   P[P_STOP_DAMPING], P[P_STOP_DAMPING_DEPTH])
    return tau_l, tau_r, stop_l, stop_r


@njit(cache=True, inline="always")
def locked_fin(P):
    """Index in nu (row of M) of the hinge rate held by a locked passive fin
    (``J_THETA_L_DOT`` or ``J_THETA_R_DOT``), or -1."""
    if int(P[P_PASSIVE_FIN]) != PASSIVE_LOCKED:
        return -1
    mode = int(P[P_MODE])
    if mode == MODE_TURN_LEFT:
        return J_THETA_L_DOT
    if mode == MODE_TURN_RIGHT:
        return J_THETA_R_DOT
    return -1


@njit(cache=True, inline="always")
def body_terms(y, P, M, f):
    """Add the body's own rows of ``M nu' = f`` (the Kirchhoff form of Eq. 11: rigid body in
    nu, added mass in nu_r = nu - nu_c, Fossen 2021, Eq. 10.3 with Property 8.1) and its fluid
    load (Eqs. 12, 14) to ``M`` and ``f``, which must hold zeros in those entries."""
    vx, vy, wz = y[I_V_X], y[I_V_Y], y[I_OMEGA_Z]
    flowing = int(P[P_CURRENT_KIND]) != CURRENT_NONE
    cx, cy = 0.0, 0.0  # nu_c: the current at the body origin, body frame (m/s)
    if flowing:
        cx, cy = current_in_body(y, P, 0.0, 0.0, math.cos(y[I_PSI]), math.sin(y[I_PSI]))
    vrx, vry = vx - cx, vy - cy  # nu_r = nu - nu_c (exactly nu in still water)
    mxx = P[P_M_BODY] + P[P_ADDED_MASS_X]
    myy = P[P_M_BODY] + P[P_ADDED_MASS_Y]
    M[J_V_X, J_V_X] = mxx
    M[J_V_Y, J_V_Y] = myy
    M[J_OMEGA_Z, J_OMEGA_Z] = P[P_J_BODY] + P[P_ADDED_INERTIA_Z]
    f[J_V_X] = myy * vy * wz
    f[J_V_Y] = -mxx * vx * wz
    f[J_OMEGA_Z] = (P[P_ADDED_MASS_X] - P[P_ADDED_MASS_Y]) * vrx * vry
    if flowing:  # M_A d(nu_c)/dt with d(nu_c)/dt = (omega_z c_y, -omega_z c_x), and the
        # added Coriolis terms in nu_r rather than nu
        dm = P[P_ADDED_MASS_X] - P[P_ADDED_MASS_Y]
        f[J_V_X] += dm * wz * cy
        f[J_V_Y] += dm * wz * cx
    fx, fy, mz = body_fluid_forces(vrx, vry, wz, P[P_RHO], P[P_AREA], P[P_C_DRAG_BODY],
                                   P[P_C_LIFT_BODY], P[P_C_MOMENT_BODY],
                                   int(P[P_BODY_DRAG]) == BODY_DRAG_PRINTED)
    f[J_V_X] += fx
    f[J_V_Y] += fy
    f[J_OMEGA_Z] += mz


@njit(cache=True, inline="always")
def hinge_terms(t, y, P, D, f):
    """Add the drive, the actuator damping b_M and the hinge stops to the hinge rows of ``f``
    (and, with the paper's coupling, their reaction to the yaw row). Returns (tau_L, tau_R)
    (N m)."""
    tau_l, tau_r, stop_l, stop_r = drive_torques(t, y, P, D)
    f[J_THETA_L_DOT] += tau_l + stop_l - P[P_MOTOR_DAMPING] * y[I_THETA_L_DOT]
    f[J_THETA_R_DOT] += tau_r + stop_r - P[P_MOTOR_DAMPING] * y[I_THETA_R_DOT]
    if int(P[P_COUPLING]) != COUPLING_FULL:  # the body feels the motor (and stop) reactions
        f[J_OMEGA_Z] -= tau_l + tau_r + stop_l + stop_r
    return tau_l, tau_r


@njit(cache=True, inline="always")
def rubber_joint(y, P, fin, k):
    """The torque (N m) of the rubber joint (Eq. 7, Table I) of panel ``k`` (0 upper, 1 lower)
    of fin ``fin`` (0 left, 1 right) at the state ``y``."""
    i = I_GAMMA_L1 + FIN_STRIDE * fin + k
    soft = P[P_SOFT_SIGN] * SOFT_SIGNS[fin, k]
    return joint_torque(y[i], y[i + DOT_OFFSET], soft, P[P_K_SOFT], P[P_K_STIFF],
                        P[P_JOINT_DAMPING], P[P_REST_ANGLE])


@njit(cache=True, inline="always")
def lock_fin(P, M):
    """Replace a locked passive fin's column of ``M`` by minus its torque's input column, so
    that the solution's entry there is that torque and the fin's acceleration is zero."""
    j = locked_fin(P)
    if j >= 0:
        for r in range(M.shape[0]):
            M[r, j] = 0.0
        M[j, j] = -1.0
        if int(P[P_COUPLING]) != COUPLING_FULL:
            M[J_OMEGA_Z, j] = 1.0


@njit(cache=True)
def assemble(t, y, P, D, M, f, W, keep):
    """Fill ``M`` (N_NU x N_NU, kg / kg m / kg m^2) and ``f`` (N_NU, N / N m) of ``M nu' = f``.

    ``W`` is the work space of :func:`new_work` (its ``M`` and ``f`` may be the ones filled);
    ``keep`` also stores the Morison strips in it (for :func:`evaluate`). Returns
    (tau_L, tau_R) (N m). A locked passive fin's column of ``M`` is replaced by minus its
    torque's input column (:func:`lock_fin`).
    """
    mr = W[WORK_M_RIGID]
    cr = W[WORK_C_RIGID]
    sin_q = W[WORK_SIN_Q]
    cos_q = W[WORK_COS_Q]
    M[:, :] = 0.0
    f[:] = 0.0
    for i in range(N_Q_FIN):  # once per call; every kernel below reads them
        sin_q[i] = math.sin(y[I_Q_FIN + i])
        cos_q[i] = math.cos(y[I_Q_FIN + i])
    nu = y[I_NU:I_NU + N_NU]
    full = int(P[P_COUPLING]) == COUPLING_FULL
    body_terms(y, P, M, f)
    # rigid-body inertia of the fins (Eqs. 5-10)
    gen.rigid_mass(sin_q, cos_q, P, mr)
    gen.rigid_bias(sin_q, cos_q, nu, P, cr)
    first = 0 if full else N_BODY  # the paper's coupling: fin rows only
    for i in range(first, N_NU):
        f[i] -= cr[i]
        for j in range(N_NU):
            M[i, j] += mr[i, j]
    morison_pass(y, P, sin_q, cos_q, M, f, W[WORK_STRIPS], keep)
    tau_l, tau_r = hinge_terms(t, y, P, D, f)
    # joints and weight-buoyancy (Eq. 7)
    for fin in range(2):
        for k in range(2):
            i = I_GAMMA_L1 + FIN_STRIDE * fin + k
            j = J_GAMMA_L1_DOT + FIN_STRIDE * fin + k
            f[j] += rubber_joint(y, P, fin, k)
            f[j] += buoyancy_torque(y[i], k + 1, P[P_WEIGHT_MOMENT])
    lock_fin(P, M)
    return tau_l, tau_r


@njit(cache=True, inline="always")
def solve_in_place(A, b, x):
    """Solve ``A x = b`` (n x n: the planar N_NU, the six-DOF robot's 12) by Gaussian
    elimination with partial pivoting into ``x``; ``A`` and ``b`` are overwritten (by the
    triangular factor and the reduced right side)."""
    n = A.shape[0]
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
            b[k], b[p] = b[p], b[k]
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            m = A[i, k] * inv
            if m != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= m * A[k, j]
                b[i] -= m * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= A[i, j] * x[j]
        x[i] = s / A[i, i]


@njit(cache=True)
def rhs(t, y, P, D, W, out):
    """dy/dt of the full state (slots of :mod:`foldfin.model.layout`), Eqs. 1-17.

    ``W``: the work space of :func:`new_work`, allocated once by the caller; nothing is
    allocated here.
    """
    M = W[WORK_M]
    f = W[WORK_F]
    nudot = W[WORK_NUDOT]
    assemble(t, y, P, D, M, f, W, np.bool_(False))  # not a literal: one specialisation
    solve_in_place(M, f, nudot)
    j = locked_fin(P)
    if j >= 0:
        nudot[j] = 0.0
    psi = y[I_PSI]
    c, s = math.cos(psi), math.sin(psi)
    out[I_X] = y[I_V_X] * c - y[I_V_Y] * s  # Eq. 15
    out[I_Y] = y[I_V_X] * s + y[I_V_Y] * c
    out[I_PSI] = y[I_OMEGA_Z]
    for i in range(N_Q_FIN):
        out[I_Q_FIN + i] = y[I_Q_FIN + DOT_OFFSET + i]
    for i in range(N_NU):
        out[I_NU + i] = nudot[i]
    out[I_MOD_INT_L] = y[I_THETA_L] + P[P_THETA_REF]
    out[I_MOD_INT_R] = y[I_THETA_R] - P[P_THETA_REF]


@njit(cache=True)
def evaluate(t, y, P, D, W, nudot, outputs):
    """Accelerations ``nudot`` (N_NU, SI) and the derived channels ``outputs``
    (``layout.OUTPUT_TABLE``, N_OUT); ``W`` the work space of :func:`new_work`."""
    M = W[WORK_M]
    f = W[WORK_F]
    tau_l, tau_r = assemble(t, y, P, D, M, f, W, np.bool_(True))
    solve_in_place(M, f, nudot)
    j = locked_fin(P)
    if j >= 0:
        if j == J_THETA_L_DOT:
            tau_l = nudot[j]
        else:
            tau_r = nudot[j]
        nudot[j] = 0.0
    outputs[:] = 0.0
    outputs[O_TAU_L] = tau_l
    outputs[O_TAU_R] = tau_r
    morison_outputs(P, W[WORK_SIN_Q], W[WORK_COS_Q], W[WORK_STRIPS], nudot, outputs)
    outputs[O_THRUST_X] = (outputs[O_THRUST_R] * math.sin(y[I_THETA_R])
                           + outputs[O_THRUST_L] * math.sin(y[I_THETA_L]))  # F_Tx (A9)
    outputs[O_POWER_IN] = tau_r * y[I_THETA_R_DOT] + tau_l * y[I_THETA_L_DOT]  # A10
    outputs[O_POWER_OUT] = outputs[O_THRUST_X] * y[I_V_X]  # A9
    cx, cy = 0.0, 0.0
    if int(P[P_CURRENT_KIND]) != CURRENT_NONE:
        cx, cy = current_in_body(y, P, 0.0, 0.0, math.cos(y[I_PSI]), math.sin(y[I_PSI]))
    vrx, vry = y[I_V_X] - cx, y[I_V_Y] - cy  # relative to the water
    fx, fy, mz = body_fluid_forces(vrx, vry, y[I_OMEGA_Z], P[P_RHO], P[P_AREA],
                                   P[P_C_DRAG_BODY], P[P_C_LIFT_BODY], P[P_C_MOMENT_BODY],
                                   int(P[P_BODY_DRAG]) == BODY_DRAG_PRINTED)
    outputs[O_DRAG_POWER_BODY] = fx * vrx + fy * vry + mz * y[I_OMEGA_Z]


@njit(cache=True)
def on_break(t, y, P, D):
    """At a cycle boundary: store each fin's mean direction error over the finished cycle
    (Eq. 17, ``modulation_error = "cycle-average"``, rad) and restart the integrals."""
    if t >= D[D_NEXT_CYCLE] - STROKE_TOLERANCE * P[P_PERIOD]:
        D[D_ERR_L] = y[I_MOD_INT_L] / P[P_PERIOD]
        D[D_ERR_R] = y[I_MOD_INT_R] / P[P_PERIOD]
        y[I_MOD_INT_L] = 0.0
        y[I_MOD_INT_R] = 0.0
        D[D_NEXT_CYCLE] += P[P_PERIOD]
