"""Planned paths followed closed loop: a U-turn between lanes closer than the robot's turning
diameter ends without a loop, and the shipped examples hold the issue's figure (slow)."""

import math
from pathlib import Path

import numpy as np
import pytest

from foldfin.control.course import course_from_dict, load_course
from foldfin.control.guidance import Arc
from foldfin.control.run import run_course

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _path_headings(controller) -> tuple[float, float]:
    """The smallest and largest path angle along the planned path (unwrapped, rad)."""
    heading = low = high = 0.0  # the lanes here start heading along +x
    for piece in controller.route.pieces:
        if isinstance(piece, Arc):
            heading += piece.turn * piece.sweep
            low, high = min(low, heading), max(high, heading)
    return low, high


def _no_loop(run, controller) -> None:
    low, high = _path_headings(controller)
    psi = np.asarray(run.result["psi"])
    # a loop winds the heading a full turn (2 pi) past the path's; a quarter turn allows
    # for the heading loop's overshoot on the arcs
    assert psi.min() > low - 0.5 * math.pi and psi.max() < high + 0.5 * math.pi


def test_a_u_turn_between_lanes_0_2_m_apart_ends_without_a_loop():
    course = course_from_dict({
        "time_limit": 45.0, "fixed": {"run.sample_rate": 10.0},
        "start": {"x": 0.3, "y": 0.5},
        "guidance": {"lanes": [[[0.3, 0.5], [0.7, 0.5]], [[0.7, 0.7], [0.3, 0.7]]],
                     "turn_margin": 1.5, "preview_m": 0.2},
        "controller": {"name": "alos", "gains": {"kp": 1.5, "kd": 1.0, "lookahead": 0.5}}},
        "uturn.toml")
    run = run_course(course)
    controller = course.make_controller()
    assert run.outcome == "finished" and run.metrics.waypoints_reached == 3
    _no_loop(run, controller)
    # the lanes are 0.2 m apart but the planned turn swings out by about its diameter: the
    # polyline score sees that swing, the planned one does not
    assert run.metrics.cross_track_polyline_rms_m > 2 * run.metrics.cross_track_rms_m


@pytest.mark.slow
@pytest.mark.parametrize("name", ["zigzag.toml", "lanes.toml"])
def test_the_examples_follow_their_planned_paths_within_5_cm(name):
    course = load_course(EXAMPLES / name)
    run = run_course(course)
    assert run.outcome == "finished"
    assert run.metrics.cross_track_rms_m <= 0.05  # the target, m RMS
