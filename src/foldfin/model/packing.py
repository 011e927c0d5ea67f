"""A :class:`~foldfin.config.params.Config` packed into the parameter vector ``P``.

``P`` (float64, length :data:`N_P`) is what the compiled engine (:mod:`foldfin.model.engine`)
and the numpy reference (:mod:`foldfin.model.reference`) read:

* slots ``0 .. N_GEN-1``: the generated code's geometry and inertias
  (:data:`foldfin.model.layout.GEN_PARAM_NAMES`, :func:`gen_params`);
* one slot per entry of :data:`SCALARS`, index constants ``P_<NAME>``, e.g.
  ``P_K_SOFT = P_INDEX["k_soft"]``; the options are stored as the integer codes below (as
  floats), which the engine decodes by name (``int(P[P_MODE]) == MODE_TURN_LEFT``);
* ``P_NODES .. P_NODES + MAX_GAUSS``: Gauss-Legendre nodes on [0, 1] along a span;
  ``P_WEIGHTS ..``: their weights (both dimensionless, ``n_gauss`` of them used).

The inertias of the parts are :mod:`foldfin.model.inertia`; the scenario (initial state,
break times) is :mod:`foldfin.model.scenario`.
"""

from __future__ import annotations

import math

import numpy as np

from foldfin.config.params import Config
from foldfin.model.command import Actuation, fin_drive
from foldfin.model.inertia import local_inertia_tensors
from foldfin.model.kernels.current import (
    CURRENT_JET,
    CURRENT_NONE,
    CURRENT_SHEAR,
    CURRENT_UNIFORM,
    CURRENT_VORTEX,
)
from foldfin.model.layout import GEN_PARAM_NAMES, N_GEN

MAX_GAUSS = 16
"""Largest number of Gauss-Legendre points per strip integral."""

# --- option codes (stored in P as floats, decoded by the engine by name) --------------------
COUPLING_PAPER, COUPLING_FULL = 0, 1
COUPLING_CODES = {"paper": COUPLING_PAPER, "full": COUPLING_FULL}
MODULATION_INSTANTANEOUS, MODULATION_CYCLE_AVERAGE = 0, 1
MODULATION_ERROR_CODES = {"instantaneous": MODULATION_INSTANTANEOUS,
                          "cycle-average": MODULATION_CYCLE_AVERAGE}
BODY_DRAG_OPPOSING, BODY_DRAG_PRINTED = 0, 1
BODY_DRAG_CODES = {"opposing-velocity": BODY_DRAG_OPPOSING, "printed": BODY_DRAG_PRINTED}
STOPS_NONE, STOPS_SPRING_DAMPER = 0, 1
HINGE_STOP_CODES = {"none": STOPS_NONE, "spring-damper": STOPS_SPRING_DAMPER}
PASSIVE_FREE, PASSIVE_LOCKED, PASSIVE_SERVO = 0, 1, 2
PASSIVE_CODES = {"free": PASSIVE_FREE, "locked": PASSIVE_LOCKED, "servo": PASSIVE_SERVO}
MODE_STRAIGHT, MODE_TURN_LEFT, MODE_TURN_RIGHT = 0, 1, 2
MODE_CODES = {"straight": MODE_STRAIGHT, "turn-left": MODE_TURN_LEFT,
              "turn-right": MODE_TURN_RIGHT}

CURRENT_CODES = {"none": CURRENT_NONE, "uniform": CURRENT_UNIFORM, "shear": CURRENT_SHEAR,
                 "jet": CURRENT_JET, "vortex": CURRENT_VORTEX}

MODULATION_SIGNS = {"printed": 1.0, "stabilising": -1.0}
"""The sign s of Eq. 17's modulation term for ``options.modulation_sign``."""
SOFT_SIDE_SIGNS = {"recovery-trailing": 1.0, "power-trailing": -1.0}
"""Factor on :data:`SOFT_SIGNS` for ``options.soft_side``."""

SOFT_SIGNS = np.array([[-1.0, 1.0], [1.0, -1.0]])
"""Direction of gamma in which each panel folds on its soft side, ``[fin K, panel k-1]``
(K = 0 left, 1 right), for ``soft_side = "recovery-trailing"`` (see docs/model.md, Eq. 7);
multiply by ``SOFT_SIDE_SIGNS[options.soft_side]`` (``P[P_SOFT_SIGN]``)."""

