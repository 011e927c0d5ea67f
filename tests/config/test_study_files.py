"""The one reader of a study file's base (``config.files``): flattening, ``[fixed]``, the
empty-file refusal, and the four study files that use it naming a bad ``[fixed]`` key alike."""

import re

import pytest

from foldfin.config.files import flat_table, read_base, read_study
from foldfin.config.presets import get_config
from foldfin.control.course import load_course
from foldfin.formats import toml


def test_a_table_flattens_to_section_field_keys():
    table = {"run": {"duration": 2.0, "sample_rate": 50.0}, "body.mass": 1.1}
    assert flat_table(table, "fixed") == {"run.duration": 2.0, "run.sample_rate": 50.0,
                                          "body.mass": 1.1}


@pytest.mark.parametrize(("table", "words"), [
    # the same key spelled nested and quoted: TOML takes both, the reader refuses
    ({"run": {"duration": 2.0}, "run.duration": 3.0}, "fixed: duplicate key run.duration"),
    ({"run.duration": 3.0, "run": {"duration": 2.0}}, "fixed: duplicate key run.duration"),
    ({1: 2.0}, "fixed: key 1 is not a string"),
    ({"run": {3: 2.0}}, "fixed.run: key 3 is not a string"),
])
def test_flattening_refuses_what_gives_no_single_key(table, words):
    with pytest.raises(ValueError) as info:
        flat_table(table, "fixed")
    assert str(info.value) == words or str(info.value).startswith(words), str(info.value)


def test_flattening_refuses_a_value_that_is_not_a_table():
    with pytest.raises(ValueError, match=r"^grid: expected a table of keys, got 3$"):
        flat_table(3, "grid")


def test_the_base_is_preset_fin_and_fixed_each_key_checked():
    study = read_base({"preset": "paper", "fin": "T4", "fixed": {"run": {"duration": 2.0}}},
                      "S.toml")
    assert study.config == get_config("paper", "T4") and study.label == "paper, T4"
    assert study.fixed == {"run.duration": 2.0}
    assert study.fixed_config == get_config("paper", "T4").with_overrides(
        {"run.duration": 2.0})


@pytest.mark.parametrize(("doc", "words"), [
    ({"fixed": {"run": {"durr": 1.0}}}, "S.toml: fixed.run.durr: unknown key: section 'run'"),
    ({"fixed": {"run": {"duration": -1.0}}}, "S.toml: fixed.run.duration: expected a number > 0"),
    ({"preset": "bogus"}, "S.toml: preset: unknown preset 'bogus'; known: paper, literal"),
    ({"fin": "T9"}, "S.toml: fin: unknown fin type 'T9'"),
])
def test_a_bad_base_is_refused_in_one_line_naming_the_file_and_field(doc, words):
    with pytest.raises(ValueError) as info:
        read_base(doc, "S.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith(words), text


def test_an_empty_study_file_is_refused_saying_what_it_needs(tmp_path):
    path = tmp_path / "X.toml"
    path.write_text("# only a comment\n")
    with pytest.raises(ValueError, match=r"X.toml: the file is empty; give at least two "
                                         r"things \(docs/x.md\)$"):
        read_study(path, "two things", "docs/x.md")


COURSE = {"preset": "paper", "fin": "T2", "time_limit": 10.0,
          "controller": {"name": "open-loop"}}


def test_a_course_names_its_bad_fixed_key_as_the_other_study_files_do(tmp_path):
    path = tmp_path / "course.toml"
    path.write_text(toml.dumps({**COURSE, "fixed": {"run": {"durr": 1.0}}}))
    with pytest.raises(ValueError) as info:
        load_course(path)
    # the key and the section's known fields, not a bare "fixed"
    assert str(info.value).startswith(f"{path}: fixed.run.durr: unknown key: section "
                                      "'run' has no field of that name"), str(info.value)


def test_an_empty_course_is_refused_saying_what_it_needs(tmp_path):
    path = tmp_path / "course.toml"
    path.write_text("\n")
    with pytest.raises(ValueError, match=re.escape(f"{path}: the file is empty; give at "
                                                   "least time_limit and a [controller]")):
        load_course(path)
