"""Running sweeps: tidy table, xarray, exports, store, failures and retries, progress.

Runs are short (4 s at 1.5-2 Hz: 6-8 stroke cycles, ~0.05 s each). Every comparison of
results is bitwise: the simulator is deterministic, and the sweep must neither change nor
round a value (floats travel as 8-byte REAL through SQLite and as repr through CSV).
"""

from __future__ import annotations

import dataclasses
import sqlite3

import numpy as np
import pandas as pd
import pytest

from foldfin.metrics import Metrics, analyse
from foldfin.simulation import simulate
from foldfin.sweep import Sweep, SweepStore, load_results, read_table, run_point, run_sweep

FAST = {"run.duration": 6.0}  # 9 cycles at 1.5 Hz: every point settles
GRID = Sweep(grid={"fin": ["T1", "T4"], "drive.frequency": [1.5, 2.0]}, fixed=FAST,
             name="grid")
METRIC_FIELDS = [f.name for f in dataclasses.fields(Metrics)]
VOLATILE = ("wall_s",)


def assert_same_bits(a: pd.DataFrame, b: pd.DataFrame, skip=VOLATILE) -> None:
    """Equal column for column; float columns compared as their 8-byte patterns."""
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    for name in a.columns:
        if name in skip:
            continue
        x, y = a[name], b[name]
        if pd.api.types.is_float_dtype(x):
            assert pd.api.types.is_float_dtype(y), name
            assert np.array_equal(x.to_numpy().view(np.uint64),
                                  y.to_numpy(dtype=np.float64).view(np.uint64)), name
        else:
            assert x.astype(object).tolist() == y.astype(object).tolist(), name


def direct(point) -> dict:
    """The metrics of ``point`` computed without the sweep machinery."""
    return analyse(simulate(point.config())).to_dict()


def test_grid_table_holds_every_point_and_metric(tmp_path):
    result = run_sweep(GRID, tmp_path / "s.sqlite", workers=2, progress=False)
    table = result.table
    assert list(table.columns) == (["point", "fin", "drive.frequency", "status", "message"]
                                   + [m for m in METRIC_FIELDS
                                      if m not in ("status", "message")]
                                   + ["wall_s", "attempts"])
    assert table["point"].tolist() == [0, 1, 2, 3]
    assert table["fin"].tolist() == ["T1", "T1", "T4", "T4"]
    assert table["drive.frequency"].tolist() == [1.5, 2.0, 1.5, 2.0]
    assert (table["status"] == "ok").all(), table["message"].tolist()
    assert (table["wall_s"] > 0).all() and (table["attempts"] == 1).all()
    assert result.n_computed == 4 and result.n_skipped == 0 and result.n_failed == 0
    # every value is what a direct run gives, bit for bit (run in worker processes)
    for point in GRID.points:
        assert_row_is(table, point.index, direct(point))


def assert_row_is(table: pd.DataFrame, index: int, metrics: dict) -> None:
    for name, value in metrics.items():
        got = table.loc[index, name]
        if value is None:
            assert pd.isna(got), name
        elif isinstance(value, float):
            assert np.float64(got).view(np.uint64) == np.float64(value).view(np.uint64), name
        else:
            assert got == value, name


def test_grid_as_xarray_has_the_swept_keys_as_dimensions(tmp_path):
    result = run_sweep(GRID, None, workers=1, progress=False)
    ds = result.to_xarray()
    assert ds["mean_speed_m_s"].dims == ("fin", "drive.frequency")
    assert ds.sizes == {"fin": 2, "drive.frequency": 2}
    assert ds["fin"].values.tolist() == ["T1", "T4"]
    assert ds["drive.frequency"].values.tolist() == [1.5, 2.0]
    assert ds["mean_speed_m_s"].attrs["units"] == "m/s"
    assert ds.attrs["definition_hash"] == GRID.definition_hash
    for row in result.table.itertuples(index=False):
        cell = ds.sel({"fin": row[1], "drive.frequency": row[2]})
        assert cell["mean_speed_m_s"].item() == row[result.table.columns.get_loc(
            "mean_speed_m_s")]
        assert cell["status"].item() == "ok"


