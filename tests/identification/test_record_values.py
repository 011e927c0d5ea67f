"""Values that cannot be right are refused in FIT.toml and in record sidecars and data:
one line naming the file, the field and the value."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import foldfin.data
from foldfin.formats import toml
from foldfin.identification.body import DRAG_BAND, fit_drop_test
from foldfin.identification.fit_methods import Multistart
from foldfin.identification.fit_stats import IdentifiabilityLimits
from foldfin.identification.record_format import RecordError, write_record
from foldfin.identification.record_load import (
    ImplausibleRecordWarning,
    UnpairedDataWarning,
    load_record,
    load_records,
)
from foldfin.identification.spec import load_fit_spec

COND = {"fin": "A", "mode": "turn-left", "frequency_hz": 1.0}
STAGE = ('[[stage]]\nname = "a"\n[stage.parameters]\n'
         '"fin_hydro.drag_coefficient" = { initial = 1.6, lower = 0.4, upper = 4.0 }\n')


def one_line(info: pytest.ExceptionInfo) -> str:
    text = str(info.value)
    assert "\n" not in text, text
    return text


def _spec(tmp_path, text):
    path = tmp_path / "FIT.toml"
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- FIT.toml

@pytest.mark.parametrize(("toml", "field"), [
    ('[bench]\nrecords = ["b"]\napply = "false"\n', "bench.apply: expected true or false"),
    ('[body]\ndrop_test = "d.toml"\napply_drag = "no"\n', "body.apply_drag: expected true"),
    ('[fit]\nconfidence = 95\n' + STAGE, "fit.confidence: expected a number in (0, 1), got 95"),
    ('[fit]\nconfidence = 1.0\n' + STAGE, "fit.confidence: expected a number in (0, 1), got 1.0"),
    ('[fit]\nmax_corr = 1.5\n' + STAGE, "fit.max_corr: expected a number in (0, 1], got 1.5"),
    ('[fit]\nconfidence = "0.95"\n' + STAGE,
     "fit.confidence: expected a number in (0, 1), got '0.95'"),
    ('[fit]\nworkers = "4"\n' + STAGE, "fit.workers: expected an integer >= 0, got '4'"),
    ('[fit]\nworkers = -1\n' + STAGE, "fit.workers: expected an integer >= 0, got -1"),
    ('[fit]\nseed = 1.5\n' + STAGE, "fit.seed: expected an integer >= 0, got 1.5"),
    ('[fit]\nmax_nfev = 0\n' + STAGE, "fit.max_nfev: expected an integer >= 1, got 0"),
    ('[fit]\nfd_step = 0\n' + STAGE, "fit.fd_step: expected a number > 0, got 0"),
    ('[fit]\nmax_condition = 0.5\n' + STAGE, "fit.max_condition: expected a number >= 1, got 0.5"),
    (STAGE.replace('name = "a"', 'name = "a"\nstarts = "8"'),
     "stage[1].starts: expected an integer >= 1, got '8'"),
    (STAGE.replace('name = "a"', 'name = "a"\nstarts = 0'),
     "stage[1].starts: expected an integer >= 1, got 0"),
    (STAGE.replace('name = "a"', 'name = "a"\nde_maxiter = true'),
     "stage[1].de_maxiter: expected an integer >= 1, got True"),
    (STAGE.replace('name = "a"', 'name = 3'), "stage[1].name: expected a string, got 3"),
    (STAGE.replace('name = "a"', 'name = "a"\nmodes = "turn-left"'),
     "stage[1].modes: expected a list of one of straight"),
    (STAGE.replace('name = "a"', 'name = "a"\nfrequencies = ["1"]'),
     "stage[1].frequencies[1]: expected a number > 0 (Hz), got '1'"),
    (STAGE.replace('name = "a"', 'name = "a"\nfrequencies = [0]'),
     "stage[1].frequencies[1]: expected a number > 0 (Hz), got 0"),
    (STAGE.replace("initial = 1.6", 'initial = "1.6"'),
     "stage[1].parameters.fin_hydro.drag_coefficient.initial: expected a finite number, got '1.6'"),
    (STAGE.replace("upper = 4.0", 'upper = 4.0, frozen = "false"'),
     "drag_coefficient.frozen: expected true or false (unquoted), got 'false'"),
    (STAGE.replace("upper = 4.0", "upper = 4.0, scale = -1"),
     "drag_coefficient.scale: expected a number > 0, got -1"),
    ('[report]\nfrequency_hz = "0.75"\n' + STAGE,
     "report.frequency_hz: expected a number > 0 (Hz), got '0.75'"),
    ('[objective]\nsample_rate_hz = "200"\n' + STAGE,
     "objective.sample_rate_hz: expected a number > 0 (Hz), got '200'"),
    ('[objective]\npre_drive_s = -1.0\n' + STAGE,
     "objective.pre_drive_s: expected a number >= 0 (s), got -1.0"),
    ('[objective]\nsteady_from_s = "2"\n' + STAGE,
     "objective.steady_from_s: expected a finite number (s), got '2'"),
])
def test_a_fit_file_refuses_strings_and_out_of_range_values(tmp_path, toml, field):
    path = _spec(tmp_path, toml)
    with pytest.raises(ValueError) as info:
        load_fit_spec(path)
    text = one_line(info)
    assert text.startswith(str(path)) and field in text, text


def test_an_empty_fit_file_or_one_with_nothing_to_do_is_refused(tmp_path):
    for text, problem in (("", "the file is empty"),
                          ("# nothing\n", "the file is empty"),
                          ('title = "t"\n[objective]\nradius = 1.0\n', "nothing to identify")):
        path = _spec(tmp_path, text)
        with pytest.raises(ValueError) as info:
            load_fit_spec(path)
        assert one_line(info).startswith(f"{path}: {problem}")


def test_valid_fit_values_still_load(tmp_path):
    spec = load_fit_spec(_spec(tmp_path, '[bench]\nrecords = ["b"]\napply = false\n'
                                         '[fit]\nconfidence = 0.9\nmax_corr = 1\nworkers = 2\n'
                                         + STAGE.replace('name = "a"',
                                                         'name = "a"\nstarts = 3.0')))
    assert spec.bench_apply is False and spec.stages[0].method == Multistart(starts=3)
    assert isinstance(spec.stages[0].method.starts, int)
    assert spec.limits == IdentifiabilityLimits(max_corr=1.0)


# --------------------------------------------------------------------------- sidecars

def _encoder(tmp_path, theta=None, **extra):
    n = 200
    side = {"experiment": "run1", "sample_rate_hz": 100.0,
            "time": {"column": "t", "unit": "s", "clock": "onboard", "align": "xcorr"},
            "columns": {"t": "s", "theta_R": "counts"},
            "sensor_settings": {"counts_per_rev": 2024},
            "conditions": dict(COND)}
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(side.get(key), dict):
            side[key] = {**side[key], **value}
        else:
            side[key] = value
    cols = {"t": np.arange(n) / 100.0,
            "theta_R": np.arange(n) % 50 if theta is None else theta}
    return write_record(tmp_path, "run1_encoder", "encoder", cols, side)


@pytest.mark.parametrize(("extra", "field"), [
    ({"sensor_settings": {"counts_per_rev": "2024"}}, "sensor_settings.counts_per_rev"),
    ({"sensor_settings": {"counts_per_rev": True}}, "sensor_settings.counts_per_rev"),
    ({"conditions": {"frequency_hz": "1.0"}}, "conditions.frequency_hz"),
    ({"conditions": {"eps_t": False}}, "conditions.eps_t"),
    ({"sensor_settings": {"led_threshold": 50}}, "sensor_settings.led_threshold"),
    ({"sensor_settings": {"led_threshold": "0.5"}}, "sensor_settings.led_threshold"),
    ({"experiment": 7}, "experiment"),
    ({"time": {"clock": 1}}, "time.clock"),
    # class 2: wrong types name the field and what it expects
    ({"rows": "200"}, "rows: expected an integer >= 1, got '200'"),
    ({"max_gap_samples": [3]}, "max_gap_samples: expected an integer >= 0, got [3]"),
    ({"sample_rate_hz": [100.0]}, "sample_rate_hz: expected a number > 0 (Hz), got [100.0]"),
    ({"ignore": "junk"}, "ignore: expected a list of column names, got 'junk'"),
    ({"ignore": ["a", 3]}, "ignore[2]: expected a name, got 3"),
    ({"columns": {"t": "s", "theta_R": ["counts"]}},
     "columns.theta_R: expected a unit string or {channel, unit}, got ['counts']"),
    ({"columns": {"t": "s", "theta_R": {"channel": "theta_R"}}},
     "columns.theta_R.unit: missing; expected a unit"),
    ({"columns": {"t": "s", "theta_R": {"unit": "counts", "scale": 2}}},
     "columns.theta_R.scale: unknown key; known: channel, unit"),
    ({"time": {"offset_s": "0.5"}}, "time.offset_s: expected a finite number (s), got '0.5'"),
    ({"time": {"align": "led-ish"}}, "time.align: expected one of none, offset, led, xcorr"),
    ({"sensor_settings": {"zero_deg": 90.0}},
     "sensor_settings.zero_deg: expected a table {channel = degrees}, got 90.0"),
    ({"sensor_settings": {"zero_deg": {"theta_R": "90"}}},
     "sensor_settings.zero_deg.theta_R: expected a finite number (deg), got '90'"),
    ({"conditions": {"falling_mass_kg": "0.1"}},
     "conditions.falling_mass_kg: expected a number > 0, got '0.1'"),
    ({"conditions": {"mode": ["straight"]}}, "conditions.mode: expected one of straight"),
    ({"allow_implausible": "yes"}, "allow_implausible: expected true or false (unquoted)"),
    ({"conditions": 3}, "conditions: expected a table, got 3"),
])
def test_a_sidecar_refuses_strings_booleans_and_fractions_outside_0_1(tmp_path, extra, field):
    path = _encoder(tmp_path, **extra)
    with pytest.raises(RecordError) as info:
        load_record(path)
    text = one_line(info)
    assert text.startswith(str(path)) and field in text, text


@pytest.mark.parametrize("bad", [np.inf, -np.inf])
def test_a_non_finite_value_in_the_data_is_refused(tmp_path, bad):
    theta = (np.arange(200) % 50).astype(float)
    theta[17] = bad
    path = _encoder(tmp_path, theta=theta)
    with pytest.raises(RecordError) as info:
        load_record(path)
    text = one_line(info)
    assert "column 'theta_R'" in text and "non-finite value" in text and "row 18" in text


# --------------------------------------------------------------------------- plausibility

DROP = Path(foldfin.data.__file__).parent / "example_tank" / "drop"


def _drop_record(tmp_path, unit="m", **extra):
    """The example tank's drop test with its positions (mm) declared in ``unit``."""
    (tmp_path / "drop_test.csv").write_text((DROP / "drop_test.csv").read_text())
    side = toml.read_toml(DROP / "drop_test.toml")
    side["columns"]["x"] = unit
    side.update(extra)
    path = tmp_path / "drop_test.toml"
    path.write_text(toml.dumps(side))
    return path


