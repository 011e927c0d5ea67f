"""A top view of a run as an animation: ``foldfin animate``.

:func:`render_frame` draws sample ``i`` of a :class:`~foldfin.result.Result` as an RGB array:
the body outline (a 2-D ellipse of the spheroid's semi-axes plus a caudal fin out to the body
length), both fins (hinge bar from the shaft to ``L_0 + L``, each panel as the top-view
projection of its fold, segment by segment where it bends: :func:`bent_outline`), the path
swum so far, optional thrust arrows, and the time and speed;
for a six-degree-of-freedom run (:func:`is_spatial`) the side view beside it
(:func:`side_polygons`: the pitched body, the fins' shafts at their directional angle, the
surface and the floor, the depth and pitch).
:func:`animate` writes the frames as a GIF (Pillow) or an MP4 (the ffmpeg that the
``imageio-ffmpeg`` package ships); :func:`check_animation` refuses, before anything is drawn,
an animation of more frames than :data:`MAX_FRAMES` or more memory than one run may take.

Geometry (body frame, ``x_B`` forward, ``y_B`` left; docs/model.md, A4-A6): shafts at
``(a_1, +b_1)`` (left) and ``(a_1, -b_1)`` (right); span axis ``u = -(cos θ, sin θ)`` and hinge
normal ``n_H = (sin θ, -cos θ)`` for both fins. Panel 1's chord direction is
``e_1 = -sin γ_1 n_H + cos γ_1 e_z`` and panel 2's is ``-e_1(γ_2)``, so in top view a panel at
span station ``l`` reaches ``-sin γ_1 d(l)`` (panel 1) or ``+sin γ_2 d(l)`` (panel 2) along
``n_H`` from the hinge line: an open panel (γ = 0, standing vertical) is a line, a folded one
(|γ| = 90°) its full trapezoid. A fin's thrust ``T_K`` acts along ``n_H`` (Eq. 12:
``F_x = T_R sin θ_R + T_L sin θ_L``). This module draws; it holds no physics.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.formats.text import shown
from foldfin.model.flexible.packing import PANELS
from foldfin.model.flexible.segments import stations
from foldfin.model.scenario import MEMORY_ENV, format_bytes, memory_limit

__all__ = ["COLOURS", "MAX_FRAMES", "SIDE_CHANNELS", "FinGeometry", "MP4Unavailable", "animate",
           "animation_memory", "bent_outline", "check_animation", "fin_polygons", "frame_count",
           "frame_indices", "is_spatial", "render_frame", "robot_polygons", "side_polygons",
           "write_gif", "write_mp4"]

COLOURS = {
    "background": (236, 243, 249),
    "grid": (212, 226, 240),
    "path": (40, 110, 205),
    "body": (125, 136, 150),
    "body_edge": (45, 52, 62),
    "hinge": (20, 20, 20),
    "panel1": (242, 142, 43),   # above the hinge
    "panel2": (38, 166, 154),   # below the hinge
    "panel_edge": (60, 40, 20),
    "thrust": (214, 39, 40),
    "text": (15, 15, 15),
    "text_box": (255, 255, 255),
    "minimap": (250, 250, 250),
    "air": (250, 252, 255),      # side view: above the surface
    "surface": (30, 144, 255),   # side view: the water's surface
    "floor": (194, 178, 128),    # side view: the tank's floor and below
}
"""RGB colours of everything a frame draws (tests look for them)."""

_ELLIPSE_POINTS = 72
PANEL1_ALPHA = 170
"""Opacity (of 255) of panel 1, drawn over panel 2."""


class MP4Unavailable(RuntimeError):
    """No ffmpeg from a Python package (imageio-ffmpeg) is available."""


# --------------------------------------------------------------------------- geometry

@dataclass(frozen=True)
class FinGeometry:
    """The dimensions a frame needs, from a :class:`~foldfin.config.params.Config` (m)."""

    semi_axis_a: float
    semi_axis_b: float
    length: float
    hinge_x: float
    hinge_y: float
    root_offset: float
    span: float
    root_chord: float
    tip_chord: float
    joints: tuple[float, ...] = ()
    """The chord stations x_1 .. x_{n-1} of a bending panel's joints, m from the hinge line
    (:func:`foldfin.model.flexible.segments.stations`); none for a rigid panel."""

    @classmethod
    def from_config(cls, config: Any) -> FinGeometry:
        p = config.panel
        joints = stations(p.segments, max(p.root_chord, p.tip_chord))[0]
        return cls(config.body.semi_axis_a, config.body.semi_axis_b, config.body.length,
                   config.body.hinge_x, config.body.hinge_y, config.hinge.root_offset,
                   p.span, p.root_chord, p.tip_chord, tuple(float(x) for x in joints))

    def bending_names(self) -> tuple[str, ...]:
        """The channels of the panels' bending angles, ``beta_<panel>_<j>`` (none if rigid)."""
        return tuple(f"beta_{p}_{j}" for p in PANELS for j in range(1, len(self.joints) + 1))


