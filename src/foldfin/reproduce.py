"""Every study of the paper's Sections 4.3-5.4, run with the model: ``foldfin reproduce``.

:func:`reproduce` plans the runs (:class:`Plan`), runs each distinct configuration once
(:func:`run_point`, in parallel through :func:`parallel_map`), gathers one row per run
(:func:`runs_table`), derives the table behind each figure (:func:`figure_tables`), compares
the model with the numbers the paper reports (:func:`compare`, data in
:mod:`foldfin.paper_values`) and writes figures (:mod:`foldfin.reproduce_figures`), CSVs and a
Markdown and a self-contained HTML report (:mod:`foldfin.report`).

Runs are shared between figures: the T2 frequency sweeps serve Figs. 10-12 and 19-23, their
0.75 Hz runs are the transients of Figs. 13-18, and the 0.5 Hz straight T2 run is the
(eps_T, eps_P) = (1, 3) cell of Fig. 9. Nothing here holds physics: every number comes from
:func:`foldfin.simulation.simulate` and :func:`foldfin.metrics.performance.analyse`.
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from foldfin import __version__
from foldfin import paper_values as pv
from foldfin.config.params import Config
from foldfin.config.presets import FIN_TYPES, PRESETS, get_config

__all__ = ["FULL", "QUICK", "Comparison", "Plan", "Study", "compare", "figure_tables",
           "parallel_map", "plan_tasks", "reproduce", "run_point", "run_study", "runs_table"]

STRAIGHT = "straight"
RETRY_FACTOR = 2.0
"""A run that has not settled is run again this many times as long (once)."""


# --------------------------------------------------------------------------- the plan

def _frequencies(lo: float, hi: float, step: float) -> tuple[float, ...]:
    n = int(round((hi - lo) / step)) + 1
    return tuple(round(lo + k * step, 10) for k in range(n))


@dataclass(frozen=True)
class Plan:
    """What to run: the grids of the paper's studies."""

    frequencies: tuple[float, ...] = _frequencies(0.5, 2.25, 0.25)
    """Stroke frequencies of Figs. 10-12 and 19-23, Hz (Sec. 5.1: 0.5-2.25 Hz, step 0.25)."""
    fins: tuple[str, ...] = tuple(FIN_TYPES)
    """Fin types of Figs. 10-12."""
    eps_t: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 3.0, 4.0)
    """eps_T values of Fig. 9 (Sec. 4.3)."""
    eps_p: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0)
    """eps_P values of Fig. 9 (Sec. 4.3)."""
    eps_frequency: float = 0.5
    """Frequency of Fig. 9, Hz."""
    transient_frequency: float = 0.75
    """Frequency of the transients of Figs. 13-18, Hz (Sec. 5.2)."""
    main_fin: str = "T2"
    """The fin of Figs. 9, 13-23 (Sec. 5.2: the best fin type)."""
    turn_mode: str = "turn-left"
    """Turning mode (Sec. 5.2: left turning, right fin driven)."""
    name: str = "full"
    """A label for the report."""

    def __post_init__(self) -> None:
        for fin in (*self.fins, self.main_fin):
            if fin not in FIN_TYPES:
                raise ValueError(f"plan: unknown fin type {fin!r}; known: {', '.join(FIN_TYPES)}")
        if self.main_fin not in self.fins:
            raise ValueError(f"plan: main_fin {self.main_fin!r} must be one of fins")
        if self.transient_frequency not in self.frequencies:
            raise ValueError("plan: transient_frequency must be one of frequencies")
        if not (self.frequencies and self.eps_t and self.eps_p):
            raise ValueError("plan: empty frequency or ratio grid")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


FULL = Plan()
"""Every study at the paper's grids: 24 + 64 = 88 runs less the shared one, 87 runs."""

QUICK = Plan(frequencies=(0.5, 0.75, 1.0), fins=("T2", "T4"), eps_t=(0.5, 1.0),
             eps_p=(2.0, 3.0), name="quick")
"""A reduced plan (every figure, fewer points: 15 runs) for tests and a first look."""


@dataclass(frozen=True)
class Point:
    """One run of the plan; the key that shares runs between figures."""

    fin: str
    mode: str
    frequency: float
    eps_t: float
    eps_p: float

    @property
    def label(self) -> str:
        return (f"{self.fin} {self.mode} {self.frequency:g} Hz "
                f"eps_T={self.eps_t:g} eps_P={self.eps_p:g}")


