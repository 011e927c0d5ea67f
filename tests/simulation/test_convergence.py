"""Convergence of the integrators on the model itself, and of the metrics in the tolerance."""

import math

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.metrics import analyse
from foldfin.simulation import simulate

# A smooth variant of the model (every force C-infinity between stroke boundaries, where the
# integrators land exactly): quadratic drag |v|v and the stiffness switch would cap the order.
# Extra linear damping keeps the undamped-by-drag fins from spinning up, so that the step sizes
# below are in the asymptotic range. Steps of 2^-k s land on the stroke boundaries (1/8 s).
SMOOTH = {"fin_hydro.drag_coefficient": 0.0, "body_hydro.drag_coefficient": 0.0,
          "body_hydro.lift_coefficient": 0.0, "body_hydro.moment_coefficient": 0.0,
          "joint.k_stiff": 0.30e-3, "joint.damping": 1e-4, "actuator.damping": 1e-3,
          "drive.frequency": 4.0, "run.duration": 1.0, "run.sample_rate": 128.0}


def final_state(config):
    r = simulate(config)
    assert r.ok, r.message
    return np.array([r[n][-1] for n in r.names[:18]])


def test_rk4_order_on_the_model():
    base = get_config("literal").with_overrides(SMOOTH)
    exact = final_state(base.with_overrides({"solver.method": "rk4", "solver.dt": 2.0**-14}))
    errors = [np.max(np.abs(final_state(base.with_overrides(
        {"solver.method": "rk4", "solver.dt": dt})) - exact)) for dt in (2.0**-9, 2.0**-10,
                                                                        2.0**-11)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # fourth order: halving the step divides the error by ~16 (order within [3.7, 4.3]; the
    # reference at 1/8 of the finest step contributes 1/4096 of its error)
    assert np.all((orders > 3.7) & (orders < 4.3)), orders


def test_dopri5_error_follows_tolerance_on_the_model():
    base = get_config("literal").with_overrides(SMOOTH)
    exact = final_state(base.with_overrides({"solver.rtol": 1e-13, "solver.atol": 1e-15}))
    err = [np.max(np.abs(final_state(base.with_overrides(
        {"solver.rtol": tol, "solver.atol": tol * 1e-2})) - exact)) for tol in (1e-7, 1e-9)]
    # 100x tighter tolerance: the global error of a 5(4) pair with per-step control scales
    # like tol^(4/5)..tol^1 (40-100x); require at least 100^0.7 = 25x
    assert err[1] < err[0] / 25


@pytest.mark.parametrize("mode", ["straight", "turn-left"])
def test_metrics_converged_in_the_tolerance(mode):
    """Tightening the solver tolerance tenfold moves every reported metric by < 1e-4 relative."""
    config = get_config("paper").with_overrides({"drive.mode": mode})
    loose = analyse(simulate(config)).to_dict()
    tight = analyse(simulate(config.with_overrides(
        {"solver.rtol": config.solver.rtol / 10, "solver.atol": config.solver.atol / 10})))
    tight = tight.to_dict()
    keys = ["mean_speed_m_s", "input_power_w", "output_power_w", "mechanical_power_w",
            "cost_of_transport_j_kg_m", "efficiency", "strouhal", "hinge_sweep_deg",
            "max_fold_deg"]
    if mode != "straight":
        keys += ["turning_radius_m", "turning_speed_m_s"]
    for k in keys:
        assert math.isclose(loose[k], tight[k], rel_tol=1e-4), (k, loose[k], tight[k])
    assert loose["steady_from_s"] == tight["steady_from_s"]
