"""Record formats and loaders: validation with one-line errors, units."""

from __future__ import annotations

import math

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from foldfin.cli.identify import register
from foldfin.formats import toml
from foldfin.identification.record_format import RecordError, convert, write_record
from foldfin.identification.record_load import (
    ImplausibleRecordWarning,
    load_record,
    load_records,
)

COND = {"fin": "A", "mode": "turn-left", "frequency_hz": 1.0}


def encoder_sidecar(**extra):
    side = {"experiment": "run1", "sample_rate_hz": 100.0,
            "time": {"column": "t", "unit": "s", "clock": "onboard", "align": "xcorr"},
            "columns": {"t": "s", "theta_R": "counts"},
            "sensor_settings": {"counts_per_rev": 2024, "zero_deg": {"theta_R": 90.0}},
            "conditions": dict(COND)}
    side.update(extra)
    return side


def good_encoder(tmp_path, n=200, **columns):
    t = np.arange(n) / 100.0
    cols = {"t": t, "theta_R": np.arange(n) % 50}
    cols.update(columns)
    return write_record(tmp_path, "run1_encoder", "encoder", cols, encoder_sidecar())


def one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


# --------------------------------------------------------------------------- units

def test_units_encoder_counts_degrees_pixels_frames():
    # 2024 pulses per revolution: 506 counts are a quarter turn
    assert convert([506], "counts", "angle")[0] == pytest.approx(math.pi / 2, rel=1e-12)
    # floored counts stand for the bin centre
    assert convert([0], "counts", "angle", rounding="floor")[0] == pytest.approx(
        0.5 * 2 * math.pi / 2024, rel=1e-12)
    assert convert([180.0], "deg", "angle")[0] == pytest.approx(math.pi, rel=1e-15)
    assert convert([960.0], "px", "length", px_per_m=960.0)[0] == pytest.approx(1.0)
    assert convert([3.0], "frame", "time", sample_rate_hz=30.0)[0] == pytest.approx(0.1)
    assert convert([2.0], "N mm", "torque")[0] == pytest.approx(2e-3)
    assert convert([1.0], "gf", "force")[0] == pytest.approx(9.80665e-3)
    with pytest.raises(ValueError, match="unknown unit 'grad'"):
        convert([1.0], "grad", "angle")


def test_loader_converts_to_si_and_applies_the_zero(tmp_path):
    rec = load_record(good_encoder(tmp_path))
    assert rec.kind == "encoder" and rec.experiment == "run1" and rec.clock == "onboard"
    assert rec.units["theta_R"] == "rad" and rec.source_units["theta_R"] == "counts"
    expected = math.radians(90.0) + (np.arange(200) % 50) * 2 * math.pi / 2024
    np.testing.assert_allclose(rec["theta_R"], expected, rtol=0, atol=1e-12)
    assert rec.sample_rate_hz == pytest.approx(100.0)
    assert rec.offset_s is None and rec.align == "xcorr"  # to be estimated
    # the data file itself is also accepted: its sidecar is found by stem
    assert load_record(tmp_path / "run1_encoder.csv").experiment == "run1"


def test_camera_pixels_y_down_and_led(tmp_path):
    frames = np.arange(60)
    led = (frames >= 7).astype(int)
    side = {"experiment": "run1", "sample_rate_hz": 30.0,
            "time": {"column": "frame", "unit": "frame", "clock": "camera", "align": "led"},
            "columns": {"frame": "frame", "u": {"channel": "X", "unit": "px"},
                        "v": {"channel": "Y", "unit": "px"}, "heading": "deg", "led": "1"},
            "sensor_settings": {"px_per_m": 1000.0, "y_axis": "down"},
            "conditions": dict(COND)}
    path = write_record(tmp_path, "run1_camera", "camera",
                        {"frame": frames, "u": frames * 2.0, "v": 500.0 - frames,
                         "heading": np.full(60, 30.0), "led": led}, side)
    with pytest.warns(ImplausibleRecordWarning, match="column 'heading'.*constant"):
        rec = load_record(path)  # a held heading is loaded, and said to be implausible
    assert rec.offset_s == pytest.approx(7 / 30.0)  # the first frame with the LED on
    np.testing.assert_allclose(rec["X"], frames * 2e-3)
    np.testing.assert_allclose(rec["Y"], -(500.0 - frames) * 1e-3)  # image rows point down
    np.testing.assert_allclose(rec["heading"], -math.radians(30.0))
    np.testing.assert_allclose(rec.drive_time()[7], 0.0, atol=1e-12)


# --------------------------------------------------------------------------- refusals

