"""The motors' input power (A10) of a real run: tau_R theta_R_dot + tau_L theta_L_dot at every
sample, and positive on average (the motors do work on the water), so that its sign is held
by a test of the power itself."""

from __future__ import annotations

import numpy as np

from foldfin import simulate
from foldfin.config.presets import get_config


def test_the_input_power_is_the_motors_torque_times_the_hinge_rate_and_positive():
    config = get_config("paper", "T2").with_overrides({"run.duration": 6.0})
    r = simulate(config)
    power = r["power_in"]
    expected = r["tau_R"] * r["theta_R_dot"] + r["tau_L"] * r["theta_L_dot"]
    # the same two products and one sum of the same doubles; the tolerance allows only
    # their rounding (a few ulp of the largest term)
    scale = np.max(np.abs(r["tau_R"] * r["theta_R_dot"])) + np.max(
        np.abs(r["tau_L"] * r["theta_L_dot"]))
    np.testing.assert_allclose(power, expected, rtol=0, atol=4e-16 * scale)
    # over the last whole stroke the motors put energy into the fins and the water: the
    # mean input power of T2 is about 0.08 W, a sign error would give about -0.08 W
    period = config.drive.period
    last = r.time >= r.time[-1] - period
    assert np.mean(power[last]) > 0.02
