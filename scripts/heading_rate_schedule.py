"""Search the rate law's table (:data:`foldfin.control.schedule.RATE_TABLE`) with the model
and print it.

For every fin T1-T4 at each frequency of ``FREQUENCIES`` (Hz), the heading loop with
``law = "rate"`` and one decision per stroke (``schedule = "auto"``, ``filter =
"stroke-mean"``, ``half_turn = "hysteresis"``) is run, for every near gain kp (1/s) and
prediction time kd (s, a fraction of the stroke period) of the grid, on the eight 10 degree
steps of ``examples/heading_small_steps.toml`` (at eight stroke phases) and on steps of 90,
135 and 180 degrees (preset ``paper``, 20 samples/s); the row kept is the one whose 10, 90
and 180 degree steps settle within +-3 degrees nearest their targets (the smallest of the
largest settling time over its target, ``TIMED``) among those whose small steps all
overshoot at most ``MAX_OVERSHOOT_PCT`` (a margin under the 10 % target) and whose 135
degree step settles. Usage:
python scripts/heading_rate_schedule.py [FIN ...] (two to four minutes per fin on one core).
"""

from __future__ import annotations

import itertools
import math
import sys
import tomllib
from pathlib import Path

from heading_targets import small_steps, step

from foldfin.control.course import course_from_dict
from foldfin.control.run import run_course
from foldfin.control.scoring import step_response

FINS = ("T1", "T2", "T3", "T4")
FREQUENCIES = (0.5, 0.75, 1.25)
"""Hz: the issue's range of stroke frequencies."""
KP = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4)
"""Near gains, 1/s."""
LEAD = (0.25, 0.275, 0.3, 0.5, 0.75, 1.0)
"""Prediction times in stroke periods (kd = lead / frequency, s)."""
TIMED = {10.0: 6.0, 90.0: 8.0, 180.0: 14.0}
"""The steps whose settling time is the objective, deg: their targets, s (the 90 and 180
degree steps': issue 18's, on T2 at 0.75 Hz; the slowest of the eight 10 degree steps: six
strokes at 0.75 Hz, less than the time between them in the example, so that a small step
does not creep)."""
BAND = math.radians(3.0)
"""The settling band, rad (+-3 degrees, the issue's)."""
MAX_OVERSHOOT_PCT = 8.0
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "heading_small_steps.toml"


def controller(kp: float, kd: float) -> dict:
    """The course's ``[controller]`` with the rate law at (kp 1/s, kd s)."""
    return {"schedule": "auto", "filter": "stroke-mean", "half_turn": "hysteresis",
            "law": "rate", "gains": {"kp": kp, "kd": kd, "ki": 0.0}}


def small_settling(run) -> float:
    """The slowest settling time (s) into +-3 degrees of the small steps of ``run`` (each
    measured until the next step; inf where one does not settle)."""
    t, psi = run.result.time, run.result["psi"]
    times = [start for start, _ in run.course.headings[1:]] + [float(t[-1])]
    targets = [heading for _, heading in run.course.headings[1:]]  # rad
    worst = 0.0
    for start, end, target in zip(times, times[1:], targets):
        settling = step_response(t, psi, target, start, end, band=BAND).settling_time
        worst = max(worst, math.inf if math.isnan(settling) else settling)
    return worst


def best(fin: str, frequency: float) -> tuple[float, float, float, float]:
    """(kp 1/s, kd s, largest overshoot % of the small steps, the largest settling time
    of the 10, 90 and 180 degree steps over its target)."""
    example = tomllib.loads(EXAMPLE.read_text())
    found = None
    for kp, lead in itertools.product(KP, LEAD):
        kd = round(lead / frequency, 3)
        example["controller"] = {"name": "heading-pid", **controller(kp, kd)}
        run = run_course(course_from_dict(small_steps(example, fin, frequency), "search"))
        overshoot = max(s.response.overshoot_pct for s in run.metrics.steps)
        if overshoot > MAX_OVERSHOOT_PCT:
            continue
        slowest = small_settling(run) / TIMED[10.0]
        for size, target in list(TIMED.items())[1:]:
            settling = step(size, controller(kp, kd), fin, frequency, window=24.0)[2]
            slowest = max(slowest, math.inf if math.isnan(settling) else settling / target)
            if found is not None and slowest >= found[3]:
                break
        if found is not None and slowest >= found[3]:
            continue
        if math.isnan(step(135.0, controller(kp, kd), fin, frequency, window=24.0)[2]):
            continue
        if found is None or slowest < found[3]:
            found = (kp, kd, overshoot, slowest)
    if found is None or math.isinf(found[3]):
        raise SystemExit(f"{fin} at {frequency:g} Hz: no gain of the grid settles")
    return found


if __name__ == "__main__":
    for fin in sys.argv[1:] or FINS:
        rows = []
        for frequency in FREQUENCIES:
            kp, kd, overshoot, slowest = best(fin, frequency)
            print(f"# {fin} {frequency:g} Hz: 10 deg steps overshoot <= {overshoot:.1f} %, "
                  f"10, 90 and 180 deg settle in <= {slowest:.2f} of their targets", flush=True)
            rows.append(f"({frequency!r}, {kp!r}, 0.0, {kd!r})")
        print(f'    "{fin}": ({", ".join(rows)}),', flush=True)
