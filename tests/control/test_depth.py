"""Depth and pitch control (:mod:`foldfin.control.depth`): the vertical line of sight's
geometry against hand-computed cases, the loop's signs, saturation and static trim on
synthetic observations, the depth scores on synthetic series, COURSE.toml's depth schema, and
on the six-DOF robot: a deeper target dives with each actuator within its limits, and a 3-D
course through ``foldfin run-course --json``. The targets of examples/dive*.toml and
examples/course_square_3d.toml are behind ``slow``."""

import copy
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from course_text import given_turns
from typer.testing import CliRunner

from foldfin import cli
from foldfin.config.presets import get_config
from foldfin.control import load_course, run_course
from foldfin.control.course import course_from_dict
from foldfin.control.depth import DepthController, DepthSpec
from foldfin.control.los import vertical_los
from foldfin.control.plant import Observation
from foldfin.control.scoring import depth_scores, depth_settling, polyline_depth
from foldfin.formats import toml

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SLIDER = get_config("paper", "T2").with_overrides({"body3d.dynamics": "six-dof",
                                                   "body3d.slider_mass": 0.2})


def obs(depth=0.3, pitch=0.0, q=0.0, x=0.0, y=0.0):
    return Observation(0.0, x, y, 0.0, 0.15, 0.0, 0.0, depth=depth, pitch=pitch, omega_y=q)


# --- the vertical line of sight -------------------------------------------------------------
def test_vertical_los_on_a_level_segment_is_atan_of_the_depth_error():
    # level at 0.3 m, the robot 0.1 m below it: e_v = 0.1, gamma = -atan(0.1 / 0.5)
    gamma, e_v = vertical_los(0.7, 0.4, 0.3, 0.3, 2.0, 0.5)
    assert e_v == pytest.approx(0.1, abs=1e-15) and gamma == pytest.approx(-math.atan(0.2))


def test_vertical_los_on_a_45_degree_descent():
    # from 0 to 1 m deep over 1 m: on the path (along 0.4, depth 0.4) gamma = pi/4
    gamma, e_v = vertical_los(0.4, 0.4, 0.0, 1.0, 1.0, 0.5)
    assert e_v == pytest.approx(0.0, abs=1e-15) and gamma == pytest.approx(math.pi / 4)
    # 0.2 m above the path at along 0.4 (depth 0.2): e_v = -0.2 cos 45, climb less, dive more
    gamma, e_v = vertical_los(0.4, 0.2, 0.0, 1.0, 1.0, 0.5)
    assert e_v == pytest.approx(-0.2 / math.sqrt(2))
    assert gamma == pytest.approx(math.pi / 4 + math.atan(0.2 / math.sqrt(2) / 0.5))


def test_vertical_los_on_an_ascent_from_below():
    # from 0.5 to 0.3 m over 0.4 m (pi_v = -atan(0.5)); the robot at the start, on depth 0.5
    gamma, e_v = vertical_los(0.0, 0.5, 0.5, 0.3, 0.4, 0.25)
    assert e_v == pytest.approx(0.0, abs=1e-15)
    assert gamma == pytest.approx(-math.atan(0.5))


# --- the loop on synthetic observations ----------------------------------------------------
def controller(actuator="slider", schedule=((0.0, 0.6),), **gains):
    return DepthController(DepthSpec(actuator, gains, schedule=schedule), SLIDER, 0.1)


@pytest.mark.parametrize("actuator", ["slider", "tilt", "both"])
def test_a_deeper_target_asks_for_nose_down_and_a_shallower_one_nose_up(actuator):
    deeper = controller(actuator, schedule=((0.0, 0.32),))
    tilt_l, tilt_r, slider = deeper(0.0, obs(depth=0.3))
    assert deeper.state.pitch_ref == pytest.approx(3.0 * 0.02)  # kz e, unsaturated
    assert tilt_l == tilt_r
    moved = {"slider": (slider,), "tilt": (tilt_l,), "both": (slider, tilt_l)}[actuator]
    assert all(v > 0 for v in moved) and (slider == 0.0 or actuator != "tilt")
    shallower = controller(actuator, schedule=((0.0, 0.28),))
    tilt_l, _, slider = shallower(0.0, obs(depth=0.3))
    moved = {"slider": (slider,), "tilt": (tilt_l,), "both": (slider, tilt_l)}[actuator]
    assert all(v < 0 for v in moved)


