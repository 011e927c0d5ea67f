"""Behaviour the mutation campaign found untested in ``simulation.py``."""

from __future__ import annotations

from foldfin import get_config, simulate


def test_the_reference_engine_puts_each_sample_where_it_falls_and_counts_its_evaluations():
    # four strokes at 16 Hz sampled at 40 Hz: some samples fall on a break, most between
    # two. Each sample of the reference holds the state at its own time, never the state at
    # its segment's end (up to 1/40 s later, while the hinges swing through 1 rad in a
    # stroke of 1/16 s: about 0.1-0.5 rad away), so it equals the compiled engine's to
    # 1e-3 rad: both integrate to rtol 1e-5 (560 evaluations of the reference's numpy
    # right-hand side, against 900 at the default 1e-6), and the folding hinge's non-smooth
    # stiffness leaves them 1.9e-4 rad apart after four strokes (measured; 1.5e-4 at 1e-6)
    import numpy as np

    config = get_config("paper", "T2").with_overrides({
        "drive.frequency": 16.0, "run.duration": 0.25, "run.sample_rate": 40.0,
        "solver.rtol": 1e-5})
    ref = simulate(config, engine_name="reference")
    fast = simulate(config)
    assert ref.status == fast.status == "success", (ref.message, fast.message)
    np.testing.assert_array_equal(ref.time, fast.time)
    for name in ("theta_L", "theta_R", "gamma_L1", "gamma_R2"):
        assert np.ptp(fast[name]) > 0.1, name  # the hinges move: a late sample would show
        np.testing.assert_allclose(ref[name], fast[name], rtol=0, atol=1e-3, err_msg=name)
    # one segment per break (eight in four strokes): solve_ivp's Dormand-Prince takes at
    # least one step of six evaluations in each, and the reference counts them
    assert ref.stats["n_rhs"] >= 6 * 8


def test_the_reference_engine_keeps_every_sample_before_a_blowup():
    # a speed bound low enough to trip in the first stroke (16 Hz, sampled at 256 Hz): the
    # reference checks the bound on its samples and segment ends, so it reports the trip at
    # its own time; it keeps exactly the samples before that time (one fewer is a lost
    # sample), each equal to the compiled engine's to 1e-6 m/s (speeds of 1e-3 m/s, both
    # solvers at rtol 1e-6)
    import re

    import numpy as np

    config = get_config("paper", "T2").with_overrides({
        "drive.frequency": 16.0, "run.duration": 0.25, "run.sample_rate": 256.0,
        "solver.max_speed": 2e-3})
    ref = simulate(config, engine_name="reference")
    fast = simulate(config)
    assert ref.status == fast.status == "failed", (ref.message, fast.message)
    t_trip = float(re.search(r"at t = ([0-9.e+-]+) s", ref.message).group(1))
    samples = np.arange(0.0, 0.25, 1.0 / 256.0)
    assert ref.time.size == np.count_nonzero(samples < t_trip) >= 3
    n = min(ref.time.size, fast.time.size)
    np.testing.assert_array_equal(ref.time[:n], fast.time[:n])
    np.testing.assert_allclose(ref["v_x"][:n], fast["v_x"][:n], rtol=0, atol=1e-6)
    np.testing.assert_allclose(ref["v_y"][:n], fast["v_y"][:n], rtol=0, atol=1e-6)
