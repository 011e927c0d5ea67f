"""Tests of foldfin.config.files and .provenance: TOML round trip, file loading, --set parsing,
the fields a preset or fin type owns."""

from __future__ import annotations

import math
import tomllib

import pytest

from foldfin.config.files import (
    build_config,
    check_key,
    dump_toml,
    load_toml,
    parse_set,
    parse_value,
    to_toml,
)
from foldfin.config.params import FIELD_TYPES, Config, coerce
from foldfin.config.presets import FIN_FIELDS, FIN_TYPES, PRESETS, get_config
from foldfin.config.provenance import flatten, guess_preset_and_fin, preset_fields
from foldfin.formats.paths import PathError
from foldfin.formats.toml import toml_key, toml_string, toml_value


def _bits(config: Config) -> dict:
    """Every field, floats as their exact hex form (bitwise comparison)."""
    return {k: (v.hex() if isinstance(v, float) else (type(v).__name__, v))
            for k, v in flatten(config).items()}


# --------------------------------------------------------------------------- round trip

@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("fin", list(FIN_TYPES))
def test_round_trip_presets(tmp_path, preset, fin):
    config = get_config(preset, fin)
    path = dump_toml(config, tmp_path / "c.toml", preset=preset, fin=fin)
    loaded = load_toml(path)
    assert loaded == config
    assert _bits(loaded) == _bits(config)


def test_round_trip_awkward_floats_bitwise(tmp_path):
    config = Config().with_overrides({
        "body.mass": 0.1 + 0.2,              # 0.30000000000000004
        "body.hinge_x": -0.0,
        "joint.rest_angle": 5e-324,          # smallest subnormal
        "joint.k_soft": 1.0000000000000002e-3,
        "fluid.density": 1e16,               # repr "1e+16"
        "run.initial_surge": -1.5e-300,
        "solver.max_steps": 123456789,
        "drive.mode": "turn-right",
        "solver.method": "rk4",
    })
    path = dump_toml(config, tmp_path / "c.toml")
    loaded = load_toml(path)
    assert loaded == config
    assert _bits(loaded) == _bits(config)
    assert math.copysign(1.0, loaded.body.hinge_x) == -1.0


def test_dump_writes_every_field(tmp_path):
    config = get_config("literal", "T3")
    path = dump_toml(config, tmp_path / "c.toml", preset="literal", fin="T3",
                     header="a header\nover two lines")
    data = tomllib.loads(path.read_text())
    assert data.pop("preset") == "literal"
    assert data.pop("fin") == "T3"
    assert data == config.to_dict()
    assert path.read_text().startswith("# a header\n# over two lines\n")


def test_dump_without_preset_loads_on_default_base(tmp_path):
    config = get_config("literal", "T4").with_overrides({"drive.frequency": 1.25})
    assert load_toml(dump_toml(config, tmp_path / "c.toml")) == config


def test_toml_value_scalars():
    assert toml_value(True) == "true" and toml_value(False) == "false"
    assert toml_value(3) == "3"
    assert toml_value(0.75) == "0.75"
    assert toml_value(1e16) == "1e+16"
    assert toml_value(math.inf) == "inf" and toml_value(-math.inf) == "-inf"
    assert toml_value(math.nan) == "nan"
    with pytest.raises(TypeError):
        toml_value([1, 2])


@pytest.mark.parametrize("text", ["plain", 'quo"te', "back\\slash", "tab\tnew\nline\r",
                                  "bell\x07 del\x7f", "ünïcødé ✓ 🐟", ""])
def test_toml_string_round_trips(text):
    assert tomllib.loads(f"v = {toml_string(text)}")["v"] == text


def test_to_toml_quotes_odd_keys():
    assert toml_key("k_soft") == "k_soft"
    assert toml_key("a.b") == '"a.b"'
    assert to_toml(Config()).count("[") == len(Config().to_dict())


# --------------------------------------------------------------------------- loading

