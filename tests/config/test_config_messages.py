"""A configuration message echoes a value briefly: a huge value gives one short line."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.config.files import build_config
from foldfin.config.params import Config

BIG = "x" * 200_000
SHORT = 300  # a message of one terminal line or two, whatever the value's size
# (not counting the file's own name: that is the temporary folder's, not the value)


@pytest.mark.parametrize(("override", "field"), [
    ({"body.mass": BIG}, "body.mass"),
    ({"drive.mode": BIG}, "drive.mode"),
    ({"body." + BIG: 1.0}, "unknown key body.x"),
    ({BIG: 1.0}, "override key"),
])
def test_a_200000_character_value_gives_a_short_message_naming_the_field(override, field):
    with pytest.raises(ValueError) as info:
        Config().with_overrides(override)
    message = str(info.value)
    assert len(message) < SHORT, message[:400]
    assert field in message and "\n" not in message, message[:400]
    assert "200000 characters" in message or "200005 characters" in message


def test_a_200000_character_value_in_a_config_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(f'preset = "paper"\n[body]\nmass = "{BIG}"\n')
    with pytest.raises(ValueError) as info:
        build_config(path)
    message = str(info.value)
    assert len(message.replace(str(path), "FILE")) < SHORT, message[:400]
    assert "body.mass" in message and str(path) in message
    path.write_text(f'preset = "{BIG}"\n')
    with pytest.raises(ValueError) as info:
        build_config(path)
    assert len(str(info.value)) < SHORT and "preset" in str(info.value)


def test_the_run_command_prints_one_short_line(tmp_path):
    result = CliRunner().invoke(cli.app, ["run", "--set", f"body.mass={BIG}"],
                                prog_name="foldfin")
    assert result.exit_code == 2, result.stderr[:400]
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and len(lines[0]) < SHORT


def test_numpy_numbers_print_as_plain_numbers():
    with pytest.raises(ValueError) as info:
        Config().with_overrides({"body.mass": np.float64(-4.0) / 3})
    assert str(info.value) == "body.mass: must be > 0, got -1.3333333333333333"
