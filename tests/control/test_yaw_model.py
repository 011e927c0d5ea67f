"""The Nomoto yaw model's fit and the loop margins, against analytic answers."""

import math

import numpy as np
import pytest

from foldfin.control.yaw_model import (
    NomotoModel,
    fit_nomoto,
    heading_loop,
    margins,
    stroke_averaged_rate,
)


def test_fit_recovers_gain_and_time_constant_of_a_first_order_step():
    truth = NomotoModel(gain=0.42, time_constant=1.7, delay=0.4)
    t = np.linspace(0.0, 12.0, 601)
    fitted = fit_nomoto(t, truth.step(t, 0.5), 0.5, 0.4)
    # noiseless samples of the model itself: the least squares hit it to the solver's
    # tolerance (1e-14 on the cost), far inside 1e-8 relative
    assert fitted.gain == pytest.approx(0.42, rel=1e-8)
    assert fitted.time_constant == pytest.approx(1.7, rel=1e-8)


def test_fit_of_a_slower_response_is_slower():
    t = np.linspace(0.0, 12.0, 601)
    fast = fit_nomoto(t, NomotoModel(0.3, 1.0, 0.0).step(t, 1.0), 1.0, 0.0)
    slow = fit_nomoto(t, NomotoModel(0.3, 3.0, 0.0).step(t, 1.0), 1.0, 0.0)
    assert slow.time_constant > 2.5 * fast.time_constant


def test_margins_of_an_integrator_with_delay():
    # L = k e^(-s tau) / s: |L| = 1 at w = k, phase -90 deg - w tau; -180 deg at
    # w = pi / (2 tau), where |L| = 2 k tau / pi
    k, tau = 0.8, 0.3
    m = margins(lambda w: k * np.exp(-1j * w * tau) / (1j * w))
    # Brent's method to 1e-13 relative on a smooth function: 1e-9 leaves room for the log
    assert m.crossover == pytest.approx(k, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(90.0 - math.degrees(k * tau), rel=1e-9)
    assert m.phase_crossover == pytest.approx(math.pi / (2 * tau), rel=1e-9)
    assert m.gain_margin == pytest.approx(math.pi / (2 * k * tau), rel=1e-9)


def test_heading_loop_reduces_to_the_integrator_with_delay():
    # kp only, T -> 0 and a hold that is nearly none: L -> kp K e^(-s tau) / s
    model = NomotoModel(gain=2.0, time_constant=1e-9, delay=0.25)
    loop = heading_loop(model, {"kp": 0.5, "ki": 0.0, "kd": 0.0}, 1e-9)
    m = margins(loop)
    # T and h of 1e-9 s shift the phase at w ~ 1 rad/s by ~1e-9 rad
    assert m.crossover == pytest.approx(1.0, rel=1e-6)
    assert m.phase_margin_deg == pytest.approx(90.0 - math.degrees(0.25), rel=1e-6)


def test_a_longer_control_period_costs_phase():
    model = NomotoModel(gain=0.5, time_constant=1.2, delay=0.33)
    gains = {"kp": 0.7, "ki": 0.0, "kd": 0.3}
    short = margins(heading_loop(model, gains, 0.05))
    long = margins(heading_loop(model, gains, 0.5))
    assert long.phase_margin_deg < short.phase_margin_deg - 1.0


def test_stroke_average_removes_a_ripple_of_the_stroke_period():
    t = np.linspace(0.0, 10.0, 2001)
    psi = 0.2 * t + 0.05 * np.sin(2 * math.pi * t / 1.25)
    tc, r = stroke_averaged_rate(t, psi, 1.25)
    # the ripple averages out exactly over a whole period; linear interpolation between
    # samples 5 ms apart leaves ~1e-4 of the ripple's 0.25 rad/s amplitude
    assert np.max(np.abs(r - 0.2)) < 1e-3
    assert tc[0] >= 0.625 and tc[-1] <= 10.0 - 0.625


def test_model_refuses_a_non_positive_time_constant():
    with pytest.raises(ValueError, match="time_constant: expected a number > 0"):
        NomotoModel(1.0, 0.0, 0.1)


def test_fit_finds_the_dead_time_when_not_given():
    truth = NomotoModel(gain=0.6, time_constant=0.8, delay=0.45)
    t = np.linspace(0.0, 10.0, 1001)
    fitted = fit_nomoto(t, truth.step(t, 0.3), 0.3, max_delay=1.0)
    # the bounded search stops within 1e-6 s of the delay (xatol); K and T follow it
    assert fitted.delay == pytest.approx(0.45, abs=1e-4)
    assert fitted.gain == pytest.approx(0.6, rel=1e-3)
    assert fitted.time_constant == pytest.approx(0.8, rel=1e-3)
