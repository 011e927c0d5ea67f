"""The robot in six degrees of freedom, compiled: the body, its slider and the two fins on tilted
shafts (docs/model.md, "Six degrees of freedom: the fins").

``M(q) nu' = f(q, nu, t)`` over the 12 generalised velocities ``nu = (u, v, w, p, q, r, q_f')``
of ``layout.SPATIAL_STATE_TABLE``:

* the body's rows of :mod:`foldfin.model.spatial.kinetics` (M_RB + M_A, C_RB + C_A, the hull's
  load, weight and buoyancy) in the velocity relative to the water, and the slider's share
  (:func:`foldfin.model.spatial.slider.slider_terms`);
* the fins' rigid-body inertia from the generated code
  (:mod:`foldfin.model.spatial.generated_fins`; the body rows with ``coupling = "full"``);
* Morison strips on every part with the full 3-D velocity relative to the water (their
  added mass in ``M``, never lagged);
* the drive, joints, actuator damping, stops and passive fin of the planar engine
  (:func:`foldfin.model.engine.hinge_drive`, :mod:`foldfin.model.kernels.joints`), and the
  panels' net weight at their centroids.

The directional angles and the slider are prescribed by their servos
(:func:`foldfin.model.spatial.slider.servo`); their commands sit in the parameter vector.

The parameter vector is the planar engine's ``P`` (:func:`foldfin.model.packing.pack`), then
the body's (:func:`foldfin.model.spatial.kinetics.pack`), then the robot's own slots
(``R_*``); :func:`pack_robot` builds it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.config.params import Config
from foldfin.model import engine
from foldfin.model.kernels.current import CURRENT_NONE
from foldfin.model.kernels.joints import joint_torque
from foldfin.model.kernels.morison import strip_coefficients, strip_drag
from foldfin.model.layout import (
    D_ERR_L,
    D_ERR_R,
    D_NEXT_CYCLE,
    DOT_OFFSET,
    G_A1,
    G_B1,
    G_BH,
    G_DP,
    G_DS,
    G_L,
    G_L0,
    G_MF,
    G_MH,
    I_MOD,
    I_OMEGA_Z,
    I_PSI,
    I_Q_FIN,
    I_V_X,
    I_V_Y,
    I_X,
    I_Y,
    K_BETA_L,
    K_MOD,
    K_NU,
    K_Q_FIN,
    K_QUATERNION,
    K_SLIDER,
    K_X,
    N_Q_FIN,
    N_SPATIAL_BODY,
    N_SPATIAL_NU,
    N_SPATIAL_OUT,
    N_SPATIAL_STATE,
    O_DRAG_POWER_BODY,
    O_DRAG_POWER_HL,
    O_POWER_IN,
    O_POWER_MECH,
    O_POWER_OUT,
    O_TAU_L,
    O_TAU_R,
    O_THRUST_L,
    O_THRUST_X,
    SPATIAL_OUTPUT_INDEX,
)
from foldfin.model.packing import (
    COUPLING_FULL,
    MAX_GAUSS,
    MODE_TURN_LEFT,
    MODE_TURN_RIGHT,
    N_P,
    P_C_DRAG,
    P_C_INERTIA,
    P_COUPLING,
    P_CURRENT_KIND,
    P_JOINT_DAMPING,
    P_K_SOFT,
    P_K_STIFF,
    P_MODE,
    P_MOTOR_DAMPING,
    P_N_GAUSS,
    P_NODES,
    P_PASSIVE_FIN,
    P_PERIOD,
    P_REST_ANGLE,
    P_RHO,
    P_SOFT_SIGN,
    P_THETA_REF,
    P_WEIGHTS,
    PASSIVE_LOCKED,
    SOFT_SIGNS,
    pack,
)
from foldfin.model.scenario import STROKE_TOLERANCE, initial_discrete, initial_state
from foldfin.model.spatial import generated_fins as gen
from foldfin.model.spatial import kinetics
from foldfin.model.spatial.added_mass import added_mass_coriolis_load, row_dot
from foldfin.model.spatial.damping import hull_damping
from foldfin.model.spatial.kinematics import quaternion_rate, rotation, rotation_euler_angles
from foldfin.model.spatial.restoring import restoring
from foldfin.model.spatial.rigid_body import rigid_body_coriolis, rigid_body_coriolis_load
from foldfin.model.spatial.slider import (
    N_SLIDER,
    S_BANDWIDTH,
    S_MASS,
    S_SPEED,
    S_TRAVEL,
    pack_slider,
    servo,
    slider_terms,
)

OFF_BODY = N_P
"""Offset of the body's parameters (:data:`foldfin.model.spatial.kinetics.N_PARAMS`)."""
OFF_ROBOT = OFF_BODY + kinetics.N_PARAMS
"""Offset of the robot's own slots."""
R_SLIDER = OFF_ROBOT
"""The slider's parameters (:data:`foldfin.model.spatial.slider.N_SLIDER`)."""
(R_TILT_LIMIT, R_TILT_BANDWIDTH, R_TILT_SPEED, R_TILT_CMD_L, R_TILT_CMD_R, R_SLIDER_CMD,
 R_PANEL_WEIGHT) = range(R_SLIDER + N_SLIDER, R_SLIDER + N_SLIDER + 7)
"""The shafts' servo (limit rad, bandwidth rad/s, speed rad/s), the commands of the two shafts
(rad) and of the slider (m), and a panel's net weight m_BG g (N)."""
N_ROBOT_PARAMS = R_PANEL_WEIGHT + 1

