"""Rigid-body mass and Coriolis matrices about the body origin with the centre of gravity off it.

Fossen 2021, Eqs. 3.44 and 3.63: with the mass m, the centre of gravity r_g (body frame, from
the origin at the centre of buoyancy) and the inertia I_g about the centre of gravity,
I_o = I_g - m S(r_g)^2 (parallel axes),

    M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]],
    C_RB(nu) = [[m S(omega), -m S(omega) S(r_g)], [m S(r_g) S(omega), -S(I_o omega)]],

the form of C_RB that does not depend on the linear velocity.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foldfin.config.params import Config
from foldfin.model.spatial.kinematics import skew


def centre_of_gravity(config: Config) -> np.ndarray:
    """r_g = (x_g, y_g, z_g), m, body frame (``body3d.cg_*``)."""
    b3 = config.body3d
    return np.array([b3.cg_x, b3.cg_y, b3.cg_z])


def inertia_about_origin(config: Config) -> np.ndarray:
    """I_o = I_g - m S(r_g)^2, kg m^2: I_g = diag(I_x, I_y, J_b) about the centre of gravity
    (``body3d.inertia_x``, ``body3d.inertia_y``, ``body.inertia_z``) moved to the origin."""
    b3, m = config.body3d, config.body.mass
    r = centre_of_gravity(config)
    s = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    return np.diag([b3.inertia_x, b3.inertia_y, config.body.inertia_z]) - m * (s @ s)


def rigid_body_mass(config: Config) -> np.ndarray:
    """M_RB (6 x 6, kg, kg m, kg m^2) of the body about its origin (Fossen 2021, Eq. 3.44)."""
    m = config.body.mass
    r = centre_of_gravity(config)
    s = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    mass = np.zeros((6, 6))
    mass[0:3, 0:3] = m * np.eye(3)
    mass[0:3, 3:6] = -m * s
    mass[3:6, 0:3] = m * s
    mass[3:6, 3:6] = inertia_about_origin(config)
    return mass


@njit(cache=True)
def rigid_body_coriolis(m, r_g, inertia_o, omega):
    """C_RB(nu) (6 x 6) of the mass ``m`` (kg) with its centre ``r_g`` (m) and inertia
    ``inertia_o`` about the origin (kg m^2) at the angular velocity ``omega`` (rad/s)
    (Fossen 2021, Eq. 3.63)."""
    sw = skew(omega)
    sr = skew(r_g)
    c = np.zeros((6, 6))
    c[0:3, 0:3] = m * sw
    c[0:3, 3:6] = -m * (sw @ sr)
    c[3:6, 0:3] = m * (sr @ sw)
    c[3:6, 3:6] = -skew(inertia_o @ omega)
    return c


@njit(cache=True, inline="always")
def rigid_body_coriolis_load(m, r_g, inertia_o, nu):
    """C_RB(nu) nu (Fossen 2021, Eq. 3.63) as six numbers (N, N m) without a matrix:
    ``(m (w x v + w x (w x r_g)), m r_g x (w x v) + w x (I_o w))``, ``nu = (v, w)``;
    ``inertia_o`` is I_o's 9 entries row by row (kg m^2)."""
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    gx, gy, gz = r_g[0], r_g[1], r_g[2]
    wvx, wvy, wvz = q * w - r * v, r * u - p * w, p * v - q * u  # w x v
    ax, ay, az = q * gz - r * gy, r * gx - p * gz, p * gy - q * gx  # w x r_g
    hx = inertia_o[0] * p + inertia_o[1] * q + inertia_o[2] * r  # I_o w
    hy = inertia_o[3] * p + inertia_o[4] * q + inertia_o[5] * r
    hz = inertia_o[6] * p + inertia_o[7] * q + inertia_o[8] * r
    return (m * (wvx + q * az - r * ay), m * (wvy + r * ax - p * az),
            m * (wvz + p * ay - q * ax),
            m * (gy * wvz - gz * wvy) + q * hz - r * hy,
            m * (gz * wvx - gx * wvz) + r * hx - p * hz,
            m * (gx * wvy - gy * wvx) + p * hy - q * hx)
