"""Sizes and numbers the code never bounded: a run refused, with its figure, before it
allocates anything (``model.scenario.check_run``), and int fields that must fit the compiled
code's 64-bit integers (``config.params``); through the library, a sweep's definition, the
command line and ``foldfin reproduce``.

No refusal here is asserted by timing: each test either sets the memory limit
(``FOLDFIN_MAX_RUN_MEMORY``) so that the outcome does not depend on the machine, or asks for
a size far beyond the default limit's cap (8 GiB on every machine), and replaces what would
allocate (the sample times, the break times, the integration) with a function that fails the
test if it is called.
"""

from __future__ import annotations

import subprocess
import sys
import tracemalloc

import numpy as np
import pytest
from refusals import assert_refused as assert_one_line
from studies_app import invoke as invoke_studies
from typer.testing import CliRunner

from foldfin import cli, simulation
from foldfin.config.params import INT64_MAX, Config
from foldfin.config.presets import FIN_TYPES, PRESETS, get_config
from foldfin.model import scenario
from foldfin.studies import QUICK, check_plan, planned_configs, reproduction
from foldfin.studies import run as study_run
from foldfin.sweep import Sweep

HUGE = [
    ({"run.sample_rate": 1e9}, ["run.sample_rate", "TiB"]),
    ({"run.duration": 1e9}, ["run.duration", "TiB"]),
    ({"drive.frequency": 1e9}, ["drive.frequency", "break times", "TiB"]),
    ({"run.duration": 1e300, "run.sample_rate": 1e300}, ["run.duration", "inf"]),
]
"""Overrides whose run needs terabytes or more (far above the 8 GiB cap of the default
limit, on any machine), and what the refusal must name."""


@pytest.fixture
def no_allocation(monkeypatch):
    """Everything of ``simulate`` that allocates per sample or per cycle fails the test."""
    def forbidden(*_args, **_kwargs):
        pytest.fail("allocated before the size check refused the run")

    for name in ("sample_times", "break_times", "_run_compiled", "_run_reference"):
        monkeypatch.setattr(simulation, name, forbidden)


def need(config: Config) -> int:
    """Bytes that the check estimates for ``config``."""
    samples, breaks = scenario.run_memory(config)
    return int(samples + breaks)


# --------------------------------------------------------------------------- the library

@pytest.mark.parametrize("overrides, needles", HUGE)
@pytest.mark.parametrize("engine", ["compiled", "reference"])
def test_simulate_refuses_a_huge_run_before_allocating(no_allocation, overrides, needles,
                                                       engine):
    config = get_config("paper", "T2").with_overrides(overrides)
    with pytest.raises(ValueError) as info:
        simulation.simulate(config, engine_name=engine)
    message = str(info.value)
    assert message.startswith("run: would need ") and "\n" not in message
    for needle in needles:
        assert needle in message, message


def test_the_configured_limit_decides_exactly(monkeypatch, no_allocation):
    config = get_config("paper", "T2")
    monkeypatch.setenv(scenario.MEMORY_ENV, str(need(config)))
    scenario.check_run(config)  # exactly at the limit: allowed
    monkeypatch.setenv(scenario.MEMORY_ENV, str(need(config) - 1))
    with pytest.raises(ValueError, match=r"^run: would need 3\.2\d MiB of output for 4e\+03 "
                                         r"samples .* FOLDFIN_MAX_RUN_MEMORY"):
        simulation.simulate(config)
    with pytest.raises(ValueError, match="would need"):
        scenario.check_run(config, max_bytes=need(config) - 1)  # the parameter, too
    scenario.check_run(config, max_bytes=need(config))


def test_a_break_time_count_is_refused_before_it_is_built(monkeypatch):
    # 1e7 Hz over 20 s: 2e8 stroke cycles, about 18 GiB of break times, with few samples.
    config = get_config("paper", "T2").with_overrides({"drive.frequency": 1e7,
                                                       "run.sample_rate": 1.0})
    monkeypatch.setattr(scenario, "break_times", lambda *_: pytest.fail("built"))
    with pytest.raises(ValueError, match="break times of 2e\\+08 stroke cycles .* lower "
                                         "drive.frequency or run.duration"):
        scenario.check_run(config, max_bytes=8 * 2**30)


