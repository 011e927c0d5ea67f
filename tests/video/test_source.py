"""The frame loop :func:`foldfin.video.source.scan`: every frame, in order, through a tracker
and the hooks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from foldfin.video.source import VideoError, VideoInfo, open_video, scan

cv2 = pytest.importorskip("cv2", reason="the video tests need the [video] extra (OpenCV)")


class _Levels:
    """A tracker measuring a frame's mean grey level; nothing found in odd frames."""

    def __init__(self) -> None:
        self.shapes: list[tuple[int, ...]] = []

    def __call__(self, grey: np.ndarray) -> tuple[float | None, float]:
        self.shapes.append(grey.shape)
        level = float(grey.mean())
        return (None, 0.0) if len(self.shapes) % 2 == 0 else (level, 1.0)


def test_scan_hands_every_grey_frame_to_the_tracker_in_order(tmp_path: Path):
    path = tmp_path / "steps.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (64, 48))
    for k in range(8):
        writer.write(np.full((48, 64, 3), 20 + 25 * k, dtype=np.uint8))
    writer.release()
    info = open_video(path)
    tracker, kept, done = _Levels(), [], []
    rows = scan(info, tracker, on_frame=lambda n, total: done.append((n, total)),
                keep=lambda k, frame, found: kept.append((k, frame.shape, found)))
    assert tracker.shapes == [(48, 64)] * 8  # grey, one call a frame
    assert [r[1] for r in rows] == [1.0, 0.0] * 4
    levels = [r[0] for r in rows[::2]]
    # flat frames through the codec: each level within a few grey levels of what was
    # written (MPEG-4 at flat grey rounds by at most ~2), in order
    assert np.allclose(levels, [20 + 50 * k for k in range(4)], atol=3)
    assert kept == [(k, (48, 64, 3), rows[k][0]) for k in range(8)]
    assert [n for n, _ in done] == list(range(1, 9))
    assert all(total >= n for n, total in done)


def test_scan_refuses_a_video_without_a_frame(tmp_path: Path):
    path = tmp_path / "empty.mp4"
    path.write_text("no frames\n")
    info = VideoInfo(path, 30.0, 64, 48, 1)
    with pytest.raises(VideoError, match="empty.mp4: cannot be read as a video"):
        scan(info, _Levels())
