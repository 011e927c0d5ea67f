"""``--set`` with a value of the wrong shape for its field (an integer no float or no 64-bit
integer holds, one beyond Python's digit limit, a TOML list or table) is refused by the
field's name in one line, exit 2, before anything runs."""

import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli import common

HUGE = "9" * 400


@pytest.mark.parametrize(("item", "needles"), [
    (f"body.mass={HUGE}", ["body.mass: must be a number a float can hold",
                           "(an integer of 400 digits)"]),
    (f"solver.max_steps={HUGE}", ["solver.max_steps: must be at most 9223372036854775807"]),
    (f"run.duration=-{HUGE}", ["run.duration: must be a number a float can hold"]),
    ("body.mass=" + "9" * 5000, ["body.mass: expected a number, got '9999",
                                 "(5000 characters)"]),
    ("body.mass=[1, 2]", ["body.mass: expected a number"]),
    ("drive.mode={a = 1}", ["drive.mode: must be one of straight"]),
])
def test_a_set_value_of_the_wrong_shape_exits_2_naming_the_field(tmp_path, monkeypatch, item,
                                                                 needles):
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("simulated"))
    result = CliRunner().invoke(cli.app, ["simulate", "--set", item, "--out",
                                          str(tmp_path / "o")], prog_name="foldfin")
    assert_refused(result, *needles, where=tmp_path)


@pytest.mark.parametrize("text", [HUGE, f"-{HUGE}", "9" * 5000, "0", "-1", "nan", "inf",
                                  "true", "[2]", "fast"])
def test_a_positive_number_option_refuses_what_is_not_one(text):
    with pytest.raises(ValueError) as info:
        common.positive_number(text, "--speedup")
    assert str(info.value).startswith("--speedup: must be a number > 0, got '"), info.value
    assert len(str(info.value)) < 200


def test_a_positive_number_option_takes_ints_and_floats():
    assert common.positive_number("2", "--speedup") == 2.0
    assert common.positive_number(".5", "--duration", "s") == 0.5


@pytest.mark.parametrize(("command", "needle"), [
    (["animate", "--out", "run.gif", "--speedup", HUGE], "--speedup: must be a number > 0"),
    (["reproduce", "--quick", "--duration", HUGE], "--duration: must be a number > 0 (s)"),
])
def test_the_commands_number_options_refuse_a_huge_integer(tmp_path, monkeypatch, command,
                                                           needle):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("simulated"))
    result = CliRunner().invoke(cli.app, [*command, "--out", str(tmp_path / "o")]
                                if command[0] == "reproduce" else command, prog_name="foldfin")
    assert_refused(result, needle, where=tmp_path)
