"""The force laws of the numpy reference, written again from the paper (independent of the kernels).

:mod:`foldfin.model.reference` checks the compiled engine; if it shared the engine's scalar
kernels (:mod:`foldfin.model.kernels`), a bug inside one of them would be on both sides of
every engine-vs-reference test and could never be seen. So this module writes each law anew,
from the paper's equations and the readings of ``docs/model.md``, in a different form from the
kernels (vectors and piecewise definitions where the kernels are scalar branches), and imports
nothing from :mod:`foldfin.model.kernels` (``tests/model/test_reference_independent.py``
asserts it with ``ast``). Everything here is plain Python/numpy, SI units, body frame.

* :func:`stroke_waveform` -- Eq. 16 (T_r, T_p, P_r, P_p from eps_T, eps_P and P_m, Sec. 4.3);
* :func:`modulated_drive` -- Eq. 17 for both fins, with ``options.modulation_sign``;
* :func:`servo_hold`, :func:`stop_torque` -- the passive fin's servo and the hinge stops;
* :func:`fold_directions`, :func:`joint_law`, :func:`joint_potential` -- Eq. 7's joint term
  with Fig. 3(c)'s soft/stiff sides (``options.soft_side``) and Eq. 9's damping b_f;
* :func:`panel_weight_force` -- Eq. 7's weight-buoyancy term, as the net weight
  ``-m_BG g e_z`` applied at the panel centroid;
* :func:`morison_added_mass`, :func:`morison_drag` -- Eqs. 1-2 on a set of strips at once;
* :func:`body_fluid_load` -- Eqs. 12 and 14 with ``options.body_drag``;
* :func:`water_velocity` -- the steady current of ``[current]`` at inertial points;
* :func:`part_inertias` -- centroidal inertias of hinge bar and panel (A8, Table II or the
  geometry, ``options.inertia``), from closed-form moments of the trapezoid.
"""

from __future__ import annotations

import math

import numpy as np

from foldfin.config.params import Config

EZ = np.array([0.0, 0.0, 1.0])

# --- drive (Eqs. 16-17) -----------------------------------------------------------------------


def stroke_durations(config: Config) -> tuple[float, float]:
    """(T_r, T_p), s: T_r + T_p = T_w = 1/f and eps_T = T_r/T_p (Sec. 4.3)."""
    d = config.drive
    period = 1.0 / d.frequency
    t_power = period / (1.0 + d.eps_t)
    return period - t_power, t_power


def stroke_peaks(config: Config) -> tuple[float, float]:
    """(P_r, P_p), N m: P_m = (P_p + P_r)/2 and eps_P = P_p/P_r (Sec. 4.3, printed P_p/T_r)."""
    d = config.drive
    total = 2.0 * d.mean_amplitude  # P_r + P_p
    p_power = total * d.eps_p / (1.0 + d.eps_p)
    return total - p_power, p_power


def stroke_waveform(config: Config, t: float) -> float:
    """tau(t) of Eq. 16, N m: a positive half sine of length T_r (the recovery stroke) then a
    negative half sine of length T_p, repeating every T_w with the cycle index
    N = floor(t / T_w) (printed floor(1 / T_w))."""
    t_rec, t_pow = stroke_durations(config)
    p_rec, p_pow = stroke_peaks(config)
    _, s = divmod(t, t_rec + t_pow)  # s = t - N T_w
    if s < t_rec:
        return p_rec * math.sin(math.pi * s / t_rec)
    # P_p sin(pi (s - T_r)/T_p + pi) = -P_p sin(pi (s - T_r)/T_p)
    return -p_pow * math.sin(math.pi * (s - t_rec) / t_pow)


