"""Figures of a run in the style of the paper's Figs. 13-15, plus the swimming path, and for a
six-degree-of-freedom run its side view (depth against X) and attitude (pitch and roll).

Plots only read a :class:`~foldfin.result.Result`'s channels and configuration; they hold no
physics. They draw on :func:`~foldfin.views.figure_files.pyplot`'s Agg backend, so figures
render without a display.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from foldfin.config.provenance import guess_preset_and_fin
from foldfin.metrics.depth import DEPTH_CHANNELS
from foldfin.views.figure_files import pyplot, save_figure

plt = pyplot()

DPI = 120

PANEL_CHANNELS = (
    # Fig. 15 order: (a) below right, (b) above right, (c) below left, (d) above left.
    ("gamma_R2", "right, below (γ_R2)"),
    ("gamma_R1", "right, above (γ_R1)"),
    ("gamma_L2", "left, below (γ_L2)"),
    ("gamma_L1", "left, above (γ_L1)"),
)
HINGE_CHANNELS = (("theta_R", "right (θ_R)"), ("theta_L", "left (θ_L)"))


def _channel(result: Any, name: str) -> np.ndarray | None:
    try:
        return np.asarray(result[name], dtype=float)
    except (KeyError, IndexError, TypeError, ValueError):
        return None


def tip_fold(result: Any, name: str) -> np.ndarray | None:
    """The fold angle of a bending panel's tip segment, Phi_n = gamma + beta_1 + ... +
    beta_{n-1} (rad), for the panel angle channel ``name`` (``gamma_L1`` ...); None for a
    rigid panel (no ``beta_<panel>_1`` channel)."""
    panel = name.removeprefix("gamma_")
    bends = []
    while (values := _channel(result, f"beta_{panel}_{len(bends) + 1}")) is not None:
        bends.append(values)
    if not bends:
        return None
    return np.asarray(result[name], dtype=float) + np.sum(bends, axis=0)


def _title(result: Any, mean_speed: float | None, preset: str | None,
           fin: str | None) -> str:
    config = getattr(result, "config", None)
    parts = []
    if config is not None and (preset is None or fin is None):

        guess_preset, guess_fin = guess_preset_and_fin(config)
        preset = preset or guess_preset or "custom"
        fin = fin or guess_fin or "custom"
    if preset:
        parts.append(f"preset {preset}")
    if fin:
        parts.append(f"fin {fin}")
    if config is not None:
        parts.append(config.drive.mode)
        parts.append(f"f = {config.drive.frequency:g} Hz")
    title = "foldfin: " + ", ".join(parts) if parts else "foldfin run"
    if mean_speed is not None and np.isfinite(mean_speed):
        length = getattr(getattr(config, "body", None), "length", None)
        speed = f"mean speed {mean_speed:.3f} m/s"
        if length:
            speed += f" ({mean_speed / length:.2f} BL/s)"
        title += "\n" + speed
    status = getattr(result, "status", "success")
    if status != "success":
        title += f"\nrun {status}: {getattr(result, 'message', '')}".rstrip(": ")
    return title


def _side_view(ax_side: Any, ax_att: Any, result: Any, t: np.ndarray) -> None:
    """(e) depth against X, the tank's surface and floor drawn; (f) pitch and roll against
    time, in degrees."""
    x, depth = _channel(result, "X"), -np.asarray(result["Z"], dtype=float)
    if x is not None and x.size:
        ax_side.plot(x, depth, color="C0", label="path")
        ax_side.plot(x[0], depth[0], "o", color="C2", label="start")
        ax_side.plot(x[-1], depth[-1], "s", color="C3", label="end")
    ax_side.axhline(0.0, color="C9", linewidth=1.5, label="surface")
    body3d = getattr(getattr(result, "config", None), "body3d", None)
    if body3d is not None:
        ax_side.axhline(body3d.tank_depth, color="0.35", linewidth=1.5, label="floor")
    ax_side.invert_yaxis()  # depth grows downwards
    ax_side.set(title="(e) Side view of the body origin", xlabel="X (m)",
                ylabel="depth (m)")
    for i, (name, label) in enumerate((("pitch", "pitch (nose down +)"), ("roll", "roll"))):
        ax_att.plot(t, np.degrees(np.asarray(result[name], dtype=float)), color=f"C{i}",
                    label=label)
    ax_att.set(title="(f) Pitch and roll", xlabel="time t (s)", ylabel="angle (deg)")


def plot_run(result: Any, path: str | Path | None = None, *, mean_speed: float | None = None,
             preset: str | None = None, fin: str | None = None) -> Figure:
    """A 2x2 figure of ``result``: (a) surge velocity, (b) hinge angles, (c) panel angles,
    (d) the path; a 3x2 one for a six-degree-of-freedom run (the channels of
    :data:`foldfin.metrics.depth.DEPTH_CHANNELS`), with (e) its side view and (f) its
    attitude.

    (a) v_x vs t (Fig. 13); (b) theta_R, theta_L in degrees (Fig. 14); (c) the four panel
    angles gamma in degrees (Fig. 15), and of a bending panel its tip segment's fold angle
    (:func:`tip_fold`, dashed); (d) Y vs X with equal aspect, start and end marked;
    (e) depth -Z vs X (depth downwards), start and end marked, with the surface and the
    floor ``body3d.tank_depth``; (f) pitch and roll in degrees vs t.
    The suptitle names preset, fin, mode and frequency (``preset`` / ``fin`` inferred from
    the configuration when not given) and ``mean_speed`` (m/s) when given.
    ``path`` given: the figure is saved as PNG at 120 dpi and closed (still returned).
    """
    t = np.asarray(result.time, dtype=float)
    spatial = all(_channel(result, name) is not None for name in DEPTH_CHANNELS)
    if spatial:
        fig, axes = plt.subplots(3, 2, figsize=(12, 12.5), layout="constrained")
        ax_v, ax_h, ax_p, ax_xy, ax_side, ax_att = axes.ravel()
        _side_view(ax_side, ax_att, result, t)
        extra = (ax_side, ax_att)
    else:
        fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), layout="constrained")
        ax_v, ax_h, ax_p, ax_xy = axes.ravel()
        extra = ()

    v_x = _channel(result, "v_x")
    if v_x is not None:
        ax_v.plot(t, v_x, color="C0", label="v_x")
    if mean_speed is not None and np.isfinite(mean_speed):
        ax_v.axhline(mean_speed, color="0.4", linestyle="--", linewidth=1,
                     label=f"mean {mean_speed:.3f} m/s")
    unit = getattr(result, "units", {}).get("v_x", "m/s")  # the channel table's unit
    ax_v.set(title="(a) Surge velocity", xlabel="time t (s)", ylabel=f"v_x ({unit})")

    for i, (name, label) in enumerate(HINGE_CHANNELS):
        values = _channel(result, name)
        if values is not None:
            ax_h.plot(t, np.degrees(values), color=f"C{i}", label=label)
    ax_h.set(title="(b) Hinge base angles", xlabel="time t (s)", ylabel="θ (deg)")

    for i, (name, label) in enumerate(PANEL_CHANNELS):
        values = _channel(result, name)
        if values is not None:
            ax_p.plot(t, np.degrees(values), color=f"C{i}", label=label, linewidth=1.2)
            tip = tip_fold(result, name)
            if tip is not None:
                ax_p.plot(t, np.degrees(tip), color=f"C{i}", linestyle="--", linewidth=0.9,
                          label=f"{label.split(' (')[0]}, tip segment")
    ax_p.set(title="(c) Fin panel angles", xlabel="time t (s)", ylabel="γ (deg)")

    x, y = _channel(result, "X"), _channel(result, "Y")
    if x is not None and y is not None and x.size:
        ax_xy.plot(x, y, color="C0", label="path")
        ax_xy.plot(x[0], y[0], "o", color="C2", label="start")
        ax_xy.plot(x[-1], y[-1], "s", color="C3", label="end")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set(title="(d) Path of the body origin", xlabel="X (m)", ylabel="Y (m)")

    for ax in (ax_v, ax_h, ax_p, ax_xy, *extra):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize="small")
    fig.suptitle(_title(result, mean_speed, preset, fin))

    if path is not None:
        save_figure(fig, Path(path), DPI)
    return fig
