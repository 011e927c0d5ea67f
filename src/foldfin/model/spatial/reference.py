"""A plain numpy reference of the six-degree-of-freedom body, written apart from the compiled one.

Newton-Euler about the origin (Fossen 2021, Eq. 3.62) with the vector products written out,
Kirchhoff's equations for the added mass (Lamb 1932, Sec. 124: d/dt of the fluid impulse
(P, H) in the turning frame, F = -(P' + omega x P), M = -(H' + omega x H + v x P)), the
attitude from scipy's :class:`~scipy.spatial.transform.Rotation`, the weight and the buoyancy
as inertial forces at their points, and the hull's drag and lift from the cross-flow vector.
It imports none of the compiled kernels: only the configuration and Lamb's k-factors
(:func:`foldfin.model.spatial.added_mass.lamb_k_factors`, plain Python, checked against
Lamb's table in the tests). Slow; for tests.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from foldfin.config.params import Config
from foldfin.model.spatial.added_mass import lamb_k_factors

EZ = np.array([0.0, 0.0, 1.0])


class ReferenceBody:
    """The body of ``config`` under a constant body-frame load ``tau`` (6; N, N m); the state
    (13) is that of :mod:`foldfin.model.spatial.kinetics`."""

    def __init__(self, config: Config, tau=None, quaternion_gain: float = 0.0) -> None:
        c, b3 = config, config.body3d
        self.config = config
        self.tau = np.zeros(6) if tau is None else np.asarray(tau, dtype=float)
        self.gain = quaternion_gain
        self.m = c.body.mass
        self.r_g = np.array([b3.cg_x, b3.cg_y, b3.cg_z])
        self.inertia_g = np.diag([b3.inertia_x, b3.inertia_y, c.body.inertia_z])
        bh = c.body_hydro
        if b3.added_mass == "table":
            self.added = np.array([bh.added_mass_x, bh.added_mass_y, bh.added_mass_y, 0.0,
                                   bh.added_inertia_z, bh.added_inertia_z])
        else:
            a, b = c.body.semi_axis_a, c.body.semi_axis_b
            k1, k2, kr = lamb_k_factors(a, b)
            md = c.fluid.density * 4.0 / 3.0 * math.pi * a * b * b
            idd = md * (a * a + b * b) / 5.0
            self.added = np.array([k1 * md, k2 * md, k2 * md, 0.0, kr * idd, kr * idd])
        self.weight = self.m * c.fluid.gravity
        self.buoyancy = self.weight + b3.net_buoyancy

    def mass_matrix(self) -> np.ndarray:
        """M (6 x 6): the kinetic energy 1/2 nu^T M nu of body and fluid, written as the
        kinetic energy of the mass point at r_g plus its spin plus the fluid's."""
        m, r = self.m, self.r_g
        mass = np.zeros((6, 6))
        for i in range(6):  # column i: the momenta of the unit velocity e_i
            nu = np.eye(6)[i]
            v, w = nu[:3], nu[3:]
            v_g = v + np.cross(w, r)
            mass[:3, i] = m * v_g
            mass[3:, i] = np.cross(r, m * v_g) + self.inertia_g @ w
        return mass + np.diag(self.added)

    def rotation(self, q) -> np.ndarray:
        """R, body to inertial, of the quaternion (eta, eps) (scipy's is scalar-last)."""
        return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()

    def hull_load(self, nu) -> np.ndarray:
        """Drag along -V, lift against the cross-flow in the plane of V and x_B, moments."""
        c, b3 = self.config, self.config.body3d
        bh = c.body_hydro
        vel = nu[:3]
        speed = float(np.linalg.norm(vel))
        q_dyn = 0.5 * c.fluid.density * speed**2 * bh.wetted_area
        load = np.zeros(6)
        if speed > 0.0:
            load[:3] = -q_dyn * bh.drag_coefficient * vel / speed
            cross = vel - vel[0] * np.array([1.0, 0.0, 0.0])
            s = float(np.linalg.norm(cross))
            if s > 0.0:
                alpha = math.atan2(s, abs(vel[0]))
                sign = 1.0 if vel[0] >= 0.0 else -1.0
                direction = sign * (s * np.array([1.0, 0.0, 0.0]) - vel[0] * cross / s) / speed
                load[:3] += q_dyn * bh.lift_coefficient * alpha * direction
        p, q, r = nu[3:]
        load[3] = -b3.roll_damping * p - b3.roll_moment_coefficient * p * abs(p)
        load[4] = -b3.pitch_moment_coefficient * q * abs(q)
        load[5] = -bh.moment_coefficient * r * abs(r)
        return load

    def forces(self, x) -> np.ndarray:
        """Every load on the body except the inertial ones (6; N, N m, body frame)."""
        rot = self.rotation(x[3:7])
        up = rot.T @ EZ
        f_w, f_b = -self.weight * up, self.buoyancy * up  # buoyancy acts at the origin
        static = np.concatenate([f_w + f_b, np.cross(self.r_g, f_w)])
        return self.tau + static + self.hull_load(x[7:])

    def velocity_terms(self, nu) -> np.ndarray:
        """The velocity products on the left: Newton-Euler's and Kirchhoff's."""
        m, r = self.m, self.r_g
        v, w = nu[:3], nu[3:]
        inertia_o = self.inertia_g + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
        rigid = np.concatenate([m * (np.cross(w, v) + np.cross(w, np.cross(w, r))),
                                np.cross(w, inertia_o @ w) + m * np.cross(r, np.cross(w, v))])
        impulse = self.added * nu
        fluid = np.concatenate([np.cross(w, impulse[:3]),
                                np.cross(w, impulse[3:]) + np.cross(v, impulse[:3])])
        return rigid + fluid

    def rhs(self, t, x) -> np.ndarray:
        """x' (13) at the state ``x``."""
        x = np.asarray(x, dtype=float)
        q, nu = x[3:7], x[7:]
        rot = self.rotation(q)
        out = np.empty(13)
        out[:3] = rot @ nu[:3]
        eta, eps = q[0], q[1:]
        w = nu[3:]
        # q' = 1/2 q (x) (0, w), Hamilton product
        out[3] = -0.5 * np.dot(eps, w)
        out[4:7] = 0.5 * (eta * w + np.cross(eps, w))
        out[3:7] += 0.5 * self.gain * (1.0 - np.dot(q, q)) * q
        out[7:] = np.linalg.solve(self.mass_matrix(), self.forces(x) - self.velocity_terms(nu))
        return out

    def energy(self, x) -> float:
        """1/2 nu^T M nu + potential of weight and buoyancy, J."""
        nu = np.asarray(x[7:], dtype=float)
        rot = self.rotation(x[3:7])
        z_g = x[2] + (rot @ self.r_g)[2]
        return 0.5 * nu @ self.mass_matrix() @ nu + self.weight * z_g - self.buoyancy * x[2]

    def impulse(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Linear and angular impulse of body and fluid about the inertial origin, in the
        inertial frame (kg m/s, kg m^2/s); constant with the fluid's damping and gravity off
        (Kirchhoff)."""
        rot = self.rotation(x[3:7])
        momenta = self.mass_matrix() @ np.asarray(x[7:], dtype=float)
        linear = rot @ momenta[:3]
        return linear, rot @ momenta[3:] + np.cross(x[:3], linear)
