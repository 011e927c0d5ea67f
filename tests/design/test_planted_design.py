"""Design mechanisms checked against what they mean, with values that tell right from wrong:
the hypervolume's reference beyond the worst feasible design, the hinge bar's inertias as a
uniform bar's of the new length, a sensitivity parameter's coordinate 0 at its low end."""

from __future__ import annotations

import dataclasses
import math
import textwrap
import tomllib

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.design import problem_from_dict
from foldfin.design.optimize import optimize
from foldfin.design.sensitivity import sensitivity_from_dict
from foldfin.model.inertia import with_geometry

# Tolerances: rel 1e-12 to 1e-15 allow only the rounding of the few floating-point
# operations between the inputs and the value (a few ulp); each planted bug moves the
# value by far more (a swapped hinge axis by the margin the hinge test asserts).
DESIGN = textwrap.dedent("""
    title = "reference point"
    preset = "paper"
    fin = "T2"
    [fixed]
    run.duration = 6.0
    [[variable]]
    key = "drive.eps_p"
    low = 1.0
    high = 4.0
    [scenarios]
    frequencies = [1.5]
    [[objective]]
    metric = "mean_speed_m_s"
    goal = "max"
    [[objective]]
    metric = "cost_of_transport_j_kg_m"
    goal = "min"
    [algorithm]
    name = "random"
    population = 4
    budget = 4
    seed = 3
""")


def test_the_hypervolume_reference_lies_a_tenth_of_the_range_beyond_the_worst_design():
    problem = problem_from_dict(tomllib.loads(DESIGN))
    result = optimize(problem, None, workers=1)
    table = result.table()
    feasible = table["feasible"].to_numpy(dtype=bool)
    assert feasible.sum() >= 2
    # the objectives as minimised: a speed to maximise enters negated
    f = np.column_stack([-table["mean_speed_m_s"].to_numpy(),
                         table["cost_of_transport_j_kg_m"].to_numpy()])[feasible]
    worst, best = f.max(axis=0), f.min(axis=0)
    assert np.all(worst > best)  # four different designs: a range in each objective
    expected = worst + 0.1 * (worst - best)
    np.testing.assert_allclose(result.reference_point, expected, rtol=1e-12)
    # every feasible design dominates it, so each adds volume: a positive hypervolume
    assert np.all(f < np.asarray(result.reference_point))
    assert result.convergence[-1][1] > 0


def test_with_geometry_scales_each_hinge_inertia_as_a_uniform_bar_about_its_own_axis():
    base = get_config("paper", "T2")
    table = dataclasses.replace(base, options=dataclasses.replace(base.options, inertia="table"))
    new = with_geometry(table, root_offset=2.5 * base.hinge.root_offset)
    ratio = new.hinge_length / base.hinge_length
    assert new.hinge.mass == pytest.approx(base.hinge.mass * ratio, rel=1e-14)
    # a bar of fixed cross-section (height b_H, thickness t) and length l: its inertia about
    # the span axis, m (b_H^2 + t^2) / 12, grows with the mass alone; about the normal,
    # m (l^2 + b_H^2) / 12, with the mass and the new length. Table II puts the first in
    # inertia_l, the second in inertia_w (part_inertias' "table" axes)
    b = base.hinge.width
    t = base.hinge.mass / (base.panel.density * base.hinge_length * b)
    l0, l1 = base.hinge_length, new.hinge_length
    assert new.hinge.inertia_l == pytest.approx(base.hinge.inertia_l * ratio, rel=1e-12)
    assert new.hinge.inertia_w == pytest.approx(
        base.hinge.inertia_w * ratio * (l1 ** 2 + b ** 2) / (l0 ** 2 + b ** 2), rel=1e-12)
    # the two axes' ratios differ here by far more than the tolerance (about z the ratio
    # would be ratio (l1^2 + t^2) / (l0^2 + t^2)), so swapping an axis is seen
    about_z = ratio * (l1 ** 2 + t ** 2) / (l0 ** 2 + t ** 2)
    assert abs(about_z / (ratio * (l1 ** 2 + b ** 2) / (l0 ** 2 + b ** 2)) - 1) > 1e-6


SENS = {
    "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 8.0}},
    "parameter": [{"key": "fin_hydro.drag_coefficient", "low": 1.2, "high": 2.5},
                  {"key": "actuator.damping", "low": 5e-5, "high": 5e-4, "log": True}],
    "metric": [{"name": "mean_speed_m_s", "mode": "straight", "frequencies": [1.5]}],
    "method": {"name": "morris", "samples": 4, "seed": 3},
}


@pytest.mark.parametrize(("u", "drag", "damping"), [
    (0.0, 1.2, 5e-5),
    (1.0, 2.5, 5e-4),
    (0.25, 1.2 + 0.25 * 1.3, math.exp(math.log(5e-5) + 0.25 * math.log(10.0))),
])
def test_a_sensitivity_parameter_runs_from_low_at_zero_to_high_at_one(u, drag, damping):
    problem = sensitivity_from_dict(SENS)
    assert [(p.low, p.high) for p in problem.parameters] == [(1.2, 2.5), (5e-5, 5e-4)]
    ((mode, frequency, config),) = problem.configs([u, u])
    assert (mode, frequency) == ("straight", 1.5)
    assert config.fin_hydro.drag_coefficient == pytest.approx(drag, rel=1e-14)
    assert config.actuator.damping == pytest.approx(damping, rel=1e-12)
