"""Every field of the configuration, however it is read, refuses a value of the wrong shape
by name in one line: an integer that fits no float (or, for an int field, no 64-bit
integer), a list or a table where a scalar belongs. Read from a configuration file, from
``--set``, from a study file's ``[fixed]`` and through a field's schema kind (a sweep's grid
and ``[fixed]``, a fit file's keys)."""

import pytest

from foldfin.config.files import build_config, parse_set, parse_value, read_base
from foldfin.config.params import FIELD_TYPES, Config, coerce, field_kind
from foldfin.formats import toml
from foldfin.formats.schema import Integer, Number, SchemaError
from foldfin.formats.text import shown
from foldfin.formats.toml import check_integers, read_toml

HUGE = 10**400
"""An integer that fits no float (float(HUGE) raises OverflowError) and no int64."""

BAD = {"huge": HUGE, "minus_huge": -HUGE, "list": [1.0, 2.0], "table": {"a": 1.0}}

KEYS = sorted(FIELD_TYPES)


def _one_line_naming(exc: BaseException, key: str) -> str:
    text = str(exc)
    assert "\n" not in text, text
    assert key in text, (key, text)
    assert len(text) < 400, text  # the value is cut by shown(), never printed whole
    return text


def test_every_field_is_covered():
    # a check that would pass vacuously on an empty key list
    assert len(KEYS) > 60 and "solver.max_steps" in KEYS and "drive.mode" in KEYS


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("bad", sorted(BAD))
def test_an_override_of_the_wrong_shape_is_refused_by_name(key, bad):
    with pytest.raises(ValueError) as info:
        Config().with_overrides({key: BAD[bad]})
    _one_line_naming(info.value, key)


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("bad", sorted(BAD))
def test_a_field_kind_refuses_the_wrong_shape_by_name(key, bad):
    with pytest.raises(ValueError) as info:
        field_kind(key).check(BAD[bad], "S.toml", f"grid.{key}")
    text = _one_line_naming(info.value, f"S.toml: grid.{key}: ")
    assert "OverflowError" not in text


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("bad", sorted(BAD))
def test_a_configuration_file_refuses_the_wrong_shape_by_name(tmp_path, key, bad):
    section, name = key.split(".")
    path = tmp_path / "c.toml"
    path.write_text(toml.dumps({section: {name: BAD[bad]}}))
    with pytest.raises(ValueError) as info:
        build_config(path)
    text = _one_line_naming(info.value, str(path))
    assert key in text or f"{key}.a" in text, text


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("bad", sorted(BAD))
def test_a_study_files_fixed_value_of_the_wrong_shape_is_refused_by_name(key, bad):
    section, name = key.split(".")
    with pytest.raises(ValueError) as info:
        read_base({"fixed": {section: {name: BAD[bad]}}}, "S.toml")
    _one_line_naming(info.value, "S.toml: fixed.")


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("text", [str(HUGE), f"-{HUGE}", "9" * 5000, "[1, 2]", "{a = 1}"])
def test_a_set_value_of_the_wrong_shape_is_refused_by_name(key, text):
    overrides = parse_set([f"{key}={text}"])
    with pytest.raises(ValueError) as info:
        Config().with_overrides(overrides)
    _one_line_naming(info.value, key)


def test_a_huge_set_integer_stays_an_int_and_a_float_field_takes_no_overflow():
    assert parse_value(str(HUGE)) == HUGE
    assert coerce("body.mass", HUGE) == HUGE  # left for validation to name, not float() here
    assert coerce("body.mass", 2) == 2.0 and isinstance(coerce("body.mass", 2), float)


def test_an_int_field_is_bounded_by_int64_and_a_float_field_by_the_float_range():
    with pytest.raises(ValueError, match=r"^solver\.max_steps: must be at most "
                       r"9223372036854775807 in magnitude \(a 64-bit integer\), got "
                       r"9223372036854775808$"):
        Config().with_overrides({"solver.max_steps": 2**63})
    # an int a float holds is a float field's value, even past int64 (the file reader, not
    # the field, holds TOML's 64-bit rule)
    assert Config().with_overrides({"run.sample_rate": 2**70}).run.sample_rate == float(2**70)
    with pytest.raises(ValueError, match=r"^run\.sample_rate: must be a number a float can hold"):
        Config().with_overrides({"run.sample_rate": 2**1024})


