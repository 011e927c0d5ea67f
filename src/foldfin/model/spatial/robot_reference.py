"""A plain numpy reference of the six-DOF robot, written apart from the compiled one.

The planar reference (:mod:`foldfin.model.reference`) extended to 3-D (docs/model.md, "Six
degrees of freedom: the fins"): each fin part is a frame pinned at its shaft ``s_K``, tilted
about ``y_B`` by the directional angle ``beta_K``, turned about the tilted shaft by theta and
(a panel) about its tilted span axis by gamma. Velocities and accelerations come from the
rigid-body formulas ``v = v_s + W x rho``, ``a = a_s + alpha x rho + W x (W x rho)`` frame by
frame, the generalised forces from the partial velocities (Kane); the body with its slider is
:class:`~foldfin.model.spatial.reference.ReferenceSliderBody`; the force laws are
:mod:`foldfin.model.reference_forces`'. Nothing comes from the compiled kernels, the generated
fins or the engine (``tests/model/test_reference_independent.py``). Slow; for tests::

    robot = ReferenceRobot(config)
    sol = solve_ivp(robot.rhs, (0, 2), robot.start_state(), method="DOP853")
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from foldfin.config.params import Config
from foldfin.model import reference_forces as law
from foldfin.model.command import Actuation
from foldfin.model.layout import (
    FIN_STRIDE,
    I_MOD_INT_L,
    I_NU,
    I_PSI,
    I_Q_FIN,
    I_X,
    I_Y,
    J_THETA_L_DOT,
    K_BETA_L,
    K_FIN_RATES,
    K_MOD,
    K_NU,
    K_Q_FIN,
    K_QUATERNION,
    K_SLIDER,
    K_X,
    K_Z,
    N_NU,
    N_Q_FIN,
    N_SPATIAL_BODY,
    N_SPATIAL_NU,
    N_SPATIAL_STATE,
    N_STATE,
)
from foldfin.model.reference import ReferenceModel, chord_axis, fin_axes
from foldfin.model.spatial.reference import ReferenceSliderBody

EY = np.array([0.0, 1.0, 0.0])
EZ = np.array([0.0, 0.0, 1.0])
PLANAR_NU = np.array([0, 1, 5, *range(N_SPATIAL_BODY, N_SPATIAL_NU)])
"""The robot's nu entries of the planar nu (v_x, v_y, omega_z and the fin rates), in order."""


