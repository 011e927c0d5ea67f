"""Tests of ``foldfin reproduce``: the comparison logic on synthetic runs, and a real run of
the reduced plan (``--quick``) that must write every file, with the right tables and a
self-contained report that carries the paper's numbers."""

from __future__ import annotations

import json
import math
import re
import shutil

import numpy as np
import pandas as pd
import pytest
from golden_cases import GOLDEN_FILE, quick_runs_table
from studies_app import invoke

from foldfin import __version__
from foldfin import paper_values as pv
from foldfin import studies as rp
from foldfin.config.presets import get_config
from foldfin.studies import reproduction
from foldfin.studies.tables import FIGURE_IDS

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

# --------------------------------------------------------------------------- plan

def test_full_plan_shares_runs():
    base = get_config("paper", "T2")
    points = rp.plan_points(rp.FULL, base)
    # 4 fins x 2 modes x 8 frequencies + 6 x 4 ratio cells, less the (1, 3) cell at 0.5 Hz
    assert len(points) == 4 * 2 * 8 + 6 * 4 - 1
    assert len(set(points)) == len(points)
    assert rp.FULL.frequencies == (0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25)
    tasks = rp.plan_tasks(rp.QUICK, "paper")
    kept = [t["point"] for t in tasks if t["keep"]]
    assert sorted(p.mode for p in kept) == ["straight", "turn-left"]
    assert all(p.fin == "T2" and p.frequency == 0.75 for p in kept)


def test_plan_validation():
    with pytest.raises(ValueError, match="transient_frequency"):
        rp.Plan(frequencies=(0.5, 1.0))
    with pytest.raises(ValueError, match="T9"):
        rp.Plan(fins=("T9",))


# --------------------------------------------------------------------------- comparisons

def synthetic_study() -> rp.Study:
    """Runs of the full plan with made-up metrics whose comparison outcome is known."""
    base = get_config("paper", "T2")
    peak_speed = {"T1": 0.22, "T2": 0.231, "T3": 0.20, "T4": 0.15}
    peak_f = {"T1": 0.75, "T2": 0.75, "T3": 1.0, "T4": 1.0}
    outcomes = []
    for point in rp.plan_points(rp.FULL, base):
        f = point.frequency
        speed = peak_speed[point.fin] - 0.02 * (f - peak_f[point.fin]) ** 2
        metrics = {"status": "ok", "mean_speed_m_s": speed, "mean_speed_bl_s": speed / 0.4,
                   "turning_radius_m": None, "turning_radius_bl": None,
                   "turning_speed_m_s": None, "input_power_w": 0.06 + 0.02 * f,
                   "cost_of_transport_j_kg_m": 0.40 + 0.1 * f,
                   "cost_of_transport_j_kg_bl": (0.40 + 0.1 * f) * 0.4,
                   "efficiency": 0.1 - 0.02 * f, "mechanical_efficiency": 0.1153 - 0.03 *
                   (f - 0.5), "strouhal": 0.8 * f, "steady_from_s": 5.0,
                   "hinge_sweep_deg": 120.0, "mean_hinge_deg": 80.0, "max_fold_deg": 70.0}
        if point.mode != "straight":
            turning = 0.147 - 0.02 * (f - 0.75) ** 2
            radius = {"T1": 0.33, "T2": 0.33, "T3": 0.30, "T4": 0.29}[point.fin] - 0.04 * (
                f - 0.5)
            metrics.update(mean_speed_m_s=turning, turning_speed_m_s=turning,
                           turning_radius_m=radius, turning_radius_bl=radius / 0.4)
        if point.mode == "straight" and point.frequency == 0.5 and point.fin == "T2" and (
                point.eps_t, point.eps_p) != (1.0, 3.0):
            # Fig. 9's other cells are slower than the (1, 3) cell, the sweep's 0.5 Hz run
            metrics["mean_speed_m_s"] = 0.1 + 0.01 * point.eps_t
        outcomes.append({"point": point, "metrics": metrics, "run_status": "success",
                         "wall_s": 0.1, "duration_s": 20.0})
    return rp.Study(plan=rp.FULL, preset="paper", runs=rp.runs_table(outcomes),
                    transients={}, base=base)


