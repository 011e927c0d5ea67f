"""``foldfin track-panel``: a bench panel's angle in every frame of a side-view video, written
as the free-decay or load-deflection record that ``foldfin bench-table`` reads.

The camera looks along the joint's axis, which it sees as the point ``pivot_px``. In each frame
the pixels of an annulus about the pivot (``radius_px``: inner and outer radius, which must
hold the panel and nothing else that moves) get a membership of the panel between 0 and 1 from
their difference to the empty scene (:func:`~foldfin.video.source.empty_scene`, so an uneven
lighting cancels) over the panel's contrast (the 99.5th percentile of that difference in the
first frame), with a dead band of 15 % at each end so that noise in the background weighs
nothing; the panel's direction is that of the membership-weighted mean of the pixels' positions
relative to the pivot (a ratio: the contrast's scale cancels). Anti-aliased edges carry partial
membership, which makes the angle sub-pixel. The angle is counter-clockwise (image rows down,
so the row axis is flipped) from the image direction ``zero_deg``. The measurement is a
:class:`~foldfin.video.source.Tracker` run by the frame loop
:func:`~foldfin.video.source.scan`; the gaps and the quality follow after the loop.

A frame whose panel mass (the sum of memberships) is below a fifth of the median is a gap
(NaN; quality 0). ``free_decay``: the record holds ``t`` (s, ``frame / fps``) and ``angle``
(deg). ``load_deflection``: one row per held load, the mean angle over its frames
(``[load] frames``) and its force (``[load] force`` in ``[load] unit``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.identification.record_format import write_record
from foldfin.video.source import VideoInfo, empty_scene, open_video, scan
from foldfin.video.spec import PanelSpec
from foldfin.video.track import TrackError

__all__ = ["PanelTrack", "track_panel", "write_panel_record"]


@dataclass(frozen=True)
class PanelTrack:
    """The panel's angle in every frame of a bench video."""

    status: str
    """``success`` or ``gaps``."""
    fps: float
    frame: np.ndarray
    angle: np.ndarray
    """rad, counter-clockwise from ``zero_deg`` (NaN at a gap)."""
    quality: np.ndarray
    """Panel mass against its median, at most 1 (0 at a gap)."""
    elapsed_s: float

    @property
    def frames_per_second(self) -> float:
        """Frames tracked per second of wall time."""
        return self.frame.size / self.elapsed_s if self.elapsed_s > 0 else math.inf


class _PanelTracker:
    """The panel's angle (rad, from ``zero_deg``) and mass (px) in a frame: see the module's
    docstring. The contrast is the first frame's."""

    def __init__(self, spec: PanelSpec, info: VideoInfo) -> None:
        px, py = spec.pivot_px
        if spec.radius_px is None:
            raise TrackError(f"{spec.path}: panel.radius_px: missing; a [bending] sidecar is "
                             "tracked by foldfin.video.bending.track_bending")
        r_in, r_out = spec.radius_px
        u0, v0 = max(0, int(px - r_out) - 1), max(0, int(py - r_out) - 1)
        u1, v1 = min(info.width, int(px + r_out) + 2), min(info.height, int(py + r_out) + 2)
        if u1 <= u0 or v1 <= v0 or not (0 <= px < info.width and 0 <= py < info.height):
            raise TrackError(f"{spec.path}: panel.pivot_px: {list(spec.pivot_px)} lies outside "
                             f"the {info.width} x {info.height} frame")
        uu, vv = np.meshgrid(np.arange(u0, u1) - px, np.arange(v0, v1) - py)
        r = np.hypot(uu, vv)
        self.ring = (r >= r_in) & (r <= r_out)
        self.box = (slice(v0, v1), slice(u0, u1))
        self.du, self.dv = uu[self.ring].astype(np.float32), vv[self.ring].astype(np.float32)
        self.sign = 1.0 if spec.polarity == "dark" else -1.0
        self.empty = empty_scene(info, spec.polarity)[self.box][self.ring].astype(np.float32)
        self.zero = math.radians(spec.zero_deg)
        self.contrast: float | None = None

    def __call__(self, grey: np.ndarray) -> tuple[float | None, float]:
        diff = self.sign * (self.empty - grey[self.box][self.ring].astype(np.float32))
        if self.contrast is None:
            self.contrast = float(np.percentile(diff, 99.5))
        m = np.clip((diff / max(self.contrast, 1.0) - 0.15) / 0.7, 0.0, 1.0)
        mass = float(m.sum())
        if self.contrast < 10 or mass <= 0:  # no contrast in the annulus: no panel
            return None, 0.0
        mu, mv = float(np.dot(m, self.du)), float(np.dot(m, self.dv))
        return math.atan2(-mv, mu) - self.zero, mass


