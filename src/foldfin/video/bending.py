"""``foldfin track-panel`` on a bending panel: its deflection at the tip and mid-chord in every
frame of a side-view video, written as the free-decay or load-deflection record that
``foldfin bench-table`` fits E t^3 and eta from (:mod:`foldfin.identification.bending`).

The camera looks along the panel's span: the panel is a dark curve from its clamped root
(``pivot_px``, chord station 0) along the image direction ``zero_deg``. Each tracked point
(``[bending] tip_m`` and ``mid_m``, chord stations in m, at ``px_per_m``) is measured in a band
across the chord: the pixels whose coordinate along the chord lies within ``band_px`` of the
station's and across it within ``reach_px``. The band's outer 6 px on each side are its local
background (a line across the band through their two means, so a lighting gradient cancels and
the panel need never leave a pixel, as it does not near its root); each pixel's membership of
the panel is its difference to that background over the panel's contrast (the 99.5th
percentile in the first frame), with a dead band of 15 % at each end; the point's deflection
is the membership-weighted mean of the pixels' coordinates across the chord (counter-clockwise
positive, image rows down), sub-pixel through the anti-aliased edges. Across the band the
panel's centreline is sampled at the station (it is straight to first order over the band), so
the deflection is the panel's normal deflection at that chord station, in m.

A frame where either point's panel mass is below a fifth of its median is a gap (NaN;
quality 0). ``free_decay``: the record holds ``t`` (s, ``frame / fps``), ``tip`` and ``mid``
(mm); ``load_deflection``: one row per held load, the mean deflections over its frames and its
force. The stations are written into the record's conditions (``tip_station_m``,
``mid_station_m``).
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
from foldfin.video.source import VideoInfo, open_video, scan
from foldfin.video.spec import BendingSpec, PanelSpec
from foldfin.video.track import TrackError

__all__ = ["BendingTrack", "track_bending", "write_bending_record"]

_EDGE_PX = 6.0
"""The outer strip of each band, on both sides, that is its local background, px."""


@dataclass(frozen=True)
class BendingTrack:
    """A bending panel's deflections in every frame of a bench video."""

    status: str
    """``success`` or ``gaps``."""
    fps: float
    frame: np.ndarray
    tip: np.ndarray
    """Normal deflection at ``bending.tip_m``, m (NaN at a gap)."""
    mid: np.ndarray
    """Normal deflection at ``bending.mid_m``, m (NaN at a gap)."""
    quality: np.ndarray
    """The smaller of the two points' panel masses against its median, at most 1 (0 at a
    gap)."""
    elapsed_s: float

    @property
    def frames_per_second(self) -> float:
        """Frames tracked per second of wall time."""
        return self.frame.size / self.elapsed_s if self.elapsed_s > 0 else math.inf


class _Band:
    """The pixels of one point's band and what is measured in it."""

    def __init__(self, spec: PanelSpec, bend: BendingSpec, station: float, info: VideoInfo,
                 name: str) -> None:
        px, py = spec.pivot_px
        z = math.radians(spec.zero_deg)
        ca, sa = math.cos(z), math.sin(z)
        along = station * bend.px_per_m
        centre = np.array([px + along * ca, py - along * sa])
        r = math.hypot(bend.band_px, bend.reach_px) + 1
        u0, v0 = int(math.floor(centre[0] - r)), int(math.floor(centre[1] - r))
        u1, v1 = int(math.ceil(centre[0] + r)) + 1, int(math.ceil(centre[1] + r)) + 1
        if u0 < 0 or v0 < 0 or u1 > info.width or v1 > info.height:
            raise TrackError(f"{spec.path}: bending.{name}_m: the band at {station:g} m "
                             f"(centre {np.round(centre, 1).tolist()} px, reach "
                             f"{bend.reach_px:g} px) reaches outside the {info.width} x "
                             f"{info.height} frame")
        uu, vv = np.meshgrid(np.arange(u0, u1) - px, np.arange(v0, v1) - py)
        a = uu * ca - vv * sa  # along the chord, px
        c = -uu * sa - vv * ca  # across it, counter-clockwise (image up at zero_deg = 0)
        inside = (np.abs(a - along) <= bend.band_px) & (np.abs(c) <= bend.reach_px)
        self.box = (slice(v0, v1), slice(u0, u1))
        self.inside = inside
        self.c = c[inside].astype(np.float32)
        edge = bend.reach_px - _EDGE_PX
        self.low, self.high = self.c < -edge, self.c > edge
        self.c_low, self.c_high = float(self.c[self.low].mean()), float(self.c[self.high].mean())
        self.sign = 1.0 if spec.polarity == "dark" else -1.0
        self.contrast: float | None = None

    def __call__(self, grey: np.ndarray) -> tuple[float, float]:
        """The deflection (px, NaN where no panel) and the panel mass (px) in ``grey``."""
        g = grey[self.box][self.inside].astype(np.float32)
        b_low, b_high = float(g[self.low].mean()), float(g[self.high].mean())
        background = b_low + (b_high - b_low) * (self.c - self.c_low) / (self.c_high - self.c_low)
        diff = self.sign * (background - g)
        if self.contrast is None:
            self.contrast = float(np.percentile(diff, 99.5))
        m = np.clip((diff / max(self.contrast, 1.0) - 0.15) / 0.7, 0.0, 1.0)
        mass = float(m.sum())
        if self.contrast < 10 or mass <= 0:  # no contrast in the band: no panel
            return math.nan, 0.0
        return float(np.dot(m, self.c)) / mass, mass


