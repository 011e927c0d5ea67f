"""Fluid forces on the body: drag, lift and yaw moment (Eq. 14) resolved as in Eq. 12.

Body frame; forces in N, moment in N m about z_B. Velocities v_x, v_y (m/s), omega_z (rad/s).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def body_fluid_forces(v_x, v_y, omega_z, rho, area, c_drag, c_lift, c_moment, printed_drag):
    """(F_x, F_y, M_z) of the body's fluid load (Eqs. 12, 14).

    * drag f_D = 1/2 rho V^2 S C_D opposite to the velocity, i.e. (-f_D cos a, -f_D sin a) with
      cos a = v_x/V, sin a = v_y/V. ``printed_drag`` true uses Eq. 12 as printed,
      (-f_D sin a, -f_D cos a), which puts no drag on pure surge.
    * lift f_L = 1/2 rho V^2 S C_L alpha, perpendicular to the velocity and opposing the
      sideslip: alpha = atan2(v_y, |v_x|) and direction (sign(v_x) v_y, -|v_x|)/V, which is
      Eq. 12's (f_L sin a, -f_L cos a) for v_x >= 0 and its mirror image when swimming backwards.
    * yaw moment tau_D = -C_M omega_z |omega_z|.
    """
    speed = math.sqrt(v_x * v_x + v_y * v_y)
    half = 0.5 * rho * area
    if printed_drag:
        fx = -half * c_drag * speed * v_y
        fy = -half * c_drag * speed * v_x
    else:
        fx = -half * c_drag * speed * v_x
        fy = -half * c_drag * speed * v_y
    alpha = math.atan2(v_y, abs(v_x))
    lift = half * c_lift * alpha * speed  # f_L / V
    sx = 1.0 if v_x >= 0.0 else -1.0
    fx += lift * sx * v_y
    fy -= lift * abs(v_x)
    mz = -c_moment * omega_z * abs(omega_z)
    return fx, fy, mz
