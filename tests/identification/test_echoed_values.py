"""FIT.toml, record and bench messages echo a value briefly and name where it was."""

from __future__ import annotations

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from foldfin.cli.identify import register
from foldfin.identification.bench import bench_table
from foldfin.identification.fit import FitParameter
from foldfin.identification.record_format import RecordError
from foldfin.identification.spec import load_fit_spec

BIG = "x" * 200_000
SHORT = 300  # a message of one terminal line or two, whatever the value's size
# (not counting the file's own name: that is the temporary folder's, not the value)

STAGE = '[[stage]]\nname = "a"\n[stage.parameters.x]\ninitial = 1.0\n'


@pytest.mark.parametrize(("toml", "field"), [
    (f'{BIG} = 1\n', "unknown key"),
    (f'fin = "{BIG}"\n', "fin"),
    (f'preset = "{BIG}"\n', "preset"),
    (STAGE.replace('name = "a"', f'name = "a"\nmethod = "{BIG}"'), "method"),
    (STAGE.replace("initial = 1.0", f'initial = 1.0\n{BIG} = 2'), "parameters.x.x"),
    (f'[objective]\nradius = "{BIG}"\n', "objective.radius"),
    (f'[bench]\nrecords = ["{BIG}", 1]\n', "bench.records[2]: expected a path, got 1"),
])
def test_a_200000_character_value_in_a_fit_file_gives_a_short_message(tmp_path, toml, field):
    path = tmp_path / "FIT.toml"
    path.write_text(toml)
    with pytest.raises(ValueError) as info:
        load_fit_spec(path)
    message = str(info.value)
    assert len(message.replace(str(path), "FILE")) < SHORT, message[:400]
    assert field in message and "\n" not in message, message[:400]


def test_numpy_numbers_print_as_plain_numbers():
    with pytest.raises(ValueError) as info:
        FitParameter("joint.k_soft", initial=np.float64(1.0), lower=np.float64(4.0) / 3,
                  upper=np.float64(0.5))
    assert "lower 1.3333333333333333 must be below upper 0.5" in str(info.value)
    assert "np." not in str(info.value)


def test_a_folder_without_bench_records_is_named(tmp_path):
    (tmp_path / "notes.txt").write_text("no records here")
    with pytest.raises(RecordError) as info:
        bench_table(tmp_path)
    assert str(info.value).startswith(f"{tmp_path}: no load_deflection or free_decay")
    with pytest.raises(RecordError, match="the records given"):
        bench_table([])
    app = typer.Typer()
    register(app)
    result = CliRunner().invoke(app, ["bench-table", str(tmp_path)])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert lines == [f"error: {tmp_path}: no load_deflection or free_decay records found "
                     "(bench table)"]
