"""The figures of a course run: the path with its waypoints, the planned path, the current
and the tank's walls, the heading against its reference, and (a depth task) the depth and
the pitch against their references with the actuators' commands. Matplotlib is imported when a
figure is drawn (:func:`foldfin.views.figure_files.pyplot`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from foldfin.control.planning import path_points
from foldfin.control.run import CourseRun
from foldfin.model.reference_forces import water_velocity
from foldfin.views.figure_files import pyplot, save_figure

__all__ = ["ARROWS", "DPI", "current_arrows", "planned_points", "plot_depth", "plot_heading",
           "plot_path"]

DPI = 120
"""Resolution of the PNG figures, dots per inch."""
ARROWS = (5, 4)
"""The current's arrows across and up the tank (or the course's extent without one)."""


def planned_points(run: CourseRun) -> np.ndarray | None:
    """Points (n x 2, m) along the planned path the course followed (lines and arcs), or
    None for a polyline or a heading course."""
    course = run.course
    if not course.waypoints or not course.guidance.planned:
        return None
    path = course.guidance.route(course.config, course.start[:2], course.waypoints,
                                 run.metrics.gains.get("acceptance", 0.0))
    return path_points(path)


def current_arrows(run: CourseRun) -> tuple[np.ndarray, np.ndarray] | None:
    """(points n x 2 m, velocities n x 2 m/s) of the water current on a grid of
    :data:`ARROWS` over the tank (or the robot's track and waypoints), or None in still
    water."""
    config = run.course.config
    if config.current.kind == "none":
        return None
    if run.course.tank is not None:
        (x0, x1), (y0, y1) = run.course.tank.x, run.course.tank.y
    else:
        xs = np.concatenate([run.result["X"], [p[0] for p in run.course.waypoints]])
        ys = np.concatenate([run.result["Y"], [p[1] for p in run.course.waypoints]])
        (x0, x1), (y0, y1) = (xs.min(), xs.max()), (ys.min(), ys.max())
    nx, ny = ARROWS
    gx = x0 + (x1 - x0) * (np.arange(nx) + 0.5) / nx
    gy = y0 + (y1 - y0) * (np.arange(ny) + 0.5) / ny
    points = np.array([(x, y) for y in gy for x in gx])
    return points, water_velocity(config, points)


def plot_path(run: CourseRun, path: Path) -> Path:
    """The body origin's path (m), the start, the waypoints with their circles of acceptance,
    the planned path (lines and arcs) where there is one, the current as arrows where there
    is one, and the tank's walls, into the PNG ``path``."""
    plt = pyplot()
    course, result = run.course, run.result
    fig, ax = plt.subplots(figsize=(7, 5))
    if course.tank is not None:
        (x0, x1), (y0, y1) = course.tank.x, course.tank.y
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="k", linewidth=2,
                label="tank walls")
    if course.waypoints:
        route = np.array([course.start[:2], *course.waypoints])
        ax.plot(route[:, 0], route[:, 1], "--", color="0.5", label="polyline")
        planned = planned_points(run)
        if planned is not None:
            ax.plot(planned[:, 0], planned[:, 1], "-", color="C4", linewidth=1.5,
                    alpha=0.8, label="planned path")
        ax.plot(route[1:, 0], route[1:, 1], "D", color="C1", label="waypoints")
        radius = run.metrics.gains.get("acceptance")
        for x, y in course.waypoints[:-1]:  # the last one is reached by passing it
            if radius:
                ax.add_patch(plt.Circle((x, y), radius, fill=False, color="C1", alpha=0.4))
    arrows = current_arrows(run)
    if arrows is not None:
        (px, py), (ux, uy) = arrows[0].T, arrows[1].T
        ax.quiver(px, py, ux, uy, color="C9", alpha=0.7, angles="xy",
                  label=f"current (peak {np.max(np.hypot(ux, uy)):.3g} m/s)")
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


def plot_depth(run: CourseRun, path: Path) -> Path:
    """The depth and its reference (m), the pitch and its reference (deg, positive nose
    down), and the commanded slider (mm) and directional angle (deg) against time, into the
    PNG ``path``."""
    plt = pyplot()
    result, log = run.result, run.log
    fig, (ax, ax_p, ax_u) = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    if result.time.size:
        ax.plot(result.time, result["depth"], color="C0", label="depth")
        ax_p.plot(result.time, np.degrees(result["pitch"]), color="C0", label="pitch θ")
        ax_u.plot(result.time, 1e3 * result["x_s"], color="C2", label="slider x_s (mm)")
        ax_u.plot(result.time, np.degrees(result["beta_L"]), color="C3",
                  label="directional angle β (deg)")
    ax.step(log["t_s"], log["depth_ref_m"], where="post", color="C1", label="reference")
    ax.invert_yaxis()
    ax.set(ylabel="depth (m)", title=f"{run.course.title}: {run.outcome}")
    ax_p.step(log["t_s"], np.degrees(log["pitch_ref_rad"]), where="post", color="C1",
              label="pitch reference")
    ax_p.set(ylabel="pitch (deg, nose down)")
    ax_u.step(log["t_s"], 1e3 * log["slider_command_m"], where="post", color="C2",
              alpha=0.5, linestyle="--", label="slider command (mm)")
    ax_u.step(log["t_s"], np.degrees(log["tilt_command_rad"]), where="post", color="C3",
              alpha=0.5, linestyle="--", label="angle command (deg)")
    ax_u.set(xlabel="time t (s)", ylabel="actuators")
    for a in (ax, ax_p, ax_u):
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize="small")
    return save_figure(fig, path, DPI)[0]