def _write(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_load_preset_fin_and_overrides(tmp_path):
    path = _write(tmp_path, 'preset = "literal"\nfin = "T1"\n\n[drive]\nfrequency = 1\n'
                            'mode = "turn-left"\n[run]\nduration = 30.0\n')
    config = load_toml(path)
    assert config == get_config("literal", "T1").with_overrides(
        {"drive.frequency": 1.0, "drive.mode": "turn-left", "run.duration": 30.0})
    assert isinstance(config.drive.frequency, float)


def test_load_empty_file_is_refused(tmp_path):
    # issue 8, class 3: an empty file is more likely a truncated or wrong one than a request
    # for the defaults (which leaving out the file gives); see tests/config/test_config_values.py
    with pytest.raises(ValueError, match="the configuration file is empty"):
        load_toml(_write(tmp_path, ""))


def test_build_config_reports_names(tmp_path):
    path = _write(tmp_path, 'fin = "T3"\n')
    config, preset, fin = build_config(path)
    assert (preset, fin) == ("paper", "T3") and config == get_config("paper", "T3")
    config, preset, fin = build_config(path, preset="literal", fin="T4")
    assert (preset, fin) == ("literal", "T4") and config == get_config("literal", "T4")
    assert build_config(None) == (get_config("paper", "T2"), "paper", "T2")


def test_explicit_fin_wins_over_full_dump(tmp_path):
    base = get_config("paper", "T2").with_overrides({"drive.frequency": 1.1})
    path = dump_toml(base, tmp_path / "c.toml", preset="paper", fin="T2")
    config, _, fin = build_config(path, fin="T4")
    assert fin == "T4"
    assert config.joint.k_soft == FIN_TYPES["T4"].k_soft
    assert config.joint.k_stiff == FIN_TYPES["T4"].k_stiff
    assert config.joint.damping == FIN_TYPES["T4"].damping
    assert config.drive.frequency == 1.1  # the rest of the file is kept
    # Without an explicit fin the file's joint stays.
    assert load_toml(path) == base


def test_explicit_preset_wins_over_full_dump(tmp_path):
    path = dump_toml(get_config("literal", "T2"), tmp_path / "c.toml", preset="literal",
                     fin="T2")
    config, preset, _ = build_config(path, preset="paper")
    assert preset == "paper"
    for key in preset_fields("T2"):
        assert flatten(config)[key] == flatten(get_config("paper", "T2"))[key]


def test_malformed_toml(tmp_path):
    path = _write(tmp_path, 'preset = "paper\n[body\n')
    with pytest.raises(ValueError, match=r"c\.toml: malformed TOML: "):
        load_toml(path)


def test_not_utf8(tmp_path):
    path = tmp_path / "c.toml"
    path.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match="malformed TOML"):
        load_toml(path)


def test_missing_file_raises_oserror(tmp_path):
    with pytest.raises(OSError):
        load_toml(tmp_path / "absent.toml")


@pytest.mark.parametrize("text, pattern", [
    ("[nosuch]\nx = 1\n", "nosuch"),
    ("[body]\nnokey = 1\n", "body.nokey"),
    ("[body]\nmass = -1\n", r"body\.mass.*-1"),
    ("[drive]\nfrequency = nan\n", r"drive\.frequency.*nan"),
    ('[drive]\nmode = "zigzag"\n', r"drive\.mode.*zigzag"),
    ('preset = "nope"\n', "preset.*nope"),
    ('fin = "T9"\n', "fin.*T9"),
    ("body = 3\n", "body"),
])
def test_load_rejects_bad_content(tmp_path, text, pattern):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError, match=pattern) as info:
        load_toml(path)
    assert str(path) in str(info.value)


# --------------------------------------------------------------------------- --set parsing

@pytest.mark.parametrize("text, expected", [
    ("1", 1), ("-1", -1), ("1.5", 1.5), ("1e-3", 1e-3), ("-2.5E+2", -250.0), ("1_000", 1000),
    ("1.", 1.0), (".5", 0.5),
    ("true", True), ("false", False),
    ('"turn-left"', "turn-left"), ("'rk4'", "rk4"), ("turn-left", "turn-left"),
    ("  spaced  ", "spaced"), ("", ""), ("[1, 2]", "[1, 2]"), ("2024-01-01", "2024-01-01"),
])
def test_parse_value(text, expected):
    value = parse_value(text)
    assert value == expected and type(value) is type(expected)


@pytest.mark.parametrize("text", ["nan", "NaN", "+nan", "-nan"])
def test_parse_value_nan(text):
    value = parse_value(text)
    assert isinstance(value, float) and math.isnan(value)


@pytest.mark.parametrize("text, sign", [("inf", 1), ("+inf", 1), ("-inf", -1), ("Inf", 1),
                                        ("-Infinity", -1)])
