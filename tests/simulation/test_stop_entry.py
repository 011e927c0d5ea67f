"""A step that collapses where a fin meets its hinge stop says so, with the torque's jump.

The spring-damper stop (``options.hinge_stops = "spring-damper"``, the paper preset's) pushes
back with ``k (theta - edge) + b theta'`` once the fin is past the edge: at the edge its torque
jumps from 0 to ``b |theta'|``. An error-controlled step across that jump must keep ``h`` times
the accelerations' jump within the tolerance, so the paper's own rigid run at rtol 1e-6 steps
down to a few microseconds at every stop entry. With the step floor raised to 1e-5 of the
period it collapses there (t = 1.1788 s, fin L entering its upper stop); the same run with the
stops off does not collapse at all, which is what makes the stop the cause named. With the
stop's damping built up over its first 1e-3 rad (``actuator.stop_damping_depth``) the torque
is continuous at the edge: the same run does not collapse either, and nothing is named.
"""

import math
import re

import pytest

from foldfin.config.presets import get_config
from foldfin.model.layout import I_THETA_L, I_THETA_L_DOT, I_THETA_R, I_THETA_R_DOT
from foldfin.model.scenario import initial_state
from foldfin.simulation import simulate, state_table, step_floor, stop_entry_cause

FLOOR = {"solver.min_step_per_period": 1e-5}


def test_a_collapse_at_a_stop_entry_names_the_fin_the_edge_and_the_jump():
    config = get_config("paper", "T2").with_overrides(FLOOR)
    result = simulate(config)
    assert result.status == "failed"
    message = result.message
    assert "step size collapsed" in message and "fin L is meeting its hinge stop" in message
    theta, edge, rate = (float(v) for v in re.search(
        r"theta_L = (\S+) deg, the stop's edge at (\S+) deg, theta_L_dot = (\S+) rad/s",
        message).groups())
    # the left fin's upper stop is at -stop_margin (printed to 1e-4 deg), entered upwards
    assert edge == pytest.approx(-math.degrees(config.actuator.stop_margin), abs=1e-4)
    assert rate > 0.0
    # the run stopped within ten floor-sized steps of the edge (the rule of the diagnosis)
    assert abs(math.radians(theta - edge)) <= 10 * step_floor(config) * rate
    jump = float(re.search(r"\|theta_L_dot\| = (\S+) N m", message).group(1))
    # the jump is stop_damping times the printed rate (both printed to 3 digits)
    assert jump == pytest.approx(config.actuator.stop_damping * rate, rel=2e-3)


@pytest.mark.parametrize("overrides", [{"options.hinge_stops": "none"},
                                       {"actuator.stop_damping_depth": 1e-3}],
                         ids=["stops off", "damping built up over 1e-3 rad"])
def test_without_the_jump_the_same_floor_does_not_collapse(overrides):
    config = get_config("paper", "T2").with_overrides({**FLOOR, **overrides})
    assert simulate(config).status == "success"


def _state(config, theta_l, rate_l, theta_r=1.0, rate_r=0.0):
    y = initial_state(config).copy()
    y[I_THETA_L], y[I_THETA_L_DOT], y[I_THETA_R], y[I_THETA_R_DOT] = (theta_l, rate_l,
                                                                     theta_r, rate_r)
    return y


@pytest.mark.parametrize("case", ["left upper", "left lower", "right lower", "right upper"])
def test_each_edge_is_named_only_when_the_fin_moves_into_it(case):
    config = get_config("paper", "T2")
    names = [slot.name for slot in state_table(config)]
    m = config.actuator.stop_margin
    edge, into = {"left upper": (-m, 1.0), "left lower": (-math.pi + m, -1.0),
                  "right lower": (m, -1.0), "right upper": (math.pi - m, 1.0)}[case]
    fin = case.split()[0][0].upper()
    near = edge - into * 1e-9  # just outside, a nanoradian before the edge
    for rate, named in ((3.0 * into, True), (-3.0 * into, False)):
        y = (_state(config, near, rate) if fin == "L" else _state(config, -1.0, 0.0, near, rate))
        text = stop_entry_cause(config, names, y)
        if named:
            assert text is not None and f"fin {fin} is meeting its hinge stop" in text
            assert f"{config.actuator.stop_damping * 3.0:.3g} N m" in text
        else:  # leaving the stop: nothing jumps
            assert text is None


def test_far_from_the_edges_or_without_the_stop_damping_nothing_is_named():
    config = get_config("paper", "T2")
    names = [slot.name for slot in state_table(config)]
    m = config.actuator.stop_margin
    # 0.01 rad before the edge at 3 rad/s: 3e-3 s away, against ten floors of 1.3e-8 s
    assert stop_entry_cause(config, names, _state(config, -m - 0.01, 3.0)) is None
    at_edge = _state(config, -m - 1e-9, 3.0)
    assert stop_entry_cause(config, names, at_edge) is not None
    for overrides in ({"actuator.stop_damping": 0.0}, {"options.hinge_stops": "none"},
                      {"actuator.stop_damping_depth": 1e-3}):
        assert stop_entry_cause(config.with_overrides(overrides), names, at_edge) is None
