"""The navigation (foldfin.control.navigation): the EKF's consistency, the filters beating the
raw camera, dropouts, latency compensation, seeds, the ideal navigation's bitwise run, and
the [navigation] section of a COURSE.toml.

The filter tests drive a navigation on a synthetic truth (a circle swum at constant body
velocity and yaw rate, which the constant-velocity model describes exactly), without the
plant: fast, and every error is the filter's own. The closed-loop tests run short courses.
"""

from __future__ import annotations

import dataclasses
import math
import textwrap

import numpy as np
import pytest

from foldfin.control.course import course_from_dict, load_course
from foldfin.control.navigation import (
    EKF,
    Complementary,
    NavigationSpec,
    navigation_from_table,
)
from foldfin.control.plant import Observation
from foldfin.control.run import run_course
from foldfin.control.sensors import Camera, Gyro
from foldfin.model.layout import I_OMEGA_Z, I_PSI, I_V_X, I_V_Y, I_X, I_Y, N_STATE

SURGE, SWAY, YAW_RATE = 0.1, 0.01, 0.3
"""The synthetic truth's body velocities (m/s) and yaw rate (rad/s): a circle of 0.33 m
radius, about the robot's turning radius at its drive."""

NOISY = NavigationSpec(
    camera=Camera(rate=25.0, latency=0.08, position_noise=0.05,
                  heading_noise=math.radians(5.0), dropout=0.05),
    gyro=Gyro(rate=100.0, noise_density=0.005, bias=0.01, bias_walk=0.001))
"""The issue's sensors: 5 cm, 5 deg, 0.05 rad/s, a 25 fps camera two frames late."""


def _truth(t: float) -> np.ndarray:
    """The synthetic state at ``t`` (s): the circle started at the origin heading along x."""
    y = np.zeros(N_STATE)
    psi = YAW_RATE * t
    # the integral of R(psi) (u, v) with psi = r t
    y[I_X] = (SURGE * math.sin(psi) - SWAY * (1 - math.cos(psi))) / YAW_RATE
    y[I_Y] = (SURGE * (1 - math.cos(psi)) + SWAY * math.sin(psi)) / YAW_RATE
    y[I_PSI], y[I_V_X], y[I_V_Y], y[I_OMEGA_Z] = psi, SURGE, SWAY, YAW_RATE
    return y


def _observation(t: float) -> Observation:
    y = _truth(t)
    return Observation(t, y[I_X], y[I_Y], y[I_PSI], y[I_V_X], y[I_V_Y], y[I_OMEGA_Z])


def _drive(spec: NavigationSpec, duration: float = 30.0, seed: int = 0,
           period: float = 0.1):
    """Run ``spec``'s navigation on the synthetic truth; the telemetry at every control
    instant (``period`` s) as columns, and the navigation."""
    nav = spec.make()
    nav.reset(0.0, _truth(0.0), seed)
    rows = []
    for k in range(round(duration / period)):
        t = k * period
        rows.append(nav.telemetry(_observation(t)))
        for ti in nav.instants(t, (k + 1) * period):
            nav.sense(ti, _truth(ti))
    return {name: np.array([r[name] for r in rows]) for name in rows[0]}, nav


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values ** 2)))


def test_ekf_errors_stay_within_their_three_sigma_bounds():
    log, _ = _drive(NOISY)
    settled = slice(20, None)  # after the first 2 s, once the bias has been learnt
    heading_inside = np.abs(log["nav_heading_error_rad"][settled]) \
        <= 3 * log["nav_heading_sigma_rad"][settled]
    position_inside = log["nav_position_error_m"][settled] \
        <= 3 * log["nav_position_sigma_m"][settled]
    # a consistent filter's Gaussian error leaves 3 sigma 0.3 % of the time (heading) and
    # even less for the 2-D radius against 3 sqrt(P_xx + P_yy); 95 % leaves room for the
    # serial correlation of a 280-sample run, while an overconfident filter (P a quarter of
    # the true error's variance) falls near 87 %
    assert np.mean(heading_inside) >= 0.95
    assert np.mean(position_inside) >= 0.95
    # and not pessimistic: the errors fill their bounds (mean NEES of the heading near 1;
    # below 0.2 the filter would claim 2.2 times the error it has)
    nees = (log["nav_heading_error_rad"][settled] / log["nav_heading_sigma_rad"][settled]) ** 2
    assert 0.2 < np.mean(nees) < 3.0


@pytest.mark.parametrize("estimator", ["ekf", "complementary"])
def test_filters_beat_the_raw_camera_on_heading(estimator):
    log, _ = _drive(dataclasses.replace(NOISY, estimator=estimator))
    heading_rms = _rms(log["nav_heading_error_rad"][20:])
    # the raw camera's heading RMS is its 5 deg noise; the gyro lets a filter average over
    # many frames: at least halving it is what a working filter does (the EKF reaches ~1 deg)
    assert heading_rms < 0.5 * NOISY.camera.heading_noise
    position_rms = _rms(log["nav_position_error_m"][20:])
    # the raw camera's position error radius has RMS sqrt(2) * 5 cm = 7.1 cm
    assert position_rms < math.sqrt(2) * NOISY.camera.position_noise


