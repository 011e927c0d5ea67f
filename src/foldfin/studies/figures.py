"""The figures of ``foldfin reproduce``: one function per figure of the paper's Secs. 4.3-5.4,
and the figure of its future work, speed against the panels' bending stiffness.

Each figure is drawn from exactly the table written beside it as CSV
(:func:`foldfin.studies.tables.figure_tables`), plus labels and the paper's reported numbers
(:mod:`foldfin.paper_values`) for reference marks. Plots hold no physics.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from foldfin import paper_values as pv
from foldfin.parallel.pool import parallel_map
from foldfin.studies.tables import FIG15_ORDER, FIG18_ORDER
from foldfin.views.figure_files import pyplot, save_figure
from foldfin.views.plots import DPI, HINGE_CHANNELS, PANEL_CHANNELS

plt = pyplot()

__all__ = ["FIGURES", "FigureSpec", "render", "render_all", "save"]

FIN_COLOURS = {"T1": "C0", "T2": "C1", "T3": "C2", "T4": "C3"}
PAPER_STYLE = {"color": "k", "marker": "*", "markersize": 13, "linestyle": "none", "zorder": 5}
BAND_STYLE = {"color": "0.5", "alpha": 0.18, "linewidth": 0}

_PANEL_LABELS = dict(PANEL_CHANNELS)
_HINGE_LABELS = dict(HINGE_CHANNELS)


@dataclass(frozen=True)
class FigureSpec:
    """A reproduced figure: file stem, the paper's caption and where it is from."""

    stem: str
    caption: str
    source: str
    draw: Callable[[pd.DataFrame, dict[str, Any]], Figure]


# --------------------------------------------------------------------------- helpers

def _bl_axis(ax: Any, body_length: float, label: str) -> None:
    """A right-hand axis in body lengths for an axis in metres."""
    sec = ax.secondary_yaxis("right", functions=(lambda v: v / body_length,
                                                 lambda b: b * body_length))
    sec.set_ylabel(label)


def _finish(fig: Figure, number: str, caption: str, ctx: dict[str, Any], axes: Any) -> Figure:
    for ax in np.atleast_1d(axes).ravel():
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize="small")
    fig.suptitle(f"{number} (model): {caption}\nfoldfin {ctx.get('version', '')}, preset "
                 f"{ctx.get('preset', '')}", fontsize="medium")
    return fig


def _fin_lines(ax: Any, frame: pd.DataFrame, column: str, scale: float = 1.0) -> None:
    for fin, group in frame.groupby("fin", sort=False):
        ax.plot(group["frequency_hz"], group[column] * scale, "o-",
                color=FIN_COLOURS.get(fin, None), label=f"model {fin}")


def _paper_point(ax: Any, x: float, y: float, label: str) -> None:
    ax.plot([x], [y], label=label, **PAPER_STYLE)


# --------------------------------------------------------------------------- Fig. 9

def draw_fig09(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    grid = frame.pivot(index="eps_p", columns="eps_t", values="mean_speed_m_s")
    grid = grid.sort_index().sort_index(axis=1)
    values = grid.to_numpy(dtype=float)
    image = ax.imshow(values, origin="lower", cmap="viridis", aspect="auto")
    ax.set_xticks(range(grid.shape[1]), [f"{v:g}" for v in grid.columns])
    ax.set_yticks(range(grid.shape[0]), [f"{v:g}" for v in grid.index])
    ax.set(xlabel="ε_T = T_r / T_p", ylabel="ε_P = P_p / P_r")
    finite = values[np.isfinite(values)]
    mid = (finite.min() + finite.max()) / 2 if finite.size else 0.0
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            v = values[i, j]
            ax.text(j, i, "—" if not math.isfinite(v) else f"{v:.3f}", ha="center",
                    va="center", fontsize="small", color="k" if v > mid else "w")
    if finite.size:
        i, j = np.unravel_index(np.nanargmax(values), values.shape)
        ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red",
                                   linewidth=3, label="model best"))
    et, ep = pv.get("fig9_best_cell").value
    if et in list(grid.columns) and ep in list(grid.index):
        j, i = list(grid.columns).index(et), list(grid.index).index(ep)
        ax.add_patch(plt.Rectangle((j - 0.4, i - 0.4), 0.8, 0.8, fill=False,
                                   edgecolor="magenta", linewidth=2.5, linestyle="--",
                                   label="paper best (ε_T = 1, ε_P = 3)"))
    cbar = fig.colorbar(image, ax=ax)
    cbar.set_label("mean speed (m/s)")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=2, fontsize="small")
    fig.suptitle(f"Fig. 9 (model): mean speed vs ε_T, ε_P, fin {ctx.get('main_fin')}, "
                 f"{ctx.get('eps_frequency', 0.5):g} Hz\nfoldfin {ctx.get('version', '')}, "
                 f"preset {ctx.get('preset', '')}", fontsize="medium")
    return fig


