"""The vertical sensors off the body origin (foldfin.control.depth_sensors, mount; docs/control.md,
"Depth sensing"): the pressure port reads the depth of its mount, the accelerometer the specific
force of its mount, the estimator takes the pressure back to the origin; the default mounts read
bitwise what the origin's sensors read; a mount outside the hull is refused by name; the 0.3 m
step with the port 0.1 m ahead still settles (slow)."""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from attitude import quaternion

from foldfin.config.presets import get_config
from foldfin.control.course import course_from_dict, load_course
from foldfin.control.depth_estimator import Vertical, origin_depth
from foldfin.control.depth_sensors import IMU, ORIGIN, ImuDrift, Pressure, imu_sample
from foldfin.control.navigation import NavigationSpec
from foldfin.control.run import run_course
from foldfin.model.layout import K_NU, K_QUATERNION, K_Z, N_SPATIAL_STATE
from foldfin.model.spatial.kinematics import euler_angles, rotation

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ROBOT = get_config("paper", "T2").with_overrides({"body3d.dynamics": "six-dof"})
G = ROBOT.fluid.gravity


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def state(phi=0.0, theta=0.0, psi=0.0, nu=(0.0,) * 6, depth=0.3) -> np.ndarray:
    """A six-DOF state at the attitude (rad), body velocities ``nu`` (m/s, rad/s), the origin
    ``depth`` m below the surface."""
    y = np.zeros(N_SPATIAL_STATE)
    y[K_QUATERNION:K_QUATERNION + 4] = quaternion(phi, theta, psi)
    y[K_Z] = -depth
    y[K_NU:K_NU + 6] = nu
    return y


def rot_from(y: np.ndarray) -> np.ndarray:
    return rotation(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4]))


def no_noise() -> np.random.Generator:
    return np.random.default_rng(0)


# --- the pressure port ---------------------------------------------------------------------
@pytest.mark.parametrize("theta", [0.2, -0.35, 0.05])
def test_a_pure_pitch_at_rest_moves_the_ports_depth_by_r_x_sin_theta(theta):
    """docs/model.md's frames: z up, a positive pitch puts the nose down, so a port r_x ahead
    sinks: its depth grows by r_x sin(theta) (its height z by -r_x sin(theta))."""
    y = state(theta=theta)
    roll, pitch, _ = euler_angles(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4]))
    assert pitch == pytest.approx(theta, abs=1e-15) and roll == pytest.approx(0.0, abs=1e-15)
    ahead = Pressure(mount=(0.1, 0.0, 0.0)).sample(0.0, y, no_noise()).values[0]
    # 1e-15 m: the quaternion's rotation matrix against sin, a few ulps of 0.3 m
    assert ahead == pytest.approx(0.3 + 0.1 * math.sin(theta), abs=1e-15)
    assert (ahead > 0.3) == (theta > 0)  # nose down: the port ahead is deeper
    astern = Pressure(mount=(-0.1, 0.0, 0.0)).sample(0.0, y, no_noise()).values[0]
    assert astern == pytest.approx(0.3 - 0.1 * math.sin(theta), abs=1e-15)
    assert Pressure().sample(0.0, y, no_noise()).values[0] == 0.3


def test_a_port_above_or_to_the_side_reads_through_the_roll():
    """Level, a port r_z above the origin reads r_z shallower; rolled by phi (right-handed
    about x_B forward: the left side rises), a port r_y to the left rises by r_y sin(phi)."""
    level = state()
    assert Pressure(mount=(0.0, 0.0, 0.02)).sample(0.0, level, no_noise()).values[0] \
        == pytest.approx(0.28, abs=1e-15)
    rolled = state(phi=0.3)
    left = Pressure(mount=(0.0, 0.02, 0.0)).sample(0.0, rolled, no_noise()).values[0]
    assert left == pytest.approx(0.3 - 0.02 * math.sin(0.3), abs=1e-15)


