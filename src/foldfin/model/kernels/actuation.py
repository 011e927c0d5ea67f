"""Drive torques: the two-phase stroke waveform (Eq. 16) and its amplitude modulation (Eq. 17).

Sign convention: torques act about +z_B on the hinge (counter-clockwise positive, Fig. 4).
``tau(t) > 0`` in the recovery stroke (first part of each cycle, t = 0 starts one), which
turns the right fin's tip forward (theta_R increasing); the left fin receives ``-tau(t)``.
All functions are pure scalar kernels compiled with numba; ``.py_func`` is the plain Python.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def stroke_torque(t, period, t_recovery, t_power, peak_recovery, peak_power):
    """Eq. 16: the base torque tau(t), N m.

    ``t`` s; ``period`` = T_w, ``t_recovery`` = T_r, ``t_power`` = T_p (s); peaks P_r, P_p
    (N m). The phase uses N = floor(t / T_w) (printed as floor(1/T_w), a typo).
    """
    phase = t - math.floor(t / period) * period
    if phase < t_recovery:
        return peak_recovery * math.sin(math.pi * phase / t_recovery)
    return peak_power * math.sin(math.pi * (phase - t_recovery) / t_power + math.pi)


@njit(cache=True)
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True)
def modulated_torque(tau, error, k_delta, sign, side):
    """Eq. 17 for one fin, N m.

    ``tau`` base torque (N m); ``error`` direction error theta_K - theta_K^ref (rad), either
    instantaneous or averaged over the last cycle; ``k_delta`` 1/rad; ``sign`` +1 for the
    printed sign, -1 for the stabilising one; ``side`` +1 for the right fin
    (tau_R = tau (1 + s k e sign(tau))) and -1 for the left (tau_L = -tau (1 + s k e sign(-tau))).
    """
    drive = side * tau
    return drive * (1.0 + sign * k_delta * error * _sign(drive))


@njit(cache=True)
def servo_torque(theta, theta_dot, theta_ref, kp, kd):
    """PD servo holding a passive fin at its reference (``passive_fin = "servo"``), N m."""
    return -kp * (theta - theta_ref) - kd * theta_dot


@njit(cache=True)
def hinge_stop_torque(theta, theta_dot, lower, upper, stiffness, damping, depth):
    """One-sided spring-damper stop keeping theta in [lower, upper] (rad), N m.

    Acts only while penetrating and only pushes the fin back (never pulls it into the body).
    Its damping (N m s/rad) builds up linearly over the first ``depth`` (rad) of
    penetration, so that the torque is continuous at the edge (Hunt and Crossley); with
    ``depth`` = 0 it acts in full from the edge.
    """
    if theta < lower:
        return max(0.0, stiffness * (lower - theta)
                   - stop_damping_at(lower - theta, damping, depth) * theta_dot)
    if theta > upper:
        return min(0.0, -stiffness * (theta - upper)
                   - stop_damping_at(theta - upper, damping, depth) * theta_dot)
    return 0.0


@njit(cache=True, inline="always")
def stop_damping_at(penetration, damping, depth):
    """The hinge stop's damping (N m s/rad) at ``penetration`` (rad, > 0): ``damping`` times
    ``penetration / depth`` over the first ``depth`` (rad), ``damping`` beyond (and for
    ``depth`` = 0)."""
    if penetration < depth:
        return damping * (penetration / depth)
    return damping
