"""Attitude as a unit quaternion (Fossen 2021, Sec. 2.2.2): rotation, its rate, Euler angles.

q = (eta, eps_1, eps_2, eps_3), scalar first, rotates the body frame (x forward, y left, z up)
into the inertial frame (z up). The state holds q, which has no singularity; the Euler angles
(roll phi, pitch theta, yaw psi, zyx convention, rad) are outputs only. Angles are right-handed
about the body axes, so with z up a positive pitch puts the nose down.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from foldfin.model.spatial.fused import fma

QUATERNION_GAIN = 10.0
"""gamma: gain of the normalisation term gamma/2 (1 - q^T q) q of the quaternion's rate, 1/s
(Fossen 2021, Eq. 2.93): it vanishes on the unit sphere and pulls a drifted q back to it with
the time constant 1/gamma = 0.1 s, shorter than a stroke and long against an integration
step."""


@njit(cache=True)
def skew(a):
    """S(a), the 3 x 3 cross-product matrix: S(a) b = a x b (Fossen 2021, Eq. 2.9)."""
    s = np.zeros((3, 3))
    s[0, 1], s[0, 2] = -a[2], a[1]
    s[1, 0], s[1, 2] = a[2], -a[0]
    s[2, 0], s[2, 1] = -a[1], a[0]
    return s


@njit(cache=True, inline="always")
def row_times_column(a0, a1, a2, b0, b1, b2):
    """sum_k a_k b_k over k = 0, 1, 2, from +0 by fused multiply-adds (one rounding per term),
    so that the product's bits depend on no BLAS library."""
    return fma(a2, b2, fma(a1, b1, fma(a0, b0, 0.0)))


@njit(cache=True)
def rotation(q):
    """R(q) = I + 2 eta S(eps) + 2 S(eps)^2, body to inertial (Fossen 2021, Eq. 2.72), with
    S(eps)^2 summed by :func:`row_times_column`."""
    s00, s01, s02 = 0.0, -q[3], q[2]  # S(eps), as skew(q[1:4]) fills it
    s10, s11, s12 = q[3], 0.0, -q[1]
    s20, s21, s22 = -q[2], q[1], 0.0
    two_eta = 2.0 * q[0]
    r = np.empty((3, 3))
    r[0, 0] = (1.0 + two_eta * s00) + 2.0 * row_times_column(s00, s01, s02, s00, s10, s20)
    r[0, 1] = (0.0 + two_eta * s01) + 2.0 * row_times_column(s00, s01, s02, s01, s11, s21)
    r[0, 2] = (0.0 + two_eta * s02) + 2.0 * row_times_column(s00, s01, s02, s02, s12, s22)
    r[1, 0] = (0.0 + two_eta * s10) + 2.0 * row_times_column(s10, s11, s12, s00, s10, s20)
    r[1, 1] = (1.0 + two_eta * s11) + 2.0 * row_times_column(s10, s11, s12, s01, s11, s21)
    r[1, 2] = (0.0 + two_eta * s12) + 2.0 * row_times_column(s10, s11, s12, s02, s12, s22)
    r[2, 0] = (0.0 + two_eta * s20) + 2.0 * row_times_column(s20, s21, s22, s00, s10, s20)
    r[2, 1] = (0.0 + two_eta * s21) + 2.0 * row_times_column(s20, s21, s22, s01, s11, s21)
    r[2, 2] = (1.0 + two_eta * s22) + 2.0 * row_times_column(s20, s21, s22, s02, s12, s22)
    return r


@njit(cache=True)
def quaternion_rate(q, omega, gain):
    """q' = T(q) omega + gain/2 (1 - q^T q) q, 1/s (Fossen 2021, Eqs. 2.83, 2.93); ``omega``
    the body-frame angular velocity, rad/s; ``gain`` 1/s."""
    eta, e1, e2, e3 = q[0], q[1], q[2], q[3]
    p, r_q, r = omega[0], omega[1], omega[2]
    lam = 0.5 * gain * (1.0 - (eta * eta + e1 * e1 + e2 * e2 + e3 * e3))
    out = np.empty(4)
    out[0] = 0.5 * (-e1 * p - e2 * r_q - e3 * r) + lam * eta
    out[1] = 0.5 * (eta * p - e3 * r_q + e2 * r) + lam * e1
    out[2] = 0.5 * (e3 * p + eta * r_q - e1 * r) + lam * e2
    out[3] = 0.5 * (-e2 * p + e1 * r_q + eta * r) + lam * e3
    return out


@njit(cache=True)
def euler_angles(q):
    """(phi, theta, psi), rad, of the unit quaternion ``q`` (zyx; Fossen 2021, Eq. 2.89, with
    theta = atan2(-R_31, |(R_32, R_33)|), which keeps every digit near +-90 deg):
    theta in [-pi/2, pi/2], phi and psi in (-pi, pi]; at theta = +-pi/2 only phi -+ psi is
    defined and the split between them is arbitrary (the state ``q`` stays regular)."""
    return rotation_euler_angles(rotation(q))


@njit(cache=True)
def rotation_euler_angles(r):
    """(phi, theta, psi), rad, of the rotation matrix ``r`` = R(q) (:func:`euler_angles`)."""
    phi = math.atan2(r[2, 1], r[2, 2])
    theta = math.atan2(-r[2, 0], math.hypot(r[2, 1], r[2, 2]))  # asin loses digits at 90
    psi = math.atan2(r[1, 0], r[0, 0])
    return np.array([phi, theta, psi])


@njit(cache=True)
def quaternion_from_euler(phi, theta, psi):
    """The unit quaternion of zyx Euler angles (roll ``phi``, pitch ``theta``, yaw ``psi``,
    rad; Fossen 2021, Eq. 2.90 in its product form)."""
    cp, sp = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return np.array([cy * ct * cp + sy * st * sp, cy * ct * sp - sy * st * cp,
                     cy * st * cp + sy * ct * sp, sy * ct * cp - cy * st * sp])