PARTS_PER_FIN = 3
N_STRIPS = 2 * PARTS_PER_FIN * MAX_GAUSS
J_THETA = N_SPATIAL_BODY
"""Row of theta_L' in ``M nu' = f`` (theta_R' is ``J_THETA + 3``)."""
I_ROLL = SPATIAL_OUTPUT_INDEX["roll"]
I_PITCH = SPATIAL_OUTPUT_INDEX["pitch"]
I_DEPTH = SPATIAL_OUTPUT_INDEX["depth"]
I_THRUST_Z = SPATIAL_OUTPUT_INDEX["thrust_z"]
S_VN, S_G, S_GB, S_H, S_R = 0, 1, 9, 10, 11
"""Offsets in a generated strip function's values (``spatial.derivation.STRIP_OUTPUTS``):
v_n, g (8), g_beta, h, the centre (3), each at ell = 0; ``+ S_SLOPE`` their slopes in ell."""
S_SLOPE = 14
S_NORMAL = 2 * S_SLOPE
"""Offset of the unit normal (3)."""
N_STRIP_OUT = S_NORMAL + 3
C_N, C_VN, C_G, C_MU, C_DRAG, C_H, C_GB = 0, 3, 4, 12, 13, 14, 15
"""Columns of a stored strip: its normal (3), v_n relative to the water (m/s), g (8), mu (kg),
the drag (N), h (m/s^2), g_beta (m/rad)."""
N_STRIP_VALUES = 16
A_R, A_R_TH, A_R_GA, A_R_BE, A_AXIS_GA, A_INERTIA, A_ACCEL, A_SPIN = 0, 3, 6, 9, 12, 15, 21, 24
"""Offsets in a generated part function's values (``spatial.derivation.PART_OUTPUTS``): the
mass point (3), its partial velocities in theta, gamma and beta (3 each), the hinge axis (3),
the inertia tensor (6: xx, yy, zz, xy, xz, yz), the relative motion's velocity-product
accelerations, linear and angular (3 each)."""
N_PART_OUT = A_SPIN + 3
WORK_M, WORK_F, WORK_NUDOT, WORK_PARTS, WORK_TWIST, WORK_SIN_Q, WORK_COS_Q, WORK_STRIPS, \
    WORK_BETA, WORK_ROW, WORK_STRIP = range(11)
"""The work space's arrays: M, f, nu', the six parts' generated values, a part's partial
twists and their momenta, the sines and cosines of q_f, the stored strips, the shafts' (sin,
cos, rate, acceleration), a part's strip sums (its projection at ell = 0 and its slope, the
sums of mu g and of mu ell g over its strips) and a part's strip values."""


def pack_robot(config: Config) -> np.ndarray:
    """The robot's parameter vector (:data:`N_ROBOT_PARAMS`, SI units) of ``config``."""
    b3 = config.body3d
    params = np.zeros(N_ROBOT_PARAMS)
    params[:N_P] = pack(config)
    body = kinetics.pack(config)
    panel_weight = config.net_panel_mass * config.fluid.gravity
    body[kinetics.P_BUOYANCY] += 4.0 * panel_weight  # the hull carries the panels' net weight
    params[OFF_BODY:OFF_ROBOT] = body
    params[R_SLIDER:R_SLIDER + N_SLIDER] = pack_slider(config)
    params[R_TILT_LIMIT] = b3.tilt_limit
    params[R_TILT_BANDWIDTH] = b3.tilt_bandwidth
    params[R_TILT_SPEED] = b3.tilt_speed
    params[R_TILT_CMD_L] = b3.tilt_left
    params[R_TILT_CMD_R] = b3.tilt_right
    params[R_PANEL_WEIGHT] = panel_weight
    return params


def start_state(config: Config) -> np.ndarray:
    """The robot's state (30) at the start of a run: the planar start (pose, fins), level and
    at rest at ``body3d.start_depth`` below the surface, the shafts at their fixed angles,
    the slider centred."""
    planar = initial_state(config)
    y = np.zeros(N_SPATIAL_STATE)
    y[K_X] = planar[I_X]
    y[K_X + 1] = planar[I_Y]
    y[K_X + 2] = -config.body3d.start_depth
    half = 0.5 * planar[I_PSI]
    y[K_QUATERNION] = math.cos(half)  # the planar heading about z
    y[K_QUATERNION + 3] = math.sin(half)
    y[K_Q_FIN:K_Q_FIN + N_Q_FIN] = planar[I_Q_FIN:I_Q_FIN + N_Q_FIN]
    y[K_NU] = planar[I_V_X]
    y[K_NU + 1] = planar[I_V_Y]
    y[K_NU + 5] = planar[I_OMEGA_Z]
    y[K_NU + N_SPATIAL_BODY:K_NU + N_SPATIAL_NU] = planar[I_Q_FIN + DOT_OFFSET:
                                                          I_Q_FIN + DOT_OFFSET + N_Q_FIN]
    y[K_MOD:K_MOD + 2] = planar[I_MOD:I_MOD + 2]
    y[K_BETA_L] = config.body3d.tilt_left
    y[K_BETA_L + 1] = config.body3d.tilt_right
    return y


def new_work() -> tuple[np.ndarray, ...]:
    """The work space of :func:`rhs` and :func:`evaluate` (scratch, SI units)."""
    n = N_SPATIAL_NU
    return (np.zeros((n, n)), np.zeros(n), np.zeros(n),
            np.zeros((2 * PARTS_PER_FIN, N_PART_OUT)), np.zeros((2, 3, 6)),
            np.zeros(N_Q_FIN), np.zeros(N_Q_FIN),
            np.zeros((N_STRIPS, N_STRIP_VALUES)), np.zeros((4, 2)), np.zeros((4, 8)),
            np.zeros(N_STRIP_OUT))


@njit(cache=True, inline="always")
def prescribed(y, P):
    """(beta_L', beta_L'', beta_R', beta_R'', x_s', x_s''): the shafts' and the slider's
    servo rates (rad/s, m/s) and accelerations at the state ``y``."""
    lim, bw, sp = P[R_TILT_LIMIT], P[R_TILT_BANDWIDTH], P[R_TILT_SPEED]
    bd_l, bdd_l = servo(y[K_BETA_L], P[R_TILT_CMD_L], lim, bw, sp)
    bd_r, bdd_r = servo(y[K_BETA_L + 1], P[R_TILT_CMD_R], lim, bw, sp)
    xd, xdd = servo(y[K_SLIDER], P[R_SLIDER_CMD], P[R_SLIDER + S_TRAVEL],
                    P[R_SLIDER + S_BANDWIDTH], P[R_SLIDER + S_SPEED])
    return bd_l, bdd_l, bd_r, bdd_r, xd, xdd