def plan_points(plan: Plan, base: Config) -> list[Point]:
    """The distinct runs of ``plan``; sweep points use ``base``'s eps_T, eps_P (paper: 1, 3)."""
    eps_t0, eps_p0 = base.drive.eps_t, base.drive.eps_p
    points: list[Point] = []
    seen: set[Point] = set()

    def add(point: Point) -> None:
        if point not in seen:
            seen.add(point)
            points.append(point)

    for fin in plan.fins:
        for mode in (STRAIGHT, plan.turn_mode):
            for f in plan.frequencies:
                add(Point(fin, mode, float(f), eps_t0, eps_p0))
    for et in plan.eps_t:
        for ep in plan.eps_p:
            add(Point(plan.main_fin, STRAIGHT, float(plan.eps_frequency), float(et), float(ep)))
    return points


def point_config(point: Point, preset: str, duration: float | None = None) -> Config:
    """The configuration of ``point`` in preset ``preset``."""
    over: dict[str, Any] = {"drive.mode": point.mode, "drive.frequency": point.frequency,
                            "drive.eps_t": point.eps_t, "drive.eps_p": point.eps_p}
    if duration is not None:
        over["run.duration"] = float(duration)
    return get_config(preset, point.fin).with_overrides(over)


def plan_tasks(plan: Plan, preset: str, duration: float | None = None) -> list[dict[str, Any]]:
    """One task per distinct run: ``{"point", "config" (nested dict), "keep"}``.

    ``keep`` is set on the runs whose time series the transient figures need (the main fin at
    the transient frequency, straight and turning).
    """
    base = get_config(preset, plan.main_fin)
    tasks = []
    for point in plan_points(plan, base):
        keep = (point.fin == plan.main_fin and point.frequency == plan.transient_frequency
                and point.eps_t == base.drive.eps_t and point.eps_p == base.drive.eps_p)
        tasks.append({"point": point, "config": point_config(point, preset, duration).to_dict(),
                      "keep": keep})
    return tasks


# --------------------------------------------------------------------------- running

def run_point(task: dict[str, Any]) -> dict[str, Any]:
    """Simulate and measure one task of :func:`plan_tasks` (a config dict -> a metrics dict).

    Returns ``{"point", "metrics" (Metrics.to_dict()), "run_status", "message", "duration_s",
    "wall_s"}`` and, when the task has ``keep``, ``"result"``. A run whose speed has not
    settled by ``run.duration`` (metrics status ``not-steady``) is run once more,
    ``retry_factor`` (default :data:`RETRY_FACTOR`) times as long. An exception in the run is
    caught and reported as a failed run, so one bad point never stops a study.
    """
    from foldfin.metrics import analyse
    from foldfin.simulation import simulate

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


def compile_once(config: dict[str, Any]) -> None:
    """Run a few cycles of ``config`` here, so that numba compiles the model (or loads it
    from its cache) once, before worker processes load it from the cache, rather than each
    worker compiling it on a fresh machine."""
    from foldfin.simulation import MIN_CYCLES, simulate

    short = Config.from_dict(config)
    simulate(short.with_overrides({"run.duration": MIN_CYCLES * short.drive.period}))


def _warm_up() -> None:
    """Worker initialiser: load the compiled model from numba's cache once."""
    from foldfin.simulation import simulate  # noqa: F401


def parallel_map(func: Callable[[Any], Any], items: Sequence[Any], workers: int = 1,
                 on_done: Callable[[int, int], None] | None = None) -> list[Any]:
    """``[func(item) for item in items]``, in ``workers`` processes when ``workers > 1``.

    The order of the results is the order of ``items``. ``on_done(done, total)`` is called
    after each item. ``func`` and the items must be picklable (processes are spawned, not
    forked, so the parent's threads and state never leak into a worker).
    """
    items = list(items)
    total = len(items)
    results: list[Any] = [None] * total
    if workers <= 1 or total <= 1:
        for i, item in enumerate(items):
            results[i] = func(item)
            if on_done is not None:
                on_done(i + 1, total)
        return results
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(workers, total), mp_context=context,
                             initializer=_warm_up) as pool:
        futures = {pool.submit(func, item): i for i, item in enumerate(items)}
        for done, future in enumerate(as_completed(futures), start=1):
            results[futures[future]] = future.result()
            if on_done is not None:
                on_done(done, total)
    return results


