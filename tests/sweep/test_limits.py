"""Issue 8, class 7 (huge grids) and the store held by another sweep (class 10).

A grid's count is the product of its lengths, known before any point is built: past the
hard limit (``max_points``, ``foldfin sweep --max-points``) it is refused at once, without
the minutes and gigabytes that building 100 million points would take. ``foldfin sweep``
also refuses a sweep estimated (``estimate_hours``) to run longer than ``--max-hours``,
unless ``--yes``. Each refusal is one line, exit 2, before anything is written.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import tracemalloc

import pytest
from refusals import assert_refused
from sweep_app import SMALL, invoke, write

from foldfin.cli import sweep as cli_sweep
from foldfin.sweep import spec
from foldfin.sweep.run import SECONDS_PER_SIMULATED_SECOND, estimate_hours
from foldfin.sweep.spec import MAX_POINTS, Sweep
from foldfin.sweep.store import SweepStore

HUGE = {"drive.frequency": [1.0 + i * 1e-4 for i in range(10_000)],
        "body.mass": [1.0 + i * 1e-5 for i in range(10_000)]}  # 100 million points

# --------------------------------------------------------------------------- the point limit

def test_a_grid_of_100_million_points_is_refused_before_any_point_is_built(monkeypatch):
    built = []
    real = spec._base_config
    monkeypatch.setattr(spec, "_base_config", lambda *a: built.append(a) or real(*a))
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=r"10000 x 10000 = 100,000,000 points, more than "
                                             r"the limit of 100,000"):
            Sweep(grid=HUGE)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # refused from the lists' lengths: no configuration built, not even to check one value
    # (the 10^8 points would take about 7 hours at 0.25 ms each)
    assert built == []
    # the two 10 000-value lists themselves are ~1 MB; a built point list would be > 10 GB
    assert peak < 50e6, peak


def test_the_limit_is_configurable():
    grid = {"fin": ["T1", "T2"], "drive.frequency": [1.0, 1.5, 2.0]}
    with pytest.raises(ValueError, match=r"2 x 3 = 6 points, more than the limit of 5"):
        Sweep(grid=grid, fixed={"run.duration": 6.0}, max_points=5)
    assert len(Sweep(grid=grid, fixed={"run.duration": 6.0}, max_points=6)) == 6
    points = [{"drive.frequency": f} for f in (1.0, 1.5, 2.0)]
    with pytest.raises(ValueError, match=r"points: 3 points, more than the limit of 2"):
        Sweep(points=points, fixed={"run.duration": 6.0}, max_points=2)


def test_the_cli_default_is_the_library_limit():
    # restated in cli.sweep so that `foldfin --version` imports no numpy
    assert cli_sweep.MAX_POINTS == MAX_POINTS == spec.MAX_POINTS


def test_foldfin_sweep_refuses_a_huge_grid_at_once(tmp_path):
    lines = ["[grid]", f"drive.frequency = {HUGE['drive.frequency']}",
             f"body.mass = {HUGE['body.mass']}"]
    path = tmp_path / "huge.toml"
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    assert_refused(invoke(path, "--out", out), "100,000,000 points", "--max-points")
    assert not out.exists()


def test_foldfin_sweep_max_points(tmp_path):
    path = write(tmp_path, SMALL, "small.toml")
    out = tmp_path / "out"
    assert_refused(invoke(path, "--out", out, "--max-points", 3),
                   "2 x 2 = 4 points, more than the limit of 3", "--max-points")
    assert not out.exists()


# --------------------------------------------------------------------------- the time limit

def test_estimate_hours_is_simulated_time_at_the_documented_rate():
    sweep = Sweep(grid={"drive.frequency": [1.0, 2.0]}, fixed={"run.duration": 360.0})
    hours = estimate_hours(sweep.points, workers=2)
    assert hours == pytest.approx(2 * 360.0 * SECONDS_PER_SIMULATED_SECOND / 2 / 3600)
    by_point = Sweep(grid={"run.duration": [10.0, 30.0]})
    assert estimate_hours(by_point.points, 1) == pytest.approx(
        40.0 * SECONDS_PER_SIMULATED_SECOND / 3600)


def test_a_sweep_estimated_past_the_default_limit_is_refused(tmp_path):
    path = write(tmp_path, f"""
        [fixed]
        run.duration = 2000.0
        [grid]
        drive.frequency = {[1.0 + i * 0.01 for i in range(100)]}
        body.mass = {[1.0 + i * 0.001 for i in range(100)]}
        """, "long.toml")
    out = tmp_path / "out"
    line = assert_refused(invoke(path, "--out", out, "--workers", 1),
                          "10,000 point(s)", "about 55.6 hours on 1 worker(s)",
                          "--max-hours 24", "--yes")
    assert "s per simulated second" in line
    assert not out.exists()


def test_max_hours_and_yes(tmp_path):
    path = write(tmp_path, SMALL, "small.toml")
    out = tmp_path / "out"
    assert_refused(invoke(path, "--out", out, "--workers", 1, "--max-hours", 1e-6),
                   "4 point(s)", "hours", "--max-hours 1e-06", "--yes")
    assert not out.exists()
    result = invoke(path, "--out", out, "--workers", 1, "--max-hours", 1e-6, "--yes",
                    "--no-progress")
    assert result.exit_code == 0, result.stderr
    assert (out / "sweep.sqlite").exists()
    # resuming: only the pending points are estimated, and none is left
    result = invoke(path, "--out", out, "--workers", 1, "--max-hours", 1e-6, "--no-progress")
    assert result.exit_code == 0, result.stderr


# --------------------------------------------------------------------------- a store in use

def test_a_store_held_by_another_sweep_is_answered_at_once(tmp_path):
    path = write(tmp_path, SMALL, "small.toml")
    out = tmp_path / "out"
    out.mkdir()
    sweep = Sweep.from_toml(path)
    with SweepStore(out / "sweep.sqlite", sweep, exclusive=True):
        before = sorted(p.name for p in out.iterdir())
        start = time.perf_counter()
        assert_refused(invoke(path, "--out", out, "--workers", 1),
                       "another sweep is running on this store")
        assert time.perf_counter() - start < 5  # no wait for the lock
        assert sorted(p.name for p in out.iterdir()) == before  # no sweep.toml, no results


def test_a_store_held_by_another_process_end_to_end(tmp_path):
    path = write(tmp_path, SMALL, "small.toml")
    out = tmp_path / "out"
    out.mkdir()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    with SweepStore(out / "sweep.sqlite", Sweep.from_toml(path), exclusive=True):
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "foldfin.cli", "sweep", str(path),
                               "--out", str(out), "--workers", "1"],
                              capture_output=True, text=True, timeout=120, env=env)
        elapsed = time.perf_counter() - start
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "another sweep is running on this store" in lines[0], lines
    assert proc.stdout == ""
    assert elapsed < 60  # start-up only: nothing waited for the lock
    assert sorted(p.name for p in out.iterdir()) == ["sweep.sqlite"]
