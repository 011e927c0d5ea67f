"""Benchmark: every target of issue 18 (control for a real tank) measured in one table.

Each target's figure, its goal and pass or fail, every course run once (T2 at 0.75 Hz, the
paper preset, 20 samples/s unless said; docs/control.md gives the courses):

* the heading loop, the rate law with its scheduled gains (``law = "rate"``, through
  ``scripts/heading_targets.py``'s functions, settling into +-3 degrees): 10 degree steps
  at eight stroke phases and on T1-T4 at 0.5, 0.75 and 1.25 Hz; 90 and 180 degree steps;
  135 degree steps on T1-T4 at the three frequencies and on T2 with
  C_M, C_d, C_D, C_L, C_a off by -30 % and +30 %;
* guidance: ``examples/current_line.toml`` (a 0.05 m/s current across the line; the standing
  offset is the mean |cross-track error| over the line's last 0.8 m, after convergence),
  ``examples/zigzag.toml`` (corners 60-120 degrees) and ``examples/lanes.toml`` (a U-turn
  between lanes 0.2 m apart): cross-track RMS from the planned path, and no loop (the
  robot's heading never spans more than 90 degrees beyond the planned path's);
* noisy sensors (5 degree and 5 cm camera noise, 0.05 rad/s gyro noise, the EKF: the
  ``[navigation]`` of ``examples/noisy_square.toml``): the 135 degree step on seeds 0-3 and
  ``examples/noisy_square.toml`` on seeds 0-5;
* coefficients: every path example (the square ``examples/course_square.toml``, the
  zigzag, the lanes, the current line, the noisy square on seed 0) with each of C_M, C_d,
  C_D, C_L, C_a off by -30 % and +30 %: the runs that finish, and the current line's
  standing offset; for comparison, the same for the square as a polyline
  (``examples/course_square_polyline.toml``).

``--quick`` runs the current line, the 90 degree step and the noisy 135 degree step on seed
0: the same code in seconds.

Last line, one JSON object: ``{"targets": <n>, "passed": <n>, "current_offset_m": <m>,
"wall_s": <s>}``.
Usage: python benchmarks/bench_control.py [--quick]
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import time
import tomllib
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

import heading_targets  # noqa: E402  (scripts/heading_targets.py)

from foldfin.config.presets import get_config  # noqa: E402
from foldfin.control.course import course_from_dict  # noqa: E402
from foldfin.control.planning import path_points  # noqa: E402
from foldfin.control.run import CourseRun, run_course  # noqa: E402
from foldfin.control.scoring import step_response  # noqa: E402

EXAMPLES = ROOT / "examples"
PATH_COURSES = ("course_square", "zigzag", "lanes", "current_line", "noisy_square")
"""The path courses run with each coefficient off by +-30 % (the examples, planned paths)."""
UNPLANNED = ("course_square_polyline",)
"""Path courses without a planned path, run the same way for comparison (not a target)."""
LOOP_MARGIN_DEG = 90.0
"""A run loops when its heading spans more than the planned path's plus this, deg (a loop
adds 360)."""
TAIL_M = 0.8
"""The current line's last stretch over which its standing offset is measured, m."""


def example(name: str) -> dict:
    """The parsed ``examples/NAME.toml``."""
    return tomllib.loads((EXAMPLES / f"{name}.toml").read_text())


def run_example(doc: dict, name: str, seed: int = 0) -> CourseRun:
    return run_course(course_from_dict(doc, name), seed)


def standing_offset(run: CourseRun) -> float:
    """Mean |cross-track error| (m) of a one-line course over the line's last
    :data:`TAIL_M` m."""
    (x0, y0), (x1, y1) = run.course.guidance.lanes[0]
    length = math.hypot(x1 - x0, y1 - y0)
    tx, ty = (x1 - x0) / length, (y1 - y0) / length
    dx, dy = run.result["X"] - x0, run.result["Y"] - y0
    tail = dx * tx + dy * ty >= length - TAIL_M
    return float(np.mean(np.abs(-dx[tail] * ty + dy[tail] * tx)))


def heading_excess_deg(run: CourseRun) -> float:
    """How far the robot's unwrapped heading spans beyond the planned path's tangent, deg."""
    course = run.course
    plan = course.guidance.route(course.config, course.start[:2], course.waypoints,
                                 run.metrics.gains.get("acceptance", 0.0))
    points = path_points(plan)
    steps = np.diff(points, axis=0)
    steps = steps[np.hypot(*steps.T) > 1e-9]
    tangent = np.unwrap(np.arctan2(steps[:, 1], steps[:, 0]))
    psi = run.result["psi"]
    excess = max(float(np.max(psi) - np.max(tangent)), float(np.min(tangent) - np.min(psi)),
                 0.0)
    return math.degrees(excess)


