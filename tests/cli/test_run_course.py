"""``foldfin run-course``: a short course end to end (its metrics.json bitwise the recorded
one), the deprecated ``track-path`` alias, and every bad course refused in one line naming the
field, with nothing written."""

import json
from pathlib import Path

import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli

SHORT_PATH = """
title = "short"
time_limit = 12.0
waypoints = [[1.2, 0.5], [1.6, 0.9]]
[fixed]
run.sample_rate = 20.0
[start]
x = 0.5
y = 0.5
[tank]
x = [0.0, 3.0]
y = [0.0, 2.0]
[controller]
name = "alos"
control_period = 0.1
[controller.gains]
kp = 2.0
"""

SHORT_HEADING = """
title = "short heading"
time_limit = 12.0
headings = [[0.0, 0.0], [2.0, 90.0]]
[fixed]
run.sample_rate = 20.0
[controller]
name = "heading-pid"
control_period = 0.1
"""

EXPECTED = Path(__file__).resolve().parents[1] / "data" / "course_metrics"
"""The metrics.json of SHORT_PATH and SHORT_HEADING, recorded: every key and value (floats
compared exactly, as the goldens are) must come back."""


def invoke(*args):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


def test_a_short_course_writes_its_record_metrics_and_figures(tmp_path):
    course = tmp_path / "course.toml"
    course.write_text(SHORT_PATH)
    out = tmp_path / "out"
    result = invoke("run-course", str(course), "--out", str(out), "--plot", "--json")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    expected = json.loads((EXPECTED / "short_path.json").read_text())
    written = json.loads((out / "metrics.json").read_text())
    assert list(written) == list(expected) and written == expected
    assert metrics == expected
    assert metrics["controller"] == "alos" and metrics["waypoints"] == 2
    assert metrics["outcome"] in ("finished", "timed-out")
    assert metrics["cross_track_rms_m"] >= 0 and metrics["energy_j"] > 0
    for name in ("run/timeseries.parquet", "run/result.json", "control.csv", "metrics.json",
                 "path.png", "heading.png"):
        assert (out / name).is_file(), name
    from foldfin.result import Result

    record = Result.load(out / "run")
    assert "amplitude_L" in record.names and record.units["frequency"] == "Hz"
    text = invoke("run-course", str(course), "--out", str(tmp_path / "o2"))
    assert text.exit_code == 0 and "cross_track_rms_m" in text.stdout
    # the printed units are the dataclass's
    assert f"  energy_j: {expected['energy_j']:.4g} J\n" in text.stdout
    assert f"  cross_track_max_m: {expected['cross_track_max_m']:.4g} m\n" in text.stdout
    assert "  waypoints: 2\n" in text.stdout


def test_track_path_is_a_deprecated_alias_of_run_course(tmp_path):
    course = tmp_path / "course.toml"
    course.write_text(SHORT_HEADING)
    out = tmp_path / "out"
    result = invoke("track-path", str(course), "--out", str(out))
    assert result.exit_code == 0, result.output
    warning = "warning: foldfin track-path is deprecated; use foldfin run-course"
    assert result.stderr.splitlines() == [warning]
    expected = json.loads((EXPECTED / "short_heading.json").read_text())
    written = json.loads((out / "metrics.json").read_text())
    assert list(written) == list(expected) and written == expected
    assert "  step 1 at 2 s (+90 deg): rise 3.90 s, settling 4.85 s" in result.stdout
    assert "  settling_time_90deg_s: 4.85 s\n" in result.stdout
    assert sorted(p.name for p in out.iterdir()) == [".foldfin-output", "control.csv",
                                                     "metrics.json", "run"]
    assert "foldfin run-course" in (out / ".foldfin-output").read_text()
    # a bad course: the same refusal and exit status, after the warning
    course.write_text(SHORT_HEADING.replace('"heading-pid"', '"mpc"'))
    refused = invoke("track-path", str(course), "--out", str(tmp_path / "o2"))
    assert refused.exit_code == 2 and refused.stdout == ""
    lines = refused.stderr.splitlines()
    assert lines[0] == warning and len(lines) == 2
    assert lines[1].startswith(f"error: {course}: controller.name")
    assert not (tmp_path / "o2").exists()
    help_text = invoke("--help").stdout
    assert "run-course" in help_text and "track-path" not in help_text


def test_the_examples_parse():
    from pathlib import Path

    from foldfin.control import load_course

    root = Path(__file__).resolve().parents[2] / "examples"
    square = load_course(root / "course_square.toml")
    assert square.kind == "path" and len(square.waypoints) == 4 and square.tank
    steps = load_course(root / "heading_steps.toml")
    assert steps.kind == "heading" and steps.controller == "heading-pid"


BAD = [
    ('name = "alos"', 'name = "mpc"', "controller.name"),
    ("kp = 2.0", "kq = 2.0", "controller.gains.kq"),
    ("kp = 2.0", "kp = -1.0", "controller.gains.kp"),
    ("waypoints = [[1.2, 0.5], [1.6, 0.9]]", "waypoints = [[1.2, 0.5]]", "waypoints"),
    ("[1.6, 0.9]]", "[3.6, 0.9]]", "waypoints[2]"),
    ("control_period = 0.1", "control_period = 0.0001", "controller.control_period"),
    ("control_period = 0.1", 'control_period = 0.3\napply = "stroke"',
     "controller.control_period"),
    ('name = "alos"\ncontrol_period = 0.1\n[controller.gains]\nkp = 2.0',
     'name = "open-loop"\ncontrol_period = 0.1', "controller.control_period"),
    ("x = 0.5", "x = -0.5", "start"),
    ("time_limit = 12.0", "time_limit = -1.0", "time_limit"),
    ("time_limit = 12.0", "time_limit = 1e9", "time_limit"),  # memory of the record
    ('name = "alos"', 'name = "heading-pid"', "controller.name"),
    ("waypoints = [[1.2, 0.5], [1.6, 0.9]]", "headings = [[0.0, 10.0]]", "waypoints"),
]


@pytest.mark.parametrize(("old", "new", "field"), BAD, ids=[b[2] + ":" + b[1][:12] for b in BAD])
def test_a_bad_course_is_refused_in_one_line_naming_the_field(tmp_path, old, new, field):
    assert old in SHORT_PATH
    course = tmp_path / "course.toml"
    course.write_text(SHORT_PATH.replace(old, new, 1))
    out = tmp_path / "out"
    result = invoke("run-course", str(course), "--out", str(out))
    assert_refused(result, f"course.toml: {field}", quiet_stdout=True)
    assert not out.exists()  # nothing written
