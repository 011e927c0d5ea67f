"""Bending panels in the animation and the run figure: a rigid panel's outline is the four
corners it always was, a straight bending panel covers exactly that outline, a bent one moves
its trailing tip by the chain's tip displacement (``model.flexible.segments.tip_offset``) seen
from above, and a frame of a bent pose differs from the straight one."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.config.params import Config
from foldfin.model.flexible.segments import tip_offset
from foldfin.result import Result
from foldfin.views import animate as anim
from foldfin.views.plots import tip_fold

POSE = {"X": 0.3, "Y": -0.2, "psi": 0.7, "theta_L": -1.2, "gamma_L1": 0.4, "gamma_L2": 0.9,
        "theta_R": 1.4, "gamma_R1": -0.5, "gamma_R2": 0.2}


def flexible_config(n=3):
    return Config().with_overrides({"panel.segments": n, "panel.material": "TPU"})


def four_corners(geom, side, theta, gamma, sign, psi, origin):
    """The rigid panel as the top view has always drawn it, in the world frame."""
    shaft = np.array([geom.hinge_x, geom.hinge_y if side == "L" else -geom.hinge_y])
    u = -np.array([math.cos(theta), math.sin(theta)])
    n_h = np.array([math.sin(theta), -math.cos(theta)])
    root, tip = shaft + geom.root_offset * u, shaft + (geom.root_offset + geom.span) * u
    reach = sign * math.sin(gamma)
    pts = np.array([root, tip, tip + reach * geom.tip_chord * n_h,
                    root + reach * geom.root_chord * n_h])
    rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
    return pts @ rot.T + origin


PANELS = [("L", 1, -1.0), ("L", 2, 1.0), ("R", 1, -1.0), ("R", 2, 1.0)]


def test_a_rigid_panel_is_its_four_corners_whatever_bending_channels_say():
    geom = anim.FinGeometry.from_config(Config())
    assert geom.joints == () and geom.bending_names() == ()
    shapes = anim.robot_polygons(geom, {**POSE, "beta_L1_1": 0.5})
    for side, k, sign in PANELS:
        want = four_corners(geom, side, POSE[f"theta_{side}"], POSE[f"gamma_{side}{k}"], sign,
                            POSE["psi"], np.array([POSE["X"], POSE["Y"]]))
        np.testing.assert_array_equal(shapes[f"{side}_panel{k}"], want)  # bitwise today's


@pytest.mark.parametrize("n", [2, 3, 4])
def test_a_straight_bending_panel_covers_the_rigid_outline(n):
    geom = anim.FinGeometry.from_config(flexible_config(n))
    assert len(geom.joints) == n - 1 and len(geom.bending_names()) == 4 * (n - 1)
    shapes = anim.robot_polygons(geom, POSE)  # no bending channels: every beta 0
    for side, k, sign in PANELS:
        want = four_corners(geom, side, POSE[f"theta_{side}"], POSE[f"gamma_{side}{k}"], sign,
                            POSE["psi"], np.array([POSE["X"], POSE["Y"]]))
        got = shapes[f"{side}_panel{k}"]
        # the hinge line (2), the tip edge's joints (all n - 1: it is the longest chord) and
        # corner, the trailing edge's joints, the root edge's corner and joints: every joint
        # is on the trailing or the root edge once
        assert len(got) == 2 + (n - 1) + 1 + (n - 1) + 1
        # its four corners are the rigid ones (the same sums in another order: 1e-15 m)
        for corner in want:
            assert np.min(np.linalg.norm(got - corner, axis=1)) < 1e-15
        # and every other point lies on the rigid outline's edges
        for p in got:
            dist = min(_segment_distance(p, want[i], want[(i + 1) % 4]) for i in range(4))
            assert dist < 1e-15


def _segment_distance(p, a, b):
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def test_a_bent_panels_trailing_tip_moves_by_the_chains_tip_displacement():
    geom = anim.FinGeometry.from_config(flexible_config(3))
    bends = {"beta_L1_1": 0.3, "beta_L1_2": 0.25, "beta_R2_1": -0.4, "beta_R2_2": 0.1}
    straight = anim.robot_polygons(geom, POSE)
    bent = anim.robot_polygons(geom, {**POSE, **bends})
    edges = np.concatenate([[0.0], geom.joints, [geom.tip_chord]])
    psi = POSE["psi"]
    rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
    for side, k, sign in (("L", 1, -1.0), ("R", 2, 1.0)):
        gamma, theta = POSE[f"gamma_{side}{k}"], POSE[f"theta_{side}"]
        beta = np.array([bends[f"beta_{side}{k}_{j}"] for j in (1, 2)])
        # the chain in its own plane: along the root segment's chord e(gamma) and its normal
        # n = de/dgamma; seen from above, e reaches -sign sin(gamma) and n -sign cos(gamma)
        # along n_H (sign -1 for the upper panel, e = -sin(Phi) n_H + cos(Phi) e_z)
        along, normal = tip_offset(edges, np.concatenate([[0.0], np.cumsum(beta)]))
        reach = along * math.sin(gamma) + normal * math.cos(gamma)
        n_h = rot @ np.array([math.sin(theta), -math.cos(theta)])
        want = sign * (reach - geom.tip_chord * math.sin(gamma)) * n_h
        # the tip edge's trailing corner: after the hinge line's two points and the n - 1
        # joints on the tip edge
        corner = 2 + len(geom.joints)
        moved = bent[f"{side}_panel{k}"][corner] - straight[f"{side}_panel{k}"][corner]
        assert np.linalg.norm(want) > 1e-3  # m: a bend one can see (the chord is 40 mm)
        np.testing.assert_allclose(moved, want, rtol=0, atol=1e-15)
        # the hinge line does not move
        np.testing.assert_array_equal(bent[f"{side}_panel{k}"][:2],
                                      straight[f"{side}_panel{k}"][:2])
    for name in ("L_panel2", "R_panel1"):  # unbent panels stay where they were
        np.testing.assert_array_equal(bent[name], straight[name])


def test_a_frame_draws_the_bend():
    config = flexible_config(3)
    t = np.arange(3) * 0.05
    channels = {name: np.full(3, value) for name, value in
                {**POSE, "X": 0.0, "Y": 0.0, "v_x": 0.1, "v_y": 0.0, "omega_z": 0.0,
                 "thrust_L": 0.0, "thrust_R": 0.0}.items()}
    flat = Result(t, channels, config=config)
    bent = Result(t, {**channels, "beta_L1_1": np.full(3, 0.6), "beta_L1_2": np.full(3, 0.6)},
                  units={"beta_L1_1": "rad", "beta_L1_2": "rad"}, config=config)
    kwargs = {"width": 320, "height": 240, "scale": 1000.0, "center": (0.0, 0.0),
              "supersample": 1}
    assert not np.array_equal(anim.render_frame(flat, 0, **kwargs),
                              anim.render_frame(bent, 0, **kwargs))
    np.testing.assert_allclose(tip_fold(bent, "gamma_L1"), POSE["gamma_L1"] + 1.2)
    assert tip_fold(bent, "gamma_R1") is None and tip_fold(flat, "gamma_L1") is None


def test_the_run_figure_draws_each_bending_panels_tip_segment():
    from foldfin.views.plots import plot_run

    t = np.arange(3) * 0.05
    channels = {name: np.full(3, value) for name, value in
                {**POSE, "v_x": 0.1, "v_y": 0.0, "omega_z": 0.0}.items()}
    bends = {f"beta_{p}_{j}": np.full(3, 0.1 * j) for p in ("L1", "L2", "R1", "R2")
             for j in (1, 2)}
    rigid = plot_run(Result(t, channels, config=Config()))
    bent = plot_run(Result(t, {**channels, **bends}, units={n: "rad" for n in bends},
                           config=flexible_config(3)))
    ax_rigid, ax_bent = rigid.axes[2], bent.axes[2]  # (c) the panel angles
    assert len(ax_rigid.lines) == 4 and len(ax_bent.lines) == 8
    tip = ax_bent.lines[1].get_ydata()  # after gamma_R2, its tip segment: gamma + 0.1 + 0.2
    np.testing.assert_allclose(tip, np.degrees(POSE["gamma_R2"] + 0.3))
