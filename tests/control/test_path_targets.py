"""Issue 18's path targets on the shipped examples: the current line's standing offset, the
noisy square across seeds (slow), and ``run-course --seed`` (docs/control.md, "Path targets
in a current and with noisy sensors")."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.control import load_course, run_course
from foldfin.control.course import course_from_dict

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def invoke(*args):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


def short_noisy(tmp_path: Path, time_limit: float = 6.0) -> Path:
    """The noisy square cut to ``time_limit`` s at 20 samples/s: every sensor and the EKF in
    a run of a second or two."""
    text = (EXAMPLES / "noisy_square.toml").read_text()
    text = text.replace("time_limit = 150.0", f"time_limit = {time_limit}")
    text = text.replace("run.sample_rate = 50.0", "run.sample_rate = 20.0")
    course = tmp_path / "noisy.toml"
    course.write_text(text)
    return course


def test_the_seed_gives_one_run_bitwise_and_another_seed_another(tmp_path):
    course = short_noisy(tmp_path)
    outputs = {}
    for name, seed in (("a", "3"), ("b", "3"), ("c", "4")):
        result = invoke("run-course", str(course), "--out", str(tmp_path / name), "--json",
                        "--seed", seed)
        assert result.exit_code == 0, result.output
        outputs[name] = ((tmp_path / name / "control.csv").read_bytes(),
                         (tmp_path / name / "metrics.json").read_bytes())
    assert outputs["a"] == outputs["b"]
    # the estimate is logged at every decision: another seed's noise moves it
    assert outputs["a"][0] != outputs["c"][0]
    assert outputs["a"][1] != outputs["c"][1]


def test_the_default_seed_is_zero(tmp_path):
    course = short_noisy(tmp_path)
    result = invoke("run-course", str(course), "--out", str(tmp_path / "d"), "--json")
    assert result.exit_code == 0, result.output
    direct = run_course(load_course(course), 0)
    assert json.loads(result.stdout.strip().splitlines()[-1])["cross_track_rms_m"] \
        == direct.metrics.cross_track_rms_m


@pytest.mark.parametrize("bad", ["-1", "1.5", "seven", "0x10"])
def test_a_bad_seed_is_refused_in_one_line_before_anything_is_written(tmp_path, bad):
    course = short_noisy(tmp_path)
    out = tmp_path / "out"
    result = invoke("run-course", str(course), "--out", str(out), "--seed", bad)
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines() == [
        f"error: --seed: must be an integer >= 0, got {bad!r}"]
    assert not out.exists()