def _write_raw(tmp_path, csv_text, sidecar):
    (tmp_path / "bad.csv").write_text(csv_text)
    (tmp_path / "bad.toml").write_text(toml.dumps({"kind": "encoder", "data": "bad.csv",
                                                   **sidecar}))
    return tmp_path / "bad.toml"


def _rows(ts, vals):
    return "t,theta_R\n" + "".join(f"{t},{v}\n" for t, v in zip(ts, vals))


@pytest.mark.parametrize("case, needles", [
    ("non-monotonic", ("bad.csv", "column 't'", "not strictly increasing", "row 31")),
    ("unknown-unit", ("bad.toml", "columns.theta_R", "unknown unit 'grad'")),
    ("nan-gap", ("bad.csv", "column 'theta_R'", "NaN gap of 3 sample(s)", "rows 11-13")),
    ("too-few", ("bad.csv", "column 't'", "too few samples: 5")),
    ("missing-column", ("bad.toml", "columns.theta_L", "not in bad.csv")),
    ("extra-column", ("bad.csv", "column 'junk'", "not described in the sidecar")),
    ("rate-mismatch", ("bad.toml", "sample_rate_hz: 200", "100 Hz")),
    ("bad-mode", ("bad.toml", "conditions.mode", "turn-up")),
    ("non-numeric", ("bad.csv", "column 'theta_R'", "non-numeric value 'abc'")),
])
def test_loader_refuses_bad_records_with_one_line(tmp_path, case, needles):
    t = np.arange(50) / 100.0
    v = np.arange(50)
    side = encoder_sidecar()
    text = _rows(t, v)
    if case == "non-monotonic":
        t2 = t.copy()
        t2[30] = t2[29]
        text = _rows(t2, v)
    elif case == "unknown-unit":
        side["columns"] = {"t": "s", "theta_R": "grad"}
    elif case == "nan-gap":
        vals = [str(x) for x in v]
        vals[10:13] = ["", "", ""]
        text = "t,theta_R\n" + "".join(f"{a},{b}\n" for a, b in zip(t, vals))
    elif case == "too-few":
        text = _rows(t[:5], v[:5])
    elif case == "missing-column":
        side["columns"] = {"t": "s", "theta_R": "counts", "theta_L": "counts"}
    elif case == "extra-column":
        text = "t,theta_R,junk\n" + "".join(f"{a},{b},1\n" for a, b in zip(t, v))
    elif case == "rate-mismatch":
        side["sample_rate_hz"] = 200.0
    elif case == "bad-mode":
        side["conditions"] = {**COND, "mode": "turn-up"}
    elif case == "non-numeric":
        vals = [str(x) for x in v]
        vals[4] = "abc"
        text = "t,theta_R\n" + "".join(f"{a},{b}\n" for a, b in zip(t, vals))
    path = _write_raw(tmp_path, text, side)
    with pytest.raises(RecordError) as exc:
        load_record(path)
    line = one_line(exc)
    for needle in needles:
        assert needle in line, (needle, line)


def test_short_interior_gaps_may_be_interpolated(tmp_path):
    t = np.arange(50) / 100.0
    vals = [str(x) for x in range(50)]
    vals[10:12] = ["", ""]
    text = "t,theta_R\n" + "".join(f"{a},{b}\n" for a, b in zip(t, vals))
    path = _write_raw(tmp_path, text, encoder_sidecar(max_gap_samples=2))
    with pytest.warns(ImplausibleRecordWarning, match="less than one stroke"):
        rec = load_record(path)  # half a second of record: loaded, and said to be short
    np.testing.assert_allclose(rec["theta_R"][10:12],
                               math.radians(90) + np.array([10, 11]) * 2 * math.pi / 2024)


def test_load_records_skips_non_record_toml_and_filters_kinds(tmp_path):
    good_encoder(tmp_path)
    (tmp_path / "fit.toml").write_text('config = "robot.toml"\n')
    assert [r.kind for r in load_records(tmp_path)] == ["encoder"]
    assert load_records(tmp_path, kinds=("camera",)) == []
    with pytest.raises(RecordError, match="no file matches"):
        load_records(str(tmp_path / "nothing_*.toml"))


def test_cli_refuses_a_bad_record_with_one_line(tmp_path):
    side = {"columns": {"angle": "deg", "force": "mN"},
            "conditions": {"fin": "A", "lever_arm_m": 0.04}}
    write_record(tmp_path, "A_load", "load_deflection",
                 {"angle": [1.0, 2.0, 3.0], "force": [1.0, 2.0, 3.0]}, side)
    app = typer.Typer()
    register(app)
    result = CliRunner().invoke(app, ["bench-table", str(tmp_path)])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "A_load.csv" in lines[0] and "column 'angle'" in lines[0]
    assert "too few samples: 3" in lines[0]
