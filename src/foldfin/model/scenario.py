"""The scenario of a run: its initial state, the drive's break times and the sampling.

* :func:`initial_state`, :func:`initial_discrete` -- the state ``y`` and discrete state ``D``
  at t = 0 (slots of :mod:`foldfin.model.layout`);
* :func:`break_times` -- where the torque waveform kinks (the integrators land on them);
* :func:`sample_times`, :func:`check_duration`, :data:`MIN_CYCLES` -- the output time axis
  and the shortest admissible run;
* :func:`reference_angles` -- the hinge reference angles of Eq. 17.
"""

from __future__ import annotations

import math

import numpy as np

from foldfin.config.params import Config
from foldfin.model.layout import (
    D_ERR_L,
    D_ERR_R,
    D_NEXT_CYCLE,
    FIN_STRIDE,
    I_GAMMA_L1,
    I_MOD_INT_L,
    I_MOD_INT_R,
    I_THETA_L,
    I_THETA_R,
    I_V_X,
    N_DISCRETE,
    N_STATE,
)
from foldfin.model.packing import SOFT_SIDE_SIGNS, SOFT_SIGNS

MIN_CYCLES = 4
"""A run must cover at least this many stroke cycles to reach and measure a steady cycle."""

SAMPLE_COUNT_SLACK = 1e-9
"""Added to ``duration * sample_rate`` before flooring, so that a duration that is a whole
number of sample intervals up to round-off keeps its last sample (dimensionless)."""


def reference_angles(config: Config) -> tuple[float, float]:
    """(theta_L^ref, theta_R^ref) in rad (Eq. 17): -theta_ref and +theta_ref."""
    return -config.drive.theta_ref, config.drive.theta_ref


def initial_state(config: Config) -> np.ndarray:
    """State at t = 0 (``layout.N_STATE``, SI units): at rest (but for ``run.initial_surge``,
    m/s), psi = 0, fins at their reference angles, panels at their rest angles, at the start of
    a recovery stroke."""
    y = np.zeros(N_STATE)
    th_l, th_r = reference_angles(config)
    y[I_THETA_L] = th_l
    y[I_THETA_R] = th_r
    sign = SOFT_SIDE_SIGNS[config.options.soft_side]
    for fin in range(2):
        for k in range(2):
            y[I_GAMMA_L1 + FIN_STRIDE * fin + k] = (sign * SOFT_SIGNS[fin, k]
                                                    * config.joint.rest_angle)
    y[I_V_X] = config.run.initial_surge
    y[I_MOD_INT_L] = 0.0
    y[I_MOD_INT_R] = 0.0
    return y


def initial_discrete(config: Config) -> np.ndarray:
    """Discrete state D at t = 0 (``layout.DISCRETE_TABLE``): no direction error over a
    previous cycle (rad), the first cycle boundary at one period (s)."""
    D = np.zeros(N_DISCRETE)
    D[D_ERR_L] = 0.0
    D[D_ERR_R] = 0.0
    D[D_NEXT_CYCLE] = config.drive.period
    return D


def break_times(config: Config) -> np.ndarray:
    """Times (s) where the torque waveform has a kink: every cycle start and power-stroke start,
    in (0, run.duration].

    Integrators land on them exactly; the cycle-averaged modulation updates at cycle starts.
    """
    d = config.drive
    n = int(math.ceil(config.run.duration / d.period)) + 1
    starts = np.arange(1, n + 1) * d.period
    powers = np.arange(0, n) * d.period + d.recovery_time
    times = np.sort(np.concatenate([starts, powers]))
    return times[(times > 0) & (times <= config.run.duration)]


def sample_times(config: Config) -> np.ndarray:
    """Output times 0, 1/sample_rate, ... up to ``run.duration`` (s)."""
    n = int(math.floor(config.run.duration * config.run.sample_rate + SAMPLE_COUNT_SLACK)) + 1
    return np.arange(n) / config.run.sample_rate


def check_duration(config: Config) -> None:
    """Raise ValueError when ``run.duration`` (s) cannot reach and measure a steady cycle."""
    need = MIN_CYCLES * config.drive.period
    if config.run.duration < need:
        raise ValueError(
            f"run.duration: {config.run.duration!r} s is too short to reach a steady cycle at "
            f"{config.drive.frequency!r} Hz: at least {MIN_CYCLES} stroke cycles "
            f"({need:.3g} s) are needed")
