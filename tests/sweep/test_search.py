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