def fin_polygons(geom: FinGeometry, side: str, theta: float, gamma1: float,
                 gamma2: float, bend1: tuple[float, ...] = (),
                 bend2: tuple[float, ...] = ()) -> dict[str, np.ndarray]:
    """Body-frame outlines of one fin: ``hinge`` (2 points), ``panel1``, ``panel2`` (4 each,
    or :func:`bent_outline`'s points for a bending panel), and ``thrust_base`` (1 point) and
    ``n_H`` (the thrust direction), for ``side`` "L" or "R". ``bend1``, ``bend2``: the
    panels' bending angles beta_1 .. beta_{n-1} (rad), one per joint of ``geom.joints``."""
    shaft = np.array([geom.hinge_x, geom.hinge_y if side == "L" else -geom.hinge_y])
    u = -np.array([math.cos(theta), math.sin(theta)])
    n_h = np.array([math.sin(theta), -math.cos(theta)])
    root = shaft + geom.root_offset * u
    tip = shaft + (geom.root_offset + geom.span) * u
    out = {"hinge": np.array([shaft, tip]), "n_H": n_h,
           "thrust_base": shaft + (geom.root_offset + geom.span / 2) * u}
    for name, sign, gamma, bend in (("panel1", -1.0, gamma1, bend1),
                                    ("panel2", 1.0, gamma2, bend2)):
        if not geom.joints:
            reach = sign * math.sin(gamma)
            out[name] = np.array([root, tip, tip + reach * geom.tip_chord * n_h,
                                  root + reach * geom.root_chord * n_h])
            continue
        angles = gamma + np.concatenate([[0.0], np.cumsum(np.asarray(bend, dtype=float))])
        span, reach = bent_outline(geom, angles)
        out[name] = root + np.outer(span, u) + np.outer(sign * reach, n_h)
    return out