def test_the_estimators_correction_inverts_the_port_at_any_attitude():
    """origin_depth (Euler angles) undoes Pressure's port depth (the quaternion's matrix) at
    random attitudes and mounts: two derivations of (R r)_z agree to round-off."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        phi, theta, psi = rng.uniform(-1.2, 1.2, 3)
        mount = tuple(float(v) for v in rng.uniform(-0.02, 0.02, 3))
        y = state(phi, theta, psi, depth=0.25)
        reading = Pressure(mount=mount).sample(0.0, y, no_noise()).values[0]
        assert origin_depth(reading, mount, phi, theta) == pytest.approx(0.25, abs=1e-15)
        assert abs(reading - 0.25) > 1e-6  # the port is not the origin


# --- the accelerometer ---------------------------------------------------------------------
def reading(imu: IMU, y0: np.ndarray, y1: np.ndarray, dt: float) -> np.ndarray:
    """The accelerometer's (f_x, f_y, f_z) at dt of ``y1`` after ``y0`` (m/s^2)."""
    drift = ImuDrift(0.0, 0.0, 0.0, np.zeros(3))
    imu_sample(imu, drift, 0.0, y0, G, no_noise())
    return np.array(imu_sample(imu, drift, dt, y1, G, no_noise()).values[3:])


@pytest.mark.parametrize("p", [2.0, -1.0])
def test_a_steady_roll_rate_gives_the_centripetal_reading(p):
    """Rolling at a steady p, an accelerometer at r = (0.05, 0.02, -0.01) m reads, beyond
    the origin's gravity, omega x (omega x r) = -p^2 (0, r_y, r_z): w^2 r towards the roll
    axis, the x offset reading nothing."""
    imu, mount = IMU(rate=100.0, mount=(0.05, 0.02, -0.01)), np.array([0.05, 0.02, -0.01])
    dt = 1.0 / imu.rate
    nu = (0.0, 0.0, 0.0, p, 0.0, 0.0)
    y0, y1 = state(phi=0.4, nu=nu), state(phi=0.4 + p * dt, nu=nu)
    lever = reading(imu, y0, y1, dt) - reading(IMU(rate=100.0), y0, y1, dt)
    omega = np.array([p, 0.0, 0.0])
    centripetal = np.cross(omega, np.cross(omega, mount))
    assert centripetal[1] == pytest.approx(-p * p * 0.02)
    # the averaging sensor's mean over one sample is the centripetal vector turned by half
    # the sample's roll, h = p dt / 2, and shortened by sin(h) / h: it differs from the
    # instant's by |c| h (1 + O(h^2)); tolerance |c| h (1 + h)
    h = abs(p) * dt / 2
    tolerance = float(np.linalg.norm(centripetal)) * h * (1 + h)
    assert np.linalg.norm(lever - centripetal) <= tolerance
    assert abs(lever[0]) <= 1e-12  # the offset along the roll axis reads no centripetal
    # and the exact mean of R (omega x r) over the sample (rotation matrices built here)
    exact = rot_x(0.4 + p * dt).T @ (rot_x(0.4 + p * dt) - rot_x(0.4)) @ np.cross(omega,
                                                                                    mount)
    assert lever == pytest.approx(exact / dt, abs=1e-9)  # 1e-9 m/s^2: differences of 1e-4 m/s


def test_an_angular_acceleration_gives_the_tangential_reading():
    """From rest, a pitch acceleration alpha: an accelerometer r_x ahead reads
    omega' x r = (0, 0, -alpha r_x) (the nose drops with a positive pitch rate)."""
    alpha, dt = 3.0, 0.01
    imu = IMU(rate=100.0, mount=(0.1, 0.0, 0.0))
    y0 = state()
    y1 = state(theta=0.5 * alpha * dt ** 2, nu=(0.0, 0.0, 0.0, 0.0, alpha * dt, 0.0))
    lever = reading(imu, y0, y1, dt) - reading(IMU(rate=100.0), y0, y1, dt)
    # 1e-4 m/s^2 against 0.3: the sample's mean, not the instant's formula, which adds the
    # centripetal (alpha dt)^2 r_x = 9e-5 m/s^2 at the sample's end
    assert lever == pytest.approx([0.0, 0.0, -alpha * 0.1], abs=1e-4)


