"""A swim record whose sidecar says nowhere when the drive starts: an encoder or IMU record
takes its offset from the fit (``xcorr``), a camera record cannot, so it is read as drive
time with a one-line warning, and a fit whose steady window needs its time zero refuses it
before any run."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from foldfin.identification.align import UnalignedRecordWarning
from foldfin.identification.record_format import RecordError, write_record
from foldfin.identification.record_load import load_record
from foldfin.identification.spec import objective_from
from foldfin.identification.swim import group_experiments, require_camera_time_zero

CONDITIONS = {"fin": "A", "mode": "turn-left", "frequency_hz": 1.0}


def _write(root, kind: str, time: dict, led: bool = False):
    t = np.arange(60) / 30.0
    columns = {"t": "s"}
    data = {"t": t}
    if kind == "camera":
        data.update(X=0.1 * t, Y=0.05 * np.sin(t))
        columns.update(X="m", Y="m")
        if led:
            data["led"] = (t >= 0.5).astype(float)
            columns["led"] = "1"
    else:
        data["theta_R"] = 0.3 * np.sin(2 * np.pi * t)
        columns["theta_R"] = "rad"
    return write_record(root, f"run_{kind}", kind, data,
                        {"experiment": "run", "conditions": CONDITIONS, "sample_rate_hz": 30.0,
                         "columns": columns, "time": {"column": "t", "unit": "s", **time}})


def _load(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        record = load_record(path)
    return record, [w for w in caught if issubclass(w.category, UnalignedRecordWarning)]


def test_a_camera_without_time_zero_is_read_as_drive_time_with_one_line(tmp_path):
    record, said = _load(_write(tmp_path, "camera", {}))
    assert record.align == "none" and record.offset_s == 0.0 and record.align_assumed
    assert len(said) == 1
    text = str(said[0].message)
    assert "\n" not in text and text.startswith(f"{record.sidecar_path}: time.align: not "
                                                "given"), text
    assert "[time] offset_s" in text


@pytest.mark.parametrize(("kind", "time", "led", "align"), [
    ("camera", {"align": "none"}, False, "none"),      # said: the record is on drive time
    ("camera", {"offset_s": 0.25}, False, "offset"),   # the drive start given
    ("camera", {}, True, "led"),                       # the LED gives it
    ("encoder", {}, False, "xcorr"),                   # the fit estimates it
])
def test_a_record_whose_time_zero_is_known_or_estimated_says_nothing(tmp_path, kind, time,
                                                                     led, align):
    record, said = _load(_write(tmp_path, kind, time, led))
    assert record.align == align and not record.align_assumed and said == []


def test_a_fit_that_compares_the_cameras_window_refuses_an_assumed_time_zero(tmp_path):
    _write(tmp_path, "camera", {})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnalignedRecordWarning)
        (exp,) = group_experiments([load_record(tmp_path / "run_camera.toml")])
    for weights in ({"radius": 1.0, "speed": 0.0}, {"radius": 0.0, "speed": 1.0}):
        with pytest.raises(RecordError) as info:
            require_camera_time_zero(exp, objective_from(weights))
        text = str(info.value)
        assert "\n" not in text and text.startswith(f"{exp.camera.sidecar_path}: time.align: "
                                                    "not given"), text
        assert "steady window" in text
    # a fit that weights neither reads nothing of the camera's timing
    require_camera_time_zero(exp, objective_from({"radius": 0.0, "speed": 0.0}))
