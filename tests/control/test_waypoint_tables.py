"""A COURSE.toml's ``[[waypoint]]`` tables (x, y and an optional depth each) are the
``waypoints`` list they stand for: the same course and, in 3-D, bitwise the same run."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from course_text import given_turns

from foldfin.control import run_course
from foldfin.control.course import course_from_dict

EXAMPLES = Path(__file__).parents[2] / "examples"


def tables_form(doc):
    """``doc`` with its ``waypoints`` list written as ``[[waypoint]]`` tables."""
    doc = dict(doc)
    doc["waypoint"] = [dict(zip(("x", "y", "depth"), p)) for p in doc.pop("waypoints")]
    return doc


def test_the_planar_square_is_the_same_course_in_both_forms():
    doc = tomllib.loads((EXAMPLES / "course_square.toml").read_text())
    assert all(len(p) == 2 for p in doc["waypoints"])
    listed = course_from_dict(doc, "square.toml", EXAMPLES)
    tabled = course_from_dict(tables_form(doc), "square.toml", EXAMPLES)
    assert tabled == listed and tabled.depth is None


def test_the_square_at_depth_runs_bitwise_the_same_in_both_forms(spatial_kernels_compiled):
    # examples/course_square_3d.toml over its first 2 s (the first leg and its depth loop), its
    # turns given, not measured (the forms of the waypoints are what differs): the same Course
    # must give the same run; a longer run would prove nothing more
    text = given_turns((EXAMPLES / "course_square_3d.toml").read_text())
    doc = tomllib.loads(text.replace("time_limit = 150.0", "time_limit = 2.0"))
    tabled_text = re.sub(r"(?m)^waypoints = .*$", "", text) + "".join(
        f"\n[[waypoint]]\nx = {x!r}\ny = {y!r}\ndepth = {d!r}\n" for x, y, d in doc["waypoints"])
    tabled_doc = tomllib.loads(tabled_text.replace("time_limit = 150.0", "time_limit = 2.0"))
    assert "waypoints" not in tabled_doc and len(tabled_doc["waypoint"]) == 4
    listed = course_from_dict(doc, "square_3d.toml", EXAMPLES)
    tabled = course_from_dict(tabled_doc, "square_3d.toml", EXAMPLES)
    assert tabled == listed and tabled.depth.depths == (0.3,) * 5
    a, b = run_course(listed), run_course(tabled)
    assert a.outcome == b.outcome
    for name in ("X", "Y", "depth", "pitch", "x_s"):
        assert np.array_equal(a.result[name], b.result[name]), name
    assert a.metrics.to_dict() == b.metrics.to_dict()


@pytest.mark.parametrize("change, message", [
    (lambda d: {**d, "waypoints": [[1.0, 1.0], [2.0, 1.0]]},
     "waypoint: give waypoints or [[waypoint]] tables, not both"),
    (lambda d: {**d, "waypoint": [d["waypoint"][0], {"x": 2.25, "y": 1.75}, *d["waypoint"][2:]]},
     "waypoint[2]: give a depth for every waypoint or for none"),
    (lambda d: {**d, "waypoint": [d["waypoint"][0], {**d["waypoint"][0], "depth": 0.4}]},
     "waypoint[2]: (2.25, 0.25) m repeats the point before it"),
    (lambda d: {**d, "waypoint": [{"x": 2.25}, *d["waypoint"][1:]]}, "waypoint[1].y: missing"),
    (lambda d: {**d, "waypoint": d["waypoint"][:1]}, "waypoint: expected at least 2 table(s)"),
])
def test_a_bad_waypoint_table_is_refused_by_its_name(change, message):
    doc = tables_form(tomllib.loads((EXAMPLES / "course_square_3d.toml").read_text()))
    with pytest.raises(ValueError, match=re.escape(f"square_3d.toml: {message}")):
        course_from_dict(change(doc), "square_3d.toml", EXAMPLES)
