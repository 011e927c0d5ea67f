"""The figures of a course run: the path with its waypoints and the tank's walls, and the
heading against its reference. Matplotlib is imported when a figure is drawn
(:func:`foldfin.views.figure_files.pyplot`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from foldfin.control.run import CourseRun
from foldfin.views.figure_files import pyplot, save_figure

__all__ = ["DPI", "plot_heading", "plot_path"]

DPI = 120
"""Resolution of the PNG figures, dots per inch."""


def plot_path(run: CourseRun, path: Path) -> Path:
    """The body origin's path (m), the start, the waypoints with their circles of acceptance
    and the tank's walls, into the PNG ``path``."""
    plt = pyplot()
    course, result = run.course, run.result
    fig, ax = plt.subplots(figsize=(7, 5))
    if course.tank is not None:
        (x0, x1), (y0, y1) = course.tank.x, course.tank.y
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="k", linewidth=2,
                label="tank walls")
    if course.waypoints:
        route = np.array([course.start[:2], *course.waypoints])
        ax.plot(route[:, 0], route[:, 1], "--", color="0.5", label="path")
        ax.plot(route[1:, 0], route[1:, 1], "D", color="C1", label="waypoints")
        radius = run.metrics.gains.get("acceptance")
        for x, y in course.waypoints[:-1]:  # the last one is reached by passing it
            if radius:
                ax.add_patch(plt.Circle((x, y), radius, fill=False, color="C1", alpha=0.4))
    if result.time.size:
        ax.plot(result["X"], result["Y"], color="C0", label="robot")
        ax.plot(result["X"][0], result["Y"][0], "o", color="C2", label="start")
        ax.plot(result["X"][-1], result["Y"][-1], "s", color="C3", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set(xlabel="X (m)", ylabel="Y (m)", title=f"{course.title}: {run.outcome}")
    return save_figure(fig, path, DPI)[0]


def plot_heading(run: CourseRun, path: Path) -> Path:
    """The heading psi and its reference (deg) and the turn command against time, into the
    PNG ``path``."""
    plt = pyplot()
    result, log = run.result, run.log
    fig, (ax, ax_u) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    if result.time.size:
        ax.plot(result.time, np.degrees(result["psi"]), color="C0", label="heading ψ")
    if np.any(np.isfinite(log["psi_ref_rad"])):
        ax.step(log["t_s"], np.degrees(log["psi_ref_rad"]), where="post", color="C1",
                label="reference")
    ax.set(ylabel="heading (deg)", title=f"{run.course.title}: {run.outcome}")
    ax_u.step(log["t_s"], log["turn_command"], where="post", color="C2")
    ax_u.set(xlabel="time t (s)", ylabel="turn command u (1)")
    for a in (ax, ax_u):
        a.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return save_figure(fig, path, DPI)[0]
