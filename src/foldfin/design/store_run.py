"""One run on an evaluation store: configurations evaluated there, counted.

Both :func:`foldfin.design.optimize.optimize` and
:func:`foldfin.design.sensitivity.run_sensitivity` evaluate their configurations through a
:class:`StoreRun`: what the store holds is replayed, the rest run on the shared pool (or
Dask) and recorded as each completes; the run counts what was asked and what was computed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from foldfin.sweep.evaluations import EvaluationStore, Outcome, evaluate

__all__ = ["StoreRun"]


@dataclass
class StoreRun:
    """Run ``run_id`` of the open store ``db``, evaluating on ``workers`` processes, on the
    Dask ``scheduler`` or on an open ``pool``; ``on_done(done, total)`` reports progress
    within each batch. ``n_runs``: configurations asked for; ``n_computed``: of those, run
    rather than replayed."""

    db: EvaluationStore
    run_id: int
    workers: int = 1
    scheduler: Any = None
    pool: Any = None
    on_done: Callable[[int, int], None] | None = None
    n_runs: int = 0
    n_computed: int = 0

    def evaluate(self, configs: Sequence[Mapping[str, Any]]) -> list[Outcome]:
        """The outcome of each configuration (``Config.to_dict()`` form), in order."""
        before = self.db.n_recorded(self.run_id)
        outcomes = evaluate(configs, self.db, self.run_id, workers=self.workers,
                            scheduler=self.scheduler, on_done=self.on_done, pool=self.pool)
        self.n_runs += len(configs)
        self.n_computed += self.db.n_recorded(self.run_id) - before
        return outcomes