def default_workers() -> int:
    """Cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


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
    """One row per outcome of :func:`run_point`: point fields, every metric, status, wall time."""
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
    if workers > 1 and len(tasks) > 1:
        compile_once(tasks[0]["config"])
    outcomes = parallel_map(run_point, tasks, workers, on_done)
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


# --------------------------------------------------------------------------- figure tables

def _sweep(study: Study, mode: str, fins: Sequence[str] | None = None) -> pd.DataFrame:
    runs = study.runs
    base = study.base.drive
    sel = (runs["mode"] == mode) & (runs["eps_t"] == base.eps_t) & (runs["eps_p"] == base.eps_p)
    if fins is not None:
        sel &= runs["fin"].isin(list(fins))
    frame = runs[sel].copy()
    order = {fin: i for i, fin in enumerate(study.plan.fins)}
    frame["_fin_order"] = frame["fin"].map(order)
    return frame.sort_values(["_fin_order", "frequency_hz"]).drop(columns="_fin_order")


def _transient_frame(result: Any, columns: Sequence[str]) -> pd.DataFrame:
    data: dict[str, Any] = {"t_s": np.asarray(result.time)}
    for name in columns:
        values = np.asarray(result[name], dtype=float)
        if result.units.get(name) == "rad":
            data[f"{name}_deg"] = np.degrees(values)
        else:
            data[f"{name}_{result.units.get(name, '').replace('/', '_')}"] = values
    return pd.DataFrame(data)


FIG15_ORDER = ("gamma_R2", "gamma_R1", "gamma_L2", "gamma_L1")
"""Fig. 15's panels: (a) below right, (b) above right, (c) below left, (d) above left."""
FIG18_ORDER = ("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2")
"""Fig. 18's panels: (a) above right, (b) below right, (c) above left, (d) below left."""


def figure_tables(study: Study) -> dict[str, pd.DataFrame]:
    """The table behind each figure (and Tables III, IV), keyed by figure id."""
    bl = study.body_length
    plan = study.plan
    tables: dict[str, pd.DataFrame] = {}
    runs = study.runs

    grid = runs[(runs["fin"] == plan.main_fin) & (runs["mode"] == STRAIGHT)
                & (runs["frequency_hz"] == plan.eps_frequency)
                & runs["eps_t"].isin(plan.eps_t) & runs["eps_p"].isin(plan.eps_p)]
    tables["fig09"] = _cols(grid, ["eps_t", "eps_p", "mean_speed_m_s", "mean_speed_bl_s",
                                   "status"]).sort_values(["eps_p", "eps_t"]).reset_index(
                                       drop=True)

    straight = _sweep(study, STRAIGHT)
    turning = _sweep(study, plan.turn_mode)
    tables["fig10"] = _cols(straight, ["frequency_hz", "fin", "mean_speed_m_s",
                                       "mean_speed_bl_s", "status"]).reset_index(drop=True)
    fig11 = _cols(turning, ["frequency_hz", "fin", "turning_speed_m_s", "status"]).copy()
    fig11.insert(3, "turning_speed_bl_s", fig11["turning_speed_m_s"] / bl)
    tables["fig11"] = fig11.reset_index(drop=True)
    tables["fig12"] = _cols(turning, ["frequency_hz", "fin", "turning_radius_m",
                                      "turning_radius_bl", "status"]).reset_index(drop=True)

    for fig, kind, columns in (
            ("fig13", STRAIGHT, ("v_x",)), ("fig14", STRAIGHT, ("theta_R", "theta_L")),
            ("fig15", STRAIGHT, FIG15_ORDER), ("fig16", "turning", ("v_x",)),
            ("fig17", "turning", ("theta_R", "theta_L")), ("fig18", "turning", FIG18_ORDER)):
        result = study.transients.get(kind)
        if result is not None:
            tables[fig] = _transient_frame(result, columns)
        else:
            tables[fig] = pd.DataFrame({"t_s": []})

    main_s = straight[straight["fin"] == plan.main_fin]
    main_t = turning[turning["fin"] == plan.main_fin]
    tables["fig19"] = tables["fig10"][tables["fig10"]["fin"] == plan.main_fin].drop(
        columns="fin").reset_index(drop=True)
    tables["fig20"] = tables["fig11"][tables["fig11"]["fin"] == plan.main_fin].drop(
        columns="fin").reset_index(drop=True)
    tables["fig21"] = tables["fig12"][tables["fig12"]["fin"] == plan.main_fin].drop(
        columns="fin").reset_index(drop=True)
    fig22 = _cols(main_s, ["frequency_hz", "input_power_w", "cost_of_transport_j_kg_m",
                           "cost_of_transport_j_kg_bl", "mean_speed_m_s", "status"]).copy()
    fig22.insert(2, "input_power_mw", fig22["input_power_w"] * 1e3)
    tables["fig22"] = fig22.reset_index(drop=True)
    tables["fig23"] = _cols(main_s, ["frequency_hz", "efficiency", "mechanical_efficiency",
                                     "strouhal", "hinge_sweep_deg", "excursion_m",
                                     "status"]).reset_index(drop=True)

    tables["table3"] = pd.DataFrame(
        [{"quantity": q, "paper_straight": s, "paper_turning": t,
          "note": "simulation vs experiment (Eq. 18); needs the unpublished records"}
         for q, s, t in pv.TABLE_III])

    rows = []
    for row in pv.TABLE_IV:
        rows.append(_table4_row(row["reference"], row["speed_m_s"], row["speed_bl_s"],
                                row["radius_m"], row["radius_bl"], "paper"))
    best = _max_row(main_s, "mean_speed_m_s")
    radius = main_t["turning_radius_m"].dropna()
    rows.append(_table4_row(
        f"foldfin model ({study.preset}, {plan.main_fin})",
        best["mean_speed_m_s"] if best is not None else math.nan,
        best["mean_speed_m_s"] / bl if best is not None else math.nan,
        (float(radius.min()), float(radius.max())) if radius.size else None,
        (float(radius.min()) / bl, float(radius.max()) / bl) if radius.size else None,
        "model", best["frequency_hz"] if best is not None else math.nan))
    tables["table4"] = pd.DataFrame(rows)
    return tables


