"""Weight and buoyancy of the submerged body as the restoring vector g(eta) (Fossen 2021, Sec. 4.1).

With the inertial z axis up, the weight W (N) pulls along -z at the centre of gravity r_g and
the buoyancy B (N) pushes along +z at the centre of buoyancy r_b (body frame, m). In the body
frame k = R(q)^T e_z and

    g(eta) = -[(B - W) k; (r_b B - r_g W) x k],

on the left of M nu' + C(nu) nu + D(nu) nu + g(eta) = tau (Fossen 2021, Eq. 4.6 for a z-up
frame). A centre of gravity a distance BG below the centre of buoyancy gives the righting
moment W BG sin(angle) in roll and in pitch.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def restoring(rot, weight, buoyancy, r_g, r_b):
    """g(eta) as six numbers (N, N m) at the attitude ``rot`` (R(q), body to inertial) for
    ``weight`` and ``buoyancy`` (N) acting at ``r_g`` and ``r_b`` (m, body frame)."""
    k0, k1, k2 = rot[2, 0], rot[2, 1], rot[2, 2]  # R^T e_z: the inertial vertical, body frame
    net = -(buoyancy - weight)
    a0 = buoyancy * r_b[0] - weight * r_g[0]  # the moment arm's weighted sum
    a1 = buoyancy * r_b[1] - weight * r_g[1]
    a2 = buoyancy * r_b[2] - weight * r_g[2]
    return (net * k0, net * k1, net * k2, -(a1 * k2 - a2 * k1), -(a2 * k0 - a0 * k2),
            -(a0 * k1 - a1 * k0))