def bent_outline(geom: FinGeometry, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The top view of a bending panel whose segments stand at the absolute fold angles
    ``angles`` (rad, root segment first: Phi_j = gamma + beta_1 + ... + beta_j): its outline
    as (span station l from the panel's root, m; reach along the fold's n_H side, m) per
    point, the sign of n_H left to :func:`fin_polygons`. The outline runs from the hinge
    line's root end to its tip end, out along the tip edge (l = L) through each joint, back
    along the trailing edge, which crosses joint x_j where the chord d(l) = x_j, and in along
    the root edge (l = 0): each segment is flat, so the outline's corners are where an edge
    meets a joint. A point at chord c reaches
    sum_j |[x_j, x_{j+1}] ∩ [0, c]| sin Phi_j from the hinge line."""
    edges = np.concatenate([[0.0], geom.joints, [max(geom.root_chord, geom.tip_chord)]])
    sines = np.sin(angles)

    def reach(c: float) -> float:  # the chord c folded segment by segment, seen from above
        covered = np.clip(np.minimum(edges[1:], c) - edges[:-1], 0.0, None)
        return float(np.sum(covered * sines))

    def station(c: float) -> float:  # the span station where the chord is c
        d_s, d_p = geom.root_chord, geom.tip_chord
        return geom.span * (c - d_s) / (d_p - d_s) if d_p != d_s else geom.span

    d_root, d_tip = geom.root_chord, geom.tip_chord
    trailing = [x for x in geom.joints if min(d_root, d_tip) < x < max(d_root, d_tip)]
    points = [(0.0, 0.0), (geom.span, 0.0)]
    points += [(geom.span, reach(x)) for x in geom.joints if x < d_tip]
    points.append((geom.span, reach(d_tip)))
    points += [(station(x), reach(x)) for x in (trailing[::-1] if d_tip > d_root else trailing)]
    points.append((0.0, reach(d_root)))
    points += [(0.0, reach(x)) for x in geom.joints[::-1] if x < d_root]
    arr = np.array(points)
    return arr[:, 0], arr[:, 1]


def robot_polygons(geom: FinGeometry, channels: dict[str, float]) -> dict[str, np.ndarray]:
    """World-frame outlines of the robot in the pose ``channels`` (X, Y, psi, theta_*,
    gamma_*, and the bending angles ``beta_<panel>_<j>`` of a bending panel, 0 where
    missing): ``body``, ``tail``, and per fin ``L_hinge``, ``L_panel1``, ... ``R_panel2``
    (each panel drawn segment by segment where it bends), ``L_thrust_base``, ``L_n_H`` (a
    direction, rotated only)."""
    a, b = geom.semi_axis_a, geom.semi_axis_b
    t = np.linspace(0.0, 2.0 * math.pi, _ELLIPSE_POINTS, endpoint=False)
    body = np.column_stack([a * np.cos(t), b * np.sin(t)])
    x_tail = a - geom.length  # the caudal fin reaches the body length behind the nose
    half = 1.6 * b
    notch = x_tail + 0.35 * (-0.85 * a - x_tail)  # the fork of the caudal fin
    tail = np.array([[-0.85 * a, 0.0], [x_tail, half], [notch, 0.0], [x_tail, -half]])
    shapes: dict[str, np.ndarray] = {"body": body, "tail": tail}
    for side in ("L", "R"):
        bends = [tuple(channels.get(f"beta_{side}{k}_{j}", 0.0)
                       for j in range(1, len(geom.joints) + 1)) for k in (1, 2)]
        fin = fin_polygons(geom, side, channels[f"theta_{side}"], channels[f"gamma_{side}1"],
                           channels[f"gamma_{side}2"], *bends)
        for name, value in fin.items():
            shapes[f"{side}_{name}"] = value
    psi = channels["psi"]
    rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
    origin = np.array([channels["X"], channels["Y"]])
    world = {}
    for name, pts in shapes.items():
        if name.endswith("n_H"):
            world[name] = rot @ pts
        else:
            world[name] = np.atleast_2d(pts) @ rot.T + origin
    return world


SIDE_CHANNELS = ("Z", "q_w", "q_x", "q_y", "q_z")
"""The channels of a six-degree-of-freedom run that its side view needs: the height Z (m, up)
and the attitude quaternion (body to inertial)."""


def is_spatial(result: Any) -> bool:
    """Whether ``result`` carries :data:`SIDE_CHANNELS` (a six-degree-of-freedom run)."""
    return all(name in result for name in SIDE_CHANNELS)


def _rotation(q: tuple[float, float, float, float]) -> np.ndarray:
    """The body-to-inertial rotation matrix of the unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def side_polygons(geom: FinGeometry, channels: dict[str, float]) -> dict[str, np.ndarray]:
    """Side-view outlines (inertial X against Z, m) of the robot in the pose ``channels``
    (X, Z, q_w, q_x, q_y, q_z, beta_L, beta_R): ``body`` (the spheroid's section in the
    body's x-z plane), ``tail`` (the caudal fin of :func:`robot_polygons`, in the x-y plane),
    and ``L_shaft``, ``R_shaft``: each fin's shaft through its hinge, a root chord long,
    leaning by its directional angle (top forward for beta > 0)."""
    a, b = geom.semi_axis_a, geom.semi_axis_b
    t = np.linspace(0.0, 2.0 * math.pi, _ELLIPSE_POINTS, endpoint=False)
    zeros = np.zeros_like(t)
    flat = robot_polygons(geom, {**{name: 0.0 for name in _POSE},
                                 "theta_L": -math.pi / 2, "theta_R": math.pi / 2})["tail"]
    shapes = {"body": np.column_stack([a * np.cos(t), zeros, b * np.sin(t)]),
              "tail": np.column_stack([flat, np.zeros(len(flat))])}
    for side, sign in (("L", 1.0), ("R", -1.0)):
        beta = channels.get(f"beta_{side}", 0.0)
        lean = 0.5 * geom.root_chord * np.array([math.sin(beta), 0.0, math.cos(beta)])
        hinge = np.array([geom.hinge_x, sign * geom.hinge_y, 0.0])
        shapes[f"{side}_shaft"] = np.array([hinge - lean, hinge + lean])
    rot = _rotation(tuple(channels[name] for name in SIDE_CHANNELS[1:]))
    origin = np.array([channels["X"], channels["Z"]])
    return {name: (pts @ rot.T)[:, [0, 2]] + origin for name, pts in shapes.items()}


# --------------------------------------------------------------------------- drawing

_POSE = ("X", "Y", "psi", "theta_L", "gamma_L1", "gamma_L2", "theta_R", "gamma_R1",
         "gamma_R2")


def _column(result: Any, name: str, default: float = 0.0) -> np.ndarray:
    try:
        return np.asarray(result[name], dtype=float)
    except (KeyError, IndexError, TypeError, ValueError):
        return np.full(len(result.time), default)


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError, ValueError):  # Pillow without FreeType
        return ImageFont.load_default()


