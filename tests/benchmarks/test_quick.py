"""Every benchmark runs in its ``--quick`` mode and ends with one JSON line of its figures.

Nothing else runs the benchmarks, so an API they call can change under them unnoticed; this
runs each one as a user would (a subprocess from the repository's root) and checks the shape
of what it prints, never its speed.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

FIGURES = {
    "bench_blowups": {"blowups_max_s", "target_s", "cases", "failed"},
    "bench_control": {"targets", "passed", "current_offset_m", "wall_s"},
    "bench_env": {"steps_per_s", "vec_steps_per_s", "step_us", "integration_share"},
    "bench_identify": {"fit_s", "simulations", "experiments", "cost", "max_error_pct"},
    "bench_optimize": {"evals_per_s", "overhead_ms", "pymoo_ms", "efficiency", "ratio_to_pool",
                       "hv", "hv_random", "hv_ratio"},
    "bench_simulate": {"single_run_s", "reference_s", "speedup", "first_call_s",
                       "tight_rel_diff", "reference_err_global", "duration_s",
                       "single_run_3d_s", "ratio_3d", "single_run_flex4_s", "ratio_flex4",
                       "stability_floor_flex4", "stability_floor_flex4_modes1",
                       "single_run_flex4_w_s", "ratio_flex4_potential",
                       "single_run_flex4_modes1_s", "ratio_flex4_modes1",
                       "rtol_flex4_modes1_same_accuracy", "ratio_flex4_modes1_same_accuracy"},
    "bench_sweep": {"runs_per_s", "cores", "runs", "busy"},
    "bench_track": {"fps", "pos_rms_mm", "heading_rms_deg", "led_frame_err"},
    "bench_tune": {"evals_per_s", "hv", "improvement"},
}


def test_every_benchmark_has_its_figures_listed():
    assert sorted(p.stem for p in (ROOT / "benchmarks").glob("bench_*.py")) == sorted(FIGURES)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_quick_mode_ends_with_one_json_line_of_its_figures(name):
    # 600 s: a quick run takes seconds on an idle machine; a loaded 2-core machine that
    # compiles numba's cache first can take a few minutes, and a hang must still end the test
    out = subprocess.run([sys.executable, f"benchmarks/{name}.py", "--quick"], cwd=ROOT,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    last = out.stdout.strip().splitlines()[-1]
    figures = json.loads(last)
    assert set(figures) == FIGURES[name], last
    assert all(isinstance(v, int | float) and math.isfinite(v) for v in figures.values()), last
    if name == "bench_blowups":
        assert figures["failed"] == figures["cases"] > 0, last  # every case is stopped
    if name == "bench_sweep":
        assert figures["runs"] == 4, last
