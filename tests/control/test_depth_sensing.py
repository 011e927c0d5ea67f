"""Depth sensing (foldfin.control.depth_sensors, foldfin.control.depth_estimator and the
six-DOF side of foldfin.control.navigation.Sensed): the pressure sensor's noise, bias and
counts, the IMU's specific force and gyros, the refused fields; the depth and attitude
filters converging to a synthetic truth with the noise off, learning the gyros' biases and
cutting the noise; the planar sensors seeing the six-DOF robot's planar pose; a depth course
with [navigation] seeded bitwise, and examples/dive_sensors.toml's 0.3 m step (slow).

The filter tests drive a navigation on a synthetic six-DOF truth (a steady dive at 2 cm/s,
roll and pitch oscillating at 1.5 rad/s, constant inertial velocity: its accelerometer reads
gravity alone), without the plant, so that every error is the filters' own.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
from attitude import quaternion

from foldfin.config.presets import get_config
from foldfin.control.course import course_from_dict, load_course
from foldfin.control.depth_estimator import Vertical
from foldfin.control.depth_sensors import IMU, ImuDrift, Pressure, imu_sample
from foldfin.control.navigation import NavigationSpec, navigation_from_table
from foldfin.control.plant import Observation
from foldfin.control.run import run_course
from foldfin.control.sensors import Camera, Gyro
from foldfin.model.layout import K_NU, K_QUATERNION, K_X, K_Z, N_SPATIAL_STATE
from foldfin.model.spatial.kinematics import euler_angles, rotation

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ROBOT = get_config("paper", "T2").with_overrides({"body3d.dynamics": "six-dof"})
G = ROBOT.fluid.gravity
W, ROLL, PITCH, PITCH0, DIVE, SURGE, YAW = 1.5, 0.05, 0.1, 0.05, 0.02, 0.1, 0.3
"""The synthetic truth: roll ROLL sin(W t), pitch PITCH0 + PITCH sin(W t) (rad, W rad/s),
heading YAW rad, swimming at SURGE m/s horizontally and diving at DIVE m/s."""

PARTS = NavigationSpec(pressure=Pressure(noise=0.002, resolution=0.001),
                       imu=IMU(accel_noise_density=0.0023, gyro_noise_density=0.00026))
"""The Bar30's and the ICM-20948's noise (examples/dive_sensors.toml), no biases."""


def state(phi=0.0, theta=0.0, psi=0.0, velocity=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0),
          position=(0.0, 0.0, -0.3)) -> np.ndarray:
    """A six-DOF state at the attitude (rad) with the inertial ``velocity`` (m/s) and body
    ``rates`` (rad/s)."""
    y = np.zeros(N_SPATIAL_STATE)
    q = quaternion(phi, theta, psi)
    y[K_QUATERNION:K_QUATERNION + 4] = q
    y[K_X:K_X + 3] = position
    y[K_NU:K_NU + 3] = rotation(q).T @ np.array(velocity)
    y[K_NU + 3:K_NU + 6] = rates
    return y


def truth(t: float) -> np.ndarray:
    phi, theta = ROLL * math.sin(W * t), PITCH0 + PITCH * math.sin(W * t)
    d_phi, d_theta = ROLL * W * math.cos(W * t), PITCH * W * math.cos(W * t)
    # body rates of (phi', theta', psi' = 0): p = phi', q = cos(phi) theta', r = -sin(phi) theta'
    velocity = np.array([SURGE * math.cos(YAW), SURGE * math.sin(YAW), -DIVE])
    return state(phi, theta, YAW, velocity,
                 (d_phi, math.cos(phi) * d_theta, -math.sin(phi) * d_theta),
                 velocity * t + np.array([0.0, 0.0, -0.2]))


def observation(t: float) -> Observation:
    y = truth(t)
    phi, theta, psi = euler_angles(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4]))
    nu = y[K_NU:K_NU + 6]
    return Observation(t, y[K_X], y[K_X + 1], psi, nu[0], nu[1], nu[5], depth=-y[K_Z],
                       roll=phi, pitch=theta, v_z=nu[2], omega_x=nu[3], omega_y=nu[4])


def drive(spec: NavigationSpec, duration: float = 30.0, seed: int = 0,
          offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> dict[str, np.ndarray]:
    """The errors of ``spec``'s estimate on the synthetic truth at every 0.1 s, its filters
    started off the truth by ``offset`` (depth m, pitch rad, roll rad)."""
    nav = spec.make(ROBOT)
    nav.reset(0.0, truth(0.0), seed)
    nav.depth.depth += offset[0]
    nav.attitude.pitch += offset[1]
    nav.attitude.roll += offset[2]
    rows = []
    for k in range(round(duration / 0.1)):
        t = k * 0.1
        o, e = observation(t), nav.estimate(observation(t))
        rows.append({name: getattr(e, name) - getattr(o, name)
                     for name in ("depth", "pitch", "roll", "v_z", "omega_y", "psi")}
                    | {"pitch_bias": nav.attitude.bias[1], "roll_bias": nav.attitude.bias[0]})
        for ti in nav.instants(t, (k + 1) * 0.1):
            nav.sense(ti, truth(ti))
    return {name: np.array([r[name] for r in rows]) for name in rows[0]}


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values ** 2)))


# --- the sensors ---------------------------------------------------------------------------
@pytest.mark.parametrize(("make", "kwargs", "field"), [
    (Pressure, {"rate": 0.0}, "pressure.rate"), (Pressure, {"noise": -0.001}, "pressure.noise"),
    (Pressure, {"bias": math.nan}, "pressure.bias"),
    (Pressure, {"resolution": -1e-3}, "pressure.resolution"),
    (IMU, {"rate": 2e4}, "imu.rate"), (IMU, {"accel_noise_density": -1.0},
                                       "imu.accel_noise_density"),
    (IMU, {"gyro_noise_density": math.inf}, "imu.gyro_noise_density"),
    (IMU, {"roll_rate_bias": math.nan}, "imu.roll_rate_bias"),
    (IMU, {"pitch_rate_bias": "0.1"}, "imu.pitch_rate_bias"),
    (IMU, {"bias_walk": -1e-4}, "imu.bias_walk"),
    (Vertical, {"depth_crossover": 0.0}, "estimator.depth_crossover"),
    (Vertical, {"attitude_crossover": -1.0}, "estimator.attitude_crossover"),
])
def test_a_bad_sensor_field_is_refused_in_one_line_naming_it(make, kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}: expected .*, got ") as info:
        make(**kwargs)
    assert "\n" not in str(info.value)


def test_the_pressure_sensor_reads_depth_with_its_noise_bias_and_counts():
    y = state(position=(0.0, 0.0, -0.3037))  # 0.3037 m deep
    exact = Pressure(bias=0.005, resolution=0.001).sample(0.5, y, np.random.default_rng(0))
    assert exact.kind == "pressure" and exact.t == exact.arrival == 0.5
    assert exact.values == (pytest.approx(0.309, abs=1e-15),)  # 0.3087 to the nearest mm
    assert Pressure().sample(0.0, y, np.random.default_rng(0)).values == (0.3037,)
    rng = np.random.default_rng(1)
    noisy = np.array([Pressure(noise=0.002, bias=0.005).sample(0.0, y, rng).values[0]
                      for _ in range(4000)])
    # 4000 samples: the mean's standard error is 3.2e-5 m, the std's 1.1 %
    assert noisy.mean() == pytest.approx(0.3087, abs=1.5e-4)
    assert noisy.std() == pytest.approx(0.002, rel=0.05)
    counted = np.array([Pressure(noise=0.002, resolution=0.001).sample(0.0, y, rng).values[0]
                        for _ in range(200)])
    assert np.allclose(counted / 0.001, np.round(counted / 0.001), rtol=0, atol=1e-9)


def test_the_imu_at_rest_reads_gravity_in_the_body_frame_and_its_gyros():
    phi, theta = 0.2, -0.3
    y = state(phi, theta, 1.0, rates=(0.01, -0.02, 0.03))
    drift = ImuDrift(0.004, -0.005, 0.0, rotation(y[K_QUATERNION:K_QUATERNION + 4])
                     @ y[K_NU:K_NU + 3])
    m = imu_sample(IMU(), drift, 0.01, y, G, np.random.default_rng(0))
    p, q, r, fx, fy, fz = m.values
    assert (p, q, r) == pytest.approx((0.014, -0.025, 0.03), abs=1e-15)  # rates + biases
    # f = R^T (0, 0, g): g (-sin theta, sin phi cos theta, cos phi cos theta); abs 1e-14 m/s^2
    # is the rounding of the rotation's products
    want = G * np.array([-math.sin(theta), math.sin(phi) * math.cos(theta),
                         math.cos(phi) * math.cos(theta)])
    assert (fx, fy, fz) == pytest.approx(tuple(want), abs=1e-14)
    assert math.atan2(fy, fz) == pytest.approx(phi, abs=1e-14)
    assert math.atan2(-fx, math.hypot(fy, fz)) == pytest.approx(theta, abs=1e-14)


def test_the_accelerometer_reads_the_mean_acceleration_over_a_sample():
    before, after = state(velocity=(0.10, 0.0, 0.0)), state(velocity=(0.11, 0.0, -0.002))
    drift = ImuDrift(0.0, 0.0, 0.0, rotation(before[K_QUATERNION:K_QUATERNION + 4])
                     @ before[K_NU:K_NU + 3])
    m = imu_sample(IMU(), drift, 0.01, after, G, np.random.default_rng(0))
    # level: 0.01 m/s more surge in 0.01 s is 1 m/s^2 forward, a 0.2 m/s^2 fall lightens g
    assert m.values[3:] == pytest.approx((1.0, 0.0, G - 0.2), abs=1e-12)
    assert drift.t == 0.01 and drift.velocity[0] == pytest.approx(0.11, abs=1e-16)


def test_the_imu_noise_and_the_bias_walk_have_their_densities():
    imu = IMU(rate=100.0, accel_noise_density=0.0023, gyro_noise_density=0.00026,
              bias_walk=1e-3)
    y, rng = state(), np.random.default_rng(2)
    drift = ImuDrift(0.0, 0.0, 0.0, np.zeros(3))
    values = np.array([imu_sample(imu, drift, 0.01 * (k + 1), y, G, rng).values[1:]
                       for k in range(4000)])
    # r has the gyro's white noise alone (q also the walking bias), f_x the accelerometer's;
    # std of 4000 samples: 1.1 % standard error
    assert values[:, 1].std() == pytest.approx(0.00026 * 10.0, rel=0.05)
    assert values[:, 2].std() == pytest.approx(0.0023 * 10.0, rel=0.05)
    walks = []
    for seed in range(300):
        d = ImuDrift(0.0, 0.0, 0.0, np.zeros(3))
        rng = np.random.default_rng(seed)
        for k in range(100):
            imu_sample(imu, d, 0.01 * (k + 1), y, G, rng)
        walks.append(d.pitch_bias)
    # after 1 s the bias has walked 1e-3 rad/s (one std); 300 walks: std's error 4 %
    assert np.std(walks) == pytest.approx(1e-3, rel=0.15)


# --- the filters on a synthetic truth ------------------------------------------------------
def test_the_vertical_estimate_converges_to_the_truth_with_the_noise_off():
    errors = drive(NavigationSpec(), offset=(0.05, 0.1, -0.05))
    late = slice(250, None)  # the last 5 s: the initial errors have decayed as exp(-omega t)
    assert abs(errors["depth"][0]) == pytest.approx(0.05, rel=1e-9)  # it did start off
    # a steady dive is followed exactly by the type-2 depth loop (round-off remains)
    assert np.abs(errors["depth"][late]).max() < 1e-12
    # the trapezoidal integration of the rates leaves O(dt^2): 5e-6 rad measured; a hold of
    # the last rate lags by half a sample, 8e-4 rad at this pitch rate
    assert np.abs(errors["pitch"][late]).max() < 2e-5
    assert np.abs(errors["roll"][late]).max() < 2e-5
    assert np.abs(errors["omega_y"][late]).max() < 2e-5
    assert np.abs(errors["pitch_bias"][late]).max() < 2e-5  # no false bias learnt
    # heave from the depth rate and the EKF's surge and sway, which lag the attitude's
    # rotation of the constant inertial velocity (3e-4 m/s measured)
    assert np.abs(errors["v_z"][late]).max() < 1e-3


def test_the_attitude_filter_learns_the_gyros_biases():
    errors = drive(NavigationSpec(imu=IMU(roll_rate_bias=-0.01, pitch_rate_bias=0.02)))
    late = slice(250, None)
    # rel 1e-3: the critically damped bias loop (2 s time constant) after 25 s
    assert errors["pitch_bias"][-1] == pytest.approx(0.02, rel=1e-3)
    assert errors["roll_bias"][-1] == pytest.approx(-0.01, rel=1e-3)
    assert np.abs(errors["pitch"][late]).max() < 2e-5
    assert np.abs(errors["omega_y"][late]).max() < 2e-5
    # the critically damped loop's error under a rate bias b is b t exp(-omega t), at most
    # b / (omega e) at t = 1 / omega = 2 s (the gyro alone would drift b t: 0.6 rad in 30 s);
    # rel 2 %: the loop's discretisation at 100 Hz
    assert np.abs(errors["pitch"]).max() == pytest.approx(0.02 / (0.5 * math.e), rel=0.02)


def test_the_filters_cut_the_parts_noise():
    errors = drive(PARTS)
    raw_pitch = 0.0023 * 10.0 / G  # one accelerometer sample's angle noise, rad
    # measured on seeds 0 and 1: depth 0.77-0.84 mm RMS of the 2 mm readings, pitch 0.19-0.26
    # mrad of the 2.3 mrad samples
    assert rms(errors["depth"][50:]) < 0.6 * 0.002
    assert rms(errors["pitch"][50:]) < raw_pitch / 4
    assert rms(errors["roll"][50:]) < raw_pitch / 4


def test_a_seed_gives_one_estimate_bitwise_and_another_seed_another():
    a, b, c = drive(PARTS, 5.0, seed=3), drive(PARTS, 5.0, seed=3), drive(PARTS, 5.0, seed=4)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["depth"], c["depth"])


def test_the_planar_sensors_see_the_six_dof_robots_planar_pose():
    """Six-DOF or planar, the camera and the gyro draw the same streams: on the six-DOF
    truth's planar pose the planar navigation gives bitwise the six-DOF one's heading and
    position."""
    spec = NavigationSpec(camera=Camera(position_noise=0.05, heading_noise=0.05,
                                        latency=0.08, dropout=0.05),
                          gyro=Gyro(noise_density=0.005, bias=0.01))
    six, plane = spec.make(ROBOT), spec.make()
    six.reset(0.0, truth(0.0), 7)
    plane.reset(0.0, six.planar_state(truth(0.0)), 7)
    for k in range(50):
        t = 0.1 * k
        assert six.state(t)[0].tolist() == plane.state(t)[0].tolist(), t
        assert set(plane.instants(t, t + 0.1)) <= set(six.instants(t, t + 0.1))
        for ti in six.instants(t, t + 0.1):
            six.sense(ti, truth(ti))
            if ti in plane.instants(t, t + 0.1):
                plane.sense(ti, six.planar_state(truth(ti)))
    x = six.state(4.9)[0]
    o = observation(4.9)
    assert abs(x[2] - o.psi) < 0.05 and x[2] != o.psi  # the estimate, not the truth


# --- COURSE.toml ---------------------------------------------------------------------------
DEPTH_COURSE = {
    "title": "t", "preset": "paper", "fin": "T2", "time_limit": 3.0,
    "headings": [[0.0, 0.0]],
    "fixed": {"run": {"sample_rate": 20.0}, "body3d": {"slider_mass": 0.2}},
    "start": {"x": 0.0, "y": 0.0, "heading_deg": 0.0, "depth": 0.3},
    "controller": {"name": "heading-pid", "control_period": 0.1},
    "depth": {"actuator": "slider", "schedule": [[0.0, 0.4]]},
    "navigation": {"pressure": {"noise": 0.002, "resolution": 0.001, "bias": 0.005},
                   "imu": {"accel_noise_density": 0.0023, "gyro_noise_density": 0.00026},
                   "estimator": {"kind": "ekf", "attitude_crossover": 0.4}},
}
PLANAR = {k: v for k, v in DEPTH_COURSE.items() if k != "depth"} | {
    "start": {"x": 0.0, "y": 0.0}}


def test_a_depth_course_reads_the_navigation_table():
    course = course_from_dict(copy.deepcopy(DEPTH_COURSE), "c.toml")
    nav = course.navigation
    assert nav.pressure == Pressure(noise=0.002, resolution=0.001, bias=0.005)
    assert nav.imu == IMU(accel_noise_density=0.0023, gyro_noise_density=0.00026)
    assert nav.vertical == Vertical(attitude_crossover=0.4)
    spec = navigation_from_table({"estimator": {"kind": "complementary",
                                                "depth_crossover": 2.0}}, "c.toml")
    assert spec.vertical.depth_crossover == 2.0 and spec.estimator == "complementary"


@pytest.mark.parametrize(("base", "navigation", "field"), [
    (PLANAR, {"pressure": {}}, "navigation.pressure"),
    (PLANAR, {"imu": {"rate": 50.0}}, "navigation.imu"),
    (DEPTH_COURSE, {"pressure": {"noise": -0.001}}, "navigation.pressure.noise"),
    (DEPTH_COURSE, {"pressure": {"depth_noise": 0.001}}, "navigation.pressure.depth_noise"),
    (DEPTH_COURSE, {"imu": {"rate": 0.0}}, "navigation.imu.rate"),
    (DEPTH_COURSE, {"imu": {"pitch_rate_bias": "0.1"}}, "navigation.imu.pitch_rate_bias"),
    (DEPTH_COURSE, {"estimator": {"attitude_crossover": 0.0}},
     "navigation.estimator.attitude_crossover"),
    (DEPTH_COURSE, {"estimator": {"kind": "ideal", "depth_crossover": 1.0}},
     "navigation.estimator.depth_crossover"),
])
def test_a_bad_depth_sensor_is_refused_in_one_line_naming_the_field(base, navigation, field):
    doc = copy.deepcopy(base) | {"navigation": navigation}
    with pytest.raises(ValueError) as info:
        course_from_dict(doc, "c.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"c.toml: {field}"), text


def test_the_dive_sensors_example_has_the_parts_values():
    course = load_course(EXAMPLES / "dive_sensors.toml")
    nav, dive = course.navigation, load_course(EXAMPLES / "dive.toml")
    assert nav.pressure.noise == 0.002 and nav.pressure.resolution == 0.001  # 0.2, 0.1 mbar
    assert nav.pressure.rate <= 25.0  # two 17.2 ms conversions a reading
    assert nav.imu.accel_noise_density == 0.0023 and nav.imu.gyro_noise_density == 0.00026
    # the same dive as examples/dive.toml
    assert course.depth == dive.depth and course.config == dive.config
    assert course.start == dive.start and course.time_limit == dive.time_limit


# --- on the robot --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sensed_runs(spatial_kernels_compiled):
    course = course_from_dict(copy.deepcopy(DEPTH_COURSE), "c.toml")
    ideal = course_from_dict({k: v for k, v in DEPTH_COURSE.items() if k != "navigation"},
                             "c.toml")
    return (run_course(course, seed=0), run_course(course, seed=0), run_course(course, seed=1),
            run_course(ideal, seed=0))


def test_a_sensed_depth_course_is_bitwise_per_seed_and_reads_the_estimate(sensed_runs):
    a, b, c, ideal = sensed_runs
    assert a.outcome == "finished" and c.outcome == "finished"
    for name in a.result.channels:
        assert np.array_equal(a.result[name], b.result[name]), name
    assert all(np.array_equal(a.log[k], b.log[k], equal_nan=True) for k in a.log)
    assert not np.array_equal(a.result["depth"], c.result["depth"])
    assert not np.array_equal(a.result["slider_cmd"], ideal.result["slider_cmd"])
    errors = a.log["nav_depth_error_m"]
    # the 5 mm bias and 2 mm noise, filtered; the estimate is not the truth
    assert 0.002 < float(np.mean(errors[5:])) < 0.008
    assert rms(a.log["nav_pitch_error_rad"]) < 0.01  # 0.6 deg: the stroke's accelerations
    # the loop reads the estimate: the first pitch reference is kz (0.4 m - the estimated
    # depth), the estimate the truth's 0.3 m plus the logged error (rel 1e-12: rounding)
    assert a.log["pitch_ref_rad"][0] == pytest.approx(3.0 * (0.1 - errors[0]), rel=1e-12)
    assert errors[0] != 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_the_dive_settles_within_2_cm_in_20_s_through_the_sensors(seed,
                                                                  spatial_kernels_compiled):
    """The 0.3 m step of examples/dive_sensors.toml: measured 5.9 s (seeds 0, 1, 2) against
    5.65 s with the truth (examples/dive.toml), 4.6-4.7 mm RMS against 4.1 mm."""
    run = run_course(load_course(EXAMPLES / "dive_sensors.toml"), seed=seed)
    m = run.metrics
    assert run.outcome == "finished"
    assert m.depth_settling_s <= 20.0
    assert m.depth_rms_m <= 0.02
