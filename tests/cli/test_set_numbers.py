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
