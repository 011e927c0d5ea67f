"""Values that cannot be right are refused in FIT.toml and in record sidecars and data
(issue 8, class 3): one line naming the file, the field and the value."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.identification.records import RecordError, load_record, write_record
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
    ('[bench]\nrecords = ["b"]\napply = "false"\n', "[bench] apply: expected true or false"),
    ('[body]\ndrop_test = "d.toml"\napply_drag = "no"\n', "[body] apply_drag: expected true"),
    ('[fit]\nconfidence = 95\n' + STAGE, "[fit] confidence: must be in (0, 1)"),
    ('[fit]\nconfidence = 1.0\n' + STAGE, "[fit] confidence: must be in (0, 1)"),
    ('[fit]\nmax_corr = 1.5\n' + STAGE, "[fit] max_corr: must be in (0, 1]"),
    ('[fit]\nconfidence = "0.95"\n' + STAGE, "[fit] confidence: expected a finite number"),
    ('[fit]\nworkers = "4"\n' + STAGE, "[fit] workers: expected an integer"),
    ('[fit]\nworkers = -1\n' + STAGE, "[fit] workers: must be >= 0"),
    ('[fit]\nseed = 1.5\n' + STAGE, "[fit] seed: expected an integer"),
    ('[fit]\nmax_nfev = 0\n' + STAGE, "[fit] max_nfev: must be >= 1"),
    ('[fit]\nfd_step = 0\n' + STAGE, "[fit] fd_step: must be in (0, inf]"),
    ('[fit]\nmax_condition = 0.5\n' + STAGE, "[fit] max_condition: must be in [1, inf]"),
    (STAGE.replace('name = "a"', 'name = "a"\nstarts = "8"'), "[[stage]] 1: starts: expected"),
    (STAGE.replace('name = "a"', 'name = "a"\nstarts = 0'), "[[stage]] 1: starts: must be"),
    (STAGE.replace('name = "a"', 'name = "a"\nde_maxiter = true'), "de_maxiter: expected"),
    (STAGE.replace('name = "a"', 'name = 3'), "[[stage]] 1: name: expected a string"),
    (STAGE.replace('name = "a"', 'name = "a"\nmodes = "turn-left"'), "modes: expected a list"),
    (STAGE.replace('name = "a"', 'name = "a"\nfrequencies = ["1"]'), "frequencies: expected"),
    (STAGE.replace('name = "a"', 'name = "a"\nfrequencies = [0]'), "frequencies: must be"),
    (STAGE.replace("initial = 1.6", 'initial = "1.6"'), "drag_coefficient initial: expected"),
    (STAGE.replace("upper = 4.0", 'upper = 4.0, frozen = "false"'),
     "drag_coefficient frozen: expected true or false"),
    (STAGE.replace("upper = 4.0", "upper = 4.0, scale = -1"), "drag_coefficient scale: must"),
    ('[report]\nfrequency_hz = "0.75"\n' + STAGE, "[report] frequency_hz: expected"),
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
    assert spec.bench_apply is False and spec.stages[0].starts == 3
    assert isinstance(spec.stages[0].starts, int)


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
