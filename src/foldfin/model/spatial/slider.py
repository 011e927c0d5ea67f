"""The centre-variation mechanism: a mass that slides along the body axis, compiled (the paper's
future work in its conclusion: "the deep steering direction is controlled through the robot
center variation mechanism"; docs/model.md, "The centre-variation mechanism").

The slider of mass m_s (part of ``body.mass``) runs on a track parallel to x_B at the height
z_s; ``body3d``'s centre of gravity and inertias are the robot's with the slider at its centre
r_0 = (0, 0, z_s), and the slider at x_s sits at r_s = (x_s, 0, z_s). Its motion relative to
the body is prescribed by its position servo, a first-order lag saturated at the travel and at
a speed limit,

    x_s' = sat_speed(omega_s (sat_travel(x_s,cmd) - x_s)),
    x_s'' = -omega_s x_s' where the speed is not saturated, 0 where it is

(a piecewise-constant command: its own rate is not a state), and the body's equations
(Fossen 2021, Eq. 8.1, with the rigid-body matrices of Eqs. 3.44 and 3.63 for the moving point
mass) become

    (M + dM(x_s)) nu' + (C(nu) + dC(nu, x_s)) nu + D(nu) nu + g(eta) + dg(eta, x_s)
        = tau - [f_rel; r_s x f_rel],    f_rel = m_s (x_s'' e_x + 2 omega x x_s' e_x),

dM, dC and dg the point mass's M_RB, C_RB and weight at r_s less those at r_0 and f_rel the
slider's relative and Coriolis inertia, its reaction on the body. The state is the body's
(:mod:`foldfin.model.spatial.kinetics`) with x_s appended.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foldfin.config.params import Config
from foldfin.model.spatial.kinematics import QUATERNION_GAIN, quaternion_rate, skew
from foldfin.model.spatial.kinetics import (
    I_NU,
    I_POSITION,
    I_QUATERNION,
    P_GAIN,
    body_terms,
    pack,
)
from foldfin.model.spatial.restoring import restoring
from foldfin.model.spatial.rigid_body import rigid_body_coriolis

I_SLIDER = 13
"""Offset of x_s (m) in the state."""
N_STATE = 14

S_MASS, S_Z, S_TRAVEL, S_BANDWIDTH, S_SPEED, S_WEIGHT = range(6)
"""Offsets in the slider's parameter vector: m_s (kg), z_s (m), travel (m), omega_s (rad/s),
speed limit (m/s), m_s g (N)."""
N_SLIDER = 6


def pack_slider(config: Config) -> np.ndarray:
    """The slider's parameter vector (:data:`N_SLIDER`) of ``config.body3d``."""
    b3 = config.body3d
    if b3.slider_mass > config.body.mass:
        raise ValueError(f"body3d.slider_mass: expected at most body.mass = "
                         f"{config.body.mass!r} kg (the slider is part of the body), got "
                         f"{b3.slider_mass!r}")
    slider = np.zeros(N_SLIDER)
    slider[S_MASS] = b3.slider_mass
    slider[S_Z] = b3.slider_z
    slider[S_TRAVEL] = b3.slider_travel
    slider[S_BANDWIDTH] = b3.slider_bandwidth
    slider[S_SPEED] = b3.slider_speed
    slider[S_WEIGHT] = b3.slider_mass * config.fluid.gravity
    return slider


@njit(cache=True)
def servo(position, command, travel, bandwidth, speed):
    """(x_s' in m/s, x_s'' in m/s^2) of the slider at ``position`` (m) under ``command`` (m),
    clipped to +-``travel`` (m), with the servo's ``bandwidth`` (rad/s) and speed limit
    ``speed`` (m/s)."""
    target = min(max(command, -travel), travel)
    rate = bandwidth * (target - position)
    if rate > speed:
        return speed, 0.0
    if rate < -speed:
        return -speed, 0.0
    return rate, -bandwidth * rate


@njit(cache=True)
def point_mass_matrix(m, r):
    """M_RB (6 x 6) of a point mass ``m`` (kg) at ``r`` (m, body frame) about the origin."""
    s = skew(r)
    out = np.zeros((6, 6))
    out[0:3, 0:3] = m * np.eye(3)
    out[0:3, 3:6] = -m * s
    out[3:6, 0:3] = m * s
    out[3:6, 3:6] = -m * (s @ s)
    return out


