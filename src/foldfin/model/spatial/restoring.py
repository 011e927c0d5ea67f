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

import numpy as np
from numba import njit


@njit(cache=True)
def restoring(rot, weight, buoyancy, r_g, r_b):
    """g(eta) (6; N, N m) at the attitude ``rot`` (R(q), body to inertial) for ``weight`` and
    ``buoyancy`` (N) acting at ``r_g`` and ``r_b`` (m, body frame)."""
    k = rot[2, :]  # R^T e_z: the inertial vertical in the body frame
    g = np.empty(6)
    g[0:3] = -(buoyancy - weight) * k
    g[3:6] = -np.cross(buoyancy * r_b - weight * r_g, k)
    return g
