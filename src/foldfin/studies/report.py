"""The report of ``foldfin reproduce``: its content, as blocks of a
:class:`~foldfin.formats.document.Document`.

:mod:`foldfin.formats.document` renders them as ``report.md`` (linking the PNGs in
``figures/``) and as one self-contained ``report.html`` (the same PNGs embedded).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from foldfin import paper_values as pv
from foldfin.formats.document import Block, Document, to_html, to_markdown
from foldfin.formats.paths import write_text_atomic
from foldfin.studies.figures import FIGURES

__all__ = ["TITLE", "build_blocks", "write_reports"]

TITLE = "foldfin reproduce"
"""The HTML page's title."""


_COMPARISON_HEADER = ("quantity", "paper", "source", "model", "rel. diff.", "agrees", "note")


def _comparison_rows(comparisons: Sequence[Any]) -> list[list[str]]:
    rows = []
    for c in comparisons:
        note = c.detail or c.paper.note
        rows.append([c.paper.quantity, c.paper.text, c.paper.source, c.model_text,
                     c.rel_text(), c.agrees_text(), note])
    return rows


def _num(value: Any, digits: int = 3) -> str:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return "—" if value is None else str(value)
    return f"{number:.{digits}g}" if math.isfinite(number) else "—"


def _table3_rows(kind: str, names: Sequence[str]) -> list[list[str]]:
    column = 1 if kind == "straight" else 2
    rows = []
    for entry in pv.TABLE_III:
        if entry[0] in names:
            rows.append([f"nRMSE Δ{entry[0]}", f"{entry[column]:.4f}", "Sec. 5.2, Table III",
                         "—", "—", "—", "simulation vs experiment; needs its records"])
    return rows


_TRANSIENT_TABLE3 = {
    "fig13": ("straight", ("v_x",)), "fig14": ("straight", ("theta_R", "theta_L")),
    "fig15": ("straight", ("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2")),
    "fig16": ("turning", ("v_x",)), "fig17": ("turning", ("theta_R", "theta_L")),
    "fig18": ("turning", ("gamma_R1", "gamma_R2", "gamma_L1", "gamma_L2")),
}


def _model_notes(fig_id: str, tables: dict[str, pd.DataFrame], study: Any) -> list[str]:
    """One-line statements of what the model's figure shows (from its table)."""
    runs = study.runs
    plan = study.plan
    base = study.base.drive
    notes = []
    if fig_id in _TRANSIENT_TABLE3:
        kind = _TRANSIENT_TABLE3[fig_id][0]
        mode = "straight" if kind == "straight" else plan.turn_mode
        row = runs[(runs["fin"] == plan.main_fin) & (runs["mode"] == mode)
                   & (runs["frequency_hz"] == plan.transient_frequency)
                   & (runs["eps_t"] == base.eps_t) & (runs["eps_p"] == base.eps_p)]
        if len(row):
            r = row.iloc[0]
            notes.append(
                f"Model, fin {plan.main_fin}, {mode}, {plan.transient_frequency:g} Hz: steady "
                f"from t = {_num(r['steady_from_s'])} s, mean speed {_num(r['mean_speed_m_s'])}"
                f" m/s, driven-fin hinge sweep {_num(r['hinge_sweep_deg'])} deg about "
                f"{_num(r['mean_hinge_deg'])} deg, largest fold {_num(r['max_fold_deg'])} deg.")
    if fig_id == "panels":
        notes += _panel_notes(tables["panels"])
    return notes


def _panel_notes(table: pd.DataFrame) -> list[str]:
    """What the panel-stiffness table shows: the softest and the fastest bending panel beside
    the rigid one."""
    bending = table[table["e_t3_n_m"] < math.inf].dropna(subset=["mean_speed_m_s"])
    rigid = table[table["e_t3_n_m"] == math.inf]
    if bending.empty or rigid.empty:
        return []
    r = rigid.iloc[0]

    def line(what: str, row: pd.Series) -> str:
        return (f"{what}: E = {_num(row['youngs_modulus_pa'] / 1e6)} MPa (E t^3 = "
                f"{_num(row['e_t3_n_m'])} N m), mean speed {_num(row['mean_speed_m_s'])} m/s, "
                f"COT {_num(row['cost_of_transport_j_kg_m'])} J/(kg m)")

    fastest = bending.loc[bending["mean_speed_m_s"].idxmax()]
    return [f"Model, {line('softest panel', bending.iloc[0])}; "
            f"{line('fastest', fastest)}; rigid panel: mean speed "
            f"{_num(r['mean_speed_m_s'])} m/s, COT {_num(r['cost_of_transport_j_kg_m'])} "
            f"J/(kg m)."]


