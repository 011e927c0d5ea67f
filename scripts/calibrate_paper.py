"""Calibrate the ``paper`` preset: what the paper never gives, fitted to its reported T2 figures.

Targets (Sections 5.1, 5.3, Table IV; fin type T2):
* straight speed 0.231 m/s at 0.75 Hz, the speed peaking between 0.5 and 1.0 Hz and falling
  above 1 Hz;
* turning radius 0.25-0.33 m over 0.5-2.25 Hz, decreasing with frequency.

Free parameters, each within bounds that docs/model.md justifies physically; every parameter
the paper prints stays as printed:
* stage 1 (straight): actuator damping b_M, joint rest angle, the hinge stops where the fin
  meets the body side (on or off; their angle, stiffness and damping), and how Eq. 17 averages
  the direction error;
* stage 2 (turning): the treatment of the non-driven fin (free, locked, or a PD servo with
  gains kp, kd).

Usage: python scripts/calibrate_paper.py [--quick] [--workers N]
Writes src/foldfin/data/paper_calibration.toml and prints the achieved figures.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import time

import numpy as np
from scipy.optimize import differential_evolution

from foldfin import analyse, simulate
from foldfin.config.presets import calibration, literal
from foldfin.formats.toml import dumps

TARGET_SPEED = 0.231  # m/s at 0.75 Hz, T2 (Sec. 5.1)
RADIUS_BAND = (0.25, 0.33)  # m (Table IV)
STRAIGHT_FREQS = (0.5, 0.75, 1.0, 1.25, 1.5)
TURN_FREQS = tuple(0.5 + 0.25 * k for k in range(8))  # 0.5 .. 2.25 Hz

# bounds (docs/model.md, "Calibration"): b_M log10 in N m s/rad, rest angle rad, stop angle
# rad, stop stiffness log10 N m/rad, stop damping N m s/rad
STAGE1_BOUNDS = [(-5.0, -3.0), (-0.17, 0.35), (0.0, 0.52), (-1.3, 0.0), (0.0, 0.01)]
STAGE2_BOUNDS = [(-4.0, -0.5), (-6.0, -2.3)]  # log10 kp (N m/rad), log10 kd (N m s/rad)

BAD = 10.0


def stage1_overrides(x, modulation, stops):
    over = {"actuator.damping": 10 ** x[0], "joint.rest_angle": float(x[1]),
            "options.modulation_error": modulation}
    if stops:
        over.update({"options.hinge_stops": "spring-damper", "actuator.stop_margin": float(x[2]),
                     "actuator.stop_stiffness": 10 ** float(x[3]),
                     "actuator.stop_damping": float(x[4])})
    return over


def speeds(over, freqs=STRAIGHT_FREQS):
    out = []
    for f in freqs:
        m = analyse(simulate(literal("T2").with_overrides({**over, "drive.frequency": f})))
        out.append(m.mean_speed_m_s if m.status == "ok" else math.nan)
    return np.array(out)


def stage1_loss(x, modulation, stops):
    v = speeds(stage1_overrides(x, modulation, stops))
    if not np.all(np.isfinite(v)):
        return BAD
    i75 = STRAIGHT_FREQS.index(0.75)
    loss = (v[i75] / TARGET_SPEED - 1) ** 2
    relu = lambda z: max(0.0, z)  # noqa: E731
    shape = (relu(v[0] - v[i75]) + relu(v[2] - v[i75]) + sum(relu(v[k + 1] - v[k])
                                                             for k in range(2, len(v) - 1)))
    return loss + 4 * (shape / TARGET_SPEED) ** 2


def radii(over, freqs=TURN_FREQS):
    out = []
    for f in freqs:
        m = analyse(simulate(literal("T2").with_overrides(
            {**over, "drive.frequency": f, "drive.mode": "turn-left"})))
        out.append(m.turning_radius_m if m.status == "ok" and m.turning_radius_m else math.nan)
    return np.array(out)


def turn_loss_of_radii(r):
    if not np.all(np.isfinite(r)):
        return BAD
    lo, hi = RADIUS_BAND
    from_1hz = np.array(TURN_FREQS) >= 1.0
    outside = np.where(r > hi, r - hi, 0) + np.where(r < lo, lo - r, 0)
    rising = np.maximum(np.diff(r), 0)
    mid = 0.5 * (lo + hi)
    # the bar is the band from 1 Hz up; below 1 Hz only the decreasing trend counts
    return float(100 * np.sum(outside[from_1hz] ** 2) + 10 * np.sum(rising ** 2)
                 + 0.01 * np.mean((r[from_1hz] - mid) ** 2))


def stage2_loss(x, base):
    over = {**base, "options.passive_fin": "servo", "actuator.servo_kp": 10 ** x[0],
            "actuator.servo_kd": 10 ** x[1]}
    return turn_loss_of_radii(radii(over))


def write_calibration(path, values, report):
    """Write the calibration file: ``[values.<section>]`` overrides and a ``[report]``."""
    sections: dict[str, dict] = {}
    for key, value in values.items():
        sec, _, name = key.partition(".")
        sections.setdefault(sec, {})[name] = value if isinstance(value, str) else float(value)
    report = {k: v if isinstance(v, str) else float(v) for k, v in report.items()}
    path.write_text(dumps({"values": sections, "report": report}, header=(
        "Written by scripts/calibrate_paper.py -- rerun it to regenerate.\n"
        "Overrides of the literal preset that make the 'paper' preset.")))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small populations (a smoke run)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--turning-only", action="store_true",
                        help="keep the stored stage-1 values and redo stage 2")
    args = parser.parse_args()
    popsize, maxiter = (4, 3) if args.quick else (6, 14)
    start = time.perf_counter()
    best = None
    if args.turning_only:
        stored = {k: v for k, v in calibration().items()
                  if not k.startswith("actuator.servo") and k != "options.passive_fin"}
        stage1 = (stored, None)
    else:
        stage1 = None
    for modulation in () if stage1 else ("instantaneous", "cycle-average"):
        for stops in (True, False):
            bounds = STAGE1_BOUNDS if stops else STAGE1_BOUNDS[:2] + [(0.0, 0.0)] * 3
            res = differential_evolution(stage1_loss, bounds, args=(modulation, stops),
                                         popsize=popsize, maxiter=maxiter, seed=1, tol=1e-4,
                                         polish=False, workers=args.workers,
                                         updating="deferred")
            print(f"stage 1 {modulation:13s} stops={stops!s:5s} loss={res.fun:.4g} "
                  f"x={np.round(res.x, 4)}  ({time.perf_counter() - start:.0f} s)", flush=True)
            if best is None or res.fun < best[0]:
                best = (res.fun, res.x, modulation, stops)
    if stage1:
        values = stage1[0]
    else:
        _, x1, modulation, stops = best
        values = stage1_overrides(x1, modulation, stops)
    v = speeds(values)
    print("straight speeds", dict(zip(STRAIGHT_FREQS, np.round(v, 4))))
    candidates = {}
    for passive in ("free", "locked"):
        over = {**values, "options.passive_fin": passive}
        candidates[passive] = (turn_loss_of_radii(radii(over)), over)
    res = differential_evolution(stage2_loss, STAGE2_BOUNDS, args=(values,), popsize=popsize,
                                 maxiter=maxiter, seed=2, tol=1e-4, polish=False,
                                 workers=args.workers, updating="deferred")
    candidates["servo"] = (res.fun, {**values, "options.passive_fin": "servo",
                                     "actuator.servo_kp": 10 ** res.x[0],
                                     "actuator.servo_kd": 10 ** res.x[1]})
    for name, (loss, _) in candidates.items():
        print(f"stage 2 passive fin {name:6s} loss={loss:.4g}")
    # the simplest treatment (free, then locked, then servo with two gains) that comes within
    # 1e-4 of the best loss: extra parameters must earn their place
    best_loss = min(loss for loss, _ in candidates.values())
    passive = next(k for k in ("free", "locked", "servo") if candidates[k][0] <= best_loss + 1e-4)
    values = candidates[passive][1]
    r = radii(values)
    print("turning radii", dict(zip(TURN_FREQS, np.round(r, 4))))
    report = {f"speed_{f:g}Hz_m_s": float(s) for f, s in zip(STRAIGHT_FREQS, v)}
    report.update({f"radius_{f:g}Hz_m": float(x) for f, x in zip(TURN_FREQS, r)})
    report["elapsed_s"] = round(time.perf_counter() - start, 1)
    target = pathlib.Path(__file__).resolve().parents[1] / "src/foldfin/data/paper_calibration.toml"
    write_calibration(target, values, report)
    print(f"wrote {target} in {report['elapsed_s']} s")


if __name__ == "__main__":
    main()