def _cols(frame: pd.DataFrame, columns: Sequence[str]) -> pd.DataFrame:
    """``frame[columns]``; a metric that no run reported becomes a column of NaN."""
    return frame.reindex(columns=list(columns))


def _table4_row(reference, speed, speed_bl, radius, radius_bl, source,
                frequency=math.nan) -> dict[str, Any]:
    return {"reference": reference, "source": source, "highest_speed_m_s": speed,
            "highest_speed_bl_s": speed_bl, "at_frequency_hz": frequency,
            "radius_min_m": radius[0] if radius else math.nan,
            "radius_max_m": radius[1] if radius else math.nan,
            "radius_min_bl": radius_bl[0] if radius_bl else math.nan,
            "radius_max_bl": radius_bl[1] if radius_bl else math.nan}


def _max_row(frame: pd.DataFrame, column: str) -> pd.Series | None:
    values = frame[column]
    if values.notna().sum() == 0:
        return None
    return frame.loc[values.idxmax()]


# --------------------------------------------------------------------------- comparisons

@dataclass(frozen=True)
class Comparison:
    """A paper value beside the model's."""

    paper: pv.PaperValue
    model: Any
    """The model's number, band ``(min, max)``, cell or answer; None when not computable."""
    model_text: str
    rel_diff: float | tuple[float, float] | None
    """``(model - paper) / paper``; for a band, that of its two ends."""
    agrees: bool | None
    """For bounds, bands, locations, cells and claims: whether the model satisfies the
    paper's statement; None for plain values and references."""
    detail: str = ""

    def rel_text(self) -> str:
        return format_rel(self.rel_diff)

    def agrees_text(self) -> str:
        return {True: "yes", False: "no", None: "—"}[self.agrees]

    def to_row(self) -> dict[str, Any]:
        rel = self.rel_diff
        lo, hi = (rel if isinstance(rel, tuple) else (rel, None))
        return {"key": self.paper.key, "quantity": self.paper.quantity,
                "source": self.paper.source, "figures": " ".join(self.paper.figures),
                "kind": self.paper.kind, "paper": self.paper.text,
                "paper_value": _plain(self.paper.value), "unit": self.paper.unit,
                "model": self.model_text, "model_value": _plain(self.model),
                "rel_diff": lo, "rel_diff_hi": hi,
                "agrees": "" if self.agrees is None else ("yes" if self.agrees else "no"),
                "detail": self.detail}


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return " ".join(_fmt(v) if isinstance(v, float) else str(v) for v in value)
    return value


