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
