"""The scalar force kernels against the paper's formulas."""

import math

import numpy as np
import pytest

from foldfin.config.params import Drive
from foldfin.model.kernels.actuation import hinge_stop_torque, modulated_torque, stroke_torque
from foldfin.model.kernels.body_hydro import body_fluid_forces
from foldfin.model.kernels.joints import (
    buoyancy_energy,
    buoyancy_torque,
    joint_energy,
    joint_torque,
)


def test_stroke_waveform_eq16():
    d = Drive(frequency=0.75, eps_t=2.0, eps_p=3.0)
    args = (d.period, d.recovery_time, d.power_time, d.recovery_peak, d.power_peak)
    assert d.recovery_time / d.power_time == pytest.approx(2.0)
    assert (d.power_peak + d.recovery_peak) / 2 == pytest.approx(d.mean_amplitude)
    assert stroke_torque(0.0, *args) == 0.0
    assert stroke_torque(d.recovery_time / 2, *args) == pytest.approx(d.recovery_peak)
    assert stroke_torque(d.recovery_time + d.power_time / 2, *args) == pytest.approx(
        -d.power_peak)
    t = np.linspace(0, 3 * d.period, 301)
    tau = np.array([stroke_torque(x, *args) for x in t])
    phase = np.mod(t, d.period)
    assert np.all(tau[phase < d.recovery_time - 1e-12] >= 0)  # recovery: positive torque
    assert np.all(tau[phase > d.recovery_time + 1e-12] <= 0)
    # periodic: N = floor(t / T_w)
    assert stroke_torque(0.3 + 2 * d.period, *args) == pytest.approx(stroke_torque(0.3, *args))


@pytest.mark.parametrize("tau", [0.01, -0.02])
def test_modulation_stabilising_sign_reduces_torque_along_the_drift(tau):
    """Right fin drifted forward (error > 0): the stabilising reading weakens forward (tau>0)
    torque and strengthens backward torque; 10 deg of error changes it by 8.4 % (Sec. 4.3)."""
    err = math.radians(10.0)
    stab = modulated_torque(tau, err, 0.48, -1.0, 1.0)
    printed = modulated_torque(tau, err, 0.48, 1.0, 1.0)
    assert stab == pytest.approx(tau * (1 - 0.48 * err * np.sign(tau)))
    assert abs(stab / tau - 1) == pytest.approx(0.0838, abs=1e-4)
    assert (stab - tau) * err < 0  # pushes the fin back against the drift
    assert (printed - tau) * err > 0
    # the left fin is the mirror image: tau_L = -tau_R for mirrored errors
    assert modulated_torque(tau, -err, 0.48, -1.0, -1.0) == pytest.approx(-stab)


def test_joint_is_soft_on_its_fold_side_and_continuous():
    kf, kb = 3e-4, 8e-3
    for sign in (1.0, -1.0):
        eps = 1e-3
        soft = joint_torque(sign * (0.1 + eps), 0.0, sign, kf, kb, 0.0, 0.1)
        stiff = joint_torque(sign * (0.1 - eps), 0.0, sign, kf, kb, 0.0, 0.1)
        assert soft == pytest.approx(-sign * kf * eps)
        assert stiff == pytest.approx(sign * kb * eps)
        # torque = -dE/dgamma (central difference, error O(h^2 k) away from the kink)
        g, h = sign * 0.4, 1e-6
        de = (joint_energy(g + h, sign, kf, kb, 0.1) - joint_energy(g - h, sign, kf, kb, 0.1))
        assert joint_torque(g, 0.0, sign, kf, kb, 0.0, 0.1) == pytest.approx(-de / (2 * h))
    assert joint_torque(0.0, 2.0, 1.0, kf, kb, 1e-5, 0.0) == pytest.approx(-2e-5)


@pytest.mark.parametrize("panel", [1, 2])
def test_buoyancy_torque_is_minus_gradient(panel):
    g, h, w = 0.3, 1e-6, 7e-5
    de = buoyancy_energy(g + h, panel, w) - buoyancy_energy(g - h, panel, w)
    assert buoyancy_torque(g, panel, w) == pytest.approx(-de / (2 * h), rel=1e-8)


def test_hinge_stop_is_one_sided():
    assert hinge_stop_torque(0.5, 1.0, 0.1, 3.0, 0.5, 0.01, 0.0) == 0.0
    assert hinge_stop_torque(0.05, 0.0, 0.1, 3.0, 0.5, 0.01, 0.0) == pytest.approx(0.025)
    assert hinge_stop_torque(3.1, 0.0, 0.1, 3.0, 0.5, 0.01, 0.0) == pytest.approx(-0.05)
    # leaving the stop fast: damping would pull, the stop does not
    assert hinge_stop_torque(0.099, 50.0, 0.1, 3.0, 0.5, 0.01, 0.0) == 0.0


@pytest.mark.parametrize(("lower", "upper", "inward"), [(0.1, 3.0, -1.0), (-3.0, -0.1, 1.0)])
def test_the_stops_damping_builds_up_over_its_depth(lower, upper, inward):
    k, c, depth, rate = 0.5, 0.01, 1e-3, 6.0 * inward  # entering at 6 rad/s

    def torque(p, ramp):
        theta = lower - p if inward < 0 else upper + p
        return hinge_stop_torque(theta, rate, lower, upper, k, c, ramp)

    # without the ramp the torque jumps by c |theta'| at the edge; with it, it starts from 0
    assert abs(torque(1e-12, 0.0)) == pytest.approx(c * 6.0, rel=1e-9)
    assert abs(torque(1e-12, depth)) < 1e-9
    # linear in the penetration inside the depth: the spring and a damping c p / depth
    p = 0.4 * depth
    assert abs(torque(p, depth)) == pytest.approx(k * p + c * 0.4 * 6.0, rel=1e-12)
    # beyond it, the stop without the ramp, bit for bit
    for p in (depth, 0.01, 0.3):
        assert torque(p, depth) == torque(p, 0.0)


def test_body_fluid_forces_eq14():
    rho, s, cd, cl, cm = 1000.0, 0.0722, 0.0175, 9.8875, 0.0123
    fx, fy, mz = body_fluid_forces(0.2, 0.0, 0.0, rho, s, cd, cl, cm, False)
    assert fx == pytest.approx(-0.5 * rho * 0.04 * s * cd) and fy == 0.0 and mz == 0.0
    vx, vy = 0.2, 0.03
    fx, fy, _ = body_fluid_forces(vx, vy, 0.0, rho, s, 0.0, cl, 0.0, False)
    v2, alpha = vx**2 + vy**2, math.atan2(vy, vx)
    lift = 0.5 * rho * v2 * s * cl * alpha
    assert fx == pytest.approx(lift * math.sin(alpha)) and fy == pytest.approx(
        -lift * math.cos(alpha))  # Eq. 12 as printed for v_x >= 0
    assert fx * vx + fy * vy == pytest.approx(0.0, abs=1e-15)  # lift does no work
    for vx in (0.2, -0.2):  # lift opposes the sideslip forwards and backwards
        assert body_fluid_forces(vx, 0.03, 0.0, rho, s, 0.0, cl, 0.0, False)[1] < 0
    assert body_fluid_forces(0, 0, 0.5, rho, s, cd, cl, cm, False)[2] == pytest.approx(
        -cm * 0.25)
