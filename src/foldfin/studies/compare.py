"""The model beside the numbers the paper reports (data in :mod:`foldfin.paper_values`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from foldfin import paper_values as pv
from foldfin.config.presets import FIN_TYPES
from foldfin.studies.plan import Plan
from foldfin.studies.run import Study
from foldfin.studies.tables import figure_tables, max_row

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


class _Entries:
    """The comparisons as they are collected: one method per kind of paper entry."""

    def __init__(self) -> None:
        self.out: list[Comparison] = []

    def add(self, comparison: Comparison) -> None:
        self.out.append(comparison)

    def missing(self, key: str, detail: str = "") -> None:
        self.out.append(Comparison(pv.get(key), None, "—", None, None, detail))

    def number(self, key: str, model: float | None, text: str | None = None,
               detail: str = "") -> None:
        """A reported number beside the model's, with the relative difference."""
        paper = pv.get(key)
        model = None if model is None or not math.isfinite(model) else float(model)
        unit = f" {paper.unit}" if paper.unit else ""
        shown = text if text is not None else (f"{_fmt(model)}{unit}" if model is not None
                                               else "—")
        self.out.append(Comparison(paper, model, shown, _rel(model, paper.value)
                                   if model is not None else None, None, detail))

    def band(self, key: str, series: pd.Series, detail: str = "") -> None:
        """A reported range beside the range of the model's values."""
        paper = pv.get(key)
        series = series.dropna()
        if series.empty:
            self.out.append(Comparison(paper, None, "—", None, None, "no measurable run"))
            return
        lo, hi = float(series.min()), float(series.max())
        unit = f" {paper.unit}" if paper.unit else ""
        agrees = paper.value[0] <= lo and hi <= paper.value[1]
        self.out.append(Comparison(paper, (lo, hi), f"{_fmt(lo)}-{_fmt(hi)}{unit}",
                                   (_rel(lo, paper.value[0]), _rel(hi, paper.value[1])),
                                   agrees, detail))

    def claim(self, key: str, answer: str | None, detail: str) -> None:
        """A qualitative claim of the paper and the model's answer to it."""
        paper = pv.get(key)
        if answer is None:
            self.out.append(Comparison(paper, None, "n/a", None, None, detail))
        else:
            self.out.append(Comparison(paper, answer, answer, None, answer == paper.value,
                                       detail))


def _fig9(entries: _Entries, tables: dict[str, pd.DataFrame]) -> None:
    """Sec. 4.3, Fig. 9: the best (eps_T, eps_P) cell."""
    grid = tables["fig09"]
    paper = pv.get("fig9_best_cell")
    best = max_row(grid, "mean_speed_m_s")
    if best is None:
        entries.missing("fig9_best_cell", "no measurable run")
        return
    cell = (float(best["eps_t"]), float(best["eps_p"]))
    at_paper = grid[(grid["eps_t"] == paper.value[0]) & (grid["eps_p"] == paper.value[1])]
    detail = f"best {best['mean_speed_m_s']:.3g} m/s"
    if len(at_paper) and math.isfinite(at_paper["mean_speed_m_s"].iloc[0]):
        detail += (f"; the paper's cell reaches {at_paper['mean_speed_m_s'].iloc[0]:.3g} m/s "
                   f"({at_paper['mean_speed_m_s'].iloc[0] / best['mean_speed_m_s']:.0%})")
    elif not len(at_paper):
        detail += "; the paper's cell is not in this plan"
    entries.add(Comparison(paper, cell, f"eps_T = {cell[0]:g}, eps_P = {cell[1]:g}", None,
                           cell == paper.value, detail))


