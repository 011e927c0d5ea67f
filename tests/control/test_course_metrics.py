"""CourseMetrics: one table of fields with their units, and ``to_dict`` giving exactly the
metrics.json of a path course and of a heading course (keys, order, values)."""

import dataclasses
import json
import math
from pathlib import Path

from foldfin.control import CourseMetrics
from foldfin.control.scoring import HeadingStep, StepResponse
from foldfin.formats.jsonable import jsonable

EXPECTED = Path(__file__).resolve().parents[1] / "data" / "course_metrics"
"""Recorded metrics.json files of two short courses (tests/cli/test_run_course.py runs them)."""


def from_json(doc):
    """The CourseMetrics a metrics.json describes (every field the dataclass knows)."""
    doc = dict(doc)
    if "steps" in doc:
        doc["steps"] = tuple(
            HeadingStep(StepResponse(s["start_s"], s["size_deg"], s["rise_time_s"],
                                     s["settling_time_s"], s["overshoot_pct"]),
                        s["nominal_deg"]) for s in doc["steps"])
    return CourseMetrics(**doc)


def test_to_dict_is_the_metrics_json_of_either_course_kind():
    for name, absent in (("short_path", "steps"), ("short_heading", "waypoints")):
        doc = json.loads((EXPECTED / f"{name}.json").read_text())
        metrics = from_json(doc)
        got = metrics.to_dict()
        assert list(got) == list(doc), name  # the same keys in the same order
        assert jsonable(got) == doc, name
        assert absent not in got and getattr(metrics, absent) is None


def test_every_number_has_its_unit_in_one_table():
    units = CourseMetrics.units()
    assert units == {"control_period_s": "s", "duration_s": "s", "energy_j": "J",
                     "distance_m": "m", "waypoints": "1", "waypoints_reached": "1",
                     "time_to_finish_s": "s", "cross_track_rms_m": "m",
                     "cross_track_max_m": "m", "cross_track_polyline_rms_m": "m",
                     "settling_time_90deg_s": "s", "settling_s": "s", "overshoot": "1",
                     "depth_settling_s": "s", "depth_rms_m": "m", "depth_max_error_m": "m",
                     "pitch_max_deg": "deg"}
    suffix = {"s": "_s", "m": "_m", "J": "_j", "deg": "_deg"}
    for name, unit in units.items():  # the unit the key spells
        assert unit == "1" or name.endswith(suffix[unit]), name
    text = {f.name for f in dataclasses.fields(CourseMetrics)} - set(units)
    assert text == {"outcome", "message", "controller", "gains", "apply", "steps"}


def test_a_nan_metric_stays_nan_and_is_written_as_null():
    metrics = CourseMetrics("timed-out", "", "alos", {"kp": 2.0}, 0.1, "immediate", 1.0, 0.5,
                            0.2, waypoints=2, waypoints_reached=1, time_to_finish_s=math.nan,
                            cross_track_rms_m=0.1, cross_track_max_m=0.2)
    assert math.isnan(metrics.to_dict()["time_to_finish_s"])
    assert jsonable(metrics.to_dict())["time_to_finish_s"] is None