@dataclass
class _Frame:
    """Pixel mapping of one frame: world (m) -> pixels (supersampled)."""

    width: int
    height: int
    scale: float  # pixels per metre, supersampled
    cx: float
    cy: float

    def px(self, pts: np.ndarray) -> list[tuple[float, float]]:
        pts = np.atleast_2d(pts)
        xs = (pts[:, 0] - self.cx) * self.scale + self.width / 2
        ys = self.height / 2 - (pts[:, 1] - self.cy) * self.scale
        return list(zip(xs.tolist(), ys.tolist()))


def _thrust_scale(result: Any, length: float) -> float:
    """Metres per newton so that the largest fin thrust of the run draws 0.3 body lengths."""
    peak = 0.0
    for name in ("thrust_L", "thrust_R"):
        values = _column(result, name)
        finite = values[np.isfinite(values)]
        if finite.size:
            peak = max(peak, float(np.max(np.abs(finite))))
    return 0.3 * length / peak if peak > 0 else 0.0


def render_frame(result: Any, i: int, *, width: int = 640, height: int = 480,
                 scale: float | None = None, center: tuple[float, float] | None = None,
                 thrust_arrows: bool = False, thrust_scale: float | None = None,
                 path: bool = True, minimap: bool = True, text: bool = True,
                 supersample: int = 2, title: str | None = None) -> np.ndarray:
    """Sample ``i`` of ``result`` drawn from above, as an ``(height, width, 3)`` uint8 array.

    ``scale``: pixels per metre (default: the body length spans 45 % of the width).
    ``center``: world point (m) at the middle of the frame (default: the body origin at
    sample ``i``, so the camera follows the robot). ``thrust_scale``: metres of arrow per
    newton (default: the run's largest fin thrust draws 0.3 body lengths). The time and the
    speed ``sqrt(v_x² + v_y²)`` at sample ``i`` are printed top left (``text``), the whole
    path in a corner map (``minimap``). Pure: the same arguments give the same pixels.

    A six-degree-of-freedom run (:func:`is_spatial`) is drawn in two views side by side: the
    top view in the left half (``width // 2``; ``scale`` defaults to 45 % of that half) and
    the side view in the right (:func:`side_polygons`, at the same scale, following the body
    along X or at ``center``'s X).
    """
    n = len(result.time)
    if not 0 <= i < n:
        raise IndexError(f"render_frame: sample {i} outside 0..{n - 1}")
    if width < 64 or height < 64:
        raise ValueError(f"render_frame: frame {width}x{height} is too small (min 64x64)")
    options = {"thrust_arrows": thrust_arrows, "thrust_scale": thrust_scale, "path": path,
               "minimap": minimap, "text": text, "supersample": max(1, int(supersample)),
               "title": title}
    if not is_spatial(result):
        return _top_view(result, i, width, height, scale, center, **options)
    if width < 128:
        raise ValueError(f"render_frame: frame {width}x{height} is too small for a top and "
                         f"a side view (min 128x64)")
    top_width = width // 2
    length = result.config.body.length
    scale = (0.45 * top_width / length) if scale is None else float(scale)
    top = _top_view(result, i, top_width, height, scale, center, **options)
    side_x = float(_column(result, "X")[i]) if center is None else float(center[0])
    side = _side_view(result, i, width - top_width, height, scale, side_x,
                      path=path, text=text, supersample=options["supersample"])
    return np.concatenate([top, side], axis=1)


