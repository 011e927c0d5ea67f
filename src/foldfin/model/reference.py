"""A plain numpy reference of the equations of motion, derived independently of the generated code.

Where :mod:`foldfin.model.engine` takes the fins' inertia from the symbolic Lagrangian (Eqs. 5-10,
via ``scripts/derive_eom.py``) and the strip kinematics from A1-A6 as printed, this module
writes the same physics as Kane's / Newton-Euler equations from vectors: each fin is a frame
(span axis ``u``, hinge normal ``n_H``, ``e_z``), each panel a plate turning about ``u`` by
gamma; velocities and accelerations come from the rigid-body formulas
``v = v_O + w x r``, ``a = a_O + alpha x r + w x (w x r)`` and the generalised forces from the
Jacobians. The force laws (joints, weight-buoyancy, drive, body fluid load, Morison strips) and
the parts' inertias are written again from the paper in :mod:`foldfin.model.reference_forces`;
nothing here comes from the engine's kernels (:mod:`foldfin.model.kernels`), its parameter
vector or its scenario, so that an engine-vs-reference test can see a bug in any of them.

It is slow (Python loops) and meant for tests, and for ``scipy.integrate.solve_ivp``::

    model = ReferenceModel(config)
    sol = solve_ivp(model.rhs, (0, 5), model.y0, method="DOP853")
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from foldfin.config.params import Config
from foldfin.model import reference_forces as law
from foldfin.model.command import Actuation
from foldfin.model.layout import (
    D_ERR_L,
    D_ERR_R,
    D_NEXT_CYCLE,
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
    N_DISCRETE,
    N_NU,
    N_Q_FIN,
    N_STATE,
)

EZ = law.EZ


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors: the products and differences ``numpy.cross`` forms, so equal
    to it bitwise, without its axis handling, which costs ten times the arithmetic here."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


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

    def __init__(self, config: Config, actuation: Actuation | None = None,
                 stroke_start: float = 0.0):
        self.config = config
        # the drive a controller set (default: the configuration's), each fin's waveform
        # from its own copy of the drive, the phase counted from stroke_start (s)
        self.actuation = Actuation.of(config) if actuation is None else actuation
        self.stroke_start = stroke_start
        a = self.actuation
        self.fin_configs = tuple(
            dataclasses.replace(config, drive=dataclasses.replace(
                config.drive, frequency=a.frequency, eps_t=eps_t, eps_p=eps_p, mode=a.mode))
            for eps_t, eps_p in ((a.eps_t_l, a.eps_p_l), (a.eps_t_r, a.eps_p_r)))
        ins = law.part_inertias(config)
        self.hinge_inertia = ins["hinge"]
        self.panel_inertia = ins["panel"]
        # Eq. 17: theta_R^ref = +theta_ref, theta_L^ref = -theta_ref (90 deg and -90 deg)
        self.theta_ref = (-config.drive.theta_ref, config.drive.theta_ref)
        self.soft = law.fold_directions(config)
        self.y0 = self.start_state()
        # no direction error over a previous cycle (rad); the first cycle ends at T_w (s)
        self.D0 = np.zeros(N_DISCRETE)
        self.D0[D_NEXT_CYCLE] = self.stroke_start + 1.0 / self.actuation.frequency
        b = config.body
        self.shafts = (np.array([b.hinge_x, b.hinge_y, 0.0]),
                       np.array([b.hinge_x, -b.hinge_y, 0.0]))
        nodes, weights = np.polynomial.legendre.leggauss(config.fin_hydro.quadrature_points)
        self.nodes, self.weights = 0.5 * (nodes + 1), 0.5 * weights

    def start_state(self) -> np.ndarray:
        """The state at t = 0: body at the origin, heading 0, at rest but for
        ``run.initial_surge``; fins at their reference angles, panels at their rest angles
        (towards the soft side), all rates and the modulation integrals zero."""
        y = np.zeros(N_STATE)
        y[I_THETA_L], y[I_THETA_R] = self.theta_ref
        for fin in range(2):
            for k in range(2):
                y[I_GAMMA_L1 + FIN_STRIDE * fin + k] = \
                    self.soft[fin, k] * self.config.joint.rest_angle
        y[I_V_X] = self.config.run.initial_surge
        return y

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
        a0 = np.array([nudot[J_V_X], nudot[J_V_Y], 0.0]) + cross(wz * EZ, v0)
        s = self.shafts[fin]
        w_b = wz * EZ
        v_s = v0 + cross(w_b, s)
        a_s = a0 + cross(wzd * EZ, s) + cross(w_b, cross(w_b, s))
        u, n_h = fin_axes(theta)
        w_h = (wz + thd) * EZ
        al_h = (wzd + thdd) * EZ
        if part == 0:
            rho = radius * u
            return (s + rho, v_s + cross(w_h, rho),
                    a_s + cross(al_h, rho) + cross(w_h, cross(w_h, rho)), n_h, w_h,
                    al_h)
        gamma, gad, gadd = y[i + part], y[i + part + DOT_OFFSET], nudot[j + part]
        rho = radius * u + (0.5 if part == 1 else -0.5) * c.hinge.width * EZ
        e = chord_axis(n_h, part, gamma)
        sigma = chord * e
        w_p = w_h + gad * u
        al_p = al_h + gadd * u + gad * cross(w_h, u)
        r = s + rho + sigma
        v = v_s + cross(w_h, rho) + cross(w_p, sigma)
        a = (a_s + cross(al_h, rho) + cross(w_h, cross(w_h, rho))
             + cross(al_p, sigma) + cross(w_p, cross(w_p, sigma)))
        return r, v, a, cross(u, e), w_p, al_p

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
        jv[:, J_OMEGA_Z] = cross(EZ, r)
        jv[:, j] = cross(EZ, r - s)
        jw[:, J_OMEGA_Z] = jw[:, j] = EZ
        if part:
            u, n_h = fin_axes(y[i])
            sigma = chord * chord_axis(n_h, part, y[i + part])
            jv[:, j + part] = cross(u, sigma)
            jw[:, j + part] = u
        return r, v, a_bar, n, jv, w, al_bar, jw

    def _part_inertia(self, fin, part, y):
        i = I_THETA_L + FIN_STRIDE * fin
        u, n_h = fin_axes(y[i])
        if part == 0:
            i_s, i_z, i_n = self.hinge_inertia
            return i_s * np.outer(u, u) + i_z * np.outer(EZ, EZ) + i_n * np.outer(n_h, n_h)
        e = chord_axis(n_h, part, y[i + part])
        n = cross(u, e)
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
                bias += m * jv.T @ a_bar + jw.T @ (inertia @ al_bar + cross(w, inertia @ w))
        return mass, bias

    def body_terms(self, y):
        """Kirchhoff body mass matrix and velocity-product vector (Eq. 11, left side).

        In a current (Fossen 2021, Eq. 10.3 with Property 8.1): M_RB nu' + C_RB(nu) nu
        + M_A nu_r' + C_A(nu_r) nu_r, with nu_r = nu - nu_c (nu_c the current at the body
        origin, body frame) and nu_c' = -omega x nu_c (the frame turning in a steady current;
        its gradient along the path neglected, docs/model.md "Currents"); so the bias is
        C_RB(nu) nu + C_A(nu_r) nu_r - M_A nu_c'."""
        bh, b = self.config.body_hydro, self.config.body
        ma = np.diag([bh.added_mass_x, bh.added_mass_y, bh.added_inertia_z])
        mass = np.diag([b.mass, b.mass, b.inertia_z]) + ma
        nu = y[I_V_X:I_OMEGA_Z + 1]
        nu_r = nu - np.append(self.body_current(y), 0.0)
        w = np.array([0.0, 0.0, nu[2]])

        def coriolis(m, v):  # C(v) v of a diagonal planar mass: (-m_y v_y r, m_x v_x r, ...)
            momentum = m @ np.array([v[0], v[1], 0.0])
            return np.append(cross(w, momentum)[:2], (m[1, 1] - m[0, 0]) * v[0] * v[1])

        nu_c = np.array([*self.body_current(y), 0.0])
        nu_c_dot = -cross(w, nu_c)
        bias = (coriolis(np.diag([b.mass, b.mass, 0.0]), nu) + coriolis(ma, nu_r)
                - ma @ nu_c_dot)
        return mass, bias

    def body_current(self, y):
        """nu_c: the current at the body origin resolved in the body frame, (2,) m/s."""
        u = law.water_velocity(self.config, [[y[I_X], y[I_Y]]])[0]
        c, s = math.cos(y[I_PSI]), math.sin(y[I_PSI])
        return np.array([[c, s], [-s, c]]) @ u

    def relative_velocity(self, y, r, v):
        """A point's velocity (body frame, m/s) relative to the water there: ``v`` minus the
        current at the point ``r`` (body frame, m) of the body at pose ``y``."""
        c, s = math.cos(y[I_PSI]), math.sin(y[I_PSI])
        rot = np.array([[c, -s], [s, c]])  # body -> inertial
        where = np.array([y[I_X], y[I_Y]]) + rot @ r[:2]
        u = rot.T @ law.water_velocity(self.config, [where])[0]
        return v - np.array([u[0], u[1], 0.0])

    def strips(self, y):
        """Every Morison strip: (fin, part, mu, drag, v_n, g (9), h, n, projection (9)), with
        ``mu`` the strip's added mass (kg) and ``drag`` its drag force along ``n`` (N)."""
        c = self.config
        full = c.options.coupling == "full"
        rows, widths, lengths, speeds = [], [], [], []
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
                    v_n = n @ self.relative_velocity(y, r, v)
                    rows.append((fin, part, v_n, g, n @ a_bar, n, proj))
                    widths.append(width)
                    lengths.append(dl)
                    speeds.append(v_n)
        widths, lengths, speeds = np.array(widths), np.array(lengths), np.array(speeds)
        mus = law.morison_added_mass(c, widths, lengths)
        drags = law.morison_drag(c, widths, lengths, speeds)
        return [(fin, part, mu, drag, vn, g, h, n, proj)
                for (fin, part, vn, g, h, n, proj), mu, drag in zip(rows, mus, drags)]

    def torques(self, t, y, D):
        """(tau_L, tau_R, stop_L, stop_R) in N m."""
        o = self.config.options
        a = self.actuation
        tau_left = law.stroke_waveform(self.fin_configs[0], t - self.stroke_start)
        tau_right = law.stroke_waveform(self.fin_configs[1], t - self.stroke_start)
        th_l, th_r = y[I_THETA_L], y[I_THETA_R]
        thd_l, thd_r = y[I_THETA_L_DOT], y[I_THETA_R_DOT]
        ref_l, ref_r = self.theta_ref
        if o.modulation_error == "cycle-average":
            e_l, e_r = D[D_ERR_L], D[D_ERR_R]
        else:
            e_l, e_r = th_l - ref_l, th_r - ref_r
        tau_l = a.amplitude_l * law.modulated_drive(self.config, tau_left, e_l, e_r)[0]
        tau_r = a.amplitude_r * law.modulated_drive(self.config, tau_right, e_l, e_r)[1]
        mode = a.mode
        if mode == "turn-left":
            tau_l = law.servo_hold(self.config, th_l, thd_l, ref_l) \
                if o.passive_fin == "servo" else 0.0
        elif mode == "turn-right":
            tau_r = law.servo_hold(self.config, th_r, thd_r, ref_r) \
                if o.passive_fin == "servo" else 0.0
        stop_l = stop_r = 0.0
        if o.hinge_stops != "none":
            stop_l = law.stop_torque(self.config, th_l, thd_l, -1)
            stop_r = law.stop_torque(self.config, th_r, thd_r, +1)
        return tau_l, tau_r, stop_l, stop_r

    def panel_centroid(self, fin, part, y):
        """(r, J_v) of a panel's centroid: position (body frame, m) and velocity Jacobian."""
        c = self.config
        r, _, _, _, jv, *_ = self._jacobians(
            fin, part, c.hinge.root_offset + c.panel.centroid_span, c.panel.centroid_chord, y)
        return r, jv

    def panel_loads(self, y):
        """Generalised forces (N_NU) of the joints (Eqs. 7, 9) and of the panels' net weight:
        the weight-buoyancy force applied at each panel centroid, projected by its Jacobian
        (virtual work; only the gamma rows are non-zero)."""
        q = np.zeros(N_NU)
        weight = law.panel_weight_force(self.config)
        for fin in range(2):
            for k in range(2):
                i = I_GAMMA_L1 + FIN_STRIDE * fin + k
                q[J_GAMMA_L1_DOT + FIN_STRIDE * fin + k] += law.joint_law(
                    self.config, y[i], y[i + DOT_OFFSET], self.soft[fin, k])
                _, jv = self.panel_centroid(fin, k + 1, y)
                q += jv.T @ weight
        return q

    def locked_index(self):
        """nu index of a locked passive fin, or None."""
        if self.config.options.passive_fin != "locked":
            return None
        return {"turn-left": J_THETA_L_DOT, "turn-right": J_THETA_R_DOT}.get(
            self.actuation.mode)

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
        v_r = y[I_V_X:I_V_Y + 1] - self.body_current(y)
        f[:N_BODY] += law.body_fluid_load(c, v_r[0], v_r[1], y[I_OMEGA_Z])
        for _, _, mu, drag, _, g, h, _, proj in self.strips(y):
            M += mu * np.outer(proj, g)
            f += proj * (drag - mu * h)
        tau_l, tau_r, stop_l, stop_r = self.torques(t, y, D)
        b_m = c.actuator.damping
        f[J_THETA_L_DOT] += tau_l + stop_l - b_m * y[I_THETA_L_DOT]
        f[J_THETA_R_DOT] += tau_r + stop_r - b_m * y[I_THETA_R_DOT]
        if not full:
            f[J_OMEGA_Z] -= tau_l + tau_r + stop_l + stop_r
        f += self.panel_loads(y)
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

    def channels(self, t, y, D=None):
        """The derived channels of a state (names of ``layout.OUTPUT_TABLE``), from the
        reference's own strips and accelerations: each fin's thrust T_K, the strip forces'
        component along n_H (Eq. 13); F_Tx = T_R sin(theta_R) + T_L sin(theta_L) (A9); the
        input power tau_R theta_R' + tau_L theta_L' (A10); the useful power F_Tx v_x (A9);
        the power the fins' Morison forces put into the water, -sum dF v_n (A11, added-mass
        part included); each part's drag power; the body's fluid-load power (Eqs. 12, 14)."""
        D = self.D0 if D is None else D
        nudot, tau_l, tau_r = self.accelerations(t, y, D)
        out = {"tau_L": tau_l, "tau_R": tau_r, "thrust_L": 0.0, "thrust_R": 0.0,
               "power_mech": 0.0}
        parts = ("HL", "L1", "L2", "HR", "R1", "R2")
        for name in parts:
            out[f"drag_power_{name}"] = 0.0
        for fin, part, mu, drag, vn, g, h, n, _ in self.strips(y):
            _, n_h = fin_axes(y[I_THETA_L + FIN_STRIDE * fin])
            force = drag - mu * (g @ nudot + h)
            out["thrust_" + "LR"[fin]] += force * (n @ n_h)
            out["power_mech"] -= force * vn
            out[f"drag_power_{parts[3 * fin + part]}"] += drag * vn
        out["thrust_x"] = out["thrust_R"] * math.sin(y[I_THETA_R]) \
            + out["thrust_L"] * math.sin(y[I_THETA_L])
        out["power_in"] = tau_r * y[I_THETA_R_DOT] + tau_l * y[I_THETA_L_DOT]
        out["power_out"] = out["thrust_x"] * y[I_V_X]
        v_r = y[I_V_X:I_V_Y + 1] - self.body_current(y)
        body = law.body_fluid_load(self.config, v_r[0], v_r[1], y[I_OMEGA_Z])
        out["drag_power_body"] = float(body @ np.append(v_r, y[I_OMEGA_Z]))
        return out

    # --- invariants ---------------------------------------------------------------------
    def system_mass(self, y):
        """Mass matrix of body (with its added mass) and fins together, fully coupled."""
        mb, _ = self.body_terms(y)
        mr, _ = self.rigid_terms(y)
        mr[:N_BODY, :N_BODY] += mb
        return mr

    def energy(self, y):
        """(kinetic, potential) energy of the coupled system, J (joints and Eq. 7 weight; the
        weight's potential is measured from the body's z = 0, a constant away from Eq. 7's)."""
        nu = y[I_NU:I_NU + N_NU]
        kinetic = 0.5 * nu @ self.system_mass(y) @ nu
        weight = law.panel_weight_force(self.config)
        potential = 0.0
        for fin in range(2):
            for k in range(2):
                g = y[I_GAMMA_L1 + FIN_STRIDE * fin + k]
                potential += law.joint_potential(self.config, g, self.soft[fin, k])
                r, _ = self.panel_centroid(fin, k + 1, y)
                potential -= weight @ r  # net weight at the centroid's height (Eq. 7)
        return kinetic, potential

    def momentum(self, y):
        """(P_X, P_Y, H_O): linear momentum (kg m/s) and angular momentum about the inertial
        origin (kg m^2/s) of body, its added mass and fins, inertial frame."""
        p = self.system_mass(y) @ y[I_NU:I_NU + N_NU]
        c, s = math.cos(y[I_PSI]), math.sin(y[I_PSI])
        px, py = c * p[J_V_X] - s * p[J_V_Y], s * p[J_V_X] + c * p[J_V_Y]
        return px, py, p[J_OMEGA_Z] + y[I_X] * py - y[I_Y] * px
