"""The hull's fluid damping in six degrees of freedom: the planar Eqs. 12 and 14 turned about
the body axis, and damping in roll.

Body frame; velocities nu = (u, v, w, p, q, r) in m/s and rad/s; the load tau_D = -D(nu) nu
in N and N m. With the speed V = |(u, v, w)|, the cross-flow c = (0, v, w), s = |c| and the
cross-flow angle a = atan2(s, |u|) (Eq. 14's angle of attack, measured in the plane of the
velocity and the body axis, which the hull's axial symmetry makes the only one):

* drag f_D = 1/2 rho V^2 S C_D along -V (Eq. 14, ``options.body_drag = "opposing-velocity"``);
* lift f_L = 1/2 rho V^2 S C_L a, perpendicular to V in that plane and against the
  cross-flow: along sign(u) (s e_x - u c / s)/V; with w = 0 this is Eq. 12's planar lift;
* yaw and pitch moments -C_M r |r| (Eq. 14) and -C_M,theta q |q|;
* roll -K_p p - K_pp p |p|.

Heave therefore has the sway's drag and lift, by the hull's symmetry (no coefficient of its
own).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def hull_damping(nu, rho, area, c_drag, c_lift, c_yaw, c_pitch, k_roll, k_roll_quadratic):
    """tau_D = -D(nu) nu as six numbers (N, N m) of the hull at ``nu`` (m/s, rad/s) in water
    of density ``rho`` (kg/m^3), wetted area ``area`` (m^2), C_D, C_L (1/rad), C_M and
    C_M,theta (N m s^2/rad^2), K_p (N m s/rad) and K_pp (N m s^2/rad^2)."""
    u, v, w = nu[0], nu[1], nu[2]
    speed = math.sqrt(u * u + v * v + w * w)
    half = 0.5 * rho * area
    tau_u = -half * c_drag * speed * u
    tau_v = -half * c_drag * speed * v
    tau_w = -half * c_drag * speed * w
    cross = math.sqrt(v * v + w * w)
    if cross > 0.0:
        alpha = math.atan2(cross, abs(u))
        lift = half * c_lift * alpha * speed  # f_L / V
        sx = 1.0 if u >= 0.0 else -1.0
        tau_u += lift * sx * cross
        tau_v -= lift * abs(u) * v / cross
        tau_w -= lift * abs(u) * w / cross
    p, q, r = nu[3], nu[4], nu[5]
    return (tau_u, tau_v, tau_w, -k_roll * p - k_roll_quadratic * p * abs(p),
            -c_pitch * q * abs(q), -c_yaw * r * abs(r))
