"""The heading loop's rules without the model: the stroke-mean yaw rate, the half-turn rule
(its direction and its hysteresis), the scoring in the direction of the turn taken, and the
gain schedule (its interpolation and its table's coverage)."""

import math

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.control.controllers import (
    HALF_TURN_MARGIN,
    HeadingPID,
    keep_turning,
    make_controller,
    stroke_mean_rate,
)
from foldfin.control.course import course_from_dict
from foldfin.control.plant import Observation
from foldfin.control.schedule import GAIN_TABLE, scheduled_gains
from foldfin.control.scoring import step_response, turn_taken


def test_the_stroke_mean_rate_removes_a_ripple_of_the_stroke_period():
    period, slope = 1.0, 0.3  # s, rad/s; ten decisions per stroke
    history, rate = (), math.nan
    for k in range(25):
        t = 0.1 * k
        psi = slope * t + 0.2 * math.sin(2 * math.pi * t / period)
        history, rate = stroke_mean_rate(history, t, psi, 99.0, period)
    # the ripple cancels over a whole period: exact up to round-off of a few operations on
    # numbers of order 1 (1e-12 is a thousand times the round-off, far below the ripple's
    # 1.26 rad/s amplitude of rate a wrong mean would keep)
    assert rate == pytest.approx(slope, abs=1e-12)
    assert len(history) <= 12  # one stroke and the sample before it, no more
    assert stroke_mean_rate((), 0.0, 0.5, 0.7, period)[1] == 0.7  # first decision: omega_z


def test_a_half_turn_goes_left_and_the_way_is_kept_past_the_half_turn():
    # an exact half turn at a new reference: the rule goes left, whatever the wrap says
    error, direction = keep_turning(-math.pi, 0.0, True)
    assert direction == 1.0 and error == pytest.approx(math.pi)
    # a twitch the wrong way makes the left way the longer by 2 x 0.1 rad: kept
    error, direction = keep_turning(-(math.pi - 0.1), 1.0, False)
    assert direction == 1.0 and error == pytest.approx(math.pi + 0.1)
    # once the other way is shorter by more than the margin, the loop turns that way
    error, direction = keep_turning(-(math.pi - HALF_TURN_MARGIN), 1.0, False)
    assert direction == -1.0 and error == pytest.approx(-(math.pi - HALF_TURN_MARGIN))
    # a new reference starts from the shortest way again
    assert keep_turning(-2.0, 1.0, True) == (-2.0, -1.0)


def test_the_loop_acts_on_the_kept_way():
    config = get_config("paper", "T2")
    pid = HeadingPID(config, {"kp": 0.5, "kd": 0.0}, half_turn="hysteresis",
                     schedule=[(0.0, math.pi)])
    first = pid(0.0, Observation(0.0, 0, 0, 0.0, 0, 0, 0))
    assert pid.state.direction == 1.0 and first.amplitude_l < first.amplitude_r  # left
    # the robot twitched 0.2 rad to the right: the wrap would now turn it right, the rule
    # keeps it turning left, the long way by the wrap's count
    pid(0.1, Observation(0.1, 0, 0, -0.2, 0, 0, 0))
    assert pid.state.direction == 1.0 and pid.state.error == pytest.approx(math.pi + 0.2)
    plain = HeadingPID(config, {"kp": 0.5, "kd": 0.0}, schedule=[(0.0, math.pi)])
    plain(0.0, Observation(0.0, 0, 0, 0.0, 0, 0, 0))
    assert plain.state.error == pytest.approx(-math.pi)  # the wrap: right


def test_a_half_turn_swum_right_after_a_twitch_left_has_no_false_overshoot():
    t = np.linspace(0.0, 10.0, 201)
    # a twitch of 3 degrees to the left, then the half turn to the right, settling
    psi = 0.05 * np.sin(np.pi * t / 2.0) * (t < 2.0) - math.pi * (1 - np.exp(-np.maximum(
        t - 2.0, 0.0) / 1.5))
    r = step_response(t, psi, math.pi, 0.0, 10.0)
    assert r.size_deg == pytest.approx(-180.0)  # the way it went
    assert r.overshoot_pct == 0.0  # the wrap alone would read about 100 %
    assert r.settling_time < 10.0
    assert turn_taken(-psi, math.pi) == pytest.approx(math.pi)  # the mirror: left
    # a plain step is measured as before: the wrapped error, bitwise
    small = 0.3 * (1 - np.exp(-t))
    old = step_response(t, small, 0.3, 0.0, 10.0)
    err = (0.3 - small + math.pi) % (2 * math.pi) - math.pi
    assert old.overshoot_pct == max(0.0, float(np.max(1.0 - err / err[0]) - 1.0)) * 100.0


def test_the_schedule_interpolates_linearly_in_frequency_and_holds_its_ends():
    fin = "T2"
    (f0, *g0), (f1, *g1) = GAIN_TABLE[fin][0], GAIN_TABLE[fin][1]
    mid = scheduled_gains(fin, 0.25 * f0 + 0.75 * f1)
    for k, (a, b) in zip(("kp", "ki", "kd"), zip(g0, g1)):
        assert mid[k] == pytest.approx(0.25 * a + 0.75 * b, rel=1e-12)  # round-off only
    assert scheduled_gains(fin, 0.01) == dict(zip(("kp", "ki", "kd"), g0))
    last = GAIN_TABLE[fin][-1]
    assert scheduled_gains(fin, 100.0) == dict(zip(("kp", "ki", "kd"), last[1:]))
    with pytest.raises(ValueError, match="no scheduled gains for fin 'T9'"):
        scheduled_gains("T9", 0.75)


def test_the_table_covers_every_fin_over_the_issue_frequencies():
    assert set(GAIN_TABLE) == {"T1", "T2", "T3", "T4"}
    for fin, rows in GAIN_TABLE.items():
        frequencies = [row[0] for row in rows]
        assert frequencies == sorted(frequencies), fin
        assert frequencies[0] <= 0.5 and frequencies[-1] >= 1.25, fin
        assert all(g >= 0 for row in rows for g in row[1:]), fin


def course(**controller):
    doc = {"preset": "paper", "fin": "T4", "time_limit": 10.0,
           "headings": [[0.0, 0.0], [2.0, 90.0]],
           "controller": {"name": "heading-pid", **controller}}
    return course_from_dict(doc, "c.toml")


def test_a_course_chooses_the_options_and_the_schedule():
    plain = course().make_controller()
    assert (plain.filter, plain.half_turn, plain.apply) == ("none", "wrap", "immediate")
    assert plain.gains == HeadingPID.GAINS
    auto = course(schedule="auto", filter="stroke-mean", half_turn="hysteresis",
                  gains={"kd": 0.05})
    pid = auto.make_controller()
    config = auto.config
    assert (pid.filter, pid.half_turn, pid.apply) == ("stroke-mean", "hysteresis", "stroke")
    assert pid.control_period == config.drive.period
    assert pid.kp == scheduled_gains("T4", config.drive.frequency)["kp"] and pid.kd == 0.05
    with pytest.raises(ValueError, match=r"c.toml: controller.filter: expected one of none, "
                                         r"stroke-mean, got 'notch'"):
        course(filter="notch")
    with pytest.raises(ValueError, match="controller.half_turn: expected one of"):
        course(half_turn="left")
    with pytest.raises(ValueError, match="controller.filter: an option of heading-pid, not "
                                         "of alos"):
        make_controller("alos", config, options={"filter": "none"},
                        waypoints=[(1.0, 0.0)])