def _sec51_speeds(entries: _Entries, tables: dict[str, pd.DataFrame], plan: Plan,
                  bl: float) -> None:
    """Sec. 5.1: the highest speeds, the speed at 0.75 Hz, the peak's frequency band."""
    s2, sp2 = tables["fig19"], tables["fig20"]
    best = max_row(s2, "mean_speed_m_s")
    entries.number("straight_speed_max", None if best is None else best["mean_speed_m_s"],
                   None if best is None else f"{best['mean_speed_m_s']:.3g} m/s "
                   f"({best['mean_speed_m_s'] / bl:.2f} BL/s) at {best['frequency_hz']:g} Hz")
    entries.number("straight_speed_max_bl",
                   None if best is None else best["mean_speed_m_s"] / bl)
    at = s2[s2["frequency_hz"] == plan.transient_frequency]["mean_speed_m_s"]
    speed = float(at.iloc[0]) if len(at) else None
    entries.number("straight_speed_075", speed,
                   None if speed is None or not math.isfinite(speed) else
                   f"{speed:.3g} m/s ({speed / bl:.2f} BL/s)")
    best_t = max_row(sp2, "turning_speed_m_s")
    entries.number("turning_speed_max", None if best_t is None else best_t["turning_speed_m_s"],
                   None if best_t is None else f"{best_t['turning_speed_m_s']:.3g} m/s "
                   f"({best_t['turning_speed_m_s'] / bl:.2f} BL/s) at "
                   f"{best_t['frequency_hz']:g} Hz")
    entries.number("turning_speed_max_bl",
                   None if best_t is None else best_t["turning_speed_m_s"] / bl)
    paper = pv.get("peak_band")
    if best is None:
        entries.missing("peak_band")
    else:
        f = float(best["frequency_hz"])
        entries.add(Comparison(paper, f, f"{f:g} Hz", None,
                               paper.value[0] <= f <= paper.value[1], f"fin {plan.main_fin}"))


def _sec51_fins(entries: _Entries, tables: dict[str, pd.DataFrame], plan: Plan) -> None:
    """Sec. 5.1: the paper's claims on the fin types (Figs. 10-12)."""
    straight, turning = tables["fig10"], tables["fig12"]
    fin_best = straight.groupby("fin")["mean_speed_m_s"].max().dropna()
    fin_mean = straight.groupby("fin")["mean_speed_m_s"].mean().dropna()
    every_fin = set(plan.fins) == set(FIN_TYPES) and len(fin_best) == len(plan.fins)
    speeds = ", ".join(f"{fin} {v:.3g}" for fin, v in fin_best.items())
    entries.claim("fastest_fin", str(fin_best.idxmax()) if every_fin else None,
                  f"highest speed (m/s): {speeds}" if every_fin
                  else "needs every fin type in the plan")
    means = ", ".join(f"{fin} {v:.3g}" for fin, v in fin_mean.items())
    entries.claim("slowest_fin", str(fin_mean.idxmin()) if every_fin else None,
                  f"mean speed (m/s): {means}" if every_fin
                  else "needs every fin type in the plan")
    peaks = {fin: float(g.loc[g["mean_speed_m_s"].idxmax(), "frequency_hz"])
             for fin, g in straight.groupby("fin") if g["mean_speed_m_s"].notna().any()}
    if every_fin and len(peaks) == len(FIN_TYPES):
        later = min(peaks["T3"], peaks["T4"]) > max(peaks["T1"], peaks["T2"])
        entries.claim("stiff_fins_peak_later", "yes" if later else "no",
                      "peak at (Hz): " + ", ".join(f"{fin} {f:g}" for fin, f in peaks.items()))
    else:
        entries.claim("stiff_fins_peak_later", None, "needs every fin type in the plan")
    slopes = {fin: _slope(g["frequency_hz"], g["turning_radius_m"])
              for fin, g in turning.groupby("fin")}
    finite = {fin: s for fin, s in slopes.items() if math.isfinite(s)}
    entries.claim("radius_falls_with_frequency",
                  ("yes" if all(s < 0 for s in finite.values()) else "no") if finite else None,
                  "slope (m/Hz): " + ", ".join(f"{fin} {s:+.3g}" for fin, s in finite.items()))
    radius_mean = turning.groupby("fin")["turning_radius_m"].mean().dropna()
    if every_fin and len(radius_mean) == len(FIN_TYPES):
        tighter = max(radius_mean["T3"], radius_mean["T4"]) < min(radius_mean["T1"],
                                                                  radius_mean["T2"])
        entries.claim("stiff_fins_smaller_radius", "yes" if tighter else "no",
                      "mean radius (m): " + ", ".join(f"{fin} {v:.3g}"
                                                      for fin, v in radius_mean.items()))
    else:
        entries.claim("stiff_fins_smaller_radius", None, "needs every fin type in the plan")


