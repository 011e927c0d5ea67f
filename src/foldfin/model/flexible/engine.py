"""The compiled engine of the planar robot with bending panels: ``M(q) nu' = f(q, nu, t)``.

The body, the drive, the hinge stops and the rubber joints are the planar engine's own
pieces (:func:`foldfin.model.engine.body_terms`, :func:`~foldfin.model.engine.hinge_terms`,
:func:`~foldfin.model.engine.rubber_joint`, :func:`~foldfin.model.engine.lock_fin`); what
differs is the fins' tree. Each fin is its hinge base and, per panel, ``n`` rigid segments
(:mod:`foldfin.model.flexible.segments`) whose absolute fold angles about the span axis ``u``
are ``Phi_j = gamma + beta_1 + ... + beta_j``. Everything is written in body-frame vectors
(docs/model.md, "Flexible panels"):

* ``u = -(cos th, sin th, 0)``, ``n_H = e_z x u``; a panel's chord direction
  ``e(Phi) = s_k (-sin Phi n_H + cos Phi e_z)`` and normal ``n(Phi) = u x e = de/dPhi``
  (``s_k`` = +1 upper, -1 lower panel), as A1-A6 give them for the rigid panel;
* the rigid-body terms by Kane's method with the body's quasi-velocities: for each part,
  ``M += m Jv^T Jv + Jw^T I Jw`` and ``f -= m Jv^T a_b + Jw^T (I alpha_b + w x I w)``, with
  ``Jv``, ``Jw`` the partial velocities of its centroid and of its rotation and ``a_b``,
  ``alpha_b`` the velocity-product parts of their inertial accelerations resolved in the body
  frame;
* Morison strips (Eqs. 1-2) on every segment: the chord portion of the segment at each span
  station, at the portion's centre, its added mass in ``M``;
* the bending springs and the loss factor's dampers on the bending rows; each segment's
  weight less its buoyancy at its centroid (Eq. 7's term, segment by segment).

With one segment per panel this is the rigid model (the tests compare it with the generated
code to round-off); the runs of ``panel.segments = 1`` use :mod:`foldfin.model.engine`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.config.params import MAX_SEGMENTS
from foldfin.model.engine import (
    body_terms,
    current_in_body,
    hinge_terms,
    lock_fin,
    locked_fin,
    rubber_joint,
    solve_in_place,
)
from foldfin.model.flexible.chain import (
    acceleration_along,
    add_part,
    axes_tensor,
    fold_frames,
    lever_sums,
    segment_edges,
    segment_point,
)
from foldfin.model.flexible.modes import expand, project_fins
from foldfin.model.flexible.packing import (
    F_B,
    F_CHORD_C,
    F_HINGE_I,
    F_INERTIA,
    F_K,
    F_KEEP,
    F_MASS,
    F_MODE_COUNT,
    F_MODES,
    F_N,
    F_N_STRIPS,
    F_SPAN_C,
    F_STRIPS,
    F_WEIGHT,
    MAX_MODE_ROWS,
)
from foldfin.model.kernels.body_hydro import body_fluid_forces
from foldfin.model.kernels.current import CURRENT_NONE
from foldfin.model.kernels.morison import strip_coefficients, strip_drag
from foldfin.model.layout import (
    DOT_OFFSET,
    FIN_STRIDE,
    G_A1,
    G_B1,
    G_BH,
    G_CH,
    G_DP,
    G_DS,
    G_L,
    G_L0,
    G_MH,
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
    J_V_X,
    J_V_Y,
    N_BODY,
    N_NU,
    N_Q_FIN,
    N_STATE,
    O_DRAG_POWER_BODY,
    O_DRAG_POWER_HL,
    O_POWER_IN,
    O_POWER_MECH,
    O_POWER_OUT,
    O_TAU_L,
    O_TAU_R,
    O_THRUST_L,
    O_THRUST_X,
)
from foldfin.model.packing import (
    BODY_DRAG_PRINTED,
    COUPLING_FULL,
    P_AREA,
    P_BODY_DRAG,
    P_C_DRAG,
    P_C_DRAG_BODY,
    P_C_INERTIA,
    P_C_LIFT_BODY,
    P_C_MOMENT_BODY,
    P_COUPLING,
    P_CURRENT_KIND,
    P_N_GAUSS,
    P_NODES,
    P_RHO,
    P_THETA_REF,
    P_WEIGHTS,
)

MAX_COLS = 4 + MAX_SEGMENTS
"""Columns a point of a fin moves with: v_x, v_y, omega_z, theta, gamma and the bending
rates of its panel (at most MAX_SEGMENTS - 1)."""

UNROLLED_SEGMENTS = 4
"""The ``panel.segments`` whose right-hand side (:func:`rhs`) is compiled a second time with
the segment count a constant, so that the compiler unrolls the loops over segments, bending
rates and columns: the recommended n (docs/model.md, "Flexible panels"), about 0.7 us
(13 %) less per call than the code for any n, which every other n runs (the same arithmetic
in the same order: bitwise the same derivative, ``tests/model/test_flexible_engine.py``)."""

# --- the work space W: a tuple of arrays ---------------------------------------------------
(WORK_M, WORK_F, WORK_NUDOT, WORK_COLS, WORK_JV, WORK_JW, WORK_FRAME, WORK_RATES,
 WORK_GBAR, WORK_IJW, WORK_POINTS, WORK_POINT_TERMS, WORK_MODE, WORK_EDGES,
 WORK_LEVERS, WORK_BLOCK, WORK_MODE_BLOCK, WORK_SUMS) = range(18)


def new_work(n_nu: int) -> tuple[np.ndarray, ...]:
    """The work space of :func:`rhs` and :func:`evaluate` for a generalised velocity of
    ``n_nu`` entries: scratch arrays (float64, SI units; the
    columns of a point int64; meaningless between calls). The panels' kinematics
    (:func:`panel_kinematics`: ``WORK_FRAME``, ``WORK_RATES``, ``WORK_EDGES``, ``WORK_LEVERS``,
    ``WORK_SUMS``) hold one set per panel (L1, L2, R1, R2) on their first axis."""
    return (np.zeros((n_nu, n_nu)), np.zeros(n_nu), np.zeros(n_nu),
            np.zeros(MAX_COLS, dtype=np.int64),
            np.zeros((3, MAX_COLS)), np.zeros((3, MAX_COLS)),
            np.zeros((4, 2, MAX_SEGMENTS, 3)), np.zeros((4, MAX_SEGMENTS)), np.zeros(MAX_COLS),
            np.zeros((3, MAX_COLS)), np.zeros((2 * MAX_SEGMENTS, MAX_COLS)),
            np.zeros((5, MAX_SEGMENTS)), np.zeros(MAX_COLS), np.zeros((4, MAX_SEGMENTS, 9)),
            np.zeros((4, MAX_SEGMENTS, MAX_SEGMENTS)), np.zeros((MAX_COLS, MAX_COLS)),
            np.zeros((MAX_COLS, MAX_COLS)), np.zeros((4, MAX_SEGMENTS + 1, 3)))


@njit(cache=True, inline="always")
def bend_slot(nb, panel, j):
    """State slot of bending angle ``j`` (1 .. nb) of ``panel`` (0 .. 3: L1, L2, R1, R2), for
    ``nb`` bending joints per panel."""
    return N_STATE + panel * nb + j - 1


@njit(cache=True, inline="always")
def bend_col(nb, panel, j):
    """Its column of ``M`` (its rate's entry in nu)."""
    return N_NU + panel * nb + j - 1


@njit(cache=True, inline="always")
def speed(y, nb, col):
    """The entry ``col`` of the generalised velocity nu (m/s or rad/s) in the state ``y`` of
    the robot with ``nb`` bending joints per panel."""
    if col < N_NU:
        return y[I_NU + col]
    return y[N_STATE + 4 * nb + col - N_NU]


@njit(cache=True, inline="always")
def panel_frames(y, n, fin, k, ct, st, frame, rates):
    """Fill ``frame[0, j]`` with the chord direction e_j and ``frame[1, j]`` with the normal
    n_j (body frame) of each segment j of panel ``k`` (0 upper, 1 lower) of fin ``fin``
    (``ct``, ``st``: cos and sin of its hinge angle; ``n`` segments a panel), and ``rates[j]``
    with its fold rate Phi_j' (rad/s) (:func:`foldfin.model.flexible.chain.fold_frames`)."""
    i_ga = I_GAMMA_L1 + FIN_STRIDE * fin + k
    fold_frames(st, -ct, y[i_ga], y[i_ga + DOT_OFFSET], y,
                bend_slot(n - 1, 2 * fin + k, 1), 4 * (n - 1), n, k, frame, rates)


@njit(cache=True, inline="always")
def panel_kinematics(y, P, W, n):
    """Each panel's segment kinematics at the state ``y``, once for :func:`rigid_terms` and
    :func:`strip_pass`: its frames and fold rates (:func:`panel_frames`), its segments'
    inner edges and their levers' normal projections
    (:func:`foldfin.model.flexible.chain.segment_edges`) and its levers' backward sums
    (:func:`~foldfin.model.flexible.chain.lever_sums`), panel ``2 fin + k`` on the first axis
    of ``W``'s arrays; ``n`` segments a panel."""
    frames, rates, edges, levers, sums = W[WORK_FRAME], W[WORK_RATES], W[WORK_EDGES], \
        W[WORK_LEVERS], W[WORK_SUMS]
    for fin in range(2):
        th = y[I_THETA_L + FIN_STRIDE * fin]
        ct, st = math.cos(th), math.sin(th)
        for k in range(2):
            p = 2 * fin + k
            panel_frames(y, n, fin, k, ct, st, frames[p], rates[p])
            segment_edges(k, n, P, 0, frames[p], rates[p], edges[p], levers[p])
            lever_sums(n, P, 0, frames[p], sums[p])


@njit(cache=True, inline="always")
def point_motion(thd, wz, vbx, vby, a1, sy, d, w, cv):
    """The planar motion of a fin point at ``d`` (m) from the shaft of a fin (body frame; the
    shaft at ``(a1, sy)``, m), which the folds move at ``w`` (m/s) with the velocity-product
    term ``cv`` (m/s^2) (:func:`foldfin.model.flexible.chain.segment_point`), for the hinge
    rate ``thd`` (rad/s), the body's ``w_z`` (rad/s) and ``v_b = (vbx, vby)`` (m/s). Returns
    (x, y, v_x, v_y, a_x, a_y): its body-frame position (m), velocity (m/s) and the
    velocity-product part ``a_b`` of its inertial acceleration (m/s^2; the z entries are
    ``w[2]`` and ``cv[2]``)."""
    dx, dy = d[0], d[1]
    px, py = a1 + dx, sy + dy
    # relative velocity x_rel' = th' e_z x d + w; velocity v = v_b + w_z e_z x x + x_rel'
    rx, ry = -thd * dy + w[0], thd * dx + w[1]
    vx = vbx - wz * py + rx
    vy = vby + wz * px + ry
    # a_b = (w_z + th') e_z x x_rel' + th' e_z x w - sum h Phi'^2 e + w_z e_z x v
    s = wz + thd
    ax = -s * ry - thd * w[1] + cv[0] - wz * vy
    ay = s * rx + thd * w[0] + cv[1] + wz * vx
    return px, py, vx, vy, ax, ay


@njit(cache=True, inline="always")
def part_motion(y, P, fin, d, w, cv, phid, hx, hy, jv):
    """The body and hinge columns of a fin part's centroid and its velocity-product terms.

    The centroid lies at ``d`` (m) from the shaft of fin ``fin`` in the body frame, the folds
    move it at ``w`` (m/s) with the velocity-product term ``cv`` (m/s^2)
    (:func:`foldfin.model.flexible.chain.segment_point`; zero on the hinge base) and the part
    folds at ``phid`` = Phi_j' (rad/s) about the span axis ``u``; ``n_H = (hx, hy, 0)``.
    Writes the yaw and hinge columns' partial velocities ``jv[:2, 2]``, ``jv[:2, 3]`` (the
    surge and sway columns' and their z entries are constant: :func:`rigid_terms`). Returns
    (a_x, a_y, a_z, al_x, al_y, s): the velocity-product part of the centroid's inertial
    acceleration (m/s^2, :func:`point_motion`), that of the part's angular acceleration
    ``s Phi_j' n_H`` (rad/s^2) and ``s = w_z + th'`` (rad/s), the part's rotation being
    ``s e_z + Phi_j' u``."""
    thd = y[I_THETA_L_DOT + FIN_STRIDE * fin]
    wz = y[I_OMEGA_Z]
    sy = P[G_B1] if fin == 0 else -P[G_B1]
    px, py, _, _, ax, ay = point_motion(thd, wz, y[I_V_X], y[I_V_Y], P[G_A1], sy, d, w, cv)
    jv[0, 2], jv[1, 2] = -py, px
    jv[0, 3], jv[1, 3] = -d[1], d[0]
    s = wz + thd
    return ax, ay, cv[2], s * phid * hx, s * phid * hy, s


@njit(cache=True, inline="always")
def rigid_terms(y, P, M, f, W, n):
    """The fins' rigid-body inertia (Eqs. 5-10 for the segmented tree) added to ``M`` and
    ``f``; with the paper's coupling only on the fin rows. One loop over a fin's parts (its
    hinge bar, then each panel's segments), so that the Kane terms are compiled once; each
    segment's centroid from its panel's kinematics (:func:`panel_kinematics`, taken at
    ``y``): its position and the folds' terms from
    :func:`~foldfin.model.flexible.chain.segment_point`, fold column i's lever ``sums[i] -
    sums[j] + c n_j`` from :func:`~foldfin.model.flexible.chain.lever_sums`; ``n`` segments a
    panel."""
    first = 0 if int(P[P_COUPLING]) == COUPLING_FULL else N_BODY
    cols, jv, jw, ijw = W[WORK_COLS], W[WORK_JV], W[WORK_JW], W[WORK_IJW]
    frames, rates, edges, sums = W[WORK_FRAME], W[WORK_RATES], W[WORK_EDGES], W[WORK_SUMS]
    # the columns every part shares: surge, sway, then yaw and hinge (rotation e_z)
    jv[0, 0], jv[1, 0], jv[2, 0] = 1.0, 0.0, 0.0
    jv[0, 1], jv[1, 1], jv[2, 1] = 0.0, 1.0, 0.0
    jv[2, 2], jv[2, 3] = 0.0, 0.0
    for c in range(4):
        jw[0, c], jw[1, c], jw[2, c] = 0.0, 0.0, 0.0 if c < 2 else 1.0
    zero = (0.0, 0.0, 0.0)
    for fin in range(2):
        th = y[I_THETA_L + FIN_STRIDE * fin]
        ct, st = math.cos(th), math.sin(th)
        ux, uy = -ct, -st
        u = (ux, uy, 0.0)
        hn = (st, -ct, 0.0)  # n_H = e_z x u
        j_th = J_THETA_L_DOT + FIN_STRIDE * fin
        cols[0], cols[1], cols[2], cols[3] = J_V_X, J_V_Y, J_OMEGA_Z, j_th
        for c in range(4, 4 + n):  # a fold column's rotation partial is u
            jw[0, c], jw[1, c], jw[2, c] = ux, uy, 0.0
        for part in range(-1, 2 * n):  # -1: the hinge bar; then segment j of panel k
            if part < 0:
                radius = P[G_CH]
                d, w, cv, phid, nc = (radius * ux, radius * uy, 0.0), zero, zero, 0.0, 4
                mass = P[G_MH]
                i_a, i_b, i_c, i_ab = P[F_HINGE_I], P[F_HINGE_I + 1], P[F_HINGE_I + 2], 0.0
                b, c = (0.0, 0.0, 1.0), hn
            else:
                k, j = part // n, part % n
                p = 2 * fin + k
                frame = frames[p]
                if j == 0:
                    cols[4] = j_th + 1 + k
                    for i in range(1, n):
                        cols[4 + i] = bend_col(n - 1, p, i)
                radius, chord = P[G_L0] + P[F_SPAN_C + j], P[F_CHORD_C + j]
                point = segment_point(ux, uy, j, radius, chord, frame, rates[p], edges[p])
                d, w, cv, phid, nc = point[0:3], point[3:6], point[6:9], rates[p, j], 5 + j
                b = (frame[0, j, 0], frame[0, j, 1], frame[0, j, 2])
                c = (frame[1, j, 0], frame[1, j, 1], frame[1, j, 2])
                ox = chord * c[0] - sums[p, j, 0]
                oy = chord * c[1] - sums[p, j, 1]
                oz = chord * c[2] - sums[p, j, 2]
                for i in range(j + 1):
                    jv[0, 4 + i] = sums[p, i, 0] + ox
                    jv[1, 4 + i] = sums[p, i, 1] + oy
                    jv[2, 4 + i] = sums[p, i, 2] + oz
                mass = P[F_MASS + j]
                base = F_INERTIA + 4 * j
                i_a, i_b, i_c, i_ab = P[base], P[base + 1], P[base + 2], P[base + 3]
            ax, ay, az, alx, aly, s = part_motion(y, P, fin, d, w, cv, phid, hn[0], hn[1], jv)
            tensor = axes_tensor(i_a, u, i_b, b, i_c, c, i_ab)
            add_part(M, f, first, cols, nc, jv, jw, ijw, mass, (ax, ay, az), (alx, aly, 0.0),
                     (phid * ux, phid * uy, s), tensor)
            if part >= 0:
                # weight less buoyancy at the centroid, along -e_z (its generalised forces
                # on the fin rows; the planar body carries no vertical load)
                wgt = P[F_WEIGHT + j]
                for r in range(4, nc):
                    f[cols[r]] -= wgt * jv[2, r]


@njit(cache=True, inline="always")
def chord_mode(P, off, i, r, count, points, terms, nc, mode):
    """Row r of the chordwise added mass of the strip at span station ``i`` (its factor in
    ``F_MODES``, ``off`` slots into ``P``): fills ``mode[:nc]`` with its partials in nu from
    those of the ``count`` points' normal velocities and half-chord slopes (``points`` rows
    q and MAX_SEGMENTS + q) and returns its velocity-product acceleration (m/s^2) and its
    velocity relative to the water (m/s) from the points' ``terms`` (:func:`store_point`)."""
    base = off + F_MODES + (i * MAX_MODE_ROWS + r) * 2 * MAX_SEGMENTS
    for c in range(nc):
        acc = 0.0
        for q in range(count):
            acc += P[base + q] * points[q, c] + P[base + MAX_SEGMENTS + q] \
                * points[MAX_SEGMENTS + q, c]
        mode[c] = acc
    h, relative = 0.0, 0.0
    for q in range(count):
        h += P[base + q] * terms[0, q] + P[base + MAX_SEGMENTS + q] * terms[1, q]
        relative += P[base + q] * (terms[3, q] - terms[2, q]) \
            + P[base + MAX_SEGMENTS + q] * terms[4, q]
    return h, relative


@njit(cache=True, inline="always")
def store_point(q, nc, half, nx, ny, nz, ux, uy, uz, ex, ey, ez, jv, jw, ax, ay, az, alx, aly,
                alz, wx, wy, wz, velocity, water, points, terms):
    """Point q of a strip for its chordwise added mass: the partials (in nu) of its normal
    velocity and of ``half`` (the half-chord, m) times that velocity's slope along the chord,
    ``Omega . u`` (``e x n = u`` for the segment's chord e, normal n and span u), and the
    velocity-product parts of both (``alpha . u + (Omega . n) (Omega . e)``; ``Omega`` the
    segment's angular velocity, ``alpha`` its angular acceleration's velocity-product part),
    and the values: the point's normal ``velocity`` and the water's ``water`` (m/s, taken
    uniform along the segment), and ``half`` times the slope (m/s): ``terms`` rows 0 .. 4."""
    for c in range(points.shape[1]):
        if c < nc:
            points[q, c] = nx * jv[0, c] + ny * jv[1, c] + nz * jv[2, c]
            points[MAX_SEGMENTS + q, c] = half * (ux * jw[0, c] + uy * jw[1, c]
                                                  + uz * jw[2, c])
        else:
            points[q, c] = 0.0
            points[MAX_SEGMENTS + q, c] = 0.0
    terms[0, q] = nx * ax + ny * ay + nz * az
    terms[1, q] = half * (alx * ux + aly * uy + alz * uz
                          + (wx * nx + wy * ny + wz * nz) * (wx * ex + wy * ey + wz * ez))
    terms[2, q] = water
    terms[3, q] = velocity
    terms[4, q] = half * (wx * ux + wy * uy + wz * uz)


@njit(cache=True, inline="always")
def store_normal_point(q, j, half, uu, nx, ny, nz, ux, uy, ex, ey, ez, phid, s, hx, hy, g2, g3,
                       levers, chord, an, velocity, water, points, terms):
    """:func:`store_point` for a point of segment ``j`` of a planar panel, from its normal
    partials (surge ``nx``, sway ``ny``, yaw ``g2``, hinge ``g3``, fold column i
    ``levers[j, i] + chord``; m) and its part's rotation ``s e_z + phid u`` (``s = w_z + th'``,
    ``phid`` = Phi_j', rad/s; its velocity-product angular acceleration ``s phid n_H``,
    ``n_H = (hx, hy, 0)``): a fold column's rotation partial is ``u`` (``uu = u . u``), the
    body's and the hinge's ``e_z`` or nothing, whose slope along the chord ``. u`` is 0."""
    for c in range(points.shape[1]):
        points[q, c] = 0.0
        points[MAX_SEGMENTS + q, c] = 0.0
    points[q, 0], points[q, 1], points[q, 2], points[q, 3] = nx, ny, g2, g3
    for c in range(j + 1):
        points[q, 4 + c] = levers[j, c] + chord
        points[MAX_SEGMENTS + q, 4 + c] = half * uu
    wn = phid * (ux * nx + uy * ny) + s * nz
    we = phid * (ux * ex + uy * ey) + s * ez
    terms[0, q] = an
    terms[1, q] = half * (s * phid * (hx * ux + hy * uy) + wn * we)
    terms[2, q] = water
    terms[3, q] = velocity
    terms[4, q] = half * phid * uu


@njit(cache=True, inline="always")
def load_along(M, f, cols, nc, g, force, mass, sy, a1, full):
    """A strip's load on the generalised speeds whose partials along its normal motion are
    ``g`` (its mean, or one chordwise mode): ``force`` (N) along them in ``f`` and ``mass``
    (kg) as ``mass g g^T`` in ``M``. With the paper's coupling the body rows take the
    resultant at the shaft (Eq. 12): surge ``g_x``, sway ``g_y``, yaw ``a_1 g_y - s_y g_x``
    (``s_y`` the fin's shaft offset, m; ``a_1`` the shaft's distance ahead, m)."""
    for r in range(nc):
        row = cols[r]
        if r < 3 and not full:
            proj = g[0] if r == 0 else (g[1] if r == 1 else a1 * g[1] - sy * g[0])
        else:
            proj = g[r]
        f[row] += proj * force
        for c in range(nc):
            M[row, cols[c]] += mass * proj * g[c]


@njit(cache=True, inline="always")
def load_block(block, f, cols, nc, g, force, mass, sy, a1, full):
    """:func:`load_along` with the mass term added to ``block`` (kg, m, m^2: the panel's
    columns ``cols[:nc]`` in their local order) instead of ``M``; :func:`scatter_block` adds
    the block to ``M`` once per panel."""
    for r in range(nc):
        if r < 3 and not full:
            proj = g[0] if r == 0 else (g[1] if r == 1 else a1 * g[1] - sy * g[0])
        else:
            proj = g[r]
        f[cols[r]] += proj * force
        scaled = mass * proj
        for c in range(nc):
            block[r, c] += scaled * g[c]


@njit(cache=True, inline="always")
def scatter_block(M, cols, nc, block):
    """Add ``block[:nc, :nc]`` to ``M`` at the columns ``cols`` and clear it."""
    for r in range(nc):
        row = cols[r]
        for c in range(nc):
            M[row, cols[c]] += block[r, c]
            block[r, c] = 0.0


@njit(cache=True, inline="always")
def strip_point(thd, wz, vbx, vby, a1, sy, d, w, cv, nx, ny, nz):
    """A strip point's motion along the normal ``(nx, ny, nz)`` of its part, from its
    :func:`point_motion` (the same arguments). Returns (x, y, g_omega, g_theta, a_n, v_n): the
    point's body-frame position (m), the normal partials of its yaw and hinge columns (m; those
    of surge and sway are ``nx``, ``ny``), the normal component of the velocity-product part
    of its inertial acceleration (m/s^2) and its normal velocity (m/s)."""
    px, py, vx, vy, ax, ay = point_motion(thd, wz, vbx, vby, a1, sy, d, w, cv)
    return (px, py, ny * px - nx * py, ny * d[0] - nx * d[1], nx * ax + ny * ay + nz * cv[2],
            nx * vx + ny * vy + nz * w[2])


@njit(cache=True)
def strip_pass(y, P, M, f, W, nudot, outputs, assembling):
    """:func:`strip_loads` for the panels' segment count in ``P``."""
    strip_loads(y, P, M, f, W, nudot, outputs, assembling, int(P[F_N]) - 1)


@njit(cache=True, inline="always")
def strip_loads(y, P, M, f, W, nudot, outputs, assembling, nb):
    """Every Morison strip of the hinge bases and the panels (Eqs. 1-4, 13).

    A panel strip (span station l, chord d(l)) spans several segments; its drag and added
    mass are the rigid panel's (Eqs. 1-2, chord d(l)) on the strip's mean normal velocity
    ``v = sum_j (p_j / d) n_j . v(x_j)`` (m/s; ``p_j`` the chord portion of segment j, m,
    ``x_j`` its centre, ``n_j`` its normal), and load the segments as a uniform pressure, so
    that the strip's generalised force is ``F g`` (N) with ``g = sum_j (p_j / d) dv_j/dnu`` and
    its added mass ``mu g g^T`` (kg; docs/model.md, "Flexible panels": a straight panel is
    loaded exactly as the rigid one). Under ``panel.added_mass = "potential"`` each strip's
    chordwise modes m >= 3 (:func:`chord_mode`) add their potential-flow added mass
    ``rho pi (d/2)^2 dl / m`` (:func:`foldfin.model.flexible.segments.chord_modes`) in the
    same way, on the partials and acceleration of each row of its factor.

    Each panel's segment kinematics are :func:`panel_kinematics`' at ``y`` (taken by the
    caller: :func:`assemble`); a point ``x_j`` is then affine in
    its span radius and chord (:func:`~foldfin.model.flexible.chain.segment_point`,
    :func:`strip_point`), and its fold columns' normal partials are the edge's lever
    projections plus its chord. A panel's strips add their mass terms to a block on its
    columns (:func:`load_block`), their chordwise modes to another, and each block is added
    to ``M`` once per panel (the modes' last: ``M`` less the strip law's is theirs to one
    rounding).

    ``assembling``: add each strip's generalised forces to ``f`` and its added mass to ``M``;
    otherwise, with the solved accelerations ``nudot``, add each fin's thrust T_K (N), the
    power the fins give the fluid (W) and each part's drag power (W) to ``outputs``. A
    strip's drag reads its normal velocity relative to the water (the current at each point);
    with the paper's coupling its force reaches the body rows as if applied at the shaft
    (Eq. 12). ``nb``: the bending joints of a panel.
    """
    full = int(P[P_COUPLING]) == COUPLING_FULL
    n_g = int(P[P_N_GAUSS])
    rows = int(P[F_N_STRIPS])
    rho, c_a, c_d = P[P_RHO], P[P_C_INERTIA], P[P_C_DRAG]
    a1 = P[G_A1]
    flowing = int(P[P_CURRENT_KIND]) != CURRENT_NONE
    c_psi, s_psi = math.cos(y[I_PSI]), math.sin(y[I_PSI])
    cols, frames, rates_p = W[WORK_COLS], W[WORK_FRAME], W[WORK_RATES]
    edges_p, levers_p, block, mode_block = W[WORK_EDGES], W[WORK_LEVERS], W[WORK_BLOCK], \
        W[WORK_MODE_BLOCK]
    gbar = W[WORK_GBAR]
    points_g, terms, mode = W[WORK_POINTS], W[WORK_POINT_TERMS], W[WORK_MODE]
    hinge_len = P[G_L0] + P[G_L]
    wz, vbx, vby = y[I_OMEGA_Z], y[I_V_X], y[I_V_Y]
    zero = (0.0, 0.0, 0.0)
    for fin in range(2):
        sy = P[G_B1] if fin == 0 else -P[G_B1]
        th = y[I_THETA_L + FIN_STRIDE * fin]
        thd = y[I_THETA_L_DOT + FIN_STRIDE * fin]
        ct, st = math.cos(th), math.sin(th)
        ux, uy = -ct, -st
        hx, hy = st, -ct
        uu = ux * ux + uy * uy  # u . jw of a fold column (jw = u)
        j_th = J_THETA_L_DOT + FIN_STRIDE * fin
        cols[0], cols[1], cols[2], cols[3] = J_V_X, J_V_Y, J_OMEGA_Z, j_th
        for k in range(-1, 2):
            row = 0
            any_modes = False
            p = 2 * fin + max(k, 0)
            frame, rates, edges, levers = frames[p], rates_p[p], edges_p[p], levers_p[p]
            if k >= 0:
                first_bend = bend_col(nb, 2 * fin + k, 1)
                cols[4] = j_th + 1 + k
                for i in range(1, nb + 1):
                    cols[4 + i] = first_bend + i - 1
            for i in range(n_g):
                # the strip's mean partials gbar, velocity-product term h, current ucn
                for c in range(MAX_COLS):
                    gbar[c] = 0.0
                h = 0.0
                ucn = 0.0
                nc = 4
                modes = 0
                q = 0  # the strip's points on segments
                if k < 0:  # a hinge strip: one point, on the hinge normal
                    dl, width = P[P_WEIGHTS + i] * hinge_len, P[G_BH]
                    radius = P[P_NODES + i] * hinge_len
                    px, py, g2, g3, h, _ = strip_point(
                        thd, wz, vbx, vby, a1, sy, (radius * ux, radius * uy, 0.0),
                        zero, zero, hx, hy, 0.0)
                    gbar[0], gbar[1], gbar[2], gbar[3] = hx, hy, g2, g3
                    if flowing:
                        ubx, uby = current_in_body(y, P, px, py, c_psi, s_psi)
                        ucn = hx * ubx + hy * uby
                else:  # a panel strip: a point on each segment it crosses
                    modes = int(P[F_MODE_COUNT + i])
                    any_modes = any_modes or modes > 0
                    base = F_STRIPS + 5 * row
                    dl = P[base + 3]
                    width = P[G_DS] + P[base + 2] * (P[G_DP] - P[G_DS]) / P[G_L]
                    radius = P[G_L0] + P[base + 2]
                    while row < rows and int(P[F_STRIPS + 5 * row]) == i:
                        base = F_STRIPS + 5 * row
                        j = int(P[base + 1])
                        portion = P[base + 4]
                        chord = 0.5 * portion
                        share = portion / width
                        nx, ny, nz = frame[1, j, 0], frame[1, j, 1], frame[1, j, 2]
                        point = segment_point(ux, uy, j, radius, chord, frame, rates, edges)
                        px, py, g2, g3, an, vn_point = strip_point(
                            thd, wz, vbx, vby, a1, sy, point[0:3], point[3:6],
                            point[6:9], nx, ny, nz)
                        gbar[0] += share * nx
                        gbar[1] += share * ny
                        gbar[2] += share * g2
                        gbar[3] += share * g3
                        for c in range(j + 1):
                            gbar[4 + c] += share * (levers[j, c] + chord)
                        h += share * an
                        water = 0.0
                        if flowing:
                            ubx, uby = current_in_body(y, P, px, py, c_psi, s_psi)
                            water = nx * ubx + ny * uby
                            ucn += share * water
                        nc = max(nc, 5 + j)
                        if modes > 0:
                            store_normal_point(q, j, 0.5 * width, uu, nx, ny, nz, ux, uy,
                                               frame[0, j, 0], frame[0, j, 1], frame[0, j, 2],
                                               rates[j], thd + wz, hx, hy, g2, g3, levers,
                                               chord, an, vn_point, water, points_g, terms)
                        q += 1
                        row += 1
                vn = -ucn
                for c in range(nc):
                    vn += gbar[c] * speed(y, nb, cols[c])
                mu, delta = strip_coefficients(width, dl, rho, c_a, c_d)
                drag = strip_drag(vn, delta)
                if assembling and k < 0:
                    load_along(M, f, cols, nc, gbar, drag - mu * h, mu, sy, a1, full)
                elif assembling:
                    load_block(block, f, cols, nc, gbar, drag - mu * h, mu, sy, a1, full)
                else:
                    force = drag - mu * acceleration_along(gbar, cols, nc, nudot, h)
                    outputs[O_THRUST_L + fin] += force * (gbar[0] * hx + gbar[1] * hy)
                    outputs[O_POWER_MECH] -= force * vn
                    outputs[O_DRAG_POWER_HL + 3 * fin + k + 1] += drag * vn
                mu_m = 0.25 * math.pi * rho * width * width * dl  # the 1/m are in the factor
                for r in range(modes):
                    hm, wm = chord_mode(P, 0, i, r, q, points_g, terms, nc, mode)
                    if assembling:
                        load_block(mode_block, f, cols, nc, mode, -mu_m * hm, mu_m, sy, a1,
                                   full)
                    else:
                        force = -mu_m * acceleration_along(mode, cols, nc, nudot, hm)
                        outputs[O_THRUST_L + fin] += force * (mode[0] * hx + mode[1] * hy)
                        outputs[O_POWER_MECH] -= force * wm
            if assembling and k >= 0:
                scatter_block(M, cols, 5 + nb, block)
                if any_modes:
                    scatter_block(M, cols, 5 + nb, mode_block)


@njit(cache=True, inline="always")
def bending_terms(y, P, f, nb):
    """The bending springs and the loss factor's dampers (N m) on the bending rows of
    ``f`` (``nb`` bending joints a panel)."""
    for panel in range(4):
        for j in range(1, nb + 1):
            s = bend_slot(nb, panel, j)
            load = P[F_K + j - 1] * y[s]
            for i in range(1, nb + 1):  # the modal dampers couple the joints' rates
                load += P[F_B + (j - 1) * nb + i - 1] * y[bend_slot(nb, panel, i) + 4 * nb]
            f[bend_col(nb, panel, j)] -= load


@njit(cache=True)
def assemble(t, y, P, D, M, f, W):
    """Fill ``M`` and ``f`` of ``M nu' = f`` (SI units) for the state ``y``; returns (tau_L,
    tau_R) (N m)."""
    return assemble_segments(t, y, P, D, M, f, W, int(P[F_N]), False)


@njit(cache=True, inline="always")
def assemble_segments(t, y, P, D, M, f, W, n, unrolled):
    """:func:`assemble` for ``n`` segments a panel; ``unrolled`` (a constant): the strips
    through their inlined loops (:func:`strip_loads`, ``n`` a constant), not through
    :func:`strip_pass`, the one copy of them for any n."""
    M[:, :] = 0.0
    f[:] = 0.0
    body_terms(y, P, M, f)
    panel_kinematics(y, P, W, n)
    rigid_terms(y, P, M, f, W, n)
    if unrolled:
        strip_loads(y, P, M, f, W, f, f, True, n - 1)
    else:
        strip_pass(y, P, M, f, W, f, f, np.bool_(True))  # not a literal: one specialisation
    tau_l, tau_r = hinge_terms(t, y, P, D, f)
    for fin in range(2):
        for k in range(2):
            f[J_GAMMA_L1_DOT + FIN_STRIDE * fin + k] += rubber_joint(y, P, fin, k)
    bending_terms(y, P, f, n - 1)
    lock_fin(P, M)
    return tau_l, tau_r


@njit(cache=True, inline="always")
def fin_col(P, fin, a):
    """Column ``a`` (0 .. 2n) of fin ``fin``'s block of ``M`` in the order of its
    elimination: its panels' bending rates (upper panel first), then theta, gamma_1,
    gamma_2."""
    return block_col(int(P[F_N]) - 1, fin, a)


@njit(cache=True, inline="always")
def block_col(nb, fin, a):
    """:func:`fin_col` for ``nb`` columns per panel."""
    if a < 2 * nb:
        return N_NU + 2 * fin * nb + a
    return J_THETA_L_DOT + FIN_STRIDE * fin + a - 2 * nb


@njit(cache=True, inline="always")
def pattern(nb, fin, a):
    """``(lo, hi, e1, e2)``: the later entries pivot ``a`` (:func:`block_col`) meets in its
    row and column, besides the body's: the columns ``lo .. hi - 1``, then ``e1`` and ``e2``
    (-1: none). A panel's column meets its panel's later columns, theta and its own gamma;
    a joint's, the later joints."""
    p = block_col(nb, fin, a)
    if a < 2 * nb:
        end = N_NU + 2 * fin * nb + (a // nb + 1) * nb
        return p + 1, end, block_col(nb, fin, 2 * nb), block_col(nb, fin, 2 * nb + 1 + a // nb)
    return p + 1, J_THETA_L_DOT + FIN_STRIDE * fin + 3, -1, -1


@njit(cache=True, inline="always")
def met(lo, hi, e1, e2, s):
    """The ``s``-th entry of a :func:`pattern`, the body's last."""
    if s < hi - lo:
        return lo + s
    s -= hi - lo
    if e1 >= 0:
        if s < 2:
            return e1 if s == 0 else e2
        s -= 2
    return s


@njit(cache=True, inline="always")
def dot_met(M, p, x, lo, hi, e1, e2):
    """``sum M[p, q] x[q]`` over the entries ``q`` of a :func:`pattern`."""
    acc = 0.0
    for q in range(lo, hi):
        acc += M[p, q] * x[q]
    if e1 >= 0:
        acc += M[p, e1] * x[e1] + M[p, e2] * x[e2]
    for q in range(N_BODY):
        acc += M[p, q] * x[q]
    return acc


@njit(cache=True, inline="always")
def solve_arrow(nb, M, f, x):
    """Solve ``M x = f`` into ``x`` for a system laid out as the robot's with ``nb`` columns
    per panel (its bending rates, or its kept modes); ``M`` and ``f`` are overwritten.

    The fins couple only through the body, and a fin's two panels only through its theta
    and the body (each panel also meets its own gamma). Each fin block is eliminated in turn,
    its panels' columns first (:func:`block_col`; its pivots on its diagonal: the block is
    its inertia and added mass, symmetric positive definite, or a locked fin's -1 column),
    each pivot updating only the entries its row and column meet (:func:`pattern`), so that
    no entry between the two fins or the two panels of a fin is read; the body's 3 x 3 Schur
    complement is solved with partial pivoting, then each fin block back-substituted."""
    m = 2 * nb + 3
    for fin in range(2):
        for a in range(m):
            p = block_col(nb, fin, a)
            lo, hi, e1, e2 = pattern(nb, fin, a)
            inv = 1.0 / M[p, p]
            for s in range(hi - lo + (2 if e1 >= 0 else 0) + N_BODY):
                r = met(lo, hi, e1, e2, s)
                mult = M[r, p] * inv
                if mult != 0.0:
                    for q in range(lo, hi):
                        M[r, q] -= mult * M[p, q]
                    if e1 >= 0:
                        M[r, e1] -= mult * M[p, e1]
                        M[r, e2] -= mult * M[p, e2]
                    for q in range(N_BODY):
                        M[r, q] -= mult * M[p, q]
                    f[r] -= mult * f[p]
    solve_in_place(M[:N_BODY, :N_BODY], f[:N_BODY], x[:N_BODY])
    for fin in range(2):
        for a in range(m - 1, -1, -1):
            p = block_col(nb, fin, a)
            lo, hi, e1, e2 = pattern(nb, fin, a)
            x[p] = (f[p] - dot_met(M, p, x, lo, hi, e1, e2)) / M[p, p]


@njit(cache=True, inline="always")
def solve(P, M, f, x, nb):
    """Solve ``M x = f`` into ``x`` (both overwritten) by fin blocks (:func:`solve_arrow`),
    ``nb`` bending joints a panel:
    on every bending mode, or on the lowest ``panel.modes`` clamped ones
    (:func:`reduced_solve`). One kept mode is passed as a literal 1, so that the compiler
    unrolls the mode loops of the projection, the elimination and the expansion (one code,
    two specialisations)."""
    k = int(P[F_KEEP])
    if k == 1:
        reduced_solve(P, M, f, x, nb, 1)
    elif k > 0:
        reduced_solve(P, M, f, x, nb, k)
    else:
        solve_arrow(nb, M, f, x)


@njit(cache=True, inline="always")
def reduced_solve(P, M, f, x, nb, k):
    """:func:`solve` on the lowest ``k`` clamped modes of the ``nb`` bending rates per panel:
    projected (:func:`foldfin.model.flexible.modes.project_fins`), solved by fin blocks and
    expanded to ``beta'' = Phi_k eta''`` (:func:`~foldfin.model.flexible.modes.expand`)."""
    project_fins(P, M, f, x, nb, k)  # x is free until the solve
    solve_arrow(k, M, f, x)
    expand(P, 0, N_NU, x, f, nb, k)  # f is free after it


@njit(cache=True)
def rhs(t, y, P, D, W, out):
    """dy/dt of the flexible robot's state (:mod:`foldfin.model.flexible.packing`); with
    :data:`UNROLLED_SEGMENTS` segments a panel through the code compiled for that count."""
    M, f, nudot = W[WORK_M], W[WORK_F], W[WORK_NUDOT]
    n = int(P[F_N])
    if n == UNROLLED_SEGMENTS:
        assemble_segments(t, y, P, D, M, f, W, UNROLLED_SEGMENTS, True)
        derivative(y, P, M, f, nudot, out, UNROLLED_SEGMENTS - 1)
    else:
        assemble(t, y, P, D, M, f, W)
        derivative(y, P, M, f, nudot, out, n - 1)


@njit(cache=True)
def stiff_terms(t, y, P, D, W, out, M_w, K, B):
    """The linearly implicit driver's hook (:mod:`foldfin.integrators.implicit`, rules 1-3):
    ``out`` = :func:`rhs` (bitwise), ``M_w`` the mass matrix at ``y`` (kg, kg m, kg m^2; a
    locked fin's row and column the identity) and ``K`` (N m/rad), ``B`` (N m s/rad) the
    bending springs and dampers on the bending rows and columns."""
    M, f, nudot = W[WORK_M], W[WORK_F], W[WORK_NUDOT]
    assemble(t, y, P, D, M, f, W)
    M_w[:, :] = M
    nb = int(P[F_N]) - 1
    derivative(y, P, M, f, nudot, out, nb)
    unlock(locked_fin(P), M_w)
    K[:, :] = 0.0
    B[:, :] = 0.0
    for panel in range(4):
        for j in range(1, nb + 1):
            r = bend_col(nb, panel, j)
            K[r, r] = P[F_K + j - 1]
            for i in range(1, nb + 1):
                B[r, bend_col(nb, panel, i)] = P[F_B + (j - 1) * nb + i - 1]


@njit(cache=True, inline="always")
def unlock(j, M):
    """Make row and column ``j`` of ``M`` the identity's (``j`` < 0: none): the mass matrix of
    the implicit driver for a locked fin, whose rate stays zero."""
    if j >= 0:
        for r in range(M.shape[0]):
            M[r, j] = 0.0
            M[j, r] = 0.0
        M[j, j] = 1.0


@njit(cache=True)
def stiff_slots(P):
    """``(vel, pos)`` of the implicit driver (rule 2): the state slot of each entry of nu and
    that of the bending angle whose rate it is (-1 for the rigid robot's entries)."""
    nb4 = 4 * (int(P[F_N]) - 1)
    vel = np.empty(N_NU + nb4, dtype=np.int64)
    pos = np.full(N_NU + nb4, -1, dtype=np.int64)
    for c in range(N_NU):
        vel[c] = I_NU + c
    for i in range(nb4):
        vel[N_NU + i] = N_STATE + nb4 + i
        pos[N_NU + i] = N_STATE + i
    return vel, pos


@njit(cache=True, inline="always")
def derivative(y, P, M, f, nudot, out, nb):
    """dy/dt into ``out`` from the assembled ``M nu' = f`` (both overwritten), ``nb`` bending
    joints a panel."""
    solve(P, M, f, nudot, nb)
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
    nb4 = 4 * nb
    for i in range(nb4):
        out[N_STATE + i] = y[N_STATE + nb4 + i]
        out[N_STATE + nb4 + i] = nudot[N_NU + i]


@njit(cache=True)
def evaluate(t, y, P, D, W, nudot, outputs):
    """Accelerations ``nudot`` (SI) and the planar output channels ``outputs``
    (``layout.OUTPUT_TABLE``) of the flexible robot."""
    M, f = W[WORK_M], W[WORK_F]
    tau_l, tau_r = assemble(t, y, P, D, M, f, W)
    solve(P, M, f, nudot, int(P[F_N]) - 1)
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
    strip_pass(y, P, M, f, W, nudot, outputs, np.bool_(False))
    outputs[O_THRUST_X] = (outputs[O_THRUST_L + 1] * math.sin(y[I_THETA_R])
                           + outputs[O_THRUST_L] * math.sin(y[I_THETA_L]))  # F_Tx (A9)
    outputs[O_POWER_IN] = tau_r * y[I_THETA_R_DOT] + tau_l * y[I_THETA_L_DOT]  # A10
    outputs[O_POWER_OUT] = outputs[O_THRUST_X] * y[I_V_X]  # A9
    cx, cy = 0.0, 0.0
    if int(P[P_CURRENT_KIND]) != CURRENT_NONE:
        cx, cy = current_in_body(y, P, 0.0, 0.0, math.cos(y[I_PSI]), math.sin(y[I_PSI]))
    vrx, vry = y[I_V_X] - cx, y[I_V_Y] - cy
    fx, fy, mz = body_fluid_forces(vrx, vry, y[I_OMEGA_Z], P[P_RHO], P[P_AREA],
                                   P[P_C_DRAG_BODY], P[P_C_LIFT_BODY], P[P_C_MOMENT_BODY],
                                   int(P[P_BODY_DRAG]) == BODY_DRAG_PRINTED)
    outputs[O_DRAG_POWER_BODY] = fx * vrx + fy * vry + mz * y[I_OMEGA_Z]


@njit(cache=True)
def terms(t, y, P, D, W, M, f):
    """``M`` and ``f`` of ``M nu' = f`` at ``(t, y)`` (for the tests and the bench)."""
    assemble(t, y, P, D, M, f, W)
