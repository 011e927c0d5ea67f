"""The slots of the model's vectors: one table each, and the index constants derived from it.

* :data:`STATE_TABLE` -- the state vector ``y`` (length :data:`N_STATE`) the integrators
  advance, in SI units:

  ====== =================================================================================
  slots  meaning
  ====== =================================================================================
  0-2    q_b = X, Y (m), psi (rad): inertial pose of the body origin (Eq. 15)
  3-8    q_f = theta_L, gamma_L1, gamma_L2, theta_R, gamma_R1, gamma_R2 (rad)
  9-11   v_x, v_y (m/s), omega_z (rad/s): body-frame velocities (Eq. 11)
  12-17  rates of q_f (rad/s)
  18-19  integral over the current stroke cycle of theta_K - theta_K^ref, K = L, R
         (rad s), for the cycle-averaged modulation of Eq. 17
  ====== =================================================================================

  The generalised velocity ``nu = y[I_NU:I_NU + N_NU]`` pairs the body's quasi-velocities
  with the fin rates; the equations of motion are ``M(q) nu' = f(q, nu, t)``, whose rows and
  columns are the ``J_*`` indices (``J_V_X = 0`` ... ``J_GAMMA_R2_DOT = 8``).
* :data:`OUTPUT_TABLE` -- the derived channels ``outputs`` of
  :func:`foldfin.model.engine.evaluate` (length :data:`N_OUT`), ``O_*`` indices.
* :data:`DISCRETE_TABLE` -- the discrete state ``D`` the integrator carries between breaks
  (length :data:`N_DISCRETE`), ``D_*`` indices.
* :data:`GEN_PARAM_NAMES` -- the geometry and inertia vector of the generated code, ``G_*``
  indices for the geometry.

Each slot also says whether a :class:`~foldfin.result.Result` records it (:attr:`Slot.kind`);
:data:`RECORDED` lists the recorded slots in the order a Result stores them, and
:data:`foldfin.result.CHANNELS` is built from it. Every index constant is module-level and
``int``, so numba folds it into the compiled code.
"""

from __future__ import annotations

from dataclasses import dataclass

STANDARD = "standard"
"""A standard channel of :data:`foldfin.result.CHANNELS` (any Result may carry it)."""
DIAGNOSTIC = "diagnostic"
"""Recorded by the simulator with its unit, but not a standard channel."""
INTERNAL = "internal"
"""Integrator state only; never recorded."""
KINDS = (STANDARD, DIAGNOSTIC, INTERNAL)


@dataclass(frozen=True)
class Slot:
    """One named slot of a vector: its ``name``, SI ``unit``, ``meaning`` and ``kind``
    (one of :data:`KINDS`)."""

    name: str
    unit: str
    meaning: str
    kind: str = STANDARD


def _index(table: tuple[Slot, ...]) -> dict[str, int]:
    return {slot.name: i for i, slot in enumerate(table)}


# --- the state vector ---------------------------------------------------------------------
STATE_TABLE: tuple[Slot, ...] = (
    Slot("X", "m", "inertial x position of the body origin"),
    Slot("Y", "m", "inertial y position of the body origin"),
    Slot("psi", "rad", "heading (yaw angle) of the body"),
    Slot("theta_L", "rad", "left hinge angle"),
    Slot("gamma_L1", "rad", "left upper panel angle (1 = above)"),
    Slot("gamma_L2", "rad", "left lower panel angle (2 = below)"),
    Slot("theta_R", "rad", "right hinge angle"),
    Slot("gamma_R1", "rad", "right upper panel angle (1 = above)"),
    Slot("gamma_R2", "rad", "right lower panel angle (2 = below)"),
    Slot("v_x", "m/s", "surge velocity, body frame"),
    Slot("v_y", "m/s", "sway velocity, body frame"),
    Slot("omega_z", "rad/s", "yaw rate"),
    Slot("theta_L_dot", "rad/s", "left hinge angular velocity"),
    Slot("gamma_L1_dot", "rad/s", "left upper panel angular velocity"),
    Slot("gamma_L2_dot", "rad/s", "left lower panel angular velocity"),
    Slot("theta_R_dot", "rad/s", "right hinge angular velocity"),
    Slot("gamma_R1_dot", "rad/s", "right upper panel angular velocity"),
    Slot("gamma_R2_dot", "rad/s", "right lower panel angular velocity"),
    Slot("mod_int_L", "rad s", "integral over the current stroke cycle of theta_L - "
         "theta_L^ref (Eq. 17, cycle-averaged modulation)", INTERNAL),
    Slot("mod_int_R", "rad s", "integral over the current stroke cycle of theta_R - "
         "theta_R^ref (Eq. 17, cycle-averaged modulation)", INTERNAL),
)
"""Slots of the state vector ``y``, in order."""

