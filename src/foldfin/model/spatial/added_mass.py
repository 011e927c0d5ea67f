"""Added mass of the prolate spheroid in six degrees of freedom and its Coriolis matrix.

Lamb's k-factors (Lamb, *Hydrodynamics*, 6th ed., 1932, Sec. 373; R&M 623, 1918): with the
eccentricity e = sqrt(1 - b^2/a^2) and

    alpha_0 = 2 (1 - e^2)/e^3 (1/2 ln((1 + e)/(1 - e)) - e),
    beta_0 = 1/e^2 - (1 - e^2)/(2 e^3) ln((1 + e)/(1 - e)),

k_1 = alpha_0/(2 - alpha_0) (axial), k_2 = beta_0/(2 - beta_0) (transverse) and
k' = e^4 (beta_0 - alpha_0) / ((2 - e^2)(2 e^2 - (2 - e^2)(beta_0 - alpha_0))) (rotary);
M_A = diag(k_1 m_d, k_2 m_d, k_2 m_d, 0, k' I_d, k' I_d) with the displaced mass
m_d = rho 4/3 pi a b^2 and its transverse inertia I_d = m_d (a^2 + b^2)/5 (no added inertia
in roll for a body of revolution in inviscid flow). The planar model's m_x, m_y, J_z are the
surge, sway and yaw entries.

C_A(nu) (Fossen 2021, Eq. 6.43): with M_A nu = (p, h),
C_A(nu) = [[0, -S(p)], [-S(p), -S(h)]]; its moment -(v x p) in a translation at an angle of
attack is the Munk moment (m_z - m_x) u w.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.config.params import Config
from foldfin.model.spatial.kinematics import skew

SERIES_ECCENTRICITY = 0.02
"""Below this eccentricity :func:`lamb_k_factors` takes the near-sphere series. The closed
forms divide a difference of order e^3 by e^3 and lose eps/e^3 to round-off (2.8e-11 at 0.02,
2e-7 at 1e-3); the series to O(e^4) leaves a remainder of O(e^6) (6.4e-11 at 0.02)."""


def lamb_k_factors(a: float, b: float) -> tuple[float, float, float]:
    """(k_1, k_2, k'), dimensionless, of the prolate spheroid with semi-axes ``a`` >= ``b``
    (m); a sphere (a = b) gives (1/2, 1/2, 0) exactly.

    Below :data:`SERIES_ECCENTRICITY` the series of the near-sphere, from
    atanh e = e + e^3/3 + e^5/5 + e^7/7 + ...:
    alpha_0 = 2/3 - 4 e^2/15 - 4 e^4/35, beta_0 = 2/3 + 2 e^2/15 + 2 e^4/35, written so that
    the sphere is no special case.
    """
    if not (b > 0 and a >= b):
        raise ValueError(f"spheroid: expected semi-axes a >= b > 0 (m), got a={a!r}, b={b!r}")
    e2 = 1.0 - (b / a) ** 2
    e = math.sqrt(e2)
    if e < SERIES_ECCENTRICITY:
        s = 4 * e2 / 15 + 4 * e2**2 / 35  # 2/3 - alpha_0
        t = 2 * e2 / 15 + 2 * e2**2 / 35  # beta_0 - 2/3
        d = 2 / 5 + 6 * e2 / 35  # (beta_0 - alpha_0) / e^2
        k_rot = e2**2 * d / ((2 - e2) * (2 - (2 - e2) * d))
        return (2 - 3 * s) / (4 + 3 * s), (2 + 3 * t) / (4 - 3 * t), k_rot
    log = math.log((1 + e) / (1 - e))
    alpha0 = 2 * (1 - e2) / e**3 * (0.5 * log - e)
    beta0 = 1 / e2 - (1 - e2) / (2 * e**3) * log
    k_rot = e2**2 * (beta0 - alpha0) / ((2 - e2) * (2 * e2 - (2 - e2) * (beta0 - alpha0)))
    return alpha0 / (2 - alpha0), beta0 / (2 - beta0), k_rot


def added_mass_matrix(config: Config) -> np.ndarray:
    """M_A (6 x 6, kg and kg m^2) of ``config.body3d.added_mass``: ``"table"`` (Table II's
    m_x, m_y, J_z; heave = sway, pitch = yaw by axial symmetry) or ``"spheroid"`` (Lamb)."""
    bh, body = config.body_hydro, config.body
    if config.body3d.added_mass == "table":
        diagonal = [bh.added_mass_x, bh.added_mass_y, bh.added_mass_y, 0.0,
                    bh.added_inertia_z, bh.added_inertia_z]
    else:
        a, b = body.semi_axis_a, body.semi_axis_b
        k1, k2, k_rot = lamb_k_factors(a, b)
        m_d = config.fluid.density * 4.0 / 3.0 * math.pi * a * b * b
        i_d = m_d * (a * a + b * b) / 5.0
        diagonal = [k1 * m_d, k2 * m_d, k2 * m_d, 0.0, k_rot * i_d, k_rot * i_d]
    return np.diag(diagonal)


@njit(cache=True)
def added_mass_coriolis(ma, nu):
    """C_A(nu) (6 x 6) of the added mass ``ma`` at the body velocity ``nu`` (m/s, rad/s)
    (Fossen 2021, Eq. 6.43)."""
    impulse = ma @ nu
    c = np.zeros((6, 6))
    sp = skew(impulse[0:3])
    c[0:3, 3:6] = -sp
    c[3:6, 0:3] = -sp
    c[3:6, 3:6] = -skew(impulse[3:6])
    return c


@njit(cache=True, inline="always")
def row_dot(a, i, x):
    """Row ``i`` of the 6 x 6 matrix ``a``, given as its 36 entries row by row, times the
    6-vector ``x``, summed from j = 0 up."""
    s = 0.0
    for j in range(6):
        s += a[6 * i + j] * x[j]
    return s


@njit(cache=True, inline="always")
def added_mass_coriolis_load(ma, nu):
    """C_A(nu) nu (Fossen 2021, Eq. 6.43) as six numbers (N, N m) without a matrix:
    ``(w x P, v x P + w x H)`` with ``(P, H) = M_A nu``, ``nu = (v, w)``; ``ma`` is M_A's 36
    entries row by row (kg, kg m, kg m^2)."""
    px, py, pz = row_dot(ma, 0, nu), row_dot(ma, 1, nu), row_dot(ma, 2, nu)
    hx, hy, hz = row_dot(ma, 3, nu), row_dot(ma, 4, nu), row_dot(ma, 5, nu)
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    return (q * pz - r * py, r * px - p * pz, p * py - q * px,
            v * pz - w * py + q * hz - r * hy, w * px - u * pz + r * hx - p * hz,
            u * py - v * px + p * hy - q * hx)