def modulated_drive(config: Config, tau: float, error_l: float, error_r: float
                    ) -> tuple[float, float]:
    """(tau_L, tau_R) of Eq. 17, N m, from the base torque ``tau`` and the direction errors
    theta_K - theta_K^ref (rad, instantaneous or cycle-averaged):

        tau_R =  tau (1 + s k_Delta e_R sign(tau)),
        tau_L = -tau (1 + s k_Delta e_L sign(-tau)),

    with s = +1 as printed and s = -1 for the stabilising reading (docs/model.md)."""
    s = 1.0 if config.options.modulation_sign == "printed" else -1.0
    k = config.drive.k_delta
    tau_r = tau * (1.0 + s * k * error_r * float(np.sign(tau)))
    tau_l = -tau * (1.0 + s * k * error_l * float(np.sign(-tau)))
    return tau_l, tau_r


def servo_hold(config: Config, theta: float, theta_dot: float, theta_ref: float) -> float:
    """PD torque holding a passive fin at ``theta_ref`` (``passive_fin = "servo"``), N m."""
    a = config.actuator
    return float(np.dot([-a.servo_kp, -a.servo_kd], [theta - theta_ref, theta_dot]))


def stop_torque(config: Config, theta: float, theta_dot: float, side: int) -> float:
    """One-sided hinge stop (``hinge_stops = "spring-damper"``), N m. The right fin
    (``side = +1``) may turn in [m, pi - m], the left (``side = -1``) in [-pi + m, -m]; past a
    limit the stop pushes back along its inward direction ``n`` with
    ``max(0, k p - c(p) n theta_dot)`` (penetration ``p``), so it never pulls; its damping
    ``c(p) = c min(1, p / delta_c)`` builds up over ``delta_c`` (``stop_damping_depth``; all of
    it at once where that is 0)."""
    a = config.actuator
    m = a.stop_margin
    low, high = (m, math.pi - m) if side > 0 else (-math.pi + m, -m)
    for limit, inward in ((low, 1.0), (high, -1.0)):
        depth = inward * (limit - theta)
        if depth > 0.0:
            ramp = a.stop_damping_depth
            damping = a.stop_damping * (depth / ramp if depth < ramp else 1.0)
            push = a.stop_stiffness * depth - damping * inward * theta_dot
            return inward * max(push, 0.0)
    return 0.0


# --- joints and the panels' net weight (Eqs. 7, 9) -----------------------------------------------


def fold_directions(config: Config) -> np.ndarray:
    """Sign of gamma towards each joint's soft side, ``[fin (0 left, 1 right), panel - 1]``.

    In the recovery stroke (tau > 0) the right fin's tip moves along +n_H and the water pushes
    both its panels towards -n_H: the upper panel to gamma_R1 > 0, the lower (chord -e_1) to
    gamma_R2 < 0; the left fin is the mirror image (docs/model.md, Eq. 7). "recovery-trailing"
    makes that side soft; "power-trailing" the other."""
    right_upper = 1.0 if config.options.soft_side == "recovery-trailing" else -1.0
    panel = np.array([1.0, -1.0])          # the lower panel's chord is the upper's reversed
    fin = np.array([[-1.0], [1.0]])        # the left fin mirrors the right
    return right_upper * fin * panel


def _joint_stiffness(config: Config, delta: float, soft: float) -> float:
    j = config.joint
    return j.k_soft if delta * soft > 0.0 else j.k_stiff


def joint_law(config: Config, gamma: float, gamma_dot: float, soft: float) -> float:
    """Joint torque on gamma, N m: ``-dP/dgamma - b_f gamma_dot`` with Eq. 7's
    ``P = 1/2 k_gamma (gamma - gamma_0)^2``, k_gamma = k_f on the soft side of the rest angle
    ``gamma_0 = soft * joint.rest_angle`` (where the stiffness also switches) and k_b on the
    other (Fig. 3(c)); b_f of Eq. 9."""
    delta = gamma - soft * config.joint.rest_angle
    return -_joint_stiffness(config, delta, soft) * delta - config.joint.damping * gamma_dot


