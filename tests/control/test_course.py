"""COURSE.toml: a mistake planted at any field of its schema is refused in one line naming
the field (the property test of tests/test_input_schemas.py on the course's schema), and the
loader's own checks."""

import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_input_schemas import CLI_PROPERTY, PROPERTY, mistakes
from typer.testing import CliRunner

from foldfin import cli
from foldfin.control.course import COURSE_FILE, load_course
from foldfin.formats import toml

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
        assert "\n" not in text and text.startswith("course.toml: ") and field in text, \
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
