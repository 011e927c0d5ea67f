"""Domain randomisation and the sensed observation: one seed one world bitwise, another seed
another; the drawn coefficients and current reach the plant (more drag is slower, a current
drifts the robot); the sensed observation differs from the truth by about the filtered
noise while the reward stays the truth's; the vector environment gives the single ones'
randomised episodes."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from env_cases import episode  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import foldfin.envs  # noqa: E402,F401  (registers the ids)
from foldfin.config.presets import get_config  # noqa: E402
from foldfin.control.guidance import wrap_angle  # noqa: E402
from foldfin.envs import (  # noqa: E402
    FinEnv,
    FinVectorEnv,
    HeadingHold,
    PathFollow,
    Randomisation,
    SwimToTarget,
)

WORLD = Randomisation(C_M=(0.7, 1.3), C_d=(0.7, 1.3), C_D=(0.7, 1.3), C_L=(0.7, 1.3),
                      C_a=(0.7, 1.3), current="uniform", current_speed=(0.0, 0.05),
                      current_direction=(-math.pi, math.pi), start_x=(-0.1, 0.1),
                      start_y=(-0.1, 0.1), start_heading=(-0.3, 0.3))
"""Every dynamics field drawn (the issue's +-30 % on the coefficients, a tank current)."""

SENSED = dataclasses.replace(WORLD, camera_position_noise=(0.0, 0.05),
                             camera_heading_noise=(0.0, math.radians(5.0)),
                             gyro_noise=(0.0, 0.05), dropout=(0.0, 0.1), latency=(0.0, 0.1))
"""And the issue's sensor noise (5 cm, 5 degrees, 0.05 rad/s) as the top of each range."""

ACTIONS = np.random.default_rng(3).uniform(-1, 1, size=(20, 2)).astype(np.float32)


def _straight(randomise: Randomisation, steps: int = 100) -> FinEnv:
    """An env after ``steps`` control periods (0.1 s) of full throttle and no turn."""
    env = FinEnv(HeadingHold(), randomise=randomise)
    env.reset(seed=0)
    for _ in range(steps):
        env.step(np.array([0.0, 1.0], dtype=np.float32))
    return env


@pytest.mark.parametrize("observe, randomise", [("truth", WORLD), ("sensors", SENSED)])
def test_one_seed_draws_one_world_bitwise_and_another_seed_another(observe, randomise):
    infos = []
    rows = []
    for seed in (5, 5, 6):
        env = gym.make("foldfin/HeadingHold-v0", randomise=randomise, observe=observe)
        infos.append(env.reset(seed=seed)[1])
        rows.append(episode(env, seed, ACTIONS))
    assert infos[0] == infos[1] and infos[0] != infos[2]
    assert len(rows[0]) == len(rows[1])
    assert all(np.array_equal(x, y) for x, y in zip(rows[0], rows[1]))
    assert not np.array_equal(rows[0][-1], rows[2][-1])
    drawn = infos[0]["randomisation"]
    assert list(drawn) == [name for name in foldfin.envs.randomisation.FIELDS
                           if getattr(randomise, name) is not None]
    for name, value in drawn.items():
        low, high = getattr(randomise, name)
        assert low <= value <= high, name


def test_the_task_draws_its_episode_before_the_randomisation():
    # the same seed gives the same targets with and without randomisation: the world's
    # draws come after the task's from the one np_random
    plain, randomised = FinEnv(HeadingHold()), FinEnv(HeadingHold(), randomise=WORLD)
    plain.reset(seed=4)
    randomised.reset(seed=4)
    assert plain.state == randomised.state


def test_an_empty_randomisation_is_bitwise_no_randomisation():
    plain = episode(FinEnv(HeadingHold()), 2, ACTIONS)
    empty = episode(FinEnv(HeadingHold(), randomise=Randomisation()), 2, ACTIONS)
    assert all(np.array_equal(x, y) for x, y in zip(plain, empty))


def test_the_drawn_coefficients_are_the_plants():
    env = FinEnv(HeadingHold(), randomise=WORLD)
    _, info = env.reset(seed=1)
    drawn, base, cfg = info["randomisation"], env.config, env.plant.config
    assert cfg.body_hydro.moment_coefficient == drawn["C_M"] * base.body_hydro.moment_coefficient
    assert cfg.fin_hydro.drag_coefficient == drawn["C_d"] * base.fin_hydro.drag_coefficient
    assert cfg.body_hydro.drag_coefficient == drawn["C_D"] * base.body_hydro.drag_coefficient
    assert cfg.body_hydro.lift_coefficient == drawn["C_L"] * base.body_hydro.lift_coefficient
    assert cfg.fin_hydro.inertia_coefficient == \
        drawn["C_a"] * base.fin_hydro.inertia_coefficient
    assert (cfg.current.kind, cfg.current.speed, cfg.current.direction) == \
        ("uniform", drawn["current_speed"], drawn["current_direction"])
    # and the episode is the one of that configuration, bitwise, from the drawn start pose
    fixed = FinEnv(HeadingHold(), config=cfg)
    fixed.reset(seed=1)
    start = fixed.plant.observe()
    moved = env.plant.observe()
    assert (moved.x, moved.y, moved.psi) == (start.x + drawn["start_x"],
                                              start.y + drawn["start_y"],
                                              start.psi + drawn["start_heading"])


def test_more_body_drag_swims_slower_and_less_faster():
    # 10 s straight from rest: the body's drag C_D opposes the surge, so the distance falls
    # as C_D rises (measured: 1.640, 1.578, 1.518 m at 0.7, 1, 1.3)
    x = [_straight(Randomisation(C_D=f)).plant.observe().x for f in (0.7, 1.0, 1.3)]
    assert x[0] > x[1] > x[2]
    assert x[1] == _straight(None).plant.observe().x  # a factor of 1 changes no bit


def test_a_current_across_the_course_drifts_the_robot_with_it():
    # 0.05 m/s along +y for 10 s from rest: the body drifts with the water once the start
    # transient (it starts at rest against the flow) has passed, so the sideways drift lies
    # between half and all of the water's 0.5 m (measured 0.467 m)
    still = _straight(None).plant.observe()
    drift = _straight(Randomisation(current="uniform", current_speed=0.05,
                                    current_direction=math.pi / 2)).plant.observe()
    assert abs(still.y) < 1e-12
    assert 0.25 < drift.y - still.y <= 0.5


def _heading_errors(env: FinEnv, steps: int) -> np.ndarray:
    """Observed minus true heading error of each step (rad), turning left."""
    obs, _ = env.reset(seed=0)
    errors = []
    for _ in range(steps):
        obs, _, _, _, info = env.step(np.array([0.3, 1.0], dtype=np.float32))
        truth = env.task.observation(env.state, env.plant.observe())
        errors.append(wrap_angle(math.atan2(obs[0], obs[1])
                                 - math.atan2(truth["sin_error"], truth["cos_error"])))
        # the reward is the truth's, whatever the agent sees
        assert info["reward_terms"]["heading_error"] == -abs(info["heading_error"]) / math.pi
    return np.array(errors)


def test_the_sensed_observation_differs_from_the_truth_by_about_the_noise():
    sigma = math.radians(5.0)
    noisy = FinEnv(HeadingHold(), observe="sensors",
                   randomise=Randomisation(camera_heading_noise=sigma,
                                           camera_position_noise=0.05, gyro_noise=0.05))
    rms = float(np.sqrt(np.mean(_heading_errors(noisy, 200) ** 2)))
    # the EKF fuses the 25 Hz camera with the gyro: it does better than one frame's sigma
    # (the upper bound) and cannot remove the noise (measured 0.19 sigma over 20 s)
    assert 0.05 * sigma < rms < sigma
    # ideal sensors (no noise) through the same filter: within 1e-4 rad of the truth
    # (measured 8e-6 rad: the filter's constant-velocity prediction between readings)
    ideal = FinEnv(HeadingHold(), observe="sensors")
    assert np.max(np.abs(_heading_errors(ideal, 100))) < 1e-4


@pytest.mark.parametrize("task, name", [(SwimToTarget(), "distance"),
                                        (PathFollow(), "cross_track")])
def test_the_sensed_position_differs_from_the_truth_by_about_the_noise(task, name):
    # 5 cm of camera noise on x and y: the estimated distance and cross-track error differ
    # from the truth's by less than one frame's 5 cm and more than a tenth of it (measured
    # 1.4 cm RMS for both over 10 s)
    env = FinEnv(task, observe="sensors", randomise=Randomisation(
        camera_position_noise=0.05, camera_heading_noise=math.radians(5.0), gyro_noise=0.05))
    obs, _ = env.reset(seed=0)
    i, errors = task.OBS_NAMES.index(name), []
    for _ in range(100):
        obs, _, terminated, truncated, _ = env.step(np.array([0.0, 1.0], dtype=np.float32))
        errors.append(obs[i] - env.task.observation(env.state, env.plant.observe())[name])
        assert not (terminated or truncated)
    rms = float(np.sqrt(np.mean(np.square(errors))))
    assert 0.005 < rms < 0.05


def test_the_sensed_episode_reads_the_drawn_noise():
    env = FinEnv(HeadingHold(), observe="sensors", randomise=SENSED)
    _, info = env.reset(seed=7)
    drawn, spec = info["randomisation"], env.navigation.spec
    assert spec.camera.position_noise == drawn["camera_position_noise"]
    assert spec.camera.heading_noise == drawn["camera_heading_noise"]
    assert (spec.camera.dropout, spec.camera.latency) == (drawn["dropout"], drawn["latency"])
    assert spec.gyro.noise == pytest.approx(drawn["gyro_noise"], rel=1e-15)  # sqrt round-trip
    assert isinstance(info["sensor_seed"], int)


def test_the_vector_env_gives_the_single_envs_randomised_episodes():
    n, steps = 2, 15
    actions = np.random.default_rng(2).uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    vec = gym.make_vec("foldfin/HeadingHold-v0", num_envs=n, workers=2, randomise=SENSED,
                       observe="sensors")
    assert isinstance(vec, FinVectorEnv)
    obs, infos = vec.reset(seed=11)
    got = [[obs[i]] for i in range(n)]
    for k in range(steps):
        obs, rew, term, trunc, _ = vec.step(actions[k])
        for i in range(n):
            got[i].append(np.append(obs[i], [rew[i], term[i], trunc[i]]))
    vec.close()
    for i in range(n):
        want = episode(gym.make("foldfin/HeadingHold-v0", randomise=SENSED,
                                observe="sensors").unwrapped, 11 + i, actions[:, i])
        assert all(np.array_equal(x, y) for x, y in zip(want, got[i])), i


def test_an_unseeded_reset_draws_a_new_world():
    # the autoreset of a vector env resets without a seed: np_random goes on, so the next
    # episode's world is another
    env = FinEnv(HeadingHold(), randomise=WORLD)
    first = env.reset(seed=0)[1]["randomisation"]
    assert env.reset()[1]["randomisation"] != first


def test_the_default_is_the_paper_config_untouched():
    env = FinEnv(HeadingHold(), randomise=WORLD)
    env.reset(seed=0)
    assert env.config == get_config("paper", "T2") and env.config.current.kind == "none"


def test_check_env_passes_on_a_randomised_sensed_env():
    # Gymnasium's checker: the spaces, and reset(seed) deterministic with the world drawn
    env = FinEnv(HeadingHold(), randomise=SENSED, observe="sensors")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*infinity.*")  # rates are unbounded
        check_env(env, skip_render_check=True)