def joint_potential(config: Config, gamma: float, soft: float) -> float:
    """Elastic energy of one joint, J (Eq. 7)."""
    delta = gamma - soft * config.joint.rest_angle
    return 0.5 * _joint_stiffness(config, delta, soft) * delta**2


def panel_weight_force(config: Config) -> np.ndarray:
    """Net weight minus buoyancy of one panel, ``-(rho_F - rho_H) V_F g e_z`` (N, body frame),
    applied at its centroid (Eq. 7's m_BG g c_d cos(gamma) terms are its potential)."""
    p = config.panel
    volume = p.mass / p.density
    return -(p.density - config.fluid.density) * volume * config.fluid.gravity * EZ


# --- Morison strips (Eqs. 1-2) ------------------------------------------------------------------


def morison_added_mass(config: Config, widths: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Added mass of each strip, kg: the C_a (pi/4) rho d^2 dl of Eqs. 1-2, whose force
    -mu a_n is kept on the left of ``M nu' = f``."""
    c = config
    return (math.pi / 4) * c.fin_hydro.inertia_coefficient * c.fluid.density \
        * np.square(widths) * lengths


def morison_drag(config: Config, widths: np.ndarray, lengths: np.ndarray,
                 v_n: np.ndarray) -> np.ndarray:
    """Drag of each strip along its normal, N: -1/2 C_d rho d v_n |v_n| dl (Eqs. 1-2)."""
    c = config
    return -0.5 * c.fin_hydro.drag_coefficient * c.fluid.density * widths * lengths \
        * np.abs(v_n) * v_n


# --- the body's fluid load (Eqs. 12, 14) ----------------------------------------------------------


def body_fluid_load(config: Config, v_x: float, v_y: float, omega_z: float) -> np.ndarray:
    """(F_x, F_y, M_z) of the body's fluid load, N and N m (Eqs. 12, 14).

    With the unit velocity ``e = (v_x, v_y)/V``: drag ``-f_D e`` (``"opposing-velocity"``) or
    Eq. 12 as printed, ``-f_D (e_y, e_x)``; lift ``f_L`` along ``e`` turned by -90 deg when
    swimming forwards (Eq. 12's ``(sin a, -cos a)``) and by +90 deg backwards, with
    ``a = atan2(v_y, |v_x|)`` (docs/model.md), so it always opposes the sideslip; yaw moment
    ``-C_M omega_z^2 sign(omega_z)``."""
    bh = config.body_hydro
    vel = np.array([v_x, v_y])
    speed = math.hypot(v_x, v_y)
    q = 0.5 * config.fluid.density * speed**2 * bh.wetted_area  # dynamic pressure x S
    load = np.zeros(3)
    if speed > 0.0:
        e = vel / speed
        drag_dir = e[::-1] if config.options.body_drag == "printed" else e
        alpha = math.atan2(v_y, abs(v_x))
        turn = np.array([[0.0, 1.0], [-1.0, 0.0]]) if v_x >= 0.0 else \
            np.array([[0.0, -1.0], [1.0, 0.0]])
        load[:2] = -q * bh.drag_coefficient * drag_dir + q * bh.lift_coefficient * alpha \
            * (turn @ e)
    load[2] = -bh.moment_coefficient * omega_z**2 * float(np.sign(omega_z))
    return load


# --- the water current (docs/model.md, "Currents") ------------------------------------------


def water_velocity(config: Config, points: np.ndarray) -> np.ndarray:
    """The current at inertial points ``points`` (k x 2, m): (k x 2) velocities, m/s.

    With the flow's unit vector e and the axis n = e_z x e across it, the distance across the
    flow from the centre c is s = (p - c) . n: uniform speed e, shear (speed + G s) e, jet
    speed exp(-s^2 / w^2) e; the Lamb-Oseen vortex has tangential velocity
    Gamma / (2 pi r) (1 - exp(-r^2 / r_c^2)) along e_z x (p - c) / r (zero at the centre)."""
    cur = config.current
    points = np.atleast_2d(np.asarray(points, dtype=float))
    e = np.array([math.cos(cur.direction), math.sin(cur.direction)])
    n = np.array([-e[1], e[0]])
    rel = points - np.array([cur.centre_x, cur.centre_y])
    across = rel @ n
    if cur.kind == "none":
        along = np.zeros(len(points))
    elif cur.kind == "uniform":
        along = np.full(len(points), cur.speed)
    elif cur.kind == "shear":
        along = cur.speed + cur.shear_gradient * across
    elif cur.kind == "jet":
        along = cur.speed * np.exp(-np.square(across / cur.width))
    else:  # vortex
        r2 = np.sum(np.square(rel), axis=1)
        safe = np.where(r2 > 0.0, r2, 1.0)
        tangential = np.where(r2 > 0.0, cur.circulation / (2 * math.pi * safe)
                              * (1.0 - np.exp(-r2 / cur.core_radius**2)), 0.0)
        return tangential[:, None] * np.column_stack([-rel[:, 1], rel[:, 0]])
    return along[:, None] * e


# --- inertias (A8, Table II) ---------------------------------------------------------------------


def part_inertias(config: Config) -> dict[str, tuple[float, ...]]:
    """Centroidal inertias (kg m^2): ``"hinge"`` (span axis, z, normal) and ``"panel"`` (span,
    chord, normal, span-chord product), as ``foldfin.model.inertia`` defines them.

    ``options.inertia = "table"``: Table II in A8's places (panel I^l on span and normal, I^w
    on the chord, I^e the product; hinge I^l on span and z, I^w on the normal). ``"geometry"``:
    a uniform bar (L_0 + L) x b_H x t_H of mass m_H, and a uniform trapezoid plate of
    thickness m_F/(rho_F A); its moments over the planform (span s in [0, L], chord c in
    [0, d(s)], d linear) are integrated in closed form here: with d(s) = d_s + k s,
    int d^n ds = (d_p^(n+1) - d_s^(n+1)) / ((n+1) k)."""
    h, p = config.hinge, config.panel
    if config.options.inertia == "table":
        return {"hinge": (h.inertia_l, h.inertia_l, h.inertia_w),
                "panel": (p.inertia_l, p.inertia_w, p.inertia_l, p.inertia_e)}
    bar = h.root_offset + p.span
    t_h = h.mass / (p.density * bar * h.width)
    hinge = (h.mass / 12 * (h.width**2 + t_h**2), h.mass / 12 * (bar**2 + t_h**2),
             h.mass / 12 * (bar**2 + h.width**2))
    ds, dp, span = p.root_chord, p.tip_chord, p.span
    k = (dp - ds) / span

    def int_dn(n):  # int_0^L d(s)^n ds
        return (dp**(n + 1) - ds**(n + 1)) / ((n + 1) * k)

    def int_s_dn(n):  # int_0^L s d(s)^n ds, with s = (d - d_s)/k
        return (int_dn(n + 1) - ds * int_dn(n)) / k

    def int_s2_d():  # int_0^L s^2 d(s) ds
        return (int_dn(3) - 2 * ds * int_dn(2) + ds**2 * int_dn(1)) / k**2

    area = int_dn(1)
    s_bar = int_s_dn(1) / area                # centroid along the span
    c_bar = int_dn(2) / (2 * area)            # centroid along the chord
    var_c = int_dn(3) / (3 * area) - c_bar**2
    var_s = int_s2_d() / area - s_bar**2
    cov = int_s_dn(2) / (2 * area) - s_bar * c_bar
    thick2 = (p.mass / (p.density * area))**2 / 12
    m = p.mass
    panel = (m * (var_c + thick2), m * (var_s + thick2), m * (var_c + var_s), -m * cov)
    return {"hinge": hinge, "panel": panel}