def _top_view(result: Any, i: int, width: int, height: int, scale: float | None,
              center: tuple[float, float] | None, *, thrust_arrows: bool,
              thrust_scale: float | None, path: bool, minimap: bool, text: bool,
              supersample: int, title: str | None) -> np.ndarray:
    """Sample ``i`` of ``result`` seen from above (:func:`render_frame`'s picture of a planar
    run), ``(height, width, 3)`` uint8."""
    from PIL import Image, ImageDraw

    geom = FinGeometry.from_config(result.config)
    pose = {name: float(_column(result, name)[i]) for name in _POSE + geom.bending_names()}
    ss = supersample
    scale = (0.45 * width / geom.length) if scale is None else float(scale)
    cx, cy = (pose["X"], pose["Y"]) if center is None else center
    frame = _Frame(width * ss, height * ss, scale * ss, float(cx), float(cy))
    image = Image.new("RGB", (frame.width, frame.height), COLOURS["background"])
    draw = ImageDraw.Draw(image)

    # ---- world grid, 0.1 m, so that the motion shows when the camera follows
    step = 0.1
    half_w, half_h = frame.width / 2 / frame.scale, frame.height / 2 / frame.scale
    for gx in np.arange(math.floor((cx - half_w) / step), math.ceil((cx + half_w) / step) + 1):
        (x0, _), = frame.px(np.array([gx * step, cy]))
        draw.line([(x0, 0), (x0, frame.height)], fill=COLOURS["grid"], width=ss)
    for gy in np.arange(math.floor((cy - half_h) / step), math.ceil((cy + half_h) / step) + 1):
        (_, y0), = frame.px(np.array([cx, gy * step]))
        draw.line([(0, y0), (frame.width, y0)], fill=COLOURS["grid"], width=ss)

    # ---- the path behind the robot
    xs, ys = _column(result, "X"), _column(result, "Y")
    if path and i > 0:
        trail = np.column_stack([xs[:i + 1], ys[:i + 1]])
        trail = trail[np.all(np.isfinite(trail), axis=1)]
        if len(trail) > 1:
            stride = max(1, len(trail) // 1500)
            pts = np.vstack([trail[::stride], trail[-1:]])
            draw.line(frame.px(pts), fill=COLOURS["path"], width=2 * ss, joint="curve")

    # ---- the robot
    shapes = robot_polygons(geom, pose)
    draw.polygon(frame.px(shapes["tail"]), fill=COLOURS["body"], outline=COLOURS["body_edge"],
                 width=ss)
    draw.polygon(frame.px(shapes["body"]), fill=COLOURS["body"], outline=COLOURS["body_edge"],
                 width=ss)
    blend = ImageDraw.Draw(image, "RGBA")
    for side in ("L", "R"):
        for panel, alpha in (("panel2", 255), ("panel1", PANEL1_ALPHA)):
            # panel 2 (below) opaque, panel 1 (above) translucent: where both fold to the
            # same side their projections coincide and the overlap shows in a mixed colour
            blend.polygon(frame.px(shapes[f"{side}_{panel}"]), fill=(*COLOURS[panel], alpha),
                          outline=COLOURS["panel_edge"], width=ss)
        draw.line(frame.px(shapes[f"{side}_hinge"]), fill=COLOURS["hinge"], width=3 * ss)
        (sx, sy), = frame.px(shapes[f"{side}_hinge"][0])
        r = 3 * ss
        draw.ellipse([sx - r, sy - r, sx + r, sy + r], fill=COLOURS["hinge"])
    if thrust_arrows:
        k = _thrust_scale(result, geom.length) if thrust_scale is None else float(thrust_scale)
        for side in ("L", "R"):
            force = float(_column(result, f"thrust_{side}")[i])
            if not math.isfinite(force) or force == 0.0 or k == 0.0:
                continue
            base = shapes[f"{side}_thrust_base"][0]
            end = base + force * k * shapes[f"{side}_n_H"]
            _arrow(draw, frame.px(np.array([base, end])), COLOURS["thrust"], 3 * ss)

    if ss > 1:
        image = image.resize((width, height), Image.Resampling.BOX)
    draw = ImageDraw.Draw(image)

    if minimap:
        _minimap(draw, xs, ys, i, width, height)
    if text:
        t = float(result.time[i])
        vx, vy = float(_column(result, "v_x")[i]), float(_column(result, "v_y")[i])
        speed = math.hypot(vx, vy)
        lines = [f"t = {t:6.2f} s",
                 f"v = {speed:.3f} m/s ({speed / geom.length:.2f} BL/s)"]
        if title:
            lines.insert(0, title)
        _text_box(draw, lines, height)
    return np.asarray(image, dtype=np.uint8)


def _text_box(draw: Any, lines: list[str], height: int) -> None:
    """``lines`` in a framed white box at the top left of a frame ``height`` pixels high."""
    font = _font(max(11, height // 32))
    pad = 6
    boxes = [draw.textbbox((0, 0), line, font=font) for line in lines]
    line_h = max(b[3] - b[1] for b in boxes) + 4
    box_w = max(b[2] - b[0] for b in boxes) + 2 * pad
    draw.rectangle([4, 4, 4 + box_w, 4 + line_h * len(lines) + 2 * pad - 4],
                   fill=COLOURS["text_box"], outline=COLOURS["body_edge"])
    for k, line in enumerate(lines):
        draw.text((4 + pad, 4 + pad + k * line_h), line, fill=COLOURS["text"], font=font)


def _side_view(result: Any, i: int, width: int, height: int, scale: float, cx: float, *,
               path: bool, text: bool, supersample: int) -> np.ndarray:
    """Sample ``i`` of a six-degree-of-freedom ``result`` seen from the side (X to the right,
    Z up), ``(height, width, 3)`` uint8, at ``scale`` pixels per metre with X = ``cx`` in the
    middle: the water, the surface (Z = 0) and the floor (``body3d.tank_depth``) with the air
    above and the ground below, a 0.1 m grid, the path swum so far, the pitched and rolled
    body with its fins' shafts, and the depth and pitch (``text``). The whole tank is in view
    when it fits in the frame's height; otherwise the view follows the body's depth."""
    from PIL import Image, ImageDraw

    geom = FinGeometry.from_config(result.config)
    tank = result.config.body3d.tank_depth
    names = ("X", *SIDE_CHANNELS, "beta_L", "beta_R")
    pose = {name: float(_column(result, name)[i]) for name in names}
    ss = supersample
    visible = height / scale
    cz = -tank / 2 if 1.1 * tank <= visible else pose["Z"]
    frame = _Frame(width * ss, height * ss, scale * ss, float(cx), float(cz))
    image = Image.new("RGB", (frame.width, frame.height), COLOURS["background"])
    draw = ImageDraw.Draw(image)

    (_, surface), = frame.px(np.array([cx, 0.0]))
    (_, floor), = frame.px(np.array([cx, -tank]))
    if surface > 0:
        draw.rectangle([0, 0, frame.width, surface], fill=COLOURS["air"])
    if floor < frame.height:
        draw.rectangle([0, floor, frame.width, frame.height], fill=COLOURS["floor"])
    step = 0.1
    half_w = frame.width / 2 / frame.scale
    for gx in np.arange(math.floor((cx - half_w) / step), math.ceil((cx + half_w) / step) + 1):
        (x0, _), = frame.px(np.array([gx * step, cz]))
        draw.line([(x0, max(surface, 0)), (x0, min(floor, frame.height))],
                  fill=COLOURS["grid"], width=ss)
    for gz in np.arange(math.ceil(-tank / step), 0):
        (_, z0), = frame.px(np.array([cx, gz * step]))
        if 0 <= z0 <= frame.height and abs(z0 - floor) > ss:
            draw.line([(0, z0), (frame.width, z0)], fill=COLOURS["grid"], width=ss)
    draw.line([(0, surface), (frame.width, surface)], fill=COLOURS["surface"], width=2 * ss)
    draw.line([(0, floor), (frame.width, floor)], fill=COLOURS["body_edge"], width=2 * ss)

    xs, zs = _column(result, "X"), _column(result, "Z")
    if path and i > 0:
        trail = np.column_stack([xs[:i + 1], zs[:i + 1]])
        trail = trail[np.all(np.isfinite(trail), axis=1)]
        if len(trail) > 1:
            stride = max(1, len(trail) // 1500)
            pts = np.vstack([trail[::stride], trail[-1:]])
            draw.line(frame.px(pts), fill=COLOURS["path"], width=2 * ss, joint="curve")

    shapes = side_polygons(geom, pose)
    for name in ("tail", "body"):
        draw.polygon(frame.px(shapes[name]), fill=COLOURS["body"],
                     outline=COLOURS["body_edge"], width=ss)
    for side in ("L", "R"):
        draw.line(frame.px(shapes[f"{side}_shaft"]), fill=COLOURS["hinge"], width=3 * ss)

    if ss > 1:
        image = image.resize((width, height), Image.Resampling.BOX)
    draw = ImageDraw.Draw(image)
    if text:
        pitch = math.degrees(float(_column(result, "pitch", math.nan)[i]))
        _text_box(draw, [f"depth = {-pose['Z']:.3f} m", f"pitch = {pitch:+.1f} deg"], height)
    return np.asarray(image, dtype=np.uint8)


def _arrow(draw: Any, pts: list[tuple[float, float]], colour: tuple[int, int, int],
           width: int) -> None:
    (x0, y0), (x1, y1) = pts
    draw.line([(x0, y0), (x1, y1)], fill=colour, width=width)
    length = math.hypot(x1 - x0, y1 - y0)
    if length < 1e-9:
        return
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    head = min(4.0 * width, 0.5 * length)
    left = (x1 - head * ux + 0.5 * head * uy, y1 - head * uy - 0.5 * head * ux)
    right = (x1 - head * ux - 0.5 * head * uy, y1 - head * uy + 0.5 * head * ux)
    draw.polygon([(x1, y1), left, right], fill=colour)


def _minimap(draw: Any, xs: np.ndarray, ys: np.ndarray, i: int, width: int,
             height: int) -> None:
    ok = np.isfinite(xs) & np.isfinite(ys)
    if not ok.any():
        return
    size = max(48, min(width, height) // 4)
    x0, y0 = width - size - 6, height - size - 6
    draw.rectangle([x0, y0, x0 + size, y0 + size], fill=COLOURS["minimap"],
                   outline=COLOURS["body_edge"])
    px, py = xs[ok], ys[ok]
    span = max(float(np.ptp(px)), float(np.ptp(py)), 1e-3)
    mx, my = (px.max() + px.min()) / 2, (py.max() + py.min()) / 2
    k = (size - 10) / span

    def to_px(x: np.ndarray, y: np.ndarray) -> list[tuple[float, float]]:
        return list(zip((x0 + size / 2 + (x - mx) * k).tolist(),
                        (y0 + size / 2 - (y - my) * k).tolist()))

    stride = max(1, len(px) // 400)
    draw.line(to_px(px[::stride], py[::stride]), fill=COLOURS["grid"], width=1)
    upto = ok.copy()
    upto[i + 1:] = False
    if upto.sum() > 1:
        draw.line(to_px(xs[upto][::stride], ys[upto][::stride]), fill=COLOURS["path"], width=1)
    if ok[i]:
        (cx, cy), = to_px(np.array([xs[i]]), np.array([ys[i]]))
        draw.ellipse([cx - 3, cy - 3, cx + 3, cy + 3], fill=COLOURS["thrust"])


# --------------------------------------------------------------------------- frames, files

MAX_FRAMES = 100_000
"""The most frames an animation may have. A 640x480 frame takes some 10 to 40 ms to draw, so
1e5 frames take 15 minutes to an hour; a one-hour run at the default 20 fps and no speed-up
has 72,000. More is a speed-up or an fps mistyped."""

FRAME_INDEX_BYTES = 48
"""Bytes per frame of :func:`frame_indices`' arrays at their peak: the target times, the
sorted positions, their clipped copies, the neighbours and the choice (six 8-byte values)."""


def frame_count(duration: float, fps: float, speedup: float) -> int:
    """The number of frames of a run of ``duration`` s; fewer than 2 (a still, not an
    animation: the speed-up or the fps cannot be meant) or more than :data:`MAX_FRAMES`
    raises ValueError naming speedup. Usable before simulating, from the run's configured
    duration."""
    count = duration * fps / speedup
    if not count <= MAX_FRAMES:  # a NaN or inf count too
        raise ValueError(f"speedup: {shown(speedup)} gives {count:.3g} frames of the "
                         f"{duration:g} s run at {fps:g} fps, more than {MAX_FRAMES} (hours "
                         f"of drawing); give a speedup of at least "
                         f"{duration * fps / MAX_FRAMES:.3g} (or a lower fps)")
    n = int(math.floor(count + 1e-9)) + 1
    if n < 2:
        raise ValueError(f"speedup: {shown(speedup)} leaves {n} frame of the {duration:g} s "
                         f"run at {fps:g} fps; an animation needs at least 2, so give a "
                         f"speedup of at most {duration * fps:g} (or a higher fps)")
    return n


def animation_memory(frames: int, width: int, height: int, suffix: str) -> float:
    """Bytes that writing ``frames`` frames of ``width`` x ``height`` pixels needs at its
    peak: the frame indices (:data:`FRAME_INDEX_BYTES` each), a GIF's palette image of every
    frame (one byte a pixel, all held until the file is written; an MP4 streams them), and
    the frame being drawn (RGB, with the drawing's and the writer's copies: four of three
    bytes a pixel)."""
    pixels = float(width) * float(height)
    held = pixels if suffix.lower() == ".gif" else 0.0
    return frames * (FRAME_INDEX_BYTES + held) + 4 * 3 * pixels


def check_animation(duration: float, fps: float, speedup: float, width: int, height: int,
                    suffix: str, *, max_bytes: int | None = None) -> int:
    """The :func:`frame_count` of an animation, refused (ValueError, one line) when writing it
    as a ``suffix`` file (``.gif`` or ``.mp4``) of ``width`` x ``height`` pixels would need
    more memory than ``max_bytes`` (default :func:`foldfin.model.scenario.memory_limit`, the
    limit of one run); nothing is drawn or allocated."""
    n = frame_count(duration, fps, speedup)
    limit = memory_limit() if max_bytes is None else max_bytes
    need = animation_memory(n, width, height, suffix)
    if need > limit:
        mp4 = ", or write an .mp4 (its frames are not held)" if suffix.lower() == ".gif" else ""
        raise ValueError(f"size: {n} frames of {width}x{height} (the {duration:g} s run at "
                         f"{fps:g} fps, speedup {shown(speedup)}) as a {suffix.lower()} would "
                         f"need {format_bytes(need)}; the limit is {format_bytes(limit)} (set "
                         f"{MEMORY_ENV} to change it); give a smaller size, a lower fps or a "
                         f"higher speedup{mp4}")
    return n


def frame_indices(time: Any, fps: float, speedup: float = 1.0) -> np.ndarray:
    """Sample index of each frame: frame ``k`` shows simulated time ``k speedup / fps``
    (the nearest sample), for every such time within the run."""
    t = np.asarray(time, dtype=float)
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: must be > 0, got {fps!r}")
    if not (math.isfinite(speedup) and speedup > 0):
        raise ValueError(f"speedup: must be > 0, got {speedup!r}")
    if t.size == 0:
        raise ValueError("the run has no samples to animate")
    duration = float(t[-1] - t[0])
    n = frame_count(duration, fps, speedup)
    targets = t[0] + np.arange(n) * speedup / fps
    idx = np.clip(np.searchsorted(t, targets), 0, t.size - 1)
    prev = np.clip(idx - 1, 0, t.size - 1)
    closer = np.abs(t[prev] - targets) <= np.abs(t[idx] - targets)
    return np.where(closer, prev, idx)


def write_gif(frames: Iterable[np.ndarray], path: str | Path, fps: float) -> int:
    """Write the RGB ``frames`` as a looping GIF at ``fps``; returns the number of frames."""
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=128, method=Image.Quantize.FASTOCTREE,
                                          dither=Image.Dither.NONE) for f in frames]
    if not images:
        raise ValueError("no frames to write")
    duration = max(10, int(round(1000.0 / fps / 10.0)) * 10)  # GIF counts hundredths
    images[0].save(Path(path), save_all=True, append_images=images[1:], duration=duration,
                   loop=0, optimize=False, disposal=1)
    return len(images)


def ffmpeg_exe() -> str:
    """The ffmpeg executable of the ``imageio-ffmpeg`` package, else :class:`MP4Unavailable`."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise MP4Unavailable("MP4 needs an ffmpeg from the Python package imageio-ffmpeg "
                             "(pip install imageio-ffmpeg); write a .gif instead") from None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except Exception as exc:  # noqa: BLE001 - the package raises RuntimeError et al.
        raise MP4Unavailable(f"imageio-ffmpeg found no ffmpeg executable ({exc}); write a .gif "
                             "instead") from None


def write_mp4(frames: Iterable[np.ndarray], path: str | Path, fps: float) -> int:
    """Write the RGB ``frames`` as an H.264 MP4 through imageio-ffmpeg; returns the count."""
    ffmpeg_exe()
    import imageio_ffmpeg

    iterator: Iterator[np.ndarray] = iter(frames)
    try:
        first = next(iterator)
    except StopIteration:
        raise ValueError("no frames to write") from None
    height, width = first.shape[:2]
    if width % 2 or height % 2:
        raise ValueError(f"MP4 frames need an even width and height, got {width}x{height}")
    writer = imageio_ffmpeg.write_frames(str(path), (width, height), fps=fps,
                                         codec="libx264", pix_fmt_out="yuv420p",
                                         macro_block_size=2, quality=7,
                                         ffmpeg_log_level="error")
    writer.send(None)
    count = 0
    try:
        for frame in (first, *iterator):
            writer.send(np.ascontiguousarray(frame))
            count += 1
    finally:
        writer.close()
    return count


def animate(result: Any, path: str | Path, *, fps: float = 20.0, speedup: float = 1.0,
            **render: Any) -> int:
    """Write ``result`` as ``path`` (``.gif`` or ``.mp4``); returns the number of frames.

    Frame ``k`` shows simulated time ``k speedup / fps``. ``render`` goes to
    :func:`render_frame` (``width``, ``height``, ``thrust_arrows``, ...).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out: {path.name}: the animation must be a .gif or an .mp4")
    if suffix == ".mp4":
        ffmpeg_exe()
    t = np.asarray(result.time, dtype=float)
    if t.size:
        check_animation(float(t[-1] - t[0]), fps, speedup, render.get("width", 640),
                        render.get("height", 480), suffix)
    indices = frame_indices(result.time, fps, speedup)
    frames = (render_frame(result, int(i), **render) for i in indices)
    if suffix == ".gif":
        return write_gif(frames, path, fps)
    return write_mp4(frames, path, fps)
