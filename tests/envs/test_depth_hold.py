"""foldfin/DepthHold-v0: the task's action names and commands, its reward and termination by
hand, the robot it refuses, the env driving the six-DOF plant's shafts and slider and seeing
their states and the tank's limits, the start pose, the vector env, and the PD baseline.
(check_env, the seeded bitwise episodes and the bounded Box: tests/envs/test_env.py, over
every registered id.)"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from env_cases import episode  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import foldfin.envs  # noqa: E402,F401  (registers the ids)
from foldfin.config.presets import get_config  # noqa: E402
from foldfin.control.controllers import differential_amplitudes  # noqa: E402
from foldfin.envs import DepthHold, FinEnv, FinVectorEnv, Randomisation  # noqa: E402
from foldfin.envs.baselines import (  # noqa: E402
    DEPTH_GAINS,
    depth_command,
    evaluate,
    scripted_policy,
)
from foldfin.envs.env import robot_observation  # noqa: E402
from foldfin.envs.tasks import DepthHoldState, RobotObservation  # noqa: E402
from foldfin.model.layout import K_BETA_L, K_BETA_R, K_QUATERNION, K_Z  # noqa: E402
from foldfin.model.spatial.tank import tank_limits  # noqa: E402

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

# Tolerances: rel/abs 1e-12 to 1e-15 allow only the rounding of the few floating-point
# operations between the inputs and the value (a few ulp); each wrong term (another weight,
# another sign, another actuator's share) moves it by 10 % or more.


def at(depth=0.4, pitch=0.2, surface=1.0, floor=1.0, **kw):
    return RobotObservation(1.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, depth=depth, pitch=pitch,
                            surface_clearance=surface, floor_clearance=floor, **kw)


def test_the_action_names_follow_the_actuators_and_the_amplitudes():
    assert DepthHold().action_names == ("tilt", "slider")
    assert DepthHold(actuators="tilt").action_names == ("tilt",)
    assert DepthHold(actuators="slider", amplitudes=True).action_names == \
        ("slider", "turn", "throttle")
    assert FinEnv(DepthHold(actuators="tilt", amplitudes=True)).action_space.shape == (3,)


def test_the_commands_scale_the_action_to_the_tilt_limit_and_the_slider_travel():
    config = DepthHold.default_config().with_overrides({"body3d.tilt_limit": 0.5,
                                                        "body3d.slider_travel": 0.03,
                                                        "body3d.tilt_left": 0.1,
                                                        "body3d.tilt_right": -0.2})
    both = DepthHold().commands((0.4, -0.5), config)
    assert (both.amplitude_l, both.amplitude_r) == (1.0, 1.0)  # straight, full stroke
    assert both.depth == pytest.approx((0.2, 0.2, -0.015), rel=1e-15)
    # the slider alone: the shafts keep their configured angles
    slider = DepthHold(actuators="slider").commands((0.5,), config)
    assert slider.depth == pytest.approx((0.1, -0.2, 0.015), rel=1e-15)
    # the tilt alone, with the fins' [turn, throttle]: the slider stays centred
    tilt = DepthHold(actuators="tilt", amplitudes=True).commands((-1.0, 0.3, 0.2), config)
    assert tilt.depth == (-0.5, -0.5, 0.0)
    assert (tilt.amplitude_l, tilt.amplitude_r) == differential_amplitudes(0.3, 0.6)


def test_the_reward_terms_by_hand():
    task = DepthHold(w_depth=10.0, w_pitch=0.5, w_effort=0.05, penalty=20.0)
    state = DepthHoldState(0.3)
    terms = task.reward(state, at(depth=0.42, pitch=-0.2), (0.5, -0.3))
    assert terms["depth_error"] == pytest.approx(-10.0 * 0.12, rel=1e-12)
    assert terms["pitch"] == pytest.approx(-0.5 * 0.2, rel=1e-15)
    assert terms["effort"] == pytest.approx(-0.05 * (0.25 + 0.09) / 2, rel=1e-15)
    assert terms["tank_limit"] == 0.0
    # the effort is the depth actuators' only, never the fins' throttle
    one = DepthHold(actuators="tilt", amplitudes=True)
    assert one.reward(state, at(), (0.5, 0.9, 1.0))["effort"] == pytest.approx(
        -0.05 * 0.25, rel=1e-15)
    assert task.observation(state, at(depth=0.42))["depth_error"] == pytest.approx(
        0.12, rel=1e-12)  # positive: too deep
    assert task.info(state, at(depth=0.25))["depth_error"] == pytest.approx(-0.05, rel=1e-12)


def test_the_episode_ends_where_the_hull_meets_the_surface_or_the_floor():
    task, state = DepthHold(), DepthHoldState(0.3)
    assert task.terminal(state, at(surface=1e-3, floor=0.5)) is None
    assert task.terminal(state, at(surface=0.0)) == "surface"
    assert task.terminal(state, at(floor=-1e-3)) == "floor"
    assert task.reward(state, at(floor=-1e-3), (0.0, 0.0))["tank_limit"] == -20.0


@pytest.mark.parametrize(("start", "buoyancy", "outcome"), [
    (0.031, 0.5, "surface"),  # 5 mm below the surface, buoyant: it rises into it
    (0.969, -0.5, "floor")])  # 5 mm above the 1 m floor, heavy: it sinks onto it
def test_an_episode_at_the_tank_limits_terminates_with_the_penalty(start, buoyancy, outcome):
    config = DepthHold.default_config().with_overrides({"body3d.start_depth": start,
                                                        "body3d.net_buoyancy": buoyancy})
    env = FinEnv(DepthHold(episode_time=3.0), config=config)
    env.reset(seed=0)
    for _ in range(30):
        _, reward, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
        if terminated:
            break
    assert terminated and not truncated and info["outcome"] == outcome
    assert info["reward_terms"]["tank_limit"] == -20.0 and info["t"] < 3.0


def test_the_robot_it_cannot_run_on_is_refused_by_name():
    with pytest.raises(ValueError, match=r"^body3d.dynamics: DepthHold needs 'six-dof'"):
        FinEnv(DepthHold(), config=get_config("paper", "T2"))
    no_slider = DepthHold.default_config().with_overrides({"body3d.slider_mass": 0.0})
    with pytest.raises(ValueError, match=r"^body3d.slider_mass: actuators = 'both'"):
        FinEnv(DepthHold(), config=no_slider)
    FinEnv(DepthHold(actuators="tilt"), config=no_slider)  # the shafts need no slider
    # the level hull (half-height b = 0.026 m) must fit between the surface and the 1 m floor
    with pytest.raises(ValueError, match=r"^depth_max: 0\.98 m .* 0\.974 m"):
        FinEnv(DepthHold(depth_max=0.98))
    with pytest.raises(ValueError, match=r"^depth_min: 0\.02 m .* 0\.026 m"):
        FinEnv(DepthHold(depth_min=0.02))
    with pytest.raises(ValueError, match=r"^depth_max: expected at least depth_min"):
        DepthHold(depth_min=0.5, depth_max=0.4)
    with pytest.raises(ValueError, match=r"^actuators: expected one of tilt, slider, both"):
        DepthHold(actuators="rudder")


def test_the_env_drives_the_shafts_and_the_slider_and_observes_their_servos():
    env = FinEnv(DepthHold())
    obs, _ = env.reset(seed=0)
    b3 = env.config.body3d
    for action in ([0.5, -0.25], [-2.0, 3.0], [0.1, 0.0]):
        obs, *_ = env.step(np.array(action, dtype=np.float32))
        clipped = np.clip(action, -1.0, 1.0)
        assert env.plant.depth_commands == pytest.approx(
            (clipped[0] * b3.tilt_limit,) * 2 + (clipped[1] * b3.slider_travel,), rel=1e-7)
        drive = env.plant.actuation
        assert (drive.amplitude_l, drive.amplitude_r) == (1.0, 1.0)
    named = dict(zip(env.task.OBS_NAMES, obs))
    y = env.plant.y
    # the servos' states, not the commands: a servo of 20 rad/s lags a 0.1 s command step
    assert (named["tilt_left"], named["tilt_right"]) == (np.float32(y[K_BETA_L]),
                                                         np.float32(y[K_BETA_R]))
    assert named["tilt_left"] != np.float32(0.1 * b3.tilt_limit)
    truth = env.plant.observe()
    assert named["depth_error"] == np.float32(truth.depth - env.state.target)
    for name in ("depth", "pitch", "roll", "v_z", "omega_y", "v_x", "slider"):
        assert named[name] == np.float32(getattr(truth, name)), name
    assert len({float(named[n]) for n in ("pitch", "v_z", "omega_y", "v_x")}) == 4


def test_the_target_is_drawn_in_its_range_and_the_start_is_the_origin():
    task = DepthHold(depth_min=0.2, depth_max=0.5)
    rng = np.random.default_rng(0)
    draws = [task.initial(rng) for _ in range(200)]
    targets = np.array([state.target for state, _ in draws])
    assert targets.min() >= 0.2 and targets.max() <= 0.5
    assert targets.min() < 0.22 and targets.max() > 0.48  # the whole range, not a point
    assert {pose for _, pose in draws} == {(0.0, 0.0, 0.0)}


def test_check_env_passes_with_another_action_size():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*infinity.*")  # rates are unbounded
        check_env(FinEnv(DepthHold(actuators="tilt", amplitudes=True)), skip_render_check=True)


def test_the_clearances_are_the_tank_limits_of_the_hull():
    env = FinEnv(DepthHold())
    env.reset(seed=1)
    for _ in range(15):  # pitch the hull, so that its half-height is no longer b
        env.step(np.array([1.0, 1.0], dtype=np.float32))
    o = robot_observation(env.plant)
    y, config = env.plant.y, env.config
    limits = tank_limits(config, np.array([o.t]), np.array([y[K_Z]]),
                         y[None, K_QUATERNION:K_QUATERNION + 4])
    assert abs(o.pitch) > 0.05
    # abs 1e-15 m: the same support function, the depth's sign flipped
    assert o.surface_clearance == pytest.approx(limits.surface_clearance, abs=1e-15)
    assert o.floor_clearance == pytest.approx(limits.floor_clearance, abs=1e-15)


def test_the_start_pose_and_its_randomised_offsets_move_the_six_dof_robot():
    env = FinEnv(DepthHold(), randomise=Randomisation(start_x=0.4, start_y=-0.2,
                                                      start_heading=1.0))
    env.reset(seed=0)
    o = env.plant.observe()
    assert (o.x, o.y) == (0.4, -0.2)
    # rel 1e-15: the heading through the quaternion and back to the Euler angles
    assert o.psi == pytest.approx(1.0, rel=1e-15)
    assert (o.roll, o.pitch) == pytest.approx((0.0, 0.0), abs=1e-15)
    assert o.depth == env.config.body3d.start_depth


def test_the_vector_env_gives_the_single_envs_episodes_and_names_the_actions():
    n, steps = 2, 15
    actions = np.random.default_rng(3).uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    vec = gym.make_vec("foldfin/DepthHold-v0", num_envs=n, workers=2)
    obs, _ = vec.reset(seed=4)
    got = [[obs[i]] for i in range(n)]
    for k in range(steps):
        obs, rew, term, trunc, _ = vec.step(actions[k])
        for i in range(n):
            got[i].append(np.append(obs[i], [rew[i], term[i], trunc[i]]))
    with pytest.raises(ValueError, match=r"expected shape \(2, 2\) \(\[tilt, slider\] per env"):
        vec.step(np.zeros((2, 3)))
    vec.close()
    for i in range(n):
        want = episode(gym.make("foldfin/DepthHold-v0").unwrapped, 4 + i, actions[:, i])
        assert all(np.array_equal(x, y) for x, y in zip(want, got[i])), i
    wide = FinVectorEnv(2, workers=1, task=DepthHold(amplitudes=True))
    with pytest.raises(ValueError, match=r"^actions\[1\]: expected 4 finite numbers "
                       r"\[tilt, slider, turn, throttle\]"):
        wide.check_actions([[0, 0, 0, 1], [0, 0, math.nan, 1]])
    wide.close()


def test_the_pd_command_by_hand():
    named = {"depth_error": 0.1, "pitch": 0.2, "roll": 0.0, "v_x": 0.15, "v_z": 0.01}
    rate = 0.15 * math.sin(0.2) - 0.01 * math.cos(0.2)  # diving at 2 cm/s
    want = -(DEPTH_GAINS["kp"] * 0.1 + DEPTH_GAINS["kd"] * rate + DEPTH_GAINS["k_pitch"] * 0.2)
    assert depth_command(named) == pytest.approx(want, rel=1e-12)
    assert depth_command({**named, "depth_error": 1.0}) == -1.0  # clipped


def test_the_straight_baseline_centres_the_depth_actuators_at_full_throttle():
    env = FinEnv(DepthHold(amplitudes=True))
    action = scripted_policy(env, "straight")(np.zeros(len(env.task.OBS_NAMES)))
    assert action.tolist() == [0.0, 0.0, 0.0, 1.0]  # tilt, slider, turn, throttle
    pd = scripted_policy(env, "scripted")
    named = {"depth_error": 0.05, "pitch": 0.1, "roll": 0.0, "v_x": 0.1, "v_z": 0.0}
    obs = np.array([named.get(n, 0.3) for n in env.task.OBS_NAMES], dtype=np.float32)
    u = depth_command(dict(zip(env.task.OBS_NAMES, obs)))
    assert pd(obs).tolist() == [np.float32(u), np.float32(u), 0.0, 1.0]


def test_the_pd_baseline_holds_the_depth_and_beats_random_and_straight():
    env = FinEnv(DepthHold())
    pd = evaluate(env, "scripted", (0, 1))[0]
    assert pd > evaluate(env, "random", (0, 1))[0]
    assert pd > evaluate(env, "straight", (0, 1))[0]
    # seed 0: a target 0.137 m below the start; over the last 10 s the loop holds it to
    # 1.6 cm RMS (measured), swimming straight misses it by some 13 cm: 3 cm parts them
    policy = scripted_policy(env, "scripted")
    obs, _ = env.reset(seed=0)
    errors = []
    for _ in range(env.max_steps):
        obs, _, terminated, _, info = env.step(policy(obs))
        errors.append(info["depth_error"])
        assert not terminated
    assert math.sqrt(np.mean(np.square(errors[-100:]))) < 0.03
