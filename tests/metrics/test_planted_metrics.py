"""The peak torque is the largest magnitude of either motor's torque, seen on torques whose
largest signed value is not their largest magnitude (a fin pushing harder one way)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.config.params import Config
from foldfin.metrics import analyse
from foldfin.result import Result

FS = 200.0
"""Sample rate of the hand-built record, Hz."""


def _record(config, tau_l, tau_r, duration=20.0):
    """A steady straight swim sampled at ``FS`` with the torques ``tau_l(t)``, ``tau_r(t)``."""
    t = np.arange(round(duration * FS) + 1) / FS
    w = 2 * math.pi * config.drive.frequency
    n = t.size
    channels = {name: np.zeros(n) for name in ("Y", "psi", "omega_z", "v_y")}
    channels["v_x"] = np.full(n, 0.2)
    channels["X"] = np.cumsum(channels["v_x"]) / FS
    channels["theta_R"] = math.pi / 2 + math.radians(75.0) * np.sin(w * t)
    channels["theta_L"] = -math.pi / 2 + math.radians(40.0) * np.sin(w * t)
    for name in ("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2"):
        channels[name] = 0.3 * np.sin(w * t)
    channels["tau_L"], channels["tau_R"] = tau_l(t), tau_r(t)
    channels["power_in"] = np.full(n, 0.08)
    channels["power_out"] = np.full(n, 0.01)
    channels["power_mech"] = np.full(n, 0.012)
    return Result(t, channels, config=config)


def test_the_peak_torque_is_the_largest_magnitude_not_the_largest_signed_value():
    config = Config()
    w = 2 * math.pi * config.drive.frequency
    # left: between -0.05 and +0.01 N m; right: between -0.02 and +0.02 N m. The largest
    # magnitude is the left's 0.05 N m, the largest signed value the right's 0.02
    m = analyse(_record(config, lambda t: -0.02 - 0.03 * np.cos(w * t),
                        lambda t: 0.02 * np.sin(w * t)))
    assert m.status == "ok", m.message
    # a sampled extremum of a sinusoid of amplitude a is within a (w h)^2 / 8 of the true one
    bound = 0.03 * (w / FS) ** 2 / 8
    assert m.peak_torque_n_m == pytest.approx(0.05, abs=bound)
    # and mirrored: the sign of the torque does not matter
    m = analyse(_record(config, lambda t: 0.02 + 0.03 * np.cos(w * t),
                        lambda t: 0.02 * np.sin(w * t)))
    assert m.peak_torque_n_m == pytest.approx(0.05, abs=bound)