def test_saturation_respected_and_the_integral_frozen_while_saturated():
    big = controller("both", kp_slider=10.0, kp_tilt=100.0)
    for _ in range(3):
        tilt, _, slider = big(0.0, obs(depth=0.1))
    assert big.state.pitch_ref == math.radians(20.0)  # the limit, exactly
    assert slider == SLIDER.body3d.slider_travel and tilt == SLIDER.body3d.tilt_limit
    assert big.state.integral == 0.0  # frozen: saturated the way of the error
    tilt, _, slider = big(0.0, obs(depth=1.1, pitch=0.5))
    assert slider == -SLIDER.body3d.slider_travel and tilt == -SLIDER.body3d.tilt_limit
    small = controller("slider", schedule=((0.0, 0.31),))
    small(0.0, obs(depth=0.3))
    small(0.1, obs(depth=0.3))
    assert small.state.integral == pytest.approx(2 * 0.1 * 0.01)  # dt e twice


def test_the_slider_holds_the_static_trim_at_the_reference_pitch():
    c = controller("slider", schedule=((0.0, 0.31),))
    theta = 3.0 * 0.01
    _, _, slider = c(0.0, obs(depth=0.3, pitch=theta))  # no pitch error, no pitch rate
    m, bg, m_s = SLIDER.body.mass, SLIDER.body3d.metacentric_height, SLIDER.body3d.slider_mass
    assert slider == pytest.approx(m * bg * math.tan(theta) / m_s, rel=1e-12)
    c.reset()
    _, _, damped = c(0.0, obs(depth=0.3, pitch=theta, q=0.1))  # pitching nose down: less
    assert damped == pytest.approx(slider - 0.02 * 0.1, rel=1e-12)


def test_waypoint_depths_follow_the_vertical_line_of_sight_and_switch_segments():
    spec = DepthSpec("slider", {}, depths=(0.3, 0.5, 0.5))
    c = DepthController(spec, SLIDER, 0.1, points=((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)),
                        acceptance=0.2)
    c(0.0, obs(depth=0.3, x=0.0))
    want, _ = vertical_los(0.0, 0.3, 0.3, 0.5, 1.0, 0.5)
    assert c.state.pitch_ref == pytest.approx(want) and c.state.depth_ref == 0.3
    c(0.0, obs(depth=0.5, x=0.85))  # inside the first waypoint's circle: the level segment
    assert c.state.segment == 1 and c.state.depth_ref == 0.5
    assert c.state.pitch_ref == pytest.approx(0.0, abs=1e-15)


# --- the scores ----------------------------------------------------------------------------
def test_depth_scores_of_a_synthetic_step():
    t = np.arange(0.0, 20.0, 0.5)
    depth = np.where(t < 5.0, 0.1, np.minimum(0.1 + 0.05 * (t - 5.0), 0.41))
    # 0.1 + 0.05 (t - 5) passes 0.38 at t = 10.6: the first sample inside is t = 11
    assert depth_settling(t, depth, 0.4, 5.0, 20.0) == pytest.approx(6.0)
    scores = depth_scores(t, depth, 0.1 * np.ones_like(t), schedule=((0.0, 0.1), (5.0, 0.4)))
    assert scores["depth_settling_s"] == pytest.approx(6.0)
    after = depth[t >= 11.0] - 0.4
    assert scores["depth_rms_m"] == pytest.approx(np.sqrt(np.mean(after ** 2)), rel=1e-12)
    assert scores["depth_max_error_m"] == pytest.approx(0.01)
    assert scores["pitch_max_deg"] == pytest.approx(math.degrees(0.1))
    never = depth_scores(t, 0.1 * np.ones_like(t), t, schedule=((0.0, 0.1), (5.0, 0.4)))
    assert math.isnan(never["depth_settling_s"]) and math.isnan(never["depth_rms_m"])


def test_polyline_depth_interpolates_along_the_nearest_segment():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    depths = np.array([0.1, 0.3, 0.5])
    got = polyline_depth(np.array([0.25, 0.5, 1.2]), np.array([0.1, -0.2, 0.75]), points,
                         depths)
    assert got == pytest.approx([0.15, 0.2, 0.45])


