"""The steps a fixed step implies (``run.duration / solver.dt``) are bounded before a run
starts (``model.scenario.check_steps``, part of ``check_size`` and ``check_run``): beyond
``solver.max_steps`` the run would fail unfinished, beyond ``MAX_FIXED_STEPS`` it would not
finish in hours. And the memory limit beside it (``FOLDFIN_MAX_RUN_MEMORY``) is a finite size."""

import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli, simulation
from foldfin.cli import common
from foldfin.config.params import FIXED_STEP_METHODS, Config
from foldfin.config.presets import get_config
from foldfin.integrators import TABLEAUS
from foldfin.model import scenario


def rk4(**values: float) -> Config:
    return get_config("paper", "T2").with_overrides({"solver.method": "rk4", **values})


def test_the_fixed_step_methods_are_the_integrators_fixed_step_tableaus():
    for method in ("dopri5", "rk4"):
        assert TABLEAUS[method].adaptive == (method not in FIXED_STEP_METHODS)
        assert Config().with_overrides({"solver.method": method}).solver.fixed_step \
            == (method in FIXED_STEP_METHODS)


def test_the_count_is_duration_over_dt_and_none_for_an_adaptive_method():
    assert scenario.fixed_step_count(rk4(**{"solver.dt": 0.25, "run.duration": 10.0})) == 40
    assert scenario.fixed_step_count(rk4(**{"solver.dt": 0.3, "run.duration": 10.0})) == 34
    assert scenario.fixed_step_count(get_config("paper", "T2")) == 0.0
    assert scenario.fixed_step_count(rk4(**{"solver.dt": 1e-320})) == float("inf")


def test_the_step_budget_decides_exactly():
    config = rk4(**{"solver.dt": 1e-3, "run.duration": 20.0, "solver.max_steps": 20_000})
    scenario.check_run(config)  # 20000 steps, a budget of 20000: allowed
    with pytest.raises(ValueError, match=r"^solver\.dt: a fixed step of 0\.001 s over "
                       r"run\.duration 20\.0 s is 2e\+04 steps, more than solver\.max_steps "
                       r"= 19999; raise solver\.dt or solver\.max_steps"):
        scenario.check_run(config.with_overrides({"solver.max_steps": 19_999}))


@pytest.mark.parametrize("dt", [1e-9, 1e-300, 5e-324])
def test_a_step_that_never_ends_is_refused_whatever_the_budget(dt):
    config = rk4(**{"solver.dt": dt, "solver.max_steps": 2**63 - 1})
    with pytest.raises(ValueError, match=r"^solver\.dt: .* more than 1e\+09, the most a "
                                         r"fixed-step run may take; raise solver\.dt, or"):
        scenario.check_size(config)


def test_an_adaptive_run_is_not_bounded_by_dt():
    scenario.check_run(get_config("paper", "T2").with_overrides({"solver.dt": 1e-300}))


def test_simulate_refuses_before_it_integrates(monkeypatch):
    def forbidden(*_args, **_kwargs):
        pytest.fail("integrated before the step check refused the run")

    for name in ("sample_times", "break_times", "_run_compiled", "_run_reference"):
        monkeypatch.setattr(simulation, name, forbidden)
    with pytest.raises(ValueError, match=r"^solver\.dt: "):
        simulation.simulate(rk4(**{"solver.dt": 1e-9}))


def test_the_presets_fixed_step_runs_pass():
    # the default step over the default duration: 4e4 steps, far inside both bounds
    assert scenario.fixed_step_count(rk4()) == 40_000
    scenario.check_run(rk4())


def test_the_command_refuses_a_step_that_never_ends(tmp_path, monkeypatch):
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("simulated"))
    result = CliRunner().invoke(cli.app, ["simulate", "--set", "solver.method=rk4", "--set",
                                          "solver.dt=1e-9", "--out", str(tmp_path / "o")],
                                prog_name="foldfin")
    assert_refused(result, "solver.dt: a fixed step of 1e-09 s over run.duration 20.0 s is "
                   "2e+10 steps, more than solver.max_steps = 5000000", where=tmp_path)


@pytest.mark.parametrize("text", ["1e400", "9" * 400 + "GB", "1e400 KiB"])
def test_a_memory_limit_no_float_holds_is_refused_by_the_variables_name(text):
    # float("1e400") is inf: int(inf) would raise OverflowError
    with pytest.raises(ValueError, match=r"^FOLDFIN_MAX_RUN_MEMORY: expected a size in bytes "):
        scenario.parse_size(text)
    assert scenario.parse_size("8GiB") == 8 * 2**30
