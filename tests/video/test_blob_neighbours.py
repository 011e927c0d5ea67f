"""The unmarked robot's tracker keeps to the robot's size and shape: a fish touching its
silhouette is split off, not merged into it."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from video_cases import CONDITIONS, LEAD_S, Run, geometry

from foldfin.video import load_track_spec, track_video
from foldfin.video.opencv import cv2
from foldfin.video.render import render_swim
from foldfin.video.source import frames, open_video

TOUCHED = range(30, 45)
"""Frames where a fish touches the robot's side."""


def _touch(frame: np.ndarray, background: np.ndarray) -> None:
    """A dark fish (0.12 m by 0.034 m at the frame's scale) along the robot's side,
    overlapping its silhouette by 2 px."""
    cv = cv2()
    grey = cv.cvtColor(frame, cv.COLOR_BGR2GRAY).astype(np.int16)
    vs, us = np.nonzero(background.astype(np.int16) - grey > 25)
    pts = np.column_stack([us, vs]).astype(np.float64)
    centre = pts.mean(axis=0)
    evals, evecs = np.linalg.eigh(np.cov((pts - centre).T))
    major, minor = evecs[:, 1], evecs[:, 0]
    reach = float(np.max((pts - centre) @ minor))
    px_per_m = 250.0  # the render's scale near the tank's middle, to within 10 %
    half = (0.06 * px_per_m, 0.017 * px_per_m)
    at = centre + (reach + half[1] - 2.0) * minor
    angle = float(np.degrees(np.arctan2(major[1], major[0])))
    cv.ellipse(frame, (int(round(at[0])), int(round(at[1]))),
               (int(round(half[0])), int(round(half[1]))), angle, 0, 360, (60, 70, 80), -1)


@pytest.fixture(scope="module")
def touched(tmp_path_factory):
    folder = tmp_path_factory.mktemp("touch")
    truth = render_swim(Run(), folder / "blob.mp4", geometry=geometry(), markers=None,
                        lead_s=LEAD_S, seed=2, origin_m=(1.2, 0.7),
                        sidecar={"conditions": CONDITIONS})
    spec = load_track_spec(truth.sidecar)
    info = open_video(truth.video)
    background = cv2().imread(str(spec.blob.background), cv2().IMREAD_GRAYSCALE)
    out = folder / "touched.avi"  # lossless: no second encoding's blocks
    writer = cv2().VideoWriter(str(out), cv2().VideoWriter_fourcc(*"FFV1"), info.fps,
                               (info.width, info.height))
    for k, frame in enumerate(frames(info)):
        frame = frame.copy()
        if k in TOUCHED:
            _touch(frame, background)
        writer.write(frame)
    writer.release()
    shutil.copy(truth.sidecar, folder / "touched.toml")
    return truth, spec, out


def test_a_fish_touching_the_unmarked_robot_is_not_merged_into_it(touched):
    truth, spec, out = touched
    clean = track_video(truth.video, spec)
    track = track_video(out, load_track_spec(out.with_suffix(".toml")))
    k = np.array(TOUCHED)
    shift = np.hypot(track.x[k] - clean.x[k], track.y[k] - clean.y[k])
    seen = np.isfinite(shift)
    assert seen.sum() >= len(k) // 2  # the frames the fish only nears are kept
    # merged, the fish pulls the robot's place 12 mm aside; split off (or a gap), the neck
    # grown back leaves under 2 mm (a tenth of the fish's pull)
    assert float(np.max(shift[seen])) < 2e-3
    far = np.r_[0:25, 50:len(clean.x)]
    assert np.all(np.isfinite(track.x[far]))
