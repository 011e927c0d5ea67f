"""``foldfin track --preview``: a contact sheet of the tracking, to check it at a glance.

Twelve frames spread over the video, each overlaid with the tank (the known points and the
polygon through them, mapped through the homography: where the fit puts them), the detected
markers' corners, the pose (a dot at the body origin and an arrow along the heading), and the
frame's number, time and LED state; a frame without a pose says "gap". Written as one PNG.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.formats.paths import write_bytes_atomic
from foldfin.video.homography import Homography
from foldfin.video.markers import Pose
from foldfin.video.opencv import cv2

__all__ = ["ContactSheet"]

_GREEN = (60, 200, 60)
_RED = (40, 40, 230)
_YELLOW = (0, 220, 255)
_WHITE = (255, 255, 255)


class ContactSheet:
    """Collects ``count`` annotated frames of a video of ``total`` frames (pass :meth:`keep`
    as ``track_video``'s ``keep``), then :meth:`write` s them as a grid."""

    def __init__(self, total: int, fps: float, homography: Homography,
                 points_m: Any, count: int = 12, columns: int = 4) -> None:
        self.fps = fps
        self.homography = homography
        self.points_m = np.asarray(points_m, dtype=np.float64)
        self.columns = columns
        self.picks = set(np.unique(np.linspace(0, max(total - 1, 0), count).round().astype(int))
                         .tolist())
        self.tiles: list[tuple[int, np.ndarray]] = []

    def keep(self, k: int, frame: np.ndarray, pose: Pose | None,
             found: dict[int, np.ndarray]) -> None:
        if k not in self.picks:
            return
        cv = cv2()
        img = frame.copy()
        tank = self.homography.to_image(self.points_m)
        cv.polylines(img, [np.round(tank).astype(np.int32)], True, _YELLOW, 1, cv.LINE_AA)
        for u, v in tank:
            cv.circle(img, (int(round(u)), int(round(v))), 3, _YELLOW, 1, cv.LINE_AA)
        for corners in found.values():
            cv.polylines(img, [np.round(corners).astype(np.int32)], True, _GREEN, 1,
                         cv.LINE_AA)
        if pose is not None:
            ends = self.homography.to_image([[pose.x, pose.y],
                                             [pose.x + 0.15 * math.cos(pose.heading),
                                              pose.y + 0.15 * math.sin(pose.heading)]])
            a, b = np.round(ends).astype(int)
            cv.arrowedLine(img, tuple(int(c) for c in a), tuple(int(c) for c in b), _RED, 2,
                           cv.LINE_AA, tipLength=0.3)
            cv.circle(img, tuple(int(c) for c in a), 3, _RED, -1, cv.LINE_AA)
        text = f"frame {k}  t = {k / self.fps:.3f} s" + ("" if pose is not None else "  gap")
        cv.putText(img, text, (8, 20), cv.FONT_HERSHEY_SIMPLEX, 0.5, _WHITE, 1, cv.LINE_AA)
        self.tiles.append((k, img))

    def write(self, path: str | Path, led_on: Any) -> Path:
        """Write the grid as a PNG; ``led_on(k)`` says whether frame ``k`` had the LED on."""
        cv = cv2()
        tiles = []
        for k, img in sorted(self.tiles, key=lambda t: t[0]):
            state = "LED on" if led_on(k) else "LED off"
            cv.putText(img, state, (8, 40), cv.FONT_HERSHEY_SIMPLEX, 0.5,
                       _RED if led_on(k) else _WHITE, 1, cv.LINE_AA)
            tiles.append(cv.resize(img, (img.shape[1] // 2, img.shape[0] // 2),
                                   interpolation=cv.INTER_AREA))
        if not tiles:
            raise ValueError("contact sheet: no frame was kept")
        h, w = tiles[0].shape[:2]
        rows = math.ceil(len(tiles) / self.columns)
        sheet = np.zeros((rows * h, self.columns * w, 3), dtype=np.uint8)
        for i, tile in enumerate(tiles):
            r, c = divmod(i, self.columns)
            sheet[r * h:(r + 1) * h, c * w:(c + 1) * w] = tile
        ok, data = cv.imencode(".png", sheet)
        if not ok:
            raise OSError(f"{path}: cannot encode the contact sheet")
        return write_bytes_atomic(path, data.tobytes())