def test_points_sweep_table_and_dataset(tmp_path):
    sweep = Sweep(points=[{"fin": "T1", "drive.frequency": 2.0},
                          {"drive.mode": "turn-left", "drive.frequency": 2.0},
                          {"preset": "literal", "drive.frequency": 2.0}], fixed=FAST)
    result = run_sweep(sweep, tmp_path / "p.sqlite", workers=1, progress=False)
    table = result.table
    assert table[["fin", "drive.frequency", "drive.mode", "preset"]].values.tolist() == [
        ["T1", 2.0, "straight", "paper"], ["T2", 2.0, "turn-left", "paper"],
        ["T2", 2.0, "straight", "literal"]]
    ds = result.to_xarray()
    assert ds["status"].dims == ("point",) and ds.sizes["point"] == 3
    assert ds["drive.mode"].values.tolist() == ["straight", "turn-left", "straight"]
    for point in sweep.points:
        assert_row_is(table, point.index, direct(point))


def test_exports_round_trip(tmp_path):
    import xarray as xr

    sweep = Sweep(grid={"drive.frequency": [1.5, 2.0], "solver.max_steps": [10, 5_000_000]},
                  fixed=FAST)
    result = run_sweep(sweep, None, workers=1, progress=False)
    assert set(result.table["status"]) == {"ok", "failed"}  # NaNs and strings in the mix
    paths = result.export(tmp_path / "out")
    assert [p.name for p in paths] == ["results.csv", "results.parquet", "results.nc"]
    for path in paths[:2]:
        assert_same_bits(read_table(path), result.table, skip=())
    with xr.open_dataset(paths[2]) as ds:
        ds.load()
    original = result.to_xarray()
    assert list(ds.dims) == ["drive.frequency", "solver.max_steps"]
    assert ds["solver.max_steps"].values.tolist() == [10, 5_000_000]
    for name, variable in original.data_vars.items():
        if variable.dtype.kind == "f":  # NaN where a metric is missing: compare the bits
            assert np.array_equal(ds[name].values.view(np.uint64),
                                  variable.values.view(np.uint64)), name
        else:
            assert ds[name].values.tolist() == variable.values.tolist(), name


def test_store_is_plain_sqlite_with_8_byte_reals(tmp_path):
    store = tmp_path / "s.sqlite"
    result = run_sweep(GRID, store, workers=1, progress=False)
    with sqlite3.connect(store) as conn:
        rows = conn.execute('SELECT point, fin, "drive.frequency", status, mean_speed_m_s, '
                            "typeof(mean_speed_m_s) FROM sweep ORDER BY point").fetchall()
        mode = conn.execute("PRAGMA journal_mode").fetchone()[0]
    assert mode == "wal"
    assert [r[:4] for r in rows] == [(0, "T1", 1.5, "ok"), (1, "T1", 2.0, "ok"),
                                     (2, "T4", 1.5, "ok"), (3, "T4", 2.0, "ok")]
    assert all(r[5] == "real" for r in rows)
    assert [r[4] for r in rows] == result.table["mean_speed_m_s"].tolist()
    assert_same_bits(load_results(store).table, result.table, skip=())


def test_rerun_skips_done_points_and_pool_equals_in_process(tmp_path):
    store = tmp_path / "s.sqlite"
    pooled = run_sweep(GRID, store, workers=2, progress=False)
    again = run_sweep(GRID, store, workers=2, progress=False)
    assert again.n_computed == 0 and again.n_skipped == 4
    assert_same_bits(again.table, pooled.table, skip=())
    local = run_sweep(GRID, None, workers=1, progress=False)
    assert_same_bits(local.table, pooled.table)
    with SweepStore(store, GRID) as db:
        assert len(db.log()) == 4  # four computations over both invocations