# --- the scalar slots of P after the generated-code parameters ------------------------------
SCALARS: tuple[tuple[str, str, str], ...] = (
    # (name, SI unit, meaning)
    ("m_body", "kg", "body mass m_b"),
    ("j_body", "kg m^2", "body yaw inertia J_b"),
    ("added_mass_x", "kg", "surge added mass m_x"),
    ("added_mass_y", "kg", "sway added mass m_y"),
    ("added_inertia_z", "kg m^2", "yaw added inertia J_z"),
    ("rho", "kg/m^3", "fluid density"),
    ("c_inertia", "1", "Morison inertia coefficient C_a of the fins"),
    ("c_drag", "1", "Morison drag coefficient C_d of the fins"),
    ("area", "m^2", "wetted area S of the body"),
    ("c_drag_body", "1", "body drag coefficient"),
    ("c_lift_body", "1/rad", "body lift coefficient"),
    ("c_moment_body", "N m s^2", "body yaw moment coefficient C_M"),
    ("k_soft", "N m/rad", "soft joint stiffness k_f"),
    ("k_stiff", "N m/rad", "stiff joint stiffness k_b"),
    ("joint_damping", "N m s/rad", "joint damping b_f"),
    ("rest_angle", "rad", "joint rest angle"),
    ("weight_moment", "N m", "weight-buoyancy moment m_BG g c_d of a panel"),
    ("period", "s", "stroke period T_w"),
    ("t_recovery", "s", "recovery stroke time T_r of the left fin"),
    ("t_power", "s", "power stroke time T_p of the left fin"),
    ("peak_recovery", "N m", "recovery stroke peak torque P_r of the left fin"),
    ("peak_power", "N m", "power stroke peak torque P_p of the left fin"),
    ("t_recovery_r", "s", "recovery stroke time T_r of the right fin"),
    ("t_power_r", "s", "power stroke time T_p of the right fin"),
    ("peak_recovery_r", "N m", "recovery stroke peak torque P_r of the right fin"),
    ("peak_power_r", "N m", "power stroke peak torque P_p of the right fin"),
    ("stroke_start", "s", "time the stroke cycles count from (Eq. 16's phase is t - it)"),
    ("amplitude_l", "1", "scale a_L of the left fin's Eq. 17 torque"),
    ("amplitude_r", "1", "scale a_R of the right fin's Eq. 17 torque"),
    ("k_delta", "1/rad", "modulation gain k_Delta"),
    ("theta_ref", "rad", "magnitude of the reference hinge angle"),
    ("motor_damping", "N m s/rad", "actuator damping b_M"),
    ("stop_margin", "rad", "hinge stop margin"),
    ("stop_stiffness", "N m/rad", "hinge stop stiffness"),
    ("stop_damping", "N m s/rad", "hinge stop damping"),
    ("stop_damping_depth", "rad", "penetration over which the hinge stop's damping builds up"),
    ("servo_kp", "N m/rad", "passive-fin servo stiffness"),
    ("servo_kd", "N m s/rad", "passive-fin servo damping"),
    ("coupling", "code", "COUPLING_* code of options.coupling"),
    ("modulation_sign", "1", "MODULATION_SIGNS[options.modulation_sign]"),
    ("modulation_error", "code", "MODULATION_* code of options.modulation_error"),
    ("body_drag", "code", "BODY_DRAG_* code of options.body_drag"),
    ("soft_sign", "1", "SOFT_SIDE_SIGNS[options.soft_side]"),
    ("passive_fin", "code", "PASSIVE_* code of options.passive_fin"),
    ("hinge_stops", "code", "STOPS_* code of options.hinge_stops"),
    ("mode", "code", "MODE_* code of drive.mode"),
    ("n_gauss", "1", "Gauss-Legendre points per strip integral"),
    ("current_kind", "code", "CURRENT_* code of current.kind"),
    ("current_speed", "m/s", "current speed (uniform, shear centre line, jet peak)"),
    ("current_ex", "1", "cos(current.direction): x of the flow's unit vector"),
    ("current_ey", "1", "sin(current.direction): y of the flow's unit vector"),
    ("current_gradient", "1/s", "shear gradient across the flow"),
    ("current_cx", "m", "inertial x of the current's centre"),
    ("current_cy", "m", "inertial y of the current's centre"),
    ("current_width", "m", "jet half-width"),
    ("current_circulation", "m^2/s", "vortex circulation"),
    ("current_core", "m", "vortex core radius"),
)
"""The scalar slots of ``P``, in order; slot of ``SCALARS[i]`` is ``N_GEN + i``."""

SCALAR_NAMES = tuple(name for name, _, _ in SCALARS)
P_INDEX = {name: N_GEN + i for i, name in enumerate(SCALAR_NAMES)}

