"""A sweep file's message echoes a value briefly: a huge value gives one short line."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.sweep import Sweep, run_sweep

BIG = "x" * 200_000
SHORT = 300  # a message of one terminal line or two, whatever the value's size
# (not counting the file's own name: that is the temporary folder's, not the value)


@pytest.mark.parametrize(("toml", "field"), [
    (f'[grid]\n"drive.frequency" = ["{BIG}"]\n',
     "grid.drive.frequency[1]: expected a number > 0"),
    (f'[grid]\nfin = ["{BIG}"]\n', "grid.fin[1]: expected one of T1"),
    (f'{BIG} = 1\n[grid]\nfin = ["T1"]\n', "unknown key; known: description"),
    (f'[grid]\n"body.{BIG}" = [1.0]\n', "grid.body.xxx"),
    (f'[grid]\n"drive.frequency" = "{BIG}"\n', "expected a list of values"),
    (f'[fixed]\n"run.duration" = "{BIG}"\n[grid]\nfin = ["T1"]\n',
     "fixed.run.duration: expected a number > 0"),
])
def test_a_200000_character_value_in_a_sweep_file_gives_a_short_message(tmp_path, toml,
                                                                        field):
    path = tmp_path / "sweep.toml"
    path.write_text(toml)
    with pytest.raises(ValueError) as info:
        Sweep.from_toml(path)
    message = str(info.value)
    assert len(message.replace(str(path), "FILE")) < SHORT, message[:400]
    assert field in message and "\n" not in message, message[:400]
    assert str(path) in message


def test_numpy_numbers_print_as_plain_numbers():
    with pytest.raises(ValueError) as info:
        Sweep(grid={"drive.frequency": [np.float64(1.5), np.float64(1.5)]})
    assert "value 1.5 appears twice" in str(info.value)
    with pytest.raises(ValueError) as info:
        run_sweep(Sweep(grid={"fin": ["T1"]}), None, workers=np.int64(0), progress=False)
    assert str(info.value).endswith("got 0"), str(info.value)
