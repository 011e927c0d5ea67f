"""A plain numpy reference of the six-degree-of-freedom body, written apart from the compiled one.

Newton-Euler about the origin (Fossen 2021, Eq. 3.62) with the vector products written out,
Kirchhoff's equations for the added mass (Lamb 1932, Sec. 124: d/dt of the fluid impulse
(P, H) in the turning frame, F = -(P' + omega x P), M = -(H' + omega x H + v x P)), the
attitude from scipy's :class:`~scipy.spatial.transform.Rotation`, the weight and the buoyancy
as inertial forces at their points, the hull's drag and lift from the cross-flow vector, and
the centre-variation mechanism's slider as a particle under Newton's law
(:class:`ReferenceSliderBody`).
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

    def forces(self, x, nu_r=None) -> np.ndarray:
        """Every load on the body except the inertial ones (6; N, N m, body frame); the hull's
        drag and lift read ``nu_r`` (the velocity relative to the water, 6) when given."""
        rot = self.rotation(x[3:7])
        up = rot.T @ EZ
        f_w, f_b = -self.weight * up, self.buoyancy * up  # buoyancy acts at the origin
        static = np.concatenate([f_w + f_b, np.cross(self.r_g, f_w)])
        return self.tau + static + self.hull_load(x[7:] if nu_r is None else nu_r)

    def velocity_terms(self, nu, current=None) -> np.ndarray:
        """The velocity products on the left: Newton-Euler's and Kirchhoff's. In a current
        ``current`` (the water's velocity at the origin, body frame, 3; m/s) the fluid's
        impulse is that of nu_r = nu - (current, 0), less M_A nu_c' with the steady current's
        nu_c' = (-omega x current, 0) (Fossen 2021, Sec. 10.3)."""
        m, r = self.m, self.r_g
        v, w = nu[:3], nu[3:]
        inertia_o = self.inertia_g + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
        rigid = np.concatenate([m * (np.cross(w, v) + np.cross(w, np.cross(w, r))),
                                np.cross(w, inertia_o @ w) + m * np.cross(r, np.cross(w, v))])
        if current is None:
            impulse = self.added * nu
            fluid = np.concatenate([np.cross(w, impulse[:3]),
                                    np.cross(w, impulse[3:]) + np.cross(v, impulse[:3])])
            return rigid + fluid
        v_r = v - current
        impulse = self.added * np.concatenate([v_r, w])
        fluid = np.concatenate([np.cross(w, impulse[:3]),
                                np.cross(w, impulse[3:]) + np.cross(v_r, impulse[:3])])
        fluid[:3] += self.added[:3] * np.cross(w, current)  # -M_A nu_c'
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


class ReferenceSliderBody(ReferenceBody):
    """The body of ``config`` with its slider (``body3d.slider_*``) under a constant load
    ``tau`` (6; N, N m) and slider ``command`` (m); the state (14) is the body's and x_s (m).

    Newton's law for the slider as a particle: its inertial acceleration in the body frame is
    v' + omega' x r + omega x v + omega x (omega x r) + 2 omega x r' + r'' at r = (x_s, 0, z_s);
    the body's own mass distribution already holds it at r_0 = (0, 0, z_s), so the system is
    the body, plus the particle at r, less a particle at rest at r_0."""

    def __init__(self, config: Config, tau=None, command: float = 0.0,
                 quaternion_gain: float = 0.0) -> None:
        super().__init__(config, tau, quaternion_gain)
        b3 = config.body3d
        self.m_s, self.z_s = b3.slider_mass, b3.slider_z
        self.travel, self.bandwidth, self.speed = (b3.slider_travel, b3.slider_bandwidth,
                                                   b3.slider_speed)
        self.command = float(command)

    def servo(self, x_s: float) -> tuple[float, float]:
        """(x_s', x_s''): the first-order lag to the clipped command, its speed clipped."""
        unsaturated = self.bandwidth * (float(np.clip(self.command, -self.travel,
                                                      self.travel)) - x_s)
        if abs(unsaturated) > self.speed:
            return math.copysign(self.speed, unsaturated), 0.0
        return unsaturated, -self.bandwidth * unsaturated

    def points(self, x_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The slider's place r and its centre r_0, m, body frame."""
        return np.array([x_s, 0.0, self.z_s]), np.array([0.0, 0.0, self.z_s])

    def slider_mass_matrix(self, x_s: float) -> np.ndarray:
        """M (6 x 6) of body and fluid with the slider at ``x_s``: the momenta of each unit
        velocity, the particle's at r replacing the one at r_0."""
        mass = self.mass_matrix()
        r, r_0 = self.points(x_s)
        for i in range(6):
            nu = np.eye(6)[i]
            for point, sign in ((r, 1.0), (r_0, -1.0)):
                p = self.m_s * (nu[:3] + np.cross(nu[3:], point))
                mass[:3, i] += sign * p
                mass[3:, i] += sign * np.cross(point, p)
        return mass

    def rhs(self, t, x) -> np.ndarray:
        """x' (14) at the state ``x``."""
        x = np.asarray(x, dtype=float)
        nu, x_s = x[7:13], float(x[13])
        out = np.empty(14)
        out[:13] = super().rhs(t, x[:13])  # kinematics; its nu' is replaced below
        weight, particle = self.slider_loads(x)
        load = self.forces(x[:13]) + weight - self.velocity_terms(nu) - particle
        out[7:13] = np.linalg.solve(self.slider_mass_matrix(x_s), load)
        out[13] = self.servo(x_s)[0]
        return out

    def slider_loads(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(weight, particle) (6 each; N, N m, body frame) of the slider at the state ``x``
        (14): the moment of its weight moved from r_0 to r, and its velocity products and
        relative and Coriolis inertia (the particle's less the one at rest at r_0), which go
        to the left."""
        nu, x_s = x[7:13], float(x[13])
        rate, acceleration = self.servo(x_s)
        r, r_0 = self.points(x_s)
        v, w = nu[:3], nu[3:]
        relative = np.array([rate, 0.0, 0.0])
        bias = self.m_s * (np.cross(w, v) + np.cross(w, np.cross(w, r))
                           + 2.0 * np.cross(w, relative) + np.array([acceleration, 0.0, 0.0]))
        bias_0 = self.m_s * (np.cross(w, v) + np.cross(w, np.cross(w, r_0)))
        particle = np.concatenate([bias - bias_0, np.cross(r, bias) - np.cross(r_0, bias_0)])
        up = self.rotation(x[3:7]).T @ EZ
        weight = np.concatenate([np.zeros(3),
                                 np.cross(r - r_0, -self.m_s * self.config.fluid.gravity * up)])
        return weight, particle

    def momentum(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Linear and angular momentum of body, slider and fluid about the inertial origin, in
        the inertial frame (kg m/s, kg m^2/s): constant with the fluid's damping and gravity
        off."""
        x = np.asarray(x, dtype=float)
        x_s = float(x[13])
        rot = self.rotation(x[3:7])
        r, _ = self.points(x_s)
        relative = self.m_s * np.array([self.servo(x_s)[0], 0.0, 0.0])
        momenta = self.slider_mass_matrix(x_s) @ x[7:13]
        linear = rot @ (momenta[:3] + relative)
        return linear, rot @ (momenta[3:] + np.cross(r, relative)) + np.cross(x[:3], linear)

    def centre_of_mass(self, x) -> np.ndarray:
        """The inertial position of the centre of mass of body and slider, m."""
        x = np.asarray(x, dtype=float)
        offset = (self.m * self.r_g + self.m_s * np.array([x[13], 0.0, 0.0])) / self.m
        return x[:3] + self.rotation(x[3:7]) @ offset
