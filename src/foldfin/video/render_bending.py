"""Synthetic bench videos of a bending panel: a panel clamped at its joint line, in air, filmed
edge-on from the side (240 fps), with its truth beside it.

The panel is the chain of :mod:`foldfin.model.flexible.segments` (``panel.segments`` rigid
segments between the edges ``seg.edges``), bent by the angles ``beta`` of the linearised
clamped panel (:mod:`foldfin.model.flexible.beam`): a free decay released from the static shape
of a uniform pressure (:func:`~foldfin.model.flexible.beam.free_decay`), or static shapes under
known tip loads (:func:`~foldfin.identification.bending.static_shape`) held for a number of
frames each. Each segment is drawn as a dark band of the plate's thickness turned by the sum of
the angles of the joints before it, 4 x supersampled, over a lit background with the bench's
lighting gradient, the exposure integrated over ``subsamples`` poses (motion blur), the light's
flicker from frame to frame (``flicker``, none by default), Gaussian sensor noise and the
MPEG-4 codec (as :func:`foldfin.video.render.render_panel`).

Writes the video, ``VIDEO_truth.csv`` (frame, t, the true normal deflection at the tracked tip
and mid-chord stations in mm at the frame's time) and the tracker's sidecar ``VIDEO.toml``
(``[bending]`` with the stations, ``[conditions]`` with the panel bench-table needs and
``[truth]``: E t^3, E t^3 / 12, E, eta and the first frequency it was filmed with; the root's
pixel carries a click error).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.formats import toml
from foldfin.formats.paths import write_text_atomic
from foldfin.identification.bending import static_shape
from foldfin.model.flexible.beam import clamped_panel, first_frequency, free_decay
from foldfin.model.flexible.segments import Segments, bending_stiffness, segments
from foldfin.video.opencv import cv2
from foldfin.video.render import (
    SUPERSAMPLE,
    check_frames,
    lighting_map,
    noisy_frame,
    video_writer,
)

__all__ = ["BendingCamera", "BendingMotion", "bending_bench_motion", "bending_decay_motion",
           "bending_load_motion", "render_bending"]


@dataclass(frozen=True)
class BendingCamera:
    """A camera beside the bench, looking along the panel's span (pixels: rows down)."""

    width: int = 320
    height: int = 128
    fps: float = 240.0
    exposure_s: float = 1.0 / 480.0
    px_per_m: float = 5000.0
    root_px: tuple[float, float] = (60.0, 64.0)
    """Where the clamped root (chord station 0) is seen, px; the panel runs towards +u."""
    noise_dn: float = 2.0
    lighting: float = 0.3
    flicker: float = 0.0
    """Standard deviation of the frame's brightness from one frame to the next (fraction)."""
    subsamples: int = 3
    click_noise_px: float = 0.3
    """Error of the root's pixel in the written sidecar, px."""
    band_px: float = 3.0
    """``[bending] band_px`` written; the tip is tracked 2 px more than it inside the edge."""
    reach_px: float = 30.0
    """``[bending] reach_px`` written."""


@dataclass(frozen=True)
class BendingMotion:
    """A bending panel's angles over time and what the record says about the test."""

    kind: str
    """``free_decay`` or ``load_deflection``."""
    seg: Segments
    thickness: float
    """The plate's thickness, m (what the edge-on camera sees of it)."""
    beta: Callable[[np.ndarray], np.ndarray]
    """``t (s, array) -> beta (rad, rows the times, columns the joints)``."""
    duration_s: float
    truth: Mapping[str, float]
    sidecar: Mapping[str, Any] = field(default_factory=dict)
    """Extra sidecar tables: ``[load]``, ``[conditions]``."""


def _panel_conditions(config: Config, fin: str) -> dict[str, Any]:
    p = config.panel
    return {"fin": fin, "panel_span_m": p.span, "panel_root_chord_m": p.root_chord,
            "panel_tip_chord_m": p.tip_chord, "panel_thickness_m": p.thickness,
            "panel_density_kg_m3": p.density, "panel_segments": p.segments}


def _truth(config: Config, omega: float) -> dict[str, float]:
    p = config.panel
    d = bending_stiffness(config)
    return {"et3_n_m": 12 * d, "bending_stiffness_n_m": d, "youngs_modulus_pa": p.youngs_modulus,
            "loss_factor": p.loss_factor, "first_frequency_hz": omega / (2 * math.pi),
            "segments": p.segments}


def _segments(config: Config) -> tuple[Segments, float]:
    if config.panel.segments < 2:
        raise ValueError(f"panel.segments: a bending panel needs >= 2 segments, got "
                         f"{config.panel.segments}")
    omega = first_frequency(config)
    return segments(config), omega


