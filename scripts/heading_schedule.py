"""Search the gain table of :mod:`foldfin.control.schedule` with the model and print it.

For every fin T1-T4 at each frequency of ``FREQUENCIES`` (Hz), the heading loop with one
decision per stroke (``apply = "stroke"``, ``control_period`` the stroke period,
``filter = "stroke-mean"``, ``half_turn = "hysteresis"``) is run on three 10 degree steps
(left, right, left) and on a 135 degree step (preset ``paper``, 20 samples/s) for every
(kp, kd) of the grid; the row kept is the one that settles the 135 degree step within +-3
degrees soonest among those whose 10 degree steps all overshoot at most
``MAX_OVERSHOOT_PCT`` (a margin under the 10 % target). Usage:
python scripts/heading_schedule.py [FIN ...] (two to three minutes per fin on one core).
"""

from __future__ import annotations

import itertools
import math
import sys

from foldfin.control.course import course_from_dict
from foldfin.control.run import run_course
from foldfin.control.scoring import step_response

FINS = ("T1", "T2", "T3", "T4")
FREQUENCIES = (0.5, 0.75, 1.25)
"""Hz: the issue's range of stroke frequencies."""
KP = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6)
"""1/rad."""
KD = (0.0, 0.1, 0.2)
"""s/rad."""
MAX_OVERSHOOT_PCT = 8.0
BAND = math.radians(3.0)
"""The settling band of the search, rad (+-3 degrees, the issue's)."""


def steps(fin: str, frequency: float, kp: float, kd: float, headings: list[list[float]],
          window: float) -> list[tuple[float, float]]:
    """(overshoot %, settling time s into +-3 degrees) of each step of ``headings`` ((time s,
    heading deg) after the first), each measured until the next, the last over ``window``
    s."""
    doc = {"preset": "paper", "fin": fin, "time_limit": headings[-1][0] + window,
           "fixed": {"run.sample_rate": 20.0, "drive.frequency": frequency},
           "headings": headings,
           "controller": {"name": "heading-pid", "schedule": "auto", "filter": "stroke-mean",
                          "half_turn": "hysteresis", "gains": {"kp": kp, "kd": kd, "ki": 0.0}}}
    run = run_course(course_from_dict(doc, "search"))
    t, psi = run.result.time, run.result["psi"]
    ends = [h[0] for h in headings[2:]] + [float(t[-1])]
    out = []
    for (start, target), end in zip(headings[1:], ends):
        response = step_response(t, psi, math.radians(target), start, end, band=BAND)
        out.append((response.overshoot_pct, response.settling_time))
    return out


def small_steps(fin: str, frequency: float, kp: float, kd: float) -> float:
    """The largest overshoot (%) of three 10 degree steps, left, right, left, six strokes
    apart from the fourth stroke boundary: from straight swimming and from a settled turn."""
    period = 1.0 / frequency
    times = [3.0 * period + 6.0 * period * k for k in range(3)]
    headings = [[0.0, 0.0]] + [[t, 10.0 * ((k + 1) % 2)] for k, t in enumerate(times)]
    return max(o for o, _ in steps(fin, frequency, kp, kd, headings, 6.0 * period))


def best(fin: str, frequency: float) -> tuple[float, float, float, float]:
    """(kp, kd, largest overshoot % of the 10 degree steps, settling s of the 135 degree
    step)."""
    found = None
    for kp, kd in itertools.product(KP, KD):
        overshoot = small_steps(fin, frequency, kp, kd)
        if overshoot > MAX_OVERSHOOT_PCT:
            continue
        start = 3.0 / frequency
        _, settling = steps(fin, frequency, kp, kd, [[0.0, 0.0], [start, 135.0]], 24.0)[0]
        if math.isnan(settling):
            continue
        if found is None or settling < found[3]:
            found = (kp, kd, overshoot, settling)
    if found is None:
        raise SystemExit(f"{fin} at {frequency:g} Hz: no gain of the grid settles")
    return found


if __name__ == "__main__":
    for fin in sys.argv[1:] or FINS:
        rows = []
        for frequency in FREQUENCIES:
            kp, kd, overshoot, settling = best(fin, frequency)
            print(f"# {fin} {frequency:g} Hz: 10 deg steps overshoot <= {overshoot:.1f} %, 135 deg "
                  f"settles in {settling:.1f} s", flush=True)
            rows.append(f"({frequency!r}, {kp!r}, 0.0, {kd!r})")
        print(f'    "{fin}": ({", ".join(rows)}),', flush=True)