def _post_process(rows: list[tuple[float | None, float]], spec: PanelSpec, info: VideoInfo
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The per-frame angles and masses as the record's angle (rad, unwrapped; NaN at a gap)
    and quality; the loads' frames checked."""
    angle, mass = np.array([(math.nan, 0.0) if a is None else (a, m) for a, m in rows]).T
    good = np.isfinite(angle)
    if not good.any():
        raise TrackError(f"{info.path}: the panel is never found in panel.radius_px "
                         f"{list(spec.radius_px)} about panel.pivot_px {list(spec.pivot_px)}")
    median = float(np.median(mass[good]))
    quality = np.where(good, np.minimum(mass / median, median / np.maximum(mass, 1e-12)), 0.0)
    gap = quality < 0.2
    angle = np.where(gap, np.nan, angle)
    quality = np.where(gap, 0.0, quality)
    angle[~gap] = np.unwrap(angle[~gap])
    for k, (a, b) in enumerate(spec.load_frames, 1):
        if b >= angle.size:
            raise TrackError(f"{spec.path}: load.frames[{k}]: frame {b} is past the video's "
                             f"last frame ({angle.size - 1})")
        if not np.isfinite(angle[a:b + 1]).any():
            raise TrackError(f"{spec.path}: load.frames[{k}]: the panel is not found in "
                             f"frames {a}-{b}")
    return angle, quality


def track_panel(video: str | Path, spec: PanelSpec, *,
                on_frame: Callable[[int, int], Any] | None = None) -> PanelTrack:
    """The panel's angle in every frame of ``video``; raises
    :class:`~foldfin.video.source.VideoError` for an unreadable video and
    :class:`~foldfin.video.track.TrackError` when the panel is never found, or a load's
    frames lie past the video's end or hold no panel."""
    info = open_video(video)
    tracker = _PanelTracker(spec, info)
    start = time.perf_counter()
    rows = scan(info, tracker, on_frame=on_frame)
    elapsed = time.perf_counter() - start
    angle, quality = _post_process(rows, spec, info)
    return PanelTrack(status="gaps" if np.any(quality == 0) else "success", fps=info.fps,
                      frame=np.arange(angle.size), angle=angle, quality=quality,
                      elapsed_s=elapsed)


def write_panel_record(track: PanelTrack, spec: PanelSpec, directory: str | Path) -> Path:
    """Write ``track`` as the record of ``spec.kind`` (``<experiment>_<kind>``, or
    ``<experiment>`` where it ends with the kind) into
    ``directory``; returns the sidecar's path."""
    rec = spec.record
    experiment = rec.get("experiment", Path(spec.path).stem)
    stem = experiment if experiment.endswith(spec.kind) else f"{experiment}_{spec.kind}"
    fmt = rec.get("format", "csv")
    sensor = rec.get("sensor", f"bench camera at {track.fps:g} fps, panel angle tracked "
                               f"(foldfin track-panel {Path(spec.path).name})")
    conditions = dict(spec.conditions)
    if spec.kind == "free_decay":
        tracked = np.flatnonzero(track.quality > 0)
        sl = slice(int(tracked[0]), int(tracked[-1]) + 1)
        columns = {"t": np.round(track.frame[sl] / track.fps, 7),
                   "angle": np.round(np.degrees(track.angle[sl]), 5),
                   "quality": np.round(track.quality[sl], 3)}
        sidecar = {"experiment": experiment, "sensor": sensor,
                   "sample_rate_hz": float(track.fps),
                   "max_gap_samples": int(rec.get("max_gap_samples", 2)),
                   "ignore": ["quality"], "time": {"column": "t", "unit": "s"},
                   "columns": {"t": "s", "angle": "deg"}, "conditions": conditions}
    else:
        angles = [math.degrees(float(np.nanmean(track.angle[a:b + 1])))
                  for a, b in spec.load_frames]  # each hold has a frame (track_panel)
        columns = {"angle": np.round(np.array(angles), 5),
                   "force": np.asarray(spec.load_force, dtype=np.float64)}
        sidecar = {"experiment": experiment, "sensor": sensor,
                   "columns": {"angle": "deg", "force": spec.load_unit},
                   "conditions": conditions}
    return write_record(directory, stem, spec.kind, columns, sidecar,
                        fmt=fmt)
