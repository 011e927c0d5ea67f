"""The design problem of a DESIGN.toml: its variables, configurations, scores and refusals."""

import math
import textwrap

import pytest

from foldfin.config.presets import get_config
from foldfin.design import Constraint, Scenario, Variable, load_design, problem_from_dict
from foldfin.model.inertia import with_geometry

GOOD = {
    "title": "t", "preset": "paper", "fin": "T2",
    "fixed": {"run": {"duration": 12.0}},
    "variable": [{"key": "panel.span", "low": 0.05, "high": 0.12},
                 {"key": "joint.k_soft", "low": 1e-4, "high": 1e-3, "log": True},
                 {"key": "options.soft_side",
                  "choices": ["recovery-trailing", "power-trailing"]}],
    "scenarios": {"modes": ["straight"], "frequencies": [0.75, 1.0]},
    "objective": [{"metric": "mean_speed_m_s", "goal": "max"},
                  {"metric": "cost_of_transport_j_kg_m", "goal": "min"}],
    "constraint": [{"metric": "input_power_w", "max": 0.1},
                   {"expression": "panel.tip_chord - 2 * panel.span", "max": 0.0}],
    "algorithm": {"name": "nsga2", "population": 8, "budget": 16, "seed": 3},
}


def outcome(status="ok", **metrics):
    return {"status": status, "message": "" if status == "ok" else "the run failed",
            "metrics": metrics}


def test_a_variable_maps_the_unit_interval_onto_its_range():
    assert Variable("x", 2.0, 4.0).value(0.25) == 2.5
    # uniform in the logarithm: the middle is the geometric mean
    assert Variable("x", 1e-4, 1e-2, log=True).value(0.5) == pytest.approx(1e-3, rel=1e-12)
    assert Variable("x", 1.0, 8.0, integer=True).value(0.5) == 4  # 4.5 rounds to even
    choice = Variable("x", choices=("a", "b", "c"))
    assert [choice.value(u) for u in (0.0, 0.33, 0.34, 0.99, 1.0)] == ["a", "a", "b", "c",
                                                                         "c"]
    assert Variable("x", 2.0, 4.0).value(1.7) == 4.0  # clipped to the range


def test_a_designs_configuration_follows_its_geometry_scenario_and_fixed_values():
    problem = problem_from_dict(GOOD)
    values = {"panel.span": 0.1, "joint.k_soft": 5e-4, "options.soft_side": "power-trailing"}
    config = problem.config(values, Scenario("turn-left", 1.25))
    base = get_config("paper", "T2")
    want = with_geometry(base.with_overrides({"run.duration": 12.0, "joint.k_soft": 5e-4,
                                              "options.soft_side": "power-trailing"}),
                         span=0.1)
    assert config == want.with_overrides({"drive.mode": "turn-left",
                                          "drive.frequency": 1.25})
    # the panel's mass followed its span: 3 g x 0.1 / 0.08
    assert config.panel.mass == pytest.approx(base.panel.mass * 0.1 / 0.08, rel=1e-12)
    assert problem.scenarios == (Scenario("straight", 0.75), Scenario("straight", 1.0))


def test_a_score_aggregates_over_the_scenarios_and_measures_the_slacks():
    problem = problem_from_dict(GOOD)
    values = problem.values([0.5, 0.5, 0.0])
    score = problem.score(values, [
        outcome(mean_speed_m_s=0.10, cost_of_transport_j_kg_m=2.0, input_power_w=0.05),
        outcome(mean_speed_m_s=0.20, cost_of_transport_j_kg_m=4.0, input_power_w=0.15)])
    assert score.objectives == pytest.approx((0.15, 3.0))  # the means of the two scenarios
    # input power aggregated by its default, the max: 0.15 - 0.1 over the budget
    span = 0.05 + 0.5 * 0.07
    assert score.slacks == pytest.approx((0.05, 0.04 - 2 * span))
    assert score.status == "ok" and not score.feasible
    within = problem.score(values, [outcome(mean_speed_m_s=0.1, cost_of_transport_j_kg_m=2.0,
                                            input_power_w=0.05)] * 2)
    assert within.feasible


def test_a_failed_or_unmeasured_scenario_makes_the_design_infeasible():
    problem = problem_from_dict(GOOD)
    values = problem.values([0.5, 0.5, 0.0])
    good = outcome(mean_speed_m_s=0.1, cost_of_transport_j_kg_m=2.0, input_power_w=0.05)
    score = problem.score(values, [good, outcome("failed")])
    assert not score.feasible and score.status == "infeasible"
    assert score.message == "straight@1Hz: failed: the run failed"
    unmeasured = problem.score(values, [good, outcome(mean_speed_m_s=None,
                                                      cost_of_transport_j_kg_m=2.0,
                                                      input_power_w=0.05)])
    assert not unmeasured.feasible and math.isnan(unmeasured.objectives[0])


def test_constraint_slack_is_the_distance_outside_its_bounds():
    c = Constraint(metric="input_power_w", min=0.01, max=0.1)
    assert c.slack(0.05) == pytest.approx(-0.04)  # inside: the nearer bound's distance
    assert c.slack(0.2) == pytest.approx(0.1)
    assert c.slack(0.0) == pytest.approx(0.01)
    assert c.slack(math.nan) == math.inf


