"""The flexible folding joints (Eq. 7, Fig. 3(c), Table I) and the panel weight-buoyancy.

Angles in rad, torques in N m about the panel's joint axis (the hinge span axis), in the
direction of increasing gamma.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def joint_torque(gamma, gamma_dot, soft_sign, k_soft, k_stiff, damping, rest):
    """Elastic and damping torque of one joint, N m (Eqs. 7 and 9).

    ``soft_sign`` (+1 or -1) is the direction of gamma in which the panel folds against the
    soft stiffness k_f (N m/rad); the other side is held by k_b. ``rest`` (rad, towards the soft
    side) is the rest angle, also where the stiffness switches, so the torque is continuous and
    the potential 1/2 k (gamma - gamma_rest)^2 is C^1. ``damping`` b_f in N m s/rad.
    """
    delta = gamma - soft_sign * rest
    k = k_soft if soft_sign * delta > 0.0 else k_stiff
    return -k * delta - damping * gamma_dot


@njit(cache=True)
def joint_energy(gamma, soft_sign, k_soft, k_stiff, rest):
    """Elastic potential energy 1/2 k_gamma (gamma - gamma_rest)^2 of one joint, J (Eq. 7)."""
    delta = gamma - soft_sign * rest
    k = k_soft if soft_sign * delta > 0.0 else k_stiff
    return 0.5 * k * delta * delta


@njit(cache=True)
def buoyancy_torque(gamma, panel, weight_moment):
    """-dP/dgamma of the weight-buoyancy term m_BG g c_d (cos g1 - cos g2), N m (Eq. 7).

    ``panel`` 1 (above the hinge, its centroid at height +c_d cos g) or 2 (below);
    ``weight_moment`` = m_BG g c_d in N m.
    """
    return weight_moment * math.sin(gamma) if panel == 1 else -weight_moment * math.sin(gamma)


@njit(cache=True)
def buoyancy_energy(gamma, panel, weight_moment):
    """Weight-buoyancy potential of one panel, J (Eq. 7)."""
    return weight_moment * math.cos(gamma) if panel == 1 else -weight_moment * math.cos(gamma)