def test_compare_on_synthetic_runs():
    study = synthetic_study()
    tables = rp.figure_tables(study)
    found = {c.paper.key: c for c in rp.compare(study, tables)}
    assert set(found) == {v.key for v in pv.PAPER_VALUES}
    # T2 peaks at 0.231 m/s at 0.75 Hz, as the paper says
    assert found["straight_speed_max"].rel_diff == pytest.approx(0.0, abs=1e-12)
    assert found["straight_speed_075"].rel_diff == pytest.approx(0.0, abs=1e-12)
    assert found["straight_speed_max_bl"].rel_diff == pytest.approx(0.231 / 0.4 / 0.58 - 1)
    assert found["turning_speed_max"].rel_diff == pytest.approx(0.0, abs=1e-12)
    assert found["straight_peak_frequency"].agrees is True
    assert found["peak_band"].agrees is True
    assert found["fig9_best_cell"].agrees is True
    assert found["fig9_best_cell"].model == (1.0, 3.0)
    assert found["fastest_fin"].model == "T2" and found["fastest_fin"].agrees
    assert found["slowest_fin"].model == "T4" and found["slowest_fin"].agrees
    assert found["stiff_fins_peak_later"].agrees is True
    assert found["radius_falls_with_frequency"].agrees is True
    assert found["stiff_fins_smaller_radius"].agrees is True
    # radius 0.26-0.33 m lies inside the paper's 0.25-0.33 m
    radius = found["turning_radius_range"]
    assert radius.model == pytest.approx((0.33 - 0.04 * 1.75, 0.33))
    assert radius.agrees is True
    assert radius.rel_diff[0] == pytest.approx((0.26 - 0.25) / 0.25)
    # input power reaches 0.105 W > 102 mW: the bound is broken by +2.9 %
    power = found["input_power_max"]
    assert power.model == pytest.approx(0.105) and power.agrees is False
    assert power.rel_diff == pytest.approx(0.105 / 0.102 - 1)
    # COT 0.45-0.625 J/kg/m: beyond 0.58 at the top
    assert found["cot_range"].agrees is False
    assert found["mechanical_efficiency_max"].rel_diff == pytest.approx(0.0, abs=1e-12)
    assert found["efficiency_falls_with_frequency"].agrees is True
    assert found["strouhal_075"].rel_diff == pytest.approx(0.6 / 0.5 - 1)
    assert found["rel_error_straight_speed"].model is None
    assert found["rel_error_straight_speed"].agrees is None


def test_compare_reports_a_failed_cell_as_missing():
    study = synthetic_study()
    runs = study.runs
    sel = (runs["fin"] == "T2") & (runs["mode"] == "straight") & (runs["frequency_hz"] == 0.75)
    runs.loc[sel, ["mean_speed_m_s", "mean_speed_bl_s"]] = np.nan
    runs.loc[sel, "status"] = "not-steady"
    found = {c.paper.key: c for c in rp.compare(study)}
    assert found["straight_speed_075"].model is None
    assert found["straight_speed_075"].rel_text() == "—"
    assert found["straight_speed_max"].model is not None  # from the other frequencies


def test_format_rel():
    assert rp.format_rel(0.0523) == "+5.2 %"
    assert rp.format_rel((-0.1, 0.2)) == "-10.0 % / +20.0 %"
    assert rp.format_rel(None) == "—"
    assert rp.format_rel(math.nan) == "—"


# --------------------------------------------------------------------------- a real run

@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "out"
    result = invoke("reproduce", "--quick", "--workers", "1", "--out", str(out))
    assert result.exit_code == 0, (result.stdout, result.stderr)
    return out, result


