"""The native vector environment: its episodes equal to the single environments', bitwise,
and the NEXT_STEP autoreset."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from env_cases import episode  # noqa: E402

import foldfin.envs  # noqa: E402,F401  (registers the ids)
from foldfin.envs import FinVectorEnv, HeadingHold  # noqa: E402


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
        want = episode(gym.make(env_id).unwrapped, 11 + i, actions[:, i])
        # bitwise (threads change no number): compare up to the end of the single episode
        assert all(np.array_equal(x, y) for x, y in zip(want, got[i])), i


def test_the_vector_env_passes_task_fields_to_every_env():
    vec = gym.make_vec("foldfin/PathFollow-v0", num_envs=2, workers=1, n_waypoints=2)
    assert all(env.task.n_waypoints == 2 for env in vec.envs)
    vec.close()


def test_the_vector_env_resets_an_ended_env_on_the_next_step():
    vec = FinVectorEnv(2, workers=1, task=HeadingHold(episode_time=0.3))  # 3 steps an episode
    vec.reset(seed=0)
    for _ in range(3):
        _, _, term, trunc, _ = vec.step(np.zeros((2, 2), dtype=np.float32))
    assert trunc.all() and not term.any()
    obs, rew, term, trunc, _ = vec.step(np.zeros((2, 2), dtype=np.float32))
    assert np.all(rew == 0) and not (term.any() or trunc.any())  # NEXT_STEP autoreset
