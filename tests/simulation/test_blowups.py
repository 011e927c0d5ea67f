"""Runs that blow up end early: within seconds, as ``failed``, with a message that names the
time, the channel, the value and the likely cause; a valid run is untouched.

Each ends in at most about 2 s once compiled (measured 0.3 s, 0.8 s, 0.07 s, 2.0 s, 1.7 s).
The bound, 10 s, is a wall-clock figure and is measured by
``benchmarks/bench_blowups.py`` (not asserted here: a loaded machine would fail it for no
fault of the code). What is asserted is deterministic and is what keeps a blow-up short: the
guard that stops it, and the step attempts it spent, at most one stroke cycle's budget
(``solver.max_steps_per_cycle``), some seconds on any machine. Every guard but the wall
clock is deterministic, so the same point fails the same way on any machine.
"""

import dataclasses
import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from foldfin.cli import app
from foldfin.config.params import Solver
from foldfin.config.presets import get_config
from foldfin.simulation import simulate, state_bounds, step_floor
from foldfin.sweep import Sweep, run_sweep

BLOWUPS = {
    # name: (overrides of the paper preset, channel named, guard field named, cause words)
    "torque_1e6": ({"drive.mean_amplitude": 1e6}, "theta_L_dot", "solver.max_rate",
                   "diverged"),
    "mass_1e-9_no_added_mass": ({"body.mass": 1e-9, "body_hydro.added_mass_x": 0.0,
                                 "body_hydro.added_mass_y": 0.0}, "gamma_R1",
                                "solver.max_steps_per_cycle", "stiff"),
    "mass_1e-9_no_added_mass_of_body_or_fins": (
        {"body.mass": 1e-9, "body_hydro.added_mass_x": 0.0, "body_hydro.added_mass_y": 0.0,
         "body_hydro.added_inertia_z": 0.0, "fin_hydro.inertia_coefficient": 0.0},
        "theta_R_dot", "solver.max_steps_per_cycle", "stiff"),
    "joint_stiffness_1e9": ({"joint.k_soft": 1e9}, "gamma_R1_dot", "solver.min_step_per_period",
                            "stiff"),
}


@pytest.fixture(scope="module")
def warm():
    """One short valid run, so that the timed runs below do not pay numba's loading."""
    config = get_config("paper", "T2")
    result = simulate(config.with_overrides({"run.duration": 4 * config.drive.period}))
    assert result.ok, result.message


# slow: the second 1e-9 kg body stops on the same guard (solver.max_steps_per_cycle, its whole
# 200,000 attempts) with the same cause as the first, which runs by default
SLOW_BLOWUPS = {"mass_1e-9_no_added_mass_of_body_or_fins"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_BLOWUPS
                                  else n for n in sorted(BLOWUPS)])
def test_a_blowup_fails_within_seconds_naming_time_channel_value_cause(warm, name):
    overrides, channel, field, cause = BLOWUPS[name]
    config = get_config("paper", "T2").with_overrides(overrides)
    result = simulate(config)
    assert result.status == "failed"
    message = result.message
    assert re.search(r"t = [0-9.e+-]+ s", message), message     # the time
    assert channel in message, message                         # the channel
    assert re.search(rf"{channel} = -?[0-9.e+-]+", message), message  # its value
    assert field in message, message                           # the guard that stopped it
    assert cause in message and "?" in message, message        # the likely cause
    # stopped within the first stroke cycle's budget of step attempts, not at the end of
    # the run's whole budget (max_steps = 25 x this)
    attempts = result.stats["n_steps"] + result.stats["n_rejected"]
    assert attempts <= config.solver.max_steps_per_cycle, attempts
    assert result.time[-1] < 0.5 * config.run.duration


def test_the_bound_message_reads_as_the_issue_asks(warm):
    result = simulate(get_config("paper", "T2").with_overrides({"drive.mean_amplitude": 1e6}))
    assert re.fullmatch(
        r"theta_L_dot = -?1e\+04 rad/s exceeds solver\.max_rate = 10000 rad/s at t = "
        r"[0-9.e-]+ s: the run diverged \(a torque, mass or stiffness far from the robot's\?\)",
        result.message), result.message


def test_cli_simulate_of_a_blowup_exits_1_in_one_line():
    # in process (the `python -m foldfin.cli` path is proven by tests/cli): the command's own
    # exit status, its stderr apart from stdout; an uncaught error would be the runner's
    # exception instead of the command's SystemExit
    out = CliRunner().invoke(app, ["simulate", "--set", "drive.mean_amplitude=1e6", "--json"],
                             prog_name="foldfin")
    assert out.exit_code == 1, out.stderr
    assert isinstance(out.exception, SystemExit), out.exception
    assert "Traceback" not in out.stderr
    assert "failed" in out.stderr and "theta_L_dot = " in out.stderr, out.stderr
    assert "solver.max_rate" in out.stderr and "diverged" in out.stderr, out.stderr


