"""foldfin/DepthHold-v0 with ``observe = "sensors"``: Gymnasium's checker, one seed one episode
bitwise (and another seed another), the vector env giving the single envs' episodes, the
observation built from the navigation's estimate (the servos' positions their feedback) while
the reward reads the truth, and the sensor noise the randomisation draws."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from env_cases import episode  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import foldfin.envs  # noqa: E402,F401  (registers the ids)
from foldfin.control.depth_sensors import IMU, Pressure  # noqa: E402
from foldfin.control.navigation import NavigationSpec, Sensed  # noqa: E402
from foldfin.envs import DepthHold, FinEnv, Randomisation  # noqa: E402
from foldfin.envs.baselines import scripted_policy  # noqa: E402

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

PARTS = NavigationSpec(pressure=Pressure(noise=0.002, resolution=0.001, bias=0.005),
                       imu=IMU(accel_noise_density=0.0023, gyro_noise_density=0.00026,
                               roll_rate_bias=0.002, pitch_rate_bias=0.002, bias_walk=1e-4))
"""examples/dive_sensors.toml's pressure sensor and IMU."""

ACTIONS = np.random.default_rng(5).uniform(-1, 1, size=(20, 2)).astype(np.float32)


def test_check_env_passes_with_the_sensors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*infinity.*")  # rates are unbounded
        check_env(FinEnv(DepthHold(), observe="sensors", navigation=PARTS),
                  skip_render_check=True)


def test_one_seed_gives_one_sensed_episode_bitwise_and_another_seed_another():
    def run(seed):
        return episode(FinEnv(DepthHold(), observe="sensors", navigation=PARTS), seed, ACTIONS)

    a, b, c = run(2), run(2), run(3)
    assert len(a) == len(ACTIONS) + 1
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_the_observation_is_the_estimate_and_the_reward_the_truth():
    env = FinEnv(DepthHold(), observe="sensors", navigation=PARTS)
    env.reset(seed=0)
    assert isinstance(env.navigation, Sensed) and env.navigation.six_dof
    for action in ACTIONS[:10]:
        obs, _, _, _, info = env.step(action)
    named = dict(zip(env.task.OBS_NAMES, obs))
    truth = env._truth()
    estimate = env.navigation.estimate(truth)
    for name in ("depth", "pitch", "roll", "v_z", "omega_y", "v_x"):
        assert named[name] == np.float32(getattr(estimate, name)), name
    assert named["depth"] != np.float32(truth.depth)  # 5 mm of bias, 2 mm of noise
    assert abs(named["depth"] - truth.depth) < 0.02
    assert named["depth_error"] == np.float32(estimate.depth - env.state.target)
    assert info["depth_error"] == truth.depth - env.state.target  # the truth's
    # the servos' positions: their own feedback, the truth's
    for name in ("tilt_left", "tilt_right", "slider"):
        assert named[name] == np.float32(getattr(truth, name)), name


def test_the_vector_env_gives_the_single_sensed_envs_episodes():
    n = 2
    actions = np.stack([ACTIONS[:10], ACTIONS[10:]], axis=1)
    vec = gym.make_vec("foldfin/DepthHold-v0", num_envs=n, workers=2, observe="sensors",
                       navigation=PARTS)
    obs, _ = vec.reset(seed=8)
    got = [[obs[i]] for i in range(n)]
    for k in range(len(actions)):
        obs, rew, term, trunc, _ = vec.step(actions[k])
        for i in range(n):
            got[i].append(np.append(obs[i], [rew[i], term[i], trunc[i]]))
    vec.close()
    for i in range(n):
        want = episode(gym.make("foldfin/DepthHold-v0", observe="sensors",
                                navigation=PARTS).unwrapped, 8 + i, actions[:, i])
        assert all(np.array_equal(x, y) for x, y in zip(want, got[i])), i


def test_the_randomisation_draws_the_planar_sensors_of_the_six_dof_robot():
    env = FinEnv(DepthHold(), observe="sensors", navigation=PARTS,
                 randomise=Randomisation(camera_position_noise=(0.01, 0.05)))
    _, info = env.reset(seed=4)
    spec = env.navigation.spec
    assert spec.camera.position_noise == info["randomisation"]["camera_position_noise"]
    assert dataclasses.replace(spec, camera=PARTS.camera) == PARTS  # the rest kept


def test_the_randomisation_draws_the_pressure_sensor_and_the_accelerometer():
    env = FinEnv(DepthHold(), observe="sensors", navigation=PARTS,
                 randomise=Randomisation(depth_noise=(0.001, 0.004), depth_bias=(-0.01, 0.01),
                                         accel_noise=(0.01, 0.05)))
    _, info = env.reset(seed=4)
    drawn, spec = info["randomisation"], env.navigation.spec
    assert spec.pressure.noise == drawn["depth_noise"]
    assert spec.pressure.bias == drawn["depth_bias"]
    # one sample's standard deviation is the density times sqrt(rate): the drawn value back
    # to round-off (one multiplication and one division)
    assert spec.imu.accel_noise == pytest.approx(drawn["accel_noise"], rel=1e-15)
    assert dataclasses.replace(spec, pressure=PARTS.pressure, imu=PARTS.imu) == PARTS
    _, again = env.reset(seed=5)
    assert again["randomisation"]["depth_bias"] != drawn["depth_bias"]


def test_a_vertical_sensor_of_a_planar_task_is_refused_by_name():
    from foldfin.envs import HeadingHold
    with pytest.raises(ValueError, match=r"randomise.depth_bias: a sensor of the six-DOF "
                       r"robot, but the task runs body3d.dynamics = 'planar'"):
        FinEnv(HeadingHold(), observe="sensors",
               randomise=Randomisation(depth_bias=(-0.01, 0.01)))


def test_a_sensor_mounted_outside_the_hull_is_refused_when_the_env_is_made():
    outside = dataclasses.replace(PARTS, pressure=dataclasses.replace(PARTS.pressure,
                                                                      mount=(0.0, 0.0, 0.05)))
    with pytest.raises(ValueError, match=r"^pressure\.mount: its z = 0.05 m lies outside the "
                       r"hull \(\|z\| <= 0.026 m"):
        FinEnv(DepthHold(), observe="sensors", navigation=outside)
    inside = dataclasses.replace(outside, pressure=dataclasses.replace(PARTS.pressure,
                                                                       mount=(0.1, 0.0, 0.0)))
    env = FinEnv(DepthHold(), observe="sensors", navigation=inside)
    env.reset(seed=0)
    assert env.navigation.spec.pressure.mount == (0.1, 0.0, 0.0)


def test_the_pd_baseline_holds_the_depth_through_the_sensors():
    env = FinEnv(DepthHold(), observe="sensors", navigation=PARTS)
    policy = scripted_policy(env, "scripted")
    obs, _ = env.reset(seed=0)
    errors = []
    for _ in range(env.max_steps):
        obs, _, terminated, _, info = env.step(policy(obs))
        errors.append(info["depth_error"])
        assert not terminated
    # seed 0 over the last 10 s: 2.1 cm RMS through the sensors (measured; 1.6 cm on the
    # truth), swimming straight misses the target by some 13 cm
    assert math.sqrt(np.mean(np.square(errors[-100:]))) < 0.03
