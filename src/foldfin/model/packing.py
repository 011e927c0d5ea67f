"""The model's numeric description: a Config packed into the arrays the engines read.

* :func:`part_inertias` -- centroidal inertias of hinge bar and panel (A8 or the geometry);
* :func:`pack` -- the float64 parameter vector ``P`` shared by the compiled engine
  (:mod:`foldfin.model.engine`) and the numpy reference (:mod:`foldfin.model.reference`); its slots are the
  ``P_*`` index constants below;
* :func:`initial_state`, :func:`initial_discrete`, :func:`break_times` -- the scenario.
"""

from __future__ import annotations

import math

import numpy as np

from foldfin.model.layout import GEN_PARAM_NAMES, I_MOD, I_NU, I_Q_FIN, N_GEN, N_STATE, PART_NAMES
from foldfin.config.params import Config

MAX_GAUSS = 16

# --- slots of P after the generated-code parameters (0 .. N_GEN-1) -----------------------
_NAMES = (
    "m_body", "j_body", "m_x", "m_y", "j_z",
    "rho", "c_inertia", "c_drag", "area", "c_drag_body", "c_lift_body", "c_moment_body",
    "k_soft", "k_stiff", "b_joint", "rest", "weight_moment",
    "period", "t_recovery", "t_power", "peak_recovery", "peak_power", "k_delta", "theta_ref",
    "b_motor", "stop_margin", "k_stop", "b_stop", "servo_kp", "servo_kd",
    "coupling_full", "mod_sign", "mod_average", "printed_drag", "soft_sign", "passive",
    "stops", "mode", "n_gauss",
)
P_INDEX = {name: N_GEN + i for i, name in enumerate(_NAMES)}
(P_MB, P_JB, P_MX, P_MY, P_JZ, P_RHO, P_CA, P_CD, P_S, P_CDB, P_CLB, P_CMB, P_KF, P_KB, P_BF,
 P_REST, P_WEIGHT, P_PERIOD, P_TR, P_TP, P_PR, P_PP, P_KDELTA, P_THREF, P_BM, P_STOP_MARGIN,
 P_KSTOP, P_BSTOP, P_KP, P_KD, P_FULL, P_MODSIGN, P_MODAVG, P_PRINTED_DRAG, P_SOFT, P_PASSIVE,
 P_STOPS, P_MODE, P_NG) = (N_GEN + i for i in range(len(_NAMES)))
P_NODES = N_GEN + len(_NAMES)
P_WEIGHTS = P_NODES + MAX_GAUSS
N_P = P_WEIGHTS + MAX_GAUSS

MODE_CODES = {"straight": 0, "turn-left": 1, "turn-right": 2}
PASSIVE_CODES = {"free": 0, "locked": 1, "servo": 2}

SOFT_SIGNS = np.array([[-1.0, 1.0], [1.0, -1.0]])
"""Direction of gamma in which each panel folds on its soft side, ``[fin K, panel k-1]``
(K = 0 left, 1 right), for ``soft_side = "recovery-trailing"`` (see docs/model.md, Eq. 7)."""