STATE_NAMES = tuple(slot.name for slot in STATE_TABLE)
STATE_INDEX = _index(STATE_TABLE)
N_STATE = len(STATE_TABLE)

I_X = STATE_INDEX["X"]
I_Y = STATE_INDEX["Y"]
I_PSI = STATE_INDEX["psi"]
I_THETA_L = STATE_INDEX["theta_L"]
I_GAMMA_L1 = STATE_INDEX["gamma_L1"]
I_GAMMA_L2 = STATE_INDEX["gamma_L2"]
I_THETA_R = STATE_INDEX["theta_R"]
I_GAMMA_R1 = STATE_INDEX["gamma_R1"]
I_GAMMA_R2 = STATE_INDEX["gamma_R2"]
I_V_X = STATE_INDEX["v_x"]
I_V_Y = STATE_INDEX["v_y"]
I_OMEGA_Z = STATE_INDEX["omega_z"]
I_THETA_L_DOT = STATE_INDEX["theta_L_dot"]
I_GAMMA_L1_DOT = STATE_INDEX["gamma_L1_dot"]
I_GAMMA_L2_DOT = STATE_INDEX["gamma_L2_dot"]
I_THETA_R_DOT = STATE_INDEX["theta_R_dot"]
I_GAMMA_R1_DOT = STATE_INDEX["gamma_R1_dot"]
I_GAMMA_R2_DOT = STATE_INDEX["gamma_R2_dot"]
I_MOD_INT_L = STATE_INDEX["mod_int_L"]
I_MOD_INT_R = STATE_INDEX["mod_int_R"]

# blocks of the state vector
I_Q_FIN = I_THETA_L
"""First slot of q_f (the fin coordinates)."""
N_Q_FIN = I_V_X - I_Q_FIN
"""Number of fin coordinates (6)."""
FIN_STRIDE = I_THETA_R - I_THETA_L
"""Offset of the right fin's slots from the left fin's (per block)."""
I_NU = I_V_X
"""First slot of nu (the generalised velocities)."""
N_NU = I_MOD_INT_L - I_NU
"""Number of generalised velocities, the size of ``M`` and ``f`` (9)."""
DOT_OFFSET = I_THETA_L_DOT - I_THETA_L
"""Slot of the rate of fin coordinate slot ``i``: ``i + DOT_OFFSET``."""
I_MOD = I_MOD_INT_L
"""First slot of the modulation integrals (left, then right)."""

FIN_COORDS = STATE_NAMES[I_Q_FIN:I_Q_FIN + N_Q_FIN]
"""Names of q_f, Eq. 10 order: fin K = L (index 0) then R (index 1); panel 1 above, 2 below."""

# rows of M nu' = f and entries of nu and nu' (generalised-velocity indices)
NU_NAMES = STATE_NAMES[I_NU:I_NU + N_NU]
NU_INDEX = {name: i for i, name in enumerate(NU_NAMES)}
J_V_X = NU_INDEX["v_x"]
J_V_Y = NU_INDEX["v_y"]
J_OMEGA_Z = NU_INDEX["omega_z"]
J_THETA_L_DOT = NU_INDEX["theta_L_dot"]
J_GAMMA_L1_DOT = NU_INDEX["gamma_L1_dot"]
J_GAMMA_L2_DOT = NU_INDEX["gamma_L2_dot"]
J_THETA_R_DOT = NU_INDEX["theta_R_dot"]
J_GAMMA_R1_DOT = NU_INDEX["gamma_R1_dot"]
J_GAMMA_R2_DOT = NU_INDEX["gamma_R2_dot"]
N_BODY = J_THETA_L_DOT
"""The body's rows of ``M nu' = f`` are ``0 .. N_BODY - 1`` (v_x, v_y, omega_z)."""