def bending_decay_motion(config: Config, *, tip_m: float = 0.003, hold_s: float = 0.05,
                         duration_s: float = 1.2, fin: str = "flex") -> BendingMotion:
    """``config``'s panel held for ``hold_s`` in the static shape of a uniform pressure with a
    tip deflection ``tip_m`` (m), then released (:func:`~foldfin.model.flexible.beam.
    free_decay`)."""
    seg, omega = _segments(config)

    def beta(t: np.ndarray) -> np.ndarray:
        return free_decay(seg, np.maximum(np.asarray(t, dtype=float) - hold_s, 0.0), tip_m)

    return BendingMotion("free_decay", seg, config.panel.thickness, beta, duration_s,
                         _truth(config, omega),
                         {"conditions": _panel_conditions(config, fin)})


def bending_load_motion(config: Config, forces_n: Sequence[float], *, hold_s: float = 0.1,
                        settle_s: float = 0.05, fin: str = "flex") -> BendingMotion:
    """``config``'s panel under the tip loads ``forces_n`` (N, at the longest chord), each
    held ``hold_s`` (moving between them for ``settle_s``); the sidecar's ``[load]`` lists the
    frames of each hold and its force (mN)."""
    seg, omega = _segments(config)
    station = float(seg.edges[-1])
    shapes = np.array([static_shape(seg, f, station) for f in forces_n])
    step = hold_s + settle_s

    def beta(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        k = np.clip((t // step).astype(int), 0, len(shapes) - 1)
        prev = shapes[np.maximum(k - 1, 0)]
        blend = np.clip((t - k * step) / settle_s, 0.0, 1.0)
        blend = np.where(k == 0, 1.0, 0.5 - 0.5 * np.cos(math.pi * blend))[:, None]
        return prev + (shapes[k] - prev) * blend

    def frames(fps: float) -> list[list[int]]:
        return [[int(math.ceil((i * step + settle_s) * fps)),
                 int(math.floor((i + 1) * step * fps)) - 1] for i in range(len(shapes))]

    conditions = {**_panel_conditions(config, fin), "load_station_m": station}
    return BendingMotion("load_deflection", seg, config.panel.thickness, beta, step * len(shapes),
                         _truth(config, omega),
                         {"load": {"frames_at": frames,
                                   "force": [round(1e3 * float(f), 6) for f in forces_n],
                                   "unit": "mN"},
                          "conditions": conditions})


def bending_bench_motion(kind: str, config: Config, *, fin: str = "flex",
                         tip_m: float = 0.003) -> BendingMotion:
    """The bench test ``kind`` of ``config``'s panel: a free decay released at a tip
    deflection ``tip_m`` (m), or seven tip loads, evenly from the one that deflects the tip by
    ``-tip_m`` to the one of ``+tip_m``, held 0.1 s each."""
    if kind == "free_decay":
        return bending_decay_motion(config, tip_m=tip_m, fin=fin)
    seg, _ = _segments(config)
    station = float(seg.edges[-1])
    per_newton = float(clamped_panel(seg).tip_deflection(static_shape(seg, 1.0, station)))
    return bending_load_motion(config, np.linspace(-1.0, 1.0, 7) * tip_m / per_newton, fin=fin)


def _outline_px(seg: Segments, beta: np.ndarray, root: np.ndarray, scale: float,
                half: float) -> list[np.ndarray]:
    """The quadrilaterals (px) of the segments bent by ``beta`` (rad), root at ``root``."""
    phi = np.concatenate([[0.0], np.cumsum(beta)])
    quads, node = [], root.astype(np.float64)
    for j, h in enumerate(np.diff(seg.edges) * scale):
        along = np.array([math.cos(phi[j]), -math.sin(phi[j])])  # image rows down
        across = np.array([math.sin(phi[j]), math.cos(phi[j])]) * half
        end = node + along * h
        quads.append(np.array([node + across, end + across, end - across, node - across]))
        node = end
    return quads


def render_bending(motion: BendingMotion, video: str | Path, *,
                   camera: BendingCamera = BendingCamera(), seed: int = 0,
                   record: Mapping[str, Any] | None = None) -> Path:
    """Film ``motion`` from the side into ``video`` (MP4); write ``VIDEO_truth.csv`` and the
    tracker's sidecar ``VIDEO.toml``; returns the sidecar's path. A free decay whose first
    frequency has fewer than 4 frames a cycle (it would alias) is refused (ValueError)."""
    f1 = motion.truth["first_frequency_hz"]
    if motion.kind == "free_decay" and not camera.fps >= 4 * f1:
        raise ValueError(f"{video}: a decay at the panel's first frequency {f1:.4g} Hz needs "
                         f"at least {4 * f1:.4g} frames/s (4 a cycle); the camera films "
                         f"{camera.fps:g}")
    cv = cv2()
    video = Path(video)
    rng = np.random.default_rng(seed)
    cv.setRNGSeed(seed)
    check_frames(motion.duration_s * camera.fps, camera.width, camera.height, str(video))
    n = int(math.floor(motion.duration_s * camera.fps + 1e-9))
    t = np.arange(n) / camera.fps
    s = SUPERSAMPLE
    w, h = camera.width, camera.height
    seg, scale = motion.seg, camera.px_per_m
    light = lighting_map(w, h, camera.lighting)
    big = np.empty((h * s, w * s, 3), dtype=np.float32)
    big[:] = (215.0, 212.0, 205.0)
    root = np.asarray(camera.root_px, dtype=np.float64)
    px, py = root
    clamp = np.array([[px - 40, py - 12], [px, py - 12], [px, py + 12], [px - 40, py + 12]])
    cv.fillPoly(big, [np.round(((clamp + 0.5) * s - 0.5) * 16).astype(np.int32)],
                (90.0, 95.0, 100.0), lineType=cv.LINE_AA, shift=4)
    base = cv.resize(big, (w, h), interpolation=cv.INTER_AREA) * light
    dark = np.asarray((40.0, 45.0, 55.0), dtype=np.float32) * light
    half = 0.5 * motion.thickness * scale
    offsets = (np.arange(camera.subsamples) + 0.5) / camera.subsamples - 0.5
    longest = float(seg.edges[-1])
    tip_m = round(longest - (camera.band_px + 2.0) / scale, 7)
    mid_m = round(0.5 * longest, 7)
    panel = clamped_panel(seg)
    gain = 1.0 + camera.flicker * rng.standard_normal(n)
    writer = video_writer(video, camera.fps, (w, h))
    try:
        for k in range(n):
            quads = [q for b in motion.beta(t[k] + offsets * camera.exposure_s)
                     for q in _outline_px(seg, b, root, scale, half)]
            allpts = np.concatenate(quads)
            u0, v0 = np.maximum(np.floor(allpts.min(axis=0)).astype(int) - 2, 0)
            u1, v1 = np.minimum(np.ceil(allpts.max(axis=0)).astype(int) + 3, (w, h))
            cover = np.zeros((v1 - v0, u1 - u0), dtype=np.float32)
            for j in range(camera.subsamples):
                mask = np.zeros(((v1 - v0) * s, (u1 - u0) * s), dtype=np.uint8)
                for q in quads[j * seg.n:(j + 1) * seg.n]:
                    local = ((q - (u0, v0) + 0.5) * s - 0.5) * 16
                    cv.fillPoly(mask, [np.round(local).astype(np.int32)], 255,
                                lineType=cv.LINE_AA, shift=4)
                cover += cv.resize(mask, (u1 - u0, v1 - v0), interpolation=cv.INTER_AREA)
            cover = (cover / (255.0 * camera.subsamples))[..., None]
            frame = base.copy()
            frame[v0:v1, u0:u1] = base[v0:v1, u0:u1] * (1.0 - cover) + dark[v0:v1, u0:u1] * cover
            frame *= np.float32(gain[k])
            writer.write(noisy_frame(frame, camera.noise_dn))
    finally:
        writer.release()
    beta = motion.beta(t)
    tip, mid = panel.point_deflection(beta, tip_m), panel.point_deflection(beta, mid_m)
    truth = video.with_name(video.stem + "_truth.csv")
    write_text_atomic(truth, "frame,t,tip_mm,mid_mm\n" + "".join(
        f"{k},{t[k]:.6f},{1e3 * tip[k]:.6f},{1e3 * mid[k]:.6f}\n" for k in range(n)))
    pixel = root + rng.normal(0.0, camera.click_noise_px, 2)
    doc: dict[str, Any] = {
        "notes": f"synthetic bench video of a bending panel (seed {seed}); truth in "
                 f"{truth.name}",
        "kind": motion.kind,
        "panel": {"pivot_px": np.round(pixel, 2).tolist(), "polarity": "dark"},
        "bending": {"px_per_m": scale, "tip_m": tip_m, "mid_m": mid_m,
                    "band_px": camera.band_px, "reach_px": camera.reach_px},
        "truth": dict(motion.truth),
    }
    extra = {k: dict(v) for k, v in motion.sidecar.items()}
    if "load" in extra:
        extra["load"]["frames"] = extra["load"].pop("frames_at")(camera.fps)
    doc.update(extra)
    doc.update({k: dict(v) for k, v in (record or {}).items()})
    sidecar_path = video.with_suffix(".toml")
    write_text_atomic(sidecar_path, toml.dumps(doc))
    return sidecar_path