P_M_BODY = P_INDEX["m_body"]
P_J_BODY = P_INDEX["j_body"]
P_ADDED_MASS_X = P_INDEX["added_mass_x"]
P_ADDED_MASS_Y = P_INDEX["added_mass_y"]
P_ADDED_INERTIA_Z = P_INDEX["added_inertia_z"]
P_RHO = P_INDEX["rho"]
P_C_INERTIA = P_INDEX["c_inertia"]
P_C_DRAG = P_INDEX["c_drag"]
P_AREA = P_INDEX["area"]
P_C_DRAG_BODY = P_INDEX["c_drag_body"]
P_C_LIFT_BODY = P_INDEX["c_lift_body"]
P_C_MOMENT_BODY = P_INDEX["c_moment_body"]
P_K_SOFT = P_INDEX["k_soft"]
P_K_STIFF = P_INDEX["k_stiff"]
P_JOINT_DAMPING = P_INDEX["joint_damping"]
P_REST_ANGLE = P_INDEX["rest_angle"]
P_WEIGHT_MOMENT = P_INDEX["weight_moment"]
P_PERIOD = P_INDEX["period"]
P_T_RECOVERY = P_INDEX["t_recovery"]
P_T_POWER = P_INDEX["t_power"]
P_PEAK_RECOVERY = P_INDEX["peak_recovery"]
P_PEAK_POWER = P_INDEX["peak_power"]
P_T_RECOVERY_R = P_INDEX["t_recovery_r"]
P_T_POWER_R = P_INDEX["t_power_r"]
P_PEAK_RECOVERY_R = P_INDEX["peak_recovery_r"]
P_PEAK_POWER_R = P_INDEX["peak_power_r"]
P_STROKE_START = P_INDEX["stroke_start"]
P_AMPLITUDE_L = P_INDEX["amplitude_l"]
P_AMPLITUDE_R = P_INDEX["amplitude_r"]
P_K_DELTA = P_INDEX["k_delta"]
P_THETA_REF = P_INDEX["theta_ref"]
P_MOTOR_DAMPING = P_INDEX["motor_damping"]
P_STOP_MARGIN = P_INDEX["stop_margin"]
P_STOP_STIFFNESS = P_INDEX["stop_stiffness"]
P_STOP_DAMPING = P_INDEX["stop_damping"]
P_STOP_DAMPING_DEPTH = P_INDEX["stop_damping_depth"]
P_SERVO_KP = P_INDEX["servo_kp"]
P_SERVO_KD = P_INDEX["servo_kd"]
P_COUPLING = P_INDEX["coupling"]
P_MODULATION_SIGN = P_INDEX["modulation_sign"]
P_MODULATION_ERROR = P_INDEX["modulation_error"]
P_BODY_DRAG = P_INDEX["body_drag"]
P_SOFT_SIGN = P_INDEX["soft_sign"]
P_PASSIVE_FIN = P_INDEX["passive_fin"]
P_HINGE_STOPS = P_INDEX["hinge_stops"]
P_MODE = P_INDEX["mode"]
P_N_GAUSS = P_INDEX["n_gauss"]
P_CURRENT_KIND = P_INDEX["current_kind"]
P_CURRENT_SPEED = P_INDEX["current_speed"]
P_CURRENT_EX = P_INDEX["current_ex"]
P_CURRENT_EY = P_INDEX["current_ey"]
P_CURRENT_GRADIENT = P_INDEX["current_gradient"]
P_CURRENT_CX = P_INDEX["current_cx"]
P_CURRENT_CY = P_INDEX["current_cy"]
P_CURRENT_WIDTH = P_INDEX["current_width"]
P_CURRENT_CIRCULATION = P_INDEX["current_circulation"]
P_CURRENT_CORE = P_INDEX["current_core"]

P_NODES = N_GEN + len(SCALARS)
"""First of MAX_GAUSS Gauss-Legendre nodes on [0, 1]."""
P_WEIGHTS = P_NODES + MAX_GAUSS
"""First of MAX_GAUSS Gauss-Legendre weights on [0, 1]."""
N_P = P_WEIGHTS + MAX_GAUSS
"""Length of ``P``."""

_TENSOR_ENTRIES = (("xx", (0, 0)), ("yy", (1, 1)), ("zz", (2, 2)), ("xy", (0, 1)),
                   ("xz", (0, 2)), ("yz", (1, 2)))


def gen_params(config: Config) -> np.ndarray:
    """Geometry (m, kg) and inertia (kg m^2) vector of the generated code
    (``layout.GEN_PARAM_NAMES``)."""
    b, h, p = config.body, config.hinge, config.panel
    values = {"a1": b.hinge_x, "b1": b.hinge_y, "L0": h.root_offset, "L": p.span,
              "ds": p.root_chord, "dp": p.tip_chord, "bH": h.width, "mH": h.mass, "mF": p.mass,
              "cL": p.centroid_span, "cd": p.centroid_chord, "cH": config.hinge_length / 2}
    for name, tensor in local_inertia_tensors(config).items():
        for ij, (i, j) in _TENSOR_ENTRIES:
            values[f"I{name}_{ij}"] = tensor[i, j]
    return np.array([values[n] for n in GEN_PARAM_NAMES], dtype=np.float64)


