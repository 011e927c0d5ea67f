"""Bending panels (``panel.segments`` = 3, TPU) in the closed loop and the environments: a
heading PID turns a flexible robot onto its target through :class:`Plant`, the recorded run
has the bending channels, open loop through the plant is bitwise :func:`simulate`, and a
HeadingHold episode runs from a pose with every panel straight."""

import math

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.control import HeadingPID, OpenLoop, Plant, closed_loop
from foldfin.control.run import start_state
from foldfin.model.layout import N_STATE
from foldfin.simulation import simulate, state_table

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

FLEX = {"panel.segments": 3, "panel.material": "TPU", "run.duration": 6.0,
        "run.sample_rate": 50.0}


def flexible_config():
    return get_config("paper", "T2").with_overrides(FLEX)


def test_open_loop_through_the_plant_is_bitwise_simulate_with_bending_panels():
    config = flexible_config()
    want = simulate(config)
    plant = Plant(config, record=True)
    assert closed_loop(plant, OpenLoop(config, control_period=config.drive.period),
                       config.run.duration) == "timed-out"
    got = plant.result()
    assert "beta_L1_2" in got.names and got.units["beta_L1_2_dot"] == "rad/s"
    for name in want.names:  # no tolerance: the same steps, the same numbers
        assert np.array_equal(got[name], want[name]), name


def test_a_heading_pid_turns_a_flexible_robot_onto_its_target():
    config = flexible_config()
    target = 0.5  # rad: a turn to the left of 29 degrees
    plant = Plant(config, record=True)
    plant.reset(start_state(config, (0.0, 0.0, 0.0)))
    controller = HeadingPID(config, schedule=((0.0, target),))
    assert closed_loop(plant, controller, 12.0) == "timed-out"
    r = plant.result()
    assert r.status == "success" and r.time[-1] == pytest.approx(12.0)
    assert np.max(np.abs(r["beta_R1_1"])) > 0.0  # the panels bent on the way
    # the loop holds the heading about the target (the rigid robot: within 0.212 rad from 4 s
    # on, 0.496 rad at 12 s); an open loop at full amplitude would drift away from it
    late = r.time > 4.0
    assert np.all(np.abs(r["psi"][late] - target) < 0.25), r["psi"][late]
    assert r["psi"][-1] == pytest.approx(target, abs=0.02)


def test_a_start_state_has_straight_panels():
    config = flexible_config()
    y0 = start_state(config, (0.2, -0.1, 1.0))
    assert y0.size == len(state_table(config)) == N_STATE + 8 * 2
    assert np.all(y0[N_STATE:] == 0.0)
    np.testing.assert_array_equal(
        y0[:N_STATE], start_state(get_config("paper", "T2"), (0.2, -0.1, 1.0)))


def test_a_heading_hold_episode_runs_with_bending_panels():
    pytest.importorskip("gymnasium")
    from foldfin.envs import FinEnv, HeadingHold

    env = FinEnv(HeadingHold(episode_time=3.0), config=flexible_config())
    obs, _ = env.reset(seed=3)
    assert env.plant.y.size == N_STATE + 16 and env.plant.flexible
    rewards, done = [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(np.array([0.5, 1.0]))
        rewards.append(reward)
        done = terminated or truncated
        assert np.all(np.isfinite(obs))
    assert truncated and not terminated and len(rewards) == env.max_steps == 30
    assert np.max(np.abs(env.plant.y[N_STATE:])) > 0.0  # the panels bend in the episode
    assert all(math.isfinite(r) for r in rewards)