def build_blocks(*, study: Any, tables: dict[str, pd.DataFrame], comparisons: Sequence[Any],
                 manifest: dict[str, Any], stems: dict[str, str]) -> list[Block]:
    """The report's content: the comparison with the paper, each figure beside the paper's
    numbers for it, Tables III and IV, the configuration and versions."""

    plan = study.plan
    timings = manifest.get("timings_s", {})
    doc = Document()
    doc.h(1, "foldfin reproduce: the paper's Sections 4.3-5.4 with the model")
    doc.p(
        f"Produced by foldfin {manifest['foldfin_version']} on {manifest['created']} with "
        f"preset `{study.preset}` and plan `{plan.name}`: {manifest['n_runs']} runs "
        f"({manifest['n_failed']} without a steady measurement), {study.workers} worker(s), "
        f"{_num(timings.get('total_s'), 3)} s in all ({_num(timings.get('runs_s'), 3)} s of "
        f"runs, {_num(timings.get('figures_s'), 3)} s of figures). Paper: {pv.PAPER}.")
    doc.p(
        "Every figure is the model's; the paper's figures show experiments (Figs. 9-12) or "
        "simulation beside experiment (Figs. 13-23). Each figure is followed by the numbers "
        "the paper reports for it, the model's value, the relative difference "
        "(model - paper) / paper and, where the paper states a bound, a band, a location or a "
        "trend, whether the model meets it. The CSV behind each figure is in `data/`, every "
        "run in `runs.csv`, this table in `comparison.csv`.")
    doc.h(2, "Model against paper")
    doc.table(_COMPARISON_HEADER, _comparison_rows(comparisons), verdicts="agrees")

    for fig_id, spec in FIGURES.items():
        name = f"Fig. {int(fig_id[3:])}" if fig_id[3:].isdigit() else "Panel stiffness"
        doc.h(2, f"{name}: {spec.caption} ({spec.source})")
        side = Document()
        related = [c for c in comparisons if fig_id in c.paper.figures]
        rows = _comparison_rows(related)
        if fig_id in _TRANSIENT_TABLE3:
            rows += _table3_rows(*_TRANSIENT_TABLE3[fig_id])
        if rows:
            side.table(_COMPARISON_HEADER, rows, verdicts="agrees")
        else:
            side.p("The paper reports no number for this figure.")
        for note in _model_notes(fig_id, tables, study):
            side.p(note)
        side.p(f"Data: `data/{stems[fig_id]}.csv` ({len(tables[fig_id])} rows).")
        doc.figure(f"figures/{stems[fig_id]}.png", f"{name} (model)", side=side.blocks)

    doc.h(2, "Table III: nRMSE of the robot parameters (Sec. 5.2)")
    doc.p(
        "Eq. 18 compares the simulated with the measured transients at 0.75 Hz. The paper "
        "does not publish the measured records, so the model cannot recompute these; they "
        "are shown as printed (`data/table3_nrmse.csv`).")
    doc.table(("quantity", "straight swimming", "turning"),
              [[f"Δ{q}", f"{s:.4f}", f"{t:.4f}"] for q, s, t in pv.TABLE_III])

    doc.h(2, "Table IV: swimming performance of several robots (Sec. 5.4)")
    rows = []
    for _, r in tables["table4"].iterrows():
        speed = f"{_num(r['highest_speed_m_s'])} m/s ({_num(r['highest_speed_bl_s'], 2)} BL/s)"
        if r["source"] == "model" and math.isfinite(r["at_frequency_hz"]):
            speed += f" at {r['at_frequency_hz']:g} Hz"
        if math.isfinite(r["radius_min_m"]):
            radius = (f"{_num(r['radius_min_m'], 2)}-{_num(r['radius_max_m'], 2)} m "
                      f"({_num(r['radius_min_bl'], 3)}-{_num(r['radius_max_bl'], 3)} BL)")
        else:
            radius = "—"
        rows.append([str(r["reference"]), speed, radius])
    doc.table(("reference", "highest average speed", "average turning radius"), rows)

    doc.h(2, "Configuration and version")
    env = manifest.get("environment", {})
    doc.table(("item", "value"), [
        ["foldfin", manifest["foldfin_version"]],
        ["command", manifest.get("command", "")],
        ["preset", study.preset],
        ["plan", plan.name],
        ["fins", ", ".join(plan.fins)],
        ["frequencies (Hz)", ", ".join(f"{f:g}" for f in plan.frequencies)],
        ["Fig. 9 grid", f"eps_T {', '.join(f'{v:g}' for v in plan.eps_t)}; eps_P "
                        f"{', '.join(f'{v:g}' for v in plan.eps_p)} at {plan.eps_frequency:g}"
                        " Hz"],
        ["eps_T, eps_P of every other run", f"{study.base.drive.eps_t:g}, "
                                            f"{study.base.drive.eps_p:g}"],
        ["turning mode", plan.turn_mode],
        ["run duration (s)", f"{study.base.run.duration:g}"],
        ["workers", str(study.workers)],
        *[[k, v] for k, v in env.items()],
    ])
    doc.p("Base configuration (`config.toml`; every run overrides the fin type, drive.mode, "
          "drive.frequency, drive.eps_t, drive.eps_p):")
    doc.code((Path(manifest["out"]) / "config.toml").read_text("utf-8")
             if "out" in manifest else "", "toml")
    return doc.blocks


def write_reports(out: str | Path, *, study: Any, tables: dict[str, pd.DataFrame],
                  comparisons: Sequence[Any], manifest: dict[str, Any],
                  stems: dict[str, str]) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``; returns their paths."""
    out = Path(out)
    blocks = build_blocks(study=study, tables=tables, comparisons=comparisons,
                          manifest={**manifest, "out": str(out)}, stems=stems)
    md = out / "report.md"
    write_text_atomic(md, to_markdown(blocks))  # a temporary file, then a rename
    page = out / "report.html"
    write_text_atomic(page, to_html(blocks, TITLE, root=out))
    return md, page