def noisy_step(seed: int) -> tuple[str, float]:
    """(outcome, settling s into +-3 deg) of the 135 degree step of the default heading loop
    through the noisy square's sensors and EKF."""
    doc = {"title": "135 deg, noisy sensors", "preset": "paper", "fin": "T2",
           "time_limit": 25.0, "headings": [[0.0, 0.0], [5.0, 135.0]],
           "fixed": {"run": {"sample_rate": 20.0}}, "start": {"x": 1.5, "y": 1.0},
           "controller": {"name": "heading-pid"},
           "navigation": example("noisy_square")["navigation"]}
    run = run_example(doc, "noisy_step", seed)
    t, psi = run.result.time, run.result["psi"]
    response = step_response(t, psi, math.radians(135.0), 5.0, float(t[-1]),
                             band=math.radians(3.0))
    return run.outcome, response.settling_time


def perturbed(doc: dict, key: str, factor: float) -> dict:
    """``doc`` with the configuration field ``key`` (section.field) scaled by ``factor``."""
    section, name = key.split(".")
    base = get_config(doc.get("preset", "paper"), doc.get("fin", "T2"))
    out = copy.deepcopy(doc)
    out.setdefault("fixed", {}).setdefault(section, {})[name] = \
        getattr(getattr(base, section), name) * factor
    return out


Row = tuple[str, str, str, bool | None]
"""(target, goal, measured, passed; None: a comparison, not a target)."""
"""(target, goal, measured figure, passed)."""


def heading_rows(quick: bool) -> list[Row]:
    across = heading_targets.RATE  # the loop that meets the targets (docs/control.md)
    rows: list[Row] = []
    if not quick:
        run = run_example(example("heading_small_steps"), "small_steps")
        worst = max(s.response.overshoot_pct for s in run.metrics.steps)
        rows.append(("10 deg steps at 8 stroke phases, worst overshoot", "<= 10 %",
                     f"{worst:.1f} %", worst <= 10.0))
        worst_of, missed = [], []
        for fin in heading_targets.FINS:
            for frequency in heading_targets.FREQUENCIES:
                doc = heading_targets.small_steps(example("heading_small_steps"), fin,
                                                  frequency)
                run = run_example(doc, fin)
                worst = max(s.response.overshoot_pct for s in run.metrics.steps)
                worst_of.append(worst)
                if worst > 10.0:
                    missed.append(f"{fin} {frequency:g} Hz {worst:.1f} %")
        rows.append(("10 deg steps on T1-T4 at 0.5/0.75/1.25 Hz, worst overshoot",
                     "<= 10 %", f"max {max(worst_of):.1f} %"
                     + (f" (over: {', '.join(missed)})" if missed else ""), not missed))
    _, _, s3, _, _ = heading_targets.step(90.0, across)
    rows.append(("90 deg step, settling into +-3 deg", "<= 8 s", f"{s3:.2f} s", s3 <= 8.0))
    if quick:
        return rows
    _, overshoot, s3, _, size = heading_targets.step(180.0, across)
    rows.append(("180 deg step, settling into +-3 deg, the rule's way", "<= 14 s",
                 f"{s3:.2f} s, turned {size:+.0f} deg, overshoot {overshoot:.1f} %",
                 s3 <= 14.0))
    settle, never = [], []
    for fin in heading_targets.FINS:
        for frequency in heading_targets.FREQUENCIES:
            _, _, s3, _, _ = heading_targets.step(135.0, across, fin, frequency, window=24.0)
            (settle if math.isfinite(s3) else never).append(s3 if math.isfinite(s3)
                                                            else f"{fin} {frequency:g} Hz")
    rows.append(("135 deg step on T1-T4 at 0.5/0.75/1.25 Hz settles into +-3 deg",
                 "all 12", f"{len(settle)} of 12" + (f", {min(settle):.1f}-{max(settle):.1f} s"
                                                     if settle else ""), not never))
    settle, never = [], []
    base = get_config("paper", "T2")
    for name, key in heading_targets.COEFFICIENTS.items():
        section, field = key.split(".")
        for factor in (0.7, 1.3):
            value = getattr(getattr(base, section), field) * factor
            _, _, s3, _, _ = heading_targets.step(135.0, across, window=24.0,
                                                  fixed={key: value})
            (settle if math.isfinite(s3) else never).append(s3 if math.isfinite(s3)
                                                            else f"{name} x {factor:g}")
    rows.append(("135 deg step with C_M, C_d, C_D, C_L, C_a x 0.7 and x 1.3 settles",
                 "all 10", f"{len(settle)} of 10" + (f", {min(settle):.1f}-{max(settle):.1f} s"
                                                     if settle else "")
                 + (f" (never: {', '.join(never)})" if never else ""), not never))
    return rows


