"""Showing progress must not change a single bit: simulate integrates in pieces that end on
break times whether or not progress is shown, and any split gives the unsplit run's steps."""

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.simulation import chunk_ends, simulate

PERIOD = 1.0 / 0.75  # the paper preset's stroke period, s

CASES = {
    # name: overrides of the paper preset; durations of whole and of fractional cycles
    "dopri5_straight_whole_cycles": {"run.duration": 5 * PERIOD},
    "dopri5_straight_fraction": {"run.duration": 6.3},
    "dopri5_turn_fraction": {"run.duration": 6.3, "drive.mode": "turn-left",
                             "options.passive_fin": "servo"},
    "rk4_straight_fraction": {"run.duration": 5.7, "solver.method": "rk4"},
    "rk4_turn_whole_cycles": {"run.duration": 4 * PERIOD, "solver.method": "rk4",
                              "drive.mode": "turn-right",
                              "options.modulation_error": "cycle-average"},
}
STATS = ("n_steps", "n_rejected", "n_rhs")


def fingerprint(result):
    assert result.ok, result.message
    return ({name: result[name].tobytes() for name in result.names}, result.time.tobytes(),
            {k: result.stats[k] for k in STATS})


@pytest.mark.parametrize("name", sorted(CASES))
def test_progress_and_chunking_leave_every_bit(name):
    config = get_config("paper", "T2").with_overrides(CASES[name])
    seen = []
    want = fingerprint(simulate(config, chunks=1))  # one unsplit integration
    runs = {
        "default": simulate(config),
        "progress bar": simulate(config, progress=True),
        "callable": simulate(config, progress=lambda done, total: seen.append((done, total))),
        "7 chunks": simulate(config, chunks=7),
        "1000 chunks": simulate(config, chunks=1000),
    }
    for label, result in runs.items():
        got = fingerprint(result)
        assert got[1] == want[1], label
        changed = [ch for ch in want[0] if got[0][ch] != want[0][ch]]
        assert not changed, (label, changed)
        assert got[2] == want[2], label
    # the callable saw the run advance to its end
    done = [d for d, _ in seen]
    assert done == sorted(done) and done[-1] == config.run.duration
    assert all(total == config.run.duration for _, total in seen)


def test_chunk_ends_are_break_times():
    breaks = np.array([0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
    np.testing.assert_array_equal(chunk_ends(breaks, 3.0, 1), [3.0])
    np.testing.assert_array_equal(chunk_ends(breaks, 3.0, 3), [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(chunk_ends(breaks, 3.0, 100), breaks)
    np.testing.assert_array_equal(chunk_ends(breaks, 3.2, 100), [*breaks, 3.2])
    assert len(chunk_ends(breaks, 3.2, 4)) <= 4
    with pytest.raises(ValueError, match="chunks"):
        chunk_ends(breaks, 3.0, 0)