@njit(cache=True, inline="always")
def water_in_body(P, y, rot, r):
    """The current at the body-frame point ``r`` (m), resolved in the body frame (m/s)."""
    px = y[K_X] + rot[0, 0] * r[0] + rot[0, 1] * r[1] + rot[0, 2] * r[2]
    py = y[K_X + 1] + rot[1, 0] * r[0] + rot[1, 1] * r[1] + rot[1, 2] * r[2]
    ux, uy = engine.current_at(P, px, py)
    return (rot[0, 0] * ux + rot[1, 0] * uy, rot[0, 1] * ux + rot[1, 1] * uy,
            rot[0, 2] * ux + rot[1, 2] * uy)


@njit(cache=True, inline="always")
def strip(fin, part, sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, nu, P):
    """The generated strip kinematics of part ``part`` of fin ``fin`` (0 left, 1 right):
    every quantity at ell = 0 and its slope in ell (``S_*``), then the normal."""
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    if fin == 0:
        if part == 0:
            return gen.strip_L0(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed,
                                u, v, w, p, q, r, P)
        if part == 1:
            return gen.strip_L1(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed,
                                u, v, w, p, q, r, P)
        return gen.strip_L2(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, u,
                            v, w, p, q, r, P)
    if part == 0:
        return gen.strip_R0(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, u,
                            v, w, p, q, r, P)
    if part == 1:
        return gen.strip_R1(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, u,
                            v, w, p, q, r, P)
    return gen.strip_R2(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, u, v,
                        w, p, q, r, P)


@njit(cache=True, inline="always")
def part(fin, part, sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P):
    """The generated Newton-Euler kinematics of part ``part`` (0 hinge base, 1, 2 panels) of
    fin ``fin`` (0 left, 1 right) (``A_*``)."""
    if fin == 0:
        if part == 0:
            return gen.part_L0(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)
        if part == 1:
            return gen.part_L1(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)
        return gen.part_L2(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)
    if part == 0:
        return gen.part_R0(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)
    if part == 1:
        return gen.part_R1(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)
    return gen.part_R2(sin_th, cos_th, sin_ga, cos_ga, sin_be, cos_be, thd, gad, bed, P)


