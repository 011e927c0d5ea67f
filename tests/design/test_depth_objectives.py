"""A DESIGN.toml's objectives and constraints on the depth metrics of a six-DOF robot: the
design scores each design with its own run's depth metrics, the store replays them bitwise,
and a planar robot is refused by name."""

from __future__ import annotations

import copy
import re

import pytest

from foldfin.design import problem_from_dict
from foldfin.design.optimize import optimize
from foldfin.sweep.task import run_point

# the six-DOF robot at 2.5 Hz over 2.4 s (six strokes, steady to 2 % from the fifth at
# these tilts: a tenth of a second of CPU a run), both shafts' directional angle searched
TINY = {
    "preset": "paper", "fin": "T2",
    "fixed": {"body3d": {"dynamics": "six-dof"}, "run": {"duration": 2.4}},
    "scenarios": {"modes": ["straight"], "frequencies": [2.5]},
    "variable": [{"key": "body3d.tilt_left", "low": 0.3, "high": 0.4},
                 {"key": "body3d.tilt_right", "low": 0.3, "high": 0.4}],
    "objective": [{"metric": "dive_rate_m_s", "goal": "min"},
                  {"metric": "heave_amplitude_m", "goal": "min"}],
    "constraint": [{"metric": "pitch_amplitude_rad", "max": 0.5}],
    "algorithm": {"name": "random", "population": 2, "budget": 2, "seed": 1},
}


def test_a_design_scores_its_runs_depth_metrics_and_the_store_replays_them(
        tmp_path, spatial_kernels_compiled):
    problem = problem_from_dict(TINY, "DESIGN.toml")
    assert [o.label for o in problem.objectives] == ["min mean dive_rate_m_s (m/s)",
                                                     "min mean heave_amplitude_m (m)"]
    store = tmp_path / "design.sqlite"
    result = optimize(problem, store)
    assert len(result.rows) == 2
    for row in result.rows:
        config = problem.config({v.key: row[v.key] for v in problem.variables},
                                problem.scenarios[0])
        direct = run_point(config.to_dict())
        assert direct["status"] == "ok", direct["message"]
        metrics = direct["metrics"]
        # the design's values are its own run's, bitwise (one scenario: the mean of one)
        assert row["dive_rate_m_s"].hex() == metrics["dive_rate_m_s"].hex()
        assert row["heave_amplitude_m"].hex() == metrics["heave_amplitude_m"].hex()
        assert row["constraint_1"].hex() == metrics["pitch_amplitude_rad"].hex()
        assert row["feasible"] == (metrics["pitch_amplitude_rad"] <= 0.5)
    # two tilts that differ score differently (a wrong column, a planar run, would not)
    assert result.rows[0]["dive_rate_m_s"] != result.rows[1]["dive_rate_m_s"]
    resumed = optimize(problem, store)
    assert resumed.n_computed == 0
    assert resumed.rows == result.rows  # bitwise floats, through the store's depth columns


@pytest.mark.parametrize("where, value, path", [
    ("objective", {"metric": "mean_pitch_rad", "goal": "min"}, "objective[3].metric"),
    ("constraint", {"metric": "roll_amplitude_rad", "max": 0.1}, "constraint[2].metric")])
def test_a_depth_metric_of_a_planar_robot_is_refused_by_name(where, value, path):
    doc = copy.deepcopy(TINY)
    doc["fixed"]["body3d"] = {"dynamics": "planar"}
    doc["variable"] = [{"key": "panel.span", "low": 0.06, "high": 0.1}]
    doc["objective"] = [{"metric": "mean_speed_m_s", "goal": "max"}]
    doc["constraint"] = [{"metric": "input_power_w", "max": 1.0}]
    doc[where] = [*doc[where], *([{"metric": "cost_of_transport_j_kg_m", "goal": "min"}]
                                 if where == "objective" else []), value]
    with pytest.raises(ValueError, match=re.escape(f"DESIGN.toml: {path}: {value['metric']} "
                                                   "is a metric of the six-DOF robot, but the "
                                                   "designs run body3d.dynamics = 'planar'")):
        problem_from_dict(doc, "DESIGN.toml")
    # the same file on the six-DOF robot reads, the depth metric in its place
    doc["fixed"]["body3d"] = {"dynamics": "six-dof"}
    problem = problem_from_dict(doc, "DESIGN.toml")
    assert getattr(problem, f"{where}s")[-1].metric == value["metric"]
