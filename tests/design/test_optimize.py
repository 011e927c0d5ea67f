"""``foldfin optimize``: the front, resume after a kill (bitwise), infeasible designs, reload."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.design import load_design
from foldfin.design.optimize import optimize, pareto_mask, running_fronts

DESIGN = textwrap.dedent("""
    title = "test design"
    preset = "paper"
    fin = "T2"
    [fixed]
    run.duration = 6.0
    [[variable]]
    key = "drive.eps_p"
    low = 1.0
    high = 4.0
    [[variable]]
    key = "joint.k_soft"
    low = 1e-4
    high = 1e-3
    log = true
    [scenarios]
    frequencies = [1.5]
    [[objective]]
    metric = "mean_speed_m_s"
    goal = "max"
    [[objective]]
    metric = "cost_of_transport_j_kg_m"
    goal = "min"
    [[constraint]]
    metric = "input_power_w"
    max = 0.1
    [algorithm]
    population = 4
    budget = 12
    seed = 2
""")


def write(tmp_path, text=DESIGN, name="DESIGN.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def invoke(*args):
    return CliRunner().invoke(cli.app, ["optimize", *map(str, args)], prog_name="foldfin")


def test_pareto_mask_equals_a_brute_force_dominance_check(rng):
    for _ in range(20):
        n, m = int(rng.integers(1, 30)), int(rng.integers(1, 4))
        f = rng.integers(0, 5, size=(n, m)).astype(float)  # ties and duplicates on purpose
        feasible = rng.random(n) < 0.8
        want = np.zeros(n, bool)
        for i in range(n):
            if not feasible[i]:
                continue
            dominated = any(feasible[j] and np.all(f[j] <= f[i]) and np.any(f[j] < f[i])
                            for j in range(n) if j != i)
            first = not any(feasible[j] and np.array_equal(f[j], f[i]) for j in range(i))
            want[i] = not dominated and first
        assert np.array_equal(pareto_mask(f, feasible), want)


def test_the_running_fronts_are_the_fronts_of_every_prefix(rng):
    for _ in range(20):
        n, m = int(rng.integers(1, 60)), int(rng.integers(1, 4))
        f = rng.integers(0, 5, size=(n, m)).astype(float)  # ties and duplicates on purpose
        feasible = rng.random(n) < 0.8
        ends = sorted(set(rng.integers(1, n + 1, size=4).tolist()) | {n})
        for end, front in zip(ends, running_fronts(f, feasible, ends)):
            assert front == np.flatnonzero(pareto_mask(f[:end], feasible[:end])).tolist()


def test_a_rerun_on_the_store_computes_nothing_and_gives_the_same_front(tmp_path):
    problem = load_design(write(tmp_path))
    store = tmp_path / "design.sqlite"
    first = optimize(problem, store, workers=1)
    assert first.n_computed == first.n_runs == 12 and len(first.rows) == 12
    again = optimize(problem, store, workers=1)
    assert again.n_computed == 0
    assert again.rows == first.rows and again.front == first.front
    assert again.convergence == first.convergence
    # the front is feasible and non-dominated among every feasible design evaluated
    table = first.table()
    speed, cot = table["mean_speed_m_s"].to_numpy(), table["cost_of_transport_j_kg_m"].to_numpy()
    for i in first.front:
        assert table["feasible"][i] and table["slack_1"][i] <= 0
        assert not any(table["feasible"][j] and speed[j] >= speed[i] and cot[j] <= cot[i]
                       and (speed[j] > speed[i] or cot[j] < cot[i]) for j in range(len(table)))
    # hypervolume never decreases as designs are added (a front only improves)
    hv = [h for _, h in first.convergence]
    assert all(b >= a for a, b in zip(hv, hv[1:])) and hv[-1] > 0


def test_a_run_that_fails_is_an_infeasible_design_with_its_message(tmp_path):
    text = DESIGN.replace('key = "drive.eps_p"\nlow = 1.0\nhigh = 4.0',
                          'key = "drive.mean_amplitude"\nlow = 0.01\nhigh = 1e6\nlog = true')
    problem = load_design(write(tmp_path, text))
    result = optimize(problem, None, workers=1, budget=8)
    statuses = {r["status"] for r in result.rows}
    failed = [r for r in result.rows if r["status"] != "ok"]
    # a torque of up to 1e6 N m blows up (the guards end it) or never settles
    assert any("failed" in r["message"] for r in failed), statuses
    assert all(not r["feasible"] and r["message"].startswith("straight@1.5Hz: ")
               for r in failed)
    assert all(result.rows[i]["status"] == "ok" for i in result.front)


@pytest.fixture(scope="module")
def whole_run(tmp_path_factory):
    """The CLI's outputs of one uninterrupted run of DESIGN (one worker), shared: the front
    test reads them, the kill test compares a resumed run with them."""
    tmp = tmp_path_factory.mktemp("whole")
    out = tmp / "out"
    result = invoke(write(tmp), "--out", out, "--workers", 1, "--no-progress")
    assert result.exit_code == 0, result.output
    return out


def test_the_cli_writes_the_front_and_a_pareto_design_reloads_bitwise(whole_run):
    out = whole_run
    pareto = (out / "pareto.csv").read_text().splitlines()
    assert pareto[0].startswith("generation,evaluation,drive.eps_p,joint.k_soft,mean_speed_m_s")
    first = dict(zip(pareto[0].split(","), pareto[1].split(",")))
    run = CliRunner().invoke(cli.app, ["simulate", "--config",
                                       str(out / "pareto" / "design_1.toml"), "--json"])
    assert run.exit_code == 0, run.output
    metrics = json.loads(run.stdout)
    # %.17g in the CSV round-trips a double exactly: equal means bitwise
    assert metrics["mean_speed_m_s"] == float(first["mean_speed_m_s"])
    assert metrics["cost_of_transport_j_kg_m"] == float(first["cost_of_transport_j_kg_m"])
    # the Parquet copies hold the same columns and the same doubles as the CSV files (text
    # columns read from CSV take pandas' string dtype, from Parquet object: values compared)
    import pandas as pd

    from foldfin.sweep import read_table

    for stem in ("pareto", "designs"):
        pd.testing.assert_frame_equal(pd.read_parquet(out / f"{stem}.parquet"),
                                      read_table(out / f"{stem}.csv"), check_exact=True,
                                      check_dtype=False)


def test_an_impossible_constraint_exits_1_saying_no_design_is_feasible(tmp_path):
    text = DESIGN.replace("max = 0.1", "max = 1e-9")
    out = tmp_path / "out"
    result = invoke(write(tmp_path, text), "--out", out, "--workers", 1, "--budget", 4,
                    "--no-progress")
    assert result.exit_code == 1, result.output
    assert "no design is feasible" in result.stderr
    assert (out / "designs.csv").exists() and len((out / "pareto.csv").read_text()
                                                  .splitlines()) == 1


def test_a_store_of_another_design_problem_is_refused_untouched(tmp_path):
    # the store and the tables are what a refusal could touch (the report, its reference runs
    # and figures, are written from them only after the store is opened)
    out = tmp_path / "out"
    assert invoke(write(tmp_path), "--out", out, "--workers", 1, "--budget", 4,
                  "--no-progress", "--no-report").exit_code == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    other = write(tmp_path, DESIGN.replace("high = 4.0", "high = 5.0"), "OTHER.toml")
    assert_refused(invoke(other, "--out", out, "--no-progress"),
                   "written by a different design problem")
    # every file is byte-identical (a read-only look at a WAL store may leave SQLite's
    # empty -wal and -shm side files, which hold no data)
    assert {name: (out / name).read_bytes() for name in before} == before


@pytest.mark.parametrize("budget", ["1", "3"])
def test_a_budget_below_one_generation_is_refused(tmp_path, budget):
    out = tmp_path / "out"
    result = invoke(write(tmp_path), "--out", out, "--budget", budget)
    assert result.exit_code == 2 and not out.exists(), result.output


def test_a_killed_optimisation_resumes_to_a_bitwise_identical_front(tmp_path, rng,
                                                                     whole_run):
    design = write(tmp_path)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    command = [sys.executable, "-m", "foldfin.cli", "optimize", str(design), "--workers", "1",
               "--no-progress", "--out"]
    # kill a run at a random moment once it has recorded some evaluations
    out = tmp_path / "killed"
    proc = subprocess.Popen([*command, str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env)
    target = int(rng.integers(1, 11))  # of the 12 runs
    deadline = time.monotonic() + 240
    import sqlite3

    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with sqlite3.connect(f"file:{out / 'design.sqlite'}?mode=ro", uri=True) as conn:
                if conn.execute("SELECT count(*) FROM evaluations").fetchone()[0] >= target:
                    break
        except sqlite3.Error:
            pass
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    resumed = invoke(design, "--workers", 1, "--no-progress", "--out", out)
    assert resumed.exit_code == 0, resumed.output
    for name in ("pareto.csv", "designs.csv", "convergence.csv"):
        assert (out / name).read_bytes() == (whole_run / name).read_bytes(), name
    assert (out / "pareto" / "design_1.toml").read_bytes() == \
        (whole_run / "pareto" / "design_1.toml").read_bytes()


def test_the_report_sets_the_front_beside_the_base_and_the_papers_fins(tmp_path):
    from foldfin.design.report import knee_point, reference_designs, write_report

    problem = load_design(write(tmp_path))
    store = tmp_path / "design.sqlite"
    result = optimize(problem, store, workers=1)
    refs = reference_designs(problem, store, workers=1)
    # the base is the preset's T2 at the problem's scenario; then T1-T4 at their best
    assert [r.label.split(" ")[0] for r in refs] == ["base", "T1", "T2", "T3", "T4"]
    t2 = next(r for r in refs if r.label.startswith("T2"))
    if t2.frequency == 1.5:  # the same configuration as the base: the same numbers
        assert t2.score == refs[0].score
    written = write_report(result, tmp_path / "out", refs)
    names = sorted(p.relative_to(tmp_path / "out").as_posix() for p in written)
    assert names == ["figures/front.png", "figures/pareto_parallel.png", "report.html",
                     "report.md"]
    text = (tmp_path / "out" / "report.md").read_text()
    assert "knee point" in text and "base (paper, T2)" in text and "T4 at" in text
    html = (tmp_path / "out" / "report.html").read_text()
    assert "data:image/png;base64," in html and "<img src=\"figures" not in html
    # the knee of a symmetric front is its middle
    front = np.array([[0.0, 1.0], [0.4, 0.4], [1.0, 0.0], [0.2, 0.85]])
    assert knee_point(front) == 1


def test_evaluate_gives_pymoos_minimised_objectives_constraints_and_the_rows(tmp_path):
    """``DesignProblem.evaluate`` in the shape of pymoo's ``_evaluate``: F is each objective
    with its goal's sign, G each slack then g_run, and the random search records exactly
    its rows."""
    from scipy.stats import qmc

    from foldfin.design.store_run import StoreRun
    from foldfin.sweep.evaluations import EvaluationStore

    problem = load_design(write(tmp_path, DESIGN.replace("[algorithm]",
                                                         '[algorithm]\nname = "random"')))
    x = qmc.LatinHypercube(d=2, seed=problem.seed).random(problem.population)
    with EvaluationStore(None, problem.definition, problem.definition_hash) as db:
        run = StoreRun(db, db.begin_run(workers=1))
        f, g, rows = problem.evaluate(x, run)
        assert (run.n_runs, run.n_computed) == (4, 4)
        problem.evaluate(x, run)  # the same designs again: replayed, none computed
        assert (run.n_runs, run.n_computed) == (8, 4)
    assert f.shape == (4, 2) and g.shape == (4, 2) and len(rows) == 4
    for u, fi, gi, row in zip(x, f, g, rows):
        assert row["drive.eps_p"] == problem.variables[0].value(u[0])
        # maximised speed enters negated, minimised cost as it is: bitwise, no arithmetic
        assert fi[0] == -row["mean_speed_m_s"] and fi[1] == row["cost_of_transport_j_kg_m"]
        assert gi[0] == row["slack_1"] == row["constraint_1"] - 0.1
        assert gi[1] == (0.0 if row["status"] == "ok" else 1.0)
    first = [{k: v for k, v in r.items() if k not in ("generation", "evaluation")}
             for r in optimize(problem, budget=4).rows]
    assert first == rows