class _BendingTracker:
    """Both points of a frame: ``((tip, mid) px, (tip, mid) masses)``, the smaller mass as
    the score."""

    def __init__(self, spec: PanelSpec, info: VideoInfo) -> None:
        bend = spec.bending
        if bend is None:
            raise TrackError(f"{spec.path}: bending: missing; the video's sidecar names no "
                             "points of a bending panel")
        self.bands = [_Band(spec, bend, bend.tip_m, info, "tip"),
                      _Band(spec, bend, bend.mid_m, info, "mid")]

    def __call__(self, grey: np.ndarray) -> tuple[tuple[tuple[float, ...], tuple[float, ...]],
                                                  float]:
        (tip, m_tip), (mid, m_mid) = (band(grey) for band in self.bands)
        return ((tip, mid), (m_tip, m_mid)), min(m_tip, m_mid)


def track_bending(video: str | Path, spec: PanelSpec, *,
                  on_frame: Callable[[int, int], Any] | None = None) -> BendingTrack:
    """The bending panel's deflections in every frame of ``video``; raises
    :class:`~foldfin.video.source.VideoError` for an unreadable video and
    :class:`~foldfin.video.track.TrackError` where a band reaches outside the frame, the
    panel is never found, or a load's frames lie past the video's end or hold no panel."""
    info = open_video(video)
    tracker = _BendingTracker(spec, info)
    start = time.perf_counter()
    rows = scan(info, tracker, on_frame=on_frame)
    elapsed = time.perf_counter() - start
    px = np.array([m[0] for m, _ in rows], dtype=np.float64)
    mass = np.array([m[1] for m, _ in rows], dtype=np.float64)
    good = np.all(np.isfinite(px) & (mass > 0), axis=1)
    if not good.any():
        raise TrackError(f"{info.path}: the panel is never found in the bands of bending.tip_m "
                         f"and bending.mid_m")
    median = np.median(mass[good], axis=0)
    ratio = np.where(good[:, None], np.minimum(mass / median, median / np.maximum(mass, 1e-12)),
                     0.0)
    quality = ratio.min(axis=1)
    gap = quality < 0.2
    quality = np.where(gap, 0.0, quality)
    metres = np.where(gap[:, None], np.nan, px) / spec.bending.px_per_m
    for k, (a, b) in enumerate(spec.load_frames, 1):
        if b >= metres.shape[0]:
            raise TrackError(f"{spec.path}: load.frames[{k}]: frame {b} is past the video's "
                             f"last frame ({metres.shape[0] - 1})")
        if not np.isfinite(metres[a:b + 1, 0]).any():
            raise TrackError(f"{spec.path}: load.frames[{k}]: the panel is not found in "
                             f"frames {a}-{b}")
    return BendingTrack(status="gaps" if gap.any() else "success", fps=info.fps,
                        frame=np.arange(metres.shape[0]), tip=metres[:, 0], mid=metres[:, 1],
                        quality=quality, elapsed_s=elapsed)


def write_bending_record(track: BendingTrack, spec: PanelSpec, directory: str | Path) -> Path:
    """Write ``track`` as the record of ``spec.kind`` (``<experiment>_<kind>``, or
    ``<experiment>`` where it ends with the kind) into ``directory``; returns the sidecar's
    path."""
    rec = spec.record
    bend = spec.bending
    experiment = rec.get("experiment", Path(spec.path).stem)
    stem = experiment if experiment.endswith(spec.kind) else f"{experiment}_{spec.kind}"
    sensor = rec.get("sensor", f"bench camera at {track.fps:g} fps, panel deflection tracked "
                               f"(foldfin track-panel {Path(spec.path).name})")
    conditions = {**spec.conditions, "tip_station_m": bend.tip_m, "mid_station_m": bend.mid_m}
    if spec.kind == "free_decay":
        tracked = np.flatnonzero(track.quality > 0)
        sl = slice(int(tracked[0]), int(tracked[-1]) + 1)
        columns = {"t": np.round(track.frame[sl] / track.fps, 7),
                   "tip": np.round(track.tip[sl] * 1e3, 6),
                   "mid": np.round(track.mid[sl] * 1e3, 6),
                   "quality": np.round(track.quality[sl], 3)}
        sidecar = {"experiment": experiment, "sensor": sensor,
                   "sample_rate_hz": float(track.fps),
                   "max_gap_samples": int(rec.get("max_gap_samples", 2)),
                   "ignore": ["quality"], "time": {"column": "t", "unit": "s"},
                   "columns": {"t": "s", "tip": "mm", "mid": "mm"}, "conditions": conditions}
    else:
        holds = [slice(a, b + 1) for a, b in spec.load_frames]  # each has a frame (tracked)
        columns = {"tip": np.round([1e3 * float(np.nanmean(track.tip[h])) for h in holds], 6),
                   "mid": np.round([1e3 * float(np.nanmean(track.mid[h])) for h in holds], 6),
                   "force": np.asarray(spec.load_force, dtype=np.float64)}
        sidecar = {"experiment": experiment, "sensor": sensor,
                   "columns": {"tip": "mm", "mid": "mm", "force": spec.load_unit},
                   "conditions": conditions}
    return write_record(directory, stem, spec.kind, columns, sidecar,
                        fmt=rec.get("format", "csv"))