# --- the derived output channels of engine.evaluate -----------------------------------------
OUTPUT_TABLE: tuple[Slot, ...] = (
    Slot("tau_L", "N m", "left motor torque (Eq. 17)"),
    Slot("tau_R", "N m", "right motor torque (Eq. 17)"),
    Slot("thrust_L", "N", "left fin thrust T_L (Eq. 13)"),
    Slot("thrust_R", "N", "right fin thrust T_R (Eq. 13)"),
    Slot("thrust_x", "N", "total fin thrust along x_B, F_Tx (A9)"),
    Slot("power_in", "W",
         "motor input power tau_R theta_R_dot + tau_L theta_L_dot (A10 integrand)"),
    Slot("power_out", "W", "useful power F_Tx v_x (A9 integrand)"),
    Slot("power_mech", "W",
         "power delivered to the fluid by the fins' Morison forces, in the water's frame "
         "(A11 integrand)"),
    Slot("drag_power_HL", "W", "Morison drag power of the left hinge base, relative to "
         "the water (never positive)", DIAGNOSTIC),
    Slot("drag_power_L1", "W", "Morison drag power of the left upper panel, relative to "
         "the water (never positive)", DIAGNOSTIC),
    Slot("drag_power_L2", "W", "Morison drag power of the left lower panel, relative to "
         "the water (never positive)", DIAGNOSTIC),
    Slot("drag_power_HR", "W", "Morison drag power of the right hinge base, relative to "
         "the water (never positive)", DIAGNOSTIC),
    Slot("drag_power_R1", "W", "Morison drag power of the right upper panel, relative to "
         "the water (never positive)", DIAGNOSTIC),
    Slot("drag_power_R2", "W", "Morison drag power of the right lower panel, relative to "
         "the water (never positive)", DIAGNOSTIC),
    Slot("drag_power_body", "W", "drag, lift and yaw-moment power of the body, relative to "
         "the water (Eqs. 12, 14)", DIAGNOSTIC),
)
"""Slots of the ``outputs`` vector of :func:`foldfin.model.engine.evaluate`, in order."""

OUTPUT_NAMES = tuple(slot.name for slot in OUTPUT_TABLE)
OUTPUT_INDEX = _index(OUTPUT_TABLE)
N_OUT = len(OUTPUT_TABLE)

O_TAU_L = OUTPUT_INDEX["tau_L"]
O_TAU_R = OUTPUT_INDEX["tau_R"]
O_THRUST_L = OUTPUT_INDEX["thrust_L"]
O_THRUST_R = OUTPUT_INDEX["thrust_R"]
O_THRUST_X = OUTPUT_INDEX["thrust_x"]
O_POWER_IN = OUTPUT_INDEX["power_in"]
O_POWER_OUT = OUTPUT_INDEX["power_out"]
O_POWER_MECH = OUTPUT_INDEX["power_mech"]
O_DRAG_POWER_HL = OUTPUT_INDEX["drag_power_HL"]
O_DRAG_POWER_L1 = OUTPUT_INDEX["drag_power_L1"]
O_DRAG_POWER_L2 = OUTPUT_INDEX["drag_power_L2"]
O_DRAG_POWER_HR = OUTPUT_INDEX["drag_power_HR"]
O_DRAG_POWER_R1 = OUTPUT_INDEX["drag_power_R1"]
O_DRAG_POWER_R2 = OUTPUT_INDEX["drag_power_R2"]
O_DRAG_POWER_BODY = OUTPUT_INDEX["drag_power_body"]

# --- the discrete state carried by the integrator -------------------------------------------
DISCRETE_TABLE: tuple[Slot, ...] = (
    Slot("err_L", "rad", "mean theta_L - theta_L^ref over the last finished stroke cycle",
         INTERNAL),
    Slot("err_R", "rad", "mean theta_R - theta_R^ref over the last finished stroke cycle",
         INTERNAL),
    Slot("next_cycle", "s", "time of the next cycle boundary", INTERNAL),
)
"""Slots of the discrete state ``D`` (updated by :func:`foldfin.model.engine.on_break`)."""

DISCRETE_NAMES = tuple(slot.name for slot in DISCRETE_TABLE)
DISCRETE_INDEX = _index(DISCRETE_TABLE)
N_DISCRETE = len(DISCRETE_TABLE)
D_ERR_L = DISCRETE_INDEX["err_L"]
D_ERR_R = DISCRETE_INDEX["err_R"]
D_NEXT_CYCLE = DISCRETE_INDEX["next_cycle"]

