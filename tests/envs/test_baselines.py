"""The scripted baselines: the controllers of foldfin.control as policies of the observation,
read by name."""

import pytest

pytest.importorskip("gymnasium")

from foldfin.envs import FinEnv, HeadingHold, PathFollow  # noqa: E402
from foldfin.envs.baselines import evaluate, scripted_policy  # noqa: E402


def test_the_scripted_baselines_beat_swimming_straight():
    # on two seeds each, a heading loop holds the target better than no steering, and line
    # of sight reaches waypoints; the returns of docs/control.md come from
    # scripts/env_baselines.py over ten seeds
    hold = FinEnv(HeadingHold(episode_time=10.0))
    assert evaluate(hold, "scripted", (0, 1))[0] > evaluate(hold, "straight", (0, 1))[0]
    follow = FinEnv(PathFollow(episode_time=40.0, n_waypoints=2))
    scripted = evaluate(follow, "scripted", (0, 1))[0]
    assert scripted > evaluate(follow, "straight", (0, 1))[0]
    assert scripted > 0  # progress along the path outweighs the cross-track cost


def test_an_unknown_baseline_is_refused():
    with pytest.raises(ValueError, match="^name: .*'greedy'"):
        scripted_policy(FinEnv(HeadingHold()), "greedy")
