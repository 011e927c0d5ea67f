"""Co-design (``foldfin tune`` with ``[[variable]]``): the fin's fields searched with the gains
reach the configuration every case runs, a killed co-design resumes bitwise, the worker count
changes nothing, bad keys are refused by name, and the shipped example runs at a small size."""

from __future__ import annotations

import re
import sqlite3
import textwrap
import tomllib
from pathlib import Path

import pytest
from tune_app import invoke, kill_after_evaluations, rows, whole_tuning, write_tune

from foldfin.config.presets import get_config
from foldfin.control import load_course, run_course
from foldfin.control.tuning import load_tune, run_case, tune_from_dict
from foldfin.model.inertia import with_geometry

EXAMPLES = Path(__file__).parents[2] / "examples"

# a 45 degree step on T2 at 0.75 Hz, 5 s at 20 samples/s, kd and the panel's span searched
CODESIGN = textwrap.dedent("""
    title = "tiny co-design"
    preset = "paper"
    fin = "T2"
    [fixed]
    run.sample_rate = 20.0
    [controller]
    name = "heading-pid"
    control_period = 0.1
    [controller.gains]
    kp = 0.7
    [[gain]]
    name = "kd"
    low = 0.0
    high = 1.0
    start = 0.3
    [[variable]]
    key = "panel.span"
    low = 0.06
    high = 0.10
    [[course]]
    title = "45 degree step"
    time_limit = 5.0
    headings = [[0.0, 0.0], [0.5, 45.0]]
    [[objective]]
    metric = "rise_time_s"
    goal = "min"
    [algorithm]
    population = 2
    budget = 4
    seed = 3
""")

TABLES = ("candidates.csv", "front.csv", "convergence.csv", "start.csv", "tuned.toml",
          "tuned_config.toml")


def write(tmp_path, text=CODESIGN, name="TUNE.toml"):
    return write_tune(tmp_path, text, name)


@pytest.fixture(scope="module")
def whole_run(tmp_path_factory):
    """The outputs of one uninterrupted co-design of CODESIGN (one worker), shared."""
    return whole_tuning(tmp_path_factory.mktemp("whole"), CODESIGN)


def test_a_fin_variable_changes_the_configuration_each_case_runs():
    problem = tune_from_dict(tomllib.loads(CODESIGN), "TUNE.toml")
    assert [v.key for v in problem.gain_variables] == ["kd"]
    assert [v.key for v in problem.field_variables] == ["panel.span"]
    base = get_config("paper", "T2").with_overrides({"run.sample_rate": 20.0})
    low, high = problem.values([0.0, 0.0]), problem.values([1.0, 1.0])
    assert low == {"kd": 0.0, "panel.span": 0.06} and high == {"kd": 1.0, "panel.span": 0.10}
    (point,) = problem.points(high)
    # the span through with_geometry: the panel's mass follows its area
    assert point["config"] == with_geometry(base, span=0.10).to_dict()
    assert point["config"]["panel"]["mass"] > base.panel.mass
    assert point["gains"] == {"kp": 0.7, "kd": 1.0}
    # the start runs the course's own fin
    (start,) = problem.points(problem.start_gains)
    assert start["config"] == base.to_dict()
    # and the run differs with the span alone: the variable is not ignored on the way
    a = run_case(problem.points({"kd": 0.3, "panel.span": 0.06})[0])
    b = run_case(problem.points({"kd": 0.3, "panel.span": 0.10})[0])
    assert a["status"] == b["status"] == "ok"
    assert a["metrics"]["steps"][0]["rise_time_s"] != b["metrics"]["steps"][0]["rise_time_s"]


