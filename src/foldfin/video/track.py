"""``foldfin track``: the robot's pose in every frame of an overhead video, written as the
camera record that ``foldfin identify`` reads.

With ``[homography] refine`` the sidecar's known points are first refined on the median of
the video's first frames (:func:`~foldfin.video.homography.refine_points`). For each frame:
the markers (:mod:`foldfin.video.markers`), searched first in a window around
where the robot was in the previous frame and in the whole frame when one is missing, give the
body's position and heading through the homography (:mod:`foldfin.video.homography`); for an
unmarked robot (``[blob]``) background subtraction gives its silhouette (the background:
:func:`~foldfin.video.source.empty_scene`), whose centroid and long axis in tank metres give
the position and the heading (the axis's direction from the motion: the robot swims forward;
the body origin is the centroid less the silhouette's centroid in the body frame, ``[blob]
offset_m``). Its fins, flapping beside the hull, move the centroid within a stroke: the
fallback is a few times less precise than the markers. A frame where the robot is not found is
a gap: NaN in the record, quality 0, never interpolated here (the record's ``max_gap_samples``
lets the loader interpolate short ones, default 2 frames). The LED (:mod:`foldfin.video.led`)
gives the drive start to a fraction of a frame, written as the record's time zero (``[time]
align = "offset"``, ``offset_s``). Without one (the LED never seen on, or its onset's contrast
under :data:`~foldfin.video.led.RELIABLE_CONTRAST`) the record is still written, with ``align =
"offset"`` and no ``offset_s`` and no ``led`` column, and :attr:`Track.time_zero_missing` says
why in one line: ``foldfin identify`` refuses such a record until ``[time] offset_s`` is given.

The frame loop is :func:`~foldfin.video.source.scan`; the markers and the silhouette are
measured by a :class:`~foldfin.video.source.Tracker` each, and the poses turned into the
record's series after the loop.

Velocities: a Savitzky-Golay filter (a least-squares polynomial of ``order`` over a sliding
window of ``window_s``, differentiated; :func:`~foldfin.metrics.signals.savgol_derivative`)
over each run of frames without a gap that is at least a window long; NaN elsewhere. The
record's ``X``, ``Y`` and ``heading`` are the per-frame measurements, unsmoothed: the
identification applies its own estimators to them.

The record (``<experiment>_camera.csv`` + ``.toml``): ``frame`` (unit ``frame`` at the video's
rate), ``X``, ``Y`` (m, in the frame of the known points), ``heading`` (deg, counter-clockwise,
unwrapped), ``led`` (1 from the frame whose exposure the LED lit), and, listed in ``ignore``
(identify reads them not): ``quality`` (markers: the fraction of the markers seen; blob: the
silhouette's area against its median, at most 1; 0 at a gap), ``vx``, ``vy`` (m/s),
``yaw_rate`` (deg/s). Frames before the first and after the last one tracked are left out.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from itertools import islice
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.identification.record_format import write_record
from foldfin.metrics.signals import savgol_derivative, savgol_window
from foldfin.video.homography import Homography, fit_homography, refine_points
from foldfin.video.led import RELIABLE_CONTRAST, LedOnset, LedSearch, led_onset, motion_not_led
from foldfin.video.markers import Pose, detect_markers, make_detector, rigid_pose
from foldfin.video.opencv import cv2
from foldfin.video.source import VideoError, VideoInfo, empty_scene, frames, open_video, scan
from foldfin.video.spec import BlobSpec, TrackSpec

__all__ = ["Track", "TrackError", "homography_of", "reference_frame", "track_video",
           "write_camera_record"]

class TrackError(ValueError):
    """The robot or the LED cannot be tracked in a video; one line naming the file."""


@dataclass(frozen=True)
class Track:
    """The pose of the robot in every frame of a video, and the LED's onset."""

    status: str
    """``success`` (every frame tracked) or ``gaps`` (some frames are gaps)."""
    method: str
    """``markers`` or ``blob``."""
    fps: float
    frame: np.ndarray
    x: np.ndarray
    """Body position, tank m (NaN at a gap)."""
    y: np.ndarray
    heading: np.ndarray
    """rad, counter-clockwise from the tank's x axis, unwrapped (NaN at a gap)."""
    quality: np.ndarray
    """0 at a gap, up to 1 (see the module's docstring)."""
    vx: np.ndarray
    """Savitzky-Golay velocity, m/s (NaN where no full window of frames)."""
    vy: np.ndarray
    yaw_rate: np.ndarray
    """rad/s."""
    led: np.ndarray
    """LED level per frame (sum of its channel over its region), from frame ``led_first``."""
    led_first: int
    """The frame of ``led[0]`` (the LED found by itself: the frames kept from before)."""
    led_region: tuple[int, int, int, int] | None
    onset: LedOnset | None
    """The LED's onset (None: given as ``[led] offset_s``, or never seen)."""
    offset_s: float | None
    """The drive start on the video's clock, s: the record's time zero (None: missing, see
    :attr:`time_zero_missing`)."""
    exposure_s: float
    """Shutter time taken for the LED, s."""
    homography: Homography
    elapsed_s: float
    """Wall time of the tracking pass, s."""
    time_zero_missing: str | None = None
    """Why the record has no time zero, one line (None: it has one)."""

    @property
    def gaps(self) -> int:
        """Frames where the robot was not found."""
        return int(np.count_nonzero(self.quality == 0))

    @property
    def frames_per_second(self) -> float:
        """Frames tracked per second of wall time."""
        return self.frame.size / self.elapsed_s if self.elapsed_s > 0 else math.inf


