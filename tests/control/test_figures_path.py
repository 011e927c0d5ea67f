"""The path figure (``foldfin.control.figures.plot_path``): the planned path drawn on its
lines and arcs beside the polyline, and the current as arrows of its own velocity."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from foldfin.control import figures
from foldfin.control.course import course_from_dict
from foldfin.control.guidance import Arc, Line, PlannedPath, path_distance
from foldfin.control.planning import fillet, path_points
from foldfin.control.run import run_course

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def short(name: str, time_limit: float = 4.0, **sections) -> dict:
    doc = tomllib.loads((EXAMPLES / f"{name}.toml").read_text())
    return {**doc, "time_limit": time_limit, **sections}


def drawn(run, monkeypatch, tmp_path):
    """The axes of ``plot_path(run)``, kept from the figure before it is closed."""
    kept = []
    real = figures.save_figure

    def keep(fig, path, dpi):
        kept.append(fig.axes[0])
        return real(fig, path, dpi)

    monkeypatch.setattr(figures, "save_figure", keep)
    assert figures.plot_path(run, tmp_path / "path.png").stat().st_size > 0
    return kept[0]


def line_labelled(ax, label):
    lines = [line for line in ax.get_lines() if line.get_label() == label]
    assert len(lines) == 1, [line.get_label() for line in ax.get_lines()]
    return np.column_stack(lines[0].get_data())


def test_path_points_lie_on_the_plan_and_follow_its_arcs():
    plan = fillet([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], 0.4)
    points = path_points(plan, spacing=0.01)
    # on the plan to rounding (1e-12 m): the arc's points come from its own circle
    assert np.max(plan.distance(points[:, 0], points[:, 1])) < 1e-12
    assert np.allclose(points[0], (0.0, 0.0)) and np.allclose(points[-1], (1.0, 1.0))
    arc = plan.pieces[1]
    assert isinstance(arc, Arc) and isinstance(plan.pieces[0], Line)
    steps = np.hypot(*np.diff(points, axis=0).T)
    assert np.max(steps[1:-1]) <= 0.01  # the arc's chords, at most the spacing
    # the arc is drawn, not the corner: its middle lies R (sqrt 2 - 1) inside the corner
    middle = points[np.argmin(np.hypot(points[:, 0] - 1.0, points[:, 1]))]
    assert math.hypot(middle[0] - 1.0, middle[1]) == pytest.approx(0.4 * (math.sqrt(2) - 1),
                                                                   rel=1e-3)
    with pytest.raises(ValueError, match=r"^spacing: expected a number > 0 \(m\), got 0$"):
        path_points(plan, spacing=0)


def test_the_figure_draws_the_planned_path_on_the_plan(monkeypatch, tmp_path):
    run = run_course(course_from_dict(short("zigzag"), "zigzag"))
    ax = drawn(run, monkeypatch, tmp_path)
    planned = line_labelled(ax, "planned path")
    plan = run.course.guidance.route(run.course.config, run.course.start[:2],
                                     run.course.waypoints, 0.0)
    assert isinstance(plan, PlannedPath)
    # every drawn point on the plan (1e-12 m: the points are the plan's own)
    assert np.max(plan.distance(planned[:, 0], planned[:, 1])) < 1e-12
    # and the arcs are there: the fillets cut the corners by more than 0.1 m
    polyline = np.array(line_labelled(ax, "polyline"))
    assert np.max(path_distance(planned[:, 0], planned[:, 1], polyline)) > 0.1
    assert not ax.collections or all("current" not in c.get_label() for c in ax.collections)


def test_a_polyline_course_draws_no_planned_path(monkeypatch, tmp_path):
    doc = short("zigzag")
    doc["guidance"] = {k: v for k, v in doc["guidance"].items() if k == "law"}
    run = run_course(course_from_dict(doc, "zigzag"))
    ax = drawn(run, monkeypatch, tmp_path)
    assert "planned path" not in [line.get_label() for line in ax.get_lines()]


def test_the_current_is_drawn_as_arrows_of_its_velocity(monkeypatch, tmp_path):
    run = run_course(course_from_dict(short("current_line", time_limit=2.0), "line"))
    ax = drawn(run, monkeypatch, tmp_path)
    (quiver,) = [c for c in ax.collections if c.get_label().startswith("current")]
    nx, ny = figures.ARROWS
    assert len(quiver.U) == nx * ny
    # the example's uniform 0.05 m/s along +y, at every arrow
    assert np.allclose(quiver.U, 0.0, atol=1e-15) and np.allclose(quiver.V, 0.05)
    (x0, x1), (y0, y1) = run.course.tank.x, run.course.tank.y
    assert np.all((quiver.X > x0) & (quiver.X < x1) & (quiver.Y > y0) & (quiver.Y < y1))