@njit(cache=True)
def slider_terms(position, rate, acceleration, omega, rot, slider):
    """The slider's share of the body's equations at ``position`` x_s (m), its servo's
    ``rate`` (m/s) and ``acceleration`` (m/s^2), the body's angular velocity ``omega`` (rad/s)
    and attitude ``rot`` (body to inertial): ``(dM, dC, dg, reaction)``, dM and dC (6 x 6)
    and dg (6) the point mass's M_RB, C_RB(nu) and weight at r_s less those at r_0, and
    ``reaction`` (6; N, N m) the load [f_rel; r_s x f_rel] its relative motion takes from
    the body."""
    m_s = slider[S_MASS]
    r_s = np.array([position, 0.0, slider[S_Z]])
    r_0 = np.array([0.0, 0.0, slider[S_Z]])
    d_mass = point_mass_matrix(m_s, r_s) - point_mass_matrix(m_s, r_0)
    d_coriolis = rigid_body_coriolis(m_s, r_s, -m_s * (skew(r_s) @ skew(r_s)), omega) \
        - rigid_body_coriolis(m_s, r_0, -m_s * (skew(r_0) @ skew(r_0)), omega)
    zero = np.zeros(3)
    d_weight = np.array(restoring(rot, slider[S_WEIGHT], 0.0, r_s, zero)) \
        - np.array(restoring(rot, slider[S_WEIGHT], 0.0, r_0, zero))
    relative = np.array([rate, 0.0, 0.0])
    f_rel = m_s * (np.array([acceleration, 0.0, 0.0]) + 2.0 * np.cross(omega, relative))
    reaction = np.empty(6)
    reaction[0:3] = f_rel
    reaction[3:6] = np.cross(r_s, f_rel)
    return d_mass, d_coriolis, d_weight, reaction


@njit(cache=True)
def slider_rhs(x, tau, command, params, slider, out):
    """Write x' (14) into ``out`` for the state ``x`` (13 of the body, then x_s in m), the
    external load ``tau`` (6; N, N m, body frame), the slider's ``command`` (m), the body's
    packed ``params`` and the slider's ``slider``."""
    q = x[I_QUATERNION:I_QUATERNION + 4]
    nu = x[I_NU:I_NU + 6]
    omega = nu[3:6]
    rate, acceleration = servo(x[I_SLIDER], command, slider[S_TRAVEL], slider[S_BANDWIDTH],
                               slider[S_SPEED])
    rot, mass, coriolis, hull, weight = body_terms(x, params)
    d_mass, d_coriolis, d_weight, reaction = slider_terms(x[I_SLIDER], rate, acceleration,
                                                          omega, rot, slider)
    load = (tau - reaction) + hull - (coriolis + d_coriolis) @ nu - (weight + d_weight)
    out[I_POSITION:I_POSITION + 3] = rot @ nu[0:3]
    out[I_QUATERNION:I_QUATERNION + 4] = quaternion_rate(q, omega, params[P_GAIN])
    out[I_NU:I_NU + 6] = np.linalg.solve(mass + d_mass, load)
    out[I_SLIDER] = rate


class SliderBody:
    """The compiled body of ``config`` with its slider under a constant body-frame load ``tau``
    (6; N, N m) and a constant slider ``command`` (m), ready for ``solve_ivp(body.rhs, span,
    x0)`` with the state of :func:`slider_state`."""

    def __init__(self, config: Config, tau: np.ndarray | None = None, command: float = 0.0,
                 quaternion_gain: float = QUATERNION_GAIN) -> None:
        self.config = config
        self.params = pack(config, quaternion_gain)
        self.slider = pack_slider(config)
        self.tau = np.zeros(6) if tau is None else np.asarray(tau, dtype=np.float64)
        self.command = float(command)

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """x' (14) at time ``t`` (s) and state ``x`` (14)."""
        out = np.empty(N_STATE)
        slider_rhs(np.ascontiguousarray(x, dtype=np.float64), self.tau, self.command,
                   self.params, self.slider, out)
        return out


def slider_state(body_state: np.ndarray, position: float = 0.0) -> np.ndarray:
    """The state (14) of a body state (13, :func:`foldfin.model.spatial.kinetics.state`) and
    the slider's ``position`` x_s (m)."""
    return np.append(np.asarray(body_state, dtype=float), float(position))
