"""Guidance (foldfin.control.guidance): the angle wrap, the segment frame against points
computed by hand, waypoint switching at the circle of acceptance and the segment's end, the
tank with a margin, and the users (ALOS, the course, the path-following task) on it."""

import math

import numpy as np
import pytest

from foldfin.control.guidance import Route, Tank, path_distance, segment_frame, wrap_angle

PI = math.pi


@pytest.mark.parametrize("angle, want", [
    (0.0, 0.0), (1.0, 1.0), (-1.0, -1.0),
    (PI, -PI),                   # +pi belongs to the other end: [-pi, pi)
    (-PI, -PI),
    (3 * PI, -PI), (-3 * PI, -PI),
    (1.5 * PI, -0.5 * PI), (-1.5 * PI, 0.5 * PI),
    (2 * PI + 0.25, 0.25), (-2 * PI - 0.25, -0.25), (40 * PI + 1.0, 1.0)])
def test_wrap_angle_lands_in_minus_pi_to_pi(angle, want):
    # the wrap adds and subtracts pi, so it is exact to a few ulps of the angles involved
    # (40 pi ~ 126 rad: its ulp is 1.4e-14), not bitwise
    assert wrap_angle(angle) == pytest.approx(want, abs=1e-13)
    assert -PI <= wrap_angle(angle) < PI


def test_wrap_angle_takes_arrays_and_keeps_every_value_in_range():
    angles = np.linspace(-20.0, 20.0, 4001)
    wrapped = wrap_angle(angles)
    assert np.all((wrapped >= -PI) & (wrapped < PI))
    # the same direction: the wrap only removes whole turns
    assert np.allclose(np.cos(wrapped), np.cos(angles), atol=1e-12)
    assert np.allclose(np.sin(wrapped), np.sin(angles), atol=1e-12)


def test_segment_frame_against_points_computed_by_hand():
    # along the x axis: along = x - x0, cross = y (left positive)
    assert segment_frame((1.0, 1.0), (3.0, 1.0), 2.5, 1.5) == (0.0, 1.5, 0.5)
    # up the y axis: pi_p = 90 deg, left of it is -x
    pi_p, along, cross = segment_frame((0.0, 0.0), (0.0, 2.0), 0.3, 0.8)
    assert pi_p == pytest.approx(PI / 2, abs=1e-15)
    # cos(pi/2) is 6e-17 in floating point, not 0: the products keep errors of ~1e-16 m
    assert along == pytest.approx(0.8, abs=1e-15) and cross == pytest.approx(-0.3, abs=1e-15)
    # the diagonal: the point (1, 0) is 1/sqrt(2) along and 1/sqrt(2) right of it
    pi_p, along, cross = segment_frame((0.0, 0.0), (1.0, 1.0), 1.0, 0.0)
    assert pi_p == pytest.approx(PI / 4, abs=1e-15)
    assert along == pytest.approx(math.sqrt(0.5), abs=1e-15)
    assert cross == pytest.approx(-math.sqrt(0.5), abs=1e-15)
    # behind the start, on a segment pointing to -x
    pi_p, along, cross = segment_frame((2.0, 0.0), (0.0, 0.0), 3.0, 0.5)
    assert pi_p == pytest.approx(PI, abs=1e-15)
    assert along == pytest.approx(-1.0, abs=1e-15) and cross == pytest.approx(-0.5, abs=1e-15)


ROUTE = Route(((0.0, 0.0), (2.0, 0.0), (2.0, 2.0)), acceptance=0.3)


def test_switching_at_the_circle_of_acceptance():
    assert not ROUTE.reached(0, 2.0 - 0.31, 0.0)          # just outside the circle
    assert ROUTE.reached(0, 2.0 - 0.29, 0.0)              # just inside
    assert ROUTE.reached(0, 1.8, 0.2)                     # 0.28 m away, off the line
    assert not ROUTE.reached(0, 1.6, 0.3)                 # 0.5 m away, short of the end
    assert ROUTE.switch(0, 1.8, 0.1) == 1