def test_the_default_mounts_read_bitwise_what_the_origins_sensors_read():
    """At the default (the origin) mounts the readings are the origin's formulas exactly:
    -z + bias for the pressure, R^T ((R v - R_0 v_0) / dt + g e_z) for the accelerometer."""
    assert Pressure().mount == ORIGIN and IMU().mount == ORIGIN
    rng = np.random.default_rng(5)
    for _ in range(20):
        y0 = state(*rng.uniform(-0.5, 0.5, 3), nu=rng.uniform(-0.3, 0.3, 6),
                   depth=float(rng.uniform(0.1, 0.5)))
        y1 = state(*rng.uniform(-0.5, 0.5, 3), nu=rng.uniform(-0.3, 0.3, 6),
                   depth=float(rng.uniform(0.1, 0.5)))
        assert Pressure(bias=0.005).sample(0.0, y1, no_noise()).values[0] \
            == -float(y1[K_Z]) + 0.005
        R0 = rot_from(y0)
        R1 = rot_from(y1)
        accel = (R1 @ y1[K_NU:K_NU + 3] - R0 @ y0[K_NU:K_NU + 3]) / 0.01
        accel[2] += G
        expected = R1.T @ accel
        got = reading(IMU(), y0, y1, 0.01)
        assert got.tolist() == [float(v) for v in expected]


# --- the estimator's correction ------------------------------------------------------------
@pytest.mark.parametrize(("correct", "expected"), [(True, 0.3), (False, 0.3 + 0.1 * math.sin(0.2))])
def test_the_estimator_holds_the_origins_depth_with_the_correction(correct, expected):
    """The body at rest pitched 0.2 rad, the port 0.1 m ahead: with correct_mount the depth
    estimate is the origin's 0.3 m, without it the port's 0.3 + 0.1 sin(0.2) m."""
    spec = NavigationSpec(pressure=Pressure(mount=(0.1, 0.0, 0.0)),
                          imu=IMU(mount=(0.05, 0.0, 0.01)),
                          vertical=Vertical(correct_mount=correct))
    nav = spec.make(ROBOT)
    y = state(theta=0.2)
    nav.reset(0.0, y, 0)
    for k in range(20):
        for ti in nav.instants(0.1 * k, 0.1 * (k + 1)):
            nav.sense(ti, y)
    depth, rate, roll, pitch, _, _ = nav.vertical(2.0)
    # 1e-12: the filters at rest on noise-free readings, round-off only
    assert pitch == pytest.approx(0.2, abs=1e-12) and roll == pytest.approx(0.0, abs=1e-12)
    assert depth == pytest.approx(expected, abs=1e-12) and rate == pytest.approx(0.0,
                                                                                  abs=1e-12)


# --- the tables and the refusals -----------------------------------------------------------
DEPTH_COURSE = {
    "title": "t", "preset": "paper", "fin": "T2", "time_limit": 3.0,
    "headings": [[0.0, 0.0]],
    "fixed": {"run": {"sample_rate": 20.0}, "body3d": {"slider_mass": 0.2}},
    "start": {"x": 0.0, "y": 0.0, "heading_deg": 0.0, "depth": 0.3},
    "controller": {"name": "heading-pid", "control_period": 0.1},
    "depth": {"actuator": "slider", "schedule": [[0.0, 0.4]]},
    "navigation": {"pressure": {"mount": [0.1, 0.0, 0.01]},
                   "imu": {"mount": [-0.02, 0.01, 0.0]},
                   "estimator": {"kind": "ekf", "correct_mount": False}},
}


def test_a_depth_course_reads_the_mounts():
    nav = course_from_dict(copy.deepcopy(DEPTH_COURSE), "c.toml").navigation
    assert nav.pressure == Pressure(mount=(0.1, 0.0, 0.01))
    assert nav.imu == IMU(mount=(-0.02, 0.01, 0.0))
    assert nav.vertical.correct_mount is False
    assert Vertical().correct_mount is True


