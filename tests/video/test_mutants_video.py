"""Behaviour the mutation campaign found untested in ``video/``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from foldfin.video.led import led_onset  # noqa: E402
from foldfin.video.source import open_video  # noqa: E402


def test_a_one_frame_video_counts_one_frame(tmp_path: Path):
    # the least count open_video reports is the frame it decoded, not two
    path = tmp_path / "one.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (64, 48))
    writer.write(np.full((48, 64, 3), 120, dtype=np.uint8))
    writer.release()
    info = open_video(path)
    assert (info.frame_count, info.width, info.height) == (1, 64, 48)


def test_the_led_onset_is_searched_to_a_thousandth_of_a_frame():
    # noiseless levels of the model led_onset fits (off 10, on 10000, exposure half a
    # frame), switched on at 15.102 frames: a point of the search's grid (a thousandth of a
    # frame from 12 frames on) that a coarser grid (a two-hundredth) misses by 0.002 frames
    fps, exposure = 30.0, 0.5 / 30.0
    period = 1.0 / fps
    t_on = 15.102 * period
    t = np.arange(30) * period
    levels = 10.0 + 9990.0 * np.clip((t + exposure / 2 - t_on) / exposure, 0.0, 1.0)
    onset = led_onset(levels, fps, exposure)
    assert onset is not None and onset.frame == 16  # the first lit for half its exposure
    # 2e-4 frames: the fit's own spread at this contrast (noise floor 1 level against a
    # 9990 rise, ~5e-5 frame) plus the grid's round-off; a grid 5 times coarser is 2e-3 off
    assert abs(onset.time_s - t_on) < 2e-4 * period


def test_the_led_noise_is_floored_at_half_a_percent_of_the_off_level():
    # a still head of frames (no noise at all, as a codec repeats a frame) at level 1000:
    # the noise is 0.5 % of it, 5 levels, so a 9990-level rise has a contrast of 1998
    fps, exposure = 30.0, 0.5 / 30.0
    t = np.arange(30) / fps
    levels = 1000.0 + 9990.0 * np.clip((t + exposure / 2 - 15.102 / fps) / exposure, 0, 1)
    onset = led_onset(levels, fps, exposure)
    # rel 1e-9: the fitted on level is exact to the search grid's round-off
    assert onset is not None and onset.contrast == pytest.approx(9990.0 / 5.0, rel=1e-9)
