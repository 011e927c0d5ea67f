"""The Gymnasium environment: check_env (with its determinism checks) on every registered id,
one seed one episode, the bounded observation Boxes, the task's fields through ``gym.make``,
and the one action-to-amplitude mapping (clipping and refusal)."""

import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from env_cases import episode  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import foldfin.envs  # noqa: E402,F401  (registers the ids)
from foldfin.envs import ENV_IDS, FinEnv, HeadingHold, amplitudes_of  # noqa: E402
from foldfin.envs.env import clip_action  # noqa: E402
from foldfin.simulation import spatial  # noqa: E402


def _compiled(request, env_id):
    """Wait for the warm-up's six-DOF kernels where the env runs the six-DOF robot."""
    if spatial(gym.make(env_id).unwrapped.config):
        request.getfixturevalue("spatial_kernels_compiled")


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_check_env_passes(env_id, request):
    _compiled(request, env_id)
    env = gym.make(env_id)
    with warnings.catch_warnings():
        # positions and rates have no physical bound the agent could rely on, so their
        # entries of the Box stay infinite; everything else must pass silently
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_one_seed_gives_one_episode_bitwise(env_id, request):
    _compiled(request, env_id)
    actions = np.random.default_rng(1).uniform(-1, 1, size=(40, 2)).astype(np.float32)
    a = episode(gym.make(env_id), 5, actions)
    b = episode(gym.make(env_id), 5, actions)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and len(a) == len(b)
    c = episode(gym.make(env_id), 6, actions)
    assert not np.array_equal(a[0], c[0])  # another seed, another task


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_the_box_is_built_from_the_names_and_bounded_where_the_quantity_is(env_id, request):
    _compiled(request, env_id)
    env = gym.make(env_id).unwrapped
    task, box = env.task, env.observation_space
    assert box.shape == (len(task.OBS_NAMES),)
    for i, name in enumerate(task.OBS_NAMES):
        low, high = task.OBS_BOUNDS.get(name, (-math.inf, math.inf))
        assert (box.low[i], box.high[i]) == (low, high), name
        if name.startswith(("sin_", "cos_")):
            assert (low, high) == (-1.0, 1.0), name
    assert set(task.OBS_BOUNDS) <= set(task.OBS_NAMES)
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        assert box.contains(obs)
        obs, *_ = env.step(env.action_space.sample())


def test_gym_make_sets_the_tasks_fields_and_refuses_unknown_ones():
    env = gym.make("foldfin/HeadingHold-v0", w_turn=0.5, episode_time=1.0).unwrapped
    assert env.task == HeadingHold(w_turn=0.5, episode_time=1.0) and env.max_steps == 10
    assert ENV_IDS["foldfin/HeadingHold-v0"] == HeadingHold()  # the registered one unchanged
    with pytest.raises(ValueError, match="^w_tunr: not a field of HeadingHold"):
        FinEnv(HeadingHold(), w_tunr=0.5)


def test_actions_outside_the_box_are_clipped_and_non_finite_ones_refused():
    assert amplitudes_of([5.0, 3.0]) == amplitudes_of([1.0, 1.0]) == (0.0, 1.0)
    assert amplitudes_of([0.0, -1.0]) == (0.0, 0.0)  # no throttle: no torque
    assert amplitudes_of([-0.5, 0.0]) == (0.5, 0.25)  # b = 0.5, the right fin weakened
    assert clip_action(np.array([-7.0, 0.25])) == (-1.0, 0.25)
    with pytest.raises(ValueError, match="action"):
        amplitudes_of([np.nan, 0.0])
    with pytest.raises(ValueError, match="action"):
        amplitudes_of([0.0, 1.0, 0.0])


def test_the_env_drives_the_fins_with_amplitudes_of_the_action():
    env = FinEnv(HeadingHold())
    env.reset(seed=0)
    for action in ([0.3, 0.5], [-0.8, -0.2], [4.0, 2.0], [-2.0, 0.1], [0.0, -1.0]):
        env.step(np.array(action, dtype=np.float32))
        drive = env.plant.actuation
        assert (drive.amplitude_l, drive.amplitude_r) == \
            amplitudes_of(np.array(action, dtype=np.float32)), action