# --- the actuation a controller sets, logged by closed-loop runs ---------------------------
ACTUATION_TABLE: tuple[Slot, ...] = (
    Slot("amplitude_L", "1", "scale a_L of the left fin's Eq. 17 torque in effect", DIAGNOSTIC),
    Slot("amplitude_R", "1", "scale a_R of the right fin's Eq. 17 torque in effect",
         DIAGNOSTIC),
    Slot("eps_T_L", "1", "left fin's stroke-time ratio T_r / T_p in effect", DIAGNOSTIC),
    Slot("eps_T_R", "1", "right fin's stroke-time ratio T_r / T_p in effect", DIAGNOSTIC),
    Slot("eps_P_L", "1", "left fin's peak-torque ratio P_p / P_r in effect", DIAGNOSTIC),
    Slot("eps_P_R", "1", "right fin's peak-torque ratio P_p / P_r in effect", DIAGNOSTIC),
    Slot("frequency", "Hz", "stroke frequency in effect", DIAGNOSTIC),
    Slot("mode", "code", "mode in effect: 0 straight, 1 turn-left, 2 turn-right "
         "(MODE_* codes of foldfin.model.packing)", DIAGNOSTIC),
)
"""The drive a controller sets (:class:`foldfin.model.command.Actuation`), as recorded by a
closed-loop run (:mod:`foldfin.control`) after the state and output channels: the values in
effect at each sample. Open-loop runs do not record them (they are the configuration's)."""

ACTUATION_NAMES = tuple(slot.name for slot in ACTUATION_TABLE)

# --- what a Result records, in its storage order --------------------------------------------
RECORDED: tuple[Slot, ...] = (STATE_TABLE[I_X:I_Q_FIN] + STATE_TABLE[I_NU:I_THETA_L_DOT]
                              + STATE_TABLE[I_Q_FIN:I_NU] + STATE_TABLE[I_THETA_L_DOT:I_MOD]
                              + OUTPUT_TABLE)
"""The recorded (non-internal) state and output slots in Result storage order: the body's pose
and velocities, the fin coordinates, their rates, then the outputs."""

UNITS = {slot.name: slot.unit for slot in STATE_TABLE + OUTPUT_TABLE + ACTUATION_TABLE}
"""SI unit of every state, output and actuation slot, by name."""

# --- the generated code's parameter vector --------------------------------------------------
PART_NAMES = ("HL", "L1", "L2", "HR", "R1", "R2")
"""The six rigid parts of the fins: hinge base and two panels of each fin."""

GEOMETRY_NAMES = ("a1", "b1", "L0", "L", "ds", "dp", "bH", "mH", "mF", "cL", "cd", "cH")
"""Geometry and mass parameters of the generated code (m, kg); cH = hinge centroid radius."""

INERTIA_NAMES = tuple(f"I{part}_{ij}" for part in PART_NAMES
                      for ij in ("xx", "yy", "zz", "xy", "xz", "yz"))
"""Centroidal inertia tensors of the parts in their own A4 frames (kg m^2)."""

GEN_PARAM_NAMES = GEOMETRY_NAMES + INERTIA_NAMES
GEN_INDEX = {name: i for i, name in enumerate(GEN_PARAM_NAMES)}
N_GEN = len(GEN_PARAM_NAMES)

G_A1 = GEN_INDEX["a1"]
"""x_B of the hinge shafts, m."""
G_B1 = GEN_INDEX["b1"]
"""|y_B| of the hinge shafts (left fin at +b1), m."""
G_L0 = GEN_INDEX["L0"]
"""Root offset of the panels along the hinge base, m."""
G_L = GEN_INDEX["L"]
"""Panel span, m."""
G_DS = GEN_INDEX["ds"]
"""Panel root chord, m."""
G_DP = GEN_INDEX["dp"]
"""Panel tip chord, m."""
G_BH = GEN_INDEX["bH"]
"""Hinge base width, m."""
G_MH = GEN_INDEX["mH"]
"""Hinge base mass, kg."""
G_MF = GEN_INDEX["mF"]
"""Panel mass, kg."""
G_CL = GEN_INDEX["cL"]
"""Span coordinate of the panel centroid, m."""
G_CD = GEN_INDEX["cd"]
"""Chord coordinate of the panel centroid, m."""
G_CH = GEN_INDEX["cH"]
"""Radius of the hinge base centroid, m."""

