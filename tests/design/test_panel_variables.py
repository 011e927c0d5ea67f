"""The panel's material, thickness and segments as design variables, and the flexible-panel
example (examples/design_flexible.toml)."""

import copy
import csv
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from foldfin import cli
from foldfin.config.materials import MATERIALS
from foldfin.config.presets import get_config
from foldfin.design import load_design, problem_from_dict
from foldfin.model.inertia import with_geometry
from foldfin.sweep.task import run_point

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "design_flexible.toml"

PANEL = {
    "preset": "paper", "fin": "T2",
    "fixed": {"run": {"duration": 12.0}},
    "variable": [{"key": "panel.material", "choices": ["PLA", "TPU", "silicone", "PET"]},
                 {"key": "panel.thickness", "low": 2e-4, "high": 2e-3, "log": True},
                 {"key": "panel.segments", "choices": [1, 3, 4]}],
    "objective": [{"metric": "mean_speed_m_s", "goal": "max"}],
}


def _with(**changes):
    doc = copy.deepcopy(PANEL)
    doc.update(changes)
    return doc


def test_a_material_choice_fills_its_table_and_the_thickness_is_applied_after_it():
    problem = problem_from_dict(PANEL)
    base = get_config("paper", "T2").with_overrides({"run.duration": 12.0})
    config = problem.config({"panel.material": "TPU", "panel.thickness": 8e-4,
                             "panel.segments": 3})
    tpu = MATERIALS["TPU"]
    assert (config.panel.material, config.panel.segments) == ("TPU", 3)
    assert (config.panel.youngs_modulus, config.panel.density, config.panel.loss_factor) == (
        tpu.youngs_modulus, tpu.density, tpu.loss_factor)
    # the mass is TPU's density on the given thickness (not PLA's: the thickness comes after
    # the material); 1e-12: the product and the quotient's round-off
    assert config.panel.mass == pytest.approx(tpu.density * config.panel.area * 8e-4,
                                              rel=1e-12)
    assert config.panel.thickness == pytest.approx(8e-4, rel=1e-12)
    assert config == with_geometry(base.with_overrides({"panel.material": "TPU",
                                                        "panel.segments": 3}), thickness=8e-4)


def test_a_material_alone_keeps_the_bases_thickness_and_mass_follows_its_density():
    doc = _with(variable=[PANEL["variable"][0], PANEL["variable"][2]])
    base = get_config("paper", "T2")
    config = problem_from_dict(doc).config({"panel.material": "silicone",
                                            "panel.segments": 4})
    # 1e-12: mass / (density area) round-off
    assert config.panel.thickness == pytest.approx(base.panel.thickness, rel=1e-12)
    assert config.panel.mass == pytest.approx(base.panel.mass * 1100.0 / 1209.0, rel=1e-12)
    assert config.panel.youngs_modulus == MATERIALS["silicone"].youngs_modulus


def test_the_optimisers_coordinate_picks_each_material_and_segment_count():
    problem = problem_from_dict(PANEL)
    picked = [problem.values([u, 0.5, u]) for u in (0.0, 0.3, 0.6, 0.99)]
    assert [v["panel.material"] for v in picked] == ["PLA", "TPU", "silicone", "PET"]
    assert [v["panel.segments"] for v in picked] == [1, 1, 3, 4]
    assert all(type(v["panel.segments"]) is int for v in picked)
    # the geometric mean of 0.2 and 2 mm; 1e-12: exp(log) round-off
    assert picked[0]["panel.thickness"] == pytest.approx(2e-4 * 10 ** 0.5, rel=1e-12)


