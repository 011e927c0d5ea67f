"""Running a plan on the sweep engine: every distinct run once, resumable, in parallel.

:func:`run_study` turns the plan into a list sweep (:class:`foldfin.sweep.Sweep`, one point
per distinct run) and runs it with :func:`foldfin.sweep.run_sweep`; a run whose speed has not
settled is run once more, :data:`RETRY_FACTOR` times as long, as a second sweep of those
points. With a ``store_dir`` both sweeps are stored there (SQLite, one transaction per run),
so a study killed at any moment resumes where it stopped, recomputing nothing; the two
transient runs of Figs. 13-18 are simulated again from their configurations (deterministic:
bitwise the runs the store holds). Nothing here holds physics: every number comes from
:func:`foldfin.simulation.simulate` and :func:`foldfin.metrics.analyse`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from foldfin.config.params import Config
from foldfin.config.presets import PRESETS, get_config
from foldfin.model.scenario import check_run
from foldfin.simulation import simulate
from foldfin.studies.plan import (
    FULL,
    STRAIGHT,
    Plan,
    StudyPoint,
    panel_points,
    panel_values,
    plan_points,
    point_config,
)
from foldfin.sweep import Sweep, SweepStore, run_sweep

RETRY_FACTOR = 2.0
"""A run that has not settled is run again this many times as long (once)."""

STORE_DIR = "store"
"""Folder of a reproduction's output that holds its sweep stores."""


# --------------------------------------------------------------------------- the sweeps

def _values(point: StudyPoint) -> dict[str, Any]:
    return {"fin": point.fin, "drive.mode": point.mode, "drive.frequency": point.frequency,
            "drive.eps_t": point.eps_t, "drive.eps_p": point.eps_p, **panel_values(point)}


def study_sweep(points: list[StudyPoint], preset: str, main_fin: str,
                duration: float | None, name: str) -> Sweep:
    """The list sweep of ``points`` (their configuration is
    :func:`foldfin.studies.plan.point_config`'s, field for field)."""
    fixed = {} if duration is None else {"run.duration": float(duration)}
    return Sweep(points=[_values(p) for p in points], preset=preset, fin=main_fin,
                 fixed=fixed, name=name)


def _store(store_dir: Path | None, sweep: Sweep) -> Path | None:
    if store_dir is None:
        return None
    store_dir.mkdir(parents=True, exist_ok=True)
    return store_dir / f"{sweep.name}-{sweep.definition_hash[:12]}.sqlite"


def _outcomes(sweep: Sweep, store: Path | None, workers: int,
              on_result: Callable[[Any, Any], None]) -> dict[str, dict[str, Any]]:
    """Run ``sweep`` (resuming ``store``) and return point key -> outcome (as stored)."""
    seen: dict[str, dict[str, Any]] = {}

    def record(point: Any, outcome: dict[str, Any]) -> None:
        seen[point.key] = outcome
        on_result(point, outcome)

    run_sweep(sweep, store, workers=workers, progress=False, on_result=record)
    if store is None:
        return seen
    with SweepStore(store, sweep) as db:
        return db.outcomes()


# --------------------------------------------------------------------------- the checks

def planned_configs(plan: Plan, preset: str, duration: float | None = None
                    ) -> list[tuple[str, Config]]:
    """``(what, config)`` of every run that :func:`run_study` may make, for checking them all
    before any runs: each point of the plan at ``duration`` (``what`` empty), then each point
    as retried if it has not settled, :data:`RETRY_FACTOR` times as long (``what`` says so)."""
    base = get_config(preset, plan.main_fin)
    seconds = base.run.duration if duration is None else float(duration)
    points = plan_points(plan, base) + panel_points(plan, base)
    out = [("", point_config(point, preset, duration)) for point in points]
    longer = seconds * RETRY_FACTOR
    out += [(f"{point.label}, as retried if unsettled ({RETRY_FACTOR:g} x {seconds:g} s)",
             point_config(point, preset, longer)) for point in points]
    return out