def format_rel(rel: float | tuple[float, float] | None) -> str:
    """A relative difference as signed percent (``+5.2 %``); a band as ``lo / hi``."""
    if rel is None:
        return "—"
    if isinstance(rel, tuple):
        return " / ".join(format_rel(r) for r in rel)
    if not math.isfinite(rel):
        return "—"
    return f"{rel * 100:+.1f} %"


def _fmt(value: float, digits: int = 3) -> str:
    if value is None or not math.isfinite(value):
        return "—"
    return f"{value:.{digits}g}"


def _rel(model: float, paper: float) -> float | None:
    if model is None or not math.isfinite(model) or paper == 0:
        return None
    return (model - paper) / paper


def _slope(x: pd.Series, y: pd.Series) -> float:
    ok = x.notna() & y.notna()
    if ok.sum() < 2:
        return math.nan
    return float(np.polyfit(x[ok].to_numpy(float), y[ok].to_numpy(float), 1)[0])


def compare(study: Study, tables: dict[str, pd.DataFrame] | None = None) -> list[Comparison]:
    """Every entry of :data:`foldfin.paper_values.PAPER_VALUES` beside the model's value."""
    tables = figure_tables(study) if tables is None else tables
    bl = study.body_length
    plan = study.plan
    straight, turning = tables["fig10"], tables["fig12"]
    s2, t2, sp2 = tables["fig19"], tables["fig21"], tables["fig20"]
    out: list[Comparison] = []

    def number(key: str, model: float | None, text: str | None = None,
               detail: str = "") -> None:
        paper = pv.get(key)
        model = None if model is None or not math.isfinite(model) else float(model)
        unit = f" {paper.unit}" if paper.unit else ""
        shown = text if text is not None else (f"{_fmt(model)}{unit}" if model is not None
                                               else "—")
        out.append(Comparison(paper, model, shown, _rel(model, paper.value) if model is not None
                              else None, None, detail))

    def band(key: str, series: pd.Series, detail: str = "") -> None:
        paper = pv.get(key)
        series = series.dropna()
        if series.empty:
            out.append(Comparison(paper, None, "—", None, None, "no measurable run"))
            return
        lo, hi = float(series.min()), float(series.max())
        unit = f" {paper.unit}" if paper.unit else ""
        agrees = paper.value[0] <= lo and hi <= paper.value[1]
        out.append(Comparison(paper, (lo, hi), f"{_fmt(lo)}-{_fmt(hi)}{unit}",
                              (_rel(lo, paper.value[0]), _rel(hi, paper.value[1])), agrees,
                              detail))

    def claim(key: str, answer: str | None, detail: str) -> None:
        paper = pv.get(key)
        if answer is None:
            out.append(Comparison(paper, None, "n/a", None, None, detail))
        else:
            out.append(Comparison(paper, answer, answer, None, answer == paper.value, detail))

    def peak(frame: pd.DataFrame, column: str) -> pd.Series | None:
        return _max_row(frame, column)

    # ---- Fig. 9
    grid = tables["fig09"]
    paper = pv.get("fig9_best_cell")
    best = peak(grid, "mean_speed_m_s")
    if best is None:
        out.append(Comparison(paper, None, "—", None, None, "no measurable run"))
    else:
        cell = (float(best["eps_t"]), float(best["eps_p"]))
        at_paper = grid[(grid["eps_t"] == paper.value[0]) & (grid["eps_p"] == paper.value[1])]
        detail = f"best {best['mean_speed_m_s']:.3g} m/s"
        if len(at_paper) and math.isfinite(at_paper["mean_speed_m_s"].iloc[0]):
            detail += (f"; the paper's cell reaches {at_paper['mean_speed_m_s'].iloc[0]:.3g} m/s "
                       f"({at_paper['mean_speed_m_s'].iloc[0] / best['mean_speed_m_s']:.0%})")
        elif not len(at_paper):
            detail += "; the paper's cell is not in this plan"
        out.append(Comparison(paper, cell, f"eps_T = {cell[0]:g}, eps_P = {cell[1]:g}", None,
                              cell == paper.value, detail))

    # ---- Sec. 5.1
    best = peak(s2, "mean_speed_m_s")
    number("straight_speed_max", None if best is None else best["mean_speed_m_s"],
          None if best is None else f"{best['mean_speed_m_s']:.3g} m/s "
          f"({best['mean_speed_m_s'] / bl:.2f} BL/s) at {best['frequency_hz']:g} Hz")
    number("straight_speed_max_bl", None if best is None else best["mean_speed_m_s"] / bl)
    at = s2[s2["frequency_hz"] == plan.transient_frequency]["mean_speed_m_s"]
    speed = float(at.iloc[0]) if len(at) else None
    number("straight_speed_075", speed, None if speed is None or not math.isfinite(speed) else
          f"{speed:.3g} m/s ({speed / bl:.2f} BL/s)")
    best_t = peak(sp2, "turning_speed_m_s")
    number("turning_speed_max", None if best_t is None else best_t["turning_speed_m_s"],
          None if best_t is None else f"{best_t['turning_speed_m_s']:.3g} m/s "
          f"({best_t['turning_speed_m_s'] / bl:.2f} BL/s) at {best_t['frequency_hz']:g} Hz")
    number("turning_speed_max_bl", None if best_t is None else best_t["turning_speed_m_s"] / bl)

    paper = pv.get("peak_band")
    if best is None:
        out.append(Comparison(paper, None, "—", None, None, ""))
    else:
        f = float(best["frequency_hz"])
        out.append(Comparison(paper, f, f"{f:g} Hz", None,
                              paper.value[0] <= f <= paper.value[1], f"fin {plan.main_fin}"))

    fin_best = straight.groupby("fin")["mean_speed_m_s"].max().dropna()
    fin_mean = straight.groupby("fin")["mean_speed_m_s"].mean().dropna()
    every_fin = set(plan.fins) == set(FIN_TYPES) and len(fin_best) == len(plan.fins)
    speeds = ", ".join(f"{fin} {v:.3g}" for fin, v in fin_best.items())
    claim("fastest_fin", str(fin_best.idxmax()) if every_fin else None,
          f"highest speed (m/s): {speeds}" if every_fin else "needs every fin type in the plan")
    means = ", ".join(f"{fin} {v:.3g}" for fin, v in fin_mean.items())
    claim("slowest_fin", str(fin_mean.idxmin()) if every_fin else None,
          f"mean speed (m/s): {means}" if every_fin else "needs every fin type in the plan")
    peaks = {fin: float(g.loc[g["mean_speed_m_s"].idxmax(), "frequency_hz"])
             for fin, g in straight.groupby("fin") if g["mean_speed_m_s"].notna().any()}
    if every_fin and len(peaks) == len(FIN_TYPES):
        later = min(peaks["T3"], peaks["T4"]) > max(peaks["T1"], peaks["T2"])
        claim("stiff_fins_peak_later", "yes" if later else "no",
              "peak at (Hz): " + ", ".join(f"{fin} {f:g}" for fin, f in peaks.items()))
    else:
        claim("stiff_fins_peak_later", None, "needs every fin type in the plan")
    slopes = {fin: _slope(g["frequency_hz"], g["turning_radius_m"])
              for fin, g in turning.groupby("fin")}
    finite = {fin: s for fin, s in slopes.items() if math.isfinite(s)}
    claim("radius_falls_with_frequency",
          ("yes" if all(s < 0 for s in finite.values()) else "no") if finite else None,
          "slope (m/Hz): " + ", ".join(f"{fin} {s:+.3g}" for fin, s in finite.items()))
    radius_mean = turning.groupby("fin")["turning_radius_m"].mean().dropna()
    if every_fin and len(radius_mean) == len(FIN_TYPES):
        tighter = max(radius_mean["T3"], radius_mean["T4"]) < min(radius_mean["T1"],
                                                                  radius_mean["T2"])
        claim("stiff_fins_smaller_radius", "yes" if tighter else "no",
              "mean radius (m): " + ", ".join(f"{fin} {v:.3g}" for fin, v in radius_mean.items()))
    else:
        claim("stiff_fins_smaller_radius", None, "needs every fin type in the plan")

    # ---- Sec. 5.3
    for key, frame, column in (("straight_peak_frequency", s2, "mean_speed_m_s"),
                               ("turning_peak_frequency", sp2, "turning_speed_m_s")):
        paper = pv.get(key)
        row = peak(frame, column)
        if row is None:
            out.append(Comparison(paper, None, "—", None, None, ""))
        else:
            f = float(row["frequency_hz"])
            out.append(Comparison(paper, f, f"{f:g} Hz", _rel(f, paper.value),
                                  f == paper.value, f"grid step {_grid_step(plan)} Hz"))
    band("turning_radius_range", t2["turning_radius_m"], f"fin {plan.main_fin}")
    band("turning_radius_range_bl", t2["turning_radius_bl"], f"fin {plan.main_fin}")
    for key in ("rel_error_straight_speed", "rel_error_turning_speed",
                "rel_error_turning_radius"):
        out.append(Comparison(pv.get(key), None, "—", None, None,
                              "compares simulation with the experiment; needs its records"))

    # ---- Sec. 5.4
    fig22, fig23 = tables["fig22"], tables["fig23"]
    paper = pv.get("input_power_max")
    power = fig22["input_power_w"].dropna()
    if power.empty:
        out.append(Comparison(paper, None, "—", None, None, ""))
    else:
        pmax = float(power.max())
        f = float(fig22.loc[power.idxmax(), "frequency_hz"])
        out.append(Comparison(paper, pmax, f"max {pmax * 1e3:.3g} mW at {f:g} Hz",
                              _rel(pmax, paper.value), pmax < paper.value,
                              f"min {float(power.min()) * 1e3:.3g} mW"))
    band("cot_range", fig22["cost_of_transport_j_kg_m"])
    band("cot_bl_range", fig22["cost_of_transport_j_kg_bl"])
    row = peak(fig23, "mechanical_efficiency")
    number("mechanical_efficiency_max", None if row is None else row["mechanical_efficiency"],
          None if row is None else f"{row['mechanical_efficiency'] * 100:.3g} % at "
          f"{row['frequency_hz']:g} Hz")
    slope = _slope(fig23["frequency_hz"], fig23["efficiency"])
    claim("efficiency_falls_with_frequency",
          None if not math.isfinite(slope) else ("yes" if slope < 0 else "no"),
          f"slope of eta: {slope * 100:+.3g} %/Hz" if math.isfinite(slope) else "")
    at = fig23[fig23["frequency_hz"] == plan.transient_frequency]["strouhal"]
    number("strouhal_075", float(at.iloc[0]) if len(at) else None)
    order = {entry.key: i for i, entry in enumerate(pv.PAPER_VALUES)}
    return sorted(out, key=lambda c: order[c.paper.key])