def test_switching_at_the_segments_end_and_the_last_waypoint():
    assert ROUTE.reached(0, 2.5, -1.5)                    # far off, but past the end
    assert ROUTE.switch(0, 2.5, -1.5) == 1
    # the last waypoint has no circle unless asked: only passing it counts
    assert not ROUTE.reached(1, 1.9, 1.9)
    assert ROUTE.reached(1, 1.0, 2.0)                     # along-track = its length
    circled = Route(ROUTE.points, ROUTE.acceptance, last_circle=True)
    assert circled.reached(1, 1.9, 1.9)
    # several switches at one point, and none past the last segment
    assert ROUTE.switch(0, 2.0, 2.5) == 2 == ROUTE.segments
    assert ROUTE.switch(2, 0.0, 0.0) == 2
    # past the end, the frame and the distance are the last segment's
    assert ROUTE.frame(2, 2.0, 1.0) == ROUTE.frame(1, 2.0, 1.0)
    assert ROUTE.to_waypoint(5, 2.0, 1.0) == 1.0


def test_a_route_needs_a_waypoint_and_a_radius():
    with pytest.raises(ValueError, match="waypoints"):
        Route(((0.0, 0.0),), 0.3)
    with pytest.raises(ValueError, match="acceptance.*-0.1"):
        Route(((0.0, 0.0), (1.0, 0.0)), -0.1)


def test_path_distance_is_the_nearest_point_of_any_segment():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    x = np.array([1.0, 3.0, 2.5, -1.0, 1.0])
    y = np.array([0.5, 1.0, -1.0, 0.0, 1.0])
    # above segment 1, right of segment 2, beyond the corner, behind the start, between both
    want = [0.5, 1.0, math.hypot(0.5, 1.0), 1.0, 1.0]
    assert path_distance(x, y, path) == pytest.approx(want, abs=1e-15)


TANK = Tank((0.0, 3.0), (0.0, 2.0))


def test_tank_inside_and_outside_with_margin():
    assert TANK.contains(1.5, 1.0) and TANK.contains(0.0, 2.0)    # the walls count as inside
    assert not TANK.contains(-0.01, 1.0) and not TANK.contains(1.0, 2.01)
    assert TANK.contains(0.25, 1.0, margin=0.2)
    assert not TANK.contains(0.15, 1.0, margin=0.2)
    assert not TANK.contains(1.5, 1.85, margin=0.2)
    assert str(TANK) == "x in [0, 3], y in [0, 2] m"


def test_tank_draws_inside_its_margin_and_refuses_empty_intervals():
    rng = np.random.default_rng(0)
    points = [TANK.draw(rng, 0.45) for _ in range(500)]
    assert all(TANK.contains(x, y, 0.45) for x, y in points)
    xs = [x for x, _ in points]
    assert min(xs) < 0.6 and max(xs) > 2.4  # the whole allowed width is drawn from
    with pytest.raises(ValueError, match=r"tank\.y: .*\[2, 1\]"):
        Tank((0.0, 3.0), (2.0, 1.0))
    with pytest.raises(ValueError, match=r"tank\.x"):
        Tank((0.0, math.inf), (0.0, 1.0))


def test_alos_and_the_path_following_task_switch_through_the_route():
    from foldfin.config.presets import get_config
    from foldfin.control.controllers import ALOS

    alos = ALOS(get_config("paper", "T2"), waypoints=[(2.0, 0.0), (2.0, 2.0)])
    assert alos.route == Route(((0.0, 0.0), (2.0, 0.0), (2.0, 2.0)), 0.45)
    for x, y in [(1.0, 0.1), (1.7, 0.1), (2.5, -1.0), (2.0, 2.5), (1.9, 1.9)]:
        k = alos.route.switch(0, x, y)
        pi_p, along, cross = alos.route.frame(k, x, y)
        assert alos.guidance(x, y) == (k, pi_p, cross, along)