@njit(cache=True, inline="always")
def cross(a0, a1, a2, b0, b1, b2):
    """a x b of two 3-vectors given by their components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always")
def fin_inertia(sin_q, cos_q, sin_b, cos_b, nu, bd, bdd, P, M, f, first, parts, twist):
    """The fins' rigid-body inertia, Newton-Euler from the generated part kinematics: adds
    ``M_f`` to ``M`` and ``-(c_f + M_beta beta'')`` to ``f`` on the rows from ``first`` on
    (0: all, ``N_SPATIAL_BODY``: the fin rows), every column; stores the parts' values in
    ``parts`` (6 x ``N_PART_OUT``); ``twist`` (2 x 3 x 6) is scratch.

    Each part of mass ``m`` and body-frame inertia ``I`` at its point ``r`` moves with the
    partial twists ``(v_k, w_k)`` of its coordinates (theta, gamma, beta) and of the body's
    velocities (``(e_i, 0)`` and ``(e_i x r, e_i)``). The velocity products of its inertial
    accelerations, ``a = acc + 2 omega x r' + omega x v + omega x (omega x r)`` and
    ``alpha = spin + omega x omega_rel``, give the force ``F = m a`` and the moment
    ``N = I alpha + Omega x I Omega`` about ``r``; Kane's equations then read
    ``M_kl = m v_k . v_l + w_k . I w_l`` and ``c_k = v_k . F + w_k . N`` (docs/model.md)."""
    lin, mom = twist[0], twist[1]
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    body = first == 0
    for fin in range(2):
        j_th = J_THETA + PARTS_PER_FIN * fin
        q_th = PARTS_PER_FIN * fin
        thd, bed = nu[j_th], bd[fin]
        for k_part in range(PARTS_PER_FIN):
            if k_part > 0:
                sin_ga, cos_ga = sin_q[q_th + k_part], cos_q[q_th + k_part]
                gad = nu[j_th + k_part]
            else:
                sin_ga, cos_ga, gad = 0.0, 1.0, 0.0
            values = part(fin, k_part, sin_q[q_th], cos_q[q_th], sin_ga, cos_ga, sin_b[fin],
                          cos_b[fin], thd, gad, bed, P)
            ip = PARTS_PER_FIN * fin + k_part  # the part's row, indexed (not a view)
            for k in range(N_PART_OUT):  # into memory once (a tuple indexed by a variable
                parts[ip, k] = values[k]          # would be spilled at every access)
            m = P[G_MH] if k_part == 0 else P[G_MF]
            rx, ry, rz = parts[ip, A_R], parts[ip, A_R + 1], parts[ip, A_R + 2]
            ixx, iyy, izz = (parts[ip, A_INERTIA], parts[ip, A_INERTIA + 1],
                             parts[ip, A_INERTIA + 2])
            ixy, ixz, iyz = (parts[ip, A_INERTIA + 3], parts[ip, A_INERTIA + 4],
                             parts[ip, A_INERTIA + 5])
            # partial twists of theta, gamma, beta (rows of lin: v_k then w_k) and momenta
            for i in range(3):
                lin[0, i] = parts[ip, A_R_TH + i]
                lin[1, i] = parts[ip, A_R_GA + i]
                lin[2, i] = parts[ip, A_R_BE + i]
                lin[1, 3 + i] = parts[ip, A_AXIS_GA + i]
            lin[0, 3], lin[0, 4], lin[0, 5] = sin_b[fin], 0.0, cos_b[fin]  # R_beta e_z
            lin[2, 3], lin[2, 4], lin[2, 5] = 0.0, 1.0, 0.0  # e_y
            for k in range(3):
                wx, wy, wz = lin[k, 3], lin[k, 4], lin[k, 5]
                mom[k, 0], mom[k, 1], mom[k, 2] = m * lin[k, 0], m * lin[k, 1], m * lin[k, 2]
                mom[k, 3] = ixx * wx + ixy * wy + ixz * wz
                mom[k, 4] = ixy * wx + iyy * wy + iyz * wz
                mom[k, 5] = ixz * wx + iyz * wy + izz * wz
            # velocity products: F = m a and N = I alpha + Omega x I Omega about r
            vrx = lin[0, 0] * thd + lin[1, 0] * gad + lin[2, 0] * bed  # r' relative to the body
            vry = lin[0, 1] * thd + lin[1, 1] * gad + lin[2, 1] * bed
            vrz = lin[0, 2] * thd + lin[1, 2] * gad + lin[2, 2] * bed
            orx = lin[0, 3] * thd + lin[1, 3] * gad  # omega_rel
            ory = lin[0, 4] * thd + lin[1, 4] * gad + bed
            orz = lin[0, 5] * thd + lin[1, 5] * gad
            c1 = cross(p, q, r, vrx, vry, vrz)
            c2 = cross(p, q, r, u, v, w)
            c3 = cross(p, q, r, rx, ry, rz)
            c4 = cross(p, q, r, c3[0], c3[1], c3[2])
            fx = m * (parts[ip, A_ACCEL] + 2.0 * c1[0] + c2[0] + c4[0])
            fy = m * (parts[ip, A_ACCEL + 1] + 2.0 * c1[1] + c2[1] + c4[1])
            fz = m * (parts[ip, A_ACCEL + 2] + 2.0 * c1[2] + c2[2] + c4[2])
            c5 = cross(p, q, r, orx, ory, orz)
            ax = parts[ip, A_SPIN] + c5[0]
            ay = parts[ip, A_SPIN + 1] + c5[1]
            az = parts[ip, A_SPIN + 2] + c5[2]
            ox, oy, oz = p + orx, q + ory, r + orz  # Omega
            hx = ixx * ox + ixy * oy + ixz * oz
            hy = ixy * ox + iyy * oy + iyz * oz
            hz = ixz * ox + iyz * oy + izz * oz
            c6 = cross(ox, oy, oz, hx, hy, hz)
            nx = ixx * ax + ixy * ay + ixz * az + c6[0]
            ny = ixy * ax + iyy * ay + iyz * az + c6[1]
            nz = ixz * ax + iyz * ay + izz * az + c6[2]
            n_cols = 2 if k_part > 0 else 1
            if body:
                t = cross(rx, ry, rz, fx, fy, fz)
                f[0] -= fx
                f[1] -= fy
                f[2] -= fz
                f[3] -= t[0] + nx
                f[4] -= t[1] + ny
                f[5] -= t[2] + nz
                rr = rx * rx + ry * ry + rz * rz
                M[0, 0] += m
                M[1, 1] += m
                M[2, 2] += m
                M[0, 4] += m * rz  # m (e_j x r)_i, j the angular column
                M[0, 5] -= m * ry
                M[1, 3] -= m * rz
                M[1, 5] += m * rx
                M[2, 3] += m * ry
                M[2, 4] -= m * rx
                for i in range(3):
                    for j in range(3):
                        M[3 + j, i] = M[i, 3 + j]
                M[3, 3] += ixx + m * (rr - rx * rx)
                M[4, 4] += iyy + m * (rr - ry * ry)
                M[5, 5] += izz + m * (rr - rz * rz)
                M[3, 4] += ixy - m * rx * ry
                M[3, 5] += ixz - m * rx * rz
                M[4, 5] += iyz - m * ry * rz
                M[4, 3] = M[3, 4]
                M[5, 3] = M[3, 5]
                M[5, 4] = M[4, 5]
                for k in (0, 1, 2):  # the fin columns and the beta'' column
                    if k == 1 and k_part == 0:
                        continue
                    t = cross(rx, ry, rz, mom[k, 0], mom[k, 1], mom[k, 2])
                    scale = bdd[fin] if k == 2 else 1.0
                    for i in range(3):
                        lin_i, ang_i = mom[k, i] * scale, (t[i] + mom[k, 3 + i]) * scale
                        if k == 2:
                            f[i] -= lin_i
                            f[3 + i] -= ang_i
                        else:
                            M[i, j_th + k * k_part] += lin_i
                            M[3 + i, j_th + k * k_part] += ang_i
            for row in range(n_cols):
                j = j_th + row * k_part
                t = cross(rx, ry, rz, mom[row, 0], mom[row, 1], mom[row, 2])
                for i in range(3):
                    M[j, i] += mom[row, i]
                    M[j, 3 + i] += t[i] + mom[row, 3 + i]
                for col in range(n_cols):
                    e = 0.0
                    for i in range(6):
                        e += lin[row, i] * mom[col, i]
                    M[j, j_th + col * k_part] += e
                e_b = 0.0
                for i in range(6):
                    e_b += lin[row, i] * mom[2, i]
                f[j] -= lin[row, 0] * fx + lin[row, 1] * fy + lin[row, 2] * fz \
                    + lin[row, 3] * nx + lin[row, 4] * ny + lin[row, 5] * nz + e_b * bdd[fin]


@njit(cache=True, inline="always")
def locked_fin(P):
    """Row of the hinge rate held by a locked passive fin, or -1."""
    if int(P[P_PASSIVE_FIN]) != PASSIVE_LOCKED:
        return -1
    mode = int(P[P_MODE])
    if mode == MODE_TURN_LEFT:
        return J_THETA
    if mode == MODE_TURN_RIGHT:
        return J_THETA + PARTS_PER_FIN
    return -1


@njit(cache=True, inline="always")
def body_rows(y, P, M, f, rates):
    """The body's and the slider's share of ``M nu' = f`` (rows 0-5); returns R(q)."""
    B = P[OFF_BODY:OFF_ROBOT]
    nu = y[K_NU:K_NU + N_SPATIAL_BODY]
    rot = rotation(y[K_QUATERNION:K_QUATERNION + 4])
    added = B[kinetics.P_ADDED:kinetics.P_ADDED + 36]
    r_g = B[kinetics.P_RG:kinetics.P_RG + 3]
    c_rb = rigid_body_coriolis_load(B[kinetics.P_M], r_g,
                                    B[kinetics.P_IO:kinetics.P_IO + 9], nu)
    weight = restoring(rot, B[kinetics.P_WEIGHT], B[kinetics.P_BUOYANCY], r_g,
                       B[kinetics.P_RB:kinetics.P_RB + 3])
    if int(P[P_CURRENT_KIND]) == CURRENT_NONE:
        hull = hull_damping(nu, B[kinetics.P_RHO], B[kinetics.P_AREA], B[kinetics.P_CD],
                            B[kinetics.P_CL], B[kinetics.P_CYAW], B[kinetics.P_CPITCH],
                            B[kinetics.P_KP], B[kinetics.P_KPP])
        c_a = added_mass_coriolis_load(added, nu)
        for i in range(6):
            f[i] += (hull[i] - (c_rb[i] + c_a[i])) - weight[i]
    else:
        load = current_load(y, P, B, rot, added)
        for i in range(6):
            f[i] += (load[i] - c_rb[i]) - weight[i]
    for i in range(6):
        for j in range(6):
            M[i, j] += B[kinetics.P_MASS + 6 * i + j]
    if P[R_SLIDER + S_MASS] > 0.0:  # without a slider each of its terms is an exact zero
        slider = P[R_SLIDER:R_SLIDER + N_SLIDER]
        d_mass, d_coriolis, d_weight, reaction = slider_terms(y[K_SLIDER], rates[4],
                                                              rates[5], nu[3:6], rot, slider)
        extra = reaction + d_coriolis @ nu + d_weight
        for i in range(6):
            f[i] -= extra[i]
            for j in range(6):
                M[i, j] += d_mass[i, j]
    return rot