@pytest.mark.parametrize("seed", [1, 3])  # runs whose bias ends far from 0 (0.013, 0.016)
def test_ekf_learns_the_gyro_bias(seed):
    _, nav = _drive(NOISY, seed=seed)
    x, P = nav.state(30.0)
    true_bias = nav.drift.bias  # 0.01 rad/s at the start, walked for 30 s
    # within 3 of its own standard deviations, that deviation shrunk from the initial
    # 0.05 rad/s to below 0.01 (about 0.003 here): a filter that kept its 0 estimate would
    # be off by the whole bias, more than 4 sigma
    assert abs(true_bias) > 0.012
    assert math.sqrt(P[6, 6]) < 0.01 and abs(x[6] - true_bias) < 3 * math.sqrt(P[6, 6])


def test_dropouts_leave_the_filter_predicting():
    camera = dataclasses.replace(NOISY.camera, latency=0.0)
    nav = dataclasses.replace(NOISY, camera=camera).make()
    nav.reset(0.0, _truth(0.0), 0)
    for ti in nav.instants(0.0, 5.0):
        nav.sense(ti, _truth(ti))
    _, P_before = nav.state(5.0)
    # two seconds without frames: the gyro only
    blind = dataclasses.replace(camera, dropout=0.999999)
    nav.spec = dataclasses.replace(nav.spec, camera=blind)
    sigmas = []
    for k in range(20):
        for ti in nav.instants(5.0 + k * 0.1, 5.0 + (k + 1) * 0.1):
            nav.sense(ti, _truth(ti))
        x, P = nav.state(5.0 + (k + 1) * 0.1)
        sigmas.append(math.sqrt(P[0, 0] + P[1, 1]))
    assert np.all(np.diff(sigmas) > 0)  # the position's uncertainty only grows
    assert sigmas[0] > math.sqrt(P_before[0, 0] + P_before[1, 1])
    truth = _truth(7.0)
    # prediction on the gyro keeps the heading: within 3 deg after 2 s blind (the gyro's
    # 0.05 rad/s noise integrates to 0.05 / sqrt(100) * sqrt(2) = 0.4 deg; the bias error
    # of a few mrad/s to 0.5 deg)
    assert abs(x[2] - truth[I_PSI]) < math.radians(3.0)


@pytest.mark.parametrize("estimator", ["ekf", "complementary"])
def test_latency_compensation_beats_taking_frames_late(estimator):
    camera = Camera(rate=25.0, latency=0.2, position_noise=0.005,
                    heading_noise=math.radians(0.5))
    spec = dataclasses.replace(NOISY, camera=camera, estimator=estimator)
    late = dataclasses.replace(
        spec, ekf=EKF(compensate_latency=False),
        complementary=Complementary(compensate_latency=False))
    compensated, _ = _drive(spec)
    uncompensated, _ = _drive(late)
    # 0.2 s late at 0.3 rad/s is 3.4 deg of heading and 2 cm of position taken as now;
    # compensation removes that lag: at most half the error remains
    for name in ("nav_heading_error_rad", "nav_position_error_m"):
        assert _rms(compensated[name][20:]) < 0.5 * _rms(uncompensated[name][20:])


def test_a_seed_reproduces_the_run_bitwise():
    a, _ = _drive(NOISY, duration=5.0, seed=3)
    b, _ = _drive(NOISY, duration=5.0, seed=3)
    c, _ = _drive(NOISY, duration=5.0, seed=4)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["nav_heading_error_rad"], c["nav_heading_error_rad"])


# --- closed loop ---------------------------------------------------------------------------

COURSE = """
title = "a 45 degree step"
preset = "paper"
fin = "T2"
time_limit = 6.0
headings = [[0.0, 0.0], [1.0, 45.0]]

[fixed]
run.sample_rate = 20.0

[controller]
name = "heading-pid"
"""

NAVIGATION = """
[navigation.camera]
rate = 25.0
latency = 0.08
position_noise = 0.05
heading_noise_deg = 5.0
dropout = 0.05

[navigation.gyro]
noise_density = 0.005

[navigation.estimator]
kind = "{kind}"
"""


def _course(tmp_path, text: str):
    path = tmp_path / "course.toml"
    path.write_text(textwrap.dedent(text))
    return load_course(path)


def test_ideal_navigation_is_the_truth_bitwise(tmp_path):
    plain = run_course(_course(tmp_path, COURSE))
    ideal = run_course(_course(tmp_path, COURSE + NAVIGATION.format(kind="ideal")))
    for name in ("psi", "X", "Y", "amplitude_L", "amplitude_R"):
        np.testing.assert_array_equal(plain.result[name], ideal.result[name])
    assert plain.log.keys() == ideal.log.keys()


