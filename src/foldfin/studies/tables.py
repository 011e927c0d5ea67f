"""The table behind each figure and table of the paper, derived from a :class:`Study`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from foldfin import paper_values as pv
from foldfin.studies.plan import PANEL_MATERIAL, STRAIGHT
from foldfin.studies.run import Study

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

    tables["panels"] = panel_table(study)

    tables["table3"] = pd.DataFrame(
        [{"quantity": q, "paper_straight": s, "paper_turning": t,
          "note": "simulation vs experiment (Eq. 18); needs the unpublished records"}
         for q, s, t in pv.TABLE_III])

    rows = []
    for row in pv.TABLE_IV:
        rows.append(_table4_row(row["reference"], row["speed_m_s"], row["speed_bl_s"],
                                row["radius_m"], row["radius_bl"], "paper"))
    best = max_row(main_s, "mean_speed_m_s")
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


PANEL_COLUMNS = ("panel", "panel_segments", "youngs_modulus_pa", "panel_thickness_m",
                 "e_t3_n_m", "mean_speed_m_s", "mean_speed_bl_s", "cost_of_transport_j_kg_m",
                 "input_power_w", "status")
"""The columns of the panel-stiffness table."""


def panel_table(study: Study) -> pd.DataFrame:
    """The table of the panel-stiffness figure: one row per bending panel, softest first
    (its bending stiffness per unit width is E t^3 / 12; ``e_t3_n_m`` is E t^3, N m), then
    the rigid panel, the limit E t^3 -> infinity: the main fin's straight run at the
    transient frequency."""
    plan, base = study.plan, study.base
    runs = study.runs
    rigid = _cols(runs[(runs["fin"] == plan.main_fin) & (runs["mode"] == STRAIGHT)
                       & (runs["frequency_hz"] == plan.transient_frequency)
                       & (runs["eps_t"] == base.drive.eps_t)
                       & (runs["eps_p"] == base.drive.eps_p)], PANEL_COLUMNS).copy()
    rigid["panel"] = "rigid"
    rigid["panel_segments"] = 1
    rigid["youngs_modulus_pa"] = math.inf
    rigid["panel_thickness_m"] = base.panel.thickness
    rigid["e_t3_n_m"] = math.inf
    if study.panels.empty:
        return rigid.reset_index(drop=True)
    bending = _cols(study.panels, PANEL_COLUMNS).copy()
    bending["panel"] = PANEL_MATERIAL
    bending["e_t3_n_m"] = bending["youngs_modulus_pa"] * bending["panel_thickness_m"] ** 3
    bending = bending.sort_values("youngs_modulus_pa")
    return pd.concat([bending, rigid], ignore_index=True)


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


def max_row(frame: pd.DataFrame, column: str) -> pd.Series | None:
    values = frame[column]
    if values.notna().sum() == 0:
        return None
    return frame.loc[values.idxmax()]


# --------------------------------------------------------------------------- the command

FIGURE_IDS = ("fig09", "fig10", "fig11", "fig12", "fig13", "fig14", "fig15", "fig16", "fig17",
              "fig18", "fig19", "fig20", "fig21", "fig22", "fig23", "panels")
TABLE_IDS = ("table3", "table4")

TABLE_STEMS = {"table3": "table3_nrmse", "table4": "table4_comparison"}


