"""ArUco markers on the robot's back: their layout in the body frame, detection, and the pose.

A :class:`MarkerLayout` says which markers ride on the robot, where: each marker's centre
``offset_m`` in the body frame (``x_B`` forward, ``y_B`` left, m), its rotation ``yaw_deg``
about the vertical, and the side length of its black square ``size_m``. A marker of yaw 0 lies
with its image's columns along ``x_B`` and its top edge towards ``+y_B``.

:func:`detect_markers` finds them in a grey image with OpenCV's ``cv2.aruco.ArucoDetector``
(edges refined to sub-pixel); :func:`rigid_pose` maps every detected corner into the tank
through the homography and fits the body's pose to all of them at once (the 2-D Kabsch
solution of a rotation and a translation by least squares), so that two markers a body length
apart fix the heading over their whole separation. Its residual (RMS over the corners, m) is a
quality measure of the frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.video.homography import Homography
from foldfin.video.opencv import cv2

__all__ = ["DICTIONARIES", "DICTIONARY_SIZES", "MarkerLayout", "Pose", "body_corners",
           "detect_markers", "make_detector", "marker_image", "rigid_pose"]

DICTIONARY_SIZES = {"DICT_4X4_50": 50, "DICT_4X4_100": 100, "DICT_5X5_50": 50,
                    "DICT_6X6_50": 50, "DICT_APRILTAG_16h5": 30, "DICT_APRILTAG_36h11": 587}
"""The ArUco dictionaries a sidecar may name (OpenCV's predefined ones) and how many markers
each holds: its ids are 0 to the size less one."""
DICTIONARIES = tuple(DICTIONARY_SIZES)
"""Their names."""


@dataclass(frozen=True)
class MarkerLayout:
    """The markers on the robot's back (body frame: ``x_B`` forward, ``y_B`` left)."""

    ids: tuple[int, ...] = (0, 1)
    """Marker ids of ``dictionary`` (each below its size, :data:`DICTIONARY_SIZES`)."""
    offsets_m: tuple[tuple[float, float], ...] = ((0.065, 0.0), (-0.065, 0.0))
    """Centre of each marker in the body frame, m."""
    yaw_deg: tuple[float, ...] = (0.0, 0.0)
    """Rotation of each marker about the vertical, deg (counter-clockwise from above)."""
    size_m: float = 0.07
    """Side of the black square (the corners OpenCV reports), m."""
    dictionary: str = "DICT_4X4_50"

    def __post_init__(self) -> None:
        if not (len(self.ids) == len(self.offsets_m) == len(self.yaw_deg)) or not self.ids:
            raise ValueError("markers: ids, offsets_m and yaw_deg must have one entry per "
                             "marker")
        if len(set(self.ids)) != len(self.ids):
            raise ValueError(f"markers: ids must differ, got {list(self.ids)}")
        if not self.size_m > 0:
            raise ValueError(f"markers: size_m must be > 0, got {self.size_m}")
        if self.dictionary not in DICTIONARIES:
            raise ValueError(f"markers: unknown dictionary {self.dictionary!r}; known: "
                             f"{', '.join(DICTIONARIES)}")
        size = DICTIONARY_SIZES[self.dictionary]
        beyond = [i for i in self.ids if not 0 <= i < size]
        if beyond:
            raise ValueError(f"markers.ids: {self.dictionary} holds ids 0 to {size - 1}, got "
                             f"{beyond}")


@dataclass(frozen=True)
class Pose:
    """The body's pose in one frame from its markers."""

    x: float
    """Body origin, tank x (m)."""
    y: float
    """Body origin, tank y (m)."""
    heading: float
    """Heading, rad (counter-clockwise from the tank's x axis), in (-pi, pi]."""
    residual_m: float
    """RMS distance of the detected corners from the fitted layout, m."""
    seen: int
    """Markers detected."""


def body_corners(layout: MarkerLayout) -> np.ndarray:
    """``(n_markers, 4, 2)`` corners of each marker in the body frame (m), in OpenCV's order:
    top-left, top-right, bottom-right, bottom-left of the marker image."""
    h = layout.size_m / 2.0
    local = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    out = np.empty((len(layout.ids), 4, 2))
    for k, (offset, yaw) in enumerate(zip(layout.offsets_m, layout.yaw_deg)):
        c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        out[k] = local @ np.array([[c, s], [-s, c]]) + np.asarray(offset)
    return out


def marker_image(layout: MarkerLayout, marker_id: int, side_px: int) -> np.ndarray:
    """The ``side_px`` x ``side_px`` grey image of one marker (its black square edge to
    edge), from OpenCV's dictionary."""
    cv = cv2()
    dictionary = cv.aruco.getPredefinedDictionary(getattr(cv.aruco, layout.dictionary))
    return cv.aruco.generateImageMarker(dictionary, int(marker_id), int(side_px))


def make_detector(layout: MarkerLayout) -> Any:
    """An ``ArucoDetector`` for ``layout``'s dictionary, tuned for small markers (a robot's
    back seen over a whole tank: 10-20 px a side) and sub-pixel corners."""
    cv = cv2()
    dictionary = cv.aruco.getPredefinedDictionary(getattr(cv.aruco, layout.dictionary))
    params = cv.aruco.DetectorParameters()
    params.minMarkerPerimeterRate = 0.01  # of the larger image side: 4 x 6 px on 640 px
    params.adaptiveThreshWinSizeMin = 3
    params.adaptiveThreshWinSizeMax = 18
    params.adaptiveThreshWinSizeStep = 5
    # the contour refinement fits lines to each edge: on 14 px markers it halves the corner
    # error of CORNER_REFINE_SUBPIX (0.6 mm and 0.4 deg against 0.9 mm and 1.1 deg on the
    # synthetic swim; benchmarks/bench_track.py)
    params.cornerRefinementMethod = cv.aruco.CORNER_REFINE_CONTOUR
    params.cornerRefinementWinSize = 2
    params.perspectiveRemovePixelPerCell = 8  # reads small markers' bits more reliably
    return cv.aruco.ArucoDetector(dictionary, params)


def detect_markers(detector: Any, grey: np.ndarray, ids: tuple[int, ...],
                   origin: tuple[int, int] = (0, 0)) -> dict[int, np.ndarray]:
    """Marker id -> ``(4, 2)`` corners (image px) of the markers of ``ids`` found in ``grey``
    (a crop whose top-left pixel is ``origin`` of the full image). A marker found twice is
    dropped (it cannot be told from its copy)."""
    corners, found, _ = detector.detectMarkers(grey)
    out: dict[int, np.ndarray] = {}
    if found is None:
        return out
    seen: dict[int, int] = {}
    for c, i in zip(corners, found.ravel()):
        i = int(i)
        if i in ids:
            seen[i] = seen.get(i, 0) + 1
            out[i] = c.reshape(4, 2).astype(np.float64) + np.asarray(origin, dtype=np.float64)
    return {i: c for i, c in out.items() if seen[i] == 1}


def rigid_pose(layout: MarkerLayout, found: dict[int, np.ndarray],
               homography: Homography) -> Pose | None:
    """The body pose that best maps the layout's corners onto the detected ones (tank
    metres, least squares), or None when no marker was found."""
    if not found:
        return None
    body = body_corners(layout)
    src, dst = [], []
    for k, marker_id in enumerate(layout.ids):
        if marker_id in found:
            src.append(body[k])
            dst.append(homography.to_tank(found[marker_id]))
    b = np.concatenate(src)
    w = np.concatenate(dst)
    bc, wc = b.mean(axis=0), w.mean(axis=0)
    b0, w0 = b - bc, w - wc
    num = float(np.sum(b0[:, 0] * w0[:, 1] - b0[:, 1] * w0[:, 0]))
    den = float(np.sum(b0[:, 0] * w0[:, 0] + b0[:, 1] * w0[:, 1]))
    psi = math.atan2(num, den)
    c, s = math.cos(psi), math.sin(psi)
    rot = np.array([[c, -s], [s, c]])
    t = wc - rot @ bc
    residual = float(np.sqrt(np.mean(np.sum((b @ rot.T + t - w) ** 2, axis=1))))
    return Pose(float(t[0]), float(t[1]), psi, residual, len(src))