_REFERENCE_FRAMES = 9
"""The known points are refined on the per-pixel median of the video's first frames: the
tank's rim does not move, and the median of 9 divides the sensor noise by about 2.5."""


def reference_frame(info: VideoInfo, count: int = _REFERENCE_FRAMES) -> np.ndarray:
    """Grey ``uint8`` per-pixel median of the first ``count`` frames of the video."""
    cv = cv2()
    picked = [cv.cvtColor(f, cv.COLOR_BGR2GRAY) for f in islice(frames(info), count)]
    if not picked:
        raise VideoError(f"{info.path}: cannot be read as a video (no frame decodes)")
    return np.median(np.stack(picked), axis=0).round().astype(np.uint8)


def homography_of(spec: TrackSpec, info: VideoInfo | None = None) -> Homography:
    """The sidecar's homography (its residual reported by :class:`Homography`); with
    ``[homography] refine`` its known points first refined on ``info``'s first frames
    (:func:`~foldfin.video.homography.refine_points`; ``moved_px`` says by how much)."""
    where = f"{spec.path}: tank"
    points = np.asarray(spec.points_px, dtype=np.float64)
    moved = None
    if spec.refine and info is not None:
        refined = refine_points(reference_frame(info), points, spec.points_m,
                                window_px=spec.refine_window_px, where=where)
        points, moved = refined.points_px, refined.moved_px
    fitted = fit_homography(points, spec.points_m, camera_matrix=spec.camera_matrix,
                            distortion=spec.distortion, where=where)
    return fitted if moved is None else dataclasses.replace(fitted, moved_px=moved)


def _crop(shape: tuple[int, ...], centre: np.ndarray, half: int) -> tuple[int, int, int, int]:
    h, w = shape[:2]
    u, v = int(centre[0]), int(centre[1])
    return max(0, u - half), max(0, v - half), min(w, u + half), min(h, v + half)


class _MarkerTracker:
    def __init__(self, spec: TrackSpec, homography: Homography) -> None:
        self.layout = spec.markers
        self.homography = homography
        self.detector = make_detector(self.layout)
        self.last: np.ndarray | None = None  # image position of the markers last frame
        reach = max(math.hypot(*o) for o in self.layout.offsets_m) + self.layout.size_m
        corners = homography.to_image([[min(p[0] for p in spec.points_m),
                                        min(p[1] for p in spec.points_m)],
                                       [max(p[0] for p in spec.points_m),
                                        max(p[1] for p in spec.points_m)]])
        scale = max(homography.scale_px_per_m(c) for c in corners)  # the nearest corner's
        self.half = int(2.0 * reach * scale) + 16  # the search window's half side, px
        self.body = int(reach * scale) + 16  # half side of the window around the robot, px
        self.found: dict[int, np.ndarray] = {}
        self.window: tuple[int, int, int, int] | None = None
        """Where the robot is in the last frame, px ``(u0, v0, u1, v1)`` (None: not found)."""

    def __call__(self, grey: np.ndarray) -> tuple[Pose | None, float]:
        ids = self.layout.ids
        self.window = None
        found: dict[int, np.ndarray] = {}
        if self.last is not None:
            u0, v0, u1, v1 = _crop(grey.shape, self.last, self.half)
            found = detect_markers(self.detector, grey[v0:v1, u0:u1], ids, (u0, v0))
        if len(found) < len(ids):
            everywhere = detect_markers(self.detector, grey, ids)
            if len(everywhere) > len(found):
                found = everywhere
        self.found = found
        pose = rigid_pose(self.layout, found, self.homography)
        if pose is None:
            return None, 0.0
        self.last = np.mean(np.concatenate(list(found.values())), axis=0)
        self.window = _crop(grey.shape, self.last, self.body)
        return pose, pose.seen / len(ids)