def _grid_step(plan: Plan) -> str:
    f = sorted(plan.frequencies)
    return f"{min(np.diff(f)):g}" if len(f) > 1 else "—"


# --------------------------------------------------------------------------- the command

FIGURE_IDS = ("fig09", "fig10", "fig11", "fig12", "fig13", "fig14", "fig15", "fig16", "fig17",
              "fig18", "fig19", "fig20", "fig21", "fig22", "fig23")
TABLE_IDS = ("table3", "table4")


def expected_files(out: str | Path) -> list[Path]:
    """Every file :func:`reproduce` writes into ``out``."""
    from foldfin.reproduce_figures import FIGURES

    out = Path(out)
    files = [out / name for name in ("report.md", "report.html", "comparison.csv", "runs.csv",
                                     "config.toml", "manifest.json")]
    for fig in FIGURE_IDS:
        stem = FIGURES[fig].stem
        files += [out / "figures" / f"{stem}.png", out / "figures" / f"{stem}.svg",
                  out / "data" / f"{stem}.csv"]
    files += [out / "data" / f"{TABLE_STEMS[t]}.csv" for t in TABLE_IDS]
    return files


TABLE_STEMS = {"table3": "table3_nrmse", "table4": "table4_comparison"}


def environment() -> dict[str, str]:
    """Versions of what produced a study."""
    import matplotlib
    import numba

    return {"foldfin": __version__, "python": platform.python_version(),
            "numpy": np.__version__, "numba": numba.__version__, "pandas": pd.__version__,
            "matplotlib": matplotlib.__version__, "platform": platform.platform()}


