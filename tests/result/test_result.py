"""Tests of foldfin.result: construction, access, conversions and the save/load round trip."""

from __future__ import annotations

import json
import sys

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from foldfin.config.params import Config
from foldfin.result import CHANNELS, Result


def make_result(n: int = 257, *, status: str = "success", config: Config | None = None,
                seed: int = 1) -> Result:
    """A result with every standard channel filled with random (non-round) float64 values."""
    rng = np.random.default_rng(seed)
    # irregular, strictly increasing times with awkward binary expansions
    time = np.cumsum(rng.uniform(1e-3, 1e-2, n)) + np.pi * 1e-4
    channels = {name: rng.standard_normal(n) * 10.0 ** rng.integers(-6, 3)
                for name in CHANNELS}
    return Result(time, channels, status=status, message="synthetic run",
                  stats={"n_steps": 123, "n_rejected": 4, "n_rhs": np.int64(800),
                         "wall_s": 0.125},
                  config=config or Config(), meta={"version": "0.1.0", "preset": "paper"})


def test_channels_table_order_and_units():
    names = list(CHANNELS)
    assert names[:6] == ["X", "Y", "psi", "v_x", "v_y", "omega_z"]
    assert names[-3:] == ["power_in", "power_out", "power_mech"]
    assert len(names) == 26
    assert CHANNELS["v_x"][0] == "m/s"
    assert CHANNELS["tau_L"][0] == "N m"
    assert CHANNELS["gamma_R2_dot"][0] == "rad/s"
    assert all(isinstance(unit, str) and isinstance(desc, str)
               for unit, desc in CHANNELS.values())


def test_access_and_summary():
    result = make_result()
    assert result.ok
    assert len(result) == 257
    assert result.names == list(CHANNELS)
    assert result["v_x"] is result.channels["v_x"]
    assert result.units["thrust_x"] == "N"
    assert "v_x" in result and "nope" not in result
    assert list(result) == result.names
    text = repr(result)
    assert "success" in text and "n=257" in text and "26 channels" in text
    with pytest.raises(KeyError, match=r"unknown channel 'speed'.*v_x"):
        result["speed"]


def test_failed_status_and_invalid_status():
    assert not make_result(status="failed").ok
    with pytest.raises(ValueError, match="status"):
        make_result(status="maybe")


def test_channels_are_stored_in_canonical_order_and_copied():
    t = np.array([0.0, 1.0, 2.0])
    vx = np.array([1.0, 2.0, 3.0])
    result = Result(t, {"v_x": vx, "X": [0, 1, 2], "extra": [5, 6, 7]},
                    units={"extra": "kg"})
    assert result.names == ["X", "v_x", "extra"]
    assert result.units == {"X": "m", "v_x": "m/s", "extra": "kg"}
    assert result["X"].dtype == np.float64
    vx[0] = 99.0
    assert result["v_x"][0] == 1.0


def test_constructor_rejects_bad_input():
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ValueError, match="'v_y'.*4 samples.*5"):
        Result(t, {"v_x": np.zeros(5), "v_y": np.zeros(4)})
    with pytest.raises(ValueError, match="'v_x'.*1-D"):
        Result(t, {"v_x": np.zeros((5, 1))})
    with pytest.raises(ValueError, match="strictly increasing"):
        Result([0.0, 1.0, 1.0, 2.0], {"v_x": np.zeros(4)})
    with pytest.raises(ValueError, match="strictly increasing"):
        Result([0.0, 2.0, 1.0], {"v_x": np.zeros(3)})
    with pytest.raises(ValueError, match="strictly increasing"):
        Result([0.0, np.nan, 1.0], {"v_x": np.zeros(3)})
    with pytest.raises(ValueError, match="time.*1-D"):
        Result(np.zeros((2, 2)), {})
    with pytest.raises(ValueError, match="'mystery'.*unit"):
        Result(t, {"mystery": np.zeros(5)})
    with pytest.raises(ValueError, match="units"):
        Result(t, {"v_x": np.zeros(5)}, units={"v_y": "m/s"})
    with pytest.raises(TypeError, match="config"):
        Result(t, {"v_x": np.zeros(5)}, config=42)


def test_empty_result_is_allowed_for_a_run_that_failed_at_once():
    result = Result([], {"v_x": []}, status="failed", message="diverged at t=0")
    assert len(result) == 0 and not result.ok
    assert "t=[] s" in repr(result)


def test_config_from_mapping_and_default():
    cfg = Config().with_overrides({"drive.mode": "turn-left", "drive.frequency": 1.25})
    result = Result([0.0, 1.0], {"v_x": [0, 1]}, config=cfg.to_dict())
    assert result.config == cfg
    assert Result([0.0, 1.0], {"v_x": [0, 1]}).config == Config()


