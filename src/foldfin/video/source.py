"""Reading a video: any container and codec that OpenCV's FFmpeg back end decodes.

:func:`open_video` checks the file (a regular file, frames that decode, a frame rate) before
anything is tracked and raises :class:`VideoError` with one line naming it otherwise.
:func:`scan` is the one frame loop of the trackers: it reads every frame, hands its grey image
to a :class:`Tracker` and the frame to the callers' hooks (the LED search, the preview, a
progress bar); what the measurements mean is left to the tracker's caller.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np

from foldfin.formats.paths import PathError, regular_input
from foldfin.video.opencv import cv2

__all__ = ["Tracker", "VideoError", "VideoInfo", "empty_scene", "frames", "open_video", "scan"]

M = TypeVar("M", covariant=True)


class VideoError(ValueError):
    """A video that cannot be read; the message is one line naming the file."""


@dataclass(frozen=True)
class VideoInfo:
    """What the container says about a video."""

    path: Path
    fps: float
    """Frames per second (the container's nominal rate)."""
    width: int
    height: int
    frame_count: int
    """Frames, as the container counts them (an estimate for some containers)."""


def open_video(path: str | Path) -> VideoInfo:
    """Check that ``path`` is a video OpenCV decodes, with a frame rate; its properties."""
    path = Path(path)
    try:
        regular_input(path, "video")
    except PathError as exc:
        raise VideoError(str(exc)) from None
    cv = cv2()
    capture = cv.VideoCapture(str(path))
    try:
        ok, frame = capture.read() if capture.isOpened() else (False, None)
        if not ok or frame is None:
            raise VideoError(f"{path}: cannot be read as a video (OpenCV decodes no frame "
                             "from it)")
        fps = float(capture.get(cv.CAP_PROP_FPS) or 0.0)
        if not fps > 0 or not np.isfinite(fps):
            raise VideoError(f"{path}: the video has no frame rate; re-encode it with one")
        count = int(capture.get(cv.CAP_PROP_FRAME_COUNT) or 0)
        return VideoInfo(path, fps, frame.shape[1], frame.shape[0], max(count, 1))
    finally:
        capture.release()


def frames(info: VideoInfo) -> Iterator[np.ndarray]:
    """Every frame of the video, BGR ``uint8`` ``(height, width, 3)``, in order."""
    cv = cv2()
    capture: Any = cv.VideoCapture(str(info.path))
    try:
        while True:
            ok, frame = capture.read()
            if not ok:
                return
            yield frame
    finally:
        capture.release()


def empty_scene(info: VideoInfo, polarity: str, count: int = 25) -> np.ndarray:
    """The scene without what moves in it, grey ``uint8``: per pixel the brightest (a dark
    object moving; the darkest for a bright one, ``polarity = "bright"``) of ``count`` frames
    spread evenly over the video, so a pixel shows the background wherever the object left it
    once (a median would keep an object that lingers: a robot at rest before the drive, a
    panel settled after its decay). The maximum of ``count`` noisy samples is biased by about
    two noise levels."""
    cv = cv2()
    step = max(1, info.frame_count // count)
    picked = [cv.cvtColor(f, cv.COLOR_BGR2GRAY) for k, f in enumerate(frames(info))
              if k % step == 0]
    stack = np.stack(picked[:count + 1])
    return (stack.max(axis=0) if polarity == "dark" else stack.min(axis=0)).astype(np.uint8)


class Tracker(Protocol[M]):
    """Measures one frame: ``tracker(grey) -> (measurement, score)``.

    ``grey`` is the frame as a grey ``uint8`` image ``(height, width)``, px. ``measurement``
    is what the tracker finds in it, in its own units, or None where it finds nothing: the
    robot's :class:`~foldfin.video.markers.Pose` (tank m, rad counter-clockwise) for the marker
    and blob trackers, the panel's angle (rad) for the panel tracker. ``score`` (>= 0, 0 where
    nothing is found) says how much of it was seen: the fraction of the markers (1), the
    silhouette's area against its running median (1, at most 1), the panel's mass (px: the sum
    of the annulus' memberships). A tracker is called on the frames in order and may carry
    what it saw from one frame to the next (where the target was, the areas so far).
    """

    def __call__(self, grey: np.ndarray, /) -> tuple[M | None, float]: ...


def scan(info: VideoInfo, tracker: Tracker[M], *,
         on_frame: Callable[[int, int], Any] | None = None,
         keep: Callable[[int, np.ndarray, M | None], Any] | None = None
         ) -> list[tuple[M | None, float]]:
    """Every frame of ``info`` through ``tracker``: its ``(measurement, score)`` per frame.

    ``keep(k, frame, measurement)`` is called after frame ``k`` is measured, with the BGR
    frame (what else reads the frames); then ``on_frame(done, total)`` (a progress bar; the
    total is the container's count, raised to the frames read). Raises :class:`VideoError`
    when no frame decodes.
    """
    cv = cv2()
    rows: list[tuple[M | None, float]] = []
    for k, frame in enumerate(frames(info)):
        measured = tracker(cv.cvtColor(frame, cv.COLOR_BGR2GRAY))
        rows.append(measured)
        if keep is not None:
            keep(k, frame, measured[0])
        if on_frame is not None:
            on_frame(k + 1, max(info.frame_count, k + 1))
    if not rows:
        raise VideoError(f"{info.path}: cannot be read as a video (no frame decodes)")
    return rows
