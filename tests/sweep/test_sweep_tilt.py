"""The directional-angle sweep example (examples/sweep_tilt.toml): its points tie the two
shafts, and at a quick size a forward tilt dives and a backward one climbs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.metrics import DEPTH_METRIC_UNITS, analyse, depth_metrics
from foldfin.model.scenario import MIN_CYCLES
from foldfin.simulation import simulate
from foldfin.sweep import Sweep, run_point, run_sweep
from foldfin.sweep.store import SweepStore

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sweep_tilt.toml"


def test_the_example_ties_both_shafts_from_minus_to_plus_0_4_rad_at_0_75_hz():
    sweep = Sweep.from_toml(EXAMPLE)
    tilts = [(p.values["body3d.tilt_left"], p.values["body3d.tilt_right"]) for p in sweep.points]
    assert all(left == right for left, right in tilts)
    assert [left for left, _ in tilts] == pytest.approx(np.linspace(-0.4, 0.4, 9), abs=1e-12)
    config = sweep.points[0].config()
    assert config.body3d.dynamics == "six-dof"
    assert config.drive.frequency == 0.75 and config.drive.mode == "straight"
    assert config.panel == get_config("paper", "T2").panel


def test_at_a_quick_size_a_forward_tilt_dives_and_a_backward_one_climbs(
        spatial_kernels_compiled):
    # the example's two extreme points over the shortest run the simulator takes (four
    # stroke cycles: 5.3 s at 0.75 Hz, about a second of wall time each); four cycles from
    # rest do not settle to analyse's 2 %, so the dive rate is read over every whole cycle
    # from the start. The sign is the fins' (over these cycles: -26 mm at +0.4 rad, +15 mm
    # at -0.4 rad), far from zero.
    sweep = Sweep.from_toml(EXAMPLE)
    extremes = [p for p in sweep.points if abs(p.values["body3d.tilt_left"]) == 0.4]
    rates = {}
    for point in extremes:
        config = point.config()
        config = config.with_overrides({"run.duration": MIN_CYCLES * config.drive.period})
        result = simulate(config)
        assert result.ok, result.message
        rates[point.values["body3d.tilt_left"]] = depth_metrics(
            result.time, result["Z"], result["pitch"], result["roll"], config.drive.period,
            0.0).dive_rate_m_s
    assert rates[0.4] < 0 < rates[-0.4]


def test_the_store_keeps_a_six_dof_point_s_depth_metrics_bitwise(tmp_path,
                                                                 spatial_kernels_compiled):
    # 2.4 s at 2.5 Hz: six cycles, steady to 2 % from the fifth (a status "ok" point)
    fixed = {"body3d.dynamics": "six-dof", "body3d.tilt_left": 0.4, "body3d.tilt_right": 0.4,
             "drive.frequency": 2.5, "run.duration": 2.4}
    sweep = Sweep(points=[{"drive.mode": "straight"}], fixed=fixed)
    store = tmp_path / "tilt.sqlite"
    table = run_sweep(sweep, store, workers=1, progress=False).table
    direct = analyse(simulate(sweep.points[0].config())).to_dict()
    assert table["status"].iloc[0] == "ok"
    for name in DEPTH_METRIC_UNITS:
        assert table[name].iloc[0].hex() == direct[name].hex(), name
    resumed = run_sweep(sweep, store, workers=1, progress=False)
    assert resumed.n_skipped == 1 and resumed.n_computed == 0
    assert list(resumed.table.columns) == list(table.columns)
    planar = run_sweep(Sweep(points=[{"drive.mode": "straight"}],
                             fixed={"drive.frequency": 2.5, "run.duration": 2.4}),
                       None, workers=1, progress=False).table
    assert not set(DEPTH_METRIC_UNITS) & set(planar.columns)  # a planar sweep has none


def test_a_six_dof_point_that_never_settles_keeps_its_depth_columns(tmp_path,
                                                                    spatial_kernels_compiled):
    # four cycles at 2 Hz from rest do not settle: the depth metrics are NaN, yet present,
    # in the table and in the stored outcome, as in SpatialMetrics.to_dict
    sweep = Sweep(points=[{"body3d.dynamics": "six-dof"}, {"body3d.dynamics": "planar"}],
                  fixed={"drive.frequency": 2.0, "run.duration": 2.0})
    store = tmp_path / "mixed.sqlite"
    table = run_sweep(sweep, store, workers=1, progress=False).table
    assert list(table["status"]) == ["not-steady", "not-steady"]
    assert table[list(DEPTH_METRIC_UNITS)].isna().all().all()
    with SweepStore(store, sweep, readonly=True) as db:
        outcomes = db.outcomes()
    spatial, planar = (outcomes[p.key]["metrics"] for p in sweep.points)
    direct = run_point(sweep.points[0].config().to_dict())["metrics"]
    assert list(spatial) == list(direct)  # the depth keys, all None
    assert all(spatial[name] is None for name in DEPTH_METRIC_UNITS)
    assert not set(DEPTH_METRIC_UNITS) & set(planar)