def test_to_pandas():
    result = make_result()
    df = result.to_pandas()
    assert df.index.name == "t"
    assert list(df.columns) == result.names
    np.testing.assert_array_equal(df.index.to_numpy(), result.time)
    np.testing.assert_array_equal(df["omega_z"].to_numpy(), result["omega_z"])
    assert df.attrs["units"]["v_x"] == "m/s"
    assert df.attrs["units"] == result.units
    assert df.attrs["time_unit"] == "s"
    assert df.attrs["status"] == "success"


def test_csv_header_carries_units_and_values_round_trip(tmp_path):
    result = make_result()
    path = result.to_csv(tmp_path / "run.csv")
    # pandas >= 3 parses floats round-trip by default (and deprecates the option); older
    # pandas needs float_precision="round_trip" for an exact read
    options = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    df = pd.read_csv(path, **options)
    assert list(df.columns) == ["t [s]"] + [f"{n} [{CHANNELS[n][0]}]" for n in CHANNELS]
    assert "v_x [m/s]" in df.columns and "tau_R [N m]" in df.columns
    # the writer uses round-trip float formatting, so the values come back exactly
    np.testing.assert_array_equal(df["t [s]"].to_numpy(), result.time)
    for name in result.names:
        np.testing.assert_array_equal(df[f"{name} [{result.units[name]}]"].to_numpy(),
                                      result[name])


def test_parquet_metadata_and_values(tmp_path):
    result = make_result(status="failed")
    path = result.to_parquet(tmp_path / "run.parquet")
    df = pd.read_parquet(path)
    assert list(df.columns) == ["t"] + result.names
    np.testing.assert_array_equal(df["t"].to_numpy(), result.time)
    np.testing.assert_array_equal(df["power_mech"].to_numpy(), result["power_mech"])
    schema = pq.read_schema(path)
    header = json.loads(schema.metadata[b"foldfin"])
    assert header["units"] == result.units
    assert header["status"] == "failed"
    assert header["message"] == "synthetic run"
    assert schema.field("v_x").metadata[b"unit"] == b"m/s"
    assert schema.field("t").metadata[b"unit"] == b"s"


def test_save_load_round_trip_is_bitwise_exact(tmp_path):
    cfg = Config().with_overrides({"drive.mode": "turn-right", "joint.k_soft": 0.2e-3,
                                   "fin_hydro.quadrature_points": 6})
    result = make_result(config=cfg)
    directory = result.save(tmp_path / "out" / "run1")
    assert (directory / "timeseries.parquet").is_file()
    assert (directory / "result.json").is_file()
    document = json.loads((directory / "result.json").read_text())
    assert document["config"] == cfg.to_dict()
    assert document["stats"]["n_rhs"] == 800

    loaded = Result.load(directory)
    assert loaded.time.dtype == np.float64
    assert loaded.time.tobytes() == result.time.tobytes()
    assert loaded.names == result.names
    for name in result.names:
        assert loaded[name].tobytes() == result[name].tobytes(), name
    assert loaded.units == result.units
    assert loaded.status == result.status
    assert loaded.message == result.message
    assert loaded.stats == result.stats
    assert loaded.meta == result.meta
    assert loaded.config == cfg


def test_save_load_keeps_nan_samples_and_extra_channels(tmp_path):
    t = np.linspace(0.0, 1.0, 11)
    vx = np.linspace(0.1, 0.2, 11)
    vx[5] = np.nan
    result = Result(t, {"v_x": vx, "depth": t * 0.0 + 0.25}, units={"depth": "m"},
                    status="failed", message="step size too small",
                    stats={"wall_s": float("nan")})
    loaded = Result.load(result.save(tmp_path / "r"))
    assert loaded["v_x"].tobytes() == vx.tobytes()
    assert loaded.units["depth"] == "m"
    assert loaded.status == "failed"
    # strict JSON: a non-finite statistic is stored as null
    assert loaded.stats == {"wall_s": None}


def test_load_rejects_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="result.json"):
        Result.load(tmp_path)


def test_to_xarray_missing_dependency_message(monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)  # makes `import xarray` fail
    with pytest.raises(ImportError, match="xarray"):
        make_result().to_xarray()


def test_to_xarray_when_installed():
    xr = pytest.importorskip("xarray")
    result = make_result()
    ds = result.to_xarray()
    assert isinstance(ds, xr.Dataset)
    np.testing.assert_array_equal(ds["v_x"].values, result["v_x"])
    assert ds["v_x"].attrs["units"] == "m/s"
