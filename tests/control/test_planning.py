"""The planner (:mod:`foldfin.control.planning`): fillets and Dubins paths tangent, continuous
and never tighter than the turn radius; and the frame on an arc (analytic on a circle)."""

import math

import numpy as np
import pytest

from foldfin.control.guidance import Arc, Line
from foldfin.control.planning import (
    dubins,
    dubins_waypoints,
    fillet,
    guidance_from_table,
    lane_path,
)
from foldfin.control.rate_law import curve_command

R = 0.4  # m, a turn radius of the robot's order (0.34 m measured for T2 at 0.75 Hz)
TIGHT = 1e-9  # m or rad: joints are computed in closed form, so only rounding separates them


def _direction(piece, end: bool) -> float:
    """The path angle at the piece's start or end, rad."""
    if isinstance(piece, Line):
        return math.atan2(piece.end[1] - piece.start[1], piece.end[0] - piece.start[0])
    angle = piece.phase + (piece.turn * piece.sweep if end else 0.0)
    return angle + piece.turn * 0.5 * math.pi


def _check_continuous(pieces, radius):
    for a, b in zip(pieces, pieces[1:]):
        assert math.dist(a.end, b.start) < TIGHT  # no gap
        turn = (_direction(b, False) - _direction(a, True) + math.pi) % (2 * math.pi) - math.pi
        assert abs(turn) < TIGHT  # tangent: the path angle is continuous
    for piece in pieces:
        if isinstance(piece, Arc):
            assert piece.radius >= radius - TIGHT


@pytest.mark.parametrize("corner_deg", [60, 90, 120])
def test_a_fillet_is_tangent_to_both_segments_at_the_turn_radius(corner_deg):
    turn = math.radians(corner_deg)
    points = [(0.0, 0.0), (2.0, 0.0), (2.0 + 2.0 * math.cos(turn), 2.0 * math.sin(turn))]
    path = fillet(points, R)
    kinds = [type(p).__name__ for p in path.pieces]
    assert kinds == ["Line", "Arc", "Line"]
    arc = path.pieces[1]
    assert arc.sweep == pytest.approx(turn, abs=TIGHT) and arc.turn == 1
    # the tangent points lie R tan(turn / 2) from the corner on both segments
    t = R * math.tan(turn / 2)
    assert math.dist(arc.start, points[1]) == pytest.approx(t, abs=TIGHT)
    assert math.dist(arc.end, points[1]) == pytest.approx(t, abs=TIGHT)
    assert path.pieces[0].start == points[0] and path.pieces[-1].end == points[-1]
    _check_continuous(path.pieces, R)
    assert path.marks == (0, 1, 2)


def test_a_corner_too_sharp_for_its_segments_is_refused_naming_it():
    # a U-turn on lanes 0.2 m apart: two 90 degree corners 0.2 m apart need 2 R = 0.8 m
    with pytest.raises(ValueError, match=r"guidance.path: the corner at waypoint \d turns 90"):
        fillet([(0.0, 0.0), (2.0, 0.0), (2.0, 0.2), (0.0, 0.2)], R)


@pytest.mark.parametrize(("start", "goal"), [
    ((0.0, 0.0, 0.0), (2.0, 0.2, math.pi)),        # a U-turn onto a lane 0.2 m away
    ((0.0, 0.0, 0.0), (1.5, 0.5, 0.0)),            # a lane change (S-turn)
    ((0.0, 0.0, 0.0), (0.3, 0.1, 0.0)),            # closer than a turning diameter
    ((1.0, 1.0, 2.0), (0.2, -0.4, -1.0)),
])
def test_a_dubins_path_reaches_the_goal_pose_through_tangent_pieces(start, goal):
    pieces = dubins(start, goal, R)
    _check_continuous(pieces, R)
    assert math.dist(pieces[0].start, start[:2]) < TIGHT
    assert math.dist(pieces[-1].end, goal[:2]) < 1e-7  # closed forms via acos and atan2
    heading = (_direction(pieces[-1], True) - goal[2] + math.pi) % (2 * math.pi) - math.pi
    assert abs(heading) < 1e-7


