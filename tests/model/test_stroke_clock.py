"""The stroke clock: :func:`foldfin.model.scenario.stroke_breaks` places every break of the
stroke (cycle starts and each fin's power-stroke start, from an epoch), and
:data:`~foldfin.model.scenario.STROKE_TOLERANCE` decides when a time is on a boundary.

The expected times are written here from their definition (a loop over cycles k, in Python
floats), so an implementation that drops a fin, ignores the epoch, keeps a time outside the
window or repeats one fails, bitwise.
"""

import math

import numpy as np
import pytest

from foldfin.config.presets import FIN_TYPES, PRESETS, get_config
from foldfin.model import engine, packing
from foldfin.model.layout import D_ERR_L, D_NEXT_CYCLE, I_MOD_INT_L
from foldfin.model.scenario import (
    STROKE_TOLERANCE,
    break_times,
    initial_discrete,
    initial_state,
    stroke_breaks,
)


def by_definition(period, t_l, t_r, epoch, t0, t1):
    """Every ``epoch + k period`` and that plus each recovery time, k >= 0, in (t0, t1]."""
    times = set()
    for k in range(0, math.ceil((t1 - epoch) / period) + 2):
        start = k * period + epoch
        times.update(tb for tb in (start, start + t_l, start + t_r) if t0 < tb <= t1)
    return sorted(times)


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("fin", FIN_TYPES)
def test_a_run_breaks_at_every_cycle_and_power_stroke_start(preset, fin):
    config = get_config(preset, fin)
    d = config.drive
    want = by_definition(d.period, d.recovery_time, d.recovery_time, 0.0, 0.0,
                         config.run.duration)
    got = break_times(config)
    assert got.dtype == np.float64 and got.tolist() == want  # bitwise, in order, each once
    assert got[0] == d.recovery_time and got[1] == d.period


@pytest.mark.parametrize("t0, t1", [(0.0, 5.0), (1.3, 4.2), (2.0, 3.2), (0.7, 0.9)])
def test_each_fin_breaks_from_the_epoch(t0, t1):
    period, t_l, t_r, epoch = 0.8, 0.3, 0.5, 0.7
    got = stroke_breaks(period, t_l, t_r, epoch, t0, t1)
    assert got.tolist() == by_definition(period, t_l, t_r, epoch, t0, t1)
    assert np.all((got > t0) & (got <= t1)) and np.all(np.diff(got) > 0)
    if (t0, t1) == (0.0, 5.0):  # nothing before the epoch; both fins' power strokes
        assert got[0] == epoch
        assert epoch + t_l in got and epoch + t_r in got and epoch + period + t_r in got


def test_pieces_of_a_window_break_as_the_whole():
    period, t_l, t_r, epoch = 1 / 1.3, 0.31, 0.42, 0.25
    edges = [0.25, 1.0, epoch + 3 * period, 4.4, 7.0]
    pieces = np.concatenate([stroke_breaks(period, t_l, t_r, epoch, a, b)
                             for a, b in zip(edges[:-1], edges[1:])])
    np.testing.assert_array_equal(pieces, stroke_breaks(period, t_l, t_r, epoch, 0.25, 7.0))


def test_one_tolerance_ends_a_cycle_in_the_engine():
    # a break within STROKE_TOLERANCE periods before the cycle's end ends it; one twice as far
    # does not (the two offsets are 0.5 and 2 tolerances: far from the 1e-16 round-off)
    config = get_config("paper", "T2")
    P, T = packing.pack(config), config.drive.period
    for offset, ends in ((0.5, True), (2.0, False)):
        y, D = initial_state(config), initial_discrete(config)
        y[I_MOD_INT_L] = 0.1
        engine.on_break.py_func(T - offset * STROKE_TOLERANCE * T, y, P, D)
        assert bool(D[D_NEXT_CYCLE] == 2 * T) is ends
        assert bool(D[D_ERR_L] == 0.1 / P[packing.P_PERIOD]) is ends