def test_reproduce_writes_every_file(quick_run):
    out, result = quick_run
    missing = [p for p in rp.expected_files(out) if not p.is_file() or p.stat().st_size == 0]
    assert missing == []
    for png in (out / "figures").glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for svg in (out / "figures").glob("*.svg"):
        assert "<svg" in svg.read_text("utf-8")[:2000]
    assert len(list((out / "figures").glob("*.png"))) == len(FIGURE_IDS) == 16


def test_reproduce_prints_the_table_and_the_time(quick_run):
    _, result = quick_run
    assert "model vs paper" in result.stdout
    assert "0.231 m/s" in result.stdout
    assert re.search(r"reproduce: 17 runs and 16 figures in [0-9.]+ s on 1 worker", result.stdout)


def test_csv_shapes(quick_run):
    out, _ = quick_run
    data = out / "data"
    plan = rp.QUICK
    fig9 = pd.read_csv(data / "fig09_speed_vs_ratios.csv")
    assert list(fig9.columns) == ["eps_t", "eps_p", "mean_speed_m_s", "mean_speed_bl_s",
                                  "status"]
    assert len(fig9) == len(plan.eps_t) * len(plan.eps_p)
    assert set(fig9["eps_t"]) == set(plan.eps_t) and set(fig9["eps_p"]) == set(plan.eps_p)
    fig10 = pd.read_csv(data / "fig10_straight_speed_fins.csv")
    assert list(fig10.columns) == ["frequency_hz", "fin", "mean_speed_m_s", "mean_speed_bl_s",
                                   "status"]
    assert len(fig10) == len(plan.fins) * len(plan.frequencies)
    assert np.allclose(fig10["mean_speed_bl_s"], fig10["mean_speed_m_s"] / 0.4,
                       equal_nan=True)
    fig12 = pd.read_csv(data / "fig12_turning_radius_fins.csv")
    assert {"turning_radius_m", "turning_radius_bl"} <= set(fig12.columns)
    runs = pd.read_csv(out / "runs.csv")
    transient = runs[(runs["fin"] == "T2") & (runs["mode"] == "straight")
                     & (runs["frequency_hz"] == 0.75) & (runs["eps_t"] == 1.0)
                     & (runs["eps_p"] == 3.0)]
    samples = int(round(transient["duration_s"].iloc[0] * get_config().run.sample_rate)) + 1
    fig13 = pd.read_csv(data / "fig13_surge_straight.csv")
    assert list(fig13.columns) == ["t_s", "v_x_m_s"] and len(fig13) == samples
    fig15 = pd.read_csv(data / "fig15_panels_straight.csv")
    assert list(fig15.columns) == ["t_s", "gamma_R2_deg", "gamma_R1_deg", "gamma_L2_deg",
                                   "gamma_L1_deg"]  # the paper's panel order (a)-(d)
    fig18 = pd.read_csv(data / "fig18_panels_turning.csv")
    assert list(fig18.columns) == ["t_s", "gamma_R1_deg", "gamma_R2_deg", "gamma_L1_deg",
                                   "gamma_L2_deg"]
    for name in ("fig19_straight_speed_T2", "fig20_turning_speed_T2",
                 "fig21_turning_radius_T2", "fig22_power_cot", "fig23_efficiency_strouhal"):
        assert len(pd.read_csv(data / f"{name}.csv")) == len(plan.frequencies), name
    fig22 = pd.read_csv(data / "fig22_power_cot.csv")
    assert np.allclose(fig22["input_power_mw"], fig22["input_power_w"] * 1e3)
    table4 = pd.read_csv(data / "table4_comparison.csv")
    assert len(table4) == len(pv.TABLE_IV) + 1 and table4["source"].iloc[-1] == "model"
    assert len(pd.read_csv(data / "table3_nrmse.csv")) == len(pv.TABLE_III)
    comparison = pd.read_csv(out / "comparison.csv")
    assert len(comparison) == len(pv.PAPER_VALUES)
    runs = pd.read_csv(out / "runs.csv")
    assert len(runs) == 15 and {"fin", "mode", "frequency_hz", "status", "wall_s"} <= set(
        runs.columns)