def _sec53(entries: _Entries, tables: dict[str, pd.DataFrame], plan: Plan) -> None:
    """Sec. 5.3: peak frequencies and the turning radius band (Figs. 19-21)."""
    s2, t2, sp2 = tables["fig19"], tables["fig21"], tables["fig20"]
    for key, frame, column in (("straight_peak_frequency", s2, "mean_speed_m_s"),
                               ("turning_peak_frequency", sp2, "turning_speed_m_s")):
        paper = pv.get(key)
        row = max_row(frame, column)
        if row is None:
            entries.missing(key)
        else:
            f = float(row["frequency_hz"])
            entries.add(Comparison(paper, f, f"{f:g} Hz", _rel(f, paper.value),
                                   f == paper.value, f"grid step {_grid_step(plan)} Hz"))
    entries.band("turning_radius_range", t2["turning_radius_m"], f"fin {plan.main_fin}")
    entries.band("turning_radius_range_bl", t2["turning_radius_bl"], f"fin {plan.main_fin}")
    for key in ("rel_error_straight_speed", "rel_error_turning_speed",
                "rel_error_turning_radius"):
        entries.missing(key, "compares simulation with the experiment; needs its records")


def _sec54(entries: _Entries, tables: dict[str, pd.DataFrame], plan: Plan) -> None:
    """Sec. 5.4: power, cost of transport, efficiencies, Strouhal number (Figs. 22-23)."""
    fig22, fig23 = tables["fig22"], tables["fig23"]
    paper = pv.get("input_power_max")
    power = fig22["input_power_w"].dropna()
    if power.empty:
        entries.missing("input_power_max")
    else:
        pmax = float(power.max())
        f = float(fig22.loc[power.idxmax(), "frequency_hz"])
        entries.add(Comparison(paper, pmax, f"max {pmax * 1e3:.3g} mW at {f:g} Hz",
                               _rel(pmax, paper.value), pmax < paper.value,
                               f"min {float(power.min()) * 1e3:.3g} mW"))
    entries.band("cot_range", fig22["cost_of_transport_j_kg_m"])
    entries.band("cot_bl_range", fig22["cost_of_transport_j_kg_bl"])
    row = max_row(fig23, "mechanical_efficiency")
    entries.number("mechanical_efficiency_max",
                   None if row is None else row["mechanical_efficiency"],
                   None if row is None else f"{row['mechanical_efficiency'] * 100:.3g} % at "
                   f"{row['frequency_hz']:g} Hz")
    slope = _slope(fig23["frequency_hz"], fig23["efficiency"])
    entries.claim("efficiency_falls_with_frequency",
                  None if not math.isfinite(slope) else ("yes" if slope < 0 else "no"),
                  f"slope of eta: {slope * 100:+.3g} %/Hz" if math.isfinite(slope) else "")
    at = fig23[fig23["frequency_hz"] == plan.transient_frequency]["strouhal"]
    entries.number("strouhal_075", float(at.iloc[0]) if len(at) else None)


def compare(study: Study, tables: dict[str, pd.DataFrame] | None = None) -> list[Comparison]:
    """Every entry of :data:`foldfin.paper_values.PAPER_VALUES` beside the model's value,
    section by section (Fig. 9, Sec. 5.1, 5.3, 5.4), in the order of ``PAPER_VALUES``."""
    tables = figure_tables(study) if tables is None else tables
    entries = _Entries()
    _fig9(entries, tables)
    _sec51_speeds(entries, tables, study.plan, study.body_length)
    _sec51_fins(entries, tables, study.plan)
    _sec53(entries, tables, study.plan)
    _sec54(entries, tables, study.plan)
    order = {entry.key: i for i, entry in enumerate(pv.PAPER_VALUES)}
    return sorted(entries.out, key=lambda c: order[c.paper.key])


def _grid_step(plan: Plan) -> str:
    f = sorted(plan.frequencies)
    return f"{min(np.diff(f)):g}" if len(f) > 1 else "—"


