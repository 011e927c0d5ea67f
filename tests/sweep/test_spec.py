"""Sweep definitions: grids and lists of points from TOML and Python, validation, hashing.

Nothing here runs a simulation.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.sweep import Sweep

GRID_TOML = """
name = "freq-by-fin"
preset = "literal"
fin = "T3"

[fixed]
run.duration = 8
drive.mode = "straight"

[grid]
fin = ["T1", "T4"]
drive.frequency = [1.0, 1.5, 2]
"""

POINTS_TOML = """
[fixed]
"run.duration" = 8.0

[[points]]
fin = "T1"
drive.frequency = 1.0

[[points]]
preset = "literal"
drive.eps_t = 2.0

[[points]]
options.passive_fin = "locked"
drive.mode = "turn-left"
"""


def write(tmp_path, text, name="sweep.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_grid_from_toml_is_the_cartesian_product_first_key_slowest(tmp_path):
    sweep = Sweep.from_toml(write(tmp_path, GRID_TOML))
    assert sweep.kind == "grid" and sweep.name == "freq-by-fin"
    assert sweep.keys == ("fin", "drive.frequency") and sweep.shape == (2, 3)
    assert [tuple(p.values.values()) for p in sweep.points] == [
        ("T1", 1.0), ("T1", 1.5), ("T1", 2.0), ("T4", 1.0), ("T4", 1.5), ("T4", 2.0)]
    # ints given for float fields are normalised to floats (one point, one key)
    assert all(type(p.values["drive.frequency"]) is float for p in sweep.points)
    # each point's configuration: the base preset with the point's fin, fixed, then point
    last = sweep.points[-1]
    expected = get_config("literal", "T4").with_overrides(
        {"run.duration": 8.0, "drive.mode": "straight", "drive.frequency": 2.0})
    assert last.config() == expected
    assert last.key == '{"drive.frequency":2.0,"fin":"T4"}'


def test_points_from_toml_take_unset_keys_from_the_base(tmp_path):
    sweep = Sweep.from_toml(write(tmp_path, POINTS_TOML))
    assert sweep.kind == "points" and len(sweep) == 3 and sweep.shape == (3,)
    assert sweep.keys == ("fin", "drive.frequency", "preset", "drive.eps_t",
                          "options.passive_fin", "drive.mode")
    p0, p1, p2 = sweep.points
    assert p0.values["fin"] == "T1" and p0.values["preset"] == "paper"
    assert p1.values["preset"] == "literal" and p1.values["fin"] == "T2"
    assert p1.values["drive.frequency"] == get_config("literal").drive.frequency
    assert p2.config().options.passive_fin == "locked"
    assert p2.config().drive.mode == "turn-left"
    assert p1.config() == get_config("literal", "T2").with_overrides(
        {"run.duration": 8.0, "drive.eps_t": 2.0})


def test_python_definitions_equal_toml_and_round_trip(tmp_path):
    from_toml = Sweep.from_toml(write(tmp_path, GRID_TOML))
    # nested tables, numpy values and a different name: the same definition
    from_python = Sweep(grid={"fin": np.array(["T1", "T4"]),
                              "drive": {"frequency": np.array([1.0, 1.5, 2.0])}},
                        preset="literal", fin="T3",
                        fixed={"run.duration": 8.0, "drive.mode": "straight"}, name="other")
    assert from_python.definition_hash == from_toml.definition_hash
    assert from_python == from_toml
    assert [p.key for p in from_python.points] == [p.key for p in from_toml.points]
    # to_toml / to_dict round trip, for grids and lists of points
    for sweep in (from_toml, Sweep.from_toml(write(tmp_path, POINTS_TOML, "p.toml"))):
        again = Sweep.from_toml(write(tmp_path, sweep.to_toml(), "again.toml"))
        assert again.definition_hash == sweep.definition_hash
        assert again.to_dict() == sweep.to_dict()
        assert Sweep.from_dict(sweep.to_dict()) == sweep


def test_the_hash_changes_with_anything_that_changes_results():
    base = Sweep(grid={"drive.frequency": [1.0, 1.5]}, fixed={"run.duration": 8.0})
    variants = [
        Sweep(grid={"drive.frequency": [1.0, 1.25]}, fixed={"run.duration": 8.0}),
        Sweep(grid={"drive.frequency": [1.5, 1.0]}, fixed={"run.duration": 8.0}),
        Sweep(grid={"drive.frequency": [1.0, 1.5]}, fixed={"run.duration": 9.0}),
        Sweep(grid={"drive.frequency": [1.0, 1.5]}, fixed={"run.duration": 8.0}, fin="T1"),
        Sweep(grid={"drive.frequency": [1.0, 1.5]}, fixed={"run.duration": 8.0},
              preset="literal"),
        Sweep(points=[{"drive.frequency": 1.0}, {"drive.frequency": 1.5}],
              fixed={"run.duration": 8.0}),
    ]
    hashes = {v.definition_hash for v in variants}
    assert len(hashes) == len(variants) and base.definition_hash not in hashes
    renamed = Sweep(grid={"drive.frequency": [1, 1.5]}, fixed={"run.duration": 8},
                    name="renamed", description="labels only")
    assert renamed.definition_hash == base.definition_hash


BAD = [
    # (document, words the one-line message must contain)
    ({"grid": {"drive.freq": [1.0]}}, ["unknown key", "drive.freq"]),
    ({"grid": {"drives.frequency": [1.0]}}, ["unknown key", "drives"]),
    ({"grid": {"frequency": [1.0]}}, ["frequency", "section.field"]),
    ({"grid": {}}, ["empty grid"]),
    ({"grid": {"drive.frequency": []}},
     ["grid.drive.frequency: expected a list of values, got an empty list"]),
    ({"points": []}, ["empty list of points"]),
    ({"grid": {"drive.frequency": [1.0, "fast"]}},
     ["grid.drive.frequency[2]: expected a number > 0, got 'fast'"]),
    ({"grid": {"drive.mode": ["straight", 3]}}, ["drive.mode", "3"]),
    ({"grid": {"fin": ["T1", "T9"]}}, ["grid.fin[2]", "T9", "expected one of T1, T2, T3, T4"]),
    ({"grid": {"preset": ["paper", "book"]}}, ["preset", "book"]),
    ({"grid": {"drive.frequency": 1.0}}, ["drive.frequency", "expected a list"]),
    ({"grid": {"drive.frequency": [1.0, 1.0]}}, ["appears twice"]),
    ({"grid": {"drive.frequency": [-1.0]}}, ["frequency", "> 0"]),
    ({"grid": {"solver.max_steps": [10.5]}}, ["max_steps"]),
    ({"points": [{"fin": "T1"}, {"fin": "T1"}]}, ["repeats point 0"]),
    ({"points": [{"drive.frequency": 1.0}, {"drive.frequency": 0.01}]},
     ["point 1", "run.duration", "too short"]),
    ({"grid": {"drive.frequency": [0.1, 1.0]}}, ["point 0", "too short"]),
    ({"grid": {"drive.frequency": [1.0]}, "points": [{}]}, ["exactly one"]),
    ({}, ["exactly one"]),
    ({"grid": {"drive.frequency": [1.0]}, "speed": 3},
     ["speed: unknown key; known: description, fin"]),
    ({"grid": {"drive.frequency": [1.0]}, "fixed": {"drive.frequency": 1.0}},
     ["both fixed and swept"]),
    ({"grid": {"drive.frequency": [1.0]}, "fixed": {"fin": "T1"}}, ["fixed", "fin"]),
    ({"grid": {"drive.frequency": [1.0]}, "fixed": {"body.colour": "red"}},
     ["unknown key", "body.colour"]),
    ({"grid": {"drive.frequency": [1.0]}, "fin": "T7"}, ["fin", "T7"]),
]


@pytest.mark.parametrize(("document", "words"), BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_definitions_are_refused_with_one_line(document, words):
    with pytest.raises(ValueError) as info:
        Sweep.from_dict(document, source="study.toml")
    message = str(info.value)
    assert "\n" not in message and message.startswith("study.toml: "), message
    for word in words:
        assert word in message, (word, message)


def test_malformed_toml_names_the_file(tmp_path):
    path = write(tmp_path, "[grid\nfin = 1\n")
    with pytest.raises(ValueError, match="malformed TOML") as info:
        Sweep.from_toml(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)