BAD = [
    (_with(variable=[{"key": "panel.material", "choices": ["PLA", "wood"]}]),
     "variable[1].choices[2]: expected one of PLA, TPU, silicone, PET, custom, got 'wood'"),
    (_with(variable=[{"key": "panel.material", "low": 0, "high": 1}]),
     "variable[1]: panel.material is not a number: give its choices"),
    (_with(variable=[{"key": "panel.segments", "choices": [1, 3.5]}]),
     "variable[1].choices[2]: expected an integer, got 3.5"),
    # 13 (above the 12 segments allowed) is at neither corner: the per-choice check names it
    (_with(variable=[{"key": "panel.segments", "choices": [1, 13, 4]}]),
     "variable[1].choices[2]: 13: the design with it (the other variables at their low end) cannot "
     "be built or run: panel.segments: must be from 1 to"),
    (_with(variable=[PANEL["variable"][0], {"key": "panel.density", "low": 900.0,
                                            "high": 1400.0}]),
     "variable[2].key: panel.density is set on each design by the variable panel.material "
     "(variable[1]): drop one of them"),
    (_with(fixed={"panel": {"youngs_modulus": 1e9}}),
     "fixed.panel.youngs_modulus: 1000000000.0 conflicts with the variable panel.material "
     "(variable[1]), which sets panel.youngs_modulus on each design: drop one of them"),
    (_with(variable=[PANEL["variable"][1], {"key": "panel.mass", "low": 1e-3,
                                            "high": 5e-3}]),
     "variable[2].key: panel.mass is set on each design by the variable panel.thickness"),
    (_with(fixed={"options": {"inertia": "table"}}),
     "variable: the design at every variable's high end cannot be built or run: "
     "options.inertia: a panel of panel.segments > 1"),
]


@pytest.mark.parametrize(("doc", "words"), BAD, ids=[str(i) for i in range(len(BAD))])
def test_a_bad_panel_variable_is_refused_in_one_line_naming_the_table(doc, words):
    with pytest.raises(ValueError) as info:
        problem_from_dict(doc, "DESIGN.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("DESIGN.toml: "), text
    assert words in text, (words, text)


def test_the_examples_power_budget_is_the_rigid_t2s_at_its_own_drive():
    problem = load_design(EXAMPLE)
    assert [v.key for v in problem.variables] == ["panel.material", "panel.thickness",
                                                  "panel.segments"]
    assert problem.variables[0].choices == ("PLA", "TPU", "silicone", "PET")
    assert problem.variables[2].choices == (1, 4)
    (budget,) = problem.constraints
    assert budget.metric == "input_power_w"
    rigid = run_point(problem.config({}, problem.scenarios[0]).to_dict())
    assert rigid["status"] == "ok", rigid["message"]
    power = rigid["metrics"]["input_power_w"]
    # the budget holds the rigid T2 itself and is its power rounded up in the sixth digit:
    # a changed duration, drive or model moves the power by far more than 1e-6 W
    assert power <= budget.max < power + 1e-6


def test_the_example_runs_at_a_small_size(tmp_path):
    # examples/design_flexible.toml as shipped but for its size: one generation of two
    # designs, on the two cheap bending materials and panels of at most 1 mm (a run's cost
    # grows with the first bending frequency: a PLA or PET n = 4 run takes ten times theirs)
    text = EXAMPLE.read_text()
    small = (text.replace("population = 12", "population = 2").replace("budget = 48", "budget = 2")
             .replace('choices = ["PLA", "TPU", "silicone", "PET"]',
                      'choices = ["TPU", "silicone"]')
             .replace("choices = [1, 4]", "choices = [4, 1]")
             .replace("low = 0.0002\nhigh = 0.002", "low = 0.0004\nhigh = 0.001"))
    assert small.count("population = 2\nbudget = 2\n") == 1 and small.count("[4, 1]") == 1
    assert '["TPU", "silicone"]' in small and "high = 0.001\n" in small
    design = tmp_path / "design_flexible.toml"
    design.write_text(small)
    out = tmp_path / "out"
    result = CliRunner().invoke(cli.app, ["optimize", str(design), "--out", str(out),
                                          "--workers", "1", "--no-progress", "--no-report"],
                                prog_name="foldfin")
    assert result.exit_code in (0, 1), result.output
    with open(out / "designs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2
    assert {r["panel.material"] for r in rows} <= {"TPU", "silicone"}
    assert {r["panel.segments"] for r in rows} <= {"1", "4"}
    assert all(r["status"] in ("ok", "infeasible") for r in rows)
    assert tomllib.loads(small)["constraint"][0]["max"] == 0.078821
