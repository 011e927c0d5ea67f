"""The swim fit's residuals on analytic records whose values tell right from wrong: a hinge
angle with a negative mean and a spread unlike its mean (Eq. 18 divides by the mean's
magnitude), and unequal radius and speed weights."""

from __future__ import annotations

import math

import numpy as np
import pytest
import swim_cases
from swim_cases import FREQUENCY, RADIUS

from foldfin.identification.report import compare_experiment
from foldfin.identification.swim import SwimObjective, experiment_residuals, prepare_experiment

MEAN, SWING = -0.8, 0.5
"""The hinge angle's mean and amplitude, rad: its magnitude of mean 0.8, its standard deviation
0.354, so a normaliser other than the mean's magnitude is seen."""


def _hinge(t, shift=0.0):
    return MEAN + shift + SWING * np.sin(2 * math.pi * FREQUENCY * t)


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    return swim_cases.experiment(tmp_path_factory.mktemp("swim"), _hinge)


def _simulation(radius=RADIUS, shift=0.0):
    return swim_cases.simulation(lambda t: _hinge(t, shift), radius)


def test_the_hinge_residuals_are_normalised_by_the_magnitude_of_the_steady_mean(experiment):
    objective = SwimObjective(steady_from_s=2.0)
    setup = prepare_experiment(experiment, _simulation(), objective)
    (block,) = setup.blocks
    assert block.channels == ["theta_R"]  # the driven fin of a left turn
    # the mean over the 7 whole cycles of the steady window, of 100 samples each (+1 end)
    assert block.norms == pytest.approx([abs(MEAN)], abs=SWING / 700)
    # a model 0.08 rad off everywhere: the block's nRMSE (its residuals' 2-norm) 0.08 / 0.8
    r, _ = experiment_residuals(setup, _simulation(shift=0.08), objective)
    hinge = r[2:]
    assert hinge.size == block.t_record.size
    # (the cubic spline of the 200 Hz model at the records' 100 Hz samples errs by ~1e-9)
    assert math.sqrt(float(hinge @ hinge)) == pytest.approx(0.08 / block.norms[0], rel=1e-6)


def test_radius_and_speed_residuals_carry_their_own_weights(experiment):
    objective = SwimObjective(radius=2.0, speed=0.5, hinge=0.0, steady_from_s=2.0)
    setup = prepare_experiment(experiment, _simulation(), objective)
    r, _ = experiment_residuals(setup, _simulation(1.1 * RADIUS), objective)
    # both 10 % high (the speed is R |Omega|): each weighted by its own weight; linear
    # interpolation of the 200 Hz circle at the camera's frames moves it by ~1e-7 relative
    np.testing.assert_allclose(r, [2.0 * 0.1, 0.5 * 0.1], atol=1e-5)


def test_the_reports_nrmse_divides_by_the_steady_mean_not_the_spread(experiment):
    objective = SwimObjective(steady_from_s=2.0)
    setup = prepare_experiment(experiment, _simulation(), objective)
    sim = _simulation(shift=0.08)
    _, info = experiment_residuals(setup, sim, objective)
    comp = compare_experiment(setup, sim, info)
    # the steady mean of the measured hinge angle (the same whole cycles as above)
    assert comp.norms["theta_R"] == pytest.approx(MEAN, abs=SWING / 700)
    # a model 0.08 rad off everywhere: Eq. 18 gives 0.08 / 0.8 (to the normaliser's error
    # above, 0.5 / 700 / 0.8 < 1e-3 relative); by the standard deviation (0.354 rad) 0.23
    assert comp.nrmse["theta_R"] == pytest.approx(0.08 / abs(MEAN), rel=2e-3)