def test_the_tuned_gains_and_configuration_rerun_as_a_course_bitwise(whole_run):
    front = rows(whole_run / "front.csv")
    assert front and {"kd", "panel.span"} <= set(front[0])
    course_file = whole_run / "COURSE.toml"
    course_file.write_text(textwrap.dedent("""
        config = "tuned_config.toml"
        time_limit = 5.0
        headings = [[0.0, 0.0], [0.5, 45.0]]
        [controller]
        name = "heading-pid"
        control_period = 0.1
        gains_file = "tuned.toml"
    """))
    course = load_course(course_file)
    best = min(front, key=lambda r: float(r["rise_time_s_max"]))
    assert course.config.panel.span == float(best["panel.span"])
    assert course.gains == {"kp": 0.7, "kd": float(best["kd"])}
    run = run_course(course)
    assert max(s.response.rise_time for s in run.metrics.steps) == \
        float(best["rise_time_s_max"])


def test_a_killed_codesign_resumes_to_bitwise_identical_tables(tmp_path, whole_run):
    tune = write(tmp_path)
    out = tmp_path / "killed"
    stored = kill_after_evaluations(tune, out)
    assert 2 <= stored < 5, stored  # killed between runs: 4 candidates and the start are 5
    resumed = invoke(tune, "--workers", 1, "--no-progress", "--out", out)
    assert resumed.exit_code == 0, resumed.output
    for name in TABLES:
        assert (out / name).read_bytes() == (whole_run / name).read_bytes(), name
    with sqlite3.connect(out / "tune.sqlite") as conn:
        keys = [k for (k,) in conn.execute("SELECT key FROM log")]
    assert len(keys) == len(set(keys))  # nothing computed twice


def test_two_workers_give_the_one_worker_tables_bitwise(tmp_path, whole_run):
    out = tmp_path / "two"
    result = invoke(write(tmp_path), "--out", out, "--workers", 2, "--no-progress")
    assert result.exit_code == 0, result.output
    for name in TABLES:
        assert (out / name).read_bytes() == (whole_run / name).read_bytes(), name


def test_the_store_of_a_tuning_without_the_fin_is_another_problem(tmp_path):
    with_fin = load_tune(write(tmp_path))
    without = load_tune(write(tmp_path, re.sub(r"\[\[variable\]\]\n(?:.+\n){3}", "", CODESIGN),
                               "B.toml"))
    assert without.field_variables == () and "fields" not in without.definition
    assert with_fin.definition_hash != without.definition_hash


@pytest.mark.parametrize(("change", "message"), [
    ({"variable": [{"key": "panel.spam", "low": 0.06, "high": 0.1}]},
     "TUNE.toml: variable[1].key: 'panel.spam': "),
    ({"variable": [{"key": "panel.span", "low": 0.1, "high": 0.06}]},
     "TUNE.toml: variable[1]: low (0.1) must be below high (0.06)"),
    ({"variable": [{"key": "panel.span", "low": 0.06, "high": 0.1, "lo": 1}]},
     "TUNE.toml: variable[1].lo: "),
    ({"variable": [{"key": "panel.span", "low": 0.06, "high": 0.1},
                   {"key": "panel.span", "low": 0.07, "high": 0.1}]},
     "TUNE.toml: variable[2].key: panel.span is declared twice"),
    ({"variable": [{"key": "run.sample_rate", "low": 10.0, "high": 30.0}]},
     "TUNE.toml: variable[1].key: run.sample_rate is both fixed and a variable"),
    ({"variable": [{"key": "joint.k_soft", "low": 1e-4, "high": 6e-4}],
      "condition": [{"fin": "T4"}]},
     "TUNE.toml: variable[1].key: joint.k_soft is set by condition[1].fin"),
    ({"variable": [{"key": "drive.frequency", "low": 0.5, "high": 1.0}],
      "condition": [{"frequency": 1.25}]},
     "TUNE.toml: variable[1].key: drive.frequency is set by condition[1].frequency"),
    ({"fixed": {}, "variable": [{"key": "run.sample_rate", "low": 20.0, "high": 1e8}]},
     "TUNE.toml: variable: 45 degree step: the candidate at every variable's high end "
     "cannot be built or run: run: would need 391 GiB"),
])
def test_a_bad_variable_is_refused_naming_its_field(change, message):
    doc = {**tomllib.loads(CODESIGN), **change}
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        tune_from_dict(doc, "TUNE.toml")
    assert "\n" not in str(caught.value)