def part_inertias(config: Config) -> dict[str, tuple[float, ...]]:
    """Centroidal inertias (kg m^2) in the part's natural axes.

    ``"hinge"``: (about the span axis, about z, about the normal); ``"panel"``: (about the span
    axis, about the chord axis, about the normal, span-chord product of inertia). With
    ``options.inertia == "geometry"``: a uniform bar L_0 + L by b_H by its thickness, and a
    uniform trapezoid plate of thickness m_F / (rho_F area). With ``"table"``: Table II values
    in the places A8 prints them (I^l about span and normal, I^w about the chord axis, I^e the
    product; hinge I^l about span and z, I^w about the normal).
    """
    hinge, panel = config.hinge, config.panel
    if config.options.inertia == "table":
        return {"hinge": (hinge.inertia_l, hinge.inertia_l, hinge.inertia_w),
                "panel": (panel.inertia_l, panel.inertia_w, panel.inertia_l, panel.inertia_e)}
    length = config.hinge_length
    height = hinge.width
    thick = hinge.mass / (panel.density * length * height)
    m = hinge.mass
    hinge_i = (m * (height**2 + thick**2) / 12, m * (length**2 + thick**2) / 12,
               m * (length**2 + height**2) / 12)
    ds, dd, span, area = panel.root_chord, panel.tip_chord - panel.root_chord, panel.span, \
        panel.area
    ell, w = np.polynomial.legendre.leggauss(8)  # exact for these polynomial moments
    ell = 0.5 * span * (ell + 1)
    w = 0.5 * span * w
    d = ds + dd * ell / span
    var_chord = np.sum(w * d**3 / 3) / area - panel.centroid_chord**2
    var_span = np.sum(w * ell**2 * d) / area - panel.centroid_span**2
    cov = np.sum(w * ell * d**2 / 2) / area - panel.centroid_span * panel.centroid_chord
    t2 = panel.thickness**2 / 12
    mf = panel.mass
    panel_i = (mf * (var_chord + t2), mf * (var_span + t2), mf * (var_chord + var_span),
               -mf * cov)
    return {"hinge": hinge_i, "panel": panel_i}


# axes (span, chord or z, normal) of each part's own A4 frame: index of x=0, y=1, z=2
_PART_AXES = {"HL": (0, 2, 1), "HR": (1, 2, 0), "L1": (0, 2, 1), "L2": (0, 1, 2),
              "R1": (1, 2, 0), "R2": (1, 0, 2)}


def local_inertia_tensors(config: Config) -> dict[str, np.ndarray]:
    """3x3 centroidal inertia tensor of each part in its own A4 frame, kg m^2."""
    ins = part_inertias(config)
    tensors = {}
    for name in PART_NAMES:
        span, second, normal = _PART_AXES[name]
        tensor = np.zeros((3, 3))
        if name.startswith("H"):
            i_s, i_z, i_n = ins["hinge"]
            tensor[span, span], tensor[second, second], tensor[normal, normal] = i_s, i_z, i_n
        else:
            i_s, i_c, i_n, i_sc = ins["panel"]
            tensor[span, span], tensor[second, second], tensor[normal, normal] = i_s, i_c, i_n
            tensor[span, second] = tensor[second, span] = i_sc
        tensors[name] = tensor
    return tensors


def gen_params(config: Config) -> np.ndarray:
    """Geometry and inertia vector of the generated code (``layout.GEN_PARAM_NAMES``)."""
    b, h, p = config.body, config.hinge, config.panel
    values = {"a1": b.hinge_x, "b1": b.hinge_y, "L0": h.root_offset, "L": p.span,
              "ds": p.root_chord, "dp": p.tip_chord, "bH": h.width, "mH": h.mass, "mF": p.mass,
              "cL": p.centroid_span, "cd": p.centroid_chord, "cH": config.hinge_length / 2}
    for name, tensor in local_inertia_tensors(config).items():
        for ij, (i, j) in zip(("xx", "yy", "zz", "xy", "xz", "yz"),
                              ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))):
            values[f"I{name}_{ij}"] = tensor[i, j]
    return np.array([values[n] for n in GEN_PARAM_NAMES], dtype=np.float64)