def test_parse_value_inf(text, sign):
    assert parse_value(text) == sign * math.inf


def test_parse_set():
    assert parse_set(["body.mass=1.2", "drive.mode=turn-left", "solver.max_steps=10",
                      "solver.method=false", "body.mass = 1.3"]) == {
        "body.mass": 1.3, "drive.mode": "turn-left", "solver.max_steps": 10,
        "solver.method": False}
    assert parse_set([]) == {} and parse_set(None) == {}


def test_parse_set_value_with_equals():
    assert parse_set(['solver.method="a=b"']) == {"solver.method": "a=b"}


@pytest.mark.parametrize("item, pattern", [
    ("body.mass", r"'body\.mass'.*KEY=VALUE"),
    ("=1", "empty key"),
    ("mass=1", "section.field"),
    ("nosuch.key=1", r"nosuch\.key"),
    ("body.nokey=1", r"body\.nokey"),
])
def test_parse_set_rejects(item, pattern):
    with pytest.raises(ValueError, match=pattern):
        parse_set([item])


def test_parse_set_then_config_names_field():
    with pytest.raises(ValueError, match=r"drive\.frequency.*nan"):
        Config().with_overrides(parse_set(["drive.frequency=nan"]))
    with pytest.raises(ValueError, match=r"body\.mass.*-1"):
        Config().with_overrides(parse_set(["body.mass=-1"]))


def test_check_key():
    check_key("joint.k_soft")
    with pytest.raises(ValueError):
        check_key("joint")


# --------------------------------------------------------------------------- provenance

@pytest.mark.parametrize("fin", list(FIN_TYPES))
def test_guess_preset_and_fin(fin):
    preset, found = guess_preset_and_fin(get_config("literal", fin))
    assert found == fin
    assert preset in PRESETS  # paper and literal may coincide while uncalibrated
    assert guess_preset_and_fin(get_config("paper", fin))[0] == "paper"


def test_guess_custom_joint():
    assert guess_preset_and_fin(Config().with_overrides({"joint.k_soft": 1.23e-3}))[1] is None


@pytest.mark.parametrize("preset", PRESETS)
def test_fin_fields_are_the_fields_in_which_the_fin_types_differ(preset):
    # FIN_FIELDS is declared; it must be exactly what diffing the fin configs finds.
    flats = [flatten(get_config(preset, f)) for f in FIN_TYPES]
    differing = tuple(k for k in flats[0]
                      if any(type(f[k]) is not type(flats[0][k]) or f[k] != flats[0][k]
                             for f in flats[1:]))
    assert differing == FIN_FIELDS


def test_coerce_is_the_one_int_float_rule():
    assert FIELD_TYPES["body.mass"] == "float" and FIELD_TYPES["solver.max_steps"] == "int"
    assert type(coerce("body.mass", 1)) is float
    assert coerce("body.mass", True) is True  # a bool is not a number here
    assert type(coerce("solver.max_steps", 7.0)) is int
    assert coerce("solver.max_steps", 7.5) == 7.5  # left for validation to refuse
    assert math.isnan(coerce("solver.max_steps", math.nan))
    assert coerce("drive.mode", 1) == 1 and coerce("no.such", 1) == 1


def test_the_calibration_files_report_is_flat_and_matches_the_model():
    # The report's keys hold dots ("speed_0.75Hz_m_s"); written unquoted they were read as
    # nested tables. The speed it reports at 0.75 Hz is the golden paper-preset speed.
    import tomllib
    from importlib import resources

    text = (resources.files("foldfin.data") / "paper_calibration.toml").read_text()
    report = tomllib.loads(text)["report"]
    assert not any(isinstance(v, dict) for v in report.values())
    assert report["speed_0.75Hz_m_s"] == 0.18706843394649375


def test_dump_toml_writes_atomically_and_never_through_a_link(tmp_path):
    target = tmp_path / "elsewhere.toml"
    target.write_text("# not ours\n")
    link = tmp_path / "robot.toml"
    link.symlink_to(target)
    with pytest.raises(PathError, match="link"):
        dump_toml(get_config(), link)
    assert target.read_text() == "# not ours\n"
    path = dump_toml(get_config(), tmp_path / "ok.toml")
    assert load_toml(path) == get_config()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["elsewhere.toml", "ok.toml",
                                                           "robot.toml"]  # no temporary left
