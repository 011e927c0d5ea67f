"""The tasks' reward terms and observations on hand-made observations whose values tell
right from wrong: progress that gains and loses, an action with unequal components, a
heading that is not 0."""

from __future__ import annotations

import math

import pytest

from foldfin.control.guidance import Route
from foldfin.control.plant import Observation
from foldfin.envs.tasks import (
    HeadingHold,
    HeadingHoldState,
    PathFollow,
    PathFollowState,
    SwimToTarget,
    SwimToTargetState,
)

# Tolerances: rel 1e-12 to 1e-15 allow only the rounding of the few floating-point
# operations between the inputs and the value (a few ulp); each planted bug moves the
# value by 10 % or more.


def obs(x=0.0, y=0.0, psi=0.0, t=1.0):
    return Observation(t, x, y, psi, 0.1, 0.0, 0.0)


def test_swim_to_target_rewards_getting_closer_and_penalises_moving_away():
    task = SwimToTarget(w_progress=10.0)
    prev = SwimToTargetState(goal=(2.0, 1.0), last=1.0)
    # the robot 0.8 m from the goal after the step: 0.2 m gained
    closer = task.reward(prev, obs(1.2, 1.0), (0.0, 1.0))["progress"]
    assert closer == pytest.approx(10.0 * 0.2, rel=1e-12)
    farther = task.reward(prev, obs(0.7, 1.0), (0.0, 1.0))["progress"]
    assert farther == pytest.approx(-10.0 * 0.3, rel=1e-12)


def test_path_follow_rewards_along_track_progress_with_its_sign():
    task = PathFollow(w_progress=10.0)
    route = Route(((0.5, 1.0), (2.5, 1.0)), 0.45, last_circle=True)
    prev = PathFollowState(route, 0, along=0.5)
    ahead = task.reward(prev, obs(1.25, 1.0), (0.0, 1.0))["progress"]  # along 0.75
    assert ahead == pytest.approx(10.0 * 0.25, rel=1e-12)
    back = task.reward(prev, obs(0.75, 1.0), (0.0, 1.0))["progress"]  # along 0.25
    assert back == pytest.approx(-10.0 * 0.25, rel=1e-12)


def test_heading_hold_penalises_the_turn_component_of_the_action():
    task = HeadingHold(w_turn=0.05)
    state = HeadingHoldState((0.0, 0.0))
    # turn 0.3, throttle 0.9: the penalty is the turn's square, not the throttle's
    terms = task.reward(state, obs(), (0.3, 0.9))
    assert terms["turn"] == pytest.approx(-0.05 * 0.09, rel=1e-12)
    assert task.reward(state, obs(), (0.0, 0.9))["turn"] == 0.0


@pytest.mark.parametrize(("psi", "expected"), [
    (math.pi / 2, (1.0, -1.0)),   # facing +y: the goal (1, 1) ahead 1 m and 1 m to the right
    (-math.pi / 2, (-1.0, 1.0)),  # facing -y: behind and to the left
    (math.pi / 6, (math.cos(math.pi / 6) + 0.5, math.cos(math.pi / 6) - 0.5)),
])
def test_the_target_is_seen_in_the_body_frame_rotated_by_minus_the_heading(psi, expected):
    task = SwimToTarget()
    state = SwimToTargetState(goal=(2.0, 2.0), last=1.0)
    o = task.observation(state, obs(1.0, 1.0, psi))
    assert (o["target_x"], o["target_y"]) == pytest.approx(expected, abs=1e-12)
    assert o["distance"] == pytest.approx(math.sqrt(2.0), rel=1e-15)
