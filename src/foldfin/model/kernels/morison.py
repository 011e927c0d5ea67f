"""The Morison strip force on fin panels and hinge bases (Eqs. 1-2).

A strip of width ``d`` (m) and length ``dl`` (m) whose centre has normal velocity ``v_n`` (m/s)
and normal acceleration ``a_n`` (m/s^2) feels the normal force (N, along the strip normal)

    dF = -C_a (pi/4) rho d^2 a_n dl - 1/2 C_d rho d v_n |v_n| dl.

The first term is linear in the accelerations, so it is kept on the left-hand side of the
equations of motion as an added mass ``mu = C_a (pi/4) rho d^2 dl`` (kg); the second is the
drag, whose power ``dF_drag * v_n = -1/2 C_d rho d |v_n|^3 dl`` is never positive.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def strip_coefficients(width, length, rho, c_inertia, c_drag):
    """(mu, delta): added mass C_a pi/4 rho d^2 dl (kg) and drag factor 1/2 C_d rho d dl (kg/m)."""
    return (c_inertia * 0.25 * math.pi * rho * width * width * length,
            0.5 * c_drag * rho * width * length)


@njit(cache=True)
def strip_drag(v_n, delta):
    """Drag part of Eq. 1: -delta v_n |v_n|, N."""
    return -delta * v_n * abs(v_n)
