"""What ``foldfin optimize`` and ``foldfin sensitivity`` refuse before any run: expressions
beyond their bounds, a scenario or a ``[fixed]`` value no run can take, an expression with no
value at any design, a study too large to hold or too long to run without ``--yes``."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.design import problem_from_dict
from foldfin.design.problem import MAX_EXPRESSION_CHARS, MAX_EXPRESSION_DEPTH, MAX_LITERAL
from foldfin.design.sensitivity import sensitivity_from_dict
from foldfin.formats import toml
from foldfin.sweep.run import estimate_hours, simulated_hours
from foldfin.sweep.spec import MAX_POINTS, Sweep

DESIGN = {
    "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 12.0}},
    "variable": [{"key": "panel.span", "low": 0.05, "high": 0.12}],
    "scenarios": {"modes": ["straight"], "frequencies": [0.75, 1.0]},
    "objective": [{"metric": "mean_speed_m_s", "goal": "max"}],
    "constraint": [{"expression": "panel.tip_chord - 2 * panel.span", "max": 0.0}],
    "algorithm": {"name": "nsga2", "population": 8, "budget": 16, "seed": 3},
}
SENS = {
    "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 8.0}},
    "parameter": [{"key": "fin_hydro.drag_coefficient", "low": 1.2, "high": 2.5}],
    "metric": [{"name": "mean_speed_m_s", "mode": "straight", "frequencies": [1.5]}],
    "method": {"name": "sobol", "samples": 4, "seed": 3},
}


def refused(build, doc, words):
    with pytest.raises(ValueError) as info:
        build(doc, "F.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("F.toml: ") and words in text, text
    return text


def with_expression(text):
    return {**DESIGN, "constraint": [{"expression": text, "max": 0.0}]}


# ---------------------------------------------------------------- class 3: expressions

@pytest.mark.parametrize(("text", "words"), [
    ("1" * 400 + " * panel.span", "the number 1111"),  # an int no float holds
    ("1e999 * panel.span", "the number inf is beyond"),
    ("-" * 20_000 + "panel.span", f"more than {MAX_EXPRESSION_CHARS}"),  # MemoryError in ast
    ("-" * (MAX_EXPRESSION_DEPTH + 1) + "panel.span", "levels deep"),
    ("1 * " * 40 + "panel.span", f"more than {MAX_EXPRESSION_DEPTH}"),
    (f"{MAX_LITERAL * 10:.0f} - panel.span", "beyond 1e+12 in magnitude"),
])
def test_an_expression_beyond_its_bounds_is_refused_where_it_is_parsed(text, words):
    message = refused(problem_from_dict, with_expression(text), words)
    assert message.startswith("F.toml: constraint[1].expression: "), message


def test_every_expression_within_the_bounds_evaluates_without_raising():
    """The bounds close the class: the largest literals multiplied at the greatest depth
    overflow to inf (refused as infinite everywhere, never an OverflowError), the deepest
    signs do not recurse too far, and a value infinite at one design is an unmet
    constraint there."""
    big = f"{MAX_LITERAL:.0f}"
    product = " * ".join([big] * (MAX_EXPRESSION_DEPTH - 2)) + " * panel.span"
    assert len(product) <= MAX_EXPRESSION_CHARS
    refused(problem_from_dict, with_expression(product), "has no finite value")
    deepest = "-" * (MAX_EXPRESSION_DEPTH - 2) + "panel.span"
    ok = {"status": "ok", "message": "", "metrics": {"mean_speed_m_s": 0.1}}
    for text, check in [(deepest, math.isfinite), ("1 / (panel.span - 0.05)", math.isnan)]:
        problem = problem_from_dict(with_expression(text))
        score = problem.score({"panel.span": 0.05}, [ok, ok])
        assert check(score.values[0]), (text, score)
    assert score.slacks[0] == math.inf and not score.feasible


# ------------------------------------------------ class 2: values checked once, before runs

def test_a_scenario_no_run_can_take_is_refused_once_naming_it():
    doc = {**DESIGN, "scenarios": {"modes": ["straight"], "frequencies": [0.75, 1e9]}}
    refused(problem_from_dict, doc, "scenarios: straight@1e+09Hz: run: would need")
    sens = {**SENS, "metric": [{"name": "mean_speed_m_s", "frequencies": [1e9]}]}
    refused(sensitivity_from_dict, sens, "metric: straight@1e+09Hz: run: would need")


@pytest.mark.parametrize("build, doc", [(problem_from_dict, DESIGN),
                                        (sensitivity_from_dict, SENS)])
def test_a_fixed_duration_no_run_can_hold_is_refused_before_any_run(build, doc):
    refused(build, {**doc, "fixed": {"run": {"duration": 1e9}}}, "run.duration")
    # too short to settle at the scenario's frequency: refused too, not run per design
    refused(build, {**doc, "fixed": {"run": {"duration": 0.5}}}, "too short")


def test_an_expression_with_no_value_at_any_design_is_refused():
    refused(problem_from_dict, with_expression("panel.span / 0"),
            "constraint[1].expression: 'panel.span / 0' has no finite value")
    refused(problem_from_dict, with_expression("panel.span / (panel.span - panel.span)"),
            "has no finite value")
    # infinite only at the low end (span = 0.05): a result for that design, not a mistake
    problem_from_dict(with_expression("1 / (panel.span - 0.05)"))


# ---------------------------------------------------------------- class 1: sizes and cost

@pytest.mark.parametrize(("algorithm", "path"), [
    ({"population": 8, "budget": 10**12}, "algorithm.budget"),
    ({"population": 10**12}, "algorithm.population"),  # the budget defaults to 10 of them
    ({"population": 8, "budget": MAX_POINTS // 2 + 1}, "algorithm.budget"),  # 2 scenarios
])
def test_a_design_study_too_large_to_hold_is_refused(algorithm, path):
    refused(problem_from_dict, {**DESIGN, "algorithm": algorithm},
            f"{path}: ")


def test_the_largest_design_study_that_fits_is_accepted():
    doc = {**DESIGN, "algorithm": {"population": 8, "budget": MAX_POINTS // 2}}
    assert problem_from_dict(doc).runs() == MAX_POINTS


def test_a_sensitivity_study_too_large_to_hold_is_refused():
    # Sobol': N (D + 2) samples of one run each: 4 x 33334 = 133 336 rows
    params = [{"key": f"fin_hydro.{k}", "low": 0.5, "high": 2.5}
              for k in ("drag_coefficient", "inertia_coefficient")]
    doc = {**SENS, "parameter": params, "method": {"samples": 33_334}}
    refused(sensitivity_from_dict, doc, "method.samples: 133336 samples (33334 x 4")
    assert sensitivity_from_dict({**doc, "method": {"samples": 25_000}}).n_samples == MAX_POINTS


def test_the_cost_is_the_sweeps_estimate():
    sweep = Sweep({"drive.frequency": [0.5, 0.75, 1.0]}, fixed={"run.duration": 30.0})
    assert simulated_hours(3 * 30.0, 2) == estimate_hours(sweep.points, 2)


@pytest.mark.parametrize("command", ["optimize", "sensitivity"])
def test_the_cli_refuses_a_long_study_before_it_writes(tmp_path, command):
    """Weeks of runs (1e7 s simulated per run) are refused under the default --max-hours,
    and the refusal names --yes; a cluster's size is not known, so --scheduler skips it
    (and then fails on the scheduler, still before writing)."""
    doc = DESIGN if command == "optimize" else SENS
    path = tmp_path / "F.toml"
    path.write_text(toml.dumps({**doc, "fixed": {"run": {"duration": 1e7,
                                                         "sample_rate": 0.1}}}))
    out = tmp_path / "out"
    result = CliRunner().invoke(cli.app, [command, str(path), "--out", str(out),
                                          "--no-progress"])
    assert result.exit_code == 2, result.output
    line = result.output.strip()
    assert "\n" not in line and "would take about" in line and "--yes" in line, line
    assert "more than --max-hours 24" in line
    assert not out.exists()


def test_the_cli_refuses_a_budget_too_large_to_hold(tmp_path):
    path = tmp_path / "F.toml"
    path.write_text(toml.dumps(DESIGN))
    result = CliRunner().invoke(cli.app, ["optimize", str(path), "--out",
                                          str(tmp_path / "out"), "--budget", str(10**9)])
    assert result.exit_code == 2 and "--budget: 1000000000 designs x 2 run(s)" in result.output
    assert not (tmp_path / "out").exists()


def test_the_reference_runs_counted_are_the_runs_the_report_makes(monkeypatch):
    from foldfin.design import report
    from foldfin.design.problem import Score

    made = []

    def score_at(problem, configs, *args):
        made.extend(configs)
        return Score((0.1,), (0.0,), "ok", "")

    monkeypatch.setattr(report, "_score_at", score_at)
    doc = {**DESIGN, "scenarios": {"modes": ["straight", "turn-left"],
                                   "frequencies": [0.75, 1.0]}}
    problem = problem_from_dict(doc)
    report.reference_designs(problem, None)
    assert report.reference_runs(problem) == len(made) == 4 + 4 * 5 * 2