def _fit(record):
    c = record.conditions.extra
    return fit_drop_test(record.time, record["x"], falling_mass=c["falling_mass_kg"],
                         body_mass=c["body_mass_kg"], added_mass=0.0749,
                         wetted_area=c["wetted_area_m2"], where=str(record.sidecar_path),
                         check=not record.sidecar.get("allow_implausible", False))


def test_drop_test_positions_in_millimetres_declared_as_metres_warn_in_one_line(tmp_path):
    path = _drop_record(tmp_path)
    with pytest.warns(ImplausibleRecordWarning) as caught:
        record = load_record(path)
    (w,) = caught
    text = str(w.message)
    assert "\n" not in text and text.startswith(f"{path}: column 'x': its values span")
    assert "allow_implausible = true" in text
    # the fitted C_D is outside the physical band too: refused, naming the record
    with pytest.raises(RecordError) as info:
        _fit(record)
    text = one_line(info)
    assert text.startswith(f"{path}: fitted C_D = ") and "allow_implausible = true" in text


def test_allow_implausible_silences_the_warnings(tmp_path):
    path = _drop_record(tmp_path, allow_implausible=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _fit(load_record(path))
    with pytest.raises(RecordError) as info:
        load_record(_drop_record(tmp_path, allow_implausible="yes"))
    assert "allow_implausible: expected true or false" in one_line(info)


def test_the_example_drop_test_is_plausible(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit = _fit(load_record(_drop_record(tmp_path, unit="mm")))
    assert DRAG_BAND[0] <= fit.drag_coefficient <= DRAG_BAND[1]


def test_a_rate_of_change_too_fast_for_the_sampling_warns(tmp_path):
    # a time column in seconds declared as milliseconds: a +-1 rad stroke then takes 40 us
    theta = np.sin(np.arange(200) * 2 * np.pi / 4)
    side = {"time": {"column": "t", "unit": "ms", "clock": "onboard", "align": "xcorr"},
            "columns": {"t": "ms", "theta_R": "rad"}, "conditions": dict(COND)}
    path = write_record(tmp_path, "fast_encoder", "encoder",
                        {"t": np.arange(200) / 100.0, "theta_R": theta}, side)
    with pytest.warns(ImplausibleRecordWarning) as caught:
        load_record(path)
    (w,) = caught
    text = str(w.message)
    assert "\n" not in text and text.startswith(f"{path}: column 'theta_R': it changes at up to")
    assert "allow_implausible = true" in text
    side["allow_implausible"] = True
    path = write_record(tmp_path, "fast_encoder", "encoder",
                        {"t": np.arange(200) / 100.0, "theta_R": theta}, side)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_record(path)
    # the same record in seconds is plausible
    side["time"]["unit"] = side["columns"]["t"] = "s"
    del side["allow_implausible"]
    path = write_record(tmp_path, "fast_encoder", "encoder",
                        {"t": np.arange(200) / 100.0, "theta_R": theta}, side)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_record(path)


def test_a_data_file_without_its_sidecar_in_a_folder_warns_in_one_line(tmp_path):
    _encoder(tmp_path)
    lone = tmp_path / "run2_encoder.csv"
    lone.write_text("t,theta_R\n0,1\n")
    with pytest.warns(UnpairedDataWarning) as caught:
        records = load_records(tmp_path)
    (w,) = caught
    assert len(records) == 1
    assert str(w.message).startswith(f"{lone}: a data file without a sidecar")
    assert "\n" not in str(w.message) and "move it out of the folder" in str(w.message)
    lone.unlink()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(load_records(tmp_path)) == 1


# --------------------------------------------------------------------------- unit slips

def _swim(tmp_path, kind, columns, side_columns, *, settings=None, conditions=None, **extra):
    side = {"time": {"column": "t", "unit": "s", "clock": "onboard", "align": "xcorr"},
            "columns": {"t": "s", **side_columns}, "conditions": {**COND, **(conditions or {})},
            **extra}
    if settings:
        side["sensor_settings"] = settings
    return write_record(tmp_path, f"slip_{kind}", kind, columns, side)


def _one_warning(path, *texts):
    with pytest.warns(ImplausibleRecordWarning) as caught:
        load_record(path)
    (w,) = caught
    text = str(w.message)
    assert "\n" not in text and text.startswith(f"{path}: "), text
    assert "allow_implausible = true" in text
    for t in texts:
        assert t in text, text


def _quiet(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return load_record(path)


T = np.arange(400) / 100.0  # 4 s at 100 Hz: four strokes at 1 Hz
STROKE = 0.4 * np.sin(2 * np.pi * T)  # a hinge or tilt of +-0.4 rad (23 deg) at 1 Hz


def test_a_time_in_ms_declared_as_s_is_warned_by_the_stroke(tmp_path):
    # 0.1 Hz measured sampling: 0.1 samples per stroke of 1 Hz (the span and rate checks
    # alone see a slow, plausible swing)
    _one_warning(_swim(tmp_path, "encoder", {"t": T * 1000.0, "theta_R": STROKE},
                       {"theta_R": "rad"}),
                 "sample_rate_hz: implausible", "0.1 Hz is 0.1 samples per stroke")
    _quiet(_swim(tmp_path, "encoder", {"t": T, "theta_R": STROKE}, {"theta_R": "rad"}))


def test_a_record_shorter_than_one_stroke_is_warned(tmp_path):
    # a time in s declared as ms at a stroke slow enough for the rate check to pass
    path = _swim(tmp_path, "encoder", {"t": T, "theta_R": 0.01 * STROKE},
                 {"t": "ms", "theta_R": "rad"}, time={"column": "t", "unit": "ms",
                                                     "align": "xcorr"})
    _one_warning(path, "time: implausible", "the record lasts 0.00399 s, less than one stroke (1 s")


def test_counts_per_rev_a_tenth_of_the_truth_is_warned(tmp_path):
    counts = np.round(STROKE * 2024 / (2 * np.pi) * 4).astype(int)  # +-1.6 rad in counts
    columns = {"t": T, "theta_R": counts}
    _quiet(_swim(tmp_path, "encoder", columns, {"theta_R": "counts"},
                 settings={"counts_per_rev": 2024}))
    # a swing of 3.2 rad: with a tenth of the counts 32 rad; with a third 9.6 rad, within the
    # 4 pi span any angle may have, beyond the hinge's one turn
    for cpr in (202.4, 2024 / 3):
        _one_warning(_swim(tmp_path, "encoder", columns, {"theta_R": "counts"},
                           settings={"counts_per_rev": cpr}),
                     "column 'theta_R': implausible", "the hinge swings over", "counts_per_rev")


def test_a_tilt_in_degrees_declared_as_radians_is_warned(tmp_path):
    deg = np.degrees(0.2 * STROKE)  # +-4.6 deg: as radians a span of 9.2 < 4 pi, and slow
    _one_warning(_swim(tmp_path, "imu", {"t": T, "gamma_R1": deg}, {"gamma_R1": "rad"}),
                 "column 'gamma_R1': implausible", "a tilt of", "beyond a half-turn")
    _quiet(_swim(tmp_path, "imu", {"t": T, "gamma_R1": deg}, {"gamma_R1": "deg"}))


def test_a_constant_channel_is_warned(tmp_path):
    _one_warning(_swim(tmp_path, "imu", {"t": T, "gamma_R1": np.full(T.size, 0.3)},
                       {"gamma_R1": "rad"}),
                 "column 'gamma_R1': implausible", "every value is 0.3 rad")
    # a constant LED (a flag) is not a channel to fit: the LED's own checks own it
    path = _swim(tmp_path, "camera", {"t": T, "X": 0.1 * T, "Y": 0.05 * T,
                                      "led": np.ones(T.size)},
                 {"X": "m", "Y": "m", "led": "1"})
    _quiet(path)


def test_a_lever_arm_in_mm_and_a_wrong_gravity_are_warned(tmp_path):
    bench = Path(foldfin.data.__file__).parent / "example_tank" / "bench"
    for key, value, text in (("lever_arm_m", 40.0, "40.0 m is longer than 1 m"),
                             ("lever_arm_m", 4.0, "4.0 m is longer than 1 m"),
                             ("gravity_m_s2", 981.0, "981.0 m/s^2 is outside")):
        (tmp_path / "A_load_deflection.csv").write_text(
            (bench / "A_load_deflection.csv").read_text())
        side = toml.read_toml(bench / "A_load_deflection.toml")
        side["conditions"][key] = value
        path = tmp_path / "A_load_deflection.toml"
        path.write_text(toml.dumps(side))
        _one_warning(path, text)
        side["allow_implausible"] = True
        path.write_text(toml.dumps(side))
        _quiet(path)


def test_every_example_record_is_plausible():
    example = Path(foldfin.data.__file__).parent / "example_tank"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(load_records([example / "swim", example / "bench", example / "drop"])) == 38


EXAMPLE = Path(foldfin.data.__file__).parent / "example_tank"
_INFLATING = {"deg": "rad", "mm": "m", "cm": "m", "mrad": "rad"}
"""A unit -> the unit that, declared for the same numbers, makes them 10x or more larger."""


def _slips():
    """(record, unit, what) for every unit of every example record a slip can inflate: the
    unit of its columns read as a larger one, or its sensor setting a tenth of the truth."""
    out = []
    for sc in sorted(EXAMPLE.rglob("*.toml")):
        side = toml.read_toml(sc)
        if "kind" not in side or side["kind"] == "load_deflection":
            continue  # (angle and force of a static test: its fit, not its span, tells)
        units = {e if isinstance(e, str) else e["unit"] for e in side["columns"].values()}
        out += [(sc, u, "unit") for u in sorted(units & set(_INFLATING))]
        out += [(sc, u, u) for u in sorted(units & {"counts", "px"})]
    return out


@pytest.mark.parametrize(("sidecar", "unit", "slip"), _slips(),
                         ids=lambda v: v.name if isinstance(v, Path) else str(v))
def test_every_inflating_unit_slip_of_an_example_record_is_said(tmp_path, sidecar, unit, slip):
    """The example tank's records with one unit slip each (a unit read as a larger one for
    every column in it, as a sensor's unit is; an encoder's counts per revolution a tenth of
    the truth; a camera's pixels per mm given as per m): each is said in one line naming the
    record."""
    side = toml.read_toml(sidecar)
    shutil.copy(sidecar.parent / side["data"], tmp_path / side["data"])
    if slip == "unit":
        for col, entry in side["columns"].items():
            if entry == unit:
                side["columns"][col] = _INFLATING[unit]
            elif isinstance(entry, dict) and entry["unit"] == unit:
                entry["unit"] = _INFLATING[unit]
    elif slip == "counts":
        side["sensor_settings"]["counts_per_rev"] /= 10
    else:
        side["sensor_settings"]["px_per_m"] /= 1000
    path = tmp_path / sidecar.name
    path.write_text(toml.dumps(side))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_record(path)
    said = [str(w.message) for w in caught if issubclass(w.category, ImplausibleRecordWarning)]
    assert said, f"{sidecar.name}: {unit} ({slip}) is accepted without a word"
    assert all("\n" not in s and s.startswith(f"{path}: ") for s in said), said
