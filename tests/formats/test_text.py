"""``shown``: how every validation message echoes a value the user gave."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.formats.text import ELLIPSIS, shown


@pytest.mark.parametrize(("value", "text"), [
    (np.float64(4.0) / 3, "1.3333333333333333"),  # the float's repr: it reads back bitwise
    (np.int64(7), "7"),
    (np.bool_(True), "True"),
    (np.array(2.5), "2.5"),  # a 0-d array is a scalar too
    (1.5, "1.5"),
    ("T1", "'T1'"),
    ([np.float64(1.5), np.int32(2)], "[1.5, 2]"),
    ({"a": np.float64(0.25)}, "{'a': 0.25}"),
    (("x",), "('x',)"),
    (None, "None"),
])
def test_short_values_read_as_plain_python(value, text):
    assert shown(value) == text
    assert "np." not in shown(value)


def test_a_long_string_is_cut_with_its_length_and_its_quotes():
    text = shown("x" * 200_000)
    # 80 characters kept, the quotes (a string, still) and the full length
    assert text == "'" + "x" * 80 + ELLIPSIS + "' (200000 characters)"


def test_a_string_of_escapes_is_cut_to_about_the_limit_too():
    text = shown("\x00" * 1000)  # each character is 4 in the repr
    assert text.startswith("'\\x00") and text.endswith("(1000 characters)")
    # bound: limit + quotes + ellipsis + the length note (about 20)
    assert len(text) <= 80 + 2 + 1 + 25


def test_long_lists_and_tables_are_cut_keeping_their_brackets_and_size():
    text = shown(list(range(1000)))
    assert text.startswith("[0, 1, 2") and text.endswith(f"{ELLIPSIS}] (1000 items)")
    assert len(text) <= 80 + 20  # limit, the ellipsis and the item count
    table = shown({f"key{i}": "v" * 50 for i in range(100)})
    assert table.startswith("{'key0': ") and table.endswith(f"{ELLIPSIS}}} (100 items)")
    nested = shown(["q" * 1000] * 3)  # the element is cut too, not only the list
    assert nested.startswith("['qqq") and len(nested) < 200


def test_a_bare_name_and_an_other_object():
    assert shown("body.mass", quoted=False) == "body.mass"
    assert shown("a\nb", quoted=False) == "a?b"  # one line, whatever the name holds
    assert shown("k" * 500, quoted=False) == "k" * 80 + ELLIPSIS + " (500 characters)"
    text = shown(np.arange(10_000.0), limit=40)  # numpy's own repr, cut
    assert text.startswith("array([") and len(text) <= 40 + 25


def test_known_lists_a_short_section_whole_and_a_long_one_by_its_closest_names():
    from foldfin.formats.text import KNOWN_LISTED, known

    few = [f"f{i}" for i in range(KNOWN_LISTED)]
    assert known("x", few) == ", ".join(few)
    many = [f"field_{i:02d}" for i in range(30)] + ["pitch_moment_coefficient"]
    text = known("pitch_moment_coeficient.a", many)
    assert text.startswith("closest pitch_moment_coefficient")  # the misspelt key's field
    assert "31 fields in all" in text
    assert len(text) < 120  # one short line whatever the section's size
