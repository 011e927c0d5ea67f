"""A plain numpy reference of the equations of motion, derived independently of the generated code.

Where :mod:`foldfin.model.engine` takes the fins' inertia from the symbolic Lagrangian (Eqs. 5-10,
via ``scripts/derive_eom.py``) and the strip kinematics from A1-A6 as printed, this module
writes the same physics as Kane's / Newton-Euler equations from vectors: each fin is a frame
(span axis ``u``, hinge normal ``n_H``, ``e_z``), each panel a plate turning about ``u`` by
gamma; velocities and accelerations come from the rigid-body formulas
``v = v_O + w x r``, ``a = a_O + alpha x r + w x (w x r)`` and the generalised forces from the
Jacobians. The scalar force kernels (joints, drive, body fluid load, Morison coefficients) are
shared as their plain-Python ``py_func``.

It is slow (Python loops) and meant for tests, and for ``scipy.integrate.solve_ivp``::

    model = ReferenceModel(config)
    sol = solve_ivp(model.rhs, (0, 5), model.y0, method="DOP853")
"""

from __future__ import annotations

import math

import numpy as np

from foldfin.config.params import Config
from foldfin.model.inertia import part_inertias
from foldfin.model.kernels import actuation, body_hydro, joints, morison
from foldfin.model.layout import (
    D_ERR_L,
    D_ERR_R,
    DOT_OFFSET,
    FIN_STRIDE,
    I_GAMMA_L1,
    I_MOD_INT_L,
    I_MOD_INT_R,
    I_NU,
    I_OMEGA_Z,
    I_PSI,
    I_Q_FIN,
    I_THETA_L,
    I_THETA_L_DOT,
    I_THETA_R,
    I_THETA_R_DOT,
    I_V_X,
    I_V_Y,
    I_X,
    I_Y,
    J_GAMMA_L1_DOT,
    J_OMEGA_Z,
    J_THETA_L_DOT,
    J_THETA_R_DOT,
    J_V_X,
    J_V_Y,
    N_BODY,
    N_NU,
    N_Q_FIN,
    N_STATE,
)
from foldfin.model.packing import SOFT_SIDE_SIGNS, SOFT_SIGNS, pack
from foldfin.model.scenario import initial_discrete, initial_state, reference_angles

EZ = np.array([0.0, 0.0, 1.0])


def fin_axes(theta: float) -> tuple[np.ndarray, np.ndarray]:
    """Span axis u (shaft to tip) and hinge normal n_H = e_z x u of a fin at hinge angle theta
    (rad), body frame. The same formulas hold for both fins (A4, A1)."""
    return (np.array([-math.cos(theta), -math.sin(theta), 0.0]),
            np.array([math.sin(theta), -math.cos(theta), 0.0]))


def chord_axis(n_h: np.ndarray, panel: int, gamma: float) -> np.ndarray:
    """Unit chord direction of panel 1 (above) or 2 (below) folded by gamma about u."""
    e = -math.sin(gamma) * n_h + math.cos(gamma) * EZ
    return e if panel == 1 else -e


