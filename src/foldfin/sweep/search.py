"""What a search over an evaluation store minimises, shared by the fin design
(:mod:`foldfin.design`) and the controller tuning (:mod:`foldfin.control.tuning`): the
optimisers' names, the one reader of the ``[[objective]]`` tables of a DESIGN.toml and a
TUNE.toml (:func:`objective_table`, :func:`read_objectives`), how an objective of several runs
becomes one number, and the value pymoo gets for one that cannot be measured."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol, TypeVar

from foldfin.formats.schema import Table, TableList, Text, fail

__all__ = ["AGGREGATES", "ALGORITHMS", "BIG", "GOALS", "aggregate", "minimised",
           "objective_table", "read_objectives"]

ALGORITHMS = ("nsga2", "nsga3", "smsemoa", "random")
"""The optimisers: pymoo's NSGA-II (two objectives), NSGA-III and SMS-EMOA (three or more),
and a Latin-hypercube random search (the baseline of ``benchmarks/bench_optimize.py``)."""

AGGREGATES = ("mean", "min", "max")
"""How an objective of several runs (scenarios, cases) becomes one number."""

GOALS = ("min", "max")
"""An objective's goal: minimise or maximise its metric."""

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


def objective_table(metrics: Sequence[str]) -> TableList:
    """The schema of a study file's ``[[objective]]`` tables (at least one): ``metric`` (one
    of ``metrics``), ``goal`` (:data:`GOALS`) and an optional ``aggregate``
    (:data:`AGGREGATES`)."""
    return TableList(Table({"metric": Text(choices=tuple(metrics)),
                            "goal": Text(choices=GOALS),
                            "aggregate": Text(choices=AGGREGATES)},
                           required=("metric", "goal")), min_len=1)


class _Objective(Protocol):
    metric: str
    aggregate: str


ObjectiveT = TypeVar("ObjectiveT", bound=_Objective)


def read_objectives(tables: Sequence[Mapping[str, Any]], where: str,
                    make: Callable[[str, str, str], ObjectiveT], default_aggregate: str,
                    check: Callable[[ObjectiveT, str], None] | None = None) -> list[ObjectiveT]:
    """The objectives of the validated ``[[objective]]`` tables (:func:`objective_table`),
    each ``make(metric, goal, aggregate)`` (``default_aggregate`` where it names none);
    one metric under one aggregate twice is refused (ValueError ``where:
    objective[k].metric: ...``), then ``check(objective, path)`` (``path`` the table's
    ``objective[k].metric``) refuses what the study cannot measure."""
    objectives: list[ObjectiveT] = []
    for k, raw in enumerate(tables, start=1):
        path = f"objective[{k}].metric"
        objective = make(raw["metric"], raw["goal"], raw.get("aggregate", default_aggregate))
        if any(o.metric == objective.metric and o.aggregate == objective.aggregate
               for o in objectives):
            raise fail(where, path, f"{objective.metric} is an objective twice")
        if check is not None:
            check(objective, path)
        objectives.append(objective)
    return objectives