@pytest.mark.parametrize(("document", "words"), [
    ({"preset": {"a": 1}}, "S.toml: preset: unknown preset {'a': 1}"),
    ({"fin": ["T2"]}, "S.toml: fin: unknown fin type ['T2']"),
    ({"fin": {"a": 1}}, "S.toml: fin: unknown fin type {'a': 1}"),
    ({"config": ["a.toml"]}, "S.toml: config: expected a path, got ['a.toml']"),
    ({"config": {"a": 1}}, "S.toml: config: expected a path, got {'a': 1}"),
    ({"config": 3}, "S.toml: config: expected a path, got 3"),
])
def test_a_study_files_base_names_of_the_wrong_shape_are_refused_by_name(document, words):
    with pytest.raises(ValueError) as info:
        read_base(document, "S.toml")
    assert str(info.value).startswith(words), str(info.value)


@pytest.mark.parametrize("value", [{"a": 1}, ["T2"], 3])
def test_a_configuration_files_preset_and_fin_of_the_wrong_shape_are_refused(tmp_path, value):
    for name in ("preset", "fin"):
        path = tmp_path / f"{name}.toml"
        path.write_text(toml.dumps({name: value}))
        with pytest.raises(ValueError, match=rf"^{path}: {name}: unknown "):
            build_config(path)


@pytest.mark.parametrize(("text", "words"), [
    (f"v = {HUGE}\n", "v: the integer "),
    (f"[a]\nb = [1, {-HUGE}]\n", "a.b[2]: the integer "),
    (f"[[t]]\nx = 1\n[[t]]\nx = {2**63}\n", "t[2].x: the integer 9223372036854775808 "),
])
def test_the_toml_reader_refuses_an_integer_beyond_64_bits_by_its_key(tmp_path, text, words):
    path = tmp_path / "f.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        read_toml(path)
    assert str(info.value).startswith(f"{path}: {words}"), str(info.value)
    assert "fits no 64-bit integer" in str(info.value)


def test_the_toml_reader_keeps_the_64_bit_extremes(tmp_path):
    path = tmp_path / "f.toml"
    path.write_text(f"lo = {-2**63}\nhi = {2**63 - 1}\n")
    assert read_toml(path) == {"lo": -2**63, "hi": 2**63 - 1}
    check_integers({"x": [1, {"y": 2**63 - 1}]}, "w")  # no error: each fits


def test_the_toml_reader_names_the_file_of_an_integer_beyond_pythons_digit_limit(tmp_path):
    path = tmp_path / "f.toml"
    path.write_text("v = " + "9" * 5000 + "\n")
    with pytest.raises(ValueError, match=rf"^{path}: malformed TOML: an integer of more than "):
        read_toml(path)


def test_a_huge_integer_is_shown_cut_with_its_digit_count():
    assert shown(HUGE).endswith("… (an integer of 401 digits)") and len(shown(HUGE)) < 120
    assert shown(-10**6000) == "a negative integer of about 6001 digits"
    assert shown(2**63) == "9223372036854775808"
    assert shown(10**79) == str(10**79)  # 80 digits: shown whole


@pytest.mark.parametrize("kind", [Number(), Number(low=0.0, low_open=True), Number(high=1.0),
                                  Number(low=-1.0, high=1.0, unit="Hz"), Integer(),
                                  Integer(minimum=1), Integer(minimum=0, maximum=10)])
@pytest.mark.parametrize("value", [HUGE, -HUGE, 10**6000], ids=["huge", "-huge", "6001"])
def test_every_number_kind_of_the_schemas_refuses_an_int_no_float_holds(kind, value):
    # each file schema (FIT, sidecar, sweep, video) types its numbers with these kinds
    with pytest.raises(SchemaError, match=r"^F: a\.b: expected ") as info:
        kind.check(value, "F", "a.b")
    _one_line_naming(info.value, "a.b")