def test_a_sweep_records_a_blowup_as_failed_and_goes_on():
    sweep = Sweep(grid={"drive.mean_amplitude": [0.0156, 1e6, 0.02]},
                  fixed={"run.duration": 6.0, "drive.frequency": 1.5})
    out = run_sweep(sweep, None, workers=1, progress=False)
    table = out.table.sort_values("drive.mean_amplitude").reset_index(drop=True)
    assert table["status"].tolist() == ["ok", "ok", "failed"]
    assert "exceeds solver.max_rate" in table["message"].iloc[2]
    assert np.isnan(table["mean_speed_m_s"].iloc[2]) and out.n_failed == 1


@pytest.mark.parametrize("field", ["max_speed", "max_rate", "max_angle",
                                   "min_step_per_period", "max_steps_per_cycle",
                                   "max_wall_time"])
def test_guard_fields_are_validated(field):
    with pytest.raises(ValueError, match=rf"solver\.{field}: must be"):
        Solver(**{field: -1 if field == "max_steps_per_cycle" else -1.0})
    with pytest.raises(ValueError, match=rf"solver\.{field}"):
        get_config().with_overrides({f"solver.{field}": float("nan")})
    if field != "max_wall_time":
        with pytest.raises(ValueError, match=rf"solver\.{field}: must be > 0"):
            get_config().with_overrides({f"solver.{field}": 0})
    assert Solver(max_wall_time=0.0).max_wall_time == 0.0  # 0: no wall-clock limit


def test_state_bounds_and_step_floor_follow_the_fields():
    config = get_config().with_overrides({"solver.max_speed": 2.0, "solver.max_rate": 3.0,
                                          "solver.max_angle": 4.0})
    y_max, field = state_bounds(config)
    from foldfin.model.layout import STATE_INDEX
    assert y_max[STATE_INDEX["v_x"]] == y_max[STATE_INDEX["v_y"]] == 2.0
    assert {y_max[STATE_INDEX[n]] for n in ("omega_z", "theta_L_dot", "gamma_R2_dot")} == {3.0}
    assert y_max[STATE_INDEX["gamma_L1"]] == 4.0 and field[STATE_INDEX["gamma_L1"]] == "max_angle"
    assert np.isinf(y_max[STATE_INDEX["X"]]) and np.isinf(y_max[STATE_INDEX["theta_L"]])
    assert step_floor(config) == pytest.approx(1e-9 / 0.75, rel=1e-15)
    assert step_floor(config.with_overrides({"solver.min_step": 1e-3})) == 1e-3


def test_bounds_just_above_a_valid_run_leave_every_bit(warm):
    # the guards only end a run: tightened to just above what the paper run reaches, they
    # leave its every sample and solver statistic as without them
    config = get_config("paper", "T2").with_overrides({"run.duration": 6.0})
    base = simulate(config)
    assert base.ok
    tight = simulate(config.with_overrides({
        "solver.max_speed": 0.3, "solver.max_rate": 40.0, "solver.max_angle": 2.0,
        "solver.max_steps_per_cycle": 2000, "solver.min_step_per_period": 1e-6,
        "solver.max_wall_time": 600.0}))
    assert tight.ok, tight.message
    assert {k: base.stats[k] for k in ("n_steps", "n_rejected", "n_rhs")} == \
        {k: tight.stats[k] for k in ("n_steps", "n_rejected", "n_rhs")}
    for name in base.names:
        assert base[name].tobytes() == tight[name].tobytes(), name
    # a bound below what it reaches ends it, naming the bound
    low = simulate(config.with_overrides({"solver.max_speed": 0.1}))
    assert low.status == "failed" and "exceeds solver.max_speed = 0.1 m/s" in low.message


def test_the_wall_clock_guard_ends_a_run_between_pieces(warm):
    config = get_config("paper", "T2").with_overrides({"run.duration": 8.0,
                                                       "solver.max_wall_time": 1e-9})
    result = simulate(config)
    assert result.status == "failed"
    assert "solver.max_wall_time = 1e-09 s" in result.message and "t = 1.33333 s" in \
        result.message, result.message
    assert config.drive.period - 0.01 < result.time[-1] <= config.drive.period  # one piece


def test_the_guard_fields_round_trip_through_a_config_file(tmp_path):
    from foldfin.config.files import dump_toml, load_toml

    config = get_config().with_overrides({"solver.max_rate": 123.0,
                                          "solver.max_steps_per_cycle": 5000})
    path = tmp_path / "c.toml"
    dump_toml(config, path)
    again = load_toml(path)
    assert dataclasses.asdict(again.solver) == dataclasses.asdict(config.solver)
    assert json.dumps(again.to_dict()["solver"])


def test_the_reference_engine_checks_the_same_bounds():
    # the numpy reference on solve_ivp checks the bounds on the samples of each segment
    # between breaks: at 16 Hz (four strokes in 0.25 s) its first segment ends the run
    config = get_config("paper", "T2").with_overrides({"drive.frequency": 16.0,
                                                       "run.duration": 0.25,
                                                       "solver.max_speed": 1e-4})
    result = simulate(config, engine_name="reference")
    assert result.status == "failed", result.message
    assert re.match(r"v_[xy] = -?[0-9.e+-]+ m/s exceeds solver\.max_speed = 0\.0001 m/s at "
                    r"t = ", result.message), result.message
    assert np.all(np.isfinite(result["v_x"])) and result.time[-1] < 0.25
