"""The tasks as pure functions: frozen parameters and episode states, observations by name,
the reward as named terms summing to the reward, termination, the docs' table written from
the terms."""

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from foldfin.control.guidance import Route, Tank  # noqa: E402
from foldfin.envs import FinEnv, HeadingHold, PathFollow, SwimToTarget  # noqa: E402
from foldfin.envs.tasks import (  # noqa: E402
    TASKS,
    HeadingHoldState,
    PathFollowState,
    RobotObservation,
    SwimToTargetState,
    reward_table,
    total,
)


def at(x=0.0, y=0.0, psi=0.0, t=1.0, v=(0.1, 0.0, 0.0)):
    # the six-DOF robot's observation (what DepthHold sees), the planar one's fields first
    return RobotObservation(t, x, y, psi, *v, depth=0.35, pitch=0.1)


@pytest.mark.parametrize("task", [t() for t in TASKS], ids=lambda t: type(t).__name__)
def test_parameters_and_states_are_frozen_and_the_functions_pure(task):
    with pytest.raises(dataclasses.FrozenInstanceError):
        task.episode_time = 1.0
    state, pose = task.initial(np.random.default_rng(3))
    with pytest.raises(dataclasses.FrozenInstanceError):
        state.__setattr__(dataclasses.fields(state)[0].name, None)
    o = at(pose[0] + 0.05, pose[1], pose[2])
    copy = dataclasses.replace(state)
    first = (task.observation(state, o), task.reward(state, o, (0.2, 1.0)),
             task.transition(state, o), task.terminal(state, o), task.info(state, o))
    again = (task.observation(state, o), task.reward(state, o, (0.2, 1.0)),
             task.transition(state, o), task.terminal(state, o), task.info(state, o))
    assert first == again and state == copy
    assert tuple(first[0]) == type(task).OBS_NAMES
    assert tuple(first[1]) == tuple(term.name for term in type(task).REWARD_TERMS)


@pytest.mark.parametrize("task", [HeadingHold(episode_time=2.0), SwimToTarget(episode_time=2.0),
                                  PathFollow(episode_time=2.0)], ids=lambda t: type(t).__name__)
def test_the_reward_is_the_sum_of_the_terms_in_info(task):
    env = FinEnv(task)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(20):
        _, reward, _, _, info = env.step(rng.uniform(-1, 1, 2))
        terms = info["reward_terms"]
        assert reward == total(terms)  # bitwise: the env sums the same terms in order
        # the exact sum differs from the ordered one by the rounding of 3 additions of
        # terms below 20 in size: a few 1e-15
        assert reward == pytest.approx(math.fsum(terms.values()), abs=1e-14)


def test_heading_hold_reward_by_hand():
    task = HeadingHold(w_error=2.0, w_turn=0.5)
    state = HeadingHoldState((1.0, -1.0))
    o = at(psi=0.5, t=3.0)  # first half: e = 1 - 0.5
    terms = task.reward(state, o, (0.4, 1.0))
    assert terms["heading_error"] == pytest.approx(-2.0 * 0.5 / math.pi, abs=1e-15)
    assert terms["turn"] == pytest.approx(-0.5 * 0.16, abs=1e-15)
    later = at(psi=0.5, t=20.0)  # second half: e = -1 - 0.5
    assert task.info(state, later)["heading_error"] == pytest.approx(-1.5, abs=1e-15)
    assert task.terminal(state, later) is None


def test_swim_to_target_reaches_or_leaves_the_tank():
    task = SwimToTarget()
    state = SwimToTargetState((2.0, 1.0), 1.0)
    near = at(1.9, 1.0)
    terms = task.reward(state, near, (0.0, 1.0))
    assert task.terminal(state, near) == "reached" and terms["reached"] == 10.0
    assert terms["progress"] == pytest.approx(10.0 * 0.9, abs=1e-12)
    assert terms["time"] == -0.01 and terms["left_tank"] == 0.0
    after = task.transition(state, near)
    assert after.goal == (2.0, 1.0) and after.last == pytest.approx(0.1, abs=1e-15)
    out = at(3.05, 1.0)
    assert task.terminal(state, out) == "left-tank"
    assert task.reward(state, out, (0.0, 1.0))["left_tank"] == -10.0
    assert task.terminal(state, at(1.0, 1.0)) is None


def test_path_follow_switches_one_waypoint_per_step_and_finishes():
    task = PathFollow(n_waypoints=2, tank=Tank((0.0, 3.0), (0.0, 2.0)))
    route = Route(((0.5, 0.5), (2.0, 0.5), (2.0, 1.5)), task.acceptance, last_circle=True)
    state = PathFollowState(route)
    o = at(1.8, 0.6)  # inside waypoint 1's circle, 1.3 m along, 0.1 m left
    terms = task.reward(state, o, (0.0, 1.0))
    assert terms["progress"] == pytest.approx(13.0, abs=1e-12)
    assert terms["cross_track"] == pytest.approx(-0.01, abs=1e-15)
    assert terms["waypoint"] == 5.0 and terms["left_tank"] == 0.0
    state = task.transition(state, o)
    assert state.segment == 1 and state.along == pytest.approx(0.1, abs=1e-15)
    assert task.observation(state, o)["fraction_reached"] == 0.5
    # within both waypoints' circles at once: still one waypoint in this step
    both = PathFollowState(Route(((0.5, 0.5), (2.0, 0.5), (2.0, 0.9)), 0.45, True))
    assert task.transition(both, at(2.0, 0.7)).segment == 1
    # the last waypoint has a circle here: finished, no penalty even outside the tank
    end = PathFollowState(Route(((0.5, 0.5), (2.0, 0.5), (2.9, 0.5)), 0.45, True), 1)
    o = at(3.1, 0.5)
    assert task.terminal(task.transition(end, o), o) == "finished"
    assert task.reward(end, o, (0.0, 1.0))["left_tank"] == 0.0
    assert task.terminal(state, at(1.0, -0.1)) == "left-tank"


def test_bad_task_fields_are_refused_naming_the_field():
    with pytest.raises(ValueError, match=r"^w_turn: .*-1\.0"):
        HeadingHold(w_turn=-1.0)
    with pytest.raises(ValueError, match=r"^n_waypoints: .*0"):
        PathFollow(n_waypoints=0)
    with pytest.raises(ValueError, match=r"^episode_time: "):
        SwimToTarget(episode_time=0.0)


def test_the_docs_reward_table_is_written_from_the_terms():
    # regenerate the block of docs/control.md with foldfin.envs.tasks.reward_table()
    doc = (Path(__file__).resolve().parents[2] / "docs" / "control.md").read_text("utf-8")
    block = re.search(r"<!-- reward terms: [^\n]*-->\n(.*?)<!-- end of reward terms -->", doc,
                      re.S)
    assert block and block.group(1) == reward_table()
    assert "| `PathFollow` | `cross_track` | `w_cross` | 0.1 |" in reward_table()
