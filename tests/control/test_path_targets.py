"""Issue 18's path targets on the shipped examples: the current line's standing offset, the
noisy square across seeds (slow), and ``run-course --seed`` (docs/control.md, "Path targets
in a current and with noisy sensors")."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.control import load_course, run_course
from foldfin.control.course import course_from_dict

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def invoke(*args):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


def short_noisy(tmp_path: Path, time_limit: float = 6.0) -> Path:
    """The noisy square cut to ``time_limit`` s: every sensor and the EKF in a run of a
    second or two."""
    text = (EXAMPLES / "noisy_square.toml").read_text()
    assert "time_limit = 150.0" in text
    text = text.replace("time_limit = 150.0", f"time_limit = {time_limit}")
    course = tmp_path / "noisy.toml"
    course.write_text(text)
    return course


def test_the_seed_gives_one_run_bitwise_and_another_seed_another(tmp_path):
    course = short_noisy(tmp_path)
    outputs = {}
    for name, seed in (("a", "3"), ("b", "3"), ("c", "4")):
        result = invoke("run-course", str(course), "--out", str(tmp_path / name), "--json",
                        "--seed", seed)
        assert result.exit_code == 0, result.output
        outputs[name] = ((tmp_path / name / "control.csv").read_bytes(),
                         (tmp_path / name / "metrics.json").read_bytes())
    assert outputs["a"] == outputs["b"]
    # the estimate is logged at every decision: another seed's noise moves it
    assert outputs["a"][0] != outputs["c"][0]
    assert outputs["a"][1] != outputs["c"][1]


def test_the_default_seed_is_zero(tmp_path):
    course = short_noisy(tmp_path)
    result = invoke("run-course", str(course), "--out", str(tmp_path / "d"), "--json")
    assert result.exit_code == 0, result.output
    direct = run_course(load_course(course), 0)
    assert json.loads(result.stdout.strip().splitlines()[-1])["cross_track_rms_m"] \
        == direct.metrics.cross_track_rms_m


@pytest.mark.parametrize("bad", ["-1", "1.5", "seven", "0x10"])
def test_a_bad_seed_is_refused_in_one_line_before_anything_is_written(tmp_path, bad):
    course = short_noisy(tmp_path)
    out = tmp_path / "out"
    result = invoke("run-course", str(course), "--out", str(out), "--seed", bad)
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines() == [
        f"error: --seed: must be an integer >= 0, got {bad!r}"]
    assert not out.exists()


def standing_offset(run, start: tuple[float, float], end: tuple[float, float],
                    last: float = 0.8) -> float:
    """The mean |cross-track error| (m) from the line ``start`` -> ``end`` over the samples
    whose along-track distance lies within the line's last ``last`` m (after convergence)."""
    (x0, y0), (x1, y1) = start, end
    length = float(np.hypot(x1 - x0, y1 - y0))
    tx, ty = (x1 - x0) / length, (y1 - y0) / length
    dx, dy = run.result["X"] - x0, run.result["Y"] - y0
    along, across = dx * tx + dy * ty, -dx * ty + dy * tx
    tail = along >= length - last
    assert tail.sum() >= 20  # at 20 samples/s, at least a second of the line's end
    return float(np.mean(np.abs(across[tail])))


def test_the_current_line_holds_within_two_centimetres_of_its_line():
    doc = tomllib.loads((EXAMPLES / "current_line.toml").read_text())
    start, end = doc["guidance"]["line"]
    run = run_course(course_from_dict(doc, "current_line"))
    assert run.outcome == "finished"
    # issue 18's target, 0.02 m: measured 0.007 m; ALOS at its default adaptation stands
    # 0.10 m off over the same stretch, so a law that does not integrate fails here
    assert standing_offset(run, start, end) <= 0.02
    # the current is felt: with it switched off the same course swims another path
    still = {**doc, "current": {"kind": "none"}}
    assert standing_offset(run_course(course_from_dict(still, "still")), start, end) \
        != standing_offset(run, start, end)


def test_the_turning_radius_is_measured_in_still_water():
    from foldfin.config.presets import get_config
    from foldfin.control.planning import min_turning_radius

    still = get_config("paper", "T2")
    flowing = still.replace_nested({"current": {"kind": "uniform", "speed": 0.05,
                                                "direction": 1.0}})
    # the robot's own radius, bitwise: a current carries the circle away and its fit fails
    assert min_turning_radius(flowing) == min_turning_radius(still)


