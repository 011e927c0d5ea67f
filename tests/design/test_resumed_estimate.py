"""The "hours, --yes" gate of ``foldfin optimize`` and ``foldfin sensitivity`` on a resumed
study counts only the runs still to run: those its store holds are replayed, not run."""

from __future__ import annotations

import pytest
from test_bad_input import DESIGN, SENS
from typer.testing import CliRunner

from foldfin import cli
from foldfin.cli.design import SENSITIVITY_STORE, STORE_NAME
from foldfin.design.problem import problem_from_dict
from foldfin.design.report import reference_runs
from foldfin.design.sensitivity import sensitivity_from_dict
from foldfin.formats import toml
from foldfin.sweep.evaluations import EvaluationStore

RUN_S = 360_000.0
"""Simulated seconds of each run: one hour of one core at 0.01 s per simulated second."""
LONG = {"fixed": {"run": {"duration": RUN_S, "sample_rate": 0.1}}}


def _study(command: str):
    if command == "optimize":
        problem = problem_from_dict({**DESIGN, **LONG}, "F.toml")
        return problem, problem.runs() + reference_runs(problem), STORE_NAME, "design"
    problem = sensitivity_from_dict({**SENS, **LONG}, "F.toml")
    return problem, problem.n_samples * problem.runs_each, SENSITIVITY_STORE, "sensitivity"


def _store_holding(path, problem, kind: str, n: int) -> None:
    """A store of ``problem`` holding ``n`` outcomes (of configurations the study never
    asks for: only their count matters to the estimate)."""
    with EvaluationStore(path, problem.definition, problem.definition_hash, kind=kind) as db:
        run_id = db.begin_run(workers=1)
        for i in range(n):
            db.record(f"held-{i}", {"held": i}, {"status": "failed", "message": "held"},
                      run_id)


@pytest.mark.parametrize("command", ["optimize", "sensitivity"])
@pytest.mark.parametrize("held", [0, 3])
def test_a_resumed_study_is_estimated_on_the_runs_still_to_run(command, held, tmp_path):
    problem, runs, store_name, kind = _study(command)
    assert runs > held + 1
    path = tmp_path / "F.toml"
    path.write_text(toml.dumps({**(DESIGN if command == "optimize" else SENS), **LONG}))
    out = tmp_path / "out"
    if held:
        out.mkdir()
        _store_holding(out / store_name, problem, kind, held)
    before = {p.name: p.read_bytes() for p in out.iterdir()} if held else None
    result = CliRunner().invoke(cli.app, [command, str(path), "--out", str(out),
                                          "--workers", "1", "--max-hours", "0.5"])
    assert result.exit_code == 2, result.output
    line = result.stderr.strip()
    # one hour per run on one worker: the hours are the runs left, exactly
    stored = f" ({held:,} of {runs:,} already stored)" if held else ""
    assert f"{runs - held:,} run(s) to run{stored} would take about " \
           f"{float(runs - held):,.1f} hours on 1 worker(s)" in line, line
    if held:
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    else:
        assert not out.exists()
