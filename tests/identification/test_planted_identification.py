"""The swim fit's residuals on analytic records whose values tell right from wrong: a hinge
angle with a negative mean and a spread unlike its mean (Eq. 18 divides by the mean's
magnitude), and unequal radius and speed weights."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.identification.evaluate import SimData
from foldfin.identification.record_format import write_record
from foldfin.identification.record_load import load_records
from foldfin.identification.report import compare_experiment
from foldfin.identification.swim import (
    SwimObjective,
    experiment_residuals,
    group_experiments,
    prepare_experiment,
)

RADIUS, YAW_RATE, FREQUENCY = 0.5, 0.4, 1.0  # m, rad/s, Hz
MEAN, SWING = -0.8, 0.5
"""The hinge angle's mean and amplitude, rad: its magnitude of mean 0.8, its standard deviation
0.354, so a normaliser other than the mean's magnitude is seen."""


def _hinge(t, shift=0.0):
    return MEAN + shift + SWING * np.sin(2 * math.pi * FREQUENCY * t)


def _track(t, radius=RADIUS):
    return radius * np.cos(YAW_RATE * t), radius * np.sin(YAW_RATE * t)


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    root = tmp_path_factory.mktemp("swim")
    t_cam = np.arange(300) / 30.0
    x, y = _track(t_cam)
    common = {"experiment": "run",
              "conditions": {"fin": "A", "mode": "turn-left", "frequency_hz": FREQUENCY}}
    write_record(root, "run_camera", "camera", {"t": t_cam, "X": x, "Y": y},
                 {**common, "sample_rate_hz": 30.0, "columns": {"t": "s", "X": "m", "Y": "m"},
                  "time": {"column": "t", "unit": "s", "align": "none"}})
    t_enc = np.arange(1000) / 100.0
    write_record(root, "run_encoder", "encoder", {"t": t_enc, "theta_R": _hinge(t_enc)},
                 {**common, "sample_rate_hz": 100.0, "columns": {"t": "s", "theta_R": "rad"},
                  "time": {"column": "t", "unit": "s", "align": "none"}})
    (exp,) = group_experiments(load_records(root))
    return exp


def _simulation(radius=RADIUS, shift=0.0):
    t = np.arange(2101) / 200.0
    x, y = _track(t, radius)
    return SimData(True, "", t, {"X": x, "Y": y, "theta_R": _hinge(t, shift)})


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