@njit(cache=True, inline="always")
def current_load(y, P, B, rot, added):
    """In a current: the hull's load -D(nu_r) nu_r, less C_A(nu_r) nu_r, plus
    M_A nu_c' with nu_c' = (-omega x v_c, 0) (the field's gradient neglected), as six numbers
    (N, N m); ``added`` is M_A's 36 entries row by row."""
    nu = y[K_NU:K_NU + N_SPATIAL_BODY]
    v_c = water_in_body(P, y, rot, (0.0, 0.0, 0.0))
    nu_r = (nu[0] - v_c[0], nu[1] - v_c[1], nu[2] - v_c[2], nu[3], nu[4], nu[5])
    hull = hull_damping(nu_r, B[kinetics.P_RHO], B[kinetics.P_AREA], B[kinetics.P_CD],
                        B[kinetics.P_CL], B[kinetics.P_CYAW], B[kinetics.P_CPITCH],
                        B[kinetics.P_KP], B[kinetics.P_KPP])
    c_a = added_mass_coriolis_load(added, nu_r)
    p, q, r = nu[3], nu[4], nu[5]
    nu_c_dot = (-(q * v_c[2] - r * v_c[1]), -(r * v_c[0] - p * v_c[2]),
                -(p * v_c[1] - q * v_c[0]), 0.0, 0.0, 0.0)
    return (hull[0] + (row_dot(added, 0, nu_c_dot) - c_a[0]),
            hull[1] + (row_dot(added, 1, nu_c_dot) - c_a[1]),
            hull[2] + (row_dot(added, 2, nu_c_dot) - c_a[2]),
            hull[3] + (row_dot(added, 3, nu_c_dot) - c_a[3]),
            hull[4] + (row_dot(added, 4, nu_c_dot) - c_a[4]),
            hull[5] + (row_dot(added, 5, nu_c_dot) - c_a[5]))