# --------------------------------------------------------------------------- Figs. 10-12

def draw_fig10(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    _fin_lines(ax, frame, "mean_speed_m_s")
    band = pv.get("peak_band").value
    ax.axvspan(*band, label="paper: highest speed 0.75-1 Hz", **BAND_STYLE)
    _paper_point(ax, 0.75, pv.get("straight_speed_max").value, "paper T2: 0.231 m/s")
    ax.set(xlabel="frequency f (Hz)", ylabel="straight speed (m/s)")
    _bl_axis(ax, ctx["body_length"], "speed (BL/s)")
    return _finish(fig, "Fig. 10", "straight swimming speed vs frequency", ctx, ax)


def draw_fig11(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    _fin_lines(ax, frame, "turning_speed_m_s")
    _paper_point(ax, 0.75, pv.get("turning_speed_max").value, "paper T2: 0.147 m/s")
    ax.set(xlabel="frequency f (Hz)", ylabel="turning speed (m/s)")
    _bl_axis(ax, ctx["body_length"], "speed (BL/s)")
    return _finish(fig, "Fig. 11", f"turning speed vs frequency ({ctx.get('turn_mode')})",
                   ctx, ax)


def draw_fig12(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    _fin_lines(ax, frame, "turning_radius_m")
    ax.axhspan(*pv.get("turning_radius_range").value, label="paper T2: 0.25-0.33 m",
               **BAND_STYLE)
    ax.set(xlabel="frequency f (Hz)", ylabel="turning radius (m)")
    _bl_axis(ax, ctx["body_length"], "radius (BL)")
    return _finish(fig, "Fig. 12", f"turning radius vs frequency ({ctx.get('turn_mode')})",
                   ctx, ax)


# --------------------------------------------------------------------------- Figs. 13-18

def _surge(frame: pd.DataFrame, ctx: dict[str, Any], number: str, kind: str) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    if len(frame):
        ax.plot(frame["t_s"], frame["v_x_m_s"], color="C0", label="model v_x")
    mean = ctx.get("notes", {}).get(f"{kind}_mean_speed")
    if mean is not None and math.isfinite(mean):
        ax.axhline(mean, color="0.3", linestyle="--", linewidth=1,
                   label=f"model steady mean speed {mean:.3f} m/s")
    if kind == "straight":
        ax.axhline(pv.get("straight_speed_075").value, color="k", linestyle=":",
                   label="paper: 0.231 m/s at 0.75 Hz")
    ax.set(xlabel="time t (s)", ylabel="surge velocity v_x (m/s)")
    mode = "straight swimming" if kind == "straight" else ctx.get("turn_mode", "turning")
    return _finish(fig, number, f"surge velocity, {mode}, fin {ctx.get('main_fin')}, "
                   f"{ctx.get('transient_frequency'):g} Hz", ctx, ax)


def _hinges(frame: pd.DataFrame, ctx: dict[str, Any], number: str, kind: str) -> Figure:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained", sharey=False)
    for ax, (name, tag) in zip(axes, (("theta_R", "(a) right hinge"),
                                      ("theta_L", "(b) left hinge"))):
        column = f"{name}_deg"
        if column in frame:
            ax.plot(frame["t_s"], frame[column], color="C0" if name == "theta_R" else "C1",
                    label=f"model {_HINGE_LABELS.get(name, name)}")
        ax.set(title=tag, xlabel="time t (s)", ylabel="θ (deg)")
    mode = "straight swimming" if kind == "straight" else ctx.get("turn_mode", "turning")
    return _finish(fig, number, f"hinge base angles, {mode}, {ctx.get('transient_frequency'):g}"
                   " Hz", ctx, axes)


_PANEL_TAGS = {"gamma_R1": "above right", "gamma_R2": "below right", "gamma_L1": "above left",
               "gamma_L2": "below left"}


def _panels(frame: pd.DataFrame, ctx: dict[str, Any], number: str, kind: str,
            order: tuple[str, ...]) -> Figure:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), layout="constrained")
    for k, (ax, name) in enumerate(zip(axes.ravel(), order)):
        column = f"{name}_deg"
        if column in frame:
            ax.plot(frame["t_s"], frame[column], color=f"C{k}",
                    label=f"model {_PANEL_LABELS.get(name, name)}", linewidth=1.0)
        ax.set(title=f"({'abcd'[k]}) {_PANEL_TAGS[name]} fin panel", xlabel="time t (s)",
               ylabel="γ (deg)")
    mode = "straight swimming" if kind == "straight" else ctx.get("turn_mode", "turning")
    return _finish(fig, number, f"fin panel angles, {mode}, {ctx.get('transient_frequency'):g}"
                   " Hz", ctx, axes)


# --------------------------------------------------------------------------- Figs. 19-21

def draw_fig19(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    ax.plot(frame["frequency_hz"], frame["mean_speed_m_s"], "o-", color="C1",
            label=f"model {ctx.get('main_fin')}")
    _paper_point(ax, 0.75, 0.231, "paper: peak 0.231 m/s at 0.75 Hz")
    ax.set(xlabel="frequency f (Hz)", ylabel="steady straight speed (m/s)")
    _bl_axis(ax, ctx["body_length"], "speed (BL/s)")
    return _finish(fig, "Fig. 19", f"steady straight speed, fin {ctx.get('main_fin')}", ctx, ax)


def draw_fig20(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    ax.plot(frame["frequency_hz"], frame["turning_speed_m_s"], "o-", color="C1",
            label=f"model {ctx.get('main_fin')}")
    _paper_point(ax, 0.75, 0.147, "paper: peak 0.147 m/s at 0.75 Hz")
    ax.set(xlabel="frequency f (Hz)", ylabel="steady turning speed (m/s)")
    _bl_axis(ax, ctx["body_length"], "speed (BL/s)")
    return _finish(fig, "Fig. 20", f"steady turning speed, fin {ctx.get('main_fin')}", ctx, ax)


def draw_fig21(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    ax.plot(frame["frequency_hz"], frame["turning_radius_m"], "o-", color="C1",
            label=f"model {ctx.get('main_fin')}")
    ax.axhspan(*pv.get("turning_radius_range").value, label="paper: 0.25-0.33 m",
               **BAND_STYLE)
    ax.set(xlabel="frequency f (Hz)", ylabel="turning radius (m)")
    _bl_axis(ax, ctx["body_length"], "radius (BL)")
    return _finish(fig, "Fig. 21", f"turning radius, fin {ctx.get('main_fin')}", ctx, ax)


# --------------------------------------------------------------------------- Figs. 22-23

def draw_fig22(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, (ax_p, ax_c) = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    ax_p.plot(frame["frequency_hz"], frame["input_power_mw"], "o-", color="C0",
              label="model input power P̄_i")
    ax_p.axhline(pv.get("input_power_max").value * 1e3, color="k", linestyle="--",
                 label="paper: < 102 mW")
    ax_p.set(title="(a) input power", xlabel="frequency f (Hz)", ylabel="P̄_i (mW)")
    ax_c.plot(frame["frequency_hz"], frame["cost_of_transport_j_kg_m"], "s-", color="C1",
              label="model COT")
    ax_c.axhspan(*pv.get("cot_range").value, label="paper: 0.42-0.58 J/kg/m "
                 "(0.17-0.23 J/kg/BL)", **BAND_STYLE)
    ax_c.set(title="(b) cost of transport", xlabel="frequency f (Hz)", ylabel="COT (J/(kg m))")
    _bl_axis(ax_c, 1.0 / ctx["body_length"], "COT (J/(kg BL))")
    return _finish(fig, "Fig. 22", f"power and cost of transport, straight, fin "
                   f"{ctx.get('main_fin')}", ctx, (ax_p, ax_c))


def draw_fig23(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    fig, (ax_e, ax_s) = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    ax_e.plot(frame["frequency_hz"], frame["efficiency"] * 100, "o-", color="C0",
              label="model η")
    ax_e.plot(frame["frequency_hz"], frame["mechanical_efficiency"] * 100, "s-", color="C1",
              label="model η_m")
    ax_e.axhline(pv.get("mechanical_efficiency_max").value * 100, color="k", linestyle="--",
                 label="paper: max η_m 11.53 %")
    ax_e.set(title="(a) efficiency", xlabel="frequency f (Hz)", ylabel="efficiency (%)")
    ax_s.plot(frame["frequency_hz"], frame["strouhal"], "o-", color="C2", label="model St")
    ax_s.axhspan(0.2, 0.4, label="optimal 0.2-0.4 (ref. 40)", **BAND_STYLE)
    _paper_point(ax_s, 0.75, pv.get("strouhal_075").value, "paper: St = 0.5 at 0.75 Hz")
    ax_s.set(title="(b) Strouhal number", xlabel="frequency f (Hz)", ylabel="St = f A / V̄")
    return _finish(fig, "Fig. 23", f"efficiencies and Strouhal number, straight, fin "
                   f"{ctx.get('main_fin')}", ctx, (ax_e, ax_s))


# --------------------------------------------------------------------------- beyond the paper

def draw_panels(frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    """Speed and cost of transport against the bending panel's stiffness E t^3 (log axis), the
    rigid panel as the limit drawn across."""
    fig, (ax_v, ax_c) = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    bending = frame[np.isfinite(frame["e_t3_n_m"])]
    rigid = frame[~np.isfinite(frame["e_t3_n_m"])]
    for ax, column, label in ((ax_v, "mean_speed_m_s", "mean speed V̄ (m/s)"),
                              (ax_c, "cost_of_transport_j_kg_m", "COT (J/(kg m))")):
        if len(bending):
            material = bending["panel"].iloc[0]
            n = int(bending["panel_segments"].iloc[0])
            ax.plot(bending["e_t3_n_m"], bending[column], "o-", color="C1",
                    label=f"model, {material} panels, n = {n}")
        if len(rigid) and np.isfinite(rigid[column].iloc[0]):
            ax.axhline(rigid[column].iloc[0], color="k", linestyle="--",
                       label="model, rigid panel (E t³ → ∞)")
        if len(bending):
            ax.set_xscale("log")
        ax.set(xlabel="panel stiffness E t³ (N m)", ylabel=label)
    ax_v.set(title="(a) straight swimming speed")
    ax_c.set(title="(b) cost of transport")
    _bl_axis(ax_v, ctx["body_length"], "V̄ (BL/s)")
    return _finish(fig, "Panel stiffness", f"fin {ctx.get('main_fin')}, straight, "
                   f"{ctx.get('transient_frequency')} Hz", ctx, (ax_v, ax_c))


FIGURES: dict[str, FigureSpec] = {
    "fig09": FigureSpec("fig09_speed_vs_ratios", "Dependence of the forward swimming velocity "
                        "of the fin type T2 on eps_T, eps_P at 0.5 Hz", "Sec. 4.3", draw_fig09),
    "fig10": FigureSpec("fig10_straight_speed_fins", "Forward swimming velocity of the fin "
                        "types against frequency", "Sec. 5.1", draw_fig10),
    "fig11": FigureSpec("fig11_turning_speed_fins", "Turning velocity of the fin types against "
                        "frequency", "Sec. 5.1", draw_fig11),
    "fig12": FigureSpec("fig12_turning_radius_fins", "Turning radius of the fin types against "
                        "frequency", "Sec. 5.1", draw_fig12),
    "fig13": FigureSpec("fig13_surge_straight", "Surge swimming velocity (straight, transient)",
                        "Sec. 5.2", lambda f, c: _surge(f, c, "Fig. 13", "straight")),
    "fig14": FigureSpec("fig14_hinges_straight", "Hinge base positions: (a) right, (b) left "
                        "(straight)", "Sec. 5.2",
                        lambda f, c: _hinges(f, c, "Fig. 14", "straight")),
    "fig15": FigureSpec("fig15_panels_straight", "Fin panel positions: (a) below right, "
                        "(b) above right, (c) below left, (d) above left (straight)", "Sec. 5.2",
                        lambda f, c: _panels(f, c, "Fig. 15", "straight", FIG15_ORDER)),
    "fig16": FigureSpec("fig16_surge_turning", "Surge swimming velocity (left turn, transient)",
                        "Sec. 5.2", lambda f, c: _surge(f, c, "Fig. 16", "turning")),
    "fig17": FigureSpec("fig17_hinges_turning", "Hinge base positions: (a) right, (b) left "
                        "(left turn)", "Sec. 5.2", lambda f, c: _hinges(f, c, "Fig. 17",
                                                                       "turning")),
    "fig18": FigureSpec("fig18_panels_turning", "Fin panel positions: (a) above right, "
                        "(b) below right, (c) above left, (d) below left (left turn)",
                        "Sec. 5.2", lambda f, c: _panels(f, c, "Fig. 18", "turning", FIG18_ORDER)),
    "fig19": FigureSpec("fig19_straight_speed_T2", "Straight swimming velocity, steady state",
                        "Sec. 5.3", draw_fig19),
    "fig20": FigureSpec("fig20_turning_speed_T2", "Turning velocity, steady state", "Sec. 5.3",
                        draw_fig20),
    "fig21": FigureSpec("fig21_turning_radius_T2", "Turning radius, steady state", "Sec. 5.3",
                        draw_fig21),
    "fig22": FigureSpec("fig22_power_cot", "Power expenditure and cost of transport in the "
                        "straight swimming mode", "Sec. 5.4", draw_fig22),
    "fig23": FigureSpec("fig23_efficiency_strouhal", "Propulsive efficiency, mechanical "
                        "efficiency and Strouhal number in the straight swimming mode",
                        "Sec. 5.4", draw_fig23),
    "panels": FigureSpec("panels_speed_vs_stiffness", "Speed and cost of transport against the "
                         "bending stiffness E t^3 of the fin panels", "beyond the paper: its "
                         "future work, flexible panels", draw_panels),
}
"""Every reproduced figure, keyed by id, in the paper's order, then the panel-stiffness figure
beyond the paper."""


# --------------------------------------------------------------------------- output

def render(fig_id: str, frame: pd.DataFrame, ctx: dict[str, Any]) -> Figure:
    """The matplotlib figure ``fig_id`` drawn from ``frame``."""
    return FIGURES[fig_id].draw(frame, ctx)


def save(fig: Figure, stem: Path) -> list[Path]:
    """Write ``stem.png`` and ``stem.svg`` (reproducible: no dates, fixed SVG ids); close it."""
    return save_figure(fig, [stem.with_suffix(".png"), stem.with_suffix(".svg")], DPI)


def _render_job(job: tuple[str, pd.DataFrame, dict[str, Any], str]) -> str:
    fig_id, frame, ctx, out = job
    out_dir = Path(out)
    stem = FIGURES[fig_id].stem
    frame.to_csv(out_dir / "data" / f"{stem}.csv", index=False, float_format="%.10g")
    save(render(fig_id, frame, ctx), out_dir / "figures" / stem)
    return stem


def render_all(tables: dict[str, pd.DataFrame], out: str | Path, *,
               context: dict[str, Any], workers: int = 1) -> dict[str, str]:
    """Write every figure (PNG, SVG) and its CSV under ``out/figures``, ``out/data``.

    Returns ``{fig_id: stem}``. Figures are independent, so ``workers > 1`` draws them in
    parallel processes.
    """

    jobs = [(fig_id, tables[fig_id], context, str(out)) for fig_id in FIGURES]
    stems = parallel_map(_render_job, jobs, workers, warm=False)
    return dict(zip(FIGURES, stems))
