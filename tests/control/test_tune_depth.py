"""``foldfin tune`` on the depth loop: ``depth.*`` gains reach the depth task of the courses
that have one, the depth metrics are objectives, the tuned depth gains file runs in a course
bitwise, a killed depth tuning resumes bitwise, and the shipped example runs at a small size."""

from __future__ import annotations

import math
import re
import sqlite3
import textwrap
import tomllib
from pathlib import Path

import pytest
from tune_app import invoke, kill_after_evaluations, rows, whole_tuning, write_tune

from foldfin.control import load_course, run_course
from foldfin.control.controllers import CONTROLLERS
from foldfin.control.course import course_from_dict
from foldfin.control.depth import DEPTH_GAINS
from foldfin.control.tuning import load_tune, tune_from_dict

EXAMPLES = Path(__file__).parents[2] / "examples"

# the dive of examples/dive.toml, shortened: 0.1 m -> 0.2 m at 1 s, 6 s at 20 samples/s on
# the six-DOF robot (a third of a second of CPU a run); kz and kp_slider tuned. The start
# (kz = 0.5 rad/m) is too slow to settle in 5 s: every candidate of kz in [2, 8] settles
DIVE = textwrap.dedent("""
    title = "tiny depth tuning"
    preset = "paper"
    fin = "T2"
    [fixed]
    run.sample_rate = 20.0
    body3d.slider_mass = 0.2
    [controller]
    name = "heading-pid"
    control_period = 0.1
    [[gain]]
    name = "depth.kz"
    low = 2.0
    high = 8.0
    start = 0.5
    [[gain]]
    name = "depth.kp_slider"
    low = 0.01
    high = 0.04
    [[course]]
    title = "0.1 m dive"
    time_limit = 6.0
    headings = [[0.0, 0.0]]
    start = { depth = 0.1 }
    [course.depth]
    actuator = "slider"
    schedule = [[0.0, 0.1], [1.0, 0.2]]
    gains = { kd_slider = 0.03 }
    [[objective]]
    metric = "depth_settling_s"
    goal = "min"
    [[objective]]
    metric = "depth_rms_m"
    goal = "min"
    [algorithm]
    population = 2
    budget = 4
    seed = 3
""")

HEADING_STEP = {"title": "45 degree step", "time_limit": 5.0,
                "headings": [[0.0, 0.0], [0.5, 45.0]]}


def write(tmp_path, text=DIVE, name="TUNE.toml"):
    return write_tune(tmp_path, text, name)


@pytest.fixture(scope="module")
def whole_depth_run(tmp_path_factory):
    """The outputs of one uninterrupted depth tuning of DIVE (one worker), shared."""
    return whole_tuning(tmp_path_factory.mktemp("whole_depth"), DIVE)


def test_depth_gains_reach_the_depth_task_and_only_it():
    doc = tomllib.loads(DIVE)
    doc["course"] = [*doc["course"], HEADING_STEP]
    doc["gain"] = [*doc["gain"], {"name": "kd", "low": 0.0, "high": 1.0}]
    problem = tune_from_dict(doc, "TUNE.toml")
    # the start: kz's own start, kp_slider the depth loop's default, kd the controller's
    assert problem.start_gains == {"depth.kz": 0.5, "depth.kp_slider": DEPTH_GAINS["kp_slider"],
                                   "kd": CONTROLLERS["heading-pid"].GAINS["kd"]}
    dive, step = problem.points({"depth.kz": 4.0, "depth.kp_slider": 0.03, "kd": 0.5})
    assert dive["depth"]["gains"] == {"kd_slider": 0.03, "kz": 4.0, "kp_slider": 0.03}
    assert dive["gains"] == step["gains"] == {"kd": 0.5}  # no depth gain among the heading's
    assert step["depth"] is None
    # a planar tuning's points are what they were: no depth key appears
    planar = tune_from_dict({**doc, "course": [HEADING_STEP],
                             "gain": [doc["gain"][-1]],
                             "objective": [{"metric": "rise_time_s", "goal": "min"}]},
                            "TUNE.toml")
    assert planar.points({"kd": 0.5}) == [step]


def test_a_depth_tuning_beats_its_start_and_its_depth_gains_file_runs_bitwise(whole_depth_run):
    start = rows(whole_depth_run / "start.csv")[0]
    assert start["feasible"] == "False" and start["depth_settling_s_max"] == ""  # NaN: never
    front = rows(whole_depth_run / "front.csv")
    assert front and all(math.isfinite(float(r["depth_settling_s_max"])) for r in front)
    assert not (whole_depth_run / "margins.csv").exists()  # the yaw model is the planar one
    tuned = tomllib.loads((whole_depth_run / "tuned_depth.toml").read_text())
    assert tuned["controller"] == "depth" and set(tuned["gains"]) == {"kz", "kp_slider",
                                                                     "kd_slider"}
    # a course reading tuned_depth.toml runs those gains to the tuning's very metrics
    course_file = whole_depth_run / "COURSE.toml"
    course_file.write_text(textwrap.dedent("""
        preset = "paper"
        fin = "T2"
        time_limit = 6.0
        headings = [[0.0, 0.0]]
        [fixed]
        run.sample_rate = 20.0
        body3d.slider_mass = 0.2
        [start]
        depth = 0.1
        [controller]
        name = "heading-pid"
        control_period = 0.1
        [depth]
        actuator = "slider"
        schedule = [[0.0, 0.1], [1.0, 0.2]]
        gains_file = "tuned_depth.toml"
    """))
    course = load_course(course_file)
    assert course.depth.gains == tuned["gains"]
    chosen = [r for r in rows(whole_depth_run / "candidates.csv")
              if float(r["depth.kz"]) == tuned["gains"]["kz"]
              and float(r["depth.kp_slider"]) == tuned["gains"]["kp_slider"]]
    assert len(chosen) == 1
    metrics = run_course(course).metrics
    # the tables write %.17g, which reads back as the very double
    assert metrics.depth_settling_s == float(chosen[0]["depth_settling_s_max"])
    assert metrics.depth_rms_m == float(chosen[0]["depth_rms_m_max"])


