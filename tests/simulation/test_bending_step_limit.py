"""An explicit method's stability limit on the bending panels (``simulation.bending_step_limit``)
and the failures it explains: a fixed step above it diverges and the message says so; one
below it runs; an adaptive run held at it names it; other failures keep their own cause."""

import re

import pytest

from foldfin.config import get_config
from foldfin.simulation import bending_step_limit, simulate

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

# four strokes at 3 Hz: the shortest run the scenario allows, 4/3 s
TPU4 = get_config("paper").with_overrides({"panel.segments": 4, "panel.material": "TPU",
                                           "drive.frequency": 3.0, "run.duration": 4 / 3})


def test_rk4_diverges_above_the_limit_and_runs_below_it():
    rk4 = TPU4.with_overrides({"solver.method": "rk4"})
    limit = bending_step_limit(rk4)
    assert limit.method == "rk4" and 4000 < limit.frequency < 8000  # the chain's top mode
    # 1.2 times the limit grows the top mode by |R| = 3.5 a step: diverged within tens of steps
    above = simulate(rk4.with_overrides({"solver.dt": 1.2 * limit.h_max}))
    assert above.status == "failed"
    assert "exceeds solver.max_rate" in above.message
    assert "is above the stability limit" in above.message and "lower solver.dt" in above.message
    assert "'ros34pw2'" in above.message
    # the limit the message names is the one at the failing state: within a few per cent of
    # the start's (the mass matrix turns with the fins)
    named = float(re.search(r"rk4 steps of at most ([0-9.e+-]+) s", above.message).group(1))
    assert named == pytest.approx(limit.h_max, rel=0.1)
    # 0.9 times the limit: every mode decays, and the run ends
    below = simulate(rk4.with_overrides({"solver.dt": 0.9 * limit.h_max}))
    assert below.status == "success", below.message


def test_an_adaptive_run_held_at_the_limit_names_it():
    # a panel as stiff as steel: DOPRI5 steps near 4e-6 s whatever the tolerance, and a budget
    # of 2000 attempts a cycle stops it in the first stroke
    steel = TPU4.with_overrides({"panel.youngs_modulus": 2.0e11, "solver.rtol": 1e-4,
                                 "solver.atol": 1e-6, "solver.max_steps_per_cycle": 2000})
    run = simulate(steel)
    assert run.status == "failed"
    assert "dopri5's steps are held at its stability limit" in run.message
    assert "set solver.method = 'ros34pw2'" in run.message
    assert "panel.modes = 1" in run.message


def test_a_run_held_by_its_tolerance_keeps_the_plain_cause():
    # one kept mode allows DOPRI5 steps of 3.6 ms; at rtol 1e-11 it steps near 4e-5 s (measured),
    # so the budget runs out for the tolerance, not for stability
    tight = TPU4.with_overrides({"panel.modes": 1, "solver.rtol": 1e-11, "solver.atol": 1e-13,
                                 "solver.max_steps_per_cycle": 300})
    run = simulate(tight)
    assert run.status == "failed"
    assert "the equations are stiff" in run.message and "stability limit" not in run.message


def test_the_limit_refuses_what_has_none():
    with pytest.raises(ValueError, match="panel.segments: rigid panels have no bending modes"):
        bending_step_limit(get_config("paper"))
    with pytest.raises(ValueError, match="solver.method: 'ros34pw2' is linearly implicit"):
        bending_step_limit(TPU4.with_overrides({"solver.method": "ros34pw2"}))


def test_the_six_dof_robot_at_the_planar_start_has_the_planar_limit():
    # the six-DOF engine at the planar start (level, at depth, still) carries the same panels
    # on the same mass matrix in the plane of the stroke: the same fastest mode to 1e-7
    # (measured 5e-9), and a limit within 1e-5 (measured 1.4e-7: the six-DOF body's heave,
    # roll and pitch, free in the Schur complement, move the modes' damping slightly)
    planar = bending_step_limit(TPU4)
    spatial = bending_step_limit(TPU4.with_overrides({"body3d.dynamics": "six-dof"}))
    assert spatial.frequency == pytest.approx(planar.frequency, rel=1e-7)
    assert spatial.h_max == pytest.approx(planar.h_max, rel=1e-5)
