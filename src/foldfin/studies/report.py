"""The report of ``foldfin reproduce``: Markdown and one self-contained HTML file.

Both are written from the same list of blocks (headings, paragraphs, tables, figures, code),
so they say the same thing. The HTML embeds every figure as a base64 PNG and its style sheet
inline: it loads nothing from anywhere else and can be mailed or archived as one file.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from foldfin import paper_values as pv
from foldfin.studies.figures import FIGURES

__all__ = ["build_blocks", "to_html", "to_markdown", "write_reports"]


@dataclass
class Block:
    kind: str  # "h1", "h2", "p", "table", "figure", "code"
    text: str = ""
    header: Sequence[str] = ()
    rows: Sequence[Sequence[str]] = ()
    image: str = ""  # path relative to the report
    side: list[Block] = field(default_factory=list)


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
    return notes


def build_blocks(*, study: Any, tables: dict[str, pd.DataFrame], comparisons: Sequence[Any],
                 manifest: dict[str, Any], stems: dict[str, str]) -> list[Block]:
    """The report's content."""

    plan = study.plan
    timings = manifest.get("timings_s", {})
    blocks = [Block("h1", "foldfin reproduce: the paper's Sections 4.3-5.4 with the model")]
    blocks.append(Block("p", (
        f"Produced by foldfin {manifest['foldfin_version']} on {manifest['created']} with "
        f"preset `{study.preset}` and plan `{plan.name}`: {manifest['n_runs']} runs "
        f"({manifest['n_failed']} without a steady measurement), {study.workers} worker(s), "
        f"{_num(timings.get('total_s'), 3)} s in all ({_num(timings.get('runs_s'), 3)} s of "
        f"runs, {_num(timings.get('figures_s'), 3)} s of figures). Paper: {pv.PAPER}.")))
    blocks.append(Block("p", (
        "Every figure is the model's; the paper's figures show experiments (Figs. 9-12) or "
        "simulation beside experiment (Figs. 13-23). Each figure is followed by the numbers "
        "the paper reports for it, the model's value, the relative difference "
        "(model - paper) / paper and, where the paper states a bound, a band, a location or a "
        "trend, whether the model meets it. The CSV behind each figure is in `data/`, every "
        "run in `runs.csv`, this table in `comparison.csv`.")))
    blocks.append(Block("h2", "Model against paper"))
    blocks.append(Block("table", header=_COMPARISON_HEADER, rows=_comparison_rows(comparisons)))

    for fig_id, spec in FIGURES.items():
        number = int(fig_id[3:])
        blocks.append(Block("h2", f"Fig. {number}: {spec.caption} ({spec.source})"))
        side: list[Block] = []
        related = [c for c in comparisons if fig_id in c.paper.figures]
        rows = _comparison_rows(related)
        if fig_id in _TRANSIENT_TABLE3:
            rows += _table3_rows(*_TRANSIENT_TABLE3[fig_id])
        if rows:
            side.append(Block("table", header=_COMPARISON_HEADER, rows=rows))
        else:
            side.append(Block("p", "The paper reports no number for this figure."))
        for note in _model_notes(fig_id, tables, study):
            side.append(Block("p", note))
        side.append(Block("p", f"Data: `data/{stems[fig_id]}.csv` "
                               f"({len(tables[fig_id])} rows)."))
        blocks.append(Block("figure", text=f"Fig. {number} (model)",
                            image=f"figures/{stems[fig_id]}.png", side=side))

    blocks.append(Block("h2", "Table III: nRMSE of the robot parameters (Sec. 5.2)"))
    blocks.append(Block("p", (
        "Eq. 18 compares the simulated with the measured transients at 0.75 Hz. The paper "
        "does not publish the measured records, so the model cannot recompute these; they "
        "are shown as printed (`data/table3_nrmse.csv`).")))
    blocks.append(Block("table", header=("quantity", "straight swimming", "turning"),
                        rows=[[f"Δ{q}", f"{s:.4f}", f"{t:.4f}"] for q, s, t in pv.TABLE_III]))

    blocks.append(Block("h2", "Table IV: swimming performance of several robots (Sec. 5.4)"))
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
    blocks.append(Block("table", header=("reference", "highest average speed",
                                         "average turning radius"), rows=rows))

    blocks.append(Block("h2", "Configuration and version"))
    env = manifest.get("environment", {})
    blocks.append(Block("table", header=("item", "value"), rows=[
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
    ]))
    blocks.append(Block("p", "Base configuration (`config.toml`; every run overrides the fin "
                             "type, drive.mode, drive.frequency, drive.eps_t, drive.eps_p):"))
    blocks.append(Block("code", (Path(manifest["out"]) / "config.toml").read_text("utf-8")
                        if "out" in manifest else ""))
    return blocks


