"""The six-degree-of-freedom body in Fossen's vector form, compiled (Fossen 2021, Eqs. 2.101, 8.1):

    p' = R(q) v,    q' = T(q) omega + gamma/2 (1 - q^T q) q,
    (M_RB + M_A) nu' + C_RB(nu) nu + C_A(nu) nu + D(nu) nu + g(eta) = tau,

the state x = (p, q, nu): the origin's inertial position p (m, z up), the attitude quaternion q
and the body-frame velocity nu = (u, v, w, p, q, r) (m/s, rad/s); tau (N, N m) the load of
everything else on the body (the fins, next). Still water: no current.

:func:`pack` turns a :class:`~foldfin.config.params.Config` into the parameter vector of the
compiled right-hand side :func:`body_rhs`; :class:`SpatialBody` wraps both for
``scipy.integrate.solve_ivp``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foldfin.config.params import Config
from foldfin.model.spatial.added_mass import added_mass_coriolis, added_mass_matrix
from foldfin.model.spatial.damping import hull_damping
from foldfin.model.spatial.kinematics import QUATERNION_GAIN, quaternion_rate, rotation
from foldfin.model.spatial.restoring import restoring
from foldfin.model.spatial.rigid_body import (
    centre_of_gravity,
    inertia_about_origin,
    rigid_body_coriolis,
    rigid_body_mass,
)

I_POSITION, I_QUATERNION, I_NU = 0, 3, 7
"""Offsets of p (3), q (4) and nu (6) in the state."""
N_STATE = 13

P_MASS, P_ADDED, P_M, P_RG, P_RB, P_IO = 0, 36, 72, 73, 76, 79
"""Offsets in the parameter vector: M_RB + M_A (36, row-major), M_A (36), m, r_g (3), r_b (3; zero:
the origin is the centre of buoyancy),
I_o (9, row-major)."""
P_WEIGHT, P_BUOYANCY, P_RHO, P_AREA, P_CD, P_CL, P_CYAW, P_CPITCH, P_KP, P_KPP, P_GAIN = \
    range(88, 99)
"""Offsets of W, B (N), rho, S, C_D, C_L, C_M, C_M,theta, K_p, K_pp and the quaternion gain."""
N_PARAMS = 99


def pack(config: Config, quaternion_gain: float = QUATERNION_GAIN) -> np.ndarray:
    """The parameter vector (:data:`N_PARAMS`) of :func:`body_rhs` for ``config``."""
    b3, bh, fluid = config.body3d, config.body_hydro, config.fluid
    added = added_mass_matrix(config)
    params = np.zeros(N_PARAMS)
    params[P_MASS:P_MASS + 36] = (rigid_body_mass(config) + added).ravel()
    params[P_ADDED:P_ADDED + 36] = added.ravel()
    params[P_M] = config.body.mass
    params[P_RG:P_RG + 3] = centre_of_gravity(config)
    params[P_IO:P_IO + 9] = inertia_about_origin(config).ravel()
    weight = config.body.mass * fluid.gravity
    params[P_WEIGHT] = weight
    params[P_BUOYANCY] = weight + b3.net_buoyancy
    params[P_RHO] = fluid.density
    params[P_AREA] = bh.wetted_area
    params[P_CD] = bh.drag_coefficient
    params[P_CL] = bh.lift_coefficient
    params[P_CYAW] = bh.moment_coefficient
    params[P_CPITCH] = b3.pitch_moment_coefficient
    params[P_KP] = b3.roll_damping
    params[P_KPP] = b3.roll_moment_coefficient
    params[P_GAIN] = quaternion_gain
    return params


@njit(cache=True)
def body_terms(x, params):
    """The terms of the body's equations at the state ``x`` (13 or more; the body's first):
    R(q), M (6 x 6), C_RB(nu) + C_A(nu) (6 x 6), the hull's load -D(nu) nu (6) and g(eta) (6)
    of the packed ``params``."""
    q = x[I_QUATERNION:I_QUATERNION + 4]
    nu = x[I_NU:I_NU + 6]
    rot = rotation(q)
    mass = params[P_MASS:P_MASS + 36].copy().reshape((6, 6))
    added = params[P_ADDED:P_ADDED + 36].copy().reshape((6, 6))
    inertia_o = params[P_IO:P_IO + 9].copy().reshape((3, 3))
    r_g = params[P_RG:P_RG + 3]
    r_b = params[P_RB:P_RB + 3]
    coriolis = rigid_body_coriolis(params[P_M], r_g, inertia_o, nu[3:6]) \
        + added_mass_coriolis(added, nu)
    hull = np.array(hull_damping(nu, params[P_RHO], params[P_AREA], params[P_CD],
                                 params[P_CL], params[P_CYAW], params[P_CPITCH], params[P_KP],
                                 params[P_KPP]))
    return rot, mass, coriolis, hull, np.array(restoring(rot, params[P_WEIGHT],
                                                         params[P_BUOYANCY], r_g, r_b))


@njit(cache=True)
def body_rhs(x, tau, params, out):
    """Write x' (13) into ``out`` for the state ``x`` (13), the external load ``tau`` (6; N,
    N m, body frame) and the packed ``params``."""
    q = x[I_QUATERNION:I_QUATERNION + 4]
    nu = x[I_NU:I_NU + 6]
    rot, mass, coriolis, hull, weight = body_terms(x, params)
    load = tau + hull - coriolis @ nu - weight
    out[I_POSITION:I_POSITION + 3] = rot @ nu[0:3]
    out[I_QUATERNION:I_QUATERNION + 4] = quaternion_rate(q, nu[3:6], params[P_GAIN])
    out[I_NU:I_NU + 6] = np.linalg.solve(mass, load)


class SpatialBody:
    """The compiled body of ``config`` under a constant body-frame load ``tau`` (6; N, N m),
    ready for ``solve_ivp(body.rhs, span, x0)``."""

    def __init__(self, config: Config, tau: np.ndarray | None = None,
                 quaternion_gain: float = QUATERNION_GAIN) -> None:
        self.config = config
        self.params = pack(config, quaternion_gain)
        self.tau = np.zeros(6) if tau is None else np.asarray(tau, dtype=np.float64)

    @property
    def mass(self) -> np.ndarray:
        """M = M_RB + M_A (6 x 6)."""
        return self.params[P_MASS:P_MASS + 36].reshape(6, 6).copy()

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """x' (13) at time ``t`` (s) and state ``x`` (13)."""
        out = np.empty(N_STATE)
        body_rhs(np.ascontiguousarray(x, dtype=np.float64), self.tau, self.params, out)
        return out


def state(position=(0.0, 0.0, 0.0), quaternion=(1.0, 0.0, 0.0, 0.0),
          velocity=(0.0,) * 6) -> np.ndarray:
    """The state x (13) of a position (m), a quaternion and a body velocity (m/s, rad/s)."""
    return np.concatenate([np.asarray(position, float), np.asarray(quaternion, float),
                           np.asarray(velocity, float)])