def test_the_definition_hash_follows_what_determines_the_results():
    base = problem_from_dict(GOOD).definition_hash
    retitled = problem_from_dict({**GOOD, "title": "another"}).definition_hash
    assert retitled == base
    wider = {**GOOD, "variable": [{**GOOD["variable"][0], "high": 0.13}, *GOOD["variable"][1:]]}
    assert problem_from_dict(wider).definition_hash != base
    reseeded = {**GOOD, "algorithm": {**GOOD["algorithm"], "seed": 4}}
    assert problem_from_dict(reseeded).definition_hash != base


def _with(**changes):
    doc = {**GOOD}
    for key, value in changes.items():
        doc[key] = value
    return doc


V0 = GOOD["variable"][0]
O0 = GOOD["objective"][0]
BAD = [
    (_with(variable=[{"key": "panel.colour", "low": 0, "high": 1}]),
     "variable[1].key: 'panel.colour': unknown key"),
    (_with(variable=[{**V0, "low": 0.12, "high": 0.05}]),
     "variable[1]: low (0.12) must be below high (0.05)"),
    (_with(variable=[{**V0, "low": 0.05, "high": 0.05}]),
     "variable[1]: low (0.05) must be below high (0.05)"),
    (_with(variable=[{"key": "panel.span", "low": 0.05}]), "variable[1].high: missing"),
    (_with(variable=[{**V0, "low": -0.05}]), "variable[1].low: expected a number > 0"),
    (_with(variable=[{**V0, "log": True, "low": 0.05}, {"key": "joint.k_soft", "low": 0.0,
                                                         "high": 1e-3, "log": True}]),
     "variable[2].low: expected a number > 0, got 0.0"),
    (_with(variable=[V0, V0]), "variable[2].key: panel.span is declared twice"),
    (_with(variable=[{**V0, "choices": [0.05, 0.1]}]), "variable[1]: give choices or low"),
    (_with(variable=[{"key": "options.soft_side", "low": 0, "high": 1}]),
     "variable[1]: options.soft_side is not a number: give its choices"),
    (_with(variable=[{"key": "options.soft_side", "choices": ["recovery-trailing", "sideways"]}]),
     "variable[1].choices[2]: expected one of recovery-trailing, power-trailing"),
    (_with(variable=[{"key": "fin_hydro.quadrature_points", "low": 2, "high": 8,
                      "integer": False}]),
     "variable[1].integer: fin_hydro.quadrature_points is an integer field"),
    (_with(fixed={"panel": {"span": 0.1}}), "variable[1].key: panel.span is both fixed"),
    (_with(variable=[]), "variable: expected at least 1 table(s), got 0"),
    (_with(objective=[{"metric": "speed", "goal": "max"}]),
     "objective[1].metric: expected one of mean_speed_m_s"),
    (_with(objective=[O0, O0]), "objective[2].metric: mean_speed_m_s is an objective twice"),
    (_with(objective=[{"metric": "mean_speed_m_s", "goal": "fastest"}]),
     "objective[1].goal: expected one of min, max"),
    (_with(constraint=[{"metric": "peak_power", "max": 1.0}]),
     "constraint[1].metric: expected one of mean_speed_m_s"),
    (_with(constraint=[{"metric": "input_power_w"}]), "constraint[1]: give min, max or both"),
    (_with(constraint=[{"metric": "input_power_w", "min": 0.2, "max": 0.1}]),
     "constraint[1]: min (0.2) must be below max (0.1)"),
    (_with(constraint=[{"expression": "__import__('os').getcwd()", "max": 0.0}]),
     "constraint[1].expression: only numbers, section.field names and + - * / are allowed"),
    (_with(constraint=[{"expression": "panel.width - 1", "max": 0.0}]),
     "constraint[1].expression: 'panel.width' is not a section.field of the configuration"),
    (_with(constraint=[{"expression": "span * 2", "max": 0.0}]),
     "constraint[1].expression: 'span' is not a section.field of the configuration"),
    (_with(algorithm={"population": 16, "budget": 8}),
     "algorithm.budget: 8 evaluations are fewer than one generation (population = 16)"),
    (_with(objective=[O0, {"metric": "strouhal", "goal": "min"},
                      {"metric": "input_power_w", "goal": "min"}]),
     "algorithm.name: nsga2 is for one or two objectives, here 3"),
    (_with(algorithm={"name": "cmaes"}), "algorithm.name: expected one of nsga2"),
    (_with(scenarios={"modes": ["straight", "straight"]}),
     "scenarios: a mode or a frequency appears twice"),
    # a 1 mm tip chord is thinner than the 1.24 mm plate: the low corner cannot be built
    (_with(variable=[{"key": "panel.tip_chord", "low": 0.001, "high": 0.04}]),
     "variable: the design at every variable's low end cannot be built"),
]


@pytest.mark.parametrize(("doc", "words"), BAD, ids=[str(i) for i in range(len(BAD))])
def test_a_bad_design_file_is_refused_in_one_line_naming_the_field(doc, words):
    with pytest.raises(ValueError) as info:
        problem_from_dict(doc, "DESIGN.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("DESIGN.toml: "), text
    assert words in text, (words, text)


def test_load_design_reads_a_file_and_refuses_an_empty_one(tmp_path):
    path = tmp_path / "DESIGN.toml"
    path.write_text(textwrap.dedent("""
        [[variable]]
        key = "drive.eps_t"
        low = 0.5
        high = 2.0
        [[objective]]
        metric = "mean_speed_m_s"
        goal = "max"
    """))
    problem = load_design(path)
    assert problem.algorithm == "nsga2" and problem.budget == 10 * problem.population
    assert problem.scenarios == (Scenario("straight", get_config().drive.frequency),)
    path.write_text("# nothing\n")
    with pytest.raises(ValueError, match="the file is empty"):
        load_design(path)
