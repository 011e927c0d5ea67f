"""A fin's segmented tree in its own frame: the kinematics both flexible engines share, with a
part's body-frame inertia (:func:`axes_tensor`) and its Kane terms (:func:`add_part`).

In the fin's own frame (the body frame for the planar robot; the frame of the untilted shaft
on the six-DOF robot) the span axis is ``u = -(cos th, sin th, 0)``, the hinge normal
``n_H = e_z x u``, and segment j of panel k has the chord direction
``e(Phi_j) = s_k (-sin Phi_j n_H + cos Phi_j e_z)`` and the normal ``n = u x e`` with
``Phi_j = gamma + beta_1 + ... + beta_j`` (docs/model.md, "Flexible panels"). A point at span
radius ``r`` and chord ``c`` from segment j's inner edge lies at
``d = r u + s_k (b_H / 2) e_z + sum_{m < j} h_m e_m + c e_j`` from the shaft; its velocity in
that frame is ``th' e_z x d + w`` with the folds' share ``w = sum h_m Phi_m' n_m + c Phi_j'
n_j``. ``P`` holds a planar flexible parameter block (:mod:`foldfin.model.flexible.packing`)
``off`` slots on (0 in the planar robot's vector, the flexible block's offset in the six-DOF
robot's), whose ``F_*`` slots these functions read; the hinge's ``G_BH`` is at its planar
place in both. The segment count ``n`` is an argument, not read from ``P``, so that an engine
can compile a given ``n`` with its loop bounds constant
(:data:`foldfin.model.flexible.engine.UNROLLED_SEGMENTS`).
"""

from __future__ import annotations

import math

from numba import njit

from foldfin.model.flexible.packing import F_EDGES
from foldfin.model.layout import G_BH


@njit(cache=True, inline="always")
def fold_frames(hx, hy, phi, phid, y, first_angle, rate_offset, n, k, frame, rates):
    """Fill ``frame[0, j]`` with the chord direction e_j, ``frame[1, j]`` with the normal n_j
    (fin frame) and ``rates[j]`` with the fold rate Phi_j' (rad/s) of every segment of panel
    ``k`` (0 upper, 1 lower), from the hinge normal ``n_H = (hx, hy, 0)`` = (sin th, -cos th,
    0), the root's angle ``phi`` and rate ``phid`` and the bending angles at the state slots
    ``first_angle`` .. (rates ``rate_offset`` slots later), ``n`` segments."""
    sk = 1.0 if k == 0 else -1.0
    for j in range(n):
        if j > 0:
            s = first_angle + j - 1
            phi += y[s]
            phid += y[s + rate_offset]
        c, s_ = math.cos(phi), math.sin(phi)
        frame[0, j, 0] = -sk * s_ * hx
        frame[0, j, 1] = -sk * s_ * hy
        frame[0, j, 2] = sk * c
        frame[1, j, 0] = -sk * c * hx
        frame[1, j, 1] = -sk * c * hy
        frame[1, j, 2] = -sk * s_
        rates[j] = phid


@njit(cache=True, inline="always")
def segment_edges(k, n, P, off, frame, rates, edges, levers):
    """The inner edges of every segment of panel ``k`` (0 upper, 1 lower), in the fin frame,
    from ``frame`` and ``rates`` of :func:`fold_frames`, once per panel (the tests walk the
    chain point by point against it: ``tests/support/chain_walk.py``).

    Fills ``edges[j]`` with segment j's inner edge less its span part, ``s_k (b_H / 2) e_z +
    sum_{m < j} h_m e_m`` (m, entries 0-2), the folds' velocity there ``sum_{m < j} h_m Phi_m'
    n_m`` (m/s, 3-5) and their velocity-product term ``- sum_{m < j} h_m Phi_m'^2 e_m`` (m/s^2,
    6-8), and ``levers[j, i]`` (i <= j) with the lever of fold column i at that edge projected
    on the segment's normal, ``n_j . sum_{i <= m < j} h_m n_m`` (m). A point at span radius
    ``r`` and chord ``c`` on segment j (:func:`segment_point`) then lies at ``d = r u +
    edges[j, :3] + c e_j`` and its fold column i's normal partial is ``levers[j, i] + c``.
    ``n``: the panel's segments."""
    dx, dy, dz = 0.0, 0.0, (0.5 if k == 0 else -0.5) * P[G_BH]
    wx, wy, wz = 0.0, 0.0, 0.0
    cx, cy, cz = 0.0, 0.0, 0.0
    for j in range(n):
        edges[j, 0], edges[j, 1], edges[j, 2] = dx, dy, dz
        edges[j, 3], edges[j, 4], edges[j, 5] = wx, wy, wz
        edges[j, 6], edges[j, 7], edges[j, 8] = cx, cy, cz
        nx, ny, nz = frame[1, j, 0], frame[1, j, 1], frame[1, j, 2]
        acc = 0.0
        levers[j, j] = 0.0
        for i in range(j - 1, -1, -1):
            acc += (P[off + F_EDGES + i + 1] - P[off + F_EDGES + i]) * (
                nx * frame[1, i, 0] + ny * frame[1, i, 1] + nz * frame[1, i, 2])
            levers[j, i] = acc
        h = P[off + F_EDGES + j + 1] - P[off + F_EDGES + j]
        ex, ey, ez = frame[0, j, 0], frame[0, j, 1], frame[0, j, 2]
        r = rates[j]
        dx += h * ex
        dy += h * ey
        dz += h * ez
        wx += h * r * nx
        wy += h * r * ny
        wz += h * r * nz
        cx -= h * r * r * ex
        cy -= h * r * r * ey
        cz -= h * r * r * ez


