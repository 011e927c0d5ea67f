"""``track_video`` against the truth of synthetic videos: markers, the unmarked fallback, the
LED, gaps, and the camera record read back by identification's own loader.

The video (tests/video/conftest.py) is 640 x 480 over the 3 m x 2 m tank: about 195 px/m, so
one pixel is 5 mm on the floor and a marker 14 px a side.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest
from video_cases import FPS, LEAD_S, OCCLUDED, read_truth

from foldfin.identification.record_load import load_record
from foldfin.video import load_track_spec, track_video, write_camera_record


@pytest.fixture(scope="module")
def tracked(swim_video):
    spec = load_track_spec(swim_video.sidecar)
    return spec, track_video(swim_video.video, spec)


def _errors(track, truth):
    good = track.quality > 0
    pos = np.hypot(track.x - truth["X"], track.y - truth["Y"])[good]
    head = np.degrees(track.heading - np.radians(truth["heading"]))[good]
    head = (head + 180.0) % 360.0 - 180.0
    return pos, head


def test_markers_track_the_pose_to_a_fraction_of_a_pixel(swim_video, tracked):
    _, track = tracked
    truth = read_truth(swim_video.video.with_name("swim_truth.csv"))
    pos, head = _errors(track, truth)
    # contour-refined corners of 14 px markers: ~0.1 px, 0.5 mm; the known points, refined on
    # the video (the renderer's sidecar says refine = true), add little (0.07 px). The issue's
    # targets (2 mm, 1 deg RMS) are the bounds; the benchmark measures 0.43 mm and 0.3 deg
    assert math.sqrt(np.mean(pos ** 2)) < 2e-3
    assert np.max(pos) < 6e-3  # no frame off by more than about a pixel
    assert math.sqrt(np.mean(head ** 2)) < 1.0
    assert track.method == "markers" and track.homography.rms_px < 1.0


def test_a_frame_without_markers_is_a_gap_not_an_interpolation(swim_video, tracked, tmp_path):
    spec, track = tracked
    assert track.status == "gaps"
    hidden = np.flatnonzero(track.quality == 0)
    assert hidden.tolist() == list(OCCLUDED)
    assert np.isnan(track.x[hidden]).all() and np.isnan(track.heading[hidden]).all()
    assert np.isfinite(track.x[[OCCLUDED[0] - 1, OCCLUDED[-1] + 1]]).all()
    sidecar = write_camera_record(track, spec, tmp_path)
    data = pd.read_csv(sidecar.with_suffix(".csv"))
    rows = data.set_index("frame")
    assert rows.loc[list(OCCLUDED), ["X", "Y", "heading"]].isna().all().all()
    assert (rows.loc[list(OCCLUDED), "quality"] == 0).all()
    assert rows.drop(index=list(OCCLUDED))[["X", "Y", "heading"]].notna().all().all()


def test_the_led_onset_is_time_zero_to_a_fraction_of_a_frame(tracked):
    _, track = tracked
    # the LED's core saturates, so the straddling frame's level overstates its lit fraction:
    # a bias of a part of the exposure (half a frame at most); measured 0.07 frames
    assert abs(track.offset_s - LEAD_S) * FPS < 0.5
    assert track.onset is not None and track.onset.frame == round(LEAD_S * FPS)
    assert track.onset.contrast > 20


def test_the_record_round_trips_through_identifications_loader(swim_video, tracked, tmp_path):
    spec, track = tracked
    sidecar = write_camera_record(track, spec, tmp_path)
    assert sidecar.name == "arc_camera.toml"
    record = load_record(sidecar)
    assert record.kind == "camera" and record.experiment == "arc"
    assert record.sample_rate_hz == FPS and record.align == "offset"
    assert record.offset_s == pytest.approx(track.offset_s, abs=1e-6)
    assert record.conditions.mode == "turn-left" and record.conditions.frequency_hz == 1.0
    good = track.quality > 0
    n = track.frame.size
    assert len(record) == n  # every frame (the first and last are tracked)
    # the written values are rounded to 1 um and 1e-4 deg
    assert np.allclose(record["X"][good], track.x[good], atol=1e-6)
    assert np.allclose(record["heading"][good], track.heading[good], atol=1e-5)
    # the loader interpolates the two-frame gap (max_gap_samples = 2): its business, not ours
    assert np.isfinite(record["X"]).all()
    drive = record.drive_time()
    assert drive[0] == pytest.approx(-track.offset_s, abs=1e-6)
    led_on = record["led"] > 0.5
    assert led_on[np.searchsorted(drive, 0.02):].all() and not led_on[drive < -0.02].any()


def test_the_record_may_be_parquet(tracked, tmp_path):
    spec, track = tracked
    parquet = dataclasses.replace(spec, record={**spec.record, "format": "parquet"})
    sidecar = write_camera_record(track, parquet, tmp_path)
    assert sidecar.with_suffix(".parquet").is_file()
    record = load_record(sidecar)
    good = track.quality > 0
    assert np.allclose(record["Y"][good], track.y[good], atol=1e-6)


def test_velocities_are_savitzky_golay_derivatives(swim_video, tracked):
    _, track = tracked
    truth = read_truth(swim_video.video.with_name("swim_truth.csv"))
    vx_true = np.gradient(truth["X"], 1 / FPS)
    steady = slice(30, 36)  # past the acceleration, before the gap
    # 9-frame quadratic window on 0.6 mm noise: ~1.5 mm/s; the arc bends the derivative by
    # less (0.12 m/s over 0.3 s of a 0.5 m radius)
    assert np.max(np.abs(track.vx[steady] - vx_true[steady])) < 5e-3
    assert np.isnan(track.vx[list(OCCLUDED)]).all()  # no velocity at a gap
    assert np.isfinite(track.vx[OCCLUDED[-1] + 1:]).all()  # the run after it has its own


def test_an_unmarked_robot_is_tracked_by_background_subtraction(blob_video):
    spec = load_track_spec(blob_video.sidecar)
    track = track_video(blob_video.video, spec)
    truth = read_truth(blob_video.video.with_name("blob_truth.csv"))
    pos, head = _errors(track, truth)
    assert track.method == "blob" and track.gaps == 0
    # the silhouette's centroid moves with the beating fins (their span is 0.1 m a side):
    # measured 5-9 mm RMS; 25 mm is a twelfth of the body length
    assert math.sqrt(np.mean(pos ** 2)) < 25e-3
    # the long axis of a 0.45 m silhouette; its direction from the motion (never flipped)
    assert math.sqrt(np.mean(head ** 2)) < 3.0
    assert abs(track.offset_s - LEAD_S) * FPS < 0.5
