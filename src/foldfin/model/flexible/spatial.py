"""Bending panels on the six-degree-of-freedom robot: ``M(q) nu' = f(q, nu, t)``.

The body, its slider, the shafts' servos, the hull and the tank are the six-DOF robot's own
(:func:`foldfin.model.spatial.robot.body_rows`, ``prescribed``, ``pack_robot``,
``start_state``); the fins are the segmented tree of :mod:`foldfin.model.flexible.engine` on
shafts tilted by the directional angle beta_K about y_B (docs/model.md, "Flexible panels",
"Six degrees of freedom: the fins"). Each point of a fin is ``x = s_K + R_y(beta_K) d``, with
``d`` its position from the shaft in the fin's own (untilted) frame, where the planar chain's
formulas hold; the tilt is prescribed by its servo, so its rate and acceleration enter the
velocity-product terms, not the columns of ``M``.

The state is the six-DOF robot's (``layout.SPATIAL_STATE_TABLE``) followed by the bending
angles and then their rates, as the planar flexible robot's; ``nu`` is the robot's 12 followed
by the bending rates. With one segment per panel this is the six-DOF robot (tests: to
round-off), with untilted shafts and the planar body's conditions the planar flexible robot.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.config.params import MAX_SEGMENTS, Config
from foldfin.model import engine
from foldfin.model.flexible import engine as flat
from foldfin.model.flexible.chain import (
    acceleration_along,
    add_part,
    axes_tensor,
    fold_frames,
    lever_sums,
    segment_edges,
    segment_point,
)
from foldfin.model.flexible.modes import solve_modes
from foldfin.model.flexible.packing import (
    F_B,
    F_CHORD_C,
    F_HINGE_I,
    F_INERTIA,
    F_K,
    F_KEEP,
    F_MASS,
    F_MODE_COUNT,
    F_N,
    F_N_STRIPS,
    F_SPAN_C,
    F_STRIPS,
    F_WEIGHT,
    N_P_FLEX,
    bending_slots,
    n_bending,
    pack_flexible,
)
from foldfin.model.kernels.current import CURRENT_NONE
from foldfin.model.kernels.joints import joint_torque
from foldfin.model.kernels.morison import strip_coefficients, strip_drag
from foldfin.model.layout import (
    G_A1,
    G_B1,
    G_BH,
    G_CH,
    G_DP,
    G_DS,
    G_L,
    G_L0,
    G_MH,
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
    SPATIAL_STATE_TABLE,
    Slot,
)
from foldfin.model.packing import (
    COUPLING_FULL,
    P_C_DRAG,
    P_C_INERTIA,
    P_COUPLING,
    P_CURRENT_KIND,
    P_JOINT_DAMPING,
    P_K_SOFT,
    P_K_STIFF,
    P_MOTOR_DAMPING,
    P_N_GAUSS,
    P_NODES,
    P_REST_ANGLE,
    P_RHO,
    P_SOFT_SIGN,
    P_THETA_REF,
    P_WEIGHTS,
    SOFT_SIGNS,
)
from foldfin.model.spatial import kinetics
from foldfin.model.spatial import robot as rigid
from foldfin.model.spatial.damping import hull_damping
from foldfin.model.spatial.kinematics import euler_angles, quaternion_rate

OFF_FLEX = rigid.N_ROBOT_PARAMS
"""Offset of the flexible block (the planar flexible robot's ``F_*`` slots minus ``N_P``)."""
N_PARAMS = OFF_FLEX + N_P_FLEX
MAX_COLS = 9 + MAX_SEGMENTS
"""Columns a point of a fin moves with: the body's six, theta, gamma and its panel's bending
rates."""
J_THETA = N_SPATIAL_BODY
(WORK_M, WORK_F, WORK_NUDOT, WORK_COLS, WORK_JV, WORK_JW, WORK_FRAME, WORK_RATES,
 WORK_GBAR, WORK_IJW, WORK_POINTS, WORK_POINT_TERMS, WORK_MODE, WORK_EDGES, WORK_LEVERS,
 WORK_SUMS) = range(16)


def pack_spatial_flexible(config: Config) -> np.ndarray:
    """The parameter vector (SI units): the six-DOF robot's, then the flexible block."""
    P = np.zeros(N_PARAMS)
    P[:OFF_FLEX] = rigid.pack_robot(config)
    P[OFF_FLEX:] = pack_flexible(config)
    return P


def spatial_flexible_state_table(config: Config) -> tuple[Slot, ...]:
    """The state table: the six-DOF robot's, then the bending angles and their rates."""
    return SPATIAL_STATE_TABLE + bending_slots(config)


def n_nu(config: Config) -> int:
    return N_SPATIAL_NU + 4 * n_bending(config)


def start_state(config: Config) -> np.ndarray:
    """The six-DOF robot's start with every panel straight."""
    return np.concatenate([rigid.start_state(config),
                           np.zeros(8 * n_bending(config))])


def new_work(n_nu: int) -> tuple[np.ndarray, ...]:
    """The work space of :func:`rhs` and :func:`evaluate` (scratch, SI units; the columns of a
    point int64). The panels' kinematics (:func:`panel_kinematics`: ``WORK_FRAME``,
    ``WORK_RATES``, ``WORK_EDGES``, ``WORK_LEVERS``, ``WORK_SUMS``) hold one set per panel
    (L1, L2, R1, R2) on their first axis."""
    return (np.zeros((n_nu, n_nu)), np.zeros(n_nu), np.zeros(n_nu),
            np.zeros(MAX_COLS, dtype=np.int64),
            np.zeros((3, MAX_COLS)), np.zeros((3, MAX_COLS)),
            np.zeros((4, 2, MAX_SEGMENTS, 3)), np.zeros((4, MAX_SEGMENTS)), np.zeros(MAX_COLS),
            np.zeros((3, MAX_COLS)), np.zeros((2 * MAX_SEGMENTS, MAX_COLS)),
            np.zeros((5, MAX_SEGMENTS)), np.zeros(MAX_COLS), np.zeros((4, MAX_SEGMENTS, 9)),
            np.zeros((4, MAX_SEGMENTS, MAX_SEGMENTS)), np.zeros((4, MAX_SEGMENTS + 1, 3)))


@njit(cache=True, inline="always")
def flex(P, slot):
    """The flexible block's slot ``slot`` (an ``F_*`` index)."""
    return P[OFF_FLEX + slot]


@njit(cache=True, inline="always")
def n_segments(P):
    return int(P[OFF_FLEX + F_N])


@njit(cache=True, inline="always")
def panel_frames(y, P, fin, k, frame, rates):
    """Chord directions ``frame[0, j]``, normals ``frame[1, j]`` (in the fin's untilted frame)
    and fold rates ``rates[j]`` (rad/s) of the segments of panel ``k`` of fin ``fin``
    (:func:`foldfin.model.flexible.chain.fold_frames`)."""
    nb = n_segments(P) - 1
    th = y[K_Q_FIN + 3 * fin]
    fold_frames(math.sin(th), -math.cos(th), y[K_Q_FIN + 3 * fin + 1 + k],
                y[K_NU + J_THETA + 3 * fin + 1 + k], y,
                N_SPATIAL_STATE + (2 * fin + k) * nb, 4 * nb, nb + 1, k, frame, rates)


@njit(cache=True, inline="always")
def panel_kinematics(y, P, W):
    """Each panel's segment kinematics at the state ``y`` (fin frame), once for
    :func:`fin_terms` and :func:`strip_pass`: its frames and fold rates (:func:`panel_frames`),
    its segments' inner edges (:func:`foldfin.model.flexible.chain.segment_edges`) and its
    levers' backward sums (:func:`~foldfin.model.flexible.chain.lever_sums`), panel
    ``2 fin + k`` on the first axis of ``W``'s arrays."""
    frames, rates, edges, levers, sums = W[WORK_FRAME], W[WORK_RATES], W[WORK_EDGES], \
        W[WORK_LEVERS], W[WORK_SUMS]
    n = n_segments(P)
    for fin in range(2):
        for k in range(2):
            p = 2 * fin + k
            panel_frames(y, P, fin, k, frames[p], rates[p])
            segment_edges(k, n, P, OFF_FLEX, frames[p], rates[p], edges[p], levers[p])
            lever_sums(n, P, OFF_FLEX, frames[p], sums[p])


@njit(cache=True, inline="always")
def tilt(cb, sb, x, y, z):
    """R_y(beta) (x, y, z)."""
    return cb * x + sb * z, y, -sb * x + cb * z


@njit(cache=True, inline="always")
def cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always")
def point_kinematics(y, P, fin, k, j, radius, chord, frame, rates, edges, sums, cols, jv, jw,
                     tilt_rates):
    """The partial velocities of a point of fin ``fin`` (``jv``, ``jw``: 3 x ncols, body
    frame, over the columns ``cols``) and the velocity-product parts of its acceleration and
    of its part's angular acceleration, as the planar chain's
    (:func:`foldfin.model.flexible.engine.part_motion`) with the body's six degrees of
    freedom and the prescribed tilt (``tilt_rates``: beta', beta'' of this fin). The point is
    on the hinge base (``k`` < 0, ``radius`` m from the shaft) or on segment ``j`` of panel
    ``k`` (span ``radius``, ``chord`` m from the inner edge), from its panel's kinematics
    (:func:`panel_kinematics`: ``frame``, ``rates``, ``edges``, ``sums``): the fin-frame
    position and the folds' terms from :func:`foldfin.model.flexible.chain.segment_point`,
    fold column i's lever ``sums[i] - sums[j] + chord n_j``. Returns (ncols, x, y, z, a (3),
    alpha (3), omega (3), v (3)): the point's velocity v includes the prescribed tilt's
    share, which no column carries."""
    th = y[K_Q_FIN + 3 * fin]
    thd = y[K_NU + J_THETA + 3 * fin]
    be = y[K_BETA_L + fin]
    cb, sb = math.cos(be), math.sin(be)
    bd, bdd = tilt_rates
    ct, st = math.cos(th), math.sin(th)
    ux, uy = -ct, -st
    hx, hy = st, -ct
    sy = P[G_B1] if fin == 0 else -P[G_B1]
    j_th = J_THETA + 3 * fin
    for c in range(7):
        cols[c] = c if c < 6 else j_th
    # the fin frame: d from the shaft, w the folds' velocity, c their velocity-product term
    if k < 0:
        dx, dy, dz = radius * ux, radius * uy, 0.0
        wx, wy, wz_, cx, cy, cz = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        phid_j, ncols = 0.0, 7
    else:
        dx, dy, dz, wx, wy, wz_, cx, cy, cz = segment_point(ux, uy, j, radius, chord, frame,
                                                            rates, edges)
        phid_j, ncols = rates[j], 8 + j
        # the fold columns (gamma's, then the bending joints'), tilted into the body frame
        bend0 = N_SPATIAL_NU + (2 * fin + k) * (n_segments(P) - 1) - 1
        ox = chord * frame[1, j, 0] - sums[j, 0]
        oy = chord * frame[1, j, 1] - sums[j, 1]
        oz = chord * frame[1, j, 2] - sums[j, 2]
        fx, fy, fz = tilt(cb, sb, ux, uy, 0.0)
        for i in range(j + 1):
            c = 7 + i
            cols[c] = j_th + 1 + k if i == 0 else bend0 + i
            jv[0, c], jv[1, c], jv[2, c] = tilt(cb, sb, sums[i, 0] + ox, sums[i, 1] + oy,
                                                sums[i, 2] + oz)
            jw[0, c], jw[1, c], jw[2, c] = fx, fy, fz
    # fin-frame rates: x_f' = th' e_z x d + w; its velocity-product derivative
    # th' e_z x x_f' + th' e_z x w + c
    rfx, rfy, rfz = -thd * dy + wx, thd * dx + wy, wz_
    bfx = -thd * rfy - thd * wy + cx
    bfy = thd * rfx + thd * wx + cy
    bfz = cz
    # to the body frame
    Dx, Dy, Dz = tilt(cb, sb, dx, dy, dz)
    px, py, pz = P[G_A1] + Dx, sy + Dy, Dz
    Rx, Ry, Rz = tilt(cb, sb, rfx, rfy, rfz)  # R x_f'
    Bx, By, Bz = tilt(cb, sb, bfx, bfy, bfz)  # R (x_f'' bias)
    ex_, ey_, ez_ = tilt(cb, sb, -dy, dx, 0.0)  # R (e_z x d): theta's column
    # x_rel' = beta' e_y x R d + R x_f'
    t1 = cross(0.0, bd, 0.0, Dx, Dy, Dz)
    relx, rely, relz = t1[0] + Rx, t1[1] + Ry, t1[2] + Rz
    vb = (y[K_NU], y[K_NU + 1], y[K_NU + 2])
    om = (y[K_NU + 3], y[K_NU + 4], y[K_NU + 5])
    oxp = cross(om[0], om[1], om[2], px, py, pz)
    vx, vy, vz = vb[0] + oxp[0] + relx, vb[1] + oxp[1] + rely, vb[2] + oxp[2] + relz
    # a_b = w x x_rel' + beta'' e_y x R d + beta' e_y x x_rel' + beta' e_y x R x_f'
    #       + R (x_f'' bias) + w x v
    a1 = cross(om[0], om[1], om[2], relx, rely, relz)
    a2 = cross(0.0, bdd, 0.0, Dx, Dy, Dz)
    a3 = cross(0.0, bd, 0.0, relx, rely, relz)
    a4 = cross(0.0, bd, 0.0, Rx, Ry, Rz)
    a5 = cross(om[0], om[1], om[2], vx, vy, vz)
    ax = a1[0] + a2[0] + a3[0] + a4[0] + Bx + a5[0]
    ay = a1[1] + a2[1] + a3[1] + a4[1] + By + a5[1]
    az = a1[2] + a2[2] + a3[2] + a4[2] + Bz + a5[2]
    # columns of the body and of theta
    for c in range(3):
        jv[0, c], jv[1, c], jv[2, c] = 1.0 if c == 0 else 0.0, 1.0 if c == 1 else 0.0, \
            1.0 if c == 2 else 0.0
        jw[0, c], jw[1, c], jw[2, c] = 0.0, 0.0, 0.0
    jv[0, 3], jv[1, 3], jv[2, 3] = 0.0, -pz, py  # e_x x x
    jv[0, 4], jv[1, 4], jv[2, 4] = pz, 0.0, -px  # e_y x x
    jv[0, 5], jv[1, 5], jv[2, 5] = -py, px, 0.0  # e_z x x
    for c in range(3, 6):
        jw[0, c], jw[1, c], jw[2, c] = 1.0 if c == 3 else 0.0, 1.0 if c == 4 else 0.0, \
            1.0 if c == 5 else 0.0
    jv[0, 6], jv[1, 6], jv[2, 6] = ex_, ey_, ez_
    zx, zy, zz = tilt(cb, sb, 0.0, 0.0, 1.0)
    jw[0, 6], jw[1, 6], jw[2, 6] = zx, zy, zz
    # the part's rotation: w_p = w + beta' e_y + R w_f, w_f = th' e_z + Phi_j' u
    wfx, wfy, wfz = tilt(cb, sb, phid_j * ux, phid_j * uy, thd)
    rel_w = (wfx, wfy + bd, wfz)
    wpx, wpy, wpz = om[0] + rel_w[0], om[1] + rel_w[1], om[2] + rel_w[2]
    # alpha_b = beta'' e_y + beta' e_y x R w_f + R (th' Phi_j' n_H) + w x (beta' e_y + R w_f)
    g1 = cross(0.0, bd, 0.0, wfx, wfy, wfz)
    g2 = tilt(cb, sb, thd * phid_j * hx, thd * phid_j * hy, 0.0)
    g3 = cross(om[0], om[1], om[2], rel_w[0], rel_w[1], rel_w[2])
    alx = g1[0] + g2[0] + g3[0]
    aly = bdd + g1[1] + g2[1] + g3[1]
    alz = g1[2] + g2[2] + g3[2]
    return (ncols, px, py, pz, ax, ay, az, alx, aly, alz, wpx, wpy, wpz, vx, vy, vz)


@njit(cache=True, inline="always")
def fin_terms(y, P, M, f, W, rot, rates):
    """The fins' rigid-body inertia (Kane) and the segments' net weight, into ``M`` and
    ``f``; with the paper's coupling the inertia only on the fin rows (the weight acts on
    every row, as the six-DOF robot's panels'); the panels' kinematics are
    :func:`panel_kinematics`' at ``y``."""
    first = 0 if int(P[P_COUPLING]) == COUPLING_FULL else N_SPATIAL_BODY
    cols, jv, jw, ijw = W[WORK_COLS], W[WORK_JV], W[WORK_JW], W[WORK_IJW]
    frames, frates, edges, sums = W[WORK_FRAME], W[WORK_RATES], W[WORK_EDGES], W[WORK_SUMS]
    n = n_segments(P)
    gx, gy, gz = -rot[2, 0], -rot[2, 1], -rot[2, 2]  # -e_Z of the tank in the body frame
    for fin in range(2):
        th = y[K_Q_FIN + 3 * fin]
        be = y[K_BETA_L + fin]
        cb, sb = math.cos(be), math.sin(be)
        tr = (rates[2 * fin], rates[2 * fin + 1])
        u = tilt(cb, sb, -math.cos(th), -math.sin(th), 0.0)
        hn = tilt(cb, sb, math.sin(th), -math.cos(th), 0.0)
        ez = tilt(cb, sb, 0.0, 0.0, 1.0)
        nc, _, _, _, ax, ay, az, alx, aly, alz, wx, wy, wz, _, _, _ = point_kinematics(
            y, P, fin, -1, 0, P[G_CH], 0.0, frames[0], frates[0], edges[0], sums[0], cols, jv,
            jw, tr)
        tensor = axes_tensor(flex(P, F_HINGE_I), u, flex(P, F_HINGE_I + 1), ez,
                             flex(P, F_HINGE_I + 2), hn, 0.0)
        add_part(M, f, first, cols, nc, jv, jw, ijw, P[G_MH], (ax, ay, az),
                        (alx, aly, alz), (wx, wy, wz), tensor)
        for k in range(2):
            p = 2 * fin + k
            frame = frames[p]
            for j in range(n):
                radius = P[G_L0] + flex(P, F_SPAN_C + j)
                nc, _, _, _, ax, ay, az, alx, aly, alz, wx, wy, wz, _, _, _ = point_kinematics(
                    y, P, fin, k, j, radius, flex(P, F_CHORD_C + j), frame, frates[p], edges[p],
                    sums[p], cols, jv, jw, tr)
                e = tilt(cb, sb, frame[0, j, 0], frame[0, j, 1], frame[0, j, 2])
                nrm = tilt(cb, sb, frame[1, j, 0], frame[1, j, 1], frame[1, j, 2])
                base = F_INERTIA + 4 * j
                tensor = axes_tensor(flex(P, base), u, flex(P, base + 1), e,
                                     flex(P, base + 2), nrm, flex(P, base + 3))
                add_part(M, f, first, cols, nc, jv, jw, ijw, flex(P, F_MASS + j),
                                (ax, ay, az), (alx, aly, alz), (wx, wy, wz), tensor)
                wgt = flex(P, F_WEIGHT + j)
                if wgt != 0.0:
                    for r in range(nc):
                        f[cols[r]] += wgt * (gx * jv[0, r] + gy * jv[1, r]
                                                  + gz * jv[2, r])


@njit(cache=True, inline="always")
def load_along(M, f, cols, nc, g, force, mass, sy, a1, full):
    """A strip's load on the generalised speeds whose partials along its normal motion are
    ``g`` (its mean, or one chordwise mode): ``force`` (N) along them in ``f`` and ``mass``
    (kg) as ``mass g g^T`` in ``M``. With the paper's coupling the body rows take the
    resultant at the shaft (Eq. 12 in 3-D): the force ``g_x, g_y, g_z`` and its moment about
    the origin, roll ``s_y g_z``, pitch ``-a_1 g_z``, yaw ``a_1 g_y - s_y g_x`` (``s_y`` the
    fin's shaft offset, m; ``a_1`` the shaft's distance ahead, m)."""
    for r in range(nc):
        row = cols[r]
        if r < 6 and not full:
            if r < 3:
                proj = g[r]
            elif r == 3:
                proj = sy * g[2]
            elif r == 4:
                proj = -a1 * g[2]
            else:
                proj = a1 * g[1] - sy * g[0]
        else:
            proj = g[r]
        f[row] += proj * force
        for c in range(nc):
            M[row, cols[c]] += mass * proj * g[c]


@njit(cache=True)
def strip_pass(y, P, M, f, W, nudot, outputs, assembling, rot, rates):
    """The Morison strips of the hinge bases and the panels with the full 3-D velocity
    relative to the water, as :func:`foldfin.model.flexible.engine.strip_pass` (the strip's
    law on its mean normal motion, and under ``panel.added_mass = "potential"`` its chordwise
    modes' added mass, the prescribed tilt's share in their velocity and acceleration); with
    the paper's coupling the body rows take the force at the shaft (Eq. 12 in 3-D). Not
    assembling: each fin's thrust along its hinge normal, the power into the water and the
    drag powers into ``outputs``, and returns the vertical thrust (N). The panels' kinematics
    are :func:`panel_kinematics`' at ``y`` (taken by :func:`assemble`)."""
    full = int(P[P_COUPLING]) == COUPLING_FULL
    n_g = int(P[P_N_GAUSS])
    rows = int(flex(P, F_N_STRIPS))
    rho, c_a, c_d = P[P_RHO], P[P_C_INERTIA], P[P_C_DRAG]
    flowing = int(P[P_CURRENT_KIND]) != CURRENT_NONE
    cols, jv, jw = W[WORK_COLS], W[WORK_JV], W[WORK_JW]
    frames, frates, edges, sums = W[WORK_FRAME], W[WORK_RATES], W[WORK_EDGES], W[WORK_SUMS]
    gbar = W[WORK_GBAR]
    points_g, terms, mode = W[WORK_POINTS], W[WORK_POINT_TERMS], W[WORK_MODE]
    hinge_len = P[G_L0] + P[G_L]
    thrust_z = 0.0
    for fin in range(2):
        sy = P[G_B1] if fin == 0 else -P[G_B1]
        th = y[K_Q_FIN + 3 * fin]
        be = y[K_BETA_L + fin]
        cb, sb = math.cos(be), math.sin(be)
        tr = (rates[2 * fin], rates[2 * fin + 1])
        ct, st = math.cos(th), math.sin(th)
        hx, hy, hz = tilt(cb, sb, st, -ct, 0.0)  # the hinge normal
        ux, uy, uz = tilt(cb, sb, -ct, -st, 0.0)  # the span axis (the chordwise modes')
        thrust = 0.0
        for k in range(-1, 2):
            row = 0
            p = 2 * fin + max(k, 0)
            frame = frames[p]
            for i in range(n_g):
                for c in range(MAX_COLS):
                    gbar[c] = 0.0
                h = 0.0
                ucn = 0.0  # the mean normal velocity of the water, then of the strip
                vn = 0.0
                modes, points = 0, 0
                if k < 0:
                    dl, width = P[P_WEIGHTS + i] * hinge_len, P[G_BH]
                    nc, px, py, pz, ax, ay, az, _, _, _, _, _, _, vx, vy, vz = \
                        point_kinematics(y, P, fin, k, 0, P[P_NODES + i] * hinge_len, 0.0,
                                         frame, frates[p], edges[p], sums[p], cols, jv, jw, tr)
                    for c in range(nc):
                        gbar[c] = hx * jv[0, c] + hy * jv[1, c] + hz * jv[2, c]
                    h = hx * ax + hy * ay + hz * az
                    vn = hx * vx + hy * vy + hz * vz
                    if flowing:
                        u_c = rigid.water_in_body(P, y, rot, (px, py, pz))
                        ucn = hx * u_c[0] + hy * u_c[1] + hz * u_c[2]
                else:
                    base = F_STRIPS + 5 * row
                    dl = flex(P, base + 3)
                    width = P[G_DS] + flex(P, base + 2) * (P[G_DP] - P[G_DS]) / P[G_L]
                    nc_all = 7
                    modes = int(flex(P, F_MODE_COUNT + i))
                    while row < rows and int(flex(P, F_STRIPS + 5 * row)) == i:
                        base = F_STRIPS + 5 * row
                        j = int(flex(P, base + 1))
                        share = flex(P, base + 4) / width
                        nx, ny, nz = tilt(cb, sb, frame[1, j, 0], frame[1, j, 1],
                                          frame[1, j, 2])
                        nc, px, py, pz, ax, ay, az, alx, aly, alz, wpx, wpy, wpz, vx, vy, vz = \
                            point_kinematics(y, P, fin, k, j, P[G_L0] + flex(P, base + 2),
                                             0.5 * flex(P, base + 4), frame, frates[p],
                                             edges[p], sums[p], cols, jv, jw, tr)
                        for c in range(nc):
                            gbar[c] += share * (nx * jv[0, c] + ny * jv[1, c] + nz * jv[2, c])
                        h += share * (nx * ax + ny * ay + nz * az)
                        vn += share * (nx * vx + ny * vy + nz * vz)
                        water = 0.0
                        if flowing:
                            u_c = rigid.water_in_body(P, y, rot, (px, py, pz))
                            water = nx * u_c[0] + ny * u_c[1] + nz * u_c[2]
                            ucn += share * water
                        if modes > 0:
                            ex, ey, ez = tilt(cb, sb, frame[0, j, 0], frame[0, j, 1],
                                              frame[0, j, 2])
                            flat.store_point(points, nc, 0.5 * width, nx, ny, nz, ux, uy, uz,
                                             ex, ey, ez, jv, jw, ax, ay, az, alx, aly, alz, wpx,
                                             wpy, wpz, nx * vx + ny * vy + nz * vz, water,
                                             points_g, terms)
                        points += 1
                        nc_all = max(nc_all, nc)
                        row += 1
                    nc = nc_all
                vn -= ucn
                mu, delta = strip_coefficients(width, dl, rho, c_a, c_d)
                drag = strip_drag(vn, delta)
                if assembling:
                    load_along(M, f, cols, nc, gbar, drag - mu * h, mu, sy, P[G_A1], full)
                else:
                    force = drag - mu * acceleration_along(gbar, cols, nc, nudot, h)
                    thrust += force * (gbar[0] * hx + gbar[1] * hy + gbar[2] * hz)
                    outputs[O_POWER_MECH] -= force * vn
                    outputs[O_DRAG_POWER_HL + 3 * fin + k + 1] += drag * vn
                mu_m = 0.25 * math.pi * rho * width * width * dl  # the 1/m are in the factor
                for r in range(modes):
                    hm, wm = flat.chord_mode(P, OFF_FLEX, i, r, points, points_g, terms, nc,
                                             mode)
                    if assembling:
                        load_along(M, f, cols, nc, mode, -mu_m * hm, mu_m, sy, P[G_A1], full)
                    else:
                        force = -mu_m * acceleration_along(mode, cols, nc, nudot, hm)
                        thrust += force * (mode[0] * hx + mode[1] * hy + mode[2] * hz)
                        outputs[O_POWER_MECH] -= force * wm
        if not assembling:
            outputs[O_THRUST_L + fin] = thrust
            outputs[O_THRUST_X] += thrust * cb * st
            thrust_z -= thrust * sb * st
    return thrust_z


@njit(cache=True)
def assemble(t, y, P, D, M, f, W):
    """Fill ``M`` and ``f``; returns (tau_L, tau_R, R(q), the prescribed rates). Compiled once
    as a function of its own, which :func:`rhs`, :func:`evaluate` and :func:`terms` call: the
    largest function of the package, it would be compiled again for every caller that
    inlined it."""
    M[:, :] = 0.0
    f[:] = 0.0
    rates = rigid.prescribed(y, P)
    rot = rigid.body_rows(y, P, M, f, rates)
    panel_kinematics(y, P, W)
    fin_terms(y, P, M, f, W, rot, rates)
    strip_pass(y, P, M, f, W, f, f, np.bool_(True), rot, rates)  # not a literal: one
    # specialisation
    full = int(P[P_COUPLING]) == COUPLING_FULL
    j_l, j_r = J_THETA, J_THETA + 3
    tau_l, tau_r, stop_l, stop_r = engine.hinge_drive(t, y[K_Q_FIN], y[K_Q_FIN + 3],
                                                      y[K_NU + j_l], y[K_NU + j_r], P, D)
    f[j_l] += tau_l + stop_l - P[P_MOTOR_DAMPING] * y[K_NU + j_l]
    f[j_r] += tau_r + stop_r - P[P_MOTOR_DAMPING] * y[K_NU + j_r]
    if not full:  # the body feels the motor (and stop) reactions along the shafts
        for fin in range(2):
            torque = (tau_l + stop_l) if fin == 0 else (tau_r + stop_r)
            be = y[K_BETA_L + fin]
            f[3] -= torque * math.sin(be)
            f[5] -= torque * math.cos(be)
    for fin in range(2):
        for k in range(2):
            i = K_Q_FIN + 3 * fin + 1 + k
            j = J_THETA + 3 * fin + 1 + k
            soft = P[P_SOFT_SIGN] * SOFT_SIGNS[fin, k]
            f[j] += joint_torque(y[i], y[K_NU + j], soft, P[P_K_SOFT], P[P_K_STIFF],
                                 P[P_JOINT_DAMPING], P[P_REST_ANGLE])
    nb = n_segments(P) - 1
    for panel in range(4):  # the bending springs and the loss factor's modal dampers
        first_slot = N_SPATIAL_STATE + panel * nb
        for jj in range(nb):
            load = flex(P, F_K + jj) * y[first_slot + jj]
            for ii in range(nb):
                load += flex(P, F_B + jj * nb + ii) * y[first_slot + ii + 4 * nb]
            f[N_SPATIAL_NU + panel * nb + jj] -= load
    j = rigid.locked_fin(P)
    if j >= 0:
        for r in range(M.shape[0]):
            M[r, j] = 0.0
        M[j, j] = -1.0
        if not full:
            be = y[K_BETA_L + (0 if j == J_THETA else 1)]
            M[3, j] = math.sin(be)
            M[5, j] = math.cos(be)
    return tau_l, tau_r, rot, rates


@njit(cache=True)
def rhs(t, y, P, D, W, out):
    """dy/dt of the state (:func:`spatial_flexible_state_table`)."""
    M, f, nudot = W[WORK_M], W[WORK_F], W[WORK_NUDOT]
    _, _, rot, rates = assemble(t, y, P, D, M, f, W)
    derivative(y, P, M, f, nudot, out, rot, rates)


@njit(cache=True)
def stiff_terms(t, y, P, D, W, out, M_w, K, B):
    """The linearly implicit driver's hook (:mod:`foldfin.integrators.implicit`, rules 1-3):
    ``out`` = :func:`rhs` (bitwise), ``M_w`` the mass matrix at ``y`` (SI; a locked fin's row
    and column the identity) and ``K`` (N m/rad), ``B`` (N m s/rad) the bending springs and
    dampers on the bending rows and columns."""
    M, f, nudot = W[WORK_M], W[WORK_F], W[WORK_NUDOT]
    _, _, rot, rates = assemble(t, y, P, D, M, f, W)
    M_w[:, :] = M
    derivative(y, P, M, f, nudot, out, rot, rates)
    flat.unlock(rigid.locked_fin(P), M_w)
    K[:, :] = 0.0
    B[:, :] = 0.0
    nb = n_segments(P) - 1
    for panel in range(4):
        first = N_SPATIAL_NU + panel * nb
        for jj in range(nb):
            K[first + jj, first + jj] = flex(P, F_K + jj)
            for ii in range(nb):
                B[first + jj, first + ii] = flex(P, F_B + jj * nb + ii)


@njit(cache=True)
def stiff_slots(P):
    """``(vel, pos)`` of the implicit driver (rule 2): the state slot of each entry of nu and
    that of the bending angle whose rate it is (-1 for the rigid robot's entries)."""
    nb4 = 4 * (n_segments(P) - 1)
    vel = np.empty(N_SPATIAL_NU + nb4, dtype=np.int64)
    pos = np.full(N_SPATIAL_NU + nb4, -1, dtype=np.int64)
    for c in range(N_SPATIAL_NU):
        vel[c] = K_NU + c
    for i in range(nb4):
        vel[N_SPATIAL_NU + i] = N_SPATIAL_STATE + nb4 + i
        pos[N_SPATIAL_NU + i] = N_SPATIAL_STATE + i
    return vel, pos


@njit(cache=True, inline="always")
def solve(P, M, f, x):
    """Solve ``M x = f`` into ``x`` (both overwritten): on every bending mode, or on the
    lowest ``panel.modes`` clamped ones (:func:`foldfin.model.flexible.modes.solve_modes`)."""
    if int(P[OFF_FLEX + F_KEEP]) > 0:
        solve_modes(P, OFF_FLEX, N_SPATIAL_NU, M, f, x)
    else:
        engine.solve_in_place(M, f, x)


@njit(cache=True, inline="always")
def derivative(y, P, M, f, nudot, out, rot, rates):
    """dy/dt into ``out`` from the assembled ``M nu' = f`` (both overwritten), ``rot`` and
    ``rates`` from :func:`assemble`."""
    solve(P, M, f, nudot)
    j = rigid.locked_fin(P)
    if j >= 0:
        nudot[j] = 0.0
    q = y[K_QUATERNION:K_QUATERNION + 4]
    for i in range(3):
        out[K_X + i] = rot[i, 0] * y[K_NU] + rot[i, 1] * y[K_NU + 1] + rot[i, 2] * y[K_NU + 2]
    out[K_QUATERNION:K_QUATERNION + 4] = quaternion_rate(
        q, y[K_NU + 3:K_NU + 6], P[rigid.OFF_BODY + kinetics.P_GAIN])
    for i in range(N_Q_FIN):
        out[K_Q_FIN + i] = y[K_NU + N_SPATIAL_BODY + i]
    for i in range(N_SPATIAL_NU):
        out[K_NU + i] = nudot[i]
    out[K_MOD] = y[K_Q_FIN] + P[P_THETA_REF]
    out[K_MOD + 1] = y[K_Q_FIN + 3] - P[P_THETA_REF]
    out[K_SLIDER] = rates[4]
    out[K_BETA_L] = rates[0]
    out[K_BETA_L + 1] = rates[2]
    nb4 = 4 * (n_segments(P) - 1)
    for i in range(nb4):
        out[N_SPATIAL_STATE + i] = y[N_SPATIAL_STATE + nb4 + i]
        out[N_SPATIAL_STATE + nb4 + i] = nudot[N_SPATIAL_NU + i]


@njit(cache=True)
def evaluate(t, y, P, D, W, nudot, outputs):
    """Accelerations ``nudot`` and the channels ``outputs`` (``layout.SPATIAL_OUTPUT_TABLE``)
    of the six-DOF robot with bending panels."""
    M, f = W[WORK_M], W[WORK_F]
    tau_l, tau_r, rot, rates = assemble(t, y, P, D, M, f, W)
    solve(P, M, f, nudot)
    j = rigid.locked_fin(P)
    if j >= 0:
        if j == J_THETA:
            tau_l = nudot[j]
        else:
            tau_r = nudot[j]
        nudot[j] = 0.0
    outputs[:] = 0.0
    outputs[O_TAU_L] = tau_l
    outputs[O_TAU_R] = tau_r
    outputs[rigid.I_THRUST_Z] = strip_pass(y, P, M, f, W, nudot, outputs, np.bool_(False),
                                           rot, rates)
    outputs[O_POWER_IN] = tau_r * y[K_NU + J_THETA + 3] + tau_l * y[K_NU + J_THETA]
    outputs[O_POWER_OUT] = outputs[O_THRUST_X] * y[K_NU]
    B = P[rigid.OFF_BODY:rigid.OFF_ROBOT]
    nu_r = y[K_NU:K_NU + 6].copy()
    if int(P[P_CURRENT_KIND]) != CURRENT_NONE:
        v_c = rigid.water_in_body(P, y, rot, (0.0, 0.0, 0.0))
        for i in range(3):
            nu_r[i] -= v_c[i]
    hull = hull_damping(nu_r, B[kinetics.P_RHO], B[kinetics.P_AREA], B[kinetics.P_CD],
                        B[kinetics.P_CL], B[kinetics.P_CYAW], B[kinetics.P_CPITCH],
                        B[kinetics.P_KP], B[kinetics.P_KPP])
    outputs[O_DRAG_POWER_BODY] = np.dot(np.array(hull), nu_r)
    angles = euler_angles(y[K_QUATERNION:K_QUATERNION + 4])
    outputs[rigid.I_ROLL] = angles[0]
    outputs[rigid.I_PITCH] = angles[1]
    outputs[rigid.I_DEPTH] = -y[K_X + 2]


@njit(cache=True)
def terms(t, y, P, D, W, M, f):
    """``M`` and ``f`` at ``(t, y)`` (for the tests)."""
    assemble(t, y, P, D, M, f, W)