def check_plan(plan: Plan, preset: str, duration: float | None = None,
               check: Callable[[Config], None] = check_run) -> None:
    """Raise ValueError (one line) unless ``check`` (default
    :func:`foldfin.model.scenario.check_run`) passes every run of :func:`planned_configs`:
    a study refuses a run too short, or too large for memory, before it runs anything."""
    for what, config in planned_configs(plan, preset, duration):
        try:
            check(config)
        except ValueError as exc:
            raise ValueError(f"{what}: {exc}" if what else str(exc)) from None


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
    panels: pd.DataFrame = field(default_factory=pd.DataFrame)
    """One row per bending-panel run of the panel-stiffness figure
    (:func:`foldfin.studies.plan.panel_points`), as :attr:`runs` with the panel's segments,
    Young's modulus and thickness."""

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
        if point.segments > 1:
            row.update(panel_segments=point.segments,
                       youngs_modulus_pa=point.youngs_modulus,
                       panel_thickness_m=outcome["panel_thickness_m"])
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
              on_done: Callable[[int, int], None] | None = None,
              store_dir: str | Path | None = None) -> Study:
    """Run every distinct run of ``plan`` once and gather them into a :class:`Study`.

    ``duration``: ``run.duration`` of every run, s (default: the preset's). ``on_done(done,
    total)`` after each run. ``store_dir``: keep the runs there and resume from what it
    holds (default: in memory).
    """
    if preset not in PRESETS:
        raise ValueError(f"preset: unknown preset {preset!r}; known: {', '.join(PRESETS)}")
    check_plan(plan, preset, duration)
    start = time.perf_counter()
    store_dir = None if store_dir is None else Path(store_dir)
    base = get_config(preset, plan.main_fin)
    if duration is not None:
        base = base.with_overrides({"run.duration": float(duration)})
    points = plan_points(plan, base)
    panels = panel_points(plan, base)
    done = [0]
    total = [len(points) + len(panels)]

    def count(_point: Any, _outcome: Any) -> None:
        done[0] += 1
        if on_done is not None:
            on_done(done[0], total[0])

    def run(points: list[StudyPoint], names: tuple[str, str]
            ) -> tuple[dict[StudyPoint, dict[str, Any]], dict[StudyPoint, float]]:
        """Each point's stored outcome and duration: its sweep ``names[0]``, and the points
        not steady run again :data:`RETRY_FACTOR` times as long as the sweep ``names[1]``."""
        first = study_sweep(points, preset, plan.main_fin, duration, f"{plan.name}-{names[0]}")
        outcomes = _outcomes(first, _store(store_dir, first), workers, count)
        by_point = {p: outcomes[k.key] for p, k in zip(points, first.points)}
        durations = {p: base.run.duration for p in points}
        slow = [p for p in points if by_point[p]["status"] == "not-steady"]
        if slow:
            longer = base.run.duration * RETRY_FACTOR
            total[0] += len(slow)
            retry = study_sweep(slow, preset, plan.main_fin, longer, f"{plan.name}-{names[1]}")
            again = _outcomes(retry, _store(store_dir, retry), workers, count)
            for p, k in zip(slow, retry.points):
                wall = (by_point[p].get("wall_s") or 0.0) + (again[k.key].get("wall_s") or 0.0)
                by_point[p] = {**again[k.key], "wall_s": wall}
                durations[p] = longer
        return by_point, durations

    by_point, durations = run(points, ("runs", "retries"))
    transients = _transients(plan, base, durations, preset)
    study = Study(plan=plan, preset=preset, runs=runs_table(_rows(by_point, durations)),
                  transients=transients, base=base, workers=workers)
    if panels:
        by_panel, panel_durations = run(panels, ("panels", "panel-retries"))
        study.panels = runs_table(
            {**row, "panel_thickness_m": point_config(row["point"], preset).panel.thickness}
            for row in _rows(by_panel, panel_durations))
    study.timings["runs_s"] = time.perf_counter() - start
    return study


def _rows(by_point: dict[StudyPoint, dict[str, Any]], durations: dict[StudyPoint, float]
          ) -> list[dict[str, Any]]:
    """The outcomes of :func:`run_study`'s sweeps as :func:`runs_table` takes them."""
    return [{"point": p, "metrics": o["metrics"] or {"status": "failed",
                                                     "message": o["message"]},
             "run_status": o["run_status"], "message": o["run_message"] or "",
             "duration_s": durations[p], "wall_s": o["wall_s"]} for p, o in by_point.items()]


def _transients(plan: Plan, base: Config, durations: dict[StudyPoint, float],
                preset: str) -> dict[str, Any]:
    """The time series of Figs. 13-18: the main fin at the transient frequency, straight and
    turning, at the duration its stored run had."""
    out: dict[str, Any] = {}
    for point, seconds in durations.items():
        if (point.fin == plan.main_fin and point.frequency == plan.transient_frequency
                and point.eps_t == base.drive.eps_t and point.eps_p == base.drive.eps_p):
            overrides = {k: v for k, v in _values(point).items() if k != "fin"}
            config = get_config(preset, point.fin).with_overrides(
                {**overrides, "run.duration": seconds})
            kind = STRAIGHT if point.mode == STRAIGHT else "turning"
            out[kind] = simulate(config)
    return out