def reproduce(out: str | Path, *, preset: str = "paper", plan: Plan = FULL, workers: int = 1,
              duration: float | None = None,
              on_done: Callable[[int, int], None] | None = None,
              command: str | None = None) -> dict[str, Any]:
    """Run every study of ``plan`` and write figures, CSVs and reports into ``out``.

    Returns the manifest (also written as ``manifest.json``): versions, plan, preset, timings,
    the files written and the comparisons.
    """
    from foldfin import report
    from foldfin.config.files import to_toml
    from foldfin.reproduce_figures import render_all

    start = time.perf_counter()
    out = Path(out)
    study = run_study(plan, preset, workers=workers, duration=duration, on_done=on_done)
    tables = figure_tables(study)
    comparisons = compare(study, tables)

    (out / "figures").mkdir(parents=True, exist_ok=True)
    (out / "data").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    stems = render_all(tables, out, context=figure_context(study, comparisons),
                       workers=workers)
    study.timings["figures_s"] = time.perf_counter() - t0
    for table_id in TABLE_IDS:
        _write_csv(tables[table_id], out / "data" / f"{TABLE_STEMS[table_id]}.csv")
    _write_csv(study.runs, out / "runs.csv")
    _write_csv(pd.DataFrame([c.to_row() for c in comparisons]), out / "comparison.csv")
    (out / "config.toml").write_text(to_toml(
        study.base, preset=preset, fin=plan.main_fin,
        header=(f"foldfin {__version__}: base configuration of `foldfin reproduce` "
                f"(preset {preset}, fin {plan.main_fin}); each run overrides drive.mode, "
                "drive.frequency, drive.eps_t, drive.eps_p and the fin type")), encoding="utf-8")

    manifest = {
        "foldfin_version": __version__, "created": datetime.now(UTC).isoformat(
            timespec="seconds"), "command": command or " ".join(sys.argv),
        "preset": preset, "plan": plan.to_dict(), "workers": workers,
        "n_runs": int(len(study.runs)),
        "n_failed": int((study.runs["status"] != "ok").sum()),
        "environment": environment(), "figures": stems,
        "timings_s": {}, "comparisons": [c.to_row() for c in comparisons],
    }
    study.timings["total_s"] = time.perf_counter() - start
    manifest["timings_s"] = {k: round(v, 3) for k, v in study.timings.items()}
    report.write_reports(out, study=study, tables=tables, comparisons=comparisons,
                         manifest=manifest, stems=stems)
    study.timings["total_s"] = time.perf_counter() - start
    manifest["timings_s"] = {k: round(v, 3) for k, v in study.timings.items()}
    (out / "manifest.json").write_text(json.dumps(_json_safe(manifest), indent=2) + "\n",
                                       encoding="utf-8")
    manifest["study"] = study
    return manifest


