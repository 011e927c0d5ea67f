"""Values that cannot be right are refused by the configuration (issue 8, class 3).

Each refusal is one line naming the field and the value: a quoted number or boolean (a
string "false" is truthy), an empty configuration file, an angle in degrees where radians are
expected.
"""

from __future__ import annotations

import math

import pytest

from foldfin.config import Config, get_config
from foldfin.config.files import build_config, load_toml
from foldfin.config.presets import FIN_TYPES, PRESETS


def one_line(info: pytest.ExceptionInfo) -> str:
    text = str(info.value)
    assert "\n" not in text, text
    return text


def _write(tmp_path, text):
    path = tmp_path / "c.toml"
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- strings

@pytest.mark.parametrize(("toml", "field", "value"), [
    ('[drive]\nfrequency = "0.75"\n', "drive.frequency", "'0.75'"),
    ('[solver]\nmax_steps = "1000"\n', "solver.max_steps", "'1000'"),
    ('[body]\nmass = true\n', "body.mass", "True"),
])
def test_a_quoted_number_or_a_boolean_is_not_a_number(tmp_path, toml, field, value):
    with pytest.raises(ValueError) as info:
        load_toml(_write(tmp_path, toml))
    text = one_line(info)
    assert field in text and value in text and str(tmp_path) in text


# --------------------------------------------------------------------------- empty file

def test_an_empty_configuration_file_is_refused(tmp_path):
    for text in ("", "\n# only a comment\n"):
        with pytest.raises(ValueError) as info:
            build_config(_write(tmp_path, text))
        message = one_line(info)
        assert message.startswith(f"{tmp_path / 'c.toml'}: the configuration file is empty")
        assert "leave out the file for the defaults" in message
    # a file that names only the fin is not empty
    assert load_toml(_write(tmp_path, 'fin = "T3"\n')) == get_config("paper", "T3")


# --------------------------------------------------------------------------- angles

@pytest.mark.parametrize(("key", "value", "field"), [
    ("joint.rest_angle", 20.0, "joint.rest_angle"),
    ("joint.rest_angle", -4.0, "joint.rest_angle"),
    ("drive.theta_ref", 90.0, "drive.theta_ref"),
    ("actuator.stop_margin", 10.0, "actuator.stop_margin"),
])
def test_an_angle_in_degrees_is_refused(key, value, field):
    with pytest.raises(ValueError) as info:
        Config().with_overrides({key: value})
    text = one_line(info)
    assert text.startswith(f"{field}: an angle in radians must be within")
    assert f"{math.radians(value):.6g} rad" in text


def test_a_stop_margin_that_leaves_no_hinge_range_is_refused():
    with pytest.raises(ValueError) as info:
        Config().with_overrides({"actuator.stop_margin": 1.6})
    assert one_line(info).startswith("actuator.stop_margin: must be below pi/2")


def test_the_presets_and_legal_angles_stay_valid():
    for preset in PRESETS:
        for fin in FIN_TYPES:
            get_config(preset, fin)
    Config().with_overrides({"joint.rest_angle": math.radians(20), "drive.theta_ref": -math.pi,
                             "actuator.stop_margin": math.radians(30)})


# --------------------------------------------------------------------------- geometry

@pytest.mark.parametrize(("over", "start"), [
    ({"body.semi_axis_b": 0.2}, "body.semi_axis_b: must be at most semi_axis_a"),
    ({"body.semi_axis_a": 0.3}, "body.semi_axis_a: the hull"),
    ({"body.hinge_x": 0.2}, "body.hinge_x: the fin shafts must lie within the hull"),
    ({"panel.mass": 30.0}, "panel.mass: mass / density / area gives a plate"),
    ({"panel.density": 1e-3}, "panel.mass: mass / density / area gives a plate"),
    ({"panel.inertia_c": 1e-4}, "panel.inertia_c: a moment of inertia cannot exceed"),
    ({"panel.inertia_w": 1e-4}, "panel.inertia_w: a moment of inertia cannot exceed"),
    ({"panel.inertia_e": -1e-5}, "panel.inertia_e: the product of inertia"),
])
def test_a_geometry_that_cannot_exist_is_refused(over, start):
    with pytest.raises(ValueError) as info:
        Config().with_overrides(over)
    assert one_line(info).startswith(start)


def test_a_field_no_code_reads_is_still_checked(tmp_path):
    # panel.inertia_c is printed in Table II but used nowhere in A8: only the triangle
    # inequality of the inertias catches a wrong one (here in g mm^2 instead of kg m^2)
    with pytest.raises(ValueError) as info:
        load_toml(_write(tmp_path, "[panel]\ninertia_c = 12690.0\n"))
    assert "panel.inertia_c" in one_line(info) and "12690.0" in str(info.value)
