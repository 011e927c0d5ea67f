"""Measure the heading loop across the range against issue 18's targets and print the
figures of docs/control.md, "The heading loop across the range": 10 degree steps at eight
stroke phases (``examples/heading_small_steps.toml``, and its steps on every fin T1-T4 at
0.5, 0.75 and 1.25 Hz), 90 and 180 degree steps, a 135 degree
step on every fin T1-T4 at 0.5, 0.75 and 1.25 Hz, and the 135 and 90 degree steps on T2 with
each of C_M, C_d, C_D, C_L, C_a off by -30 % and +30 %. Settling into +-3 degrees (the issue's band)
and, for comparison with the pinned figures, +-5 degrees. Usage:
python scripts/heading_targets.py [--default | --rate] (a few minutes on one core;
``--default``: the default loop, kp 0.7 kd 0.3 at 0.1 s, instead; ``--rate``: the rate law,
``law = "rate"`` with its scheduled gains).
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

from foldfin.config.presets import get_config
from foldfin.control.course import course_from_dict
from foldfin.control.run import run_course
from foldfin.control.scoring import step_response

FINS = ("T1", "T2", "T3", "T4")
FREQUENCIES = (0.5, 0.75, 1.25)
"""Hz."""
ACROSS = {"schedule": "auto", "filter": "stroke-mean", "half_turn": "hysteresis"}
RATE = {**ACROSS, "law": "rate"}
COEFFICIENTS = {"C_M": "body_hydro.moment_coefficient", "C_d": "fin_hydro.drag_coefficient",
                "C_D": "body_hydro.drag_coefficient", "C_L": "body_hydro.lift_coefficient",
                "C_a": "fin_hydro.inertia_coefficient"}


def step(size_deg, controller, fin="T2", frequency=0.75, window=20.0, fixed=None):
    """(outcome, overshoot %, settling s into +-3 deg, into +-5 deg, size deg) of one step
    at the fourth stroke boundary."""
    start = 3.0 / frequency
    doc = {"preset": "paper", "fin": fin, "time_limit": start + window,
           "fixed": {"run.sample_rate": 20.0, "drive.frequency": frequency, **(fixed or {})},
           "headings": [[0.0, 0.0], [start, size_deg]],
           "controller": {"name": "heading-pid", **controller}}
    run = run_course(course_from_dict(doc, "targets"))
    t, psi = run.result.time, run.result["psi"]
    target = math.radians(size_deg)
    r3 = step_response(t, psi, target, start, float(t[-1]), band=math.radians(3.0))
    r5 = step_response(t, psi, target, start, float(t[-1]))
    return run.outcome, r3.overshoot_pct, r3.settling_time, r5.settling_time, r3.size_deg


def small_steps(example, fin, frequency):
    """The course of ``examples/heading_small_steps.toml`` (parsed) for ``fin`` at
    ``frequency`` (Hz): its eight 10 degree steps, six strokes and one eighth of a stroke
    apart from the fourth stroke boundary."""
    period = 1.0 / frequency
    times = [3.0 * period + k * (6.0 * period + period / 8.0) for k in range(8)]
    return {**example, "fin": fin, "time_limit": times[-1] + 6.0 * period,
            "fixed": {**example["fixed"], "drive.frequency": frequency},
            "headings": [[0.0, 0.0]] + [[t, 10.0 * ((k + 1) % 2)] for k, t in enumerate(times)]}


def show(label, figures):
    outcome, overshoot, s3, s5, size = figures
    print(f"{label}: {outcome}, turned {size:+.0f} deg, overshoot {overshoot:.1f} %, "
          f"settles +-3 deg {s3:.2f} s, +-5 deg {s5:.2f} s", flush=True)


if __name__ == "__main__":
    default = "--default" in sys.argv
    controller = {} if default else RATE if "--rate" in sys.argv else ACROSS
    if not default:
        example = tomllib.loads(Path("examples/heading_small_steps.toml").read_text())
        example["controller"] = {"name": "heading-pid", **controller}
        run = run_course(course_from_dict(example, "small steps"))
        worst = max(s.response.overshoot_pct for s in run.metrics.steps)
        print("small steps:", ", ".join(f"{s.response.overshoot_pct:.1f}"
                                        for s in run.metrics.steps), f"% (worst {worst:.1f})")
        for fin in FINS:
            for frequency in FREQUENCIES:
                run = run_course(course_from_dict(small_steps(example, fin, frequency), fin))
                worst = max(s.response.overshoot_pct for s in run.metrics.steps)
                print(f"small steps {fin} {frequency:g} Hz: {run.outcome}, worst overshoot "
                      f"{worst:.1f} %", flush=True)
    for size in (10.0, 90.0, -90.0, 180.0):
        show(f"T2 0.75 Hz {size:+g} deg", step(size, controller))
    for fin in FINS:
        for frequency in FREQUENCIES:
            show(f"{fin} {frequency:g} Hz 135 deg", step(135.0, controller, fin, frequency,
                                                          window=24.0))
    base = get_config("paper", "T2")
    for name, key in COEFFICIENTS.items():
        section, field = key.split(".")
        value = getattr(getattr(base, section), field)
        for factor in (0.7, 1.3):
            for size in (135.0, 90.0):
                show(f"T2 {size:g} deg {name} x {factor:g}",
                     step(size, controller, window=24.0, fixed={key: value * factor}))
