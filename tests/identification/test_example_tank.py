"""The shipped example tank dataset and the whole pipeline (`foldfin identify`)."""

from __future__ import annotations

import json
import runpy
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from foldfin.cli.identify import register
from foldfin.config.files import load_toml
from foldfin.identification.record_load import load_record, load_records
from foldfin.identification.swim import group_experiments
from foldfin.identification.synthetic import FREQUENCIES, STRAIGHT_FREQUENCIES, TRUTH

ROOT = Path(__file__).resolve().parents[2]
DATASET = Path(str(resources.files("foldfin.data") / "example_tank"))
SCRIPT = ROOT / "scripts" / "make_example_tank.py"


def app():
    a = typer.Typer()
    register(a)
    return a


def test_the_shipped_dataset_loads_and_is_small():
    files = [p for p in DATASET.rglob("*") if p.is_file()]
    assert sum(p.stat().st_size for p in files) < 2 * 1024 * 1024
    records = load_records(DATASET)
    kinds = sorted({r.kind for r in records})
    assert kinds == ["camera", "drop_test", "encoder", "free_decay", "imu", "load_deflection"]
    exps = group_experiments(records)
    turning = sorted(e.frequency for e in exps if e.mode == "turn-left")
    assert turning == pytest.approx(FREQUENCIES)  # 0.5-2.25 Hz, step 0.25 (Sec. 4.4)
    assert sorted(e.frequency for e in exps if e.mode == "straight") == list(
        STRAIGHT_FREQUENCIES)
    assert all(set(e.records) == {"encoder", "imu", "camera"} for e in exps)
    import tomllib

    assert tomllib.loads((DATASET / "truth.toml").read_text())["values"] == TRUTH


def _numeric_columns(path: Path) -> dict[str, np.ndarray]:
    import pandas as pd

    frame = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    return {c: frame[c].to_numpy(dtype=np.float64) for c in frame.columns}


def test_the_dataset_is_what_the_script_generates(tmp_path, monkeypatch, capsys):
    # the script run in this process as `python SCRIPT --out DIR` runs it (its argument
    # parsing, its default seed), without a second interpreter's start and numba's loading
    out = tmp_path / "tank"
    monkeypatch.setattr(sys, "argv", [str(SCRIPT), "--out", str(out)])
    runpy.run_path(str(SCRIPT), run_name="__main__")
    assert f"into {out}" in capsys.readouterr().out
    shipped = sorted(p.relative_to(DATASET) for p in DATASET.rglob("*") if p.is_file())
    fresh = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    assert shipped == fresh
    for rel in shipped:
        a, b = DATASET / rel, out / rel
        if rel.suffix == ".toml":
            assert a.read_text() == b.read_text(), rel
            continue
        ca, cb = _numeric_columns(a), _numeric_columns(b)
        assert ca.keys() == cb.keys(), rel
        for col in ca:
            # Same seed, same simulator: identical on this machine. Elsewhere a compiler
            # may round the last bits differently, which can flip a value across one
            # quantum of its file (one encoder count, 0.01 px or deg, a float32 ulp):
            # allow that, in under 1 % of the samples.
            diff = np.abs(ca[col] - cb[col])
            quantum = max(0.011, 1e-6 * float(np.max(np.abs(ca[col])) or 1.0)) \
                if not np.all(ca[col] == np.round(ca[col])) else 1.0
            assert np.max(diff) <= quantum + 1e-12, (rel, col, float(np.max(diff)))
            assert np.mean(diff > 0) < 0.01, (rel, col)


FIT = """\
config = "{d}/robot.toml"
truth = "{d}/truth.toml"

[bench]
records = ["{d}/bench"]
fin = "A"

[body]
drop_test = "{d}/drop/drop_test.toml"

[records]
swim = ["{d}/swim/turn-left_0.75Hz_*.toml", "{d}/swim/straight_0.75Hz_*.toml"]

[fit]
workers = 1
max_nfev = 4

[[stage]]
name = "quick"
modes = ["turn-left"]
method = "local"

[stage.parameters]
"body_hydro.moment_coefficient" = {{ initial = 0.0123, lower = 0.002, upper = 0.06 }}
"fin_hydro.drag_coefficient" = {{ initial = 1.62, lower = 0.4, upper = 4.0 }}
"""


def test_identify_runs_the_pipeline_and_writes_the_report(tmp_path):
    fit = tmp_path / "fit.toml"
    fit.write_text(FIT.format(d=DATASET.as_posix()))
    out = tmp_path / "out"
    result = CliRunner().invoke(app(), ["identify", str(fit), "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "fit.json").read_text())
    # the staged order: bench -> joint, drop test -> C_D, then the fit stage
    assert data["applied"]["bench"]["joint.k_soft"] == pytest.approx(TRUTH["joint.k_soft"],
                                                                    rel=0.05)
    assert data["drop_test"]["drag_coefficient"] == pytest.approx(
        TRUTH["body_hydro.drag_coefficient"], rel=0.02)
    stage = data["stages"][0]
    assert {e["label"] for e in stage["estimates"]} == {"C_M", "C_d"}
    assert set(stage["upstream"]) >= {"joint.k_soft", "body_hydro.drag_coefficient"}
    fitted = load_toml(out / "fitted.toml")
    assert fitted.joint.k_soft == data["applied"]["bench"]["joint.k_soft"]
    assert fitted.body_hydro.moment_coefficient == pytest.approx(
        TRUTH["body_hydro.moment_coefficient"], rel=0.05)
    md = (out / "report.md").read_text()
    for heading in ("## Fitted values", "## Bench tests (Table I)", "## Steady state",
                    "## nRMSE (Table III)", "## Experiments"):
        assert heading in md
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and 'src="figures' not in html  # self-contained
    assert (out / "table_I.md").exists() and (out / "figures").is_dir()


def test_identify_refuses_bad_input_with_one_line(tmp_path):
    bad = tmp_path / "fit.toml"
    bad.write_text('config = "nowhere.toml"\n[objectiv]\nradius = 1\n')
    result = CliRunner().invoke(app(), ["identify", str(bad)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "objectiv" in lines[0]
    # a record that fails validation names its file and column
    (tmp_path / "swim").mkdir()
    enc = load_record(DATASET / "swim" / "turn-left_0.75Hz_encoder.toml")
    text = (DATASET / "swim" / "turn-left_0.75Hz_encoder.csv").read_text().splitlines()
    text[100] = text[100].split(",")[0] + ",,0"  # a hole in theta_R
    (tmp_path / "swim" / enc.data_path.name).write_text("\n".join(text) + "\n")
    (tmp_path / "swim" / enc.sidecar_path.name).write_text(enc.sidecar_path.read_text())
    good = tmp_path / "fit2.toml"
    good.write_text(f'config = "{DATASET.as_posix()}/robot.toml"\n[records]\nswim = ["swim"]\n'
                    '[[stage]]\nname = "x"\n[stage.parameters]\n'
                    '"fin_hydro.drag_coefficient" = { initial = 1.6, lower = 0.4, upper = 4 }\n')
    result = CliRunner().invoke(app(), ["identify", str(good)])
    assert result.exit_code == 2, result.output
    line = result.stderr.strip()
    assert "\n" not in line and "turn-left_0.75Hz_encoder.csv" in line
    assert "column 'theta_R'" in line and "NaN gap" in line