# --------------------------------------------------------------------------- Markdown

def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def to_markdown(blocks: Sequence[Block]) -> str:
    parts = []
    for block in blocks:
        if block.kind == "h1":
            parts.append(f"# {block.text}")
        elif block.kind == "h2":
            parts.append(f"## {block.text}")
        elif block.kind == "p":
            parts.append(block.text)
        elif block.kind == "table":
            parts.append(_md_table(block.header, block.rows))
        elif block.kind == "code":
            parts.append(f"```toml\n{block.text.rstrip()}\n```")
        elif block.kind == "figure":
            parts.append(f"![{block.text}]({block.image})")
            parts.append(to_markdown(block.side).rstrip("\n"))
    return "\n\n".join(parts) + "\n"


# --------------------------------------------------------------------------- HTML

_CSS = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 2em auto;
       max-width: 1500px; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.2em; margin-top: 2em;
     border-bottom: 1px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; font-size: .85em; margin: .5em 0; }
th, td { border: 1px solid #ccc; padding: .25em .5em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
td.yes { background: #e3f5e1; } td.no { background: #fbe3e3; }
.figure { display: flex; gap: 1.5em; align-items: flex-start; flex-wrap: wrap; }
.figure img { max-width: 58%; min-width: 420px; border: 1px solid #ddd; }
.figure .side { flex: 1; min-width: 380px; }
pre { background: #f7f7f7; padding: .8em; overflow-x: auto; font-size: .8em; }
code { background: #f3f3f3; padding: 0 .2em; }
"""


def _inline(text: str) -> str:
    """Escape ``text``, rendering `code` spans."""
    pieces = str(text).split("`")
    return "".join(f"<code>{html.escape(p)}</code>" if i % 2 else html.escape(p)
                   for i, p in enumerate(pieces))


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    out = ["<table><thead><tr>", *[f"<th>{html.escape(h)}</th>" for h in header],
           "</tr></thead><tbody>"]
    agrees = list(header).index("agrees") if "agrees" in header else -1
    for row in rows:
        cells = []
        for i, cell in enumerate(row):
            cls = f' class="{cell}"' if i == agrees and cell in ("yes", "no") else ""
            cells.append(f"<td{cls}>{_inline(cell)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def to_html(blocks: Sequence[Block], root: Path, title: str = "foldfin reproduce") -> str:
    """A self-contained HTML page; figures are read from ``root`` and embedded as base64."""
    body = []
    for block in blocks:
        if block.kind == "h1":
            body.append(f"<h1>{_inline(block.text)}</h1>")
        elif block.kind == "h2":
            body.append(f"<h2>{_inline(block.text)}</h2>")
        elif block.kind == "p":
            body.append(f"<p>{_inline(block.text)}</p>")
        elif block.kind == "table":
            body.append(_html_table(block.header, block.rows))
        elif block.kind == "code":
            body.append(f"<pre>{html.escape(block.text)}</pre>")
        elif block.kind == "figure":
            data = base64.b64encode((root / block.image).read_bytes()).decode("ascii")
            side = to_html_fragment(block.side)
            body.append(f'<div class="figure"><img alt="{html.escape(block.text)}" '
                        f'src="data:image/png;base64,{data}"><div class="side">{side}</div>'
                        "</div>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")


def to_html_fragment(blocks: Sequence[Block]) -> str:
    parts = []
    for block in blocks:
        if block.kind == "table":
            parts.append(_html_table(block.header, block.rows))
        elif block.kind == "p":
            parts.append(f"<p>{_inline(block.text)}</p>")
    return "".join(parts)


def write_reports(out: str | Path, *, study: Any, tables: dict[str, pd.DataFrame],
                  comparisons: Sequence[Any], manifest: dict[str, Any],
                  stems: dict[str, str]) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``; returns their paths."""
    out = Path(out)
    blocks = build_blocks(study=study, tables=tables, comparisons=comparisons,
                          manifest={**manifest, "out": str(out)}, stems=stems)
    md = out / "report.md"
    md.write_text(to_markdown(blocks), encoding="utf-8")
    page = out / "report.html"
    page.write_text(to_html(blocks, out), encoding="utf-8")
    return md, page