class ReferenceModel:
    """Numpy reference of ``M(q) nu' = f(q, nu, t)`` for one configuration."""

    def __init__(self, config: Config):
        self.config = config
        self.P = pack(config)
        self.y0 = initial_state(config)
        self.D0 = initial_discrete(config)
        ins = part_inertias(config)
        self.hinge_inertia = ins["hinge"]
        self.panel_inertia = ins["panel"]
        self.theta_ref = reference_angles(config)
        b = config.body
        self.shafts = (np.array([b.hinge_x, b.hinge_y, 0.0]),
                       np.array([b.hinge_x, -b.hinge_y, 0.0]))
        nodes, weights = np.polynomial.legendre.leggauss(config.fin_hydro.quadrature_points)
        self.nodes, self.weights = 0.5 * (nodes + 1), 0.5 * weights
        self.soft = SOFT_SIDE_SIGNS[config.options.soft_side] * SOFT_SIGNS

    # --- kinematics ---------------------------------------------------------------------
    def point(self, fin, part, radius, chord, y, nudot):
        """Position, velocity, acceleration (inertial, resolved in the body frame) and
        normal of a point of a fin part: the hinge axis at ``radius`` from the shaft
        (part 0) or a panel point ``radius`` from the shaft and ``chord`` from the joint."""
        c = self.config
        i = I_THETA_L + FIN_STRIDE * fin
        j = J_THETA_L_DOT + FIN_STRIDE * fin
        theta, thd, thdd = y[i], y[i + DOT_OFFSET], nudot[j]
        v0 = np.array([y[I_V_X], y[I_V_Y], 0.0])
        wz, wzd = y[I_OMEGA_Z], nudot[J_OMEGA_Z]
        a0 = np.array([nudot[J_V_X], nudot[J_V_Y], 0.0]) + np.cross(wz * EZ, v0)
        s = self.shafts[fin]
        w_b = wz * EZ
        v_s = v0 + np.cross(w_b, s)
        a_s = a0 + np.cross(wzd * EZ, s) + np.cross(w_b, np.cross(w_b, s))
        u, n_h = fin_axes(theta)
        w_h = (wz + thd) * EZ
        al_h = (wzd + thdd) * EZ
        if part == 0:
            rho = radius * u
            return (s + rho, v_s + np.cross(w_h, rho),
                    a_s + np.cross(al_h, rho) + np.cross(w_h, np.cross(w_h, rho)), n_h, w_h,
                    al_h)
        gamma, gad, gadd = y[i + part], y[i + part + DOT_OFFSET], nudot[j + part]
        rho = radius * u + (0.5 if part == 1 else -0.5) * c.hinge.width * EZ
        e = chord_axis(n_h, part, gamma)
        sigma = chord * e
        w_p = w_h + gad * u
        al_p = al_h + gadd * u + gad * np.cross(w_h, u)
        r = s + rho + sigma
        v = v_s + np.cross(w_h, rho) + np.cross(w_p, sigma)
        a = (a_s + np.cross(al_h, rho) + np.cross(w_h, np.cross(w_h, rho))
             + np.cross(al_p, sigma) + np.cross(w_p, np.cross(w_p, sigma)))
        return r, v, a, np.cross(u, e), w_p, al_p

    def _jacobians(self, fin, part, radius, chord, y):
        """(r, v, a_bar, n, J_v (3x9), omega, alpha_bar, J_w (3x9)) with nu' = 0 in a_bar.

        The accelerations are linear in nu': the columns of J_v are the acceleration of the
        point per unit v_x', v_y' (e_x, e_y), omega_z' (e_z x r), theta'' (e_z x (r - shaft))
        and gamma'' (u x (r - joint line)); of J_w: e_z, e_z, u. They equal the velocity
        Jacobians (Kane's partial velocities).
        """
        zero = np.zeros(N_NU)
        r, v, a_bar, n, w, al_bar = self.point(fin, part, radius, chord, y, zero)
        i = I_THETA_L + FIN_STRIDE * fin
        j = J_THETA_L_DOT + FIN_STRIDE * fin
        s = self.shafts[fin]
        jv = np.zeros((3, N_NU))
        jw = np.zeros((3, N_NU))
        jv[0, J_V_X] = jv[1, J_V_Y] = 1.0
        jv[:, J_OMEGA_Z] = np.cross(EZ, r)
        jv[:, j] = np.cross(EZ, r - s)
        jw[:, J_OMEGA_Z] = jw[:, j] = EZ
        if part:
            u, n_h = fin_axes(y[i])
            sigma = chord * chord_axis(n_h, part, y[i + part])
            jv[:, j + part] = np.cross(u, sigma)
            jw[:, j + part] = u
        return r, v, a_bar, n, jv, w, al_bar, jw

    def _part_inertia(self, fin, part, y):
        i = I_THETA_L + FIN_STRIDE * fin
        u, n_h = fin_axes(y[i])
        if part == 0:
            i_s, i_z, i_n = self.hinge_inertia
            return i_s * np.outer(u, u) + i_z * np.outer(EZ, EZ) + i_n * np.outer(n_h, n_h)
        e = chord_axis(n_h, part, y[i + part])
        n = np.cross(u, e)
        i_s, i_c, i_n, i_sc = self.panel_inertia
        return (i_s * np.outer(u, u) + i_c * np.outer(e, e) + i_n * np.outer(n, n)
                + i_sc * (np.outer(u, e) + np.outer(e, u)))

    def rigid_terms(self, y):
        """Fins' rigid-body mass matrix and velocity-product vector (Kane's equations)."""
        c = self.config
        mass = np.zeros((N_NU, N_NU))
        bias = np.zeros(N_NU)
        for fin in range(2):
            for part in range(3):
                if part == 0:
                    m, radius, chord = c.hinge.mass, c.hinge_length / 2, 0.0
                else:
                    m = c.panel.mass
                    radius = c.hinge.root_offset + c.panel.centroid_span
                    chord = c.panel.centroid_chord
                _, _, a_bar, _, jv, w, al_bar, jw = self._jacobians(fin, part, radius, chord, y)
                inertia = self._part_inertia(fin, part, y)
                mass += m * jv.T @ jv + jw.T @ inertia @ jw
                bias += m * jv.T @ a_bar + jw.T @ (inertia @ al_bar + np.cross(w, inertia @ w))
        return mass, bias

    def body_terms(self, y):
        """Kirchhoff body mass matrix and velocity-product vector (Eq. 11, left side)."""
        bh, b = self.config.body_hydro, self.config.body
        mxx, myy = b.mass + bh.added_mass_x, b.mass + bh.added_mass_y
        vx, vy, wz = y[I_V_X], y[I_V_Y], y[I_OMEGA_Z]
        mass = np.diag([mxx, myy, b.inertia_z + bh.added_inertia_z])
        bias = np.array([-myy * vy * wz, mxx * vx * wz, (bh.added_mass_y - bh.added_mass_x)
                         * vx * vy])
        return mass, bias

    def strips(self, y):
        """Every Morison strip: (fin, part, mu, delta, v_n, g (9), h, n, projection (9))."""
        c = self.config
        full = c.options.coupling == "full"
        rho, ca, cd = c.fluid.density, c.fin_hydro.inertia_coefficient, \
            c.fin_hydro.drag_coefficient
        out = []
        for fin in range(2):
            for part in range(3):
                length = c.hinge_length if part == 0 else c.panel.span
                for node, weight in zip(self.nodes, self.weights):
                    ell, dl = node * length, weight * length
                    if part == 0:
                        width, radius, chord = c.hinge.width, ell, 0.0
                    else:
                        width = c.panel.chord(ell)
                        radius, chord = c.hinge.root_offset + ell, width / 2
                    r, v, a_bar, n, jv, *_ = self._jacobians(fin, part, radius, chord, y)
                    g = n @ jv
                    proj = g.copy()
                    if not full:
                        s = self.shafts[fin]
                        proj[:N_BODY] = [n[0], n[1], s[0] * n[1] - s[1] * n[0]]
                    mu, delta = morison.strip_coefficients.py_func(width, dl, rho, ca, cd)
                    out.append((fin, part, mu, delta, n @ v, g, n @ a_bar, n, proj))
        return out

    def torques(self, t, y, D):
        """(tau_L, tau_R, stop_L, stop_R) in N m."""
        d, a, o = self.config.drive, self.config.actuator, self.config.options
        tau = actuation.stroke_torque.py_func(t, d.period, d.recovery_time, d.power_time,
                                              d.recovery_peak, d.power_peak)
        th_l, th_r = y[I_THETA_L], y[I_THETA_R]
        thd_l, thd_r = y[I_THETA_L_DOT], y[I_THETA_R_DOT]
        ref_l, ref_r = self.theta_ref
        if o.modulation_error == "cycle-average":
            e_l, e_r = D[D_ERR_L], D[D_ERR_R]
        else:
            e_l, e_r = th_l - ref_l, th_r - ref_r
        sign = 1.0 if o.modulation_sign == "printed" else -1.0
        mod = actuation.modulated_torque.py_func
        tau_l = mod(tau, e_l, d.k_delta, sign, -1.0)
        tau_r = mod(tau, e_r, d.k_delta, sign, 1.0)
        servo = actuation.servo_torque.py_func
        if d.mode == "turn-left":
            tau_l = servo(th_l, thd_l, ref_l, a.servo_kp, a.servo_kd) \
                if o.passive_fin == "servo" else 0.0
        elif d.mode == "turn-right":
            tau_r = servo(th_r, thd_r, ref_r, a.servo_kp, a.servo_kd) \
                if o.passive_fin == "servo" else 0.0
        stop_l = stop_r = 0.0
        if o.hinge_stops != "none":
            stop = actuation.hinge_stop_torque.py_func
            m = a.stop_margin
            stop_l = stop(th_l, thd_l, -math.pi + m, -m, a.stop_stiffness, a.stop_damping)
            stop_r = stop(th_r, thd_r, m, math.pi - m, a.stop_stiffness, a.stop_damping)
        return tau_l, tau_r, stop_l, stop_r

    def locked_index(self):
        """nu index of a locked passive fin, or None."""
        if self.config.options.passive_fin != "locked":
            return None
        return {"turn-left": J_THETA_L_DOT, "turn-right": J_THETA_R_DOT}.get(
            self.config.drive.mode)

    def terms(self, t, y, D=None):
        """(M, f, tau_L, tau_R) of ``M nu' = f`` (locked-fin column trick as in the engine)."""
        D = self.D0 if D is None else D
        c = self.config
        full = c.options.coupling == "full"
        mb, cb = self.body_terms(y)
        mr, cr = self.rigid_terms(y)
        M = np.zeros((N_NU, N_NU))
        f = np.zeros(N_NU)
        M[:N_BODY, :N_BODY] = mb
        f[:N_BODY] = -cb
        rows = slice(0, N_NU) if full else slice(N_BODY, N_NU)
        M[rows] += mr[rows]
        f[rows] -= cr[rows]
        bh = c.body_hydro
        f[:N_BODY] += body_hydro.body_fluid_forces.py_func(
            y[I_V_X], y[I_V_Y], y[I_OMEGA_Z], c.fluid.density, bh.wetted_area, bh.drag_coefficient,
            bh.lift_coefficient, bh.moment_coefficient, c.options.body_drag == "printed")
        for _, _, mu, delta, vn, g, h, _, proj in self.strips(y):
            M += mu * np.outer(proj, g)
            f += proj * (morison.strip_drag.py_func(vn, delta) - mu * h)
        tau_l, tau_r, stop_l, stop_r = self.torques(t, y, D)
        b_m = c.actuator.damping
        f[J_THETA_L_DOT] += tau_l + stop_l - b_m * y[I_THETA_L_DOT]
        f[J_THETA_R_DOT] += tau_r + stop_r - b_m * y[I_THETA_R_DOT]
        if not full:
            f[J_OMEGA_Z] -= tau_l + tau_r + stop_l + stop_r
        j = c.joint
        weight = c.net_panel_mass * c.fluid.gravity * c.panel.centroid_chord
        for fin in range(2):
            for k in range(2):
                i = I_GAMMA_L1 + FIN_STRIDE * fin + k
                row = J_GAMMA_L1_DOT + FIN_STRIDE * fin + k
                f[row] += joints.joint_torque.py_func(y[i], y[i + DOT_OFFSET], self.soft[fin, k],
                                                      j.k_soft, j.k_stiff, j.damping,
                                                      j.rest_angle)
                f[row] += joints.buoyancy_torque.py_func(y[i], k + 1, weight)
        lock = self.locked_index()
        if lock is not None:
            M[:, lock] = 0.0
            M[lock, lock] = -1.0
            if not full:
                M[J_OMEGA_Z, lock] = 1.0
        return M, f, tau_l, tau_r

    def accelerations(self, t, y, D=None):
        """nu' (9) and the torques (tau_L, tau_R)."""
        M, f, tau_l, tau_r = self.terms(t, y, D)
        nudot = np.linalg.solve(M, f)
        lock = self.locked_index()
        if lock is not None:
            if lock == J_THETA_L_DOT:
                tau_l = nudot[lock]
            else:
                tau_r = nudot[lock]
            nudot[lock] = 0.0
        return nudot, tau_l, tau_r

    def rhs(self, t, y, D=None):
        """dy/dt (``N_STATE``), usable with ``scipy.integrate.solve_ivp``."""
        nudot, _, _ = self.accelerations(t, y, D)
        dy = np.zeros(N_STATE)
        c, s = math.cos(y[I_PSI]), math.sin(y[I_PSI])
        dy[I_X] = y[I_V_X] * c - y[I_V_Y] * s
        dy[I_Y] = y[I_V_X] * s + y[I_V_Y] * c
        dy[I_PSI] = y[I_OMEGA_Z]
        dy[I_Q_FIN:I_Q_FIN + N_Q_FIN] = y[I_Q_FIN + DOT_OFFSET:I_Q_FIN + DOT_OFFSET + N_Q_FIN]
        dy[I_NU:I_NU + N_NU] = nudot
        dy[I_MOD_INT_L] = y[I_THETA_L] - self.theta_ref[0]
        dy[I_MOD_INT_R] = y[I_THETA_R] - self.theta_ref[1]
        return dy

    # --- invariants ---------------------------------------------------------------------
    def system_mass(self, y):
        """Mass matrix of body (with its added mass) and fins together, fully coupled."""
        mb, _ = self.body_terms(y)
        mr, _ = self.rigid_terms(y)
        mr[:N_BODY, :N_BODY] += mb
        return mr

    def energy(self, y):
        """(kinetic, potential) energy of the coupled system, J (joints and Eq. 7 weight)."""
        nu = y[I_NU:I_NU + N_NU]
        kinetic = 0.5 * nu @ self.system_mass(y) @ nu
        j = self.config.joint
        weight = self.config.net_panel_mass * self.config.fluid.gravity \
            * self.config.panel.centroid_chord
        potential = 0.0
        for fin in range(2):
            for k in range(2):
                g = y[I_GAMMA_L1 + FIN_STRIDE * fin + k]
                potential += joints.joint_energy.py_func(g, self.soft[fin, k], j.k_soft,
                                                         j.k_stiff, j.rest_angle)
                potential += joints.buoyancy_energy.py_func(g, k + 1, weight)
        return kinetic, potential

    def momentum(self, y):
        """(P_X, P_Y, H_O): linear momentum (kg m/s) and angular momentum about the inertial
        origin (kg m^2/s) of body, its added mass and fins, inertial frame."""
        p = self.system_mass(y) @ y[I_NU:I_NU + N_NU]
        c, s = math.cos(y[I_PSI]), math.sin(y[I_PSI])
        px, py = c * p[J_V_X] - s * p[J_V_Y], s * p[J_V_X] + c * p[J_V_Y]
        return px, py, p[J_OMEGA_Z] + y[I_X] * py - y[I_Y] * px
