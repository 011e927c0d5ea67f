"""The energy balance of a bending-panel run with the fluid off, for the engine's tests.

With no fluid, the kinetic energy ``nu^T M nu / 2`` plus the rubber joints' and the bending
springs' energy changes by the motors' work (``power_in``) less what the joint, actuator and
bending dampers dissipate (``rates^T B rates`` per panel, ``B`` the loss factor's modal
dampers): :func:`balance` evaluates each along a run's samples (trapezoid rule).
"""

from __future__ import annotations

import numpy as np

from foldfin.config import get_config
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.packing import F_B, F_K, n_nu, pack_flexible
from foldfin.model.kernels.joints import joint_energy
from foldfin.model.layout import N_STATE
from foldfin.model.packing import P_K_SOFT, P_K_STIFF, P_REST_ANGLE, P_SOFT_SIGN, SOFT_SIGNS
from foldfin.model.scenario import initial_discrete
from foldfin.simulation import state_table

FLUID_OFF = {"options.coupling": "full", "fin_hydro.inertia_coefficient": 0.0,
             "fin_hydro.drag_coefficient": 0.0, "body_hydro.added_mass_x": 0.0,
             "body_hydro.added_mass_y": 0.0, "body_hydro.added_inertia_z": 0.0,
             "body_hydro.drag_coefficient": 0.0, "body_hydro.lift_coefficient": 0.0,
             "body_hydro.moment_coefficient": 0.0, "fluid.density": 1220.0}
"""Overrides that switch every fluid force off: no added mass, no drag, no lift; the water's
density set to the TPU panel's (1220 kg/m^3), so that no net weight acts either."""


def fluid_off(**overrides):
    """The literal preset with TPU bending panels and the fluid off (:data:`FLUID_OFF`),
    integrated at rtol 1e-10 (the integration error far below the balance's) and sampled at
    400 Hz, with ``overrides`` (dotted names) on top."""
    return get_config("literal").with_overrides({
        "panel.material": "TPU", **FLUID_OFF, "solver.rtol": 1e-10, "solver.atol": 1e-12,
        "run.sample_rate": 400.0, **overrides})


def integral(t, x):
    """The running trapezoid integral of the samples ``x`` over the times ``t``."""
    return np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (x[1:] + x[:-1]))])


def balance(config, result):
    """(energy, work, dissipated, bending) along the run ``result`` of ``config`` (J): the
    stored energy at each sample, the motors' work and the dampers' dissipation since t = 0,
    and the bending dampers' share of that dissipation."""
    PF, D = pack_flexible(config), initial_discrete(config)
    size = n_nu(config)
    W = fe.new_work(size)
    names = [slot.name for slot in state_table(config)]
    Y = np.column_stack([result[name] if name in result.channels else
                         np.zeros(result.time.size) for name in names])
    nb = config.panel.segments - 1
    k = PF[F_K:F_K + nb]
    B = PF[F_B:F_B + nb * nb].reshape(nb, nb)  # the modal dampers the engine uses, row by row
    energy = np.zeros(result.time.size)
    joints = np.zeros(result.time.size)  # the joint and actuator dampers' power, W
    bending = np.zeros(result.time.size)  # the bending dampers' power, W
    M, f = np.zeros((size, size)), np.zeros(size)
    for i, y in enumerate(Y):
        fe.terms(result.time[i], y, PF, D, W, M, f)
        nu = np.concatenate([y[9:18], y[N_STATE + 4 * nb:]])
        springs = sum(joint_energy(y[4 + 3 * fin + kk], PF[P_SOFT_SIGN] * SOFT_SIGNS[fin, kk],
                                   PF[P_K_SOFT], PF[P_K_STIFF], PF[P_REST_ANGLE])
                      for fin in range(2) for kk in range(2))
        stored = 0.5 * np.sum(k * y[N_STATE:N_STATE + 4 * nb].reshape(4, nb) ** 2)
        energy[i] = 0.5 * nu @ M @ nu + springs + stored
        rates = y[N_STATE + 4 * nb:].reshape(4, nb)
        joints[i] = (config.joint.damping * np.sum(y[[13, 14, 16, 17]] ** 2)
                     + config.actuator.damping * (y[12] ** 2 + y[15] ** 2))
        bending[i] = np.einsum("pi,ij,pj->", rates, B, rates)
    t = result.time
    return (energy, integral(t, result["power_in"]), integral(t, joints + bending),
            integral(t, bending))