def pack(config: Config) -> np.ndarray:
    """The parameter vector ``P`` (float64, length ``N_P``) of a configuration."""
    P = np.zeros(N_P)
    P[:N_GEN] = gen_params(config)
    body, bh, fh, j, d, a, o = (config.body, config.body_hydro, config.fin_hydro, config.joint,
                                config.drive, config.actuator, config.options)
    values = {
        "m_body": body.mass, "j_body": body.inertia_z, "m_x": bh.added_mass_x,
        "m_y": bh.added_mass_y, "j_z": bh.added_inertia_z, "rho": config.fluid.density,
        "c_inertia": fh.inertia_coefficient, "c_drag": fh.drag_coefficient,
        "area": bh.wetted_area, "c_drag_body": bh.drag_coefficient,
        "c_lift_body": bh.lift_coefficient, "c_moment_body": bh.moment_coefficient,
        "k_soft": j.k_soft, "k_stiff": j.k_stiff, "b_joint": j.damping, "rest": j.rest_angle,
        "weight_moment": config.net_panel_mass * config.fluid.gravity
        * config.panel.centroid_chord,
        "period": d.period, "t_recovery": d.recovery_time, "t_power": d.power_time,
        "peak_recovery": d.recovery_peak, "peak_power": d.power_peak, "k_delta": d.k_delta,
        "theta_ref": d.theta_ref, "b_motor": a.damping, "stop_margin": a.stop_margin,
        "k_stop": a.stop_stiffness, "b_stop": a.stop_damping, "servo_kp": a.servo_kp,
        "servo_kd": a.servo_kd,
        "coupling_full": float(o.coupling == "full"),
        "mod_sign": 1.0 if o.modulation_sign == "printed" else -1.0,
        "mod_average": float(o.modulation_error == "cycle-average"),
        "printed_drag": float(o.body_drag == "printed"),
        "soft_sign": 1.0 if o.soft_side == "recovery-trailing" else -1.0,
        "passive": float(PASSIVE_CODES[o.passive_fin]), "stops": float(o.hinge_stops != "none"),
        "mode": float(MODE_CODES[d.mode]), "n_gauss": float(fh.quadrature_points),
    }
    for name, value in values.items():
        P[P_INDEX[name]] = value
    nodes, weights = np.polynomial.legendre.leggauss(fh.quadrature_points)
    P[P_NODES:P_NODES + nodes.size] = 0.5 * (nodes + 1.0)  # on [0, 1]
    P[P_WEIGHTS:P_WEIGHTS + nodes.size] = 0.5 * weights
    return P


def reference_angles(config: Config) -> tuple[float, float]:
    """(theta_L^ref, theta_R^ref) in rad (Eq. 17): -theta_ref and +theta_ref."""
    return -config.drive.theta_ref, config.drive.theta_ref


def initial_state(config: Config) -> np.ndarray:
    """State at t = 0: at rest (but for ``run.initial_surge``), psi = 0, fins at their reference
    angles, panels at their rest angles, at the start of a recovery stroke."""
    y = np.zeros(N_STATE)
    th_l, th_r = reference_angles(config)
    y[I_Q_FIN] = th_l
    y[I_Q_FIN + 3] = th_r
    sign = 1.0 if config.options.soft_side == "recovery-trailing" else -1.0
    for fin in range(2):
        for k in range(2):
            y[I_Q_FIN + 3 * fin + 1 + k] = sign * SOFT_SIGNS[fin, k] * config.joint.rest_angle
    y[I_NU] = config.run.initial_surge
    y[I_MOD:I_MOD + 2] = 0.0
    return y


def initial_discrete(config: Config) -> np.ndarray:
    """Discrete state D: (mean error of the left fin over the last cycle, same for the right
    (rad), time of the next cycle boundary (s))."""
    return np.array([0.0, 0.0, config.drive.period])


def break_times(config: Config) -> np.ndarray:
    """Times (s) where the torque waveform has a kink: every cycle start and power-stroke start.

    Integrators land on them exactly; the cycle-averaged modulation updates at cycle starts.
    """
    d = config.drive
    n = int(math.ceil(config.run.duration / d.period)) + 1
    starts = np.arange(1, n + 1) * d.period
    powers = np.arange(0, n) * d.period + d.recovery_time
    times = np.sort(np.concatenate([starts, powers]))
    return times[(times > 0) & (times <= config.run.duration)]
