"""Behaviour the mutation campaign found untested in ``control/``, on values that tell right
from wrong."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_course import COURSE

from foldfin.control.course import Course, load_course
from foldfin.control.guidance import Route
from foldfin.control.run import LoopLog, score_course
from foldfin.control.scoring import step_response
from foldfin.formats import toml


def test_a_step_response_is_measured_inside_its_window_only():
    # a 90 degree step at 2 s reached by a 2 s ramp, then a jump back to 0 at the window's
    # end (the next step): only [start, end] is measured
    dt, start, end, target = 0.01, 2.0, 6.0, math.pi / 2
    t = np.round(np.arange(0.0, 10.0 + dt / 2, dt), 10)
    psi = np.where(t < start, 0.0, target * np.minimum(1.0, (t - start) / 2.0))
    psi = np.where(t > end, 0.0, psi)
    r = step_response(t, psi, target, start, end)
    assert r.size_deg == pytest.approx(90.0, rel=1e-12)  # round-off of degrees() only
    # one sample (dt) either way: where a sample lands on a threshold is round-off;
    # 10 % to 90 % of a 2 s ramp is 1.6 s, and the last entry into the 5 degree band is at
    # 85 / 90 of the ramp (1.889 s, so the sample 1.89 s); the window after `end` has no
    # rise at all and never enters the band
    assert r.rise_time == pytest.approx(1.6, abs=1.01 * dt)
    assert r.settling_time == pytest.approx(1.89, abs=1.01 * dt)
    assert r.overshoot_pct == 0.0


def test_the_distance_to_a_waypoint_is_to_the_end_of_its_segment():
    route = Route(((0.0, 0.0), (2.0, 0.0), (2.0, 2.0)), 0.45)
    # exact: a hypot of a few representable values
    assert route.to_waypoint(0, 0.5, 0.0) == 1.5  # (2, 0), not the start (0, 0)
    assert route.to_waypoint(1, 2.0, 0.5) == 1.5  # (2, 2), not (2, 0)
    assert route.to_waypoint(7, 2.0, 1.0) == 1.0  # past the last: the last segment's end


def _course(tmp_path, controller: dict) -> Course:
    path = tmp_path / "course.toml"
    path.write_text(toml.dumps({**COURSE, "controller": controller}), encoding="utf-8")
    return load_course(path)


def test_a_stroke_applied_control_period_that_divides_the_stroke_is_accepted(tmp_path):
    config = _course(tmp_path, COURSE["controller"]).config
    stroke = config.drive.period  # 1 / 0.75 Hz
    quarter = _course(tmp_path, {"name": "alos", "apply": "stroke",
                                 "control_period": stroke / 4})
    assert quarter.control_period == stroke / 4 and quarter.apply == "stroke"
    with pytest.raises(ValueError, match="controller.control_period: with apply"):
        _course(tmp_path, {"name": "alos", "apply": "stroke", "control_period": stroke / 3.5})


class _Record:
    """The channels score_course reads, for a run from (0.5, 1.3) to (0.8, 0.5)."""

    message = ""

    def __init__(self):
        self.time = np.array([0.0, 1.0, 2.0])
        self._channels = {"X": np.array([0.5, 0.6, 0.8]), "Y": np.array([1.3, 0.9, 0.5]),
                          "power_in": np.zeros(3), "psi": np.zeros(3)}

    def __getitem__(self, name):
        return self._channels[name]


def test_the_waypoints_reached_are_counted_at_the_last_sample(tmp_path):
    # the run ends 0.2 m from the first waypoint (1.0, 0.5), inside its 0.45 m circle: one
    # reached; the last X with the first Y, (0.8, 1.3), is 0.82 m from it and short of it
    # along the segment, so reading the wrong sample gives none
    course = _course(tmp_path, COURSE["controller"])
    assert course.make_controller().guidance(0.8, 1.3)[0] == 0
    metrics = score_course(course, course.make_controller(), _Record(), "finished",
                           LoopLog())
    assert metrics.waypoints_reached == 1
