"""The Bode plot of heading loops (:func:`foldfin.control.yaw_model.heading_loop`): the
magnitude (dB) and phase (deg) of L(jw) against the frequency, with each loop's gain and
phase margins marked (Skogestad & Postlethwaite, *Multivariable Feedback Control*, 2nd ed.,
Wiley 2005, section 2.4). Matplotlib is imported when the figure is drawn
(:func:`foldfin.views.figure_files.pyplot`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from foldfin.control.yaw_model import Response, margins
from foldfin.views.figure_files import pyplot, save_figure

__all__ = ["DPI", "plot_bode"]

DPI = 120
"""Resolution of the PNG figure, dots per inch."""


def plot_bode(loops: Mapping[str, Response], path: Path, w_low: float = 0.05,
              w_high: float = 10.0) -> Path:
    """The Bode plot of each loop (label -> L(jw)) from ``w_low`` to ``w_high`` rad/s into
    the PNG ``path``; each label is followed by its margins. Returns the path."""
    plt = pyplot()
    w = np.geomspace(w_low, w_high, 800)
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, (label, loop) in enumerate(loops.items()):
        values = loop(w)
        m = margins(loop)
        text = (f"{label}: GM {m.gain_margin_db:.1f} dB, PM {m.phase_margin_deg:.0f} deg")
        color = f"C{k}"
        ax_m.semilogx(w, 20 * np.log10(np.abs(values)), color=color, label=text)
        ax_p.semilogx(w, np.degrees(np.unwrap(np.angle(values))), color=color)
        if math.isfinite(m.crossover):
            ax_p.plot([m.crossover] * 2, [-180.0, m.phase_margin_deg - 180.0], color=color,
                      linewidth=3, alpha=0.6)
        if math.isfinite(m.phase_crossover):
            ax_m.plot([m.phase_crossover] * 2, [0.0, -m.gain_margin_db], color=color,
                      linewidth=3, alpha=0.6)
    ax_m.axhline(0.0, color="k", linewidth=0.8)
    ax_p.axhline(-180.0, color="k", linewidth=0.8)
    ax_m.set(ylabel="|L| (dB)", title="Heading loop L(jw): margins marked")
    ax_p.set(xlabel="frequency w (rad/s)", ylabel="phase of L (deg)", ylim=(-450.0, 0.0))
    for a in (ax_m, ax_p):
        a.grid(True, which="both", alpha=0.3)
    ax_m.legend(loc="lower left", fontsize="small")
    return save_figure(fig, path, DPI)[0]
