"""Benchmark: fit C_L, C_M, C_a, C_d to the turning records of the example tank (8 frequencies).

The paper's identification (Sec. 4.4): turning radius, turning speed and hinge position over
0.5-2.25 Hz in steps of 0.25 Hz, 20 s records each, fitted from the presets' values
(C_L = 9.8875, C_M = 0.0123, C_a = 0.15, C_d = 1.62) with a multistart global phase (8 Sobol
points) and bounded least squares, the simulations on all cores. The rest of the model is at the
dataset's truth, so the errors printed are those of this fit alone. ``--quick`` fits the same
four coefficients to one experiment (the lowest frequency: the fewest strokes in its 20 s,
so the cheapest runs) from one Sobol point and one least-squares evaluation: the same code in
a few seconds, no accuracy.

Last line, one JSON object: ``{"fit_s": <seconds>, "simulations": <count>, "experiments":
<count>, "cost": <final cost>, "max_error_pct": <largest error against the truth, %>}``
(target: ``fit_s`` under 120 s on 2 cores).
Usage: python benchmarks/bench_identify.py [--quick] [--workers N] [--method
multistart|de|local] [--starts N]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from importlib import resources
from pathlib import Path

from foldfin.identification.evaluate import Evaluator
from foldfin.identification.fit import FitParameter, fit_parameters
from foldfin.identification.fit_methods import DifferentialEvolution, Local, Multistart
from foldfin.identification.record_load import load_records
from foldfin.identification.swim import SwimObjective, SwimProblem, group_experiments
from foldfin.identification.synthetic import TRUTH, truth_config

START = {"body_hydro.lift_coefficient": (9.8875, 2.0, 30.0),
         "body_hydro.moment_coefficient": (0.0123, 0.002, 0.06),
         "fin_hydro.inertia_coefficient": (0.15, 0.02, 1.0),
         "fin_hydro.drag_coefficient": (1.62, 0.4, 4.0)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=0, help="0: all cores")
    parser.add_argument("--method", default="multistart", choices=("multistart", "de", "local"))
    parser.add_argument("--starts", type=int, default=8)
    parser.add_argument("--quick", action="store_true",
                        help="one experiment, one start, one least-squares evaluation")
    args = parser.parse_args()
    tank = Path(str(resources.files("foldfin.data") / "example_tank"))
    records = load_records(tank / "swim", kinds=("encoder", "imu", "camera"))
    experiments = [e for e in group_experiments(records) if e.mode == "turn-left"]
    refinement = {}
    if args.quick:
        experiments = [min(experiments, key=lambda e: e.frequency)]
        args.starts, refinement = 1, {"max_nfev": 1}
    print(f"{len(experiments)} turning experiments: "
          + ", ".join(f"{e.frequency:g}" for e in experiments) + " Hz")
    problem = SwimProblem(truth_config(), experiments, SwimObjective())
    params = [FitParameter(k, *v) for k, v in START.items()]
    start = time.perf_counter()
    with Evaluator(args.workers or None) as evaluator:
        print(f"workers: {evaluator.workers} (cores available: {os.cpu_count()})")
        method = {"multistart": Multistart(starts=args.starts), "de": DifferentialEvolution(),
                  "local": Local()}[args.method]
        result = fit_parameters(problem, params, evaluator=evaluator, method=method,
                                stage="bench", **refinement)
        sims = evaluator.n_simulations
    fit_s = time.perf_counter() - start
    errors = []
    for e in result.estimates:
        t = TRUTH[e.name]
        errors.append(100 * abs(e.value / t - 1))
        print(f"{e.label:4s} {e.value:10.6g}  truth {t:<8g} error {100 * (e.value / t - 1):+6.2f} %"
              f"  se {100 * e.rel_se:5.2f} %  95 % CI [{e.ci[0]:.6g}, {e.ci[1]:.6g}]"
              f"  {'covers' if e.ci[0] <= t <= e.ci[1] else 'MISSES'} the truth")
    print(f"cost {result.initial_cost:.4g} -> {result.cost:.4g}; {result.message}; "
          f"warnings: {result.warnings or 'none'}")
    print(json.dumps({"fit_s": round(fit_s, 1), "simulations": sims,
                      "experiments": len(experiments), "cost": float(f"{result.cost:.4g}"),
                      "max_error_pct": round(max(errors), 2)}))


if __name__ == "__main__":
    main()