@njit(cache=True)
def assemble(t, y, P, D, M, f, W, keep):
    """Fill ``M`` (12 x 12) and ``f`` (12) of ``M nu' = f``; returns (tau_L, tau_R) (N m) and
    the attitude R(q) (body to inertial) it used; ``keep`` also stores the strips in ``W``
    (for :func:`evaluate`). Compiled once, as a function of its own, for :func:`rhs`,
    :func:`evaluate` and :func:`assemble_terms` (a copy inlined per caller would cost a
    compilation of the largest function per caller; ``keep`` is passed as a ``np.bool_``,
    not a literal, for one specialisation)."""
    sin_q, cos_q, strips = W[WORK_SIN_Q], W[WORK_COS_Q], W[WORK_STRIPS]
    M[:, :] = 0.0
    f[:] = 0.0
    for i in range(N_Q_FIN):
        sin_q[i] = math.sin(y[K_Q_FIN + i])
        cos_q[i] = math.cos(y[K_Q_FIN + i])
    beta = W[WORK_BETA]
    sin_b, cos_b, bd, bdd = beta[0], beta[1], beta[2], beta[3]
    rates = prescribed(y, P)
    for fin in range(2):
        sin_b[fin] = math.sin(y[K_BETA_L + fin])
        cos_b[fin] = math.cos(y[K_BETA_L + fin])
        bd[fin] = rates[2 * fin]
        bdd[fin] = rates[2 * fin + 1]
    nu = y[K_NU:K_NU + N_SPATIAL_NU]
    full = int(P[P_COUPLING]) == COUPLING_FULL
    flowing = int(P[P_CURRENT_KIND]) != CURRENT_NONE
    rot = body_rows(y, P, M, f, rates)
    # the fins' rigid-body inertia (generated kinematics); the paper's coupling reads the fin
    # rows only
    fin_inertia(sin_q, cos_q, sin_b, cos_b, nu, bd, bdd, P, M, f,
                0 if full else N_SPATIAL_BODY, W[WORK_PARTS], W[WORK_TWIST])
    # Morison strips
    n_g = int(P[P_N_GAUSS])
    rho, c_a, c_d = P[P_RHO], P[P_C_INERTIA], P[P_C_DRAG]
    span = P[G_L]
    p0, p1, a_sum, a_moment = W[WORK_ROW][0], W[WORK_ROW][1], W[WORK_ROW][2], W[WORK_ROW][3]
    s = W[WORK_STRIP]
    for fin in range(2):
        sy = P[G_B1] if fin == 0 else -P[G_B1]
        j_th = J_THETA + PARTS_PER_FIN * fin
        q_th = PARTS_PER_FIN * fin
        sin_th, cos_th = sin_q[q_th], cos_q[q_th]
        thd = y[K_NU + j_th]
        for part in range(PARTS_PER_FIN):
            if part > 0:
                sin_ga, cos_ga = sin_q[q_th + part], cos_q[q_th + part]
                gad = y[K_NU + j_th + part]
            else:
                sin_ga, cos_ga, gad = 0.0, 1.0, 0.0
            length = P[G_L0] + span if part == 0 else span
            n_cols = 8 if part > 0 else 7
            values = strip(fin, part, sin_th, cos_th, sin_ga, cos_ga, sin_b[fin], cos_b[fin],
                           thd, gad, bd[fin], nu, P)
            for k in range(N_STRIP_OUT):  # into memory once: a tuple indexed by a variable
                s[k] = values[k]          # would be spilled at every access
            nx, ny, nz = s[S_NORMAL], s[S_NORMAL + 1], s[S_NORMAL + 2]
            mu_0 = mu_1 = mu_2 = base_0 = base_1 = 0.0  # sums of mu ell^k and base ell^k
            for i in range(n_g):
                ell = P[P_NODES + i] * length
                dl = P[P_WEIGHTS + i] * length
                vn = s[S_VN] + ell * s[S_VN + S_SLOPE]
                gb = s[S_GB] + ell * s[S_GB + S_SLOPE]
                h = s[S_H] + ell * s[S_H + S_SLOPE]
                if flowing:
                    u_c = water_in_body(P, y, rot, (s[S_R] + ell * s[S_R + S_SLOPE],
                                                    s[S_R + 1] + ell * s[S_R + 1 + S_SLOPE],
                                                    s[S_R + 2] + ell * s[S_R + 2 + S_SLOPE]))
                    vn = vn - (nx * u_c[0] + ny * u_c[1] + nz * u_c[2])
                width = P[G_BH] if part == 0 else P[G_DS] + ell * (P[G_DP] - P[G_DS]) / span
                mu, delta = strip_coefficients(width, dl, rho, c_a, c_d)
                drag = strip_drag(vn, delta)
                base = drag - mu * (h + gb * bdd[fin])
                mu_0 += mu
                mu_1 += mu * ell
                mu_2 += mu * ell * ell
                base_0 += base
                base_1 += base * ell
                if keep:
                    row = (PARTS_PER_FIN * fin + part) * n_g + i  # indexed, not a view
                    strips[row, C_N], strips[row, C_N + 1], strips[row, C_N + 2] = nx, ny, nz
                    strips[row, C_VN] = vn
                    for k in range(8):
                        strips[row, C_G + k] = s[S_G + k] + ell * s[S_G + k + S_SLOPE]
                    strips[row, C_MU] = mu
                    strips[row, C_DRAG] = drag
                    strips[row, C_H] = h
                    strips[row, C_GB] = gb
            # the part's strips at once: a strip's acceleration coefficients g and its
            # projection are affine in ell (p0 + ell p1), so sum_i mu_i proj_i g_i^T is
            # p0 (sum mu g)^T + p1 (sum mu ell g)^T, and sum_i proj_i base_i likewise
            for k in range(8):
                g_0, g_1 = s[S_G + k], s[S_G + k + S_SLOPE]
                p0[k], p1[k] = g_0, g_1
                a_sum[k] = mu_0 * g_0 + mu_1 * g_1
                a_moment[k] = mu_1 * g_0 + mu_2 * g_1
            if not full:  # the force applied at the shaft (Eq. 12 in 3-D), the same at every ell
                p0[0], p0[1], p0[2] = nx, ny, nz
                p0[3] = sy * nz
                p0[4] = -P[G_A1] * nz
                p0[5] = P[G_A1] * ny - sy * nx
            for r in range(n_cols):
                row_r = r if r < 6 else j_th + (r - 6) * part
                if full or r >= 6:
                    f[row_r] += p0[r] * base_0 + p1[r] * base_1
                    for c in range(n_cols):
                        M[row_r, c if c < 6 else j_th + (c - 6) * part] += \
                            p0[r] * a_sum[c] + p1[r] * a_moment[c]
                else:  # the shaft's rows, whose slope is zero: the terms in p1 are signed
                    # zeros, and M and f (sums from +0, so never -0) are unchanged by adding one
                    f[row_r] += p0[r] * base_0
                    for c in range(n_cols):
                        M[row_r, c if c < 6 else j_th + (c - 6) * part] += p0[r] * a_sum[c]
    # drive, actuator damping and stops on the hinge rows
    j_l, j_r = J_THETA, J_THETA + PARTS_PER_FIN
    tau_l, tau_r, stop_l, stop_r = engine.hinge_drive(t, y[K_Q_FIN], y[K_Q_FIN + 3],
                                                      y[K_NU + j_l], y[K_NU + j_r], P, D)
    f[j_l] += tau_l + stop_l - P[P_MOTOR_DAMPING] * y[K_NU + j_l]
    f[j_r] += tau_r + stop_r - P[P_MOTOR_DAMPING] * y[K_NU + j_r]
    if not full:  # the body feels the motor (and stop) reactions along the shafts
        for fin in range(2):
            torque = (tau_l + stop_l) if fin == 0 else (tau_r + stop_r)
            f[3] -= torque * sin_b[fin]
            f[5] -= torque * cos_b[fin]
    # joints (Eq. 7) and the panels' net weight at their centroids
    w = P[R_PANEL_WEIGHT]
    fx, fy, fz = -w * rot[2, 0], -w * rot[2, 1], -w * rot[2, 2]  # -m_BG g R^T e_z
    parts = W[WORK_PARTS]
    for fin in range(2):
        q_th = PARTS_PER_FIN * fin
        for k in range(2):
            i = K_Q_FIN + q_th + 1 + k
            j = J_THETA + q_th + 1 + k
            soft = P[P_SOFT_SIGN] * SOFT_SIGNS[fin, k]
            f[j] += joint_torque(y[i], y[K_NU + j], soft, P[P_K_SOFT], P[P_K_STIFF],
                                 P[P_JOINT_DAMPING], P[P_REST_ANGLE])
            c = q_th + 1 + k  # the panel's row: its centroid and its partial velocities
            if w != 0.0:  # a load on every row through the centroid, in any coupling
                f[J_THETA + q_th] += fx * parts[c, A_R_TH] + fy * parts[c, A_R_TH + 1] \
                    + fz * parts[c, A_R_TH + 2]
                f[j] += fx * parts[c, A_R_GA] + fy * parts[c, A_R_GA + 1] \
                    + fz * parts[c, A_R_GA + 2]
                f[0] += fx
                f[1] += fy
                f[2] += fz
                f[3] += parts[c, 1] * fz - parts[c, 2] * fy
                f[4] += parts[c, 2] * fx - parts[c, 0] * fz
                f[5] += parts[c, 0] * fy - parts[c, 1] * fx
    j = locked_fin(P)
    if j >= 0:
        for r in range(N_SPATIAL_NU):
            M[r, j] = 0.0
        M[j, j] = -1.0
        if not full:
            fin = 0 if j == J_THETA else 1
            M[3, j] = sin_b[fin]
            M[5, j] = cos_b[fin]
    return tau_l, tau_r, rot