def test_too_short_still_comes_first():
    config = get_config("paper", "T2").with_overrides({"run.duration": 1.0,
                                                       "run.sample_rate": 1e12})
    with pytest.raises(ValueError, match="too short to reach a steady cycle"):
        scenario.check_run(config)


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("fin", FIN_TYPES)
def test_every_preset_default_run_passes(preset, fin):
    config = get_config(preset, fin)
    scenario.check_run(config)  # the machine's own limit
    # ... and a hundredth of the cap: the default runs are nowhere near any limit.
    scenario.check_run(config, max_bytes=scenario.DEFAULT_MEMORY_CAP // 100)


def test_default_limit_is_half_the_machine_at_most_8_gib(monkeypatch):
    monkeypatch.delenv(scenario.MEMORY_ENV, raising=False)
    monkeypatch.setattr(scenario, "physical_memory", lambda: 6 * 2**30)
    assert scenario.memory_limit() == 3 * 2**30
    monkeypatch.setattr(scenario, "physical_memory", lambda: 512 * 2**30)
    assert scenario.memory_limit() == 8 * 2**30
    monkeypatch.setattr(scenario, "physical_memory", lambda: None)
    assert scenario.memory_limit() == 8 * 2**30


@pytest.mark.parametrize("text, expected", [
    ("1000", 1000), ("500MB", 500 * 10**6), ("8GiB", 8 * 2**30), ("2.5 gb", 25 * 10**8),
    ("1e3kb", 10**6), (" 64 KiB ", 65536)])
def test_parse_size(text, expected):
    assert scenario.parse_size(text) == expected


@pytest.mark.parametrize("text", ["x", "0", "-5GB", "5 parsecs", "0.1"])
def test_a_bad_limit_names_the_variable(monkeypatch, text):
    monkeypatch.setenv(scenario.MEMORY_ENV, text)
    with pytest.raises(ValueError, match=f"^{scenario.MEMORY_ENV}: expected a size"):
        scenario.check_run(get_config("paper", "T2"))


def test_the_estimate_bounds_what_simulate_allocates():
    # tracemalloc sees every numpy allocation of simulate (not numba's, which the estimate
    # also counts: the integrator's series of a chunk). 4e4 samples make the per-sample arrays
    # dominate the fixed overhead (about 1 MB of small objects), so the estimate holding
    # over the peak says no per-sample array is missing from FLOATS_PER_SAMPLE.
    config = get_config("paper", "T2").with_overrides({"run.duration": 8.0,
                                                       "run.sample_rate": 5000.0})
    simulation.simulate(config.with_overrides({"run.duration": 6.0}))  # warm: compile, caches
    tracemalloc.start()
    try:
        result = simulation.simulate(config)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert result.status == "success"
    samples, _ = scenario.run_memory(config)
    assert result.time.size == scenario.sample_count(config) == 40001
    assert peak <= samples, (peak, samples)
    # ... and is no gross overestimate. tracemalloc cannot see the integrator's chunk series
    # (numba's allocator), 23 of the 105 values per sample, so at most 82/105 = 0.78 of the
    # estimate can show (0.79 measured: the fixed overhead); half leaves room for numpy or
    # Python to allocate a little differently, and still fails an estimate twice too large.
    assert peak >= 0.5 * samples, (peak, samples)


# --------------------------------------------------------------------------- int fields

@pytest.mark.parametrize("value", [2**63, 10**20, 1e20])
def test_an_int_field_must_fit_int64(value):
    with pytest.raises(ValueError, match=f"^solver.max_steps: must be at most {INT64_MAX} "):
        Config().with_overrides({"solver.max_steps": value})


def test_int64_max_itself_is_accepted():
    assert Config().with_overrides({"solver.max_steps": INT64_MAX}).solver.max_steps == INT64_MAX


def test_quadrature_points_keep_their_bounds():
    with pytest.raises(ValueError, match="quadrature_points"):
        Config().with_overrides({"fin_hydro.quadrature_points": 10**20})


# --------------------------------------------------------------------------- the sweep

def test_a_sweep_point_too_large_is_refused_at_definition():
    with pytest.raises(ValueError, match=r"point 1 .*run: would need .* TiB of output"):
        Sweep(points=[{"run.sample_rate": 200.0}, {"run.sample_rate": 1e9}], preset="paper",
              fin="T2")


# --------------------------------------------------------------------------- the command line

def simulate_cli(*args: str):
    return CliRunner().invoke(cli.app, ["simulate", *args], prog_name="foldfin")


@pytest.mark.parametrize("item, needles", [
    ("run.sample_rate=1e9", ["run.sample_rate", "TiB"]),
    ("run.duration=1e9", ["run.duration", "TiB"]),
    ("drive.frequency=1e9", ["drive.frequency", "TiB"]),
    ("solver.max_steps=100000000000000000000", ["solver.max_steps", str(INT64_MAX)]),
])
def test_cli_set_refuses(tmp_path, no_allocation, item, needles):
    out = tmp_path / "out"
    assert_one_line(simulate_cli("--set", item, "--out", str(out)), *needles)
    assert not out.exists()


def test_cli_toml_refuses_a_20_digit_max_steps(tmp_path, no_allocation):
    path = tmp_path / "c.toml"
    path.write_text("[solver]\nmax_steps = 100000000000000000000\n", encoding="utf-8")
    out = tmp_path / "out"
    assert_one_line(simulate_cli("--config", str(path), "--out", str(out)),
                    "solver.max_steps", str(INT64_MAX))
    assert not out.exists()


def test_cli_respects_the_configured_limit(tmp_path, monkeypatch, no_allocation):
    monkeypatch.setenv(scenario.MEMORY_ENV, "1MB")
    out = tmp_path / "out"
    assert_one_line(simulate_cli("--out", str(out)), "would need", "the limit is 977 KiB",
                    scenario.MEMORY_ENV)
    assert not out.exists()


@pytest.mark.parametrize("grid, needles", [
    ('"run.sample_rate" = [200.0, 1e9]', ["grid point 1", "run: would need", "TiB"]),
    ('"solver.max_steps" = [100, 100000000000000000000]', ["solver.max_steps",
                                                          str(INT64_MAX)]),
])
def test_cli_sweep_refuses_at_definition(tmp_path, no_allocation, grid, needles):
    path = tmp_path / "s.toml"
    path.write_text(f'preset = "paper"\nfin = "T2"\n[grid]\n{grid}\n', encoding="utf-8")
    out = tmp_path / "out"
    result = CliRunner().invoke(cli.app, ["sweep", str(path), "--out", str(out)],
                                prog_name="foldfin")
    assert_one_line(result, *needles)
    assert not out.exists()


# --------------------------------------------------------------------------- reproduce

@pytest.fixture
def no_study(monkeypatch):
    monkeypatch.setattr(reproduction, "run_study", lambda *a, **k: pytest.fail("ran"))
    monkeypatch.setattr(study_run, "run_sweep", lambda *a, **k: pytest.fail("ran"))


@pytest.mark.parametrize("quick", [["--quick"], []])
def test_reproduce_refuses_a_huge_duration(tmp_path, no_study, quick):
    out = tmp_path / "o"
    line = assert_one_line(invoke_studies("reproduce", *quick, "--out", str(out),
                                          "--duration", "1e9"),
                           "run: would need", "TiB", "run.duration")
    assert "1000000000.0 s" in line
    assert not out.exists()


# slow: the cheaper twins are test_reproduce_refuses_a_huge_duration above (the same refusal
# in-process, failing if any run starts) and tests/cli/test_bad_corpus.py's default subprocess
# case (the ``python -m foldfin.cli`` path: entry point, real streams, exit 2); this one pays
# the studies' imports in a fresh process
@pytest.mark.slow
def test_reproduce_entry_point_refuses_a_huge_duration(tmp_path):
    # The real entry point (sys.exit path), where --duration 1e9 once failed in pandas.
    out = tmp_path / "o"
    proc = subprocess.run([sys.executable, "-m", "foldfin.cli", "reproduce", "--duration",
                           "1e9", "--out", str(out)],
                          check=False, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: run: would need "), proc.stderr
    assert proc.stdout == "" and not out.exists()


def test_reproduce_refuses_a_retry_too_large(tmp_path, monkeypatch, no_study):
    # A limit that holds every run of the plan but not their retries at twice the duration.
    limit = max(need(config) for what, config in planned_configs(QUICK, "paper") if not what)
    monkeypatch.setenv(scenario.MEMORY_ENV, str(limit))
    out = tmp_path / "o"
    assert_one_line(invoke_studies("reproduce", "--quick", "--out", str(out)),
                    "as retried if unsettled (2 x 20 s)", "run: would need")
    assert not out.exists()


def test_run_study_checks_every_run_before_any(monkeypatch):
    monkeypatch.setattr(study_run, "run_sweep", lambda *a, **k: pytest.fail("ran"))
    with pytest.raises(ValueError, match="run: would need"):
        study_run.run_study(QUICK, "paper", duration=1e9)
    check_plan(QUICK, "paper")  # the default plan passes


def test_planned_configs_cover_runs_and_retries():
    pairs = planned_configs(QUICK, "paper", 30.0)
    firsts = [c for what, c in pairs if not what]
    retries = [c for what, c in pairs if what]
    assert len(firsts) == len(retries) == 17  # 15 of the paper, 2 bending-panel points
    assert {c.run.duration for c in firsts} == {30.0}
    assert {c.run.duration for c in retries} == {30.0 * study_run.RETRY_FACTOR}
    assert np.all([a.drive == b.drive for a, b in zip(firsts, retries)])
