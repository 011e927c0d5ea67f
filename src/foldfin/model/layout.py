"""Index layout of the state vector and of the geometry parameter vector.

State (length ``N_STATE``), all in SI units:

====== ===================================================================
index  meaning
====== ===================================================================
0-2    q_b = X, Y (m), psi (rad): inertial pose of the body origin (Eq. 15)
3-8    q_f = theta_L, gamma_L1, gamma_L2, theta_R, gamma_R1, gamma_R2 (rad)
9-11   v_x, v_y (m/s), omega_z (rad/s): body-frame velocities (Eq. 11)
12-17  rates of q_f (rad/s)
18-19  integral over the current stroke cycle of theta_K - theta_K^ref, K = L, R
       (rad s), for the cycle-averaged modulation of Eq. 17
====== ===================================================================

The generalised velocity ``nu = state[9:18]`` pairs the body's quasi-velocities with the fin
rates; the equations of motion are ``M(q) nu' = f(q, nu, t)``.
"""

from __future__ import annotations

N_Q = 9
N_NU = 9
N_STATE = 20
I_X, I_Y, I_PSI = 0, 1, 2
I_Q_FIN = 3
I_NU = 9
I_MOD = 18

FIN_COORDS = ("theta_L", "gamma_L1", "gamma_L2", "theta_R", "gamma_R1", "gamma_R2")
"""Names of q_f, Eq. 10 order: fin K = L (index 0) then R (index 1); panel 1 above, 2 below."""

STATE_NAMES = ("X", "Y", "psi", *FIN_COORDS, "v_x", "v_y", "omega_z",
               *(f"{c}_dot" for c in FIN_COORDS), "mod_int_L", "mod_int_R")

PART_NAMES = ("HL", "L1", "L2", "HR", "R1", "R2")
"""The six rigid parts of the fins: hinge base and two panels of each fin."""

GEOMETRY_NAMES = ("a1", "b1", "L0", "L", "ds", "dp", "bH", "mH", "mF", "cL", "cd", "cH")
"""Geometry and mass parameters of the generated code (m, kg); cH = hinge centroid radius."""

INERTIA_NAMES = tuple(f"I{part}_{ij}" for part in PART_NAMES
                      for ij in ("xx", "yy", "zz", "xy", "xz", "yz"))
"""Centroidal inertia tensors of the parts in their own A4 frames (kg m^2)."""

GEN_PARAM_NAMES = GEOMETRY_NAMES + INERTIA_NAMES
N_GEN = len(GEN_PARAM_NAMES)