def test_html_is_self_contained_and_carries_the_papers_numbers(quick_run):
    out, _ = quick_run
    page = (out / "report.html").read_text("utf-8")
    sources = re.findall(r"""\bsrc\s*=\s*["']([^"']*)""", page, flags=re.I)
    assert len(sources) == len(FIGURE_IDS)
    assert all(s.startswith("data:image/png;base64,") for s in sources)
    assert not re.search(r"<link\b|<script\b|@import|url\(", page, flags=re.I)
    assert not re.search(r"""href\s*=\s*["'](?!#)""", page, flags=re.I)
    for number in ("0.231 m/s (0.58 BL/s)", "0.147 m/s (0.37 BL/s)", "0.25-0.33 m",
                   "0.63-0.83 BL", "&lt; 102 mW", "0.42-0.58 J/kg/m", "0.17-0.23 J/kg/BL",
                   "11.53 %", "St = 0.5", "eps_T = 1, eps_P = 3", "0.0939", "0.0039",
                   "Ref. [16]", "0.045 m/s", f"foldfin {__version__}", "[drive]"):
        assert number in page, number


def test_markdown_links_existing_figures(quick_run):
    out, _ = quick_run
    text = (out / "report.md").read_text("utf-8")
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) == len(FIGURE_IDS)
    assert all((out / link).is_file() for link in links)
    for number in ("0.231 m/s", "11.53 %", "0.42-0.58 J/kg/m", "rel. diff."):
        assert number in text


def test_manifest(quick_run):
    out, _ = quick_run
    manifest = json.loads((out / "manifest.json").read_text("utf-8"))
    assert manifest["foldfin_version"] == __version__
    assert manifest["preset"] == "paper" and manifest["plan"]["name"] == "quick"
    assert manifest["n_runs"] == 15 + len(rp.QUICK.panel_moduli)  # and the bending panels
    assert manifest["timings_s"]["total_s"] > 0
    assert set(manifest["figures"]) == set(FIGURE_IDS)


# --------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("args, needles", [
    (["--preset", "nope"], ["--preset", "nope"]),
    (["--workers", "0"], ["--workers"]),
    (["--duration", "abc"], ["--duration", "abc"]),
    (["--duration", "2"], ["too short"]),
    (["--bogus"], ["--bogus"]),
])
def test_reproduce_bad_input_exits_2(tmp_path, monkeypatch, args, needles):
    monkeypatch.setattr(reproduction, "run_study", lambda *a, **k: pytest.fail("ran"))
    result = invoke("reproduce", "--quick", "--out", str(tmp_path / "o"), *args)
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    for needle in needles:
        assert needle in lines[0]
    assert not (tmp_path / "o").exists()