def cross(a, b):
    """a x b of two 3-vectors (np.cross's generality costs ten times as much)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def skew(a):
    """S(a), with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def tilt(beta: float) -> np.ndarray:
    """R_beta: the rotation about y_B by beta (rad); a positive beta leans e_z towards +x_B."""
    c, s = math.cos(beta), math.sin(beta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def servo(command: float, value: float, limit: float, bandwidth: float, speed: float
          ) -> tuple[float, float]:
    """(rate, acceleration) of a first-order position servo to the command clipped at
    +-limit, its rate clipped at +-speed (the acceleration is 0 while at the speed limit)."""
    unsaturated = bandwidth * (min(max(command, -limit), limit) - value)
    if abs(unsaturated) > speed:
        return math.copysign(speed, unsaturated), 0.0
    return unsaturated, -bandwidth * unsaturated


class _Frames:
    """One fin's frames at a state: the shaft point's motion, the hinge base's and each
    panel's axes, angular velocity and angular acceleration (body frame; the accelerations
    with the given nu' and the prescribed beta'')."""

    def __init__(self, robot: ReferenceRobot, fin: int, y: np.ndarray, nudot: np.ndarray):
        nu = y[K_NU:K_NU + N_SPATIAL_NU]
        v, w = nu[:3], nu[3:6]
        s = robot.shafts[fin]
        beta = y[K_BETA_L + fin]
        beta_rate, beta_acc = robot.tilt_servo(fin, beta)
        rot = tilt(beta)
        j = N_SPATIAL_BODY + FIN_STRIDE * fin
        theta, theta_rate, theta_acc = y[K_Q_FIN + FIN_STRIDE * fin], nu[j], nudot[j]
        u, n_h = fin_axes(theta)
        self.shaft, self.index = s, j
        self.beta_rate = beta_rate
        self.u, self.n_h, self.z = rot @ u, rot @ n_h, rot @ EZ
        # the origin's, then the shaft's inertial acceleration (body frame)
        a_o = nudot[:3] + cross(w, v)
        self.v_s = v + cross(w, s)
        self.a_s = a_o + cross(nudot[3:6], s) + cross(w, cross(w, s))
        # the tilted frame turns at w + beta' e_y, the hinge base about its shaft z in it
        w_t = w + beta_rate * EY
        al_t = nudot[3:6] + beta_acc * EY + cross(w, beta_rate * EY)
        self.w_h = w_t + theta_rate * self.z
        self.al_h = al_t + theta_acc * self.z + theta_rate * cross(w_t, self.z)
        self.panels = []
        for k in (1, 2):
            gamma, gamma_rate = y[K_Q_FIN + FIN_STRIDE * fin + k], nu[j + k]
            e = rot @ chord_axis(n_h, k, gamma)
            w_p = self.w_h + gamma_rate * self.u
            al_p = self.al_h + nudot[j + k] * self.u + gamma_rate * cross(self.w_h, self.u)
            self.panels.append((e, cross(self.u, e), w_p, al_p))

    def point(self, part: int, radius: float, chord: float, width: float):
        """(r, V, a, n, J_v (3 x 12)) of a point of part 0 (the hinge axis at ``radius`` from
        the shaft) or a panel (``radius`` along the span, ``chord`` from the joint, the joint
        line ``width/2`` above or below the axis): place, inertial velocity and acceleration
        (body frame), the part's normal and the velocity's partial derivatives in nu."""
        s, j = self.shaft, self.index
        jv = np.zeros((3, N_SPATIAL_NU))
        jv[:, :3] = np.eye(3)
        rho = radius * self.u
        if part == 0:
            r = s + rho
            v = self.v_s + cross(self.w_h, rho)
            a = self.a_s + cross(self.al_h, rho) + cross(self.w_h, cross(self.w_h, rho))
            n = self.n_h
        else:
            e, n, w_p, al_p = self.panels[part - 1]
            rho = rho + (0.5 if part == 1 else -0.5) * width * self.z
            sigma = chord * e
            r = s + rho + sigma
            v = self.v_s + cross(self.w_h, rho) + cross(w_p, sigma)
            a = (self.a_s + cross(self.al_h, rho) + cross(self.w_h, cross(self.w_h, rho))
                 + cross(al_p, sigma) + cross(w_p, cross(w_p, sigma)))
            jv[:, j + part] = cross(self.u, sigma)
        jv[:, 3:6] = -skew(r)
        jv[:, j] = cross(self.z, r - s)
        return r, v, a, n, jv

    def angular(self, part: int):
        """(W, alpha, J_w (3 x 12)) of a part."""
        jw = np.zeros((3, N_SPATIAL_NU))
        jw[:, 3:6] = np.eye(3)
        jw[:, self.index] = self.z
        if part == 0:
            return self.w_h, self.al_h, jw
        _, _, w_p, al_p = self.panels[part - 1]
        jw[:, self.index + part] = self.u
        return w_p, al_p, jw


class ReferenceRobot:
    """Numpy reference of the six-DOF robot's ``M(q) nu' = f(q, nu, t)`` (12 x 12) and its
    right-hand side (the 30 slots of ``layout.SPATIAL_STATE_TABLE``).

    ``tilt_command`` (rad, left and right) and ``slider_command`` (m) are the servos'
    commands, constant in time; by default the configuration's ``body3d.tilt_left/right`` and
    the slider's centre. ``quaternion_gain`` (1/s) is the quaternion's normalisation gain."""

    def __init__(self, config: Config, actuation: Actuation | None = None,
                 stroke_start: float = 0.0, *, tilt_command=None, slider_command: float = 0.0,
                 quaternion_gain: float = 0.0):
        self.config = config
        b3 = config.body3d
        self.planar = ReferenceModel(config, actuation, stroke_start)
        self.tilt_command = (b3.tilt_left, b3.tilt_right) if tilt_command is None else \
            tuple(float(x) for x in tilt_command)
        self.gain = quaternion_gain
        self.hull = ReferenceSliderBody(config, command=slider_command)
        # the panels' net weight m_BG g is borne by the hull's buoyancy (docs/model.md)
        self.panel_weight = law.panel_weight_force(config)[2]  # -m_BG g, N
        self.hull.buoyancy -= 4.0 * self.panel_weight
        b = config.body
        self.shafts = (np.array([b.hinge_x, b.hinge_y, 0.0]),
                       np.array([b.hinge_x, -b.hinge_y, 0.0]))
        nodes, weights = np.polynomial.legendre.leggauss(config.fin_hydro.quadrature_points)
        self.nodes, self.weights = 0.5 * (nodes + 1), 0.5 * weights
        self.full = config.options.coupling == "full"
        self._hull_mass = (0.0, self.hull.slider_mass_matrix(0.0))

    # --- state -----------------------------------------------------------------------------
    def start_state(self) -> np.ndarray:
        """The state at t = 0 (30): level, at rest (but for ``run.initial_surge``), the origin
        at depth ``body3d.start_depth``; fins as the planar reference starts them; beta the
        configuration's tilts, x_s = 0."""
        y = np.zeros(N_SPATIAL_STATE)
        planar = self.planar.start_state()
        y[K_Z] = -self.config.body3d.start_depth
        y[K_QUATERNION] = 1.0
        y[K_Q_FIN:K_Q_FIN + N_Q_FIN] = planar[I_Q_FIN:I_Q_FIN + N_Q_FIN]
        y[K_NU:K_NU + N_SPATIAL_NU][PLANAR_NU] = planar[I_NU:I_NU + N_NU]
        y[K_BETA_L] = self.config.body3d.tilt_left
        y[K_BETA_L + 1] = self.config.body3d.tilt_right
        return y

    def planar_state(self, y) -> np.ndarray:
        """The planar state (``layout.STATE_TABLE``) of the robot's planar slots, the heading
        the yaw of the attitude."""
        p = np.zeros(N_STATE)
        p[I_X], p[I_Y] = y[K_X], y[K_X + 1]
        p[I_PSI] = self.rotation(y).as_euler("ZYX")[0]
        p[I_Q_FIN:I_Q_FIN + N_Q_FIN] = y[K_Q_FIN:K_Q_FIN + N_Q_FIN]
        p[I_NU:I_NU + N_NU] = y[K_NU:K_NU + N_SPATIAL_NU][PLANAR_NU]
        p[I_MOD_INT_L:I_MOD_INT_L + 2] = y[K_MOD:K_MOD + 2]
        return p

    def rotation(self, y) -> Rotation:
        """The attitude, body to inertial (scipy's quaternion is scalar-last)."""
        q = y[K_QUATERNION:K_QUATERNION + 4]
        return Rotation.from_quat([q[1], q[2], q[3], q[0]])

    def tilt_servo(self, fin: int, beta: float) -> tuple[float, float]:
        """(beta', beta'') of fin ``fin``'s shaft servo at angle ``beta`` (rad/s, rad/s^2)."""
        b3 = self.config.body3d
        return servo(self.tilt_command[fin], beta, b3.tilt_limit, b3.tilt_bandwidth,
                     b3.tilt_speed)

    def hull_state(self, y) -> np.ndarray:
        """The body-with-slider state (14) of :class:`ReferenceSliderBody`."""
        return np.concatenate([y[K_X:K_X + 7], y[K_NU:K_NU + N_SPATIAL_BODY], [y[K_SLIDER]]])

    def current(self, y, points) -> np.ndarray | None:
        """The water's velocity at body-frame points (k x 3, m), resolved in the body frame
        (k x 3, m/s); None in still water."""
        if self.config.current.kind == "none":
            return None
        rot = self.rotation(y).as_matrix()
        where = y[K_X:K_X + 3] + np.atleast_2d(points) @ rot.T
        u = law.water_velocity(self.config, where[:, :2])
        return np.column_stack([u, np.zeros(len(u))]) @ rot

    # --- kinematics and inertia ---------------------------------------------------------------
    def frames(self, y, nudot=None) -> tuple[_Frames, _Frames]:
        nudot = np.zeros(N_SPATIAL_NU) if nudot is None else nudot
        return _Frames(self, 0, y, nudot), _Frames(self, 1, y, nudot)

    def part_inertia(self, frame: _Frames, part: int) -> np.ndarray:
        """A part's centroidal inertia tensor, body frame (kg m^2)."""
        if part == 0:
            i_s, i_z, i_n = self.planar.hinge_inertia
            return (i_s * np.outer(frame.u, frame.u) + i_z * np.outer(frame.z, frame.z)
                    + i_n * np.outer(frame.n_h, frame.n_h))
        e, n, _, _ = frame.panels[part - 1]
        u = frame.u
        i_s, i_c, i_n, i_sc = self.planar.panel_inertia
        return (i_s * np.outer(u, u) + i_c * np.outer(e, e) + i_n * np.outer(n, n)
                + i_sc * (np.outer(u, e) + np.outer(e, u)))

    def centroid(self, frame: _Frames, part: int):
        """(r, V, a, n, J_v) of a part's centre of mass."""
        c = self.config
        if part == 0:
            return frame.point(0, c.hinge_length / 2, 0.0, 0.0)
        return frame.point(part, c.hinge.root_offset + c.panel.centroid_span,
                           c.panel.centroid_chord, c.hinge.width)

    def parts(self, y, frames=None):
        """Each fin part: (frame, part, mass, inertia, centroid's (r, V, a, n, J_v))."""
        c = self.config
        out = []
        for frame in self.frames(y) if frames is None else frames:
            for part in range(3):
                mass = c.hinge.mass if part == 0 else c.panel.mass
                out.append((frame, part, mass, self.part_inertia(frame, part),
                            self.centroid(frame, part)))
        return out

    def rigid_terms(self, y, frames=None):
        """The fins' rigid mass matrix and velocity products (with beta''), Kane's equations."""
        mass = np.zeros((N_SPATIAL_NU, N_SPATIAL_NU))
        bias = np.zeros(N_SPATIAL_NU)
        for frame, part, m, inertia, (_, _, a_bar, _, jv) in self.parts(y, frames):
            w, al_bar, jw = frame.angular(part)
            mass += m * jv.T @ jv + jw.T @ inertia @ jw
            bias += m * jv.T @ a_bar + jw.T @ (inertia @ al_bar + cross(w, inertia @ w))
        return mass, bias

    def strips(self, y, frames=None):
        """Every Morison strip: (fin, part, mu, drag, v_n, g (12), h, n, projection (12)), as
        the planar reference's, with v_n relative to the water at the strip's centre."""
        c = self.config
        frames = self.frames(y) if frames is None else frames
        rows, widths, lengths, places, normals, velocities = [], [], [], [], [], []
        for fin, frame in enumerate(frames):
            s = self.shafts[fin]
            for part in range(3):
                length = c.hinge_length if part == 0 else c.panel.span
                for node, weight in zip(self.nodes, self.weights):
                    ell = node * length
                    if part == 0:
                        width, radius, chord = c.hinge.width, ell, 0.0
                    else:
                        width = c.panel.chord(ell)
                        radius, chord = c.hinge.root_offset + ell, width / 2
                    r, v, a_bar, n, jv = frame.point(part, radius, chord, c.hinge.width)
                    g = n @ jv
                    proj = g.copy()
                    if not self.full:  # the force n at the shaft
                        proj[:N_SPATIAL_BODY] = np.concatenate([n, cross(s, n)])
                    rows.append((fin, part, g, n @ a_bar, n, proj))
                    widths.append(width)
                    lengths.append(weight * length)
                    places.append(r)
                    normals.append(n)
                    velocities.append(v)
        normals, velocities = np.array(normals), np.array(velocities)
        water = self.current(y, np.array(places))
        if water is not None:
            velocities = velocities - water
        speeds = np.einsum("ij,ij->i", normals, velocities)
        widths, lengths = np.array(widths), np.array(lengths)
        mus = law.morison_added_mass(c, widths, lengths)
        drags = law.morison_drag(c, widths, lengths, speeds)
        return [(fin, part, mu, drag, vn, g, h, n, proj)
                for (fin, part, g, h, n, proj), mu, drag, vn in zip(rows, mus, drags, speeds)]

    # --- loads -----------------------------------------------------------------------------
    def body_relative(self, y):
        """(nu_r (6), the water's velocity at the origin, body frame (3) or None)."""
        nu_b = y[K_NU:K_NU + N_SPATIAL_BODY]
        water = self.current(y, np.zeros(3))
        if water is None:
            return nu_b, None
        return nu_b - np.concatenate([water[0], np.zeros(3)]), water[0]

    def hull_terms(self, y):
        """(M (6 x 6), load (6)) of the hull, its added mass and its slider: M nu_b' = load
        less the fins' share."""
        x = self.hull_state(y)
        nu_r, water = self.body_relative(y)
        weight, particle = self.hull.slider_loads(x)
        load = (self.hull.forces(x[:13], nu_r) + weight
                - self.hull.velocity_terms(x[7:13], water) - particle)
        return self.hull_mass(x[13]), load

    def hull_mass(self, x_s: float) -> np.ndarray:
        """The hull's ``slider_mass_matrix`` at ``x_s``, kept for the last ``x_s`` asked (it
        depends on nothing else, and building it costs a third of a right-hand side)."""
        if self._hull_mass[0] != x_s:
            self._hull_mass = (x_s, self.hull.slider_mass_matrix(x_s))
        return self._hull_mass[1].copy()

    def panel_loads(self, y, frames=None):
        """Generalised forces (12) of the joints (Eqs. 7, 9) and of each panel's net weight
        ``-m_BG g`` along the tank's -e_z at its centroid, through the centroid's Jacobian."""
        c = self.config
        frames = self.frames(y) if frames is None else frames
        q = np.zeros(N_SPATIAL_NU)
        weight = self.panel_weight * self.rotation(y).inv().apply(EZ)
        for fin, frame in enumerate(frames):
            for k in (1, 2):
                i = K_Q_FIN + FIN_STRIDE * fin + k
                q[frame.index + k] += law.joint_law(
                    c, y[i], y[K_NU + frame.index + k], self.planar.soft[fin, k - 1])
                q += self.centroid(frame, k)[4].T @ weight
        return q

    def torques(self, t, y, D=None):
        """(tau_L, tau_R, stop_L, stop_R), N m: the planar reference's drive on the same fins."""
        return self.planar.torques(t, self.planar_state(y), self.planar.D0 if D is None else D)

    def locked_index(self):
        """nu index of a locked passive fin, or None."""
        lock = self.planar.locked_index()
        return None if lock is None else N_SPATIAL_BODY + lock - J_THETA_L_DOT

    def terms(self, t, y, D=None):
        """(M, f) of ``M nu' = f`` (12 x 12, 12): the hull's rigid and added mass and slider,
        the fins' rigid inertia (every row with ``coupling = "full"``, the fin rows with
        ``"paper"``), the strips' added mass; beta'' and x_s'' terms on the right. A locked
        passive fin's column holds its torque (the planar reference's trick)."""
        c = self.config
        frames = self.frames(y)
        M = np.zeros((N_SPATIAL_NU, N_SPATIAL_NU))
        f = np.zeros(N_SPATIAL_NU)
        M[:N_SPATIAL_BODY, :N_SPATIAL_BODY], f[:N_SPATIAL_BODY] = self.hull_terms(y)
        mr, cr = self.rigid_terms(y, frames)
        rows = slice(0, N_SPATIAL_NU) if self.full else slice(N_SPATIAL_BODY, N_SPATIAL_NU)
        M[rows] += mr[rows]
        f[rows] -= cr[rows]
        for _, _, mu, drag, _, g, h, _, proj in self.strips(y, frames):
            M += mu * np.outer(proj, g)
            f += proj * (drag - mu * h)
        tau_stop = self.torques(t, y, D)
        b_m = c.actuator.damping
        for fin, frame in enumerate(frames):
            drive = tau_stop[fin] + tau_stop[2 + fin]
            f[frame.index] += drive - b_m * y[K_NU + frame.index]
            if not self.full:  # the motor's and the stop's reaction on the body
                f[3:6] -= drive * frame.z
        f += self.panel_loads(y, frames)
        lock = self.locked_index()
        if lock is not None:
            M[:, lock] = 0.0
            M[lock, lock] = -1.0
            if not self.full:
                M[3:6, lock] = frames[(lock - N_SPATIAL_BODY) // FIN_STRIDE].z
        return M, f

    def accelerations(self, t, y, D=None):
        """nu' (12) and the torques (tau_L, tau_R), N m."""
        M, f = self.terms(t, y, D)
        nudot = np.linalg.solve(M, f)
        tau = list(self.torques(t, y, D)[:2])
        lock = self.locked_index()
        if lock is not None:
            tau[(lock - N_SPATIAL_BODY) // FIN_STRIDE] = nudot[lock]
            nudot[lock] = 0.0
        return nudot, tau[0], tau[1]

    def rhs(self, t, y, D=None) -> np.ndarray:
        """dy/dt (30), usable with ``scipy.integrate.solve_ivp``."""
        y = np.asarray(y, dtype=float)
        dy = np.zeros(N_SPATIAL_STATE)
        nu = y[K_NU:K_NU + N_SPATIAL_NU]
        q = y[K_QUATERNION:K_QUATERNION + 4]
        dy[K_X:K_X + 3] = self.rotation(y).apply(nu[:3])
        eta, eps, w = q[0], q[1:], nu[3:6]
        dy[K_QUATERNION] = -0.5 * np.dot(eps, w)  # q' = 1/2 q (x) (0, w)
        dy[K_QUATERNION + 1:K_QUATERNION + 4] = 0.5 * (eta * w + cross(eps, w))
        dy[K_QUATERNION:K_QUATERNION + 4] += 0.5 * self.gain * (1.0 - np.dot(q, q)) * q
        dy[K_Q_FIN:K_Q_FIN + N_Q_FIN] = y[K_FIN_RATES:K_FIN_RATES + N_Q_FIN]
        dy[K_NU:K_NU + N_SPATIAL_NU] = self.accelerations(t, y, D)[0]
        for fin in range(2):
            dy[K_MOD + fin] = y[K_Q_FIN + FIN_STRIDE * fin] - self.planar.theta_ref[fin]
            dy[K_BETA_L + fin] = self.tilt_servo(fin, y[K_BETA_L + fin])[0]
        dy[K_SLIDER] = self.hull.servo(y[K_SLIDER])[0]
        return dy

    # --- outputs ---------------------------------------------------------------------------
    def channels(self, t, y, D=None) -> dict[str, float]:
        """The outputs of ``layout.SPATIAL_OUTPUT_TABLE`` by name, from the reference's own
        strips and accelerations: T_K the strip forces' component along the tilted hinge
        normal R_beta n_H; thrust_x and thrust_z the body-frame x and z of sum_K T_K R_beta n_H
        (so thrust_z = -sin(beta) T sin(theta) per fin); the powers as the planar reference's;
        roll and pitch of the zyx Euler angles; depth -Z."""
        nudot, tau_l, tau_r = self.accelerations(t, y, D)
        frames = self.frames(y)
        nu = y[K_NU:K_NU + N_SPATIAL_NU]
        out = {"tau_L": tau_l, "tau_R": tau_r, "thrust_L": 0.0, "thrust_R": 0.0,
               "power_mech": 0.0}
        parts = ("HL", "L1", "L2", "HR", "R1", "R2")
        for name in parts:
            out[f"drag_power_{name}"] = 0.0
        for fin, part, mu, drag, vn, g, h, n, _ in self.strips(y, frames):
            force = drag - mu * (g @ nudot + h)
            out["thrust_" + "LR"[fin]] += force * (n @ frames[fin].n_h)
            out["power_mech"] -= force * vn
            out[f"drag_power_{parts[3 * fin + part]}"] += drag * vn
        total = out["thrust_L"] * frames[0].n_h + out["thrust_R"] * frames[1].n_h
        out["thrust_x"], out["thrust_z"] = total[0], total[2]
        out["power_in"] = tau_r * nu[frames[1].index] + tau_l * nu[frames[0].index]
        out["power_out"] = out["thrust_x"] * nu[0]
        nu_r, _ = self.body_relative(y)
        out["drag_power_body"] = float(self.hull.hull_load(nu_r) @ nu_r)
        _, pitch, roll = self.rotation(y).as_euler("ZYX")
        out["roll"], out["pitch"], out["depth"] = roll, pitch, -y[K_Z]
        return out

    # --- invariants ------------------------------------------------------------------------
    def kinetic_energy(self, y) -> float:
        """Kinetic energy of hull (with its added mass), slider and fins, J, from each part's
        own velocity (the servos' rates included)."""
        x = self.hull_state(y)
        hull = self.hull
        nu_b = x[7:13]
        r_s, _ = hull.points(x[13])
        rate = hull.servo(x[13])[0]
        v_s = nu_b[:3] + cross(nu_b[3:], r_s)
        energy = (0.5 * nu_b @ hull.slider_mass_matrix(x[13]) @ nu_b
                  + hull.m_s * (rate * v_s[0] + 0.5 * rate**2))
        for frame, part, m, inertia, (_, v, _, _, _) in self.parts(y):
            w = frame.angular(part)[0]
            energy += 0.5 * m * v @ v + 0.5 * w @ inertia @ w
        return float(energy)

    def energy(self, y) -> float:
        """Kinetic + elastic + gravity potential energy, J: the hull's weight at its centre of
        gravity and buoyancy at the origin, the slider's weight moved from its centre, each
        panel's net weight at its centroid (heights inertial), the joints of Eq. 7."""
        c = self.config
        x = self.hull_state(y)
        rot = self.rotation(y).as_matrix()
        hull = self.hull
        r_s, r_0 = hull.points(x[13])
        g = c.fluid.gravity
        potential = (hull.weight * (rot @ hull.r_g)[2] - (hull.buoyancy - hull.weight) * y[K_Z]
                     + hull.m_s * g * (rot @ (r_s - r_0))[2])
        for frame, part, _, _, (r, _, _, _, _) in self.parts(y):
            if part:
                potential -= self.panel_weight * (y[K_Z] + (rot @ r)[2])
                potential += law.joint_potential(
                    c, y[K_Q_FIN + frame.index - N_SPATIAL_BODY + part],
                    self.planar.soft[(frame.index - N_SPATIAL_BODY) // FIN_STRIDE, part - 1])
        return self.kinetic_energy(y) + float(potential)

    def momentum(self, y) -> tuple[np.ndarray, np.ndarray]:
        """Linear (kg m/s) and angular momentum about the inertial origin (kg m^2/s) of the
        whole tree, inertial frame, from each part's own velocity: the hull's and slider's (and
        the hull's added mass, zero with the fluid off) and each fin part's."""
        linear, angular = self.hull.momentum(self.hull_state(y))
        rot = self.rotation(y).as_matrix()
        origin = y[K_X:K_X + 3]
        for frame, part, m, inertia, (r, v, _, _, _) in self.parts(y):
            p = rot @ (m * v)
            linear = linear + p
            angular = angular + cross(origin + rot @ r, p) \
                + rot @ (inertia @ frame.angular(part)[0])
        return linear, angular
