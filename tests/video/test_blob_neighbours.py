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


def _touch(frame: np.ndarray, background: np.ndarray, overlap_px: float = 2.0) -> None:
    """A dark fish (0.12 m by 0.034 m at the frame's scale) along the robot's side,
    overlapping its silhouette by ``overlap_px``."""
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
    at = centre + (reach + half[1] - overlap_px) * minor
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



def _scene(k: int, neighbour: bool) -> np.ndarray:
    """A 160 x 120 frame: a grey floor, the robot a dark ellipse (24 x 8 px half axes) at
    rest at (60, 60) until frame 10 and then moving 1 px a frame along +u, and with
    ``neighbour`` a dark disc of 9 px touching its top side by 2 px."""
    cv = cv2()
    frame = np.full((120, 160, 3), 150, np.uint8)
    u = 60 + max(0, k - 10)
    cv.ellipse(frame, (u, 60), (24, 8), 0, 0, 360, (40, 40, 40), -1)
    if neighbour:
        cv.circle(frame, (u, 60 - 8 - 9 + 2), 9, (40, 40, 40), -1)
    return frame


def test_a_neighbour_touching_the_robot_in_its_first_frames_does_not_set_its_size(tmp_path):
    # the neighbour touches the resting robot in frames 1-4, while its size is learned, and
    # again in frames 25-34: a size and shape learned from the first five frames' median
    # hold the neighbour (+40 % of the area, a rounder outline): the robot alone is then
    # too elongated (a gap) and the neighbour is taken in again
    early, later = range(1, 5), range(25, 35)
    video = tmp_path / "ellipse.avi"
    writer = cv2().VideoWriter(str(video), cv2().VideoWriter_fourcc(*"FFV1"), 30.0, (160, 120))
    for k in range(40):
        writer.write(_scene(k, k in early or k in later))
    writer.release()
    cv2().imwrite(str(tmp_path / "empty.png"), np.full((120, 160), 150, np.uint8))
    (tmp_path / "ellipse.toml").write_text(
        "[tank]\npoints_px = [[0, 120], [160, 120], [160, 0], [0, 0]]\n"
        "points_m = [[0, 0], [0.8, 0], [0.8, 0.6], [0, 0.6]]\n"
        '[blob]\npolarity = "dark"\nbackground = "empty.png"\n'
        "[led]\noffset_s = 0.0\n[conditions]\nmode = \"straight\"\nfrequency_hz = 1.0\n")
    track = track_video(video, load_track_spec(tmp_path / "ellipse.toml"))
    k = np.array(later)
    assert np.all(np.isfinite(track.y[5:25])) and np.all(np.isfinite(track.y[35:]))
    # merged, the neighbour pulls the centroid 1.2 px (6 mm at 200 px/m) towards it; split
    # off (or a gap), the robot's own place stays within 2 mm of its clean frames'
    off = np.abs(track.y[k] - track.y[20])
    seen = np.isfinite(off)
    assert float(np.max(off[seen], initial=0.0)) < 2e-3
