"""What a search over an evaluation store minimises, shared by the fin design
(:mod:`foldfin.design`) and the controller tuning (:mod:`foldfin.control.tuning`): the
optimisers' names, how an objective of several runs becomes one number, and the value
pymoo gets for one that cannot be measured."""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["AGGREGATES", "ALGORITHMS", "BIG", "aggregate", "minimised"]

ALGORITHMS = ("nsga2", "nsga3", "smsemoa", "random")
"""The optimisers: pymoo's NSGA-II (two objectives), NSGA-III and SMS-EMOA (three or more),
and a Latin-hypercube random search (the baseline of ``benchmarks/bench_optimize.py``)."""

AGGREGATES = ("mean", "min", "max")
"""How an objective of several runs (scenarios, cases) becomes one number."""

BIG = 1e30
"""The minimised objective and the slack of what cannot be measured, for pymoo (which needs
finite values): a candidate that cannot be measured ranks behind every measured one without
breaking the crowding distance."""


def aggregate(values: Sequence[float], how: str) -> float:
    """``values`` (at least one) as one number by :data:`AGGREGATES` ``how``: their mean
    (``math.fsum``, exactly rounded), least or largest."""
    if how == "mean":
        return math.fsum(values) / len(values)
    return min(values) if how == "min" else max(values)


def minimised(value: float, goal: str) -> float:
    """What pymoo minimises for an objective ``value`` with ``goal`` ``"min"`` or ``"max"``
    (a value to maximise is negated), :data:`BIG` where it is not finite."""
    if not math.isfinite(value):
        return BIG
    return -value if goal == "max" else value