class _BlobTracker:
    """The robot as the dark (or bright) component nearest where it was, kept to the robot's
    own size and shape: its silhouette's area in the tank (m^2, each pixel weighed by the
    homography's local scale, so it holds over the whole tank) and its elongation (the ratio
    of its axes' spreads) are those of its first :attr:`REST_MAX` frames, where it rests until
    the drive starts (the median of those no neighbour swells, :meth:`_reference`). A
    component larger than :attr:`AREA` times that area or more elongated than :attr:`SHAPE`
    times that ratio has something touching it (a fish, a
    hand): it is eroded until it splits, and its pixels nearer the core nearest the robot's
    last place than the others' are the robot's if they have its size (:attr:`AREA` under
    the rest's, :attr:`PART_AREA` over the last frame's) and shape (:attr:`PART_SHAPE` less
    elongated at most); else the frame has no pose (a gap) rather than the neighbour merged
    in."""

    REST = 5
    """Frames after which the robot's area and elongation gate the silhouettes."""
    REST_MAX = 15
    """Frames whose silhouettes set the robot's area and elongation (:meth:`_reference`),
    each gated by those before it from the :attr:`REST` th on: a neighbour touching the robot
    in some of the first frames does not set them."""
    REST_SPREAD = 1.05
    """Factor on the smallest of those silhouettes within which the others are the robot
    alone: at rest its area varies by the sensor's noise (1 %); a neighbour touching it adds
    20 % or more, the fins' first beats after the drive starts up to 17 %."""
    FOREGROUND = 0.05
    """Largest median fraction of a frame that differs from the empty tank: the robot covers
    0.25 % of the render's frame, a tank with fish and a hand 0.4 %; a scene that moves
    everywhere (a real street behind the robot) 13 %, where the empty tank is no background
    and the silhouette is the scene's."""
    AREA = 1.2
    """Factor on the robot's area beyond which a neighbour touches it: the fins' beat
    swells the silhouette by up to 17 % from its rest (``benchmarks/bench_track.py``'s
    turn); a fish 0.12 m long along its side adds about 40 %."""
    SHAPE = 1.3
    """Factor on the robot's elongation beyond which a neighbour touches it: the fins' beat
    makes it less elongated than at rest, never more by 5 %; a fish end to end with it
    makes it more."""
    PART_AREA = 1.05
    """Factor on the last accepted silhouette's area beyond which a part split off a
    component still holds a piece of the neighbour (the robot's own area changes by up to
    13 % a frame at 30 fps; erosion splits off a fin before a fish's broad contact, so a
    part that large is the hull with the fish)."""
    PART_SHAPE = 2.5
    """Factor under the robot's elongation below which a part split off a component is not
    the robot alone (its spread fins make it up to 2.2 times less elongated than at rest;
    a part with a fish's side more)."""
    ERODE = 8
    """Most erosions (3 x 3) tried to split a component, px."""

    def __init__(self, blob: BlobSpec, homography: Homography, background: np.ndarray) -> None:
        self.blob = blob
        self.homography = homography
        self.background = background.astype(np.int16)
        self.last: np.ndarray | None = None
        self.areas: list[float] = []
        self.found: dict[int, np.ndarray] = {}
        self.window: tuple[int, int, int, int] | None = None
        """Where the robot is in the last frame, px ``(u0, v0, u1, v1)`` (None: not found)."""
        self.rest: list[tuple[float, float]] = []
        """Area (m^2) and elongation of the first frames' silhouettes."""
        self.previous = math.inf
        """Area of the last silhouette taken for the robot, m^2."""
        self.foreground: list[float] = []
        """Fraction of each frame that differs from the empty tank by the threshold."""

    def _measure(self, us: np.ndarray, vs: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, float, float]:
        """Centre (m), long axis, area (m^2) and elongation of the pixels ``us, vs``."""
        world = self.homography.to_tank(np.column_stack([us, vs]))
        centre = world.mean(axis=0)
        cov = np.cov((world - centre).T)
        evals, evecs = np.linalg.eigh(cov)
        axis = evecs[:, int(np.argmax(evals))]
        scale = self.homography.scale_px_per_m((float(us.mean()), float(vs.mean())))
        elongation = math.sqrt(max(float(evals.max()), 0.0) / max(float(evals.min()), 1e-18))
        return centre, axis, us.size / scale ** 2, elongation

    def _reference(self) -> tuple[float, float]:
        """The robot's area (m^2) and elongation alone: the median of the first frames'
        silhouettes no larger than :attr:`REST_SPREAD` times the smallest of them (a
        neighbour merged in only adds to the robot's area, so the smallest is the robot's)."""
        rest = np.array(self.rest)
        alone = rest[rest[:, 0] <= self.REST_SPREAD * rest[:, 0].min()]
        area0, shape0 = np.median(alone, axis=0)
        return float(area0), float(shape0)

    def _fits(self, area: float, elongation: float, part: bool = False) -> bool:
        """Whether a component (``part``: a part split off one) may be the robot alone."""
        if len(self.rest) < self.REST:
            return True
        area0, shape0 = self._reference()
        if part and not (area0 / self.AREA <= area <= self.PART_AREA * self.previous
                         and elongation >= shape0 / self.PART_SHAPE):
            return False
        return area <= area0 * self.AREA and elongation <= shape0 * self.SHAPE

    def _split(self, component: np.ndarray, near: np.ndarray) -> np.ndarray | None:
        """The part of ``component`` (a mask) nearest ``near`` (px) once eroded apart: its
        pixels nearer that part's core than the others', or None when it does not split."""
        cv = cv2()
        kernel = np.ones((3, 3), np.uint8)
        eroded = component
        for _ in range(self.ERODE):
            eroded = cv.erode(eroded, kernel)
            n, labels, stats, centroids = cv.connectedComponentsWithStats(eroded, connectivity=8)
            parts = [i for i in range(1, n) if stats[i, cv.CC_STAT_AREA] >= 4]
            if not parts:
                return None
            if len(parts) > 1:
                best = min(parts, key=lambda i: float(np.linalg.norm(centroids[i] - near)))
                core = (labels == best).astype(np.uint8)
                rest = ((labels > 0) & (labels != best)).astype(np.uint8)
                to_core = cv.distanceTransform(1 - core, cv.DIST_L2, 3)
                to_rest = cv.distanceTransform(1 - rest, cv.DIST_L2, 3)
                return component & (to_core <= to_rest).astype(np.uint8)
        return None

    def __call__(self, grey: np.ndarray) -> tuple[Pose | None, float]:
        cv = cv2()
        self.window = None
        diff = grey.astype(np.int16) - self.background
        if self.blob.polarity == "dark":
            diff = -diff
        mask = (diff > self.blob.threshold_dn).astype(np.uint8)
        mask = cv.morphologyEx(mask, cv.MORPH_OPEN, np.ones((2, 2), np.uint8))
        self.foreground.append(float(np.count_nonzero(mask)) / mask.size)
        n, labels, stats, centroids = cv.connectedComponentsWithStats(mask, connectivity=8)
        if n <= 1:
            return None, 0.0
        areas = stats[1:, cv.CC_STAT_AREA].astype(np.float64)
        candidates = np.flatnonzero(areas >= self.blob.min_area_px) + 1
        if candidates.size == 0:
            return None, 0.0
        if self.last is not None:
            dist = np.linalg.norm(centroids[candidates] - self.last, axis=1)
            best = int(candidates[np.argmin(dist - 0.05 * np.sqrt(areas[candidates - 1]))])
        else:
            best = int(candidates[np.argmax(areas[candidates - 1])])
        x, y, w, h = stats[best, :4]
        vs, us = np.nonzero(labels[y:y + h, x:x + w] == best)
        centre, axis, area_m2, elongation = self._measure(us + x, vs + y)
        if not self._fits(area_m2, elongation):
            near = centroids[best] if self.last is None else self.last
            part = self._split((labels[y:y + h, x:x + w] == best).astype(np.uint8),
                               near - np.array([x, y]))
            if part is None:
                return None, 0.0
            vs, us = np.nonzero(part)
            centre, axis, area_m2, elongation = self._measure(us + x, vs + y)
            if not self._fits(area_m2, elongation, part=True):
                return None, 0.0
            self.last = np.array([x + float(us.mean()), y + float(vs.mean())])
            w, h = int(np.ptp(us)) + 1, int(np.ptp(vs)) + 1
            area = float(us.size)
        else:
            self.last = centroids[best]
            area = float(areas[best - 1])
        if len(self.rest) < self.REST_MAX:
            self.rest.append((area_m2, elongation))
        self.previous = area_m2
        self.window = _crop(grey.shape, self.last, int(max(w, h)) + 8)
        self.areas.append(area)
        median = float(np.median(self.areas))
        quality = min(area / median, median / area) if median > 0 else 1.0
        return Pose(float(centre[0]), float(centre[1]), math.atan2(axis[1], axis[0]), 0.0, 1
                    ), quality