@pytest.mark.parametrize(("sensor", "mount", "field"), [
    ("pressure", [0.17, 0.0, 0.0], "navigation: pressure.mount: its x = 0.17"),  # a = 0.16
    ("imu", [0.0, -0.03, 0.0], "navigation: imu.mount: its y = -0.03"),  # b = 0.026
    ("pressure", [0.0, 0.0, 0.1], "navigation: pressure.mount: its z = 0.1"),
    ("pressure", [0.1, 0.0], "navigation.pressure.mount: expected 3 item(s)"),
    ("imu", [0.1, 0.0, "0"], "navigation.imu.mount[3]: expected a finite number"),
    ("imu", [0.1, math.nan, 0.0], "navigation.imu.mount[2]: expected a finite number"),
])
def test_a_mount_outside_the_hull_or_not_a_point_is_refused_by_name(sensor, mount, field):
    doc = copy.deepcopy(DEPTH_COURSE)
    doc["navigation"][sensor]["mount"] = mount
    with pytest.raises(ValueError) as info:
        course_from_dict(doc, "c.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"c.toml: {field}"), text


def test_a_bad_mount_or_switch_is_refused_by_the_dataclasses_and_the_robot():
    for make, kwargs, field in ((Pressure, {"mount": (0.1, math.inf, 0.0)}, "pressure.mount"),
                                (IMU, {"mount": (0.0, 0.0)}, "imu.mount"),
                                (IMU, {"mount": "xyz"}, "imu.mount"),
                                (IMU, {"mount": (0.0, True, 0.0)}, "imu.mount"),
                                (Vertical, {"correct_mount": 1}, "estimator.correct_mount")):
        with pytest.raises(ValueError, match=f"^{field}: expected ") as info:
            make(**kwargs)
        assert "\n" not in str(info.value)
    # a list, as JSON and TOML give a mount back, is the same point as the tuple
    assert IMU(mount=[0.01, 0.0, 0.02]) == IMU(mount=(0.01, 0.0, 0.02))
    assert Pressure(mount=[0.1, 0.0, 0.0]).mount == (0.1, 0.0, 0.0)
    spec = NavigationSpec(imu=IMU(mount=(-0.2, 0.0, 0.0)))
    with pytest.raises(ValueError, match=r"^imu\.mount: its x = -0.2 m lies outside the hull"):
        spec.make(ROBOT)
    spec.make()  # the planar robot reads no IMU: its mount is not checked


# --- on the robot --------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("correct", [True, False])
def test_the_dive_settles_through_a_port_ahead(correct, spatial_kernels_compiled):
    """examples/dive_sensors.toml's 0.3 m step with the pressure port 0.1 m ahead of the
    origin (seed 0), the estimator correcting the readings for the port or not: measured
    (seeds 0-2) 5.9 s and 4.6-4.7 mm RMS corrected, as with the port at the origin; 7.1 s and
    5.1-5.2 mm uncorrected (the estimate then errs by up to 40 mm while the body pitches)."""
    course = load_course(EXAMPLES / "dive_sensors.toml")
    nav = course.navigation
    course = dataclasses.replace(course, navigation=dataclasses.replace(
        nav, pressure=dataclasses.replace(nav.pressure, mount=(0.1, 0.0, 0.0)),
        vertical=dataclasses.replace(nav.vertical, correct_mount=correct)))
    run = run_course(course, seed=0)
    m = run.metrics
    assert run.outcome == "finished"
    assert m.depth_settling_s <= 20.0
    assert m.depth_rms_m <= 0.02
    worst = float(np.max(np.abs(run.log["nav_depth_error_m"])))
    if correct:  # the 5 mm bias, the noise and the filter's lag: 10 mm measured
        assert worst <= 0.015
    else:  # the port 0.1 sin(21 deg) = 36 mm deeper at the dive's pitch: 40 mm measured
        assert worst >= 0.03


def test_the_mounted_example_reads_its_mounts():
    # the example's TOML reaches the sensors: a mount lost on the way would leave the origin
    spec = load_course(EXAMPLES / "dive_sensors_mounted.toml").navigation
    assert spec.pressure.mount == (0.1, 0.0, 0.01) and spec.imu.mount == (-0.02, 0.0, 0.0)
    assert spec.vertical.correct_mount is True  # the default: readings taken to the origin
