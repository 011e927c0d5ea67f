"""A path that need not begin at the robot: ``path_start`` and ``line`` in a course's
``[guidance]``, and the follower converging onto the first segment from beside it."""

import pytest

from foldfin.config import get_config
from foldfin.control.controllers import ALOS
from foldfin.control.course import course_from_dict
from foldfin.control.planning import Guidance

CONFIG = get_config("paper", "T2")


def test_a_line_beside_the_robot_is_its_path_and_its_cross_track_is_measured_from_it():
    course = course_from_dict({
        "time_limit": 10.0, "start": {"x": 0.0, "y": 0.0},
        "guidance": {"line": [[0.0, 0.3], [2.0, 0.3]]},
        "controller": {"name": "alos"}}, "course.toml")
    assert course.waypoints == ((2.0, 0.3),) and course.kind == "path"
    follower = course.make_controller()
    assert follower.path == ((0.0, 0.3), (2.0, 0.3))
    _, pi_p, e, _ = follower.guidance(0.0, 0.0)
    # the robot starts 0.3 m right of the line: e = -0.3 m, so psi_d turns it left onto it
    assert pi_p == 0.0 and e == pytest.approx(-0.3, abs=1e-15)


def test_path_start_moves_the_first_point_and_the_polyline_score_with_it():
    follower = ALOS(CONFIG, waypoints=[(2.0, 0.5), (2.0, 1.5)], start=(0.0, 0.0),
                    plan=Guidance(path_start=(0.5, 0.5)))
    assert follower.path[0] == (0.5, 0.5)
    planned, polyline = follower.cross_track([0.0], [0.0])
    assert planned[0] == pytest.approx(0.5 * 2 ** 0.5) == polyline[0]  # to (0.5, 0.5)
    assert not follower.planned and follower.waypoints_reached(1.0, 0.5) == 0


def test_a_bad_guidance_value_is_one_line_naming_its_field():
    with pytest.raises(ValueError, match=r"^course.toml: guidance.law: expected one of"):
        course_from_dict({"time_limit": 10.0, "waypoints": [[1, 0], [1, 1]],
                          "guidance": {"law": "pid"}, "controller": {"name": "alos"}},
                         "course.toml")