@njit(cache=True)
def rhs(t, y, P, D, W, out):
    """dy/dt (30) of the robot's state ``y`` (``layout.SPATIAL_STATE_TABLE``)."""
    M, f, nudot = W[WORK_M], W[WORK_F], W[WORK_NUDOT]
    rot = assemble(t, y, P, D, M, f, W, np.bool_(False))[2]
    engine.solve_in_place(M, f, nudot)
    j = locked_fin(P)
    if j >= 0:
        nudot[j] = 0.0
    rates = prescribed(y, P)
    q = y[K_QUATERNION:K_QUATERNION + 4]
    for i in range(3):
        out[K_X + i] = rot[i, 0] * y[K_NU] + rot[i, 1] * y[K_NU + 1] + rot[i, 2] * y[K_NU + 2]
    q_rate = quaternion_rate(q, y[K_NU + 3:K_NU + 6], P[OFF_BODY + kinetics.P_GAIN])
    for i in range(4):
        out[K_QUATERNION + i] = q_rate[i]
    for i in range(N_Q_FIN):
        out[K_Q_FIN + i] = y[K_NU + N_SPATIAL_BODY + i]
    for i in range(N_SPATIAL_NU):
        out[K_NU + i] = nudot[i]
    out[K_MOD] = y[K_Q_FIN] + P[P_THETA_REF]
    out[K_MOD + 1] = y[K_Q_FIN + 3] - P[P_THETA_REF]
    out[K_SLIDER] = rates[4]
    out[K_BETA_L] = rates[0]
    out[K_BETA_L + 1] = rates[2]


@njit(cache=True)
def on_break(t, y, P, D):
    """At a cycle boundary: the modulation's cycle averages (as the planar engine's)."""
    if t >= D[D_NEXT_CYCLE] - STROKE_TOLERANCE * P[P_PERIOD]:
        D[D_ERR_L] = y[K_MOD] / P[P_PERIOD]
        D[D_ERR_R] = y[K_MOD + 1] / P[P_PERIOD]
        y[K_MOD] = 0.0
        y[K_MOD + 1] = 0.0
        D[D_NEXT_CYCLE] += P[P_PERIOD]


@njit(cache=True)
def evaluate(t, y, P, D, W, nudot, outputs):
    """Accelerations ``nudot`` (12) and the channels ``outputs``
    (``layout.SPATIAL_OUTPUT_TABLE``)."""
    M, f = W[WORK_M], W[WORK_F]
    tau_l, tau_r, rot = assemble(t, y, P, D, M, f, W, np.bool_(True))
    engine.solve_in_place(M, f, nudot)
    j = locked_fin(P)
    if j >= 0:
        if j == J_THETA:
            tau_l = nudot[j]
        else:
            tau_r = nudot[j]
        nudot[j] = 0.0
    rates = prescribed(y, P)
    bdd = (rates[1], rates[3])
    outputs[:] = 0.0
    outputs[O_TAU_L] = tau_l
    outputs[O_TAU_R] = tau_r
    n_g = int(P[P_N_GAUSS])
    strips = W[WORK_STRIPS]
    thrust_z = 0.0
    for fin in range(2):
        j_th = J_THETA + PARTS_PER_FIN * fin
        th = y[K_Q_FIN + PARTS_PER_FIN * fin]
        be = y[K_BETA_L + fin]
        # the hinge normal n_H = R_beta (sin th, -cos th, 0)
        hx, hy, hz = math.cos(be) * math.sin(th), -math.cos(th), -math.sin(be) * math.sin(th)
        thrust = 0.0
        for part in range(PARTS_PER_FIN):
            for i in range(n_g):
                row = strips[(PARTS_PER_FIN * fin + part) * n_g + i]
                an = row[C_H] + row[C_GB] * bdd[fin]
                for k in range(6):
                    an += row[C_G + k] * nudot[k]
                an += row[C_G + 6] * nudot[j_th]
                if part > 0:
                    an += row[C_G + 7] * nudot[j_th + part]
                force = row[C_DRAG] - row[C_MU] * an
                thrust += force * (row[C_N] * hx + row[C_N + 1] * hy + row[C_N + 2] * hz)
                outputs[O_POWER_MECH] -= force * row[C_VN]
                outputs[O_DRAG_POWER_HL + PARTS_PER_FIN * fin + part] += \
                    row[C_DRAG] * row[C_VN]
        outputs[O_THRUST_L + fin] = thrust
        outputs[O_THRUST_X] += thrust * math.cos(be) * math.sin(th)
        thrust_z -= thrust * math.sin(be) * math.sin(th)
    outputs[I_THRUST_Z] = thrust_z
    outputs[O_POWER_IN] = tau_r * y[K_NU + J_THETA + 3] + tau_l * y[K_NU + J_THETA]
    outputs[O_POWER_OUT] = outputs[O_THRUST_X] * y[K_NU]
    B = P[OFF_BODY:OFF_ROBOT]
    nu_r = y[K_NU:K_NU + 6].copy()
    if int(P[P_CURRENT_KIND]) != CURRENT_NONE:
        v_c = water_in_body(P, y, rot, (0.0, 0.0, 0.0))
        for i in range(3):
            nu_r[i] -= v_c[i]
    hull = hull_damping(nu_r, B[kinetics.P_RHO], B[kinetics.P_AREA], B[kinetics.P_CD],
                        B[kinetics.P_CL], B[kinetics.P_CYAW], B[kinetics.P_CPITCH],
                        B[kinetics.P_KP], B[kinetics.P_KPP])
    outputs[O_DRAG_POWER_BODY] = np.dot(np.array(hull), nu_r)
    angles = rotation_euler_angles(rot)  # R(q) of this state, as assemble built it
    outputs[I_ROLL] = angles[0]
    outputs[I_PITCH] = angles[1]
    outputs[I_DEPTH] = -y[K_X + 2]