def pack(config: Config) -> np.ndarray:
    """The parameter vector ``P`` (float64, length ``N_P``, SI units) of a configuration."""
    P = np.zeros(N_P)
    P[:N_GEN] = gen_params(config)
    body, bh, fh, j, d, a, o = (config.body, config.body_hydro, config.fin_hydro, config.joint,
                                config.drive, config.actuator, config.options)
    cur = config.current
    values = {
        "m_body": body.mass, "j_body": body.inertia_z, "added_mass_x": bh.added_mass_x,
        "added_mass_y": bh.added_mass_y, "added_inertia_z": bh.added_inertia_z,
        "rho": config.fluid.density, "c_inertia": fh.inertia_coefficient,
        "c_drag": fh.drag_coefficient, "area": bh.wetted_area,
        "c_drag_body": bh.drag_coefficient, "c_lift_body": bh.lift_coefficient,
        "c_moment_body": bh.moment_coefficient,
        "k_soft": j.k_soft, "k_stiff": j.k_stiff, "joint_damping": j.damping,
        "rest_angle": j.rest_angle,
        "weight_moment": config.net_panel_mass * config.fluid.gravity
        * config.panel.centroid_chord,
        "period": d.period, "t_recovery": d.recovery_time, "t_power": d.power_time,
        "peak_recovery": d.recovery_peak, "peak_power": d.power_peak,
        "t_recovery_r": d.recovery_time, "t_power_r": d.power_time,
        "peak_recovery_r": d.recovery_peak, "peak_power_r": d.power_peak,
        "stroke_start": 0.0, "amplitude_l": 1.0, "amplitude_r": 1.0, "k_delta": d.k_delta,
        "theta_ref": d.theta_ref, "motor_damping": a.damping, "stop_margin": a.stop_margin,
        "stop_stiffness": a.stop_stiffness, "stop_damping": a.stop_damping,
        "stop_damping_depth": a.stop_damping_depth,
        "servo_kp": a.servo_kp, "servo_kd": a.servo_kd,
        "coupling": float(COUPLING_CODES[o.coupling]),
        "modulation_sign": MODULATION_SIGNS[o.modulation_sign],
        "modulation_error": float(MODULATION_ERROR_CODES[o.modulation_error]),
        "body_drag": float(BODY_DRAG_CODES[o.body_drag]),
        "soft_sign": SOFT_SIDE_SIGNS[o.soft_side],
        "passive_fin": float(PASSIVE_CODES[o.passive_fin]),
        "hinge_stops": float(HINGE_STOP_CODES[o.hinge_stops]),
        "mode": float(MODE_CODES[d.mode]), "n_gauss": float(fh.quadrature_points),
        "current_kind": float(CURRENT_CODES[cur.kind]), "current_speed": cur.speed,
        "current_ex": math.cos(cur.direction), "current_ey": math.sin(cur.direction),
        "current_gradient": cur.shear_gradient, "current_cx": cur.centre_x,
        "current_cy": cur.centre_y, "current_width": cur.width,
        "current_circulation": cur.circulation, "current_core": cur.core_radius,
    }
    for name, value in values.items():
        P[P_INDEX[name]] = value
    nodes, weights = np.polynomial.legendre.leggauss(fh.quadrature_points)
    P[P_NODES:P_NODES + nodes.size] = 0.5 * (nodes + 1.0)  # on [0, 1]
    P[P_WEIGHTS:P_WEIGHTS + nodes.size] = 0.5 * weights
    return P


def set_actuation(P: np.ndarray, config: Config, actuation: Actuation,
                  stroke_start: float) -> None:
    """Write ``actuation`` (:class:`foldfin.model.command.Actuation`) into the parameter
    vector ``P`` of ``config`` in place: the amplitudes, each fin's T_r, T_p, P_r, P_p and the
    period (Eq. 16, from :func:`foldfin.model.command.fin_drive`), the mode, and the start
    ``stroke_start`` (s) of the stroke cycles. ``Actuation.of(config)`` with
    ``stroke_start = 0`` writes exactly the values of :func:`pack`."""
    left = fin_drive(config.drive, actuation, 0)
    right = fin_drive(config.drive, actuation, 1)
    P[P_PERIOD] = left.period
    P[P_T_RECOVERY], P[P_T_POWER] = left.recovery_time, left.power_time
    P[P_PEAK_RECOVERY], P[P_PEAK_POWER] = left.recovery_peak, left.power_peak
    P[P_T_RECOVERY_R], P[P_T_POWER_R] = right.recovery_time, right.power_time
    P[P_PEAK_RECOVERY_R], P[P_PEAK_POWER_R] = right.recovery_peak, right.power_peak
    P[P_AMPLITUDE_L], P[P_AMPLITUDE_R] = actuation.amplitude_l, actuation.amplitude_r
    P[P_MODE] = float(MODE_CODES[actuation.mode])
    P[P_STROKE_START] = stroke_start
