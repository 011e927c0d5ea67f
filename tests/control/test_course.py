"""COURSE.toml: a mistake planted at any field of its schema is refused in one line naming
the field (the property test of tests/test_input_schemas.py on the course's schema), and the
loader's own checks."""

import copy
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_input_schemas import CLI_PROPERTY, PROPERTY, mistakes
from typer.testing import CliRunner

from foldfin import cli
from foldfin.control.course import COURSE_FILE, MAX_ANGLE_DEG, MAX_POINTS, load_course
from foldfin.formats import toml
from foldfin.model.command import MAX_AMPLITUDE

COURSE = {
    "title": "t", "preset": "paper", "fin": "T2", "time_limit": 10.0,
    "waypoints": [[1.0, 0.5], [1.5, 1.0]],
    "fixed": {"run": {"sample_rate": 20.0}},
    "start": {"x": 0.5, "y": 0.5, "heading_deg": 0.0},
    "tank": {"x": [0.0, 3.0], "y": [0.0, 2.0]},
    "controller": {"name": "alos", "control_period": 0.1, "apply": "immediate",
                   "gains": {"kp": 2.0}},
}


def test_the_valid_course_loads(tmp_path):
    path = tmp_path / "course.toml"
    path.write_text(toml.dumps(COURSE), encoding="utf-8")
    course = load_course(path)
    assert course.kind == "path" and course.config.run.sample_rate == 20.0
    assert course.make_controller().lookahead == 0.35  # the default, not given


@PROPERTY
@given(data=st.data())
def test_a_course_with_one_mistake_names_the_field(data):
    doc, field = data.draw(mistakes(COURSE_FILE, COURSE))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "course.toml"
        path.write_text(toml.dumps(doc), encoding="utf-8")
        with pytest.raises(ValueError) as info:
            load_course(path)
        text = str(info.value)
        assert "\n" not in text and text.startswith(f"{path}: ") and field in text, \
            (field, text)


@CLI_PROPERTY
@given(data=st.data())
def test_run_course_refuses_a_course_with_one_mistake_and_writes_nothing(data):
    doc, field = data.draw(mistakes(COURSE_FILE, COURSE))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "course.toml"
        path.write_text(toml.dumps(doc), encoding="utf-8")
        out = Path(tmp) / "out"
        result = CliRunner().invoke(cli.app, ["run-course", str(path), "--out", str(out)])
        assert result.exit_code == 2, (result.exit_code, result.output)
        lines = result.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and field in lines[0], \
            (field, result.stderr)
        assert not out.exists()  # refused before the output folder is made


def _refusal(tmp_path, doc) -> str:
    path = tmp_path / "course.toml"
    path.write_text(toml.dumps(doc), encoding="utf-8")
    with pytest.raises(ValueError) as info:
        load_course(path)
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{path}: "), text
    return text


HEADINGS = {**{k: v for k, v in COURSE.items() if k != "waypoints"},
            "headings": [[0.0, 0.0], [2.0, 45.0], [4.0, -30.0]],
            "controller": {"name": "heading-pid", "control_period": 0.1}}


def test_the_heading_course_loads(tmp_path):
    path = tmp_path / "course.toml"
    path.write_text(toml.dumps(HEADINGS), encoding="utf-8")
    assert load_course(path).kind == "heading"


@pytest.mark.parametrize("k", [0, 1, 2])
@pytest.mark.parametrize(("time", "angle", "needle"), [
    (-0.5, 0.0, "lies outside [0, time_limit = 10) s"),
    (10.0, 0.0, "lies outside [0, time_limit = 10) s"),   # the limit itself: never reached
    (1e12, 0.0, "lies outside"),
    (None, MAX_ANGLE_DEG + 1.0, "lies beyond +-1440 deg"),
    (None, -1e9, "lies beyond +-1440 deg"),
])
def test_every_heading_entry_is_bounded_in_time_and_angle(tmp_path, k, time, angle, needle):
    doc = copy.deepcopy(HEADINGS)
    entry = doc["headings"][k]
    doc["headings"][k] = [entry[0] if time is None else time, angle]
    if time is not None and k < 2:  # a later entry must still follow it
        doc["headings"] = doc["headings"][:k + 1]
    text = _refusal(tmp_path, doc)
    assert f"headings[{k + 1}]: " in text and needle in text, text


@pytest.mark.parametrize("k", [1, 2])
def test_heading_times_must_strictly_increase(tmp_path, k):
    doc = copy.deepcopy(HEADINGS)
    doc["headings"][k][0] = doc["headings"][k - 1][0]  # equal: not increasing
    text = _refusal(tmp_path, doc)
    assert f"headings[{k + 1}]: " in text and "times must increase" in text, text


@pytest.mark.parametrize("k", [0, 1])
def test_a_waypoint_repeating_the_point_before_it_is_refused(tmp_path, k):
    doc = copy.deepcopy(COURSE)
    before = [doc["start"]["x"], doc["start"]["y"]] if k == 0 else doc["waypoints"][k - 1]
    doc["waypoints"][k] = list(before)
    text = _refusal(tmp_path, doc)
    assert f"waypoints[{k + 1}]: " in text and "repeats the point before it" in text, text


def test_the_waypoint_count_is_bounded(tmp_path):
    doc = copy.deepcopy(COURSE)
    doc["waypoints"] = [[1.0 + 1e-3 * k, 1.0] for k in range(MAX_POINTS + 1)]
    assert "waypoints: expected 2 to 1000 item(s), got 1001" in _refusal(tmp_path, doc)
    doc["waypoints"] = doc["waypoints"][:MAX_POINTS]  # the bound itself loads
    path = tmp_path / "ok.toml"
    path.write_text(toml.dumps(doc), encoding="utf-8")
    assert len(load_course(path).waypoints) == MAX_POINTS


@pytest.mark.parametrize("doc", [COURSE, HEADINGS], ids=["alos", "heading-pid"])
def test_a_throttle_the_plant_cannot_take_is_refused_at_load(tmp_path, doc):
    doc = copy.deepcopy(doc)
    doc["controller"]["gains"] = {"throttle": MAX_AMPLITUDE * 1.01}
    assert "controller.gains.throttle: expected a number in (0, 2]" in _refusal(tmp_path, doc)
    doc["controller"]["gains"] = {"throttle": MAX_AMPLITUDE}  # the bound itself loads
    path = tmp_path / "ok.toml"
    path.write_text(toml.dumps(doc), encoding="utf-8")
    load_course(path)


@pytest.mark.parametrize("period", [10.5, 1e12])
def test_a_control_period_longer_than_the_time_limit_is_refused(tmp_path, period):
    doc = copy.deepcopy(HEADINGS)
    doc["controller"]["control_period"] = period
    text = _refusal(tmp_path, doc)
    assert "controller.control_period: " in text and "longer than the course's time_limit" \
        in text, text


def test_a_default_control_period_longer_than_the_time_limit_is_refused(tmp_path):
    # open loop acts once a stroke (1/0.75 Hz = 1.33 s) by default: a 1 s course has no room
    doc = {"preset": "paper", "fin": "T2", "time_limit": 1.0,
           "controller": {"name": "open-loop"}}
    text = _refusal(tmp_path, doc)
    assert "controller.control_period: 1.33333 s (the open-loop controller's default) is " \
        "longer than the course's time_limit = 1 s" in text, text