def test_failed_points_are_kept_and_retried_only_on_request(tmp_path):
    sweep = Sweep(grid={"solver.max_steps": [10, 5_000_000]},
                  fixed={**FAST, "drive.frequency": 2.0})
    store = tmp_path / "f.sqlite"
    first = run_sweep(sweep, store, workers=1, progress=False)
    failed = first.table.iloc[0]
    assert failed["status"] == "failed" and first.table.iloc[1]["status"] == "ok"
    assert "step budget exhausted" in failed["message"]
    assert np.isnan(failed["mean_speed_m_s"]) and first.n_failed == 1
    second = run_sweep(sweep, store, workers=1, progress=False)
    assert second.n_computed == 0 and second.table.iloc[0]["status"] == "failed"
    third = run_sweep(sweep, store, workers=1, retry_failed=True, progress=False)
    assert third.n_computed == 1  # only the failed point
    assert third.table["attempts"].tolist() == [2, 1]
    with SweepStore(store, sweep) as db:
        assert [k for _, k, _ in db.log()] == [first.sweep.points[0].key,
                                               first.sweep.points[1].key,
                                               first.sweep.points[0].key]
    assert_same_bits(third.table.drop(columns="attempts"),
                     first.table.drop(columns="attempts"))


def test_an_exception_in_a_run_is_recorded_as_failed(tmp_path, monkeypatch):
    import foldfin.sweep.task

    sweep = Sweep(grid={"drive.frequency": [1.5, 2.0]}, fixed=FAST)
    real = foldfin.sweep.task.simulate

    def flaky(config, **kwargs):
        if config.drive.frequency == 2.0:
            raise RuntimeError("boom\nat two hertz")
        return real(config, **kwargs)

    monkeypatch.setattr(foldfin.sweep.task, "simulate", flaky)
    store = tmp_path / "e.sqlite"
    table = run_sweep(sweep, store, workers=1, progress=False).table
    assert table["status"].tolist() == ["ok", "failed"]
    assert table.loc[1, "message"] == "RuntimeError: boom at two hertz"
    assert pd.isna(table.loc[1, "n_cycles"]) and np.isnan(table.loc[1, "strouhal"])
    assert run_point(sweep.points[1].config().to_dict())["status"] == "failed"
    monkeypatch.setattr(foldfin.sweep.task, "simulate", real)
    retried = run_sweep(sweep, store, workers=1, retry_failed=True, progress=False)
    assert retried.n_computed == 1 and retried.table["status"].tolist() == ["ok", "ok"]


def test_a_store_of_another_definition_is_refused_before_any_run(tmp_path, monkeypatch):
    store = tmp_path / "s.sqlite"
    run_sweep(GRID, store, workers=1, progress=False)
    calls = []
    monkeypatch.setattr("foldfin.sweep.task.run_point", lambda c: calls.append(c))
    other = Sweep(grid={"fin": ["T1", "T4"], "drive.frequency": [1.5, 2.25]}, fixed=FAST)
    with pytest.raises(ValueError, match="different sweep definition") as info:
        run_sweep(other, store, workers=1, progress=False)
    assert "\n" not in str(info.value) and str(store) in str(info.value)
    not_a_store = tmp_path / "notes.sqlite"
    not_a_store.write_text("hello, this is not a database\n" * 10)
    with pytest.raises(ValueError, match="not a foldfin sweep store"):
        run_sweep(GRID, not_a_store, workers=1, progress=False)
    foreign = tmp_path / "foreign.sqlite"
    with sqlite3.connect(foreign) as conn:
        conn.execute("CREATE TABLE t (x)")
    with pytest.raises(ValueError, match="not a foldfin sweep store"):
        run_sweep(GRID, foreign, workers=1, progress=False)
    with pytest.raises(ValueError, match="workers"):
        run_sweep(GRID, None, workers=0, progress=False)
    assert calls == []


def test_a_second_sweep_on_a_store_in_use_is_refused(tmp_path):
    store = tmp_path / "s.sqlite"
    with SweepStore(store, GRID, exclusive=True):
        with pytest.raises(ValueError, match="another sweep is running on this store"):
            run_sweep(GRID, store, workers=1, progress=False)
        assert load_results(store).table.empty  # reading is always allowed
    assert run_sweep(GRID, store, workers=1, progress=False).n_computed == 4
