"""The search's shared rules (`sweep.search`): the design and the tuning minimise alike."""

from __future__ import annotations

import math

import pytest

from foldfin.sweep.search import AGGREGATES, BIG, aggregate, minimised


def test_each_aggregate_of_values_that_differ():
    # values whose mean, least and largest all differ, and whose naive sum rounds: fsum's
    # mean is exact to the last bit (0.1 + 0.2 + 0.3 in floats is 0.6000000000000001)
    values = [0.1, 0.2, 0.3, 1.0]
    assert aggregate(values, "mean") == 1.6 / 4
    assert aggregate(values, "min") == 0.1
    assert aggregate(values, "max") == 1.0
    assert set(AGGREGATES) == {"mean", "min", "max"}


@pytest.mark.parametrize("value, goal, expected", [
    (0.2, "max", -0.2), (0.2, "min", 0.2), (-3.0, "max", 3.0),
    (math.nan, "max", BIG), (math.inf, "min", BIG), (-math.inf, "max", BIG)])
def test_what_pymoo_minimises(value, goal, expected):
    # a value to maximise is negated; one that cannot be measured ranks behind all others
    assert minimised(value, goal) == expected


def test_one_reader_of_objective_tables_serves_the_design_and_the_tuning():
    import re

    from foldfin.control.tuning import tune_from_dict
    from foldfin.design.problem import problem_from_dict
    from foldfin.sweep.search import read_objectives

    seen = []
    tables = [{"metric": "a", "goal": "min"}, {"metric": "a", "goal": "max", "aggregate": "min"},
              {"metric": "b", "goal": "max"}]
    got = read_objectives(tables, "FILE", lambda *args: type("O", (), dict(
        zip(("metric", "goal", "aggregate"), args)))(), "mean",
        lambda o, path: seen.append((o.metric, o.aggregate, path)))
    # the default aggregate fills the first and the third; the check sees each, in order
    assert [(o.metric, o.goal, o.aggregate) for o in got] == [
        ("a", "min", "mean"), ("a", "max", "min"), ("b", "max", "mean")]
    assert seen == [("a", "mean", "objective[1].metric"), ("a", "min", "objective[2].metric"),
                    ("b", "mean", "objective[3].metric")]
    twice = "objective[2].metric: {} is an objective twice"
    with pytest.raises(ValueError, match=re.escape("FILE: " + twice.format("a"))):
        read_objectives(tables[:1] * 2, "FILE", lambda *args: got[0], "mean")
    # both study files refuse one metric under one aggregate twice in the very same words
    design = {"variable": [{"key": "panel.span", "low": 0.06, "high": 0.1}],
              "objective": [{"metric": "mean_speed_m_s", "goal": "max"}] * 2}
    with pytest.raises(ValueError, match=re.escape("DESIGN.toml: " + twice.format(
            "mean_speed_m_s")) + "$"):
        problem_from_dict(design, "DESIGN.toml")
    tune = {"controller": {"name": "heading-pid"},
            "gain": [{"name": "kd", "low": 0.0, "high": 1.0}],
            "course": [{"time_limit": 5.0, "headings": [[0.0, 0.0], [0.5, 45.0]]}],
            "objective": [{"metric": "rise_time_s", "goal": "min"}] * 2}
    with pytest.raises(ValueError, match=re.escape("TUNE.toml: " + twice.format(
            "rise_time_s")) + "$"):
        tune_from_dict(tune, "TUNE.toml")
