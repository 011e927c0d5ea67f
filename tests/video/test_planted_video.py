"""Marker corners and yaw, and the panel's zero angle, checked against pictures whose truth is
known apart from the code under test: an OpenCV marker pasted upright or turned a quarter turn
into a plain frame, and a panel held at a known angle with a zero direction other than 0."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from foldfin.video import load_panel_spec, track_panel
from foldfin.video.homography import fit_homography
from foldfin.video.markers import (
    MarkerLayout,
    body_corners,
    detect_markers,
    make_detector,
    marker_image,
    rigid_pose,
)
from foldfin.video.render import load_deflection_motion, render_panel

SCALE = 400.0
"""px per m of the pasted frame: a 400 x 400 px image of the square [0, 1] m^2, y up."""


def _frame(layout, quarter_turns):
    """A white frame with marker ``layout.ids[0]`` (0.2 m, 80 px) pasted at its centre,
    turned ``quarter_turns`` times counter-clockwise as seen on the screen."""
    side = int(round(layout.size_m * SCALE))
    image = np.rot90(marker_image(layout, layout.ids[0], side), quarter_turns)
    frame = np.full((400, 400), 255, dtype=np.uint8)
    frame[160:160 + side, 160:160 + side] = image
    return frame


def _homography():
    # image rows grow downwards, tank y upwards: the frame's top-left pixel is (0, 1) m
    px = [(0.0, 0.0), (400.0, 0.0), (400.0, 400.0), (0.0, 400.0)]
    m = [(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)]
    return fit_homography(np.array(px) - 0.5, m)


def test_a_marker_of_yaw_zero_has_its_image_top_edge_towards_the_body_left():
    layout = MarkerLayout(ids=(0,), offsets_m=((0.0, 0.0),), yaw_deg=(0.0,), size_m=0.2)
    tl, tr, br, bl = body_corners(layout)[0]
    # OpenCV's order of the marker image: top-left, top-right, bottom-right, bottom-left;
    # columns along x_B, the top edge at +y_B
    assert tuple(tl) == (-0.1, 0.1) and tuple(tr) == (0.1, 0.1)
    assert tuple(br) == (0.1, -0.1) and tuple(bl) == (-0.1, -0.1)


def test_a_marker_yaw_turns_its_corners_counter_clockwise():
    layout = MarkerLayout(ids=(0,), offsets_m=((0.3, 0.0),), yaw_deg=(90.0,), size_m=0.2)
    tl = body_corners(layout)[0][0]
    # the top-left corner (-0.1, 0.1) turned +90 deg about the marker's centre is (-0.1, -0.1)
    assert tl == pytest.approx((0.3 - 0.1, -0.1), abs=1e-15)


@pytest.mark.parametrize(("yaw_deg", "quarter_turns", "heading_deg"), [
    (0.0, 0, 0.0),     # upright on the screen: the body faces +x
    (0.0, 1, 90.0),    # the picture turned a quarter counter-clockwise: the body too
    (90.0, 0, -90.0),  # a marker mounted at +90 deg, seen upright: the body at -90 deg
    (30.0, 1, 60.0),
])
def test_the_pose_of_a_pasted_marker_has_the_heading_of_the_picture(yaw_deg, quarter_turns,
                                                                     heading_deg):
    layout = MarkerLayout(ids=(0,), offsets_m=((0.0, 0.0),), yaw_deg=(yaw_deg,), size_m=0.2)
    found = detect_markers(make_detector(layout), _frame(layout, quarter_turns), (0,))
    pose = rigid_pose(layout, found, _homography())
    # the corners of an axis-aligned 80 px square are found to a small fraction of a pixel
    # (1 px is 2.5 mm and, over the 0.2 m side, 0.7 deg)
    assert pose.seen == 1 and pose.residual_m < 2.5e-3
    assert math.degrees(pose.heading) == pytest.approx(heading_deg, abs=0.5)
    assert (pose.x, pose.y) == pytest.approx((0.5, 0.5), abs=2.5e-3)


HELD_DEG = (12.0, -15.0, 30.0)


@pytest.fixture(scope="module")
def held_panel(tmp_path_factory):
    """A panel held at 12, -15 and 30 deg (counter-clockwise from the image's +x axis; it
    moves, so that the empty scene the tracker takes from the video is empty)."""
    root = tmp_path_factory.mktemp("panel")
    motion = load_deflection_motion(HELD_DEG, [1.0, 2.0, 3.0], hold_s=0.1, settle_s=0.05)
    sidecar = render_panel(motion, root / "held.mp4", seed=1)
    return root / "held.mp4", load_panel_spec(sidecar)


@pytest.mark.parametrize("zero_deg", [0.0, 5.0, -20.0])
def test_the_panel_angle_is_measured_from_the_zero_direction(held_panel, zero_deg):
    video, spec = held_panel
    track = track_panel(video, dataclasses.replace(spec, zero_deg=zero_deg))
    assert len(spec.load_frames) == len(HELD_DEG)
    for (first, last), held in zip(spec.load_frames, HELD_DEG):
        angle = np.degrees(track.angle[first:last + 1])
        # the synthetic bench's angle error is under 1 deg (tests/video/test_panel.py); the
        # zero's sign error would be 10 or 40 deg
        assert np.max(np.abs(angle - (held - zero_deg))) < 1.0
