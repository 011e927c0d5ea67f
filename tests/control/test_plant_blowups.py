"""A closed loop that blows up fails as :func:`foldfin.simulate` does: the plant advances the
same :class:`foldfin.simulation.Stepper`, so the same guard stops it at the same step, with
the same message (time, channel, value, likely cause) and the same statistics."""

import re

import pytest

from foldfin.config.presets import get_config
from foldfin.control import HeadingPID, Plant, closed_loop
from foldfin.simulation import simulate

BLOWUPS = {
    # name: (overrides of the paper preset, channel named, guard field named, cause words)
    "bound": ({"drive.mean_amplitude": 1e6}, "theta_L_dot", "solver.max_rate", "diverged"),
    # The two stiff cases run with a guard ten times tighter than the default, so that they
    # end sooner on the same guard, still in the first piece after tens of thousands of steps
    # (a tenth and about half of the attempts); tests/simulation/test_blowups.py proves the
    # default guards stop the same bodies.
    "budget": ({"body.mass": 1e-9, "body_hydro.added_mass_x": 0.0,
                "body_hydro.added_mass_y": 0.0, "solver.max_steps_per_cycle": 20000},
               "gamma_L1_dot", "solver.max_steps_per_cycle", "stiff"),
    "collapse": ({"joint.k_soft": 1e9, "solver.min_step_per_period": 1e-8}, "gamma_L1_dot",
                 "solver.min_step_per_period", "stiff"),
}


@pytest.mark.parametrize("name", sorted(BLOWUPS))
def test_a_plant_that_blows_up_says_what_simulate_says(name):
    overrides, channel, field, cause = BLOWUPS[name]
    config = get_config("paper", "T2").with_overrides(overrides)
    want = simulate(config)
    assert want.status == "failed" and channel in want.message and field in want.message
    # advanced stroke by stroke, the pieces of simulate: the same steps, so the same failure
    plant = Plant(config, record=True)
    k = 1
    while plant.advance(k * config.drive.period):
        k += 1
    got = plant.result()
    assert not plant.ok and got.status == "failed"
    assert got.message == want.message  # no tolerance: the same text, figures included
    for key in ("n_steps", "n_rejected", "n_rhs"):
        assert got.stats[key] == want.stats[key], key
    assert plant.time() == plant.t < config.run.duration


@pytest.mark.parametrize("name", sorted(BLOWUPS))
def test_a_heading_loop_that_blows_up_names_time_channel_value_cause(name):
    # a controller's own control period (0.1 s) cuts other pieces than simulate's: the guard
    # may stop another step, but it names the same things
    overrides, channel, field, cause = BLOWUPS[name]
    config = get_config("paper", "T2").with_overrides(overrides)
    plant = Plant(config)
    outcome = closed_loop(plant, HeadingPID(config, control_period=0.1), 10.0)
    assert outcome == "failed" and not plant.ok, outcome
    message = plant.message
    assert re.search(r"t = [0-9.e+-]+ s", message), message
    assert re.search(rf"{channel} = -?[0-9.e+-]+", message), message
    assert field in message and cause in message and "?" in message, message
