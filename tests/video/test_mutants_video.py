"""Behaviour the mutation campaign found untested in ``video/``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from foldfin.video.source import open_video  # noqa: E402


def test_a_one_frame_video_counts_one_frame(tmp_path: Path):
    # the least count open_video reports is the frame it decoded, not two
    path = tmp_path / "one.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (64, 48))
    writer.write(np.full((48, 64, 3), 120, dtype=np.uint8))
    writer.release()
    info = open_video(path)
    assert (info.frame_count, info.width, info.height) == (1, 64, 48)
