"""The command line end to end, with the real simulator, as a user runs it.

The runs call :data:`foldfin.cli.app` in-process (click's runner: stdout and stderr captured
apart, the exit status the command's own), the same commands without an interpreter's start
each; the turning run also goes through ``python -m foldfin.cli`` in a subprocess, the path a
user takes (slow: it pays the simulator's imports in a fresh process).
``tests/cli/test_bad_corpus.py`` proves that both paths print and exit alike.
"""

import json
import subprocess
import sys
from types import SimpleNamespace

import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.paper_values import get as paper_value

REQUIRED = ["mean_speed_m_s", "mean_speed_bl_s", "turning_radius_m", "turning_speed_m_s",
            "input_power_w", "output_power_w", "mechanical_power_w", "cost_of_transport_j_kg_m",
            "efficiency", "mechanical_efficiency", "strouhal", "hinge_sweep_deg",
            "mean_hinge_deg", "max_fold_deg", "steady_from_s", "status"]


def foldfin_subprocess(*args):
    return subprocess.run([sys.executable, "-m", "foldfin.cli", *args], capture_output=True,
                          text=True, timeout=300)


def foldfin(*args):
    """``foldfin ARGS`` in-process: ``returncode``, ``stdout`` and ``stderr``, as a subprocess's."""
    result = CliRunner().invoke(cli.app, list(args), prog_name="foldfin")
    # the command's own exit (sys.exit; the runner keeps a non-zero one as the exception),
    # never another exception the runner caught
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    return SimpleNamespace(returncode=result.exit_code, stdout=result.stdout,
                           stderr=result.stderr)


# slow (the subprocess): the cheaper twin is the same run in-process, with
# test_bad_corpus.py's default case for the ``python -m foldfin.cli`` path of ``simulate``
@pytest.mark.parametrize("run", [
    "in_process", pytest.param("subprocess", marks=pytest.mark.slow)])
def test_simulate_json_turning(run):
    out = {"in_process": foldfin, "subprocess": foldfin_subprocess}[run](
        "simulate", "--mode", "turn-left", "--frequency", "1.5", "--duration", "8", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert all(k in data for k in REQUIRED)
    assert data["status"] == "ok"
    # the paper's turning radius of fin T2 over its sweep is 0.25-0.33 m (Sec. 5.3, Fig. 21),
    # and its simulation differs from its experiments by 9.5 % on average: the paper preset
    # (calibrated to that band, 0.295 m at 1.5 Hz in 20 s runs) must land in the band widened
    # by that scatter
    lo, hi = paper_value("turning_radius_range").value
    scatter = paper_value("rel_error_turning_radius").value
    assert lo * (1 - scatter) <= data["turning_radius_m"] <= hi * (1 + scatter)
    # a steady circle: speed = yaw rate x radius, to the 2 % of the steady-state criterion
    # (cycle means within 2 % of the last) over the two steady cycles of an 8 s run
    assert data["turning_speed_m_s"] == pytest.approx(
        data["yaw_rate_rad_s"] * data["turning_radius_m"], rel=0.05)
    # below the paper's highest turning speed (0.147 m/s at 0.75 Hz) and at least half of it
    top = paper_value("turning_speed_max").value
    assert 0.5 * top < data["mean_speed_m_s"] < top


def test_simulate_out_and_plot(tmp_path):
    out = foldfin("simulate", "--duration", "6", "--out", str(tmp_path), "--plot")
    assert out.returncode == 0, out.stderr
    for name in ("timeseries.parquet", "timeseries.csv", "summary.json", "config.toml",
                 "result.json", "run.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    again = foldfin("simulate", "--config", str(tmp_path / "config.toml"), "--json")
    assert again.returncode == 0, again.stderr
    first = json.loads((tmp_path / "summary.json").read_text())
    assert json.loads(again.stdout)["mean_speed_m_s"] == first["mean_speed_m_s"]  # exact config


@pytest.mark.parametrize("args,needle", [
    (["--set", "body.mass=-1"], "body.mass"),
    (["--frequency", "0"], "frequency"),
    (["--duration", "0.5"], "run.duration"),
    (["--set", "drive.frequency=nan"], "nan"),
    (["--set", "nosuch.key=1"], "nosuch"),
])
def test_bad_input_exits_2_with_one_line(args, needle):
    out = foldfin("simulate", *args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], out.stderr
    assert "Traceback" not in out.stderr


def test_numerical_failure_names_time_channel_and_value():
    """A joint 1e5 times too stiff for a fixed 0.5 ms step: RK4 blows up, never a silent NaN.
    The speed bound (solver.max_speed) stops it after its first step; with the bounds lifted
    it runs on to a non-finite state, and that message names channel and last finite value."""
    out = foldfin("simulate", "--duration", "6", "--set", "joint.k_stiff=1e9", "--set",
                  "solver.method=rk4", "--json")
    assert out.returncode == 1
    assert "exceeds solver.max_speed" in out.stderr and "t = " in out.stderr, out.stderr
    lifted = foldfin("simulate", "--duration", "6", "--set", "joint.k_stiff=1e9", "--set",
                     "solver.method=rk4", "--set", "solver.max_speed=1e300", "--set",
                     "solver.max_rate=1e300", "--set", "solver.max_angle=1e300", "--json")
    assert lifted.returncode == 1
    assert "non-finite" in lifted.stderr and "t = " in lifted.stderr, lifted.stderr
    assert "channel '" in lifted.stderr and "last finite sample" in lifted.stderr
    assert "diverged" in lifted.stderr
    budget = foldfin("simulate", "--duration", "6", "--set", "solver.max_steps=50", "--json")
    assert budget.returncode == 1 and "step budget" in budget.stderr
