"""Benchmark: 20 s of swimming (paper preset, T2, 0.75 Hz), compiled engine vs numpy reference.

The compiled engine runs the full 20 s (best of ``--repeats``); its metrics are checked against
a run at a tenfold tighter tolerance. The plain numpy + scipy reference (the Kane/Newton-Euler
right-hand side of ``foldfin.model.reference`` on ``scipy.integrate.solve_ivp`` RK45, the same
tolerances) costs ~30 s per simulated second, so it is timed on the first
``--reference-seconds`` (default 2 s, 1.5 stroke cycles) of the same configuration and its
time is scaled per simulated second to the 20 s run; the output says so. Its trajectory over
those seconds is compared with the compiled run's, in units of the compiled run's own
integration error (its distance from the run at the tenfold tighter tolerance, state by state):
the two are the same Dormand-Prince 5(4) pair with different step controllers, and at the
preset's tolerance either one's global error (the folding hinges' non-smooth stiffness costs it
hundreds of per-step tolerances ``atol + rtol max|x|`` within half a second) dwarfs the
difference between them, so a figure below 1 says the two models agree to within what the
tolerance resolves, one above it that they differ. Compilation is cached and not counted; the
first call in this process (cache load) and a cold compile (empty cache, in a subprocess) are
reported too. Runs in about three minutes on 2 cores (most of it the ROS34PW2 run).

``--quick`` runs the same code on 8 s of swimming (six strokes: the shortest run whose metrics
find a steady cycle; the bending panels four strokes at 3 Hz, rtol 1e-4), one repeat, 0.05 s
of reference and no cold compile: a few seconds, figures of no weight.

Last line, one JSON object: ``{"single_run_s": <compiled s>, "reference_s": <reference s
scaled to the run>, "speedup": <ratio>, "first_call_s": <s>, "tight_rel_diff": <metric
change with a 10x tighter tolerance>, "reference_err_global": <worst state difference in
units of the compiled run's integration error>, "duration_s": <simulated s>}``.
The six-degree-of-freedom robot (``body3d.dynamics = "six-dof"``) runs the same configuration:
``single_run_3d_s`` and ``ratio_3d`` (its time over the planar run's); then the same robot with
bending TPU panels of 4 segments (``panel.segments = 4``): ``single_run_flex4_s`` and
``ratio_flex4`` (per simulated second); then that run with the Rosenbrock-W method
(``solver.method = "ros34pw2"``), timed once after its warm-up run (it takes about ten times
DOPRI5's steps on TPU): ``single_run_flex4_w_s``; and the DOPRI5 run
with the chordwise added mass (``panel.added_mass = "potential"``): ``ratio_flex4_potential``;
and the DOPRI5 run with each panel on its lowest clamped mode (``panel.modes = 1``), timed as
``ratio_flex4``: ``single_run_flex4_modes1_s`` and ``ratio_flex4_modes1``; and that run at the
rigid run's accuracy, ``rtol_flex4_modes1_same_accuracy`` and
``ratio_flex4_modes1_same_accuracy``: the loosest rtol of 1e-3 .. 1e-6 whose metrics lie as close
to the same run's at rtol 1e-8 as the rigid run's (at the preset's rtol 1e-6) lie to the rigid
run's at 1e-8, the comparison of a work-precision diagram (Hairer, Norsett, Wanner, *Solving
ODEs I*, Sec. II.10). A run of equal tolerance is not a run of equal accuracy: the bending
panel's first mode makes DOPRI5 take steps at rtol 1e-6 that buy accuracy the rigid run does
not have.

``ratio_3d`` comes from pairs: after one warm run of each, the planar run and the six-DOF run
alternate (planar, six-DOF, planar, ...), ``--repeats`` pairs, and the ratio is the median of
the pairs' ratios. A shared machine's speed drifts by tens of per cent within a minute; the two
runs of a pair are timed seconds apart, so the drift between them is small and the median
discards the pairs it caught, where a ratio of two minima taken a minute apart carries the
whole drift. The bending panels' ratios (``ratio_flex4``, ``ratio_flex4_modes1``,
``ratio_flex4_modes1_same_accuracy``, ``ratio_flex4_potential``) come from pairs too, per
simulated second: each pair is an untimed planar run, the timed planar run and the timed
bending run, and the ratio is the median of the pairs' (``min(--repeats, 3)`` pairs, one for
the chordwise added mass; the whole chain's after a warm-up run, whose kernels the others
share). The untimed run is there because a planar run right after a bending run of seconds
starts on caches the long run took over and would flatter the pair (1.5 times its time in
one earlier measurement; today, 8 runs each way: a median 0.150 s right after a bending run,
0.146 s after it and one untimed planar run, 0.139 s among planar runs alone). The minima of
runs a minute apart, which these ratios were before, carry the machine's drift: this shared
machine has slowed the planar run's integration from 0.075 to 0.183 s within one minute, and
the bending runs of seconds less.
``single_run_s``, ``single_run_3d_s`` and ``single_run_flex4_s`` are the minima of their
runs' times (the planar one over its pairs with the six-DOF robot).
``stability_floor_flex4`` and ``stability_floor_flex4_modes1``: the fewest DOPRI5 steps the
bending panels' fastest mode allows in the run (its duration over
:func:`foldfin.simulation.bending_step_limit` at the start), over the rigid run's steps: no
right-hand side, however cheap, brings a ratio below this one times the cost of a step
relative to the rigid run's.

Usage: python benchmarks/bench_simulate.py [--quick] [--repeats N] [--reference-seconds S]
[--no-cold]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

KEYS = ("mean_speed_m_s", "input_power_w", "output_power_w", "mechanical_power_w",
        "cost_of_transport_j_kg_m", "strouhal", "hinge_sweep_deg")


def stability_floor(config, rigid_steps_per_s):
    """(the fewest DOPRI5 steps per simulated second that the bending panels' fastest mode
    allows ``config`` at its start state, over ``rigid_steps_per_s``; that mode's step limit
    in s)."""
    from foldfin.simulation import bending_step_limit

    h_max = bending_step_limit(config).h_max
    return (1.0 / h_max) / rigid_steps_per_s, h_max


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


def reference_run(config, t_end):
    """The reference right-hand side on solve_ivp RK45 from 0 to ``t_end`` (s), piece by piece
    between the drive's break times as ``simulate(engine_name="reference")`` does; returns
    (sample times, states at them, wall seconds)."""
    from scipy.integrate import solve_ivp

    from foldfin.model import engine
    from foldfin.model.packing import pack
    from foldfin.model.reference import ReferenceModel
    from foldfin.model.scenario import break_times, sample_times

    model = ReferenceModel(config)
    t_out = sample_times(config)
    t_out = t_out[t_out <= t_end]
    breaks = break_times(config)
    edges = np.unique(np.concatenate([[0.0], breaks[breaks < t_end], [t_end]]))
    P = pack(config)
    y, D = model.y0.copy(), model.D0.copy()
    states = [y.copy()]
    start = time.perf_counter()
    for t0, t1 in zip(edges[:-1], edges[1:]):
        t_eval = np.unique(np.append(t_out[(t_out > t0) & (t_out <= t1)], t1))
        sol = solve_ivp(lambda t, x: model.rhs(t, x, D), (t0, t1), y, method="RK45",
                        rtol=config.solver.rtol, atol=config.solver.atol, t_eval=t_eval)
        if sol.status != 0:
            raise RuntimeError(f"reference run failed at t = {t0}: {sol.message}")
        states.extend(sol.y.T[np.isin(t_eval, t_out)])
        y = sol.y[:, -1].copy()
        engine.on_break.py_func(t1, y, P, D)
    return t_out, np.array(states), time.perf_counter() - start


def best_run(config, repeats, warm=True):
    """(the best wall time of ``repeats`` runs of ``config`` in s, the last run's result),
    compiled and cached before it is timed (``warm``: by a run of its own; otherwise its
    kernels are an earlier run's)."""
    from foldfin.simulation import simulate

    if warm:
        simulate(config)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = simulate(config)
        times.append(time.perf_counter() - start)
    return min(times), result


def bracketed_runs(planar, other, pairs, warm=True):
    """:func:`paired_runs` of the bending-panel configuration ``other`` against ``planar``
    with an untimed planar run before each timed one (it takes the caches back from
    ``other``'s previous run); ``warm``: a warm-up run of ``other`` first (otherwise its
    kernels are an earlier run's). Returns (the least time of ``other`` in s, the median over
    the pairs of its time per simulated second over the planar run's, the pairs' ratios, the
    last result of ``other``)."""
    times_planar, times_other, _, result = paired_runs(planar, other, pairs, warm=warm,
                                                       rewarm=True)
    ratios = [(t_o / other.run.duration) / (t_p / planar.run.duration)
              for t_p, t_o in zip(times_planar, times_other)]
    return min(times_other), float(np.median(ratios)), ratios, result


def spread(ratios):
    """``ratios`` as the text ``median (least to largest of n pairs)``."""
    return (f"{np.median(ratios):.2f} x the rigid run per simulated second (median of "
            f"{len(ratios)} bracketed pair(s), {min(ratios):.2f} to {max(ratios):.2f})")


def with_rtol(config, rtol):
    """``config`` at relative tolerance ``rtol``, its absolute tolerance scaled alike."""
    s = config.solver
    return config.with_overrides({"solver.rtol": rtol, "solver.atol": s.atol * rtol / s.rtol})


def same_accuracy(rigid, rigid_metrics, other, repeats, tolerances=(1e-3, 1e-4, 1e-5, 1e-6)):
    """``other`` at the loosest of ``tolerances`` (rtol) whose metrics (``KEYS``) lie as close
    to its own run at rtol 1e-8 as the ``rigid`` run's metrics ``rigid_metrics`` lie to the
    rigid run at rtol 1e-8, or at the tightest: (the rigid run's error, the best wall time of
    ``repeats`` bracketed runs (:func:`bracketed_runs`) in s, that rtol, its last result,
    [(rtol, error) of each tried], the pairs' ratios to the rigid run)."""
    from foldfin.metrics import analyse
    from foldfin.simulation import simulate

    exact_rigid = analyse(simulate(with_rtol(rigid, 1e-8))).to_dict()
    err_rigid = rel_diff(rigid_metrics, exact_rigid)
    exact = analyse(simulate(with_rtol(other, 1e-8))).to_dict()
    errors = []
    for rtol in tolerances:
        errors.append((rtol, rel_diff(analyse(simulate(with_rtol(other, rtol))).to_dict(),
                                      exact)))
        if errors[-1][1] <= err_rigid:
            break
    single, _, ratios, result = bracketed_runs(rigid, with_rtol(other, errors[-1][0]), repeats,
                                               warm=False)
    return err_rigid, single, errors[-1][0], result, errors, ratios


def paired_runs(planar, other, pairs, warm=True, rewarm=False):
    """``pairs`` runs of ``planar`` and of ``other`` alternating, planar first, after one
    warm-up run of ``other`` (``warm``; ``planar`` is compiled already), each timed planar run
    after an untimed one where ``rewarm``: (the planar wall times in s, the other's, the last
    planar result, the last other result)."""
    from foldfin.simulation import simulate

    if warm:
        simulate(other)
    times_planar, times_other = [], []
    for _ in range(pairs):
        if rewarm:
            simulate(planar)
        start = time.perf_counter()
        result_planar = simulate(planar)
        times_planar.append(time.perf_counter() - start)
        start = time.perf_counter()
        result_other = simulate(other)
        times_other.append(time.perf_counter() - start)
    return times_planar, times_other, result_planar, result_other


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--reference-seconds", type=float, default=2.0,
                        help="simulated seconds of the reference run (default 2)")
    parser.add_argument("--no-cold", action="store_true", help="skip the cold-compile run")
    parser.add_argument("--quick", action="store_true",
                        help="8 s run, 1 repeat, 0.05 s of reference, no cold compile")
    args = parser.parse_args()
    if args.quick:
        args.repeats, args.reference_seconds, args.no_cold = 1, 0.05, True
    t0 = time.perf_counter()
    from foldfin.config.presets import get_config
    from foldfin.metrics import analyse
    from foldfin.model.layout import STATE_NAMES
    from foldfin.simulation import simulate
    config = get_config("paper", "T2")
    if args.quick:
        config = config.with_overrides({"run.duration": 8.0})
    duration = config.run.duration
    first = simulate(config)
    first_call = time.perf_counter() - t0
    times, times_3d, result, run_3d = paired_runs(
        config, config.with_overrides({"body3d.dynamics": "six-dof"}), args.repeats)
    single, single_3d = min(times), min(times_3d)
    ratio_3d = float(np.median(np.array(times_3d) / np.array(times)))
    compiled = analyse(result).to_dict()
    tight_run = simulate(config.with_overrides({"solver.rtol": config.solver.rtol / 10,
                                                "solver.atol": config.solver.atol / 10}))
    tight = analyse(tight_run)
    t_ref, y_ref, ref_wall = reference_run(config, args.reference_seconds)
    reference_s = ref_wall * duration / args.reference_seconds
    rows = np.searchsorted(result.time, t_ref)
    assert np.array_equal(result.time[rows], t_ref)
    worst, where = 0.0, ""  # largest difference in units of the compiled run's own error
    worst_tol, where_tol = 0.0, ""  # the same in units of the per-step tolerance
    for i, name in enumerate(STATE_NAMES[:18]):
        compiled_y = result[name][rows]
        diff = np.max(np.abs(compiled_y - y_ref[:, i]))
        own = np.max(np.abs(compiled_y - tight_run[name][rows]))
        tol = config.solver.atol + config.solver.rtol * np.max(np.abs(compiled_y))
        if diff / max(own, tol) > worst:  # an error under the tolerance counts as the tolerance
            worst, where = diff / max(own, tol), name
        if diff / tol > worst_tol:
            worst_tol, where_tol = diff / tol, name
    print(f"compiled:  {single:.4f} s for {duration:g} s simulated (best of {args.repeats}; "
          f"{first.stats['n_steps']} steps, {first.stats['n_rhs']} rhs calls), first call in "
          f"this process {first_call:.2f} s")
    if not args.no_cold:
        print(f"cold compile + first run (empty numba cache): {cold_compile_seconds():.1f} s")
    print(f"reference: {ref_wall:.2f} s for the first {args.reference_seconds:g} s simulated "
          f"only (numpy right-hand side on scipy solve_ivp RK45), i.e. "
          f"{ref_wall / args.reference_seconds:.2f} s per simulated second; reference_s below "
          f"is that scaled to the {duration:g} s run: {reference_s:.1f} s")
    tight_diff = rel_diff(compiled, tight.to_dict())
    print(f"metric change with a 10x tighter tolerance: {tight_diff:.2e}")
    print(f"compiled vs reference states over the first {args.reference_seconds:g} s: at "
          f"most {worst:.3g} x the compiled run's own integration error (in {where!r}); "
          f"{worst_tol:.3g} x (atol + rtol max|x|) (in {where_tol!r})")
    for k in KEYS:
        print(f"  {k:28s} compiled {compiled[k]:.6g}")
    print(f"six-DOF:   {single_3d:.4f} s for {duration:g} s simulated (best of {args.repeats}; "
          f"{run_3d.stats['n_steps']} steps, {run_3d.stats['n_rhs']} rhs calls), "
          f"{ratio_3d:.2f} x the planar run (median of {args.repeats} alternating pairs, "
          f"{min(np.array(times_3d) / np.array(times)):.2f} to "
          f"{max(np.array(times_3d) / np.array(times)):.2f}); the same robot swims "
          f"{run_3d['X'][-1]:.4f} m in 3-D against {result['X'][-1]:.4f} m in the plane")
    # --quick: the bending panels swim the four strokes a run needs at least, at 3 Hz and
    # rtol 1e-4 (they cost tens of times the rigid run, ROS34PW2 hundreds); their ratio is per
    # simulated second, which at full size is the plain ratio
    quick_flex = ({"drive.frequency": 3.0, "run.duration": 4 / 3.0, "solver.rtol": 1e-4}
                  if args.quick else {})
    flex = config.with_overrides({"panel.segments": 4, "panel.material": "TPU", **quick_flex})
    flex_duration = flex.run.duration
    # the bending-panel ratios from bracketed pairs (bracketed_runs): the planar run timed
    # seconds before each bending run, after an untimed one that takes the caches back
    flex_runs = min(args.repeats, 3)
    single_flex, ratio_flex, ratios, run_flex = bracketed_runs(config, flex, flex_runs)
    print(f"flexible:  {single_flex:.4f} s for {flex_duration:g} s simulated (4 TPU segments a "
          f"panel, best of {flex_runs}; {run_flex.stats['n_steps']} steps against "
          f"{result.stats['n_steps']} in {duration:g} s), {spread(ratios)}; it swims "
          f"{run_flex['X'][-1]:.4f} m against {result['X'][-1]:.4f} m in {duration:g} s")
    floor, h_max = stability_floor(flex, result.stats["n_steps"] / duration)
    print(f"flexible: the panels' fastest mode allows DOPRI5 steps of {h_max:.3g} s at most, "
          f"at least {floor:.2f} times the rigid run's steps per simulated second")
    single_w, run_w = best_run(flex.with_overrides({"solver.method": "ros34pw2"}), 1)
    print(f"flexible, ROS34PW2: {single_w:.4f} s for {flex_duration:g} s simulated ("
          f"{run_w.stats['n_steps']} steps against DOPRI5's {run_flex.stats['n_steps']}), "
          f"{single_w / single_flex:.2f} x the DOPRI5 run; it swims {run_w['X'][-1]:.4f} m")
    # the same kernels as the DOPRI5 run's, other parameters: no warm-up run; one pair (a
    # secondary figure, ~1.5 times the DOPRI5 run's time)
    single_p, ratio_p, ratios, run_p = bracketed_runs(
        config, flex.with_overrides({"panel.added_mass": "potential"}), 1, warm=False)
    print(f"flexible, chordwise added mass (panel.added_mass = potential): {single_p:.4f} s "
          f"({run_p.stats['n_steps']} steps against {run_flex.stats['n_steps']}), "
          f"{spread(ratios)}; it swims {run_p['X'][-1]:.4f} m")
    # the same kernels again, each panel on its lowest clamped mode (panel.modes = 1): no
    # warm-up run; timed as the DOPRI5 run
    single_m, ratio_m, ratios, run_m = bracketed_runs(
        config, flex.with_overrides({"panel.modes": 1}), flex_runs, warm=False)
    floor_m, _ = stability_floor(flex.with_overrides({"panel.modes": 1}),
                                 result.stats["n_steps"] / duration)
    print(f"flexible, lowest clamped mode (panel.modes = 1): {single_m:.4f} s (best of "
          f"{flex_runs}; {run_m.stats['n_steps']} steps against {run_flex.stats['n_steps']}), "
          f"{spread(ratios)}; it swims {run_m['X'][-1]:.4f} m; its fastest mode allows at "
          f"least {floor_m:.2f} times the rigid run's steps")
    # at the same accuracy: the loosest tolerance whose metrics are as close to the run's at
    # rtol 1e-8 as the rigid run's are to its own (a work-precision comparison)
    # (--quick: six strokes, the fewest whose metrics find a steady cycle, as the rigid run's)
    reduced = flex.with_overrides({"panel.modes": 1, **({"run.duration": 2.0} if args.quick
                                                        else {})})
    err_rigid, single_a, tol_a, run_a, errors, ratios = same_accuracy(config, compiled, reduced,
                                                                      flex_runs)
    ratio_a = float(np.median(ratios))
    print(f"flexible, lowest clamped mode at the rigid run's accuracy: the rigid run's metrics "
          f"lie {err_rigid:.2e} from its run at rtol 1e-8; the bending run's at rtol "
          + ", ".join(f"{r:g}: {e:.2e}" for r, e in errors)
          + f"; at rtol {tol_a:g}: {single_a:.4f} s (best of {flex_runs}; "
          f"{run_a.stats['n_steps']} steps), {spread(ratios)}")
    print(json.dumps({"single_run_s": round(single, 4), "reference_s": round(reference_s, 2),
                      "speedup": round(reference_s / single), "first_call_s": round(first_call, 2),
                      "tight_rel_diff": float(f"{tight_diff:.3g}"),
                      "reference_err_global": float(f"{worst:.3g}"), "duration_s": duration,
                      "single_run_3d_s": round(single_3d, 4),
                      "ratio_3d": round(ratio_3d, 3),
                      "single_run_flex4_s": round(single_flex, 4),
                      "ratio_flex4": round(ratio_flex, 3),
                      "stability_floor_flex4": round(floor, 3),
                      "stability_floor_flex4_modes1": round(floor_m, 3),
                      "single_run_flex4_w_s": round(single_w, 4),
                      "ratio_flex4_potential": round(ratio_p, 3),
                      "single_run_flex4_modes1_s": round(single_m, 4),
                      "ratio_flex4_modes1": round(ratio_m, 3),
                      "rtol_flex4_modes1_same_accuracy": tol_a,
                      "ratio_flex4_modes1_same_accuracy": round(ratio_a, 3)}))


if __name__ == "__main__":
    main()
