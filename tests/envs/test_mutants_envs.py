"""Behaviour the mutation campaign found untested in ``envs/``: the path-following baseline's
line-of-sight angle and the region a wall margin leaves for the waypoints, on values that
tell right from wrong (a cross-track error other than 0, a tank that is not square)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from foldfin.control.controllers import ALOS  # noqa: E402
from foldfin.envs import FinEnv, HeadingHold, PathFollow  # noqa: E402
from foldfin.envs.baselines import scripted_policy  # noqa: E402
from foldfin.envs.tasks import SPACING_COVER, TANK  # noqa: E402


def _first_command(env: FinEnv, named: dict[str, float]) -> float:
    policy = scripted_policy(env, "scripted")
    policy.reset()
    obs = np.array([named.get(n, 0.0) for n in env.task.OBS_NAMES], dtype=np.float64)
    return float(policy(obs)[0])


def test_the_path_baseline_steers_by_the_line_of_sight_angle_of_the_cross_track_error():
    # a cross-track error e on a path along x asks for the heading -atan(e / lookahead):
    # the same command as no cross-track error on a path at that angle
    env = FinEnv(PathFollow())
    e = 0.01
    angle = -math.atan(e / ALOS.GAINS["lookahead"])
    off_track = _first_command(env, {"cross_track": e, "sin_path_angle": 0.0,
                                     "cos_path_angle": 1.0})
    turned = _first_command(env, {"cross_track": 0.0, "sin_path_angle": math.sin(angle),
                                  "cos_path_angle": math.cos(angle)})
    assert 0.0 < abs(off_track) < 1.0  # a command the clip leaves alone
    # rel 1e-9: atan2(sin a, cos a) gives a back to a few ulp, which the loop's few
    # operations scale by their gains; e * lookahead for e / lookahead moves it by 98 %
    assert off_track == pytest.approx(turned, rel=1e-9)


def test_the_waypoint_spacing_is_bounded_by_the_region_both_margins_leave():
    # the 3 m x 2 m tank at margin 0.45 m leaves 2.1 m x 1.1 m (the margin off both ends of
    # both sides); a spacing just over what that region holds is refused, just under accepted
    (x0, x1), (y0, y1) = TANK.x, TANK.y
    margin = 0.45
    most = math.sqrt(SPACING_COVER * (x1 - x0 - 2 * margin) * (y1 - y0 - 2 * margin)
                     / math.pi)
    # 1 % either side: far above the rounding of the bound, far below the 19 % by which
    # the bound grows if the margin is taken off one side only
    PathFollow(margin=margin, spacing=0.99 * most)
    with pytest.raises(ValueError, match=r"^spacing: .* 2\.1 m x 1\.1 m"):
        PathFollow(margin=margin, spacing=1.01 * most)


def test_each_step_advances_the_plant_by_one_control_period():
    # a control period other than 1 s tells steps * period from steps / period
    env = FinEnv(HeadingHold(episode_time=2.0), control_period=0.25)
    env.reset(seed=0)
    for k in range(1, 4):
        info = env.step(np.array([0.0, 1.0], dtype=np.float32))[4]
        # rel 1e-12: the plant lands on the requested time up to its round-off
        assert info["t"] == pytest.approx(0.25 * k, rel=1e-12)


def test_the_straight_baseline_is_full_throttle_and_no_turn():
    env = FinEnv(HeadingHold())
    action = scripted_policy(env, "straight")(np.zeros(len(env.task.OBS_NAMES)))
    assert action.tolist() == [0.0, 1.0]
