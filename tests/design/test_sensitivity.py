"""``foldfin sensitivity``: indices that see what a metric cannot depend on, resume, refusals."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.design.sensitivity import run_sensitivity, sensitivity_from_dict

MORRIS = {
    "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 8.0}},
    "parameter": [
        # the yaw's added inertia: in straight swimming the mirrored fins leave the yaw at
        # exactly zero, so the speed cannot depend on it at all
        {"key": "body_hydro.added_inertia_z", "low": 0.001, "high": 0.01},
        # (below about 1.1 the 8 s run at 1.5 Hz does not settle)
        {"key": "fin_hydro.drag_coefficient", "low": 1.2, "high": 2.5},
    ],
    "metric": [{"name": "mean_speed_m_s", "mode": "straight", "frequencies": [1.5]}],
    "method": {"name": "morris", "samples": 4, "seed": 3, "resamples": 50},
}


def test_morris_sees_that_straight_speed_ignores_the_yaw_inertia(tmp_path):
    problem = sensitivity_from_dict(MORRIS)
    result = run_sensitivity(problem, tmp_path / "s.sqlite", workers=1)
    assert result.n_runs == 4 * 3  # r (D + 1) samples, one run each
    mu = {r["parameter"]: r["value"] for r in result.rows if r["index"] == "mu_star"}
    # the yaw inertia enters only the mass matrix's yaw row: it changes the solve's
    # round-off, hence the adaptive solver's steps, hence the speed at the solver's tolerance
    # (rtol 1e-6 x 0.14 m/s, over a step of 2/3 of the range: ~2e-7, as measured); 1e-5
    # leaves 50 times that, and the strips' drag's effect (~1e-2) is 1000 times above it
    assert mu["body_hydro.added_inertia_z"] < 1e-5
    # the strips' drag moves the speed: an effect far above round-off
    assert mu["fin_hydro.drag_coefficient"] > 1e-4
    again = run_sensitivity(problem, tmp_path / "s.sqlite", workers=1)
    assert again.n_computed == 0 and again.rows == result.rows


def test_sobol_indices_come_with_intervals_and_the_cli_writes_them(tmp_path):
    doc = {**MORRIS, "method": {"name": "sobol", "samples": 4, "seed": 1, "resamples": 50}}
    path = tmp_path / "SENS.toml"
    from foldfin.formats import toml

    path.write_text(toml.dumps(doc))
    out = tmp_path / "out"
    result = CliRunner().invoke(cli.app, ["sensitivity", str(path), "--out", str(out),
                                          "--workers", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    lines = (out / "indices.csv").read_text().splitlines()
    assert lines[0] == "metric,parameter,index,value,confidence"
    rows = [line.split(",") for line in lines[1:]]
    assert {r[2] for r in rows} == {"S1", "ST"} and len(rows) == 4
    total = {r[1]: float(r[3]) for r in rows if r[2] == "ST"}
    # round-off only (see above): a share of the variance of ~1e-11, where the drag has ~1
    assert total["body_hydro.added_inertia_z"] < 1e-6 < 0.1 < total["fin_hydro.drag_coefficient"]
    assert (out / "report.html").exists() and (out / "figures" / "indices.png").exists()


@pytest.mark.parametrize(("change", "words"), [
    ({"parameter": [{"key": "body.colour", "low": 0, "high": 1}]},
     "parameter[1].key: 'body.colour': unknown key"),
    ({"parameter": [{"key": "fin_hydro.quadrature_points", "low": 2, "high": 8}]},
     "parameter[1].key: fin_hydro.quadrature_points is not a real number field"),
    ({"parameter": [{"key": "joint.k_soft", "low": 1e-3, "high": 1e-4}]},
     "parameter[1]: low (0.001) must be below high (0.0001)"),
    ({"parameter": [{"key": "joint.k_soft", "low": -1e-3, "high": 1e-3}]},
     "parameter[1].low: expected a number > 0"),
    ({"metric": [{"name": "speed"}]}, "metric[1].name: expected one of mean_speed_m_s"),
    ({"metric": [{"name": "strouhal"}, {"name": "strouhal"}]},
     "metric[2]: strouhal in straight is declared twice"),
    ({"method": {"name": "fast"}}, "method.name: expected one of sobol, morris"),
    ({"method": {"samples": 1}}, "method.samples: expected an integer in [2, 100000]"),
    ({"parameter": []}, "parameter: expected at least 1 table(s), got 0"),
])
def test_a_bad_sensitivity_file_is_refused_in_one_line(change, words):
    with pytest.raises(ValueError) as info:
        sensitivity_from_dict({**MORRIS, **change}, "SENS.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("SENS.toml: ") and words in text, text


def test_an_empty_sensitivity_file_is_refused_saying_what_it_needs(tmp_path):
    from foldfin.design.sensitivity import load_sensitivity

    path = tmp_path / "SENS.toml"
    path.write_text("# nothing\n")
    with pytest.raises(ValueError, match=r"the file is empty; give at least one \[\[parameter"):
        load_sensitivity(path)


def test_a_variable_gives_one_configuration_through_a_design_and_a_sensitivity_file():
    """The one mapping ([0, 1] -> value) and the one builder (geometry through
    ``with_geometry``): a SENS.toml varying ``panel.span`` scales the panel as a DESIGN.toml
    does, not keeping the 3 g panel and the Table II inertias."""
    from foldfin.config.presets import get_config
    from foldfin.design import Scenario, problem_from_dict

    variables = [{"key": "panel.span", "low": 0.05, "high": 0.12},
                 {"key": "joint.k_soft", "low": 1e-4, "high": 1e-3, "log": True}]
    base = {"preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 8.0}}}
    design = problem_from_dict({**base, "variable": variables,
                                "scenarios": {"modes": ["straight"], "frequencies": [1.5]},
                                "objective": [{"metric": "mean_speed_m_s", "goal": "max"}]})
    sens = sensitivity_from_dict({**base, "parameter": variables, "metric": [
        {"name": "mean_speed_m_s", "mode": "straight", "frequencies": [1.5]}]})
    assert sens.parameters == design.variables
    u = [0.7, 0.3]
    [(mode, frequency, config)] = sens.configs(u)
    assert config == design.config(design.values(u), Scenario(mode, frequency))
    paper = get_config("paper", "T2").panel
    span = config.panel.span
    assert span == design.variables[0].value(0.7) and span != paper.span
    # a uniform plate of the same material and thickness: its mass follows the span (x L'/L;
    # rel 1e-12 is the round-off of that ratio) and so do the Table II inertias
    assert config.panel.mass == pytest.approx(paper.mass * span / paper.span, rel=1e-12)
    assert config.panel.inertia_l != paper.inertia_l


def test_sensitivity_accepts_a_geometry_key_that_is_no_stored_field():
    problem = sensitivity_from_dict({**MORRIS, "parameter": [
        {"key": "panel.thickness", "low": 5e-4, "high": 2e-3}]})
    [(_, _, thin)] = problem.configs([0.0])
    [(_, _, thick)] = problem.configs([1.0])
    # a plate four times as thick at the same size and density weighs four times as much
    assert thick.panel.mass == pytest.approx(4 * thin.panel.mass, rel=1e-12)


# the six-DOF robot at 2.5 Hz over 2.4 s (as tests/design/test_depth_objectives.py: a tenth
# of a second a run): the net buoyancy against the roll inertia, which straight swimming
# cannot feel (the mirrored fins leave the roll at zero)
DEPTH = {
    "preset": "paper", "fin": "T2",
    "fixed": {"body3d": {"dynamics": "six-dof"}, "run": {"duration": 2.4}},
    "parameter": [{"key": "body3d.net_buoyancy", "low": -0.01, "high": 0.01},
                  {"key": "body3d.inertia_x", "low": 0.0002, "high": 0.0004}],
    "metric": [{"name": "dive_rate_m_s", "mode": "straight", "frequencies": [2.5]}],
    "method": {"name": "morris", "samples": 2, "seed": 3, "resamples": 20},
}


def test_a_depth_metric_of_the_six_dof_robot_has_indices(tmp_path, spatial_kernels_compiled):
    problem = sensitivity_from_dict(DEPTH)
    assert problem.metrics[0].label == "dive_rate_m_s (m/s), straight at 2.5 Hz"
    result = run_sensitivity(problem, tmp_path / "s.sqlite", workers=1)
    assert result.failed == {"dive_rate_m_s@straight": 0}
    mu = {r["parameter"]: r["value"] for r in result.rows if r["index"] == "mu_star"}
    # the roll inertia enters the roll row only, and the mirrored fins keep the roll at zero:
    # the dive rate feels it only through the solve's round-off and the adaptive steps
    # (measured 1.2e-7 m/s); 1e-5 leaves 80 times that
    assert mu["body3d.inertia_x"] < 1e-5
    # 0.01 N of net buoyancy either way moves the dive rate (measured 2.3e-4 m/s over the
    # range): 2e-5 is ten times below it (a metric read from the wrong column, or a planar
    # run, has no dive rate at all and fails the assertion on `failed` above)
    assert mu["body3d.net_buoyancy"] > 2e-5


def test_a_depth_metric_of_a_planar_robot_is_refused_by_name():
    doc = {**DEPTH, "fixed": {"run": {"duration": 2.4}}}
    with pytest.raises(ValueError, match=r"SENS.toml: metric\[1\]\.name: dive_rate_m_s is a "
                       r"metric of the six-DOF robot, but the samples run body3d.dynamics = "
                       r"'planar'"):
        sensitivity_from_dict(doc, "SENS.toml")
