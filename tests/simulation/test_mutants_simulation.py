"""Behaviour the mutation campaign found untested in ``simulation.py``."""

from __future__ import annotations

from foldfin import get_config, simulate


def test_the_reference_engine_counts_its_right_hand_side_evaluations():
    # four strokes at 16 Hz (0.25 s, one segment per stroke between the drive's breaks):
    # solve_ivp's Dormand-Prince takes at least one step of six evaluations per segment
    config = get_config("paper", "T2").with_overrides({"drive.frequency": 16.0,
                                                       "run.duration": 0.25})
    result = simulate(config, engine_name="reference")
    assert result.status == "success", result.message
    assert result.stats["n_rhs"] >= 6 * 4