@njit(cache=True, inline="always")
def lever_sums(n, P, off, frame, sums):
    """The backward cumulative sums of a panel's segment normals times their lengths,
    ``sums[i] = sum_{i <= m < n} h_m n_m`` (m, fin frame; ``sums[n] = 0``), from ``frame`` of
    :func:`fold_frames`: fold column i's lever at a point ``c`` from segment j's inner edge
    (i <= j) is ``sums[i] - sums[j] + c n_j``; ``n`` segments."""
    sx, sy, sz = 0.0, 0.0, 0.0
    sums[n, 0], sums[n, 1], sums[n, 2] = sx, sy, sz
    for m in range(n - 1, -1, -1):
        h = P[off + F_EDGES + m + 1] - P[off + F_EDGES + m]
        sx += h * frame[1, m, 0]
        sy += h * frame[1, m, 1]
        sz += h * frame[1, m, 2]
        sums[m, 0], sums[m, 1], sums[m, 2] = sx, sy, sz


@njit(cache=True, inline="always")
def segment_point(ux, uy, j, radius, chord, frame, rates, edges):
    """The point at span ``radius`` (m) and ``chord`` (m from the inner edge) of segment ``j``,
    from :func:`segment_edges`' ``edges`` (fin frame, ``u = (ux, uy, 0)``): returns (d (3), w
    (3), c (3)), its position from the shaft (m), the folds' velocity (m/s) and their
    velocity-product term (m/s^2)."""
    ex, ey, ez = frame[0, j, 0], frame[0, j, 1], frame[0, j, 2]
    r = rates[j]
    hr, hrr = chord * r, chord * r * r
    return (radius * ux + edges[j, 0] + chord * ex, radius * uy + edges[j, 1] + chord * ey,
            edges[j, 2] + chord * ez,
            edges[j, 3] + hr * frame[1, j, 0], edges[j, 4] + hr * frame[1, j, 1],
            edges[j, 5] + hr * frame[1, j, 2],
            edges[j, 6] - hrr * ex, edges[j, 7] - hrr * ey, edges[j, 8] - hrr * ez)


@njit(cache=True, inline="always")
def axes_tensor(i_a, a, i_b, b, i_c, c, i_ab):
    """The body-frame tensor ``i_a a a^T + i_b b b^T + i_c c c^T + i_ab (a b^T + b a^T)``
    (xx, yy, zz, xy, xz, yz) of a part with centroidal inertias about its unit axes a, b, c."""

    def entry(p, q):
        return (i_a * a[p] * a[q] + i_b * b[p] * b[q] + i_c * c[p] * c[q]
                + i_ab * (a[p] * b[q] + b[p] * a[q]))

    return (entry(0, 0), entry(1, 1), entry(2, 2), entry(0, 1), entry(0, 2), entry(1, 2))


@njit(cache=True, inline="always")
def add_part(M, f, first, cols, ncols, jv, jw, ijw, m, a, alpha, w, inertia):
    """Add one rigid part's Kane terms: ``M += m Jv^T Jv + Jw^T I Jw`` and
    ``f -= m Jv^T a + Jw^T (I alpha + w x I w)`` on the rows from ``first`` (``inertia`` the
    3x3 body-frame tensor about the centroid as a tuple of its six entries xx, yy, zz, xy,
    xz, yz; ``ijw`` a 3 x ncols scratch array that takes ``I Jw``)."""
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    for c in range(ncols):
        ijw[0, c] = ixx * jw[0, c] + ixy * jw[1, c] + ixz * jw[2, c]
        ijw[1, c] = ixy * jw[0, c] + iyy * jw[1, c] + iyz * jw[2, c]
        ijw[2, c] = ixz * jw[0, c] + iyz * jw[1, c] + izz * jw[2, c]
    iw0 = ixx * w[0] + ixy * w[1] + ixz * w[2]
    iw1 = ixy * w[0] + iyy * w[1] + iyz * w[2]
    iw2 = ixz * w[0] + iyz * w[1] + izz * w[2]
    t0 = ixx * alpha[0] + ixy * alpha[1] + ixz * alpha[2] + (w[1] * iw2 - w[2] * iw1)
    t1 = ixy * alpha[0] + iyy * alpha[1] + iyz * alpha[2] + (w[2] * iw0 - w[0] * iw2)
    t2 = ixz * alpha[0] + iyz * alpha[1] + izz * alpha[2] + (w[0] * iw1 - w[1] * iw0)
    for r in range(ncols):
        row = cols[r]
        if row < first:
            continue
        v0, v1, v2 = jv[0, r], jv[1, r], jv[2, r]  # locals: the stores to M cannot alias
        w0, w1, w2 = jw[0, r], jw[1, r], jw[2, r]
        f[row] -= m * (v0 * a[0] + v1 * a[1] + v2 * a[2]) + w0 * t0 + w1 * t1 + w2 * t2
        for c in range(ncols):
            M[row, cols[c]] += (m * (v0 * jv[0, c] + v1 * jv[1, c] + v2 * jv[2, c])
                                + w0 * ijw[0, c] + w1 * ijw[1, c] + w2 * ijw[2, c])


@njit(cache=True, inline="always")
def acceleration_along(g, cols, ncols, nudot, h):
    """A strip's acceleration along the motion whose partials are ``g`` (m/s^2): its
    velocity-product part ``h`` plus ``sum_c g_c nudot[cols[c]]``, with ``nudot`` the solved
    accelerations (the outputs' counterpart of the assembled ``mass g g^T``)."""
    acc = h
    for c in range(ncols):
        acc += g[c] * nudot[cols[c]]
    return acc

