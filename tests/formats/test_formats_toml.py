"""Tests of foldfin.formats.toml: the one TOML writer round-trips exactly through tomllib."""

from __future__ import annotations

import math
import struct
import tomllib

import numpy as np
import pytest

from foldfin.formats.toml import dumps, read_toml, toml_key

_KEYS = ["a", "k_soft", "drive.frequency", "with space", 'quo"te', "back\\slash", "ünï",
         "", "1", "-x", "tab\tkey", "x/y"]
_STRINGS = ["plain", 'quo"te', "back\\slash", "tab\tnew\nline\r", "bell\x07 del\x7f",
            "ünïcødé ✓ 🐟", ""]


def _float(rng: np.random.Generator) -> float:
    """A float with random bits (subnormals, huge and tiny exponents, negative zero)."""
    while True:
        value = struct.unpack("<d", rng.bytes(8))[0]
        if math.isfinite(value):
            return value


def _scalar(rng: np.random.Generator):
    kind = rng.integers(6)
    if kind == 0:
        return _float(rng)
    if kind == 1:
        return float(rng.choice([0.0, -0.0, 1.0, 0.1 + 0.2, 1e16, 5e-324, -1.5e-300, 1e300]))
    if kind == 2:
        return int(rng.integers(-2**62, 2**62))
    if kind == 3:
        return bool(rng.integers(2))
    if kind == 4:
        return str(rng.choice(_STRINGS))
    return [_float(rng) for _ in range(rng.integers(0, 4))]


def _key(rng: np.random.Generator, i: int) -> str:
    return f"{rng.choice(_KEYS)}{i}"


def _table(rng: np.random.Generator, depth: int) -> dict:
    out: dict = {}
    for i in range(rng.integers(0, 6)):
        roll = rng.random()
        if depth < 3 and roll < 0.2:
            out[_key(rng, i)] = _table(rng, depth + 1)
        elif depth == 0 and roll < 0.3:
            out[_key(rng, i)] = [_table(rng, 2) for _ in range(rng.integers(1, 3))]
        else:
            out[_key(rng, i)] = _scalar(rng)
    return out


def _bits(value):
    """``value`` with every float as its exact bits (so -0.0 differs from 0.0)."""
    if isinstance(value, dict):
        return {k: _bits(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_bits(v) for v in value]
    if isinstance(value, float):
        return ("float", value.hex())
    return (type(value).__name__, value)


@pytest.mark.parametrize("seed", range(40))
def test_random_nested_mappings_round_trip_bitwise(seed):
    rng = np.random.default_rng(seed)
    doc = _table(rng, 0)
    text = dumps(doc)
    assert _bits(tomllib.loads(text)) == _bits(doc), text


def test_non_finite_floats():
    text = dumps({"a": math.nan, "b": math.inf, "c": -math.inf, "t": {"d": [math.nan, -math.inf]}})
    assert "a = nan\nb = inf\nc = -inf\n" in text
    data = tomllib.loads(text)
    assert math.isnan(data["a"]) and data["b"] == math.inf and data["c"] == -math.inf
    assert math.isnan(data["t"]["d"][0]) and data["t"]["d"][1] == -math.inf


def test_numpy_scalars_are_written_as_their_python_values():
    doc = {"f": np.float64(0.1), "g": np.float32(0.1), "i": np.int64(7), "b": np.bool_(True)}
    assert tomllib.loads(dumps(doc)) == {"f": 0.1, "g": float(np.float32(0.1)), "i": 7,
                                         "b": True}


def test_keys_needing_quotes():
    assert toml_key("k_soft-2") == "k_soft-2"
    for key in ("a.b", "with space", "", 'q"', "ünï"):
        assert toml_key(key).startswith('"')
    doc = {"a.b": 1, "sec tion": {"x.y": {"deep key": 2.5}}}
    text = dumps(doc)
    assert '"a.b" = 1' in text and '[\"sec tion\".\"x.y\"]' in text
    assert tomllib.loads(text) == doc


def test_layout():
    doc = {"name": "n", "table": {"x": 1, "inline": {"channel": "X", "unit": "px"}},
           "parent": {"A": {"k": 1.0}, "B": {"k": 2.0}}, "empty": {},
           "points": [{"fin": "T1"}, {"fin": "T2"}]}
    assert dumps(doc) == (
        'name = "n"\n\n[table]\nx = 1\ninline = { channel = "X", unit = "px" }\n\n'
        "[parent.A]\nk = 1.0\n\n[parent.B]\nk = 2.0\n\n[empty]\n\n"
        '[[points]]\nfin = "T1"\n\n[[points]]\nfin = "T2"\n')


def test_header_comment():
    text = dumps({"a": 1}, header="first line\n\nthird line")
    assert text == "# first line\n#\n# third line\n\na = 1\n"
    assert tomllib.loads(text) == {"a": 1}
    assert dumps({}, header="only") == "# only\n\n"


def test_unwritable_values_raise_type_error():
    with pytest.raises(TypeError):
        dumps({"a": object()})
    with pytest.raises(TypeError):
        dumps({"a": None})


def test_read_toml_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('a = "open\n')
    with pytest.raises(ValueError, match=r"bad\.toml: malformed TOML: "):
        read_toml(bad)
    bad.write_bytes(b"a = 1\n\xff\xfe")
    with pytest.raises(ValueError, match=r"bad\.toml: malformed TOML: not UTF-8 text"):
        read_toml(bad)
    with pytest.raises(OSError):
        read_toml(tmp_path / "missing.toml")
