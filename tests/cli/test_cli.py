"""Tests of the ``foldfin`` command line, with the simulator and metrics replaced by fakes."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import __version__, cli
from foldfin.cli import common
from foldfin.config.files import load_toml
from foldfin.config.params import Config
from foldfin.config.presets import FIN_TYPES, get_config
from foldfin.formats.jsonable import jsonable


def assert_one_line_error(result, *needles: str, code: int = 2) -> str:
    return assert_refused(result, *needles, code=code, quiet_stdout=True)


try:
    from foldfin.result import Result as RealResult
except ImportError:  # written in parallel; the fakes suffice without it
    RealResult = None

REQUIRED_KEYS = ("mean_speed_m_s", "mean_speed_bl_s", "turning_radius_m", "input_power_w",
                 "cost_of_transport_j_kg_m", "efficiency", "strouhal", "status",
                 "preset", "fin", "mode", "frequency_hz")


# --------------------------------------------------------------------------- fakes

class FakeResult:
    """Just enough of foldfin.result.Result for the CLI and the plots."""

    def __init__(self, config: Config, status: str = "success", message: str = ""):
        self.config = config
        self.status = status
        self.message = message
        self.time = np.linspace(0.0, config.run.duration, 201)
        t, w = self.time, 2 * np.pi * config.drive.frequency
        self.channels = {
            "v_x": 0.1 * (1 - np.exp(-t)) + 0.01 * np.sin(2 * w * t),
            "X": 0.1 * t, "Y": 0.01 * np.sin(0.3 * t), "psi": 0.0 * t,
            "v_y": 0.0 * t, "omega_z": 0.0 * t,
            "power_in": 0.2 + 0.1 * np.sin(w * t), "power_out": 0.01 + 0.0 * t,
            "power_mech": 0.05 + 0.0 * t,
            "theta_L": -np.pi / 2 + 0.9 * np.sin(w * t),
            "theta_R": np.pi / 2 - 0.9 * np.sin(w * t),
            "gamma_L1": 0.5 * np.sin(w * t), "gamma_L2": -0.5 * np.sin(w * t),
            "gamma_R1": 0.4 * np.cos(w * t), "gamma_R2": -0.4 * np.cos(w * t),
        }
        self.units = {name: ("m/s" if name.startswith("v_") else "m" if name in "XY"
                             else "W" if name.startswith("power") else "rad")
                      for name in self.channels}
        self.stats = {"steps": 100}

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def save(self, directory) -> None:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        pd.DataFrame({"t": self.time, **self.channels}).to_parquet(
            directory / "timeseries.parquet")
        (directory / "result.json").write_text(json.dumps(
            {"status": self.status, "message": self.message, "units": self.units}))

    def to_csv(self, path) -> None:
        pd.DataFrame({"t": self.time, **self.channels}).to_csv(path, index=False)


class FakeMetrics:
    def __init__(self, result: FakeResult):
        self.result = result

    def to_dict(self) -> dict:
        straight = self.result.config.drive.mode == "straight"
        return {
            "mean_speed_m_s": np.float64(0.1), "mean_speed_bl_s": 0.25,
            "turning_radius_m": None if straight else 0.4, "turning_speed_m_s": 0.05,
            "input_power_w": 0.2, "output_power_w": 0.01, "mechanical_power_w": 0.05,
            "cost_of_transport_j_kg_m": 1.8, "efficiency": 0.05,
            "mechanical_efficiency": 0.2, "strouhal": float("nan"),
            "hinge_sweep_deg": np.array([120.0, 121.0]), "mean_hinge_deg": 88.0,
            "max_fold_deg": 60.0, "steady_from_s": 8.0,
            "status": "ok" if self.result.status == "success" else "failed",
            "message": "fake metrics",
        }


UNITS = {"mean_speed_m_s": "m/s", "mean_speed_bl_s": "BL/s", "input_power_w": "W",
         "cost_of_transport_j_kg_m": "J/(kg m)"}


def fake_check_duration(config: Config) -> None:
    # Mimics foldfin.model.scenario.check_duration: need several stroke periods.
    needed = 4 * config.drive.period
    if config.run.duration < needed:
        raise ValueError(f"run.duration: {config.run.duration!r} s is too short to reach a "
                         f"steady cycle; need at least {needed:g} s")


@pytest.fixture
def fake_backend(monkeypatch):
    """Replace the simulator, the metrics and the duration check; record the calls."""
    calls: dict = {"configs": [], "status": "success"}

    def fake_simulate(config, *, progress=False):
        calls["configs"].append(config)
        calls["progress"] = progress
        fake = FakeResult(config, status=calls["status"],
                          message="step size underflow at t = 3.2 s"
                          if calls["status"] != "success" else "")
        if calls.get("real_result") and RealResult is not None:
            return RealResult(fake.time, fake.channels, status=fake.status,
                              message=fake.message, config=config)
        return fake

    monkeypatch.setattr(common, "simulate", fake_simulate)
    monkeypatch.setattr(common, "analyse", FakeMetrics)
    monkeypatch.setattr(common, "check_duration", fake_check_duration)
    monkeypatch.setattr(common, "metric_units", lambda: dict(UNITS))
    return calls


def invoke(*args: str):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


# --------------------------------------------------------------------------- basics

def test_version():
    result = invoke("--version")
    assert result.exit_code == 0
    assert result.stdout.strip() == f"foldfin {__version__}"


def test_presets_lists_presets_and_fins():
    result = invoke("presets")
    assert result.exit_code == 0
    for name in ("paper", "literal", *FIN_TYPES):
        assert name in result.stdout


def test_help():
    result = invoke("simulate", "--help")
    assert result.exit_code == 0
    for option in ("--preset", "--fin", "--mode", "--frequency", "--duration", "--config",
                   "--set", "--out", "--plot", "--json"):
        assert option in result.stdout


# --------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("args, needles", [
    (["--set", "body.mass=-1"], ["body.mass", "-1"]),
    (["--set", "nosuch.key=1"], ["nosuch.key"]),
    (["--set", "body.nokey=1"], ["body.nokey"]),
    (["--set", "body.mass"], ["body.mass", "KEY=VALUE"]),
    (["--set", "body.mass=abc"], ["body.mass", "abc"]),
    (["--frequency", "0"], ["drive.frequency", "0"]),
    (["--frequency", "-2"], ["drive.frequency", "-2"]),
    (["--frequency", "abc"], ["drive.frequency", "abc"]),
    (["--set", "drive.frequency=nan"], ["drive.frequency", "nan"]),
    (["--set", "drive.frequency=inf"], ["drive.frequency", "inf"]),
    (["--duration", "nan"], ["run.duration", "nan"]),
    (["--duration", "0.5"], ["run.duration", "0.5", "too short"]),
    (["--duration", "-1"], ["run.duration", "-1"]),
    (["--preset", "nope"], ["preset", "nope"]),
    (["--fin", "T9"], ["fin", "T9"]),
    (["--mode", "zigzag"], ["drive.mode", "zigzag"]),
    (["--set", "drive.mode=zigzag"], ["drive.mode", "zigzag"]),
    (["--bogus"], ["--bogus"]),
    (["--json", "--frequency"], ["--frequency"]),
])
def test_bad_input_exits_2_with_one_line(fake_backend, args, needles):
    assert_one_line_error(invoke("simulate", *args), *needles)
    assert fake_backend["configs"] == []  # nothing was simulated


def test_unknown_command_one_line():
    assert_one_line_error(invoke("nosuchcommand"), "nosuchcommand")


def test_malformed_toml(fake_backend, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('preset = "paper\n[body\n')
    assert_one_line_error(invoke("simulate", "--config", str(path)), "bad.toml",
                          "malformed TOML")


@pytest.mark.parametrize("text, needles", [
    ("[body]\nmass = -1\n", ["bad.toml", "body.mass", "-1"]),
    ("[nosuch]\nkey = 1\n", ["bad.toml", "nosuch"]),
    ('fin = "T7"\n', ["bad.toml", "fin", "T7"]),
])
def test_bad_config_file_content(fake_backend, tmp_path, text, needles):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert_one_line_error(invoke("simulate", "--config", str(path)), *needles)


def test_missing_config_file(fake_backend, tmp_path):
    missing = tmp_path / "absent.toml"
    assert_one_line_error(invoke("simulate", "--config", str(missing)), "absent.toml")


def test_out_is_a_file(fake_backend, tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    assert_one_line_error(invoke("simulate", "--out", str(target), "--json"), "--out")
    assert fake_backend["configs"] == []


def test_too_short_with_real_check_duration(monkeypatch):
    from foldfin.model.scenario import check_duration

    monkeypatch.setattr(common, "check_duration", check_duration)
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("must not simulate"))
    assert_one_line_error(invoke("simulate", "--duration", "0.5"), "run.duration")


def test_subprocess_bad_input_no_traceback():
    """The real entry point (sys.exit path) prints one line and exits 2."""
    for args in (["simulate", "--set", "body.mass=-1"], ["simulate", "--bogus"]):
        proc = subprocess.run([sys.executable, "-m", "foldfin.cli", *args],
                              check=False, capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2, proc.stderr
        assert proc.stdout == ""
        assert len(proc.stderr.splitlines()) == 1, proc.stderr
        assert proc.stderr.startswith("error: ")


def test_subprocess_version():
    proc = subprocess.run([sys.executable, "-m", "foldfin.cli", "--version"],
                          check=False, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == f"foldfin {__version__}"


def test_the_command_line_starts_without_the_numeric_stack():
    # `foldfin --version` must start in well under 0.5 s; what would break that is loading
    # numpy, numba or pandas at import (numba alone takes about a second), so the test asks
    # which modules the command line imports rather than timing it on a noisy machine.
    code = ("import sys, foldfin, foldfin.cli; "
            "print(' '.join(m for m in ('numpy', 'numba', 'pandas', 'scipy', 'matplotlib') "
            "if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                          text=True, timeout=120)
    assert proc.stdout.strip() == ""


# --------------------------------------------------------------------------- good path

def test_json_output(fake_backend):
    result = invoke("simulate", "--json", "--duration", "8")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    summary = json.loads(result.stdout)  # the whole of stdout is one JSON object
    assert isinstance(summary, dict)
    for key in REQUIRED_KEYS:
        assert key in summary
    assert summary["preset"] == "paper" and summary["fin"] == "T2"
    assert summary["mode"] == "straight" and summary["frequency_hz"] == 0.75
    assert summary["strouhal"] is None  # NaN becomes null: strict JSON
    assert summary["hinge_sweep_deg"] == [120.0, 121.0]
    assert fake_backend["configs"] == [
        get_config("paper", "T2").with_overrides({"run.duration": 8.0})]


def test_defaults(fake_backend):
    result = invoke("simulate", "--json")
    assert result.exit_code == 0, result.output
    (config,) = fake_backend["configs"]
    assert config == get_config("paper", "T2")
    assert config.drive.mode == "straight" and config.drive.frequency == 0.75
    assert config.run.duration == 20.0


def test_options_map_to_config(fake_backend):
    result = invoke("simulate", "--json", "--preset", "literal", "--fin", "T4", "--mode",
                    "turn-left", "--frequency", "1.25", "--duration", "12",
                    "--set", "body.mass=1.1", "--set", "drive.frequency=1.25",
                    "--set", "solver.method=rk4")
    assert result.exit_code == 0, result.output  # a --set agreeing with its flag is allowed
    (config,) = fake_backend["configs"]
    assert config == get_config("literal", "T4").with_overrides({
        "drive.mode": "turn-left", "drive.frequency": 1.25, "run.duration": 12.0,
        "body.mass": 1.1, "solver.method": "rk4"})
    summary = json.loads(result.stdout)
    assert summary["fin"] == "T4" and summary["preset"] == "literal"
    assert summary["mode"] == "turn-left" and summary["frequency_hz"] == 1.25
    assert summary["turning_radius_m"] == 0.4


def test_config_file_precedence(fake_backend, tmp_path):
    path = tmp_path / "base.toml"
    path.write_text('preset = "literal"\nfin = "T3"\n[drive]\nfrequency = 1.0\n'
                    '[run]\nduration = 9.0\n[body]\nmass = 1.2\n')
    # The file alone: its preset, fin and fields; the CLI defaults do not clobber them.
    assert invoke("simulate", "--json", "--config", str(path)).exit_code == 0
    # Explicit options override the file; --set comes last.
    assert invoke("simulate", "--json", "--config", str(path), "--fin", "T1",
                  "--frequency", "0.5", "--set", "body.mass=1.3").exit_code == 0
    first, second = fake_backend["configs"]
    assert first == get_config("literal", "T3").with_overrides(
        {"drive.frequency": 1.0, "run.duration": 9.0, "body.mass": 1.2})
    assert second == get_config("literal", "T1").with_overrides(
        {"drive.frequency": 0.5, "run.duration": 9.0, "body.mass": 1.3})


def test_out_writes_files_and_config_round_trips(fake_backend, tmp_path):
    out = tmp_path / "run1" / "nested"
    result = invoke("simulate", "--json", "--fin", "T3", "--mode", "turn-right",
                    "--set", "body.mass=1.05", "--out", str(out))
    assert result.exit_code == 0, result.output
    for name in ("timeseries.parquet", "result.json", "timeseries.csv", "summary.json",
                 "config.toml"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    (used,) = fake_backend["configs"]
    assert load_toml(out / "config.toml") == used
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads(result.stdout)
    assert len(pd.read_csv(out / "timeseries.csv")) == 201
    assert not (out / "run.png").exists()

    # The written config.toml reproduces the run through --config.
    again = invoke("simulate", "--json", "--config", str(out / "config.toml"))
    assert again.exit_code == 0, again.output
    assert fake_backend["configs"][1] == used
    assert json.loads(again.stdout)["fin"] == "T3"


def test_plot_into_out(fake_backend, tmp_path):
    result = invoke("simulate", "--json", "--plot", "--out", str(tmp_path / "o"))
    assert result.exit_code == 0, result.output
    png = tmp_path / "o" / "run.png"
    assert png.stat().st_size > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_into_cwd(fake_backend, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke("simulate", "--json", "--plot")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.png").stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.png"]


def test_table_output(fake_backend, tmp_path):
    result = invoke("simulate", "--duration", "8", "--out", str(tmp_path / "o"))
    assert result.exit_code == 0, result.output
    assert "mean_speed_m_s" in result.stdout and "m/s" in result.stdout
    assert "J/(kg m)" in result.stdout
    assert "config.toml" in result.stdout  # lists what it wrote
    assert "{" not in result.stdout


def test_failed_run_writes_outputs_and_exits_1(fake_backend, tmp_path):
    fake_backend["status"] = "failed"
    out = tmp_path / "o"
    result = invoke("simulate", "--json", "--out", str(out), "--plot")
    assert result.exit_code == 1, result.output
    summary = json.loads(result.stdout)
    assert summary["status"] == "failed"
    assert "failed" in result.stderr and "step size underflow" in result.stderr
    assert len(result.stderr.splitlines()) == 1
    for name in ("timeseries.parquet", "result.json", "timeseries.csv", "summary.json",
                 "config.toml", "run.png"):
        assert (out / name).is_file(), name


def test_failed_run_table_mode(fake_backend):
    fake_backend["status"] = "failed"
    result = invoke("simulate")
    assert result.exit_code == 1
    assert "failed" in result.stdout  # status row of the table
    assert "step size underflow" in result.stderr


def test_failed_run_when_analyse_raises(fake_backend, monkeypatch):
    fake_backend["status"] = "failed"

    def broken(result):
        raise ValueError("no steady cycle")

    monkeypatch.setattr(common, "analyse", broken)
    result = invoke("simulate", "--json")
    assert result.exit_code == 1
    assert json.loads(result.stdout)["status"] == "failed"


def test_progress_only_without_json(fake_backend):
    assert invoke("simulate").exit_code == 0
    assert invoke("simulate", "--json").exit_code == 0
    assert len(fake_backend["configs"]) == 2


def test_real_result_and_metrics(fake_backend, tmp_path, monkeypatch):
    """The real Result and analyse behind the CLI (synthetic channels, no physics)."""
    if RealResult is None:
        pytest.skip("foldfin.result not available")
    metrics = pytest.importorskip("foldfin.metrics.performance")
    monkeypatch.setattr(common, "analyse", metrics.analyse)
    monkeypatch.setattr(common, "metric_units", lambda: dict(metrics.METRIC_UNITS))
    fake_backend["real_result"] = True
    out = tmp_path / "o"
    result = invoke("simulate", "--json", "--out", str(out), "--plot")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    for key in REQUIRED_KEYS:
        assert key in summary
    assert RealResult.load(out).config == fake_backend["configs"][0]
    assert (out / "run.png").stat().st_size > 1000
    table = invoke("simulate")
    assert table.exit_code == 0, table.output
    assert "mean_speed_m_s" in table.stdout and "J/(kg m)" in table.stdout


def test_not_steady_warns(fake_backend, monkeypatch):
    class NotSteady(FakeMetrics):
        def to_dict(self):
            return {**super().to_dict(), "status": "not-steady", "message": "never settled"}

    monkeypatch.setattr(common, "analyse", NotSteady)
    result = invoke("simulate", "--json")
    assert result.exit_code == 0
    assert json.loads(result.stdout)["status"] == "not-steady"
    assert result.stderr.startswith("warning: metrics not-steady: never settled")


# --------------------------------------------------------------------------- helpers

def test_jsonable():
    data = jsonable({"a": np.float32(1.5), "b": np.int64(3), "c": math.inf,
                         "d": [np.nan, 1.0], "e": np.array([[1, 2]]), "f": None,
                         "g": np.bool_(True), "h": Path("x")})
    assert data == {"a": 1.5, "b": 3, "c": None, "d": [None, 1.0], "e": [[1, 2]],
                    "f": None, "g": True, "h": "x"}
    json.dumps(data, allow_nan=False)


def test_plot_run_returns_figure_without_path(tmp_path):
    from matplotlib.figure import Figure

    from foldfin.views.plots import plot_run

    fig = plot_run(FakeResult(get_config("paper", "T2")), mean_speed=0.1)
    assert isinstance(fig, Figure)
    assert len(fig.axes) == 4
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("(a)") and titles[3].startswith("(d)")
    assert "T2" in fig._suptitle.get_text() and "0.75 Hz" in fig._suptitle.get_text()
    assert "0.100 m/s" in fig._suptitle.get_text()
    assert fig.axes[3].get_aspect() == 1.0
    assert len(fig.axes[2].get_lines()) == 4 and len(fig.axes[1].get_lines()) == 2
    import matplotlib.pyplot as plt

    plt.close(fig)
