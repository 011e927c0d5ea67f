"""Option combinations that make no sense are refused by the library, so that the CLI
reports them through its usual one-line error path (issue 8, class 3): retrying the failures
of a store that does not exist, an animation speed-up that leaves fewer than 2 frames."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli.sweep import register
from foldfin.sweep.run import run_sweep
from foldfin.views import animate as anim

register(cli.app)

GOOD = """
name = "values"
[fixed]
run.duration = 6.0
[grid]
drive.frequency = [1.5, 2.0]
"""


def invoke(*args):
    return CliRunner().invoke(cli.app, [*map(str, args)], prog_name="foldfin")


def one_line(info: pytest.ExceptionInfo) -> str:
    text = str(info.value)
    assert "\n" not in text, text
    return text


# --------------------------------------------------------------------------- --retry-failed

def test_retry_failed_on_a_store_that_does_not_exist_is_refused(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(textwrap.dedent(GOOD))
    store = tmp_path / "typo.sqlite"
    with pytest.raises(ValueError) as info:
        run_sweep(study, store, workers=1, retry_failed=True, progress=False)
    text = one_line(info)
    assert text.startswith("retry_failed: ") and str(store) in text
    assert "holds no failed points to retry" in text
    assert not store.exists()  # nothing was created, nothing ran
    with pytest.raises(ValueError, match="retry_failed: an in-memory store"):
        run_sweep(study, None, workers=1, retry_failed=True, progress=False)


def test_the_cli_reports_retry_failed_on_a_missing_store_in_one_line(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(textwrap.dedent(GOOD))
    out = tmp_path / "nowhere"
    result = invoke("sweep", study, "--out", out, "--workers", 1, "--retry-failed",
                    "--no-progress")
    assert_refused(result, "retry_failed", "holds no failed points to retry")
    # a store of that sweep with its results is retried as before
    assert invoke("sweep", study, "--out", out, "--workers", 1, "--no-progress").exit_code == 0
    again = invoke("sweep", study, "--out", out, "--workers", 1, "--retry-failed",
                   "--no-progress")
    assert again.exit_code == 0, again.stderr


# --------------------------------------------------------------------------- --speedup

def test_a_speedup_that_leaves_one_frame_is_refused():
    t = np.arange(0, 2.0 + 1e-9, 0.005)
    assert anim.frame_indices(t, fps=10, speedup=20).size == 2  # the largest that animates
    with pytest.raises(ValueError) as info:
        anim.frame_indices(t, fps=10, speedup=21)
    text = one_line(info)
    assert text.startswith("speedup: 21 leaves 1 frame of the 2 s run at 10 fps")
    assert "at most 20" in text


def test_the_cli_reports_a_one_frame_animation_in_one_line(tmp_path):
    path = tmp_path / "run.gif"
    result = invoke("animate", "--frequency", "2", "--duration", "2", "--fps", "5",
                    "--speedup", "50", "--size", "160x120", "--out", path)
    # the command checks the frame count from the configured duration, before simulating:
    # bad input, exit 2
    assert_refused(result, "speedup", "leaves 1 frame", "at most 10", code=2)
    assert not path.exists()
    with pytest.raises(ValueError, match="speedup: 50 leaves 1 frame"):
        anim.frame_count(2.0, 5.0, 50)
    assert anim.frame_count(2.0, 5.0, 10) == 2