def _empty_tank(spec: TrackSpec, info: VideoInfo) -> np.ndarray:
    """The grey image of the empty tank: ``[blob] background``, or from the video."""
    path = spec.blob.background
    if path is None:
        return empty_scene(info, spec.blob.polarity)
    cv = cv2()
    image = cv.imread(str(path), cv.IMREAD_GRAYSCALE) if Path(path).is_file() else None
    if image is None:
        raise TrackError(f"{spec.path}: blob.background: {path} cannot be read as an image")
    if image.shape != (info.height, info.width):
        raise TrackError(f"{spec.path}: blob.background: {path} is {image.shape[1]} x "
                         f"{image.shape[0]}, the video {info.width} x {info.height}")
    return image


def _orient(heading: np.ndarray, vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    """Axis angles (mod pi) made continuous and turned to point where the robot swims."""
    good = np.isfinite(heading)
    out = np.full(heading.shape, np.nan)
    if not good.any():
        return out
    out[good] = np.unwrap(2.0 * heading[good]) / 2.0
    speed = np.hypot(vx, vy)
    moving = good & np.isfinite(speed) & (speed > 0.5 * np.nanmax(speed, initial=0.0))
    if moving.any():
        along = np.cos(out[moving]) * vx[moving] + np.sin(out[moving]) * vy[moving]
        if float(np.sum(along)) < 0:
            out += math.pi
    return out


def _tracker(spec: TrackSpec, homography: Homography, info: VideoInfo
             ) -> _MarkerTracker | _BlobTracker:
    if spec.markers is not None:
        return _MarkerTracker(spec, homography)
    return _BlobTracker(spec.blob, homography, _empty_tank(spec, info))


def _led_search(spec: TrackSpec, info: VideoInfo) -> LedSearch | None:
    """The LED's search (None: ``[led] offset_s`` given and no region to read levels in)."""
    led = spec.led
    region = led.region_px
    if region is not None and (region[2] > info.width or region[3] > info.height):
        raise TrackError(f"{spec.path}: led.region_px: {list(region)} reaches outside the "
                         f"{info.width} x {info.height} frame")
    if led.offset_s is not None and region is None:
        return None
    return LedSearch(led.colour, region, info)


def _velocity(values: np.ndarray, fps: float, spec: TrackSpec) -> np.ndarray:
    """Savitzky-Golay derivative per s (see the module's docstring)."""
    return savgol_derivative(values, 1.0 / fps, savgol_window(spec.window_s, fps, spec.order),
                             spec.order)


@dataclass(frozen=True)
class _Series:
    """The record's series, one value per frame (units as :class:`Track`'s)."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    quality: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    yaw_rate: np.ndarray


def _post_process(rows: list[tuple[Pose | None, float]], spec: TrackSpec, info: VideoInfo
                  ) -> _Series:
    """The per-frame poses as the record's series: gaps NaN, the heading unwrapped (an
    unmarked robot's axis turned the way it swims, its origin moved off the centroid), and the
    velocities."""
    x, y, heading, quality = np.array([
        (math.nan, math.nan, math.nan, 0.0) if pose is None
        else (pose.x, pose.y, pose.heading, score) for pose, score in rows]).T
    if not np.isfinite(x).any():
        what = (f"marker(s) {', '.join(str(i) for i in spec.markers.ids)} of "
                f"{spec.markers.dictionary}" if spec.markers is not None else "the robot")
        hint = ("check [markers] dictionary and ids, or use [blob] for an unmarked robot"
                if spec.markers is not None else "check [blob] polarity and threshold_dn")
        raise TrackError(f"{info.path}: {what} never found in {len(rows)} frames; {hint}")
    fps = info.fps
    vx = _velocity(x, fps, spec)
    vy = _velocity(y, fps, spec)
    if spec.markers is None:
        heading = _orient(heading, vx, vy)
        dx, dy = spec.blob.offset_m
        c, s = np.cos(heading), np.sin(heading)
        x, y = x - (c * dx - s * dy), y - (s * dx + c * dy)
        vx = _velocity(x, fps, spec)
        vy = _velocity(y, fps, spec)
    else:
        good = np.isfinite(heading)
        heading = heading.copy()
        heading[good] = np.unwrap(heading[good])
    return _Series(x, y, heading, quality, vx, vy, _velocity(heading, fps, spec))


def _time_zero(spec: TrackSpec, search: LedSearch | None, info: VideoInfo
               ) -> tuple[LedOnset | None, float | None, float, str | None]:
    """The LED's onset (None: ``[led] offset_s`` given, or never seen), the drive start on
    the video's clock (s; None: missing), the shutter time taken (s) and, when the drive start
    is missing, why (one line)."""
    led = spec.led
    fps = info.fps
    exposure = min(led.exposure_s or 1.0 / fps, 1.0 / fps)
    if led.offset_s is not None:
        return None, float(led.offset_s), exposure, None
    assert search is not None  # no offset_s: _led_search always searches
    onset = led_onset(search.steady_levels(), fps, exposure, search.first)
    fix = "give [led] region_px around the LED, or [led] offset_s (the drive start on the " \
          "video's clock, s)"
    where = (f"in led.region_px {list(led.region_px)}" if led.region_px
             else "on the robot or anywhere in the frame")
    if onset is None:
        return None, None, exposure, (f"{info.path}: time zero missing: the {led.colour} LED "
                                      f"never switches on {where}; {fix}")
    colourless = (None if led.colour == "white" else
                  motion_not_led(onset, search.levels, search.tints, search.first))
    if colourless is not None:
        return onset, None, exposure, (f"{info.path}: time zero missing: {where}, "
                                       f"{colourless}; {fix}")
    if onset.contrast < RELIABLE_CONTRAST:
        return onset, None, exposure, (
            f"{info.path}: time zero missing: the {led.colour} LED's onset at frame "
            f"{onset.frame} {where} has contrast {onset.contrast:.1f}, under the "
            f"{RELIABLE_CONTRAST:g} an onset needs to be reliable; {fix}")
    return onset, onset.time_s, exposure, None


def track_video(video: str | Path, spec: TrackSpec, *,
                on_frame: Callable[[int, int], Any] | None = None,
                keep: Callable[[int, np.ndarray, Pose | None, dict], Any] | None = None
                ) -> Track:
    """Track the robot and the LED through ``video`` as ``spec`` (its sidecar) says.

    ``on_frame(done, total)`` is called after every frame (a progress bar); ``keep(k, frame,
    pose, markers)`` too (the preview picks its frames there). Raises :class:`VideoError`
    (unreadable video), :class:`~foldfin.video.homography.HomographyError` (points that give
    none) and :class:`TrackError` (the robot never found); a missing time zero is no error
    (:attr:`Track.time_zero_missing`).
    """
    info = open_video(video)
    homography = homography_of(spec, info)
    search = _led_search(spec, info)
    tracker = _tracker(spec, homography, info)

    def each(k: int, frame: np.ndarray, pose: Pose | None) -> None:
        if search is not None:
            search.feed(k, frame, tracker.window)
        if keep is not None:
            keep(k, frame, pose, tracker.found)

    start = time.perf_counter()
    rows = scan(info, tracker, on_frame=on_frame, keep=each)
    if isinstance(tracker, _BlobTracker) and tracker.foreground:
        moving = float(np.median(tracker.foreground))
        if moving > tracker.FOREGROUND:
            raise TrackError(
                f"{info.path}: {100 * moving:.0f} % of a typical frame differs from the empty "
                f"tank by blob.threshold_dn (the robot covers well under "
                f"{100 * tracker.FOREGROUND:g} %): the scene moves or the empty tank is not "
                f"this camera's; give [blob] background, raise threshold_dn, or use [markers]")
    if search is not None:
        search.finish()
    elapsed = time.perf_counter() - start
    series = _post_process(rows, spec, info)
    onset, offset, exposure, missing = _time_zero(spec, search, info)
    return Track(
        status="success" if np.all(series.quality > 0) else "gaps",
        method="markers" if spec.markers is not None else "blob", fps=info.fps,
        frame=np.arange(len(rows)), x=series.x, y=series.y, heading=series.heading,
        quality=series.quality, vx=series.vx, vy=series.vy, yaw_rate=series.yaw_rate,
        led=np.array([] if search is None else search.levels),
        led_first=0 if search is None else search.first,
        led_region=None if search is None else search.region, onset=onset, offset_s=offset,
        exposure_s=exposure, homography=homography, elapsed_s=elapsed,
        time_zero_missing=missing)


def write_camera_record(track: Track, spec: TrackSpec, directory: str | Path) -> Path:
    """Write ``track`` as a camera record (``<experiment>_camera`` + sidecar) into
    ``directory``; returns the sidecar's path. Frames before the first and after the last
    tracked one are left out; gaps stay NaN. Without a time zero the sidecar's ``[time]`` has
    ``align = "offset"`` and no ``offset_s``, there is no ``led`` column, and its ``notes``
    say why."""
    rec = spec.record
    experiment = rec.get("experiment", Path(spec.path).stem)
    fmt = rec.get("format", "csv")
    tracked = np.flatnonzero(track.quality > 0)
    a, b = int(tracked[0]), int(tracked[-1]) + 1
    sl = slice(a, b)
    columns = {"frame": track.frame[sl], "X": np.round(track.x[sl], 6),
               "Y": np.round(track.y[sl], 6),
               "heading": np.round(np.degrees(track.heading[sl]), 4)}
    units = {"frame": "frame", "X": "m", "Y": "m", "heading": "deg"}
    timing: dict[str, Any] = {"column": "frame", "unit": "frame", "clock": "camera",
                              "align": "offset"}
    if track.offset_s is not None:
        # on from the first frame whose exposure (centred on k / fps) the LED lit
        led_on = track.frame / track.fps + track.exposure_s / 2 > track.offset_s
        columns["led"] = led_on.astype(np.int64)[sl]
        units["led"] = "1"
        timing["offset_s"] = round(float(track.offset_s), 6)
    columns.update({"quality": np.round(track.quality[sl], 3), "vx": np.round(track.vx[sl], 6),
                    "vy": np.round(track.vy[sl], 6),
                    "yaw_rate": np.round(np.degrees(track.yaw_rate[sl]), 4)})
    how = (f"ArUco {spec.markers.dictionary} markers {list(spec.markers.ids)}"
           if spec.markers is not None else "background subtraction (unmarked robot)")
    sidecar = {
        "experiment": experiment,
        "sensor": rec.get("sensor", f"overhead camera at {track.fps:g} fps, {how} "
                                    f"(foldfin track {Path(spec.path).name})"),
        "sample_rate_hz": float(track.fps),
        "max_gap_samples": int(rec.get("max_gap_samples", 2)),
        "ignore": ["quality", "vx", "vy", "yaw_rate"],
        "time": timing,
        "columns": units,
        "sensor_settings": {"y_axis": "up"},
        "conditions": dict(spec.conditions),
    }
    if track.time_zero_missing is not None:
        sidecar = {"notes": track.time_zero_missing, **sidecar}
    return write_record(directory, f"{experiment}_camera", "camera", columns, sidecar,
                        fmt=fmt)
