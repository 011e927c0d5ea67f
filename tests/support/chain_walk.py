"""The segmented chain walked point by point from the shaft: the reference that the engines'
per-panel kinematics (:func:`foldfin.model.flexible.chain.segment_edges`, ``segment_point``,
``lever_sums``) are tested against; plain Python, not compiled."""

from foldfin.model.flexible.packing import F_EDGES
from foldfin.model.layout import G_BH


def fin_point(ux, uy, k, j, radius, chord, P, off, frame, rates, cols, c0, gamma_col,
              bend_col0, jv, jw):
    """A point of the hinge base (``k`` < 0, at ``radius`` m from the shaft) or of segment
    ``j`` of panel ``k`` (span ``radius`` m, ``chord`` m from the segment's inner edge), in the
    fin frame with the span axis ``u = (ux, uy, 0)`` = -(cos th, sin th, 0), ``frame`` and
    ``rates`` from :func:`fold_frames`.

    Writes the fold columns at the local indices ``c0`` .. ``c0 + j`` (gamma's, global column
    ``gamma_col``, then bending joint i's, ``bend_col0 + i - 1``): ``cols``, the partial
    velocities ``jv`` (the lever ``sum_{i <= m < j} h_m n_m + chord n_j``) and ``jw`` (u).
    Returns (d (3), w (3), c (3), Phi_j', the fold columns written): the position from the
    shaft (m), the folds' velocity (m/s) and their velocity-product term
    ``- sum h Phi'^2 e - chord Phi_j'^2 e_j`` (m/s^2)."""
    dx, dy, dz = radius * ux, radius * uy, 0.0
    wx, wy, wz = 0.0, 0.0, 0.0
    cx, cy, cz = 0.0, 0.0, 0.0
    if k < 0:
        return dx, dy, dz, wx, wy, wz, cx, cy, cz, 0.0, 0
    dz = (0.5 if k == 0 else -0.5) * P[G_BH]
    for m in range(j + 1):
        lever = P[off + F_EDGES + m + 1] - P[off + F_EDGES + m] if m < j else chord
        ex, ey, ez = frame[0, m, 0], frame[0, m, 1], frame[0, m, 2]
        nx, ny, nz = frame[1, m, 0], frame[1, m, 1], frame[1, m, 2]
        dx += lever * ex
        dy += lever * ey
        dz += lever * ez
        r = rates[m]
        wx += lever * r * nx
        wy += lever * r * ny
        wz += lever * r * nz
        cx -= lever * r * r * ex
        cy -= lever * r * r * ey
        cz -= lever * r * r * ez
    # the lever of joint i, built from the tip inwards
    lx = chord * frame[1, j, 0]
    ly = chord * frame[1, j, 1]
    lz = chord * frame[1, j, 2]
    for i in range(j, -1, -1):
        if i < j:
            h = P[off + F_EDGES + i + 1] - P[off + F_EDGES + i]
            lx += h * frame[1, i, 0]
            ly += h * frame[1, i, 1]
            lz += h * frame[1, i, 2]
        c = c0 + i
        cols[c] = gamma_col if i == 0 else bend_col0 + i - 1
        jv[0, c], jv[1, c], jv[2, c] = lx, ly, lz
        jw[0, c], jw[1, c], jw[2, c] = ux, uy, 0.0
    return dx, dy, dz, wx, wy, wz, cx, cy, cz, rates[j], j + 1