def test_a_dubins_u_turn_between_close_lanes_turns_half_a_turn_without_a_loop():
    path = lane_path((((0.0, 0.0), (2.0, 0.0)), ((2.0, 0.2), (0.0, 0.2))), R)
    _check_continuous(path.pieces, R)
    winding = sum(p.turn * p.sweep for p in path.pieces if isinstance(p, Arc))
    assert winding == pytest.approx(math.pi, abs=1e-7)  # net half turn, nothing wound more
    assert path.marks[-1] == 3 and path.waypoints_reached(path.segments) == 3


def test_dubins_through_waypoints_is_continuous():
    path = dubins_waypoints([(0.0, 0.0), (1.0, 0.0), (1.5, 1.0), (0.0, 1.2)], R)
    _check_continuous(path.pieces, R)
    assert path.marks[-1] == 3


def test_the_frame_on_an_arc_is_the_circle_s_polar_frame():
    # a left (counter-clockwise) quarter circle of radius 1 about the origin from (1, 0)
    arc = Arc((0.0, 0.0), 1.0, 0.0, 0.5 * math.pi, 1)
    angle = 0.3
    for r in (0.8, 1.0, 1.25):
        pi_p, along, cross = arc.frame(r * math.cos(angle), r * math.sin(angle))
        assert pi_p == pytest.approx(angle + 0.5 * math.pi, abs=1e-12)  # the tangent
        assert along == pytest.approx(angle, abs=1e-12)  # R times the angle, R = 1
        assert cross == pytest.approx(1.0 - r, abs=1e-12)  # inside a left turn is left
    right = Arc((0.0, 0.0), 1.0, 0.5 * math.pi, 0.5 * math.pi, -1)  # the same quarter, clockwise
    _, along, cross = right.frame(1.25 * math.cos(angle), 1.25 * math.sin(angle))
    assert along == pytest.approx(0.5 * math.pi - angle, abs=1e-12)
    assert cross == pytest.approx(0.25, abs=1e-12)  # outside a right turn is left
    x, y = np.array([0.0, 2.0, 0.5]), np.array([1.5, 0.0, -1.0])
    # on the circle within the arc 0.5; (2, 0) 1 beyond the circle at the arc's start;
    # (0.5, -1) before the start: the distance to the end point (1, 0)
    assert arc.distance(x, y) == pytest.approx([0.5, 1.0, math.hypot(0.5, 1.0)], abs=1e-12)


def test_the_guidance_table_refuses_a_line_with_a_path_start():
    with pytest.raises(ValueError, match="course.toml: guidance.path_start: a line"):
        guidance_from_table({"line": [[0.0, 0.0], [1.0, 0.0]], "path_start": [0.0, 0.5]},
                            "course.toml")
    g = guidance_from_table({"line": [[0.0, 0.5], [2.0, 0.5]], "turn_radius_m": 0.4},
                            "course.toml")
    assert g.waypoints == ((2.0, 0.5),) and g.start((0.0, 0.0)) == (0.0, 0.5)


def test_the_turn_command_inverts_the_measured_curve_and_keeps_the_turn_s_side():
    curve = ((0.0, 0.5, 0.75), (0.0, 2.4, 3.3))  # u -> kappa 1/m, of T2's shape
    assert curve_command(curve, 1.2) == pytest.approx(0.25, abs=1e-12)  # halfway to u = 0.5
    assert curve_command(curve, -2.85) == pytest.approx(-0.625, abs=1e-12)  # a right turn
    assert curve_command(curve, 9.0) == 0.75  # beyond the tightest turn: its command


def test_the_curvature_ahead_walks_into_the_next_pieces():
    path = fillet([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)], R)
    line_length = path.pieces[0].length  # 2 - R
    assert path.curvature(0, line_length - 0.3, 0.2) == 0.0  # still on the line
    assert path.curvature(0, line_length - 0.1, 0.2) == pytest.approx(1 / R)  # the arc
    assert path.curvature(0, line_length - 0.1, 10.0) == 0.0  # past it: the last line
