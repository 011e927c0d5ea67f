"""``foldfin tune``: a tiny tuning beats its start, its gains file runs in a course bitwise,
a killed tuning resumes bitwise, and the conditions change what they say."""

from __future__ import annotations

import dataclasses
import math
import re
import sqlite3
import textwrap
import tomllib
from pathlib import Path

import pytest
from tune_app import invoke, kill_after_evaluations, rows, whole_tuning, write_tune

from foldfin.config.presets import fin_joint, get_config
from foldfin.control import load_course, run_course
from foldfin.control.course import Course
from foldfin.control.tuning import (
    CONDITIONS,
    Condition,
    TuneStore,
    case_course,
    case_point,
    compromise,
    load_tune,
    tune_from_dict,
)

# a 45 degree step on T2 at 0.75 Hz, 5 s at 20 samples/s: a few seconds of CPU a run.
# kd = 2 s/rad (the start) damps the turn so much that any kd in [0, 1] rises faster
TUNE = textwrap.dedent("""
    title = "tiny tuning"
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
    start = 2.0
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


def write(tmp_path, text=TUNE, name="TUNE.toml"):
    return write_tune(tmp_path, text, name)


@pytest.fixture(scope="module")
def whole_run(tmp_path_factory):
    """The outputs of one uninterrupted tuning of TUNE (one worker), shared."""
    return whole_tuning(tmp_path_factory.mktemp("whole"), TUNE)


def test_a_tiny_tuning_beats_its_start_and_its_gains_file_runs_in_a_course(whole_run):
    start = float(rows(whole_run / "start.csv")[0]["rise_time_s_max"])
    front = rows(whole_run / "front.csv")
    tuned = min(float(r["rise_time_s_max"]) for r in front)
    assert math.isfinite(start) and tuned < start, (start, tuned)
    # a course reading tuned.toml runs the tuned gains, bitwise, to the same rise time
    course_file = whole_run / "COURSE.toml"
    course_file.write_text(textwrap.dedent("""
        preset = "paper"
        fin = "T2"
        time_limit = 5.0
        headings = [[0.0, 0.0], [0.5, 45.0]]
        [fixed]
        run.sample_rate = 20.0
        [controller]
        name = "heading-pid"
        control_period = 0.1
        gains_file = "tuned.toml"
    """))
    course = load_course(course_file)
    best = min(front, key=lambda r: float(r["rise_time_s_max"]))
    assert course.gains == {"kp": 0.7, "kd": float(best["kd"])}
    run = run_course(course)
    assert max(s.response.rise_time for s in run.metrics.steps) == tuned


def test_a_killed_tuning_resumes_to_bitwise_identical_tables(tmp_path, whole_run):
    tune = write(tmp_path)
    out = tmp_path / "killed"
    stored = kill_after_evaluations(tune, out)
    assert 2 <= stored < 5, stored  # killed between runs: 4 candidates and the start are 5
    resumed = invoke(tune, "--workers", 1, "--no-progress", "--out", out)
    assert resumed.exit_code == 0, resumed.output
    for name in ("candidates.csv", "front.csv", "convergence.csv", "start.csv", "tuned.toml"):
        assert (out / name).read_bytes() == (whole_run / name).read_bytes(), name
    # nothing is computed twice: each distinct case once in the store
    with sqlite3.connect(out / "tune.sqlite") as conn:
        keys = [k for (k,) in conn.execute("SELECT key FROM log")]
    assert len(keys) == len(set(keys))


def test_a_store_of_another_tuning_is_refused_untouched(tmp_path, whole_run):
    out = tmp_path / "out"
    out.mkdir()
    (out / "tune.sqlite").write_bytes((whole_run / "tune.sqlite").read_bytes())
    before = (out / "tune.sqlite").read_bytes()
    result = invoke(write(tmp_path, TUNE.replace("seed = 3", "seed = 4")), "--out", out,
                    "--no-progress")
    assert result.exit_code == 2 and "different tune problem" in result.output
    assert (out / "tune.sqlite").read_bytes() == before


def test_each_condition_changes_what_it_names():
    base = get_config("paper", "T2")
    course = Course("c", base, 5.0, "heading-pid", gains={"kp": 0.5})
    changed = Condition("all", {"fin": "T4", "frequency": 1.25,
                                "coefficients": {"C_d": 1.3, "C_M": 0.7}}).apply(course)
    config = changed.config
    assert changed.gains == {"kp": 0.5} and changed.time_limit == 5.0
    assert config.joint.k_soft == fin_joint("T4").k_soft
    assert config.drive.frequency == 1.25
    assert config.fin_hydro.drag_coefficient == base.fin_hydro.drag_coefficient * 1.3
    assert config.body_hydro.moment_coefficient == base.body_hydro.moment_coefficient * 0.7
    assert config.body_hydro.drag_coefficient == base.body_hydro.drag_coefficient
    assert list(CONDITIONS) == ["fin", "frequency", "coefficients", "current", "navigation"]


def test_a_current_and_sensors_are_conditions_too():
    # a condition may set the course's world (a current) and what its controller reads (the
    # sensors): each reaches the case, the rest of the course unchanged
    course = Course("c", get_config("paper", "T2"), 5.0, "heading-pid", gains={"kp": 0.5})
    changed = Condition("tank", {
        "current": {"kind": "uniform", "speed": 0.05, "direction": 1.5707963267948966},
        "navigation": {"camera": {"rate": 25.0, "position_noise": 0.05},
                       "estimator": {"kind": "complementary"}}}).apply(course)
    assert changed.config.current.kind == "uniform"
    assert changed.config.current.speed == 0.05
    assert changed.navigation.camera.position_noise == 0.05
    assert changed.navigation.estimator == "complementary"
    assert course.navigation is None and course.config.current.kind == "none"
    assert dataclasses.replace(changed, config=course.config, navigation=None) == course


@pytest.mark.parametrize(("condition", "message"), [
    ({"current": {"kind": "whirlpool"}}, "condition[1].current: "),
    ({"navigation": {"camera": {"rate": -1.0}}}, "condition[1].navigation.camera.rate: "),
])
def test_a_bad_current_or_sensor_condition_is_refused_by_name(condition, message):
    doc = {**tomllib.loads(TUNE), "condition": [condition]}
    with pytest.raises(ValueError, match=re.escape(message)):
        tune_from_dict(doc, "TUNE.toml")


def test_the_cases_are_every_course_under_every_condition(tmp_path):
    text = TUNE + textwrap.dedent("""
        [[condition]]
        fin = "T4"
        [[condition]]
        label = "C_d high"
        coefficients = {C_d = 1.3}
    """)
    problem = load_tune(write(tmp_path, text))
    assert [c.label for c in problem.conditions] == ["fin = 'T4'", "C_d high"]
    cases = problem.cases
    assert len(cases) == 2
    assert cases[0].config.joint.k_soft == fin_joint("T4").k_soft
    assert cases[1].config.fin_hydro.drag_coefficient == \
        1.3 * get_config("paper", "T2").fin_hydro.drag_coefficient
    assert problem.start_gains == {"kd": 2.0}
    # the store's identity changes with the conditions
    assert problem.definition_hash != load_tune(write(tmp_path, TUNE, "B.toml")).definition_hash


def test_the_store_replays_an_outcome_bitwise(tmp_path):
    with TuneStore(tmp_path / "s.sqlite", {"a": 1}, "h", exclusive=True) as store:
        run_id = store.begin_run(workers=1)
        outcome = {"status": "ok", "message": "", "metrics": {"x": 0.1 + 0.2, "y": math.nan}}
        store.record("k", {"p": 1}, outcome, run_id)
        got = store.outcomes(["k"])["k"]
    assert got["metrics"]["x"] == 0.1 + 0.2 and math.isnan(got["metrics"]["y"])


@pytest.mark.parametrize(("change", "message"), [
    ({"gain": [{"name": "kq", "low": 0.0, "high": 1.0}]}, "gain[1].name: 'kq' is not a gain"),
    ({"gain": [{"name": "kd", "low": 1.0, "high": 0.5}]}, "gain[1]: low (1.0) must be below"),
    ({"gain": [{"name": "kp", "low": 0.0, "high": 1.0}]}, "kp is both fixed"),
    ({"objective": [{"metric": "cross_track_rms_m", "goal": "min"}]}, "applies to none"),
    ({"condition": [{}]}, "condition[1]: sets nothing"),
])
def test_bad_tunings_are_refused_naming_the_field(change, message):
    doc = {**tomllib.loads(TUNE), **change}
    with pytest.raises(ValueError, match=re.escape(message)):
        tune_from_dict(doc, "TUNE.toml")


COURSE = textwrap.dedent("""
    time_limit = 5.0
    headings = [[0.0, 0.0], [0.5, 45.0]]
    [controller]
    name = "heading-pid"
    gains_file = "gains/tuned.toml"
    [controller.gains]
    kd = 0.25
""")


def test_a_course_reads_its_gains_file_under_its_own_gains(tmp_path):
    from foldfin.control.gains_file import write_gains

    (tmp_path / "gains").mkdir()
    write_gains(tmp_path / "gains" / "tuned.toml", "heading-pid", {"kp": 0.1 + 0.2, "kd": 9.0})
    course = load_course(write(tmp_path, COURSE, "COURSE.toml"))
    # the file's kp bitwise (a repr-exact double), the course's own kd over the file's
    assert course.gains == {"kp": 0.1 + 0.2, "kd": 0.25}


def test_a_gains_file_of_another_controller_is_refused(tmp_path):
    from foldfin.control.gains_file import write_gains

    (tmp_path / "gains").mkdir()
    write_gains(tmp_path / "gains" / "tuned.toml", "alos", {"lookahead": 0.3})
    with pytest.raises(ValueError, match=re.escape("controller.gains_file: ") + ".*holds "
                       "gains of alos, not of heading-pid"):
        load_course(write(tmp_path, COURSE, "COURSE.toml"))
    with pytest.raises(ValueError, match="controller.gains_file: cannot read"):
        load_course(write(tmp_path, COURSE.replace("gains/", "none/"), "COURSE.toml"))


def test_the_compromise_is_the_least_worst_scaled_objective(tmp_path):
    text = TUNE + '[[objective]]\nmetric = "overshoot_pct"\ngoal = "min"\n'
    problem = load_tune(write(tmp_path, text))
    rows = [{"rise_time_s_max": 8.8, "overshoot_pct_max": 122.0},
            {"rise_time_s_max": 10.2, "overshoot_pct_max": 10.7},
            {"rise_time_s_max": 10.65, "overshoot_pct_max": 7.6}]
    # scaled worst: 1.0, 0.76, 1.0 -> the middle one, not the best of the first objective
    assert compromise(problem, rows, [0, 1, 2]) == 1
    assert compromise(problem, rows, []) is None
    single = load_tune(write(tmp_path, TUNE, "one.toml"))
    assert compromise(single, rows, [1, 0, 2]) == 0


def test_the_tuning_writes_the_margins_of_its_start_and_its_result(whole_run):
    margins = rows(whole_run / "margins.csv")
    assert [r["gains"] for r in margins] == ["start", "tuned"]
    assert float(margins[0]["kd"]) == 2.0 and float(margins[0]["kp"]) == 0.7
    tuned = rows(whole_run / "front.csv")[0]
    assert float(margins[1]["kd"]) == pytest.approx(float(tuned["kd"]), rel=1e-5)  # %.6g
    for r in margins:
        assert 0 < float(r["phase_margin_deg"]) < 180 and float(r["gain_margin"]) > 1
        assert float(r["K_rad_s"]) > 0 and 0 <= float(r["tau_s"]) <= 1 / 0.75


def test_a_budget_beyond_what_a_study_holds_is_refused_before_anything_runs(tmp_path):
    out = tmp_path / "out"
    result = invoke(write(tmp_path), "--out", out, "--budget", 10**6, "--yes")
    assert result.exit_code == 2 and not out.exists(), result.output
    assert "--budget: 1000000 candidates x 1 case(s) each are 1,000,000 runs" in result.output


def test_a_candidate_that_fails_fewer_cases_is_less_infeasible(tmp_path):
    text = TUNE + '[[condition]]\nlabel = "nominal"\n[[condition]]\nfin = "T4"\n'
    problem = load_tune(write(tmp_path, text))

    def outcome(rise):
        return {"status": "ok", "message": "", "metrics": {"steps": [{"rise_time_s": rise}]}}

    both = problem.score([outcome(1.0), outcome(2.0)])
    one = problem.score([outcome(1.0), outcome(math.nan)])
    none = problem.score([{"status": "failed", "message": "boom", "metrics": None},
                          outcome(math.nan)])
    assert both == ((2.0,), "ok", "", 0.0)  # aggregate max by default
    assert one[1:] == ("infeasible", "45 degree step: rise_time_s not measured", 0.5)
    assert math.isnan(one[0][0])
    assert none[1:] == ("infeasible", "45 degree step: failed: boom", 1.0)


def test_a_case_point_holds_every_field_of_a_course():
    # a course field case_point leaves out would be lost on the way to the worker, and two
    # cases that differ only there would share a key in the store
    import dataclasses

    course = Course("c", get_config("paper", "T2"), 5.0, "heading-pid")
    assert set(case_point(course, {})) == {f.name for f in dataclasses.fields(Course)}


@pytest.mark.parametrize("example", ["noisy_square.toml", "lanes.toml",
                                     "heading_small_steps.toml"])
def test_a_case_point_gives_back_the_course_through_json(example):
    # the worker rebuilds the course from the store's JSON: its sensors, plan and heading
    # options must come back equal, or a tuned run would swim another course
    import json

    course = load_course(Path(__file__).parents[2] / "examples" / example)
    assert case_course(json.loads(json.dumps(case_point(course, {})))) == course