class Robot:
    """The compiled robot of ``config`` for ``scipy.integrate.solve_ivp`` and for tests:
    ``rhs(t, y)``, ``terms(t, y)`` -> ``(M, f)``, ``rigid_terms(y, ...)`` -> the rigid tree's
    ``(M, c)``, ``outputs(t, y)``."""

    def __init__(self, config: Config) -> None:
        self.config = config
        self.P = pack_robot(config)
        self.D = initial_discrete(config)
        self.W = new_work()

    def start_state(self) -> np.ndarray:
        """The state (30) a run starts from: :func:`start_state`."""
        return start_state(self.config)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt (30) at time ``t`` (s) and state ``y`` (30)."""
        out = np.empty(N_SPATIAL_STATE)
        rhs(float(t), np.ascontiguousarray(y, dtype=np.float64), self.P, self.D, self.W, out)
        return out

    def terms(self, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(M, f)`` (12 x 12, 12) of ``M nu' = f`` at ``(t, y)``."""
        M, f = np.zeros((N_SPATIAL_NU, N_SPATIAL_NU)), np.zeros(N_SPATIAL_NU)
        assemble_terms(float(t), np.ascontiguousarray(y, dtype=np.float64), self.P, self.D, M,
                       f, self.W)
        return M, f

    def outputs(self, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(nu', outputs)`` at ``(t, y)``: the accelerations (12) and the channels of
        ``layout.SPATIAL_OUTPUT_TABLE``."""
        nudot, out = np.zeros(N_SPATIAL_NU), np.zeros(N_SPATIAL_OUT)
        evaluate(float(t), np.ascontiguousarray(y, dtype=np.float64), self.P, self.D, self.W,
                 nudot, out)
        return nudot, out

    def rigid_terms(self, y: np.ndarray, beta_rate=(0.0, 0.0), beta_accel=(0.0, 0.0)
                    ) -> tuple[np.ndarray, np.ndarray]:
        """The rigid tree alone (no fluid, gravity, springs or drive; no added mass): ``M``
        (12 x 12, the body's M_RB and the fins') and ``c`` (12) with ``M nu' + c = 0`` its
        free motion, at the state ``y`` with the shafts' rates and accelerations given."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        return rigid_tree(y, self.P, np.asarray(beta_rate, float),
                          np.asarray(beta_accel, float))


@njit(cache=True)
def assemble_terms(t, y, P, D, M, f, W):
    """:func:`assemble` into ``M`` and ``f`` (for tests)."""
    assemble(t, y, P, D, M, f, W, np.bool_(True))


@njit(cache=True)
def rigid_tree(y, P, bd, bdd):
    """(M, c) of the rigid tree at ``y`` with the shafts' rates ``bd`` and accelerations
    ``bdd`` (rad/s, rad/s^2): the body's M_RB, C_RB(nu) nu and the fins' generated terms."""
    sin_q = np.sin(y[K_Q_FIN:K_Q_FIN + N_Q_FIN])
    cos_q = np.cos(y[K_Q_FIN:K_Q_FIN + N_Q_FIN])
    sin_b = np.sin(y[K_BETA_L:K_BETA_L + 2])
    cos_b = np.cos(y[K_BETA_L:K_BETA_L + 2])
    nu = y[K_NU:K_NU + N_SPATIAL_NU].copy()
    M = np.zeros((N_SPATIAL_NU, N_SPATIAL_NU))
    minus_c = np.zeros(N_SPATIAL_NU)
    fin_inertia(sin_q, cos_q, sin_b, cos_b, nu, bd, bdd, P, M, minus_c, 0,
                np.zeros((2 * PARTS_PER_FIN, N_PART_OUT)), np.zeros((2, 3, 6)))
    c = -minus_c
    B = P[OFF_BODY:OFF_ROBOT]
    mass = B[kinetics.P_MASS:kinetics.P_MASS + 36].reshape((6, 6)) \
        - B[kinetics.P_ADDED:kinetics.P_ADDED + 36].reshape((6, 6))
    inertia_o = B[kinetics.P_IO:kinetics.P_IO + 9].copy().reshape((3, 3))
    r_g = B[kinetics.P_RG:kinetics.P_RG + 3].copy()
    M[0:6, 0:6] += mass
    c[0:6] += rigid_body_coriolis(B[kinetics.P_M], r_g, inertia_o, nu[3:6]) @ nu[0:6]
    return M, c
