"""The Gymnasium environments: check_env (with its determinism checks), the vector env's
episodes equal to single ones, the action's clipping and refusal."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import foldfin.envs  # noqa: E402,F401  (registers the ids)
from foldfin.envs import ENV_IDS, FinVectorEnv, HeadingHoldEnv, amplitudes_of  # noqa: E402


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_check_env_passes(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        # the observation Boxes are unbounded on purpose (positions and rates have no
        # physical bound the agent could rely on); everything else must pass silently
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


def _episode(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    rows = [obs]
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        rows.append(np.append(obs, [r, term, trunc]))
        if term or trunc:
            break
    return rows


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_one_seed_gives_one_episode_bitwise(env_id):
    actions = np.random.default_rng(1).uniform(-1, 1, size=(40, 2)).astype(np.float32)
    a = _episode(gym.make(env_id), 5, actions)
    b = _episode(gym.make(env_id), 5, actions)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and len(a) == len(b)
    c = _episode(gym.make(env_id), 6, actions)
    assert not np.array_equal(a[0], c[0])  # another seed, another task


@pytest.mark.parametrize("env_id", ["foldfin/HeadingHold-v0", "foldfin/SwimToTarget-v0"])
def test_the_vector_env_gives_the_single_envs_episodes(env_id):
    n, steps = 3, 30
    actions = np.random.default_rng(2).uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    vec = gym.make_vec(env_id, num_envs=n, workers=2)
    assert isinstance(vec, FinVectorEnv)
    obs, _ = vec.reset(seed=11)
    got = [[obs[i]] for i in range(n)]
    for k in range(steps):
        obs, rew, term, trunc, _ = vec.step(actions[k])
        for i in range(n):
            got[i].append(np.append(obs[i], [rew[i], term[i], trunc[i]]))
    vec.close()
    for i in range(n):
        want = _episode(gym.make(env_id).unwrapped, 11 + i, actions[:, i])
        # bitwise (threads change no number): compare up to the end of the single episode
        assert all(np.array_equal(x, y) for x, y in zip(want, got[i])), i


def test_the_vector_env_resets_an_ended_env_on_the_next_step():
    vec = FinVectorEnv(HeadingHoldEnv, 2, workers=1, episode_time=0.3)  # 3 steps an episode
    vec.reset(seed=0)
    for _ in range(3):
        _, _, term, trunc, _ = vec.step(np.zeros((2, 2), dtype=np.float32))
    assert trunc.all() and not term.any()
    obs, rew, term, trunc, _ = vec.step(np.zeros((2, 2), dtype=np.float32))
    assert np.all(rew == 0) and not (term.any() or trunc.any())  # NEXT_STEP autoreset


def test_actions_outside_the_box_are_clipped_and_non_finite_ones_refused():
    assert amplitudes_of([5.0, 3.0]) == amplitudes_of([1.0, 1.0]) == (0.0, 1.0)
    assert amplitudes_of([0.0, -1.0]) == (0.0, 0.0)  # no throttle: no torque
    with pytest.raises(ValueError, match="action"):
        amplitudes_of([np.nan, 0.0])


def test_the_scripted_baselines_beat_swimming_straight():
    # the controllers of foldfin.control as policies: on two seeds each, a heading loop holds
    # the target better than no steering, and line of sight reaches waypoints; the returns of
    # docs/control.md come from scripts/env_baselines.py over ten seeds
    from foldfin.envs.baselines import evaluate

    hold = HeadingHoldEnv(episode_time=10.0)
    assert evaluate(hold, "scripted", (0, 1))[0] > evaluate(hold, "straight", (0, 1))[0]
    follow = foldfin.envs.PathFollowEnv(episode_time=40.0, n_waypoints=2)
    scripted = evaluate(follow, "scripted", (0, 1))[0]
    assert scripted > evaluate(follow, "straight", (0, 1))[0]
    assert scripted > 0  # progress along the path outweighs the cross-track cost
