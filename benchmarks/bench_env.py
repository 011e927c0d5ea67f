"""Benchmark: environment steps per second, single and vector, and where the time goes.

``foldfin/HeadingHold-v0`` (paper preset, T2, 0.75 Hz; a step is one 0.1 s control period)
with a fixed pseudo-random action sequence (seeded): the single environment (``gym.make``'s
wrappers included) for ``--steps`` steps, then the native vector environment
(:class:`foldfin.envs.FinVectorEnv`, ``--envs`` environments in ``--workers`` threads, 2 by
default: the target machine's 2 cores) for as many steps of every environment. Compilation is
cached and warmed up first, not counted. A breakdown of one single-environment step follows: the
compiled integration (:func:`foldfin.simulation.integrate_model`, timed alone on the same
pieces) against the Python around it (actions, breaks, observation, reward).
Goals: 1,000 single and 1,800 vector steps per second. ``--rtol`` loosens the adaptive
step's relative tolerance (default: the preset's 1e-6), the lever that trades accuracy for
steps (docs/control.md, "Speed"). ``--quick`` takes 60 steps and 2 environments: the same
code in a few seconds.

Last line, one JSON object: ``{"steps_per_s": <r>, "vec_steps_per_s": <r>, "step_us": <one
bare step, us>, "integration_share": <its share in the compiled integration>}``.
Usage: python benchmarks/bench_env.py [--quick] [--steps N] [--envs N] [--workers N]
[--rtol R]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


def single_rate(env, actions) -> float:
    env.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return len(actions) / (time.perf_counter() - start)


def vector_rate(vec, actions) -> float:
    vec.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        vec.step(a)
    return actions.shape[0] * actions.shape[1] / (time.perf_counter() - start)


def integration_share(actions, config) -> tuple[float, float]:
    """(seconds per step in the compiled integration, seconds per step in all): the same
    steps on a bare environment, the integration call timed alone."""
    import foldfin.simulation as simulation_module  # the plant's stepper calls it from here
    from foldfin.envs import FinEnv, HeadingHold

    env = FinEnv(HeadingHold(), config=config)
    env.reset(seed=0)
    inner = simulation_module.integrate_model
    spent = [0.0]

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        out = inner(*args, **kwargs)
        spent[0] += time.perf_counter() - t0
        return out

    simulation_module.integrate_model = timed
    try:
        start = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        total = time.perf_counter() - start
    finally:
        simulation_module.integrate_model = inner
    return spent[0] / len(actions), total / len(actions)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rtol", type=float, default=None)
    parser.add_argument("--quick", action="store_true", help="60 steps, 2 environments")
    args = parser.parse_args()
    if args.quick:
        args.steps, args.envs = 60, 2

    import gymnasium as gym

    import foldfin.envs  # noqa: F401  (registers the ids)
    from foldfin.config.presets import get_config

    config = get_config("paper", "T2")
    if args.rtol is not None:
        config = config.with_overrides({"solver.rtol": args.rtol})
    print(f"paper preset, T2, 0.75 Hz, {config.solver.method} rtol = {config.solver.rtol:g}, "
          f"atol = {config.solver.atol:g}")

    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(args.steps, 2)).astype(np.float32)
    env = gym.make("foldfin/HeadingHold-v0", config=config)
    single_rate(env, actions[:50])  # warm-up: loads the compiled cache
    rate = single_rate(env, actions)
    print(f"single environment: {args.steps} steps of 0.1 s in "
          f"{args.steps / rate:.2f} s: {rate:.0f} steps/s "
          f"({rate * 0.1:.0f} simulated s per s)")

    per_env = max(1, args.steps // args.envs)
    vec_actions = rng.uniform(-1, 1, size=(per_env, args.envs, 2)).astype(np.float32)
    vec = gym.make_vec("foldfin/HeadingHold-v0", num_envs=args.envs, workers=args.workers,
                       config=config)
    vector_rate(vec, vec_actions[:10])
    vec_rate = vector_rate(vec, vec_actions)
    vec.close()
    print(f"vector environment: {args.envs} envs in {args.workers} threads, {per_env} steps "
          f"each: {vec_rate:.0f} env steps/s")

    integ, total = integration_share(actions[:1000], config)
    print(f"one step of the bare environment: {total * 1e6:.0f} us, of which "
          f"{integ * 1e6:.0f} us ({100 * integ / total:.0f} %) in the compiled integration")
    print(json.dumps({"steps_per_s": round(rate), "vec_steps_per_s": round(vec_rate),
                      "step_us": round(total * 1e6), "integration_share": round(integ / total, 3)}))


if __name__ == "__main__":
    main()
