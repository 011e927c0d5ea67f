"""Tests of the depth metrics (``foldfin.metrics.depth``) and of ``analyse`` on 3-D results:
synthetic signals whose answers are known, and one six-degree-of-freedom run."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from foldfin.config.params import Config
from foldfin.config.presets import get_config
from foldfin.metrics import (
    DEPTH_METRIC_UNITS,
    DepthMetrics,
    Metrics,
    SpatialMetrics,
    analyse,
    cycle_changes,
    cycle_swings,
    depth_metrics,
)
from foldfin.result import Result

FS = 200.0
"""Sample rate of the synthetic signals, Hz."""
PERIOD = 4.0 / 3.0
"""The default stroke period (0.75 Hz), s."""
W = 2 * math.pi / PERIOD
SAMPLED_PEAK = 1e-4
"""Relative tolerance of a sampled sine's extremes: the sample nearest a crest lies within
half a sample of it, so it falls short by at most 1 - cos(pi f / FS) = 7e-5 of the amplitude
at 0.75 Hz and 200 Hz."""


def edge_error(amplitude: float) -> float:
    """Bound of the error of a sine of ``amplitude`` interpolated linearly between samples
    (at a cycle edge off the samples): A (h w)^2 / 8."""
    return amplitude * (W / FS) ** 2 / 8


SPATIAL_UNITS = {"Z": "m", "pitch": "rad", "roll": "rad"}


def times(duration: float) -> np.ndarray:
    return np.arange(round(duration * FS) + 1) / FS


def test_a_sine_heave_on_a_dive_swings_by_its_amplitude_and_changes_by_the_dive():
    t = times(8.0)
    rate = -0.012  # m/s: diving
    for phase in (0.0, 0.7):
        z = -0.3 + rate * t + 0.004 * np.sin(W * t + phase)
        starts, swings = cycle_swings(t, z, PERIOD)
        assert starts.size == 6
        np.testing.assert_allclose(swings, 0.004, rtol=SAMPLED_PEAK)
        _, changes = cycle_changes(t, z, PERIOD)
        # the sine returns to its value after a whole period: only the dive is left, but for
        # the interpolation of the sine at the two edges (off the samples)
        np.testing.assert_allclose(changes, rate * PERIOD, rtol=0, atol=2 * edge_error(0.004))


def test_a_steady_dive_alone_has_no_swing():
    t = times(6.0)
    _, swings = cycle_swings(t, -0.3 - 0.02 * t, PERIOD)
    assert np.max(swings) < 1e-15  # the chord is the signal itself, to round-off


def test_depth_metrics_of_known_signals():
    t = times(10.0)
    rate = -0.015
    z = -0.3 + rate * t + 0.003 * np.sin(W * t)
    pitch = 0.05 + 0.02 * np.sin(W * t + 0.4)
    roll = -0.01 + 0.006 * np.cos(W * t)
    m = depth_metrics(t, z, pitch, roll, PERIOD, 4.0)
    # cycles start at 4/3 k s; those from 4 s on: k = 3..6 (the last ends at 9.33 s)
    # exact but for the sine interpolated at the two edges of each cycle
    assert m.dive_rate_m_s == pytest.approx(rate, abs=2 * edge_error(0.003) / PERIOD)
    assert m.depth_change_per_stroke_m == pytest.approx(-rate * PERIOD,
                                                        abs=2 * edge_error(0.003))
    assert m.heave_amplitude_m == pytest.approx(0.003, rel=SAMPLED_PEAK)
    assert m.pitch_amplitude_rad == pytest.approx(0.02, rel=SAMPLED_PEAK)
    assert m.roll_amplitude_rad == pytest.approx(0.006, rel=SAMPLED_PEAK)
    # a sine averages to zero over whole periods; the trapezoidal rule at 200 Hz leaves
    # (h w)^2 / 12 = 6e-5 relative of the sine's amplitude at most
    assert m.mean_pitch_rad == pytest.approx(0.05, abs=0.02 * 1e-4)
    assert m.mean_roll_rad == pytest.approx(-0.01, abs=0.006 * 1e-4)
    assert list(m.to_dict()) == list(DEPTH_METRIC_UNITS)
    with pytest.raises(ValueError, match="t0"):
        depth_metrics(t, z, pitch, roll, PERIOD, 9.5)


def test_only_the_cycles_from_t0_count():
    t = times(8.0)
    z = np.where(t < 4.0, -0.3, -0.3 - 0.01 * (t - 4.0))  # level, then a dive from 4 s
    zero = np.zeros_like(t)
    late = depth_metrics(t, z, zero, zero, PERIOD, 4.0)
    early = depth_metrics(t, z, zero, zero, PERIOD, 0.0)
    assert late.dive_rate_m_s == pytest.approx(-0.01, rel=1e-12)
    assert early.dive_rate_m_s == pytest.approx(-0.01 * 3 / 6, rel=1e-12)  # 3 of 6 cycles


def synthetic_3d(duration: float = 20.0, **spatial) -> Result:
    """A straight swim at 0.2 m/s with given (or no) Z, pitch and roll, at 200 Hz."""
    t = times(duration)
    channels = {"v_x": np.full(t.size, 0.2), "v_y": np.zeros(t.size),
                "X": 0.2 * t, "Y": np.zeros(t.size), "power_in": np.full(t.size, 0.08)}
    channels.update({name: f(t) for name, f in spatial.items()})
    return Result(t, channels, config=Config(), units={n: SPATIAL_UNITS[n] for n in spatial})


SPATIAL = {"Z": lambda t: -0.3 - 0.01 * t + 0.002 * np.sin(W * t),
           "pitch": lambda t: 0.03 + 0.01 * np.sin(W * t),
           "roll": lambda t: 0.004 * np.sin(W * t)}


def test_analyse_adds_the_depth_metrics_only_to_a_3d_result():
    planar = analyse(synthetic_3d())
    spatial = analyse(synthetic_3d(**SPATIAL))
    assert type(planar) is Metrics
    assert isinstance(spatial, SpatialMetrics)
    planar_keys = [f.name for f in dataclasses.fields(Metrics)]
    assert list(planar.to_dict()) == planar_keys
    assert list(spatial.to_dict()) == planar_keys + list(DEPTH_METRIC_UNITS)
    # the planar metrics of a 3-D result are those of the same run without its 3-D channels
    assert {k: spatial.to_dict()[k] for k in planar_keys} == planar.to_dict()
    assert spatial.status == "ok"
    t = times(20.0)
    expected = depth_metrics(t, SPATIAL["Z"](t), SPATIAL["pitch"](t), SPATIAL["roll"](t),
                             PERIOD, spatial.steady_from_s)
    assert spatial.depth == expected
    assert spatial.depth.dive_rate_m_s == pytest.approx(-0.01, abs=2 * edge_error(0.002) / PERIOD)


def test_a_3d_run_that_never_settles_has_nan_depth_metrics():
    m = analyse(synthetic_3d(duration=2.0, **SPATIAL))  # one whole cycle: not steady
    assert m.status == "not-steady" and isinstance(m, SpatialMetrics)
    assert all(v is None for k, v in m.to_dict().items() if k in DEPTH_METRIC_UNITS)


# --------------------------------------------------------------------------- a real run

@pytest.fixture(scope="module")
def diving_run(spatial_kernels_compiled):
    """Four stroke cycles at 2 Hz (the shortest run simulate takes) of the robot with both
    shafts tilted forward by 0.3 rad."""
    config = get_config("paper", "T2").with_overrides(
        {"body3d.dynamics": "six-dof", "body3d.tilt_left": 0.3, "body3d.tilt_right": 0.3,
         "drive.frequency": 2.0, "run.duration": 2.0})
    from foldfin.simulation import simulate

    return simulate(config)


def test_a_tilted_robot_dives_and_the_metrics_read_its_channels(diving_run):
    result = diving_run
    assert result.ok, result.message
    period = result.config.drive.period
    m = depth_metrics(result.time, result["Z"], result["pitch"], result["roll"], period, 0.0)
    assert isinstance(m, DepthMetrics)
    assert m.dive_rate_m_s < 0 < m.depth_change_per_stroke_m  # tilted forward: it dives
    # the depth channel is -Z: its change per cycle is the metric (same cycles, same edges)
    _, gained = cycle_changes(result.time, result["depth"], period)
    assert m.depth_change_per_stroke_m == pytest.approx(float(np.mean(gained)), rel=1e-12)
    assert m.heave_amplitude_m > 0 and m.pitch_amplitude_rad > 0
    metrics = analyse(result)
    assert isinstance(metrics, SpatialMetrics)
    assert set(DEPTH_METRIC_UNITS) <= set(metrics.to_dict())
