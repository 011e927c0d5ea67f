"""Running a plan: one task per distinct run, in parallel, gathered into a :class:`Study`.

Nothing here holds physics: every number comes from :func:`foldfin.simulation.simulate` and
:func:`foldfin.metrics.analyse`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from foldfin.config.params import Config
from foldfin.config.presets import PRESETS, get_config
from foldfin.metrics import analyse
from foldfin.parallel.pool import parallel_map
from foldfin.simulation import simulate
from foldfin.studies.plan import FULL, STRAIGHT, Plan, plan_tasks

RETRY_FACTOR = 2.0
"""A run that has not settled is run again this many times as long (once)."""


# --------------------------------------------------------------------------- running

def run_task(task: dict[str, Any]) -> dict[str, Any]:
    """Simulate and measure one task of :func:`plan_tasks` (a config dict -> a metrics dict).

    Returns ``{"point", "metrics" (Metrics.to_dict()), "run_status", "message", "duration_s",
    "wall_s"}`` and, when the task has ``keep``, ``"result"``. A run whose speed has not
    settled by ``run.duration`` (metrics status ``not-steady``) is run once more,
    ``retry_factor`` (default :data:`RETRY_FACTOR`) times as long. An exception in the run is
    caught and reported as a failed run, so one bad point never stops a study.
    """
    start = time.perf_counter()
    out: dict[str, Any] = {"point": task.get("point")}
    try:
        config = Config.from_dict(task["config"])
        result = simulate(config)
        metrics = analyse(result).to_dict()
        longer = float(task.get("retry_factor", RETRY_FACTOR))
        if metrics.get("status") == "not-steady" and longer > 1:
            config = config.with_overrides({"run.duration": config.run.duration * longer})
            result = simulate(config)
            metrics = analyse(result).to_dict()
        out["duration_s"] = config.run.duration
        out.update(run_status=result.status, message=result.message, metrics=metrics)
        if task.get("keep"):
            out["result"] = result
    except Exception as exc:  # noqa: BLE001 - reported per point, never fatal
        out.update(run_status="error", message=f"{type(exc).__name__}: {exc}",
                   metrics={"status": "failed", "message": f"{type(exc).__name__}: {exc}"})
    out["wall_s"] = time.perf_counter() - start
    return out


# --------------------------------------------------------------------------- the study

@dataclass
class Study:
    """The outcome of a plan: one row per run and the kept transients."""

    plan: Plan
    preset: str
    runs: pd.DataFrame
    """One row per distinct run: the point, every metric, run status, wall time."""
    transients: dict[str, Any]
    """``{"straight": Result, "turning": Result}`` at the transient frequency (main fin)."""
    base: Config
    """The main fin's configuration in this preset (every non-swept field of every run)."""
    timings: dict[str, float] = field(default_factory=dict)
    workers: int = 1

    @property
    def body_length(self) -> float:
        return self.base.body.length


def runs_table(outcomes: Iterable[dict[str, Any]]) -> pd.DataFrame:
    """One row per outcome of :func:`run_task`: point fields, every metric, status, wall time."""
    rows = []
    for outcome in outcomes:
        point = outcome["point"]
        row: dict[str, Any] = {"fin": point.fin, "mode": point.mode,
                               "frequency_hz": point.frequency, "eps_t": point.eps_t,
                               "eps_p": point.eps_p}
        metrics = dict(outcome.get("metrics") or {})
        metrics.pop("message", None)
        row.update(metrics)
        row["run_status"] = outcome.get("run_status")
        row["duration_s"] = outcome.get("duration_s")
        row["wall_s"] = outcome.get("wall_s")
        row["message"] = outcome.get("message", "")
        rows.append(row)
    frame = pd.DataFrame(rows)
    for column in frame.columns:
        if column not in ("fin", "mode", "status", "run_status", "message"):
            frame[column] = pd.to_numeric(frame[column], errors="coerce")
    return frame


def run_study(plan: Plan = FULL, preset: str = "paper", *, workers: int = 1,
              duration: float | None = None,
              on_done: Callable[[int, int], None] | None = None) -> Study:
    """Run every point of ``plan`` once and gather them into a :class:`Study`."""
    if preset not in PRESETS:
        raise ValueError(f"preset: unknown preset {preset!r}; known: {', '.join(PRESETS)}")
    start = time.perf_counter()
    tasks = plan_tasks(plan, preset, duration)
    outcomes = parallel_map(run_task, tasks, workers, on_done)
    transients: dict[str, Any] = {}
    for outcome in outcomes:
        result = outcome.pop("result", None)
        if result is not None:
            transients[STRAIGHT if outcome["point"].mode == STRAIGHT else "turning"] = result
    base = get_config(preset, plan.main_fin)
    if duration is not None:
        base = base.with_overrides({"run.duration": float(duration)})
    study = Study(plan=plan, preset=preset, runs=runs_table(outcomes), transients=transients,
                  base=base, workers=workers)
    study.timings["runs_s"] = time.perf_counter() - start
    return study


