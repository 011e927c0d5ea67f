"""Benchmark: 20 s of swimming (paper preset, T2, 0.75 Hz), compiled engine vs numpy reference.

Both runs use the same tolerances, at which the metrics are converged to 1e-4 (checked here by
a run at a tenfold tighter tolerance). Compilation is cached and not counted; the first call in
this process (cache load) and a cold compile (empty cache, in a subprocess) are reported too.

Last line: ``single_run_s=<compiled s> reference_s=<s> speedup=<ratio>``.
Usage: python benchmarks/bench_simulate.py [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

KEYS = ("mean_speed_m_s", "input_power_w", "output_power_w", "mechanical_power_w",
        "cost_of_transport_j_kg_m", "strouhal", "hinge_sweep_deg")


def rel_diff(a, b):
    return max(abs(a[k] - b[k]) / max(abs(b[k]), 1e-300) for k in KEYS)


def cold_compile_seconds() -> float:
    code = ("import time; t=time.perf_counter(); from foldfin.simulation import simulate; "
            "from foldfin.config.presets import get_config; simulate(get_config()); "
            "print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-cold", action="store_true", help="skip the cold-compile run")
    args = parser.parse_args()
    t0 = time.perf_counter()
    from foldfin.metrics import analyse
    from foldfin.config.presets import get_config
    from foldfin.simulation import simulate
    config = get_config("paper", "T2")
    first = simulate(config)
    first_call = time.perf_counter() - t0
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        result = simulate(config)
        times.append(time.perf_counter() - start)
    single = min(times)
    compiled = analyse(result).to_dict()
    tight = analyse(simulate(config.with_overrides({"solver.rtol": config.solver.rtol / 10,
                                                    "solver.atol": config.solver.atol / 10})))
    start = time.perf_counter()
    reference = analyse(simulate(config, engine_name="reference")).to_dict()
    reference_s = time.perf_counter() - start
    print(f"compiled:  {single:.4f} s (best of {args.repeats}; {first.stats['n_steps']} steps, "
          f"{first.stats['n_rhs']} rhs calls), first call in this process {first_call:.2f} s")
    if not args.no_cold:
        print(f"cold compile + first run (empty numba cache): {cold_compile_seconds():.1f} s")
    print(f"reference: {reference_s:.2f} s (numpy right-hand side on scipy solve_ivp RK45)")
    print(f"metric change with a 10x tighter tolerance: {rel_diff(compiled, tight.to_dict()):.2e}")
    print(f"compiled vs reference metrics: {rel_diff(compiled, reference):.2e}")
    for k in KEYS:
        print(f"  {k:28s} compiled {compiled[k]:.6g}  reference {reference[k]:.6g}")
    print(f"single_run_s={single:.4f} reference_s={reference_s:.2f} "
          f"speedup={reference_s / single:.0f}")


if __name__ == "__main__":
    main()