# --- the schema ----------------------------------------------------------------------------
DEPTH_COURSE = {
    "title": "t", "preset": "paper", "fin": "T2", "time_limit": 4.0,
    "headings": [[0.0, 0.0]],
    "fixed": {"run": {"sample_rate": 20.0}, "body3d": {"slider_mass": 0.2}},
    "start": {"x": 0.0, "y": 0.0, "heading_deg": 0.0, "depth": 0.3},
    "controller": {"name": "heading-pid", "control_period": 0.1},
    "depth": {"actuator": "slider", "schedule": [[0.0, 0.6]]},
}
LINE = {**DEPTH_COURSE, "headings": None, "depth": {"actuator": "slider"},
        "waypoints": [[0.6, 0.0, 0.3], [1.2, 0.0, 0.35]],
        "controller": {"name": "alos", "control_period": 0.1}}


def with_changes(base, **changes):
    doc = copy.deepcopy({k: v for k, v in base.items() if v is not None})
    for path, value in changes.items():
        keys = path.split("__")
        d = doc
        for key in keys[:-1]:
            d = d[key]
        if value is None:
            del d[keys[-1]]
        else:
            d[keys[-1]] = value
    return doc


@pytest.mark.parametrize(("base", "changes", "field"), [
    (DEPTH_COURSE, {"depth__actuator": "rudder"}, "depth.actuator"),
    (DEPTH_COURSE, {"depth__schedule": [[0.0, 1.2]]}, "depth.schedule[1]"),
    (DEPTH_COURSE, {"depth__schedule": [[1.0, 0.4], [0.5, 0.5]]}, "depth.schedule[2]"),
    (DEPTH_COURSE, {"depth__schedule": [[5.0, 0.4]]}, "depth.schedule[1]"),
    (DEPTH_COURSE, {"depth__schedule": None}, "depth.schedule"),
    (DEPTH_COURSE, {"depth__max_pitch_deg": 95.0}, "depth.max_pitch_deg"),
    (DEPTH_COURSE, {"depth__gains": {"kq": 1.0}}, "depth.gains.kq"),
    (DEPTH_COURSE, {"depth__gains": {"kz": -1.0}}, "depth.gains.kz"),
    (DEPTH_COURSE, {"depth__gains": {"lookahead": 0.0}}, "depth.gains.lookahead"),
    (DEPTH_COURSE, {"fixed__body3d": None}, "body3d.slider_mass"),
    (DEPTH_COURSE, {"start__depth": -0.1}, "start.depth"),
    (DEPTH_COURSE, {"depth": None}, "start.depth"),
    (LINE, {"waypoints": [[0.6, 0.0, 0.3], [1.2, 0.0]]}, "waypoints[2]"),
    (LINE, {"waypoints": [[0.6, 0.0, 0.3], [1.2, 0.0, 1.5]]}, "waypoints[2]"),
    (LINE, {"waypoints": [[0.6, 0.0, 0.3, 1.0], [1.2, 0.0, 0.3]]}, "waypoints"),
    (LINE, {"depth": {"schedule": [[0.0, 0.4]]}}, "depth.schedule"),
])
def test_a_depth_mistake_is_refused_in_one_line_naming_the_field(base, changes, field):
    with pytest.raises(ValueError) as info:
        course_from_dict(with_changes(base, **changes), "c.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("c.toml: ") and field in text, text


def test_a_depth_course_runs_the_six_dof_robot_at_its_start_depth():
    course = course_from_dict(with_changes(DEPTH_COURSE, start__depth=0.25), "c.toml")
    assert course.config.body3d.dynamics == "six-dof"
    assert course.config.body3d.start_depth == 0.25
    planar = course_from_dict(with_changes(DEPTH_COURSE, depth=None, start__depth=None),
                              "c.toml")
    assert planar.depth is None and planar.config.body3d.dynamics == "planar"


# --- on the robot --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def dives(spatial_kernels_compiled):
    """3 s towards a target 0.3 m deeper with each actuator (the tilt with the dive_tilt
    example's 1 mm of ballast), and 3 s towards one 0.2 m shallower on the slider."""
    runs = {}
    for name, actuator, target, fixed in (
            ("slider", "slider", 0.6, {}), ("tilt", "tilt", 0.6, {"cg_z": -0.001}),
            ("up", "slider", 0.1, {})):
        doc = with_changes(DEPTH_COURSE, time_limit=3.0, depth__actuator=actuator,
                           depth__schedule=[[0.0, target]])
        doc["fixed"]["body3d"].update(fixed)
        runs[name] = run_course(course_from_dict(doc, "c.toml"))
    return runs


@pytest.mark.parametrize(("name", "sign"), [("slider", 1), ("tilt", 1), ("up", -1)])
def test_the_robot_moves_towards_the_target_depth_nose_first(dives, name, sign):
    run = dives[name]
    r = run.result
    assert run.outcome == "finished"
    # the slider dives 0.1 m/s at 20 deg, the tilt 0.03 m/s at its limit: after 3 s the
    # robot has moved >= 5 mm the target's way (a wrong sign moves it the other way)
    assert sign * (r["depth"][-1] - r["depth"][0]) > 0.005
    assert sign * np.mean(r["pitch"][r.time > 1.0]) > 0.0


def test_the_commands_and_servos_stay_within_their_limits(dives):
    b3 = SLIDER.body3d
    for run in dives.values():
        r, log = run.result, run.log
        for name in ("slider_cmd", "x_s"):
            assert np.max(np.abs(r[name])) <= b3.slider_travel
        for name in ("tilt_cmd_L", "tilt_cmd_R", "beta_L", "beta_R"):
            assert np.max(np.abs(r[name])) <= b3.tilt_limit
        assert np.max(np.abs(log["pitch_ref_rad"])) <= math.radians(20.0)
    assert np.max(dives["slider"].log["pitch_ref_rad"]) == math.radians(20.0)  # it saturates
    assert np.max(dives["tilt"].result["tilt_cmd_L"]) > 0.5  # and the tilt goes near its limit


def test_a_3d_line_through_run_course_json(tmp_path, spatial_kernels_compiled):
    path = tmp_path / "line3d.toml"
    path.write_text(toml.dumps(with_changes(LINE, time_limit=5.0)), encoding="utf-8")
    out = tmp_path / "out"
    result = CliRunner().invoke(cli.app, ["run-course", str(path), "--out", str(out),
                                          "--json", "--plot"])
    assert result.exit_code == 0, result.output
    metrics = json.loads(result.output.strip().splitlines()[-1])
    for key in ("depth_settling_s", "depth_rms_m", "cross_track_rms_m", "waypoints_reached"):
        assert key in metrics, key
    assert metrics["depth_settling_s"] == 0.0  # it starts on the path's depth
    assert metrics["depth_rms_m"] < 0.02 and (out / "depth.png").is_file()


# --- the targets (issue 19) ----------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("example", ["dive.toml", "dive_tilt.toml"])
def test_the_dive_step_settles_within_20_s(example, spatial_kernels_compiled):
    run = run_course(load_course(EXAMPLES / example))
    assert run.outcome == "finished"
    assert run.metrics.depth_settling_s <= 20.0 and run.metrics.depth_rms_m <= 0.02


@pytest.mark.slow
def test_the_square_holds_its_depth(spatial_kernels_compiled):
    run = run_course(load_course(EXAMPLES / "course_square_3d.toml"))
    assert run.outcome == "finished"
    assert run.metrics.depth_rms_m <= 0.02 and run.metrics.cross_track_rms_m <= 0.06


@pytest.mark.parametrize("example", ["dive.toml", "course_square_3d.toml"])
def test_a_tuning_case_gives_back_the_depth_course_through_json(example, spatial_kernels_compiled):
    # a tuning worker rebuilds the course from the store's JSON: without its depth task it
    # would swim the planar robot
    # (the square's turns given, not measured: its depth task is what the JSON must carry)
    from foldfin.control.tuning import case_course, case_point

    path = EXAMPLES / example
    text = path.read_text()
    if 'turn_radius_m = "auto"' in text:
        text = given_turns(text)
    course = course_from_dict(tomllib.loads(text), str(path), EXAMPLES)
    assert course.depth is not None
    assert case_course(json.loads(json.dumps(case_point(course, {})))) == course