def test_reproduce_out_is_a_file(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    result = invoke("reproduce", "--quick", "--out", str(target))
    assert result.exit_code == 2
    assert result.stderr.startswith("error: --out") and len(result.stderr.splitlines()) == 1


def test_a_killed_study_resumes_without_recomputing_and_bitwise(quick_run, tmp_path,
                                                               monkeypatch):
    # A study whose store lost some runs (as a study killed half-way has not recorded them)
    # computes only those, and gives bitwise the table of an uninterrupted study: the
    # uninterrupted one is the quick run's, whose store (out/store) is copied here.
    import shutil
    import sqlite3

    from bitwise import bits

    import foldfin.sweep.task

    out, _ = quick_run
    store = tmp_path / "store"
    shutil.copytree(out / "store", store)
    calls = []
    real = foldfin.sweep.task.run_point
    monkeypatch.setattr(foldfin.sweep.task, "run_point",
                        lambda config: calls.append(config) or real(config))
    whole = rp.run_study(rp.QUICK, "paper", workers=1, store_dir=store)
    assert calls == []  # a finished study's store: nothing to compute
    stores = sorted(store.glob("quick-runs-*.sqlite"))
    assert len(stores) == 1
    with sqlite3.connect(stores[0]) as conn:
        conn.execute("DELETE FROM results WHERE key IN (SELECT key FROM results LIMIT 3)")
    resumed = rp.run_study(rp.QUICK, "paper", workers=1, store_dir=store)
    assert len(calls) == 3
    assert bits(resumed.runs) == bits(whole.runs)


def test_quick_reproduction_runs_table_is_bitwise_unchanged(quick_run, tmp_path):
    # the golden of the quick study's runs table (tests/goldens/goldens.json), on the runs the
    # quick run stored: its store copied, so the study resumes and computes no run again
    out, _ = quick_run
    shutil.copytree(out / "store", tmp_path / "store")
    want = json.loads(GOLDEN_FILE.read_text())["reproduce_quick_runs"]
    got = quick_runs_table(tmp_path / "store")
    assert sorted(got) == sorted(want)
    changed = [col for col in want if got[col] != want[col]]
    assert not changed, f"runs.csv columns changed: {changed}"


def test_quick_run_reproduces_the_calibrated_model_numbers(quick_run):
    """The quick run's model numbers, against the paper and against the calibration the paper
    preset was built from (``src/foldfin/data/paper_calibration.toml``, its ``[report]``).

    * Paper: T2 swims 0.231 m/s at 0.75 Hz (Sec. 5.1); the calibration's bar is 20 % and it
      reached -19 % (docs/model.md), so the model must be within 20 % below it. T2's turning
      radius from 1 Hz up lies in the paper's 0.25-0.33 m (Sec. 5.3).
    * Calibration: the same configuration, run and measured the same way (20 s, steady
      cycles), so the numbers agree to the machine's last bits; the radius goes through a
      least-squares circle fit whose last bits depend on the CPU's LAPACK (~1e-12): 1e-6
      relative leaves six decades of margin, and any change of the model moves them by more.
    """
    import tomllib
    from importlib.resources import files

    out, _ = quick_run
    runs = pd.read_csv(out / "runs.csv")
    t2 = runs[(runs["fin"] == "T2") & (runs["eps_t"] == 1.0) & (runs["eps_p"] == 3.0)]
    straight = t2[t2["mode"] == "straight"].set_index("frequency_hz")
    turning = t2[t2["mode"] == "turn-left"].set_index("frequency_hz")
    paper_speed = pv.get("straight_speed_075").value
    v075 = straight.loc[0.75, "mean_speed_m_s"]
    assert 0.8 * paper_speed <= v075 <= paper_speed
    lo, hi = pv.get("turning_radius_range").value
    assert lo <= turning.loc[1.0, "turning_radius_m"] <= hi
    report = tomllib.loads(files("foldfin.data").joinpath("paper_calibration.toml")
                           .read_text())["report"]
    for f in (0.5, 0.75, 1.0):
        key = f"{f:g}Hz"
        assert straight.loc[f, "mean_speed_m_s"] == pytest.approx(
            report[f"speed_{key}_m_s"], rel=1e-6), f
        assert turning.loc[f, "turning_radius_m"] == pytest.approx(
            report[f"radius_{key}_m"], rel=1e-6), f


# --------------------------------------------------------------------------- panel stiffness

def test_panel_points_and_their_configurations():
    base = get_config("paper", "T2")
    points = rp.panel_points(rp.QUICK, base)
    assert [p.youngs_modulus for p in points] == list(rp.QUICK.panel_moduli)
    assert all((p.fin, p.mode, p.frequency, p.segments) == ("T2", "straight", 0.75, 3)
               for p in points)
    assert not set(points) & set(rp.plan_points(rp.QUICK, base))  # no run shared by mistake
    config = rp.point_config(points[0], "paper")
    panel = config.panel
    # the swept modulus, TPU's density and loss factor, the fin's thickness
    assert (panel.segments, panel.material, panel.youngs_modulus) == (3, "TPU", 6e6)
    assert (panel.density, panel.loss_factor) == (1220.0, 0.10)
    assert rp.point_config(rp.plan_points(rp.QUICK, base)[0], "paper").panel.segments == 1
    with pytest.raises(ValueError, match="panel_moduli"):
        rp.Plan(panel_moduli=(26e6, 0.0))
    with pytest.raises(ValueError, match="panel_segments"):
        rp.Plan(panel_segments=1)


def test_the_panel_stiffness_table(quick_run):
    out, _ = quick_run
    table = pd.read_csv(out / "data" / "panels_speed_vs_stiffness.csv")
    from foldfin.studies.tables import PANEL_COLUMNS

    assert tuple(table.columns) == PANEL_COLUMNS
    assert list(table["panel"]) == ["TPU"] * len(rp.QUICK.panel_moduli) + ["rigid"]
    bending, rigid = table.iloc[:-1], table.iloc[-1]
    assert list(bending["youngs_modulus_pa"]) == sorted(rp.QUICK.panel_moduli)
    thickness = rp.point_config(rp.panel_points(rp.QUICK, get_config("paper", "T2"))[0],
                                "paper").panel.thickness
    # E t^3 from the configuration's thickness (the CSV keeps 10 significant digits)
    np.testing.assert_allclose(bending["e_t3_n_m"], bending["youngs_modulus_pa"] * thickness**3,
                               rtol=1e-9)
    assert math.isinf(rigid["e_t3_n_m"]) and rigid["panel_segments"] == 1
    # the rigid limit is the straight 0.75 Hz T2 run of the sweeps (Fig. 19's row)
    fig19 = pd.read_csv(out / "data" / "fig19_straight_speed_T2.csv")
    assert rigid["mean_speed_m_s"] == fig19.loc[fig19["frequency_hz"] == 0.75,
                                                "mean_speed_m_s"].iloc[0]
    assert (table["status"] == "ok").all()
    # TPU panels of 1.2 mm bend a few degrees under the stroke (test_flexible_turning.py):
    # their speed is the rigid panel's to within 2 %, not another robot's
    np.testing.assert_allclose(bending["mean_speed_m_s"], rigid["mean_speed_m_s"], rtol=0.02)
    assert bending["mean_speed_m_s"].nunique() == len(bending)  # the modulus reaches the runs
    assert len(list((out / "store").glob("quick-panels-*.sqlite"))) == 1


def test_a_killed_panel_sweep_resumes_without_recomputing(quick_run, tmp_path, monkeypatch):
    import shutil
    import sqlite3

    from bitwise import bits

    import foldfin.sweep.task

    out, _ = quick_run
    store = tmp_path / "store"
    shutil.copytree(out / "store", store)
    whole = rp.run_study(rp.QUICK, "paper", workers=1, store_dir=store)
    (panels,) = store.glob("quick-panels-*.sqlite")
    with sqlite3.connect(panels) as conn:
        conn.execute("DELETE FROM results WHERE key IN (SELECT key FROM results LIMIT 1)")
    calls = []
    real = foldfin.sweep.task.run_point
    monkeypatch.setattr(foldfin.sweep.task, "run_point",
                        lambda config: calls.append(config) or real(config))
    resumed = rp.run_study(rp.QUICK, "paper", workers=1, store_dir=store)
    assert len(calls) == 1 and calls[0]["panel"]["segments"] == 3
    assert bits(resumed.panels) == bits(whole.panels)
    assert bits(resumed.runs) == bits(whole.runs)


def test_the_report_states_the_panel_stiffness_figures_numbers(quick_run):
    out, _ = quick_run
    table = pd.read_csv(out / "data" / "panels_speed_vs_stiffness.csv")
    text = (out / "report.md").read_text("utf-8")
    assert "## Panel stiffness: Speed and cost of transport against" in text
    softest, rigid = table.iloc[0], table.iloc[-1]
    assert (f"softest panel: E = {softest['youngs_modulus_pa'] / 1e6:.3g} MPa" in text)
    assert f"rigid panel: mean speed {rigid['mean_speed_m_s']:.3g} m/s" in text