def test_the_controller_reads_the_estimate_and_the_log_has_its_errors(tmp_path):
    plain = run_course(_course(tmp_path, COURSE))
    course = _course(tmp_path, COURSE + NAVIGATION.format(kind="ekf"))
    run = run_course(course, seed=5)
    again = run_course(course, seed=5)
    np.testing.assert_array_equal(run.result["psi"], again.result["psi"])  # bitwise
    # a noisy estimate changes the decisions, so the response
    assert not np.array_equal(run.result["psi"], plain.result["psi"])
    errors = run.log["nav_heading_error_rad"]
    assert errors.shape == run.log["t_s"].shape and np.all(np.isfinite(errors))
    # the estimate is off the truth, by a few degrees at most (5 deg camera noise, filtered)
    assert 0 < np.max(np.abs(errors)) < math.radians(10.0)
    assert run.outcome == "finished"


def test_latency_compensation_in_the_loop(tmp_path):
    late = NAVIGATION.format(kind="ekf").replace("latency = 0.08", "latency = 0.2") \
        .replace("position_noise = 0.05", "position_noise = 0.005") \
        .replace("heading_noise_deg = 5.0", "heading_noise_deg = 0.5")
    rms = {}
    for compensate in ("true", "false"):
        text = COURSE + late + f"compensate_latency = {compensate}\n"
        run = run_course(_course(tmp_path, text), seed=0)
        rms[compensate] = _rms(run.log["nav_heading_error_rad"][10:])
    # a frame 0.2 s late taken as now lags the turn by 0.2 s of yaw rate (3.4 deg RMS over
    # this step); taken at its exposure the error is the 0.5 deg noise filtered (0.3 deg):
    # compensation must remove at least two thirds of it
    assert rms["true"] < rms["false"] / 3


def test_navigation_table_parses_and_refuses_in_one_line():
    spec = navigation_from_table({"camera": {"heading_noise_deg": 5.0},
                                  "estimator": {"kind": "complementary",
                                                "heading_crossover": 2.0}}, "c.toml")
    assert spec.camera.heading_noise == math.radians(5.0)
    assert spec.complementary.heading_crossover == 2.0 and spec.estimator == "complementary"
    with pytest.raises(ValueError, match=r"^c.toml: navigation.estimator.heading_crossover: "
                                         r"not a field of the ekf estimator$"):
        navigation_from_table({"estimator": {"heading_crossover": 2.0}}, "c.toml")


def test_course_refuses_a_bad_navigation_field():
    document = {"time_limit": 5.0, "controller": {"name": "heading-pid"},
                "navigation": {"gyro": {"rate": -1.0}}}
    with pytest.raises(ValueError, match=r"^c.toml: navigation.gyro.rate: expected a number "
                                         r"in \(0, 10000\] \(Hz\), got -1.0$"):
        course_from_dict(document, "c.toml")


def test_the_noisy_square_example_has_the_issues_sensors():
    from pathlib import Path

    course = load_course(Path(__file__).resolve().parents[2] / "examples" / "noisy_square.toml")
    nav = course.navigation
    assert course.kind == "path" and nav.estimator == "ekf"
    assert nav.camera.position_noise == 0.05 and nav.camera.heading_noise == math.radians(5.0)
    assert nav.gyro.noise == pytest.approx(0.05)  # rad/s per sample
    assert 25.0 <= nav.camera.rate <= 30.0 and 0 < nav.camera.dropout < 0.1
    frames_late = nav.camera.latency * nav.camera.rate
    assert 1.0 <= frames_late <= 2.0 + 1e-9


STEP_135 = """
title = "a 135 degree step"
preset = "paper"
fin = "T2"
time_limit = 25.0
headings = [[0.0, 0.0], [5.0, 135.0]]

[fixed]
run.sample_rate = 20.0

[start]
x = 1.5
y = 1.0

[controller]
name = "heading-pid"
"""


@pytest.mark.slow
def test_the_135_degree_step_settles_through_the_issues_sensors(tmp_path):
    """Issue 18's target: within +-3 deg in <= 12 s with 5 deg, 5 cm and 0.05 rad/s noise
    (seed 0 settles in 8.25 s, seed 1 in 11.1 s; perfect sensing in 8.4 s)."""
    text = STEP_135 + NAVIGATION.format(kind="ekf")
    run = run_course(_course(tmp_path, text), seed=0)
    t, psi = run.result.time, run.result["psi"]
    error = np.degrees(np.abs((math.radians(135.0) - psi + math.pi) % (2 * math.pi) - math.pi))
    after = t >= 5.0
    outside = np.nonzero(after & (error > 3.0))[0]
    settled_at = t[outside[-1] + 1] - 5.0
    assert settled_at <= 12.0 and outside[-1] + 1 < t.size
