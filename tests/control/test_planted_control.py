"""The control period and the declared ``apply`` change what the controllers and the run loop
do: values that tell right from wrong (a period other than 1 or 0.1, a change mid-stroke)."""

from __future__ import annotations

import math

import pytest

from foldfin.config.presets import get_config
from foldfin.control import ALOS, HeadingPID, Observation, Plant, closed_loop
from foldfin.control.controllers import Controller
from foldfin.model.command import Actuation

# Tolerances: rel 1e-12 to 1e-15 allow only the rounding of the few floating-point
# operations between the inputs and the value (a few ulp); each planted bug moves the
# value by 10 % or more.
CONFIG = get_config("paper", "T2")
PERIOD = 0.25
"""A control period (s) that is neither 1 nor the default 0.1."""


def obs(t=0.0, x=0.0, y=0.0, psi=0.0):
    return Observation(t, x, y, psi, 0.1, 0.0, 0.0)


def test_the_heading_integral_accumulates_error_times_the_control_period():
    # kp = kd = 0: the command is ki times the integral alone, e = 0.2 rad at each call
    pid = HeadingPID(CONFIG, {"kp": 0.0, "ki": 0.5, "kd": 0.0}, control_period=PERIOD,
                     schedule=[(0.0, 0.2)])
    pid(0.0, obs())
    assert pid.state.integral == pytest.approx(0.2 * PERIOD, rel=1e-15)
    pid(PERIOD, obs(PERIOD))
    assert pid.state.integral == pytest.approx(2 * 0.2 * PERIOD, rel=1e-15)
    # the second command used the first period's integral: u = ki * 0.2 * PERIOD
    assert pid.state.command == pytest.approx(0.5 * 0.2 * PERIOD, rel=1e-15)


def test_the_line_of_sight_adaptation_integrates_over_the_control_period():
    gains = {"adaptation": 0.5, "lookahead": 0.4}
    alos = ALOS(CONFIG, gains, control_period=PERIOD, waypoints=[(10.0, 0.0)])
    e = 0.3  # the robot 0.3 m left of the x axis, the segment's line
    alos(0.0, obs(x=1.0, y=e))
    assert alos.state.cross_track == pytest.approx(e, rel=1e-15)
    rate = 0.5 * 0.4 * e / math.sqrt(0.4 ** 2 + e ** 2)  # beta_hat' of Fossen's ALOS, 1/s
    assert alos.state.beta_hat == pytest.approx(PERIOD * rate, rel=1e-12)


class _StepAt(Controller):
    """Full amplitudes until ``t_change`` s, then the left fin at half, applied at the next
    stroke."""

    name = "step-at"

    def __init__(self, config, t_change):
        self.base = Actuation.of(config)
        self.gains = {}
        self.control_period = 0.1
        self.apply = "stroke"
        self.t_change = t_change
        self.reset()

    def initial_state(self):
        return None

    def __call__(self, t, observation):
        if t < self.t_change - 1e-9:
            return self.base
        return self.base.replace(amplitude_l=0.5)


def test_the_run_loop_holds_a_stroke_command_until_the_next_stroke():
    period = CONFIG.drive.period  # 1/0.75 s: the change at 0.3 s waits until 1.333 s
    assert period > 0.6  # so that the first run ends before the next stroke
    plant = Plant(CONFIG)
    closed_loop(plant, _StepAt(CONFIG, 0.3), 0.6)
    assert plant.actuation.amplitude_l == 1.0  # still the old stroke's
    assert plant.pending is not None and plant.pending.amplitude_l == 0.5
    plant = Plant(CONFIG)
    closed_loop(plant, _StepAt(CONFIG, 0.3), period + 0.2)
    assert plant.actuation.amplitude_l == 0.5  # the next stroke took it