# --- the six-degree-of-freedom robot (body3d.dynamics = "six-dof") --------------------------
SPATIAL_STATE_TABLE: tuple[Slot, ...] = (
    Slot("X", "m", "inertial x position of the body origin"),
    Slot("Y", "m", "inertial y position of the body origin"),
    Slot("Z", "m", "inertial height of the body origin (0 at the tank's surface, z up)"),
    Slot("q_w", "1", "attitude quaternion, scalar part (body to inertial)"),
    Slot("q_x", "1", "attitude quaternion, x_B part"),
    Slot("q_y", "1", "attitude quaternion, y_B part"),
    Slot("q_z", "1", "attitude quaternion, z_B part"),
    *STATE_TABLE[I_Q_FIN:I_NU],
    Slot("v_x", "m/s", "surge velocity u, body frame"),
    Slot("v_y", "m/s", "sway velocity v, body frame"),
    Slot("v_z", "m/s", "heave velocity w, body frame"),
    Slot("omega_x", "rad/s", "roll rate p, body frame"),
    Slot("omega_y", "rad/s", "pitch rate q, body frame"),
    Slot("omega_z", "rad/s", "yaw rate r, body frame"),
    *STATE_TABLE[I_THETA_L_DOT:I_MOD],
    *STATE_TABLE[I_MOD:],
    Slot("x_s", "m", "slider position along x_B from its centre (the centre-variation "
         "mechanism)"),
    Slot("beta_L", "rad", "directional angle of the left fin's shaft, about y_B"),
    Slot("beta_R", "rad", "directional angle of the right fin's shaft, about y_B"),
)
"""Slots of the state vector of the six-degree-of-freedom robot (docs/model.md, "Six degrees
of freedom: the fins"), in order: the pose (position, quaternion), the fin coordinates, the
generalised velocities (the body's six, then the fins' six), the modulation integrals, and the
prescribed coordinates (the slider and the directional angles, moved by their servos)."""

SPATIAL_STATE_INDEX = _index(SPATIAL_STATE_TABLE)
N_SPATIAL_STATE = len(SPATIAL_STATE_TABLE)
K_X = SPATIAL_STATE_INDEX["X"]
K_Z = SPATIAL_STATE_INDEX["Z"]
K_QUATERNION = SPATIAL_STATE_INDEX["q_w"]
K_Q_FIN = SPATIAL_STATE_INDEX["theta_L"]
K_NU = SPATIAL_STATE_INDEX["v_x"]
N_SPATIAL_NU = SPATIAL_STATE_INDEX["mod_int_L"] - K_NU
"""Generalised velocities of the robot, the size of its ``M`` and ``f`` (12)."""
N_SPATIAL_BODY = 6
"""The body's rows of the robot's ``M nu' = f`` (u, v, w, p, q, r)."""
K_FIN_RATES = K_NU + N_SPATIAL_BODY
K_MOD = SPATIAL_STATE_INDEX["mod_int_L"]
K_SLIDER = SPATIAL_STATE_INDEX["x_s"]
K_BETA_L = SPATIAL_STATE_INDEX["beta_L"]
K_BETA_R = SPATIAL_STATE_INDEX["beta_R"]
SPATIAL_NU_NAMES = tuple(s.name for s in SPATIAL_STATE_TABLE[K_NU:K_NU + N_SPATIAL_NU])

SPATIAL_OUTPUT_TABLE: tuple[Slot, ...] = OUTPUT_TABLE + (
    Slot("thrust_z", "N", "total fin force normal to the hinges along z_B (the stroke's "
         "vertical share; zero for untilted, up-down symmetric fins)"),
    Slot("roll", "rad", "roll angle phi (zyx Euler angles of the quaternion)"),
    Slot("pitch", "rad", "pitch angle theta (zyx; positive puts the nose down)"),
    Slot("depth", "m", "depth of the body origin below the tank's surface, -Z"),
)
"""Slots of the outputs of the six-degree-of-freedom robot: the planar ones, then its own."""
SPATIAL_OUTPUT_INDEX = _index(SPATIAL_OUTPUT_TABLE)
N_SPATIAL_OUT = len(SPATIAL_OUTPUT_TABLE)

SPATIAL_UNITS = {slot.name: slot.unit for slot in SPATIAL_STATE_TABLE + SPATIAL_OUTPUT_TABLE}
"""SI unit of every slot of the six-degree-of-freedom robot, by name."""