def test_a_course_of_another_controller_must_have_every_tuned_gain():
    doc = tomllib.loads(CODESIGN)
    doc["course"] = [*doc["course"], {"file": str(EXAMPLES / "course_square.toml")}]
    problem = tune_from_dict(doc, "TUNE.toml")
    # alos has kd: its kd is tuned, the rest of its gains its own (not [controller.gains])
    step, square = problem.points({"kd": 0.5})
    assert (step["controller"], square["controller"]) == ("heading-pid", "alos")
    assert step["gains"] == {"kp": 0.7, "kd": 0.5}
    assert square["gains"] == {"kp": 1.5, "kd": 0.5, "lookahead": 0.5}
    doc["controller"] = {"name": "alos"}
    doc["gain"] = [{"name": "lookahead", "low": 0.2, "high": 0.6}]
    doc["course"] = [{"file": str(EXAMPLES / "heading_steps.toml")}]
    with pytest.raises(ValueError, match=re.escape("TUNE.toml: course[1].file: ") + ".*runs "
                       "heading-pid, not alos, and heading-pid has no gain lookahead$"):
        tune_from_dict(doc, "TUNE.toml")


def test_the_example_runs_at_a_small_size(tmp_path):
    # examples/codesign.toml as shipped but for its budget: one generation of 2 candidates,
    # so 4 runs of the heading step and the square, and the start's two
    text = (EXAMPLES / "codesign.toml").read_text()
    text = text.replace("population = 8", "population = 2").replace("budget = 256", "budget = 2")
    text = text.replace('file = "course_square.toml"',
                        f'file = "{(EXAMPLES / "course_square.toml").as_posix()}"')
    assert "population = 2\nbudget = 2 " in text
    out = tmp_path / "out"
    result = invoke(write(tmp_path, text), "--out", out, "--workers", 1, "--no-progress")
    assert result.exit_code in (0, 1), result.output
    candidates = rows(out / "candidates.csv")
    assert len(candidates) == 2
    assert {"kp", "kd", "panel.span", "joint.k_soft", "settling_s_max",
            "cross_track_rms_m_max"} <= set(candidates[0])
    if result.exit_code == 0:
        gains = tomllib.loads((out / "tuned_alos.toml").read_text())
        assert gains["controller"] == "alos"
        assert (out / "tuned_config.toml").exists()


@pytest.mark.slow  # the cheaper twin: the two-worker test above, the same path on the pool
def test_a_codesign_on_dask_equals_the_local_one(tmp_path):
    import logging

    distributed = pytest.importorskip("distributed")
    from foldfin.design.optimize import optimize

    problem = tune_from_dict(tomllib.loads(CODESIGN), "TUNE.toml")
    local = optimize(problem, None, workers=1)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=":0", silence_logs=logging.ERROR) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = optimize(problem, tmp_path / "tune.sqlite", scheduler=client)
    assert on_dask.n_computed == on_dask.n_runs == 4  # 4 candidates x 1 case
    assert on_dask.rows == local.rows and on_dask.front == local.front  # bitwise floats
    assert {"kd", "panel.span"} <= set(local.rows[0])


def test_a_design_file_with_courses_points_to_the_codesign_of_a_tuning():
    from foldfin.design.problem import problem_from_dict

    doc = {"variable": [{"key": "panel.span", "low": 0.06, "high": 0.1}],
           "objective": [{"metric": "mean_speed_m_s", "goal": "max"}],
           "course": [{"time_limit": 5.0, "headings": [[0.0, 0.0]]}]}
    with pytest.raises(ValueError, match=re.escape("DESIGN.toml: course: a DESIGN.toml runs "
                                                   "no controller; ") + ".*foldfin tune"):
        problem_from_dict(doc, "DESIGN.toml")