@pytest.mark.slow  # six runs of the whole square with every sensor: 9-30 s with the machine shared
def test_the_noisy_square_finishes_under_eight_centimetres_on_every_seed():
    course = load_course(EXAMPLES / "noisy_square.toml")
    assert course.navigation is not None and course.guidance.planned
    for seed in range(6):
        run = run_course(course, seed)
        # issue 18's target, 0.08 m from the planned path on seeds 0-5: measured
        # 0.037-0.055 m (0.049-0.074 m from the polyline); the polyline course with the
        # square's gains left the tank on seeds 2 and 4
        assert run.outcome == "finished", seed
        assert run.metrics.cross_track_rms_m <= 0.08, seed
        # finished on the estimate: the truth then lies within the estimate's error (2-3 cm
        # RMS, 3 sigma under 0.1 m) of the last waypoint
        end = np.array(course.waypoints[-1])
        last = np.array([run.result["X"][-1], run.result["Y"][-1]])
        assert np.hypot(*(last - end)) <= 0.1, seed


def test_the_auto_fillet_comes_down_to_the_room_a_short_segment_leaves():
    from foldfin.control.planning import fillet, fillet_radius

    # a 90 degree corner, then a 120 degree one, 0.6 m apart: room for
    # 0.6 / (tan 45 + tan 60) = 0.2196 m
    points = [(0.0, 0.0), (1.0, 0.0), (1.0, 0.6), (1.0 - 0.5 * math.sqrt(3), 0.1)]
    room = 0.6 / (1.0 + math.tan(math.radians(60.0)))
    assert fillet_radius(points, 0.5, 0.15) == pytest.approx(room, rel=1e-12)
    fillet(points, fillet_radius(points, 0.5, 0.15))  # fits: no refusal
    with pytest.raises(ValueError, match="guidance.path: the corner"):
        fillet(points, 0.5)
    # where there is room the radius stays; where the room is under the least radius, the
    # radius stays too and the fillet refuses it
    assert fillet_radius(points, 0.2, 0.15) == 0.2
    assert fillet_radius(points, 0.5, 0.3) == 0.5


def test_a_lane_change_too_short_for_the_radius_takes_a_smaller_one_without_a_loop():
    from foldfin.control.planning import dubins, heading_span, looping_free

    start, goal = (0.5, 0.4, 0.0), (1.22, 0.7, 0.0)  # 0.3 m across in 0.72 m
    assert heading_span(dubins(start, goal, 0.54)) >= 2 * math.pi  # the S-turn needs more
    pieces = looping_free(start, goal, 0.54, 0.36)
    assert heading_span(pieces) < 2 * math.pi
    radii = {p.radius for p in pieces if hasattr(p, "radius")}
    assert len(radii) == 1 and 0.36 <= radii.pop() < 0.54  # never under the robot's own
    end = pieces[-1].end
    assert math.hypot(end[0] - goal[0], end[1] - goal[1]) < 1e-9
    # without a least radius, Dubins' own shortest path, loop and all
    assert heading_span(looping_free(start, goal, 0.54, None)) >= 2 * math.pi


def test_a_u_turn_near_a_wall_keeps_its_clearance():
    from foldfin.control.guidance import PlannedPath, Tank
    from foldfin.control.planning import WALL_CLEARANCE, looping_free, path_points

    tank = Tank((0.0, 3.0), (0.0, 2.0))
    start, goal = (1.5, 0.7, 0.0), (1.5, 0.9, math.pi)  # an Omega turn towards x = 3 m

    def reach(pieces):
        return float(np.max(path_points(PlannedPath(tuple(pieces), (0,) * len(pieces)))[:, 0]))

    assert reach(looping_free(start, goal, 0.61, 0.4)) > 3.0 - WALL_CLEARANCE
    assert reach(looping_free(start, goal, 0.61, 0.4, tank)) <= 3.0 - WALL_CLEARANCE


@pytest.mark.slow  # the turning radius and curve of another robot, then the course: 5-12 s
def test_the_lanes_finish_with_a_robot_that_turns_wider():
    doc = tomllib.loads((EXAMPLES / "lanes.toml").read_text())
    from foldfin.config.presets import get_config

    c_m = get_config("paper", "T2").body_hydro.moment_coefficient
    doc["fixed"]["body_hydro"] = {"moment_coefficient": 1.3 * c_m}
    run = run_course(course_from_dict(doc, "lanes"))
    # C_M x 1.3 turns at 0.404 m: at 1.5 times that the U-turn reaches past the wall at
    # x = 3 m, so its join takes a smaller radius
    assert run.outcome == "finished"
