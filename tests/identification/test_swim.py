"""A swim experiment prepared and compared apart from the fit, on analytic records: a circle
at a known radius and a hinge angle known in closed form (no simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import swim_cases
from swim_cases import FREQUENCY, RADIUS, YAW_RATE

from foldfin.identification.evaluate import SimData
from foldfin.identification.swim import SwimObjective, experiment_residuals, prepare_experiment


def _hinge(t):
    return 1.0 + 0.5 * np.sin(2 * math.pi * FREQUENCY * t)


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    return swim_cases.experiment(tmp_path_factory.mktemp("swim"), _hinge)


def _simulation(radius=RADIUS, ok=True):
    return swim_cases.simulation(_hinge, radius) if ok else SimData(False, "diverged")


OBJECTIVE = SwimObjective(steady_from_s=2.0)


def test_preparation_fixes_whole_cycles_and_measures_the_circle(experiment):
    setup = prepare_experiment(experiment, _simulation(), OBJECTIVE)
    # the camera ends at 9.967 s: 7 whole 1 s cycles after the steady start
    assert setup.window == pytest.approx((2.0, 9.0), abs=1e-12)
    # a least-squares circle through exact points of a circle: its radius to rounding
    assert setup.measured.radius == pytest.approx(RADIUS, rel=1e-9)
    assert setup.measured.speed == pytest.approx(RADIUS * YAW_RATE, rel=1e-9)
    assert [b.channels for b in setup.blocks] == [["theta_R"]]  # the driven fin of a turn
    assert setup.clock_offsets == {"run:run_camera": 0.0, "run:run_encoder": 0.0}


def test_residuals_vanish_at_the_truth_and_see_a_radius_ten_percent_off(experiment):
    setup = prepare_experiment(experiment, _simulation(), OBJECTIVE)
    exact, info = experiment_residuals(setup, _simulation(), OBJECTIVE)
    # linear interpolation of the 200 Hz circle at the camera's frames moves it by
    # R (omega dt)^2 / 8 ~ 1e-7 relative, the cubic spline of the hinge by far less
    assert np.max(np.abs(exact)) < 1e-5 and info["summary"].radius == pytest.approx(RADIUS)
    wide, _ = experiment_residuals(setup, _simulation(1.1 * RADIUS), OBJECTIVE)
    # radius and speed (R |Omega|) are both 10 % high; the hinge is unchanged
    np.testing.assert_allclose(wide[:2], [0.1, 0.1], atol=1e-5)
    assert np.max(np.abs(wide[2:])) < 1e-5


def test_a_failed_simulation_gets_the_penalty(experiment):
    setup = prepare_experiment(experiment, _simulation(), OBJECTIVE)
    r, info = experiment_residuals(setup, _simulation(ok=False), OBJECTIVE)
    n = setup.blocks[0].t_record.size
    assert not info["ok"] and r.size == 2 + n
    np.testing.assert_array_equal(r[:2], [1.0, 1.0])
    np.testing.assert_allclose(r[2:], 1.0 / math.sqrt(n), rtol=1e-15)