def figure_context(study: Study, comparisons: Sequence[Comparison]) -> dict[str, Any]:
    """Labels and model numbers the figures print (plain, picklable data)."""
    runs = study.runs
    base = study.base.drive
    plan = study.plan
    notes: dict[str, float] = {}
    for kind, mode in (("straight", STRAIGHT), ("turning", plan.turn_mode)):
        row = runs[(runs["fin"] == plan.main_fin) & (runs["mode"] == mode)
                   & (runs["frequency_hz"] == plan.transient_frequency)
                   & (runs["eps_t"] == base.eps_t) & (runs["eps_p"] == base.eps_p)]
        if len(row):
            notes[f"{kind}_mean_speed"] = float(row["mean_speed_m_s"].iloc[0])
            notes[f"{kind}_steady_from"] = float(row["steady_from_s"].iloc[0])
    return {"preset": study.preset, "body_length": study.body_length,
            "version": __version__, "main_fin": plan.main_fin, "fins": list(plan.fins),
            "transient_frequency": plan.transient_frequency, "turn_mode": plan.turn_mode,
            "eps_frequency": plan.eps_frequency, "default_eps": (base.eps_t, base.eps_p),
            "notes": notes}


def _write_csv(frame: pd.DataFrame, path: Path) -> None:
    frame.to_csv(path, index=False, float_format="%.10g")


def _json_safe(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items() if k != "study"}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