def guidance_rows(quick: bool, figures: dict) -> list[Row]:
    run = run_example(example("current_line"), "current_line")
    offset = standing_offset(run)
    figures["current_offset_m"] = offset
    rows: list[Row] = [("0.05 m/s current across a line (ILOS), standing offset", "<= 0.02 m",
                        f"{offset:.4f} m ({run.outcome}; RMS over the whole line "
                        f"{run.metrics.cross_track_rms_m:.3f} m)",
                        run.ok and offset <= 0.02)]
    if quick:
        return rows
    for name, what in (("zigzag", "corners 60-120 deg (zigzag)"),
                       ("lanes", "lane change and U-turn 0.2 m (lanes)")):
        run = run_example(example(name), name)
        excess = heading_excess_deg(run)
        rms = run.metrics.cross_track_rms_m
        rows.append((f"{what}: no loop, RMS from the planned path", "<= 0.05 m, no loop",
                     f"{rms:.3f} m, heading {excess:.0f} deg beyond the path's ({run.outcome})",
                     run.ok and rms <= 0.05 and excess <= LOOP_MARGIN_DEG))
    return rows


def noise_rows(quick: bool) -> list[Row]:
    seeds = (0,) if quick else (0, 1, 2, 3)
    times = [noisy_step(seed)[1] for seed in seeds]
    which = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}-{seeds[-1]}"
    rows: list[Row] = [(f"noisy sensors: 135 deg step settles into +-3 deg, {which}", "<= 12 s",
                        ", ".join(f"{s:.2f}" for s in times) + " s",
                        all(s <= 12.0 for s in times))]
    if quick:
        return rows
    doc = example("noisy_square")
    figures = []
    for seed in range(6):
        run = run_example(doc, "noisy_square", seed)
        figures.append((run.outcome, run.metrics.cross_track_rms_m))
    text = ", ".join(f"{rms:.3f}" if outcome == "finished" else outcome
                     for outcome, rms in figures)
    rows.append(("noisy sensors: the square (fillets, ILOS), RMS, seeds 0-5", "<= 0.08 m",
                 text + " m", all(o == "finished" and r <= 0.08 for o, r in figures)))
    return rows


def _perturbed_runs(courses: tuple[str, ...]) -> tuple[int, list[str], list[float]]:
    """(runs, the runs that did not finish, the current line's standing offsets, m) of
    ``courses`` with each coefficient x 0.7 and x 1.3."""
    failed, total, offsets = [], 0, []
    for course in courses:
        doc = example(course)
        for name, key in heading_targets.COEFFICIENTS.items():
            for factor in (0.7, 1.3):
                total += 1
                try:
                    run = run_example(perturbed(doc, key, factor), course)
                    outcome = run.outcome
                    if course == "current_line":
                        offsets.append(standing_offset(run))
                except ValueError as exc:  # a plan the perturbed robot's radius refuses
                    outcome = f"refused ({str(exc).split(': ')[1]})"
                if outcome != "finished":
                    failed.append(f"{course} {name} x {factor:g}: {outcome}")
    return total, failed, offsets


def coefficient_rows() -> list[Row]:
    total, failed, offsets = _perturbed_runs(PATH_COURSES)
    rows: list[Row] = [
        ("path courses with C_M, C_d, C_D, C_L, C_a x 0.7 and x 1.3 finish",
         f"all {total}", f"{total - len(failed)} of {total}"
         + (f" (not: {'; '.join(failed)})" if failed else ""), not failed),
        ("the current line's standing offset with the coefficients off", "<= 0.02 m",
         f"{min(offsets):.4f}-{max(offsets):.4f} m", max(offsets) <= 0.02)]
    total, failed, _ = _perturbed_runs(UNPLANNED)
    rows.append(("for comparison: the square as a polyline (no planning), coefficients off",
                 "-", f"{total - len(failed)} of {total} finish"
                 + (f" (not: {'; '.join(failed)})" if failed else ""), None))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="the current line, the 90 degree step and one noisy step only")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    figures: dict[str, float] = {}
    sections: list[Callable[[], list[Row]]] = [
        lambda: heading_rows(args.quick), lambda: guidance_rows(args.quick, figures),
        lambda: noise_rows(args.quick)]
    if not args.quick:
        sections.append(coefficient_rows)
    rows: list[Row] = []
    print("| target (issue 18) | goal | measured | pass |")
    print("|---|---|---|---|")
    for section in sections:
        for target, goal, measured, ok in section():
            rows.append((target, goal, measured, ok))
            shown = "-" if ok is None else "pass" if ok else "FAIL"
            print(f"| {target} | {goal} | {measured} | {shown} |", flush=True)
    targets = [r for r in rows if r[3] is not None]
    print(json.dumps({"targets": len(targets), "passed": sum(bool(r[3]) for r in targets),
                      "current_offset_m": round(figures["current_offset_m"], 6),
                      "wall_s": round(time.perf_counter() - start, 2)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