def test_a_killed_depth_tuning_resumes_to_bitwise_identical_tables(tmp_path, whole_depth_run):
    tune = write(tmp_path)
    out = tmp_path / "killed"
    stored = kill_after_evaluations(tune, out)
    assert 2 <= stored < 5, stored  # killed between runs: 4 candidates and the start are 5
    resumed = invoke(tune, "--workers", 1, "--no-progress", "--out", out)
    assert resumed.exit_code == 0, resumed.output
    for name in ("candidates.csv", "front.csv", "convergence.csv", "start.csv",
                 "tuned_depth.toml"):
        assert (out / name).read_bytes() == (whole_depth_run / name).read_bytes(), name
    with sqlite3.connect(out / "tune.sqlite") as conn:
        keys = [k for (k,) in conn.execute("SELECT key FROM log")]
    assert len(keys) == len(set(keys))  # nothing computed twice


@pytest.mark.parametrize(("change", "message"), [
    (lambda d: {**d, "gain": [{"name": "depth.kq", "low": 0.0, "high": 1.0}]},
     "gain[1].name: 'depth.kq' is not a gain of the depth loop; known: depth.kz, depth.kz_i"),
    (lambda d: {**d, "gain": [{"name": "depth.kz", "low": 2.0, "high": 1.0}]},
     "gain[1]: low (2.0) must be below high (1.0) (rad/m)"),
    (lambda d: {**d, "course": [HEADING_STEP],
                "objective": [{"metric": "rise_time_s", "goal": "min"}]},
     "gain[1].name: depth.kz is a gain of the depth loop, but no course has a depth task"),
    (lambda d: {**d, "course": [HEADING_STEP], "gain": [{"name": "kd", "low": 0.0,
                                                          "high": 1.0}]},
     "objective[1].metric: depth_settling_s applies to none of the courses (none has a "
     "depth task)"),
    (lambda d: {**d, "gain": [{"name": "depth.lookahead", "low": 0.0, "high": 1.0}]},
     "depth.gains.lookahead: expected a distance > 0 m, got 0.0"),
])
def test_bad_depth_tunings_are_refused_naming_the_field(change, message):
    with pytest.raises(ValueError, match=re.escape("TUNE.toml: ") + ".*" + re.escape(message)):
        tune_from_dict(change(tomllib.loads(DIVE)), "TUNE.toml")


def test_the_example_runs_at_a_small_size(tmp_path):
    # examples/tune_depth.toml as shipped but for its budget: one generation of 2 candidates,
    # so 4 runs of the dive under its two conditions, and the start's two
    text = (EXAMPLES / "tune_depth.toml").read_text()
    text = text.replace("population = 8", "population = 2").replace("budget = 32", "budget = 2")
    assert "population = 2\nbudget = 2 " in text
    out = tmp_path / "out"
    result = invoke(write(tmp_path, text), "--out", out, "--workers", 1, "--no-progress")
    assert result.exit_code in (0, 1), result.output
    candidates = rows(out / "candidates.csv")
    assert len(candidates) == 2
    assert {"depth.kz", "depth.kp_slider", "depth.kd_slider", "depth_settling_s_max",
            "depth_rms_m_max"} <= set(candidates[0])
    start = rows(out / "start.csv")[0]
    assert start["feasible"] == "True"  # the example's start settles under both conditions
    if result.exit_code == 0:
        assert tomllib.loads((out / "tuned_depth.toml").read_text())["controller"] == "depth"


def test_a_depth_gains_file_of_a_controller_is_refused(tmp_path):
    (tmp_path / "tuned.toml").write_text('controller = "heading-pid"\n[gains]\nkp = 1.0\n')
    doc = tomllib.loads(DIVE)["course"][0]
    doc = {**doc, "preset": "paper", "fin": "T2", "controller": {"name": "heading-pid"},
           "depth": {**doc["depth"], "gains_file": "tuned.toml"}}
    with pytest.raises(ValueError, match="^" + re.escape(  # one prefix, not two
            f"COURSE.toml: depth.gains_file: {tmp_path / 'tuned.toml'} holds gains of "
            "heading-pid, not of depth")):
        course_from_dict(doc, "COURSE.toml", tmp_path)


def test_an_inline_course_reads_its_depth_gains_file_beside_the_tune_file(tmp_path,
                                                                           monkeypatch):
    # the relative depth.gains_file of an inline [[course]] is the TUNE file's neighbour, as a
    # course file's is: read from another directory, it is still found and its gains reach
    # the course (a wrong folder raises "cannot be read")
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "depth_gains.toml").write_text(
        'controller = "depth"\n[gains]\nkz = 4.25\nkp_slider = 0.03\n')
    text = DIVE.replace('gains = { kd_slider = 0.03 }', 'gains_file = "depth_gains.toml"')
    (folder / "TUNE.toml").write_text(text)
    monkeypatch.chdir(tmp_path)
    problem = load_tune(Path("study") / "TUNE.toml")
    depth = problem.courses[0].depth
    assert depth.gains["kz"] == 4.25 and depth.gains["kp_slider"] == 0.03

