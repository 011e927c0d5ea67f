"""The camera pipeline on footage that is not a plain render: the LED looked for on the robot
only, and a record written (and refused by identify in one line) when time zero is missing."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from video_cases import CONDITIONS, LEAD_S, Run, geometry

from foldfin.identification.record_load import RecordError, load_record
from foldfin.video import load_track_spec, track_video, write_camera_record
from foldfin.video.led import RELIABLE_CONTRAST, LedFinder
from foldfin.video.render import Footage, TankCamera, render_swim


def _frames(n: int, rng: np.random.Generator) -> list[np.ndarray]:
    return [np.clip(120 + rng.normal(0, 2, (120, 160, 3)), 0, 255).astype(np.uint8)
            for _ in range(n)]



def _first_box(frames, window):
    """The LED box a red-LED finder fed ``frames`` with the robot's ``window`` first reports
    (None if it never does), in the 160 x 120 frames of these tests."""
    finder = LedFinder("red")
    box = None
    for frame in frames:
        finder.feed(frame, window)
        box = box or finder.found(160, 120)
    return box

def test_a_change_off_the_robot_is_not_taken_for_the_led():
    rng = np.random.default_rng(4)
    frames = _frames(30, rng)
    window = (100, 60, 140, 100)  # the robot's place
    for k in range(12, 30):  # a hand, bright and saturating, appears off the robot first
        frames[k][10:30, 10:30] = 255
    for k in range(20, 30):  # then the LED on the robot
        frames[k][78:81, 118:121, 2] = 255
    box = _first_box(frames, window)
    assert box is not None
    u0, v0, u1, v1 = box
    assert u0 <= 119 < u1 and v0 <= 79 < v1  # the LED's, not the hand's


def test_something_moving_from_the_first_frame_does_not_set_the_threshold():
    rng = np.random.default_rng(5)
    frames = _frames(30, rng)
    window = (100, 60, 140, 100)
    for k in range(30):  # a dark fish swimming across the top from the first frame
        frames[k][5:15, 4 * k:4 * k + 20] = 40
    for k in range(20, 30):  # the LED: a rise far under the fish's edges, unsaturated
        frames[k][78:81, 118:121, 2] = 200
    box = _first_box(frames, window)
    assert box is not None and box[0] <= 119 < box[2] and box[1] <= 79 < box[3]
    # the same frames without the robot's window: the fish sets the threshold, no LED found
    blind = LedFinder("red")
    for frame in frames:
        blind.feed(frame)
    assert blind.found(160, 120) is None


@pytest.fixture(scope="module")
def dark_led_video(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dark")
    return render_swim(Run(), folder / "dark.mp4", geometry=geometry(), lead_s=LEAD_S, seed=3,
                       camera=TankCamera(led_peak_dn=0.0), origin_m=(1.2, 0.7),
                       sidecar={"record": {"experiment": "dark"}, "conditions": CONDITIONS})


def test_without_time_zero_the_poses_are_written_and_identify_refuses_in_one_line(
        dark_led_video, tmp_path):
    spec = load_track_spec(dark_led_video.sidecar)
    # the LED's box given where no LED is (the rim, still): the LED never switches on there
    spec = dataclasses.replace(spec, led=dataclasses.replace(spec.led, region_px=(5, 5, 14, 14)))
    track = track_video(dark_led_video.video, spec)
    assert track.offset_s is None and track.gaps == 0
    reason = track.time_zero_missing
    assert reason is not None and "\n" not in reason and "offset_s" in reason
    path = write_camera_record(track, spec, tmp_path)
    text = path.read_text()
    assert "offset_s" not in text.split("[time]")[1].split("[")[0]
    assert "time zero missing" in text  # the sidecar's notes say why
    data = (tmp_path / "dark_camera.csv").read_text().splitlines()
    assert len(data) == track.frame.size + 1 and "led" not in data[0].split(",")
    with pytest.raises(RecordError) as err:
        load_record(path)
    message = str(err.value)
    assert "\n" not in message and "dark_camera.toml" in message
    assert "time.offset_s" in message and "add [time] offset_s" in message


def test_footage_renders_differ_from_the_plain_render_only_where_asked(tmp_path):
    with pytest.raises(ValueError, match="jpeg_quality"):
        Footage(jpeg_quality=0)
    plain = render_swim(Run(duration=0.5), tmp_path / "a.mp4", geometry=geometry(),
                        lead_s=0.1, seed=1, origin_m=(1.2, 0.7))
    busy = render_swim(Run(duration=0.5), tmp_path / "b.mp4", geometry=geometry(),
                       lead_s=0.1, seed=1, origin_m=(1.2, 0.7), footage=Footage())
    assert plain.video.read_bytes() != busy.video.read_bytes()
    again = render_swim(Run(duration=0.5), tmp_path / "c.mp4", geometry=geometry(),
                        lead_s=0.1, seed=1, origin_m=(1.2, 0.7))
    assert again.video.read_bytes() == plain.video.read_bytes()


def _busy(folder, name: str, flicker: float):
    return render_swim(Run(), folder / f"{name}.mp4", geometry=geometry(), lead_s=LEAD_S, seed=3,
                       origin_m=(1.2, 0.7), footage=Footage(flicker=flicker),
                       sidecar={"record": {"experiment": name}, "conditions": CONDITIONS})


@pytest.mark.parametrize("flicker", [0.0, 0.03])
def test_on_footage_time_zero_is_within_a_frame(tmp_path, flicker):
    # fish crossing, a hand reaching in before the drive, JPEG at quality 35 (and the light's
    # flicker of 3 %): the LED's tint, not its channel's level, tells it from what moves, and
    # its levels divided by the frame's light do not flicker
    truth = _busy(tmp_path, "busy", flicker)
    spec = load_track_spec(truth.sidecar)
    track = track_video(truth.video, spec)
    assert track.gaps == 0
    assert track.offset_s is not None and track.time_zero_missing is None
    # one frame: the goal the issue sets for time zero on real footage
    assert abs(track.offset_s - LEAD_S) * track.fps < 1.0
    assert track.onset is not None and track.onset.contrast >= RELIABLE_CONTRAST


def test_the_led_tint_is_not_fooled_by_a_grey_change_or_a_blink():
    rng = np.random.default_rng(6)
    frames = _frames(30, rng)
    window = (100, 60, 140, 100)
    for k in range(30):  # a fish swimming across the top from the first frame
        frames[k][5:15, 4 * k:4 * k + 20] = 40
    frames[14][90:95, 130:135, 2] = 250  # a codec's blink of red for one frame
    for k in range(18, 30):  # the drive: the LED, a small red rise that stays, and the
        frames[k][78:81, 118:121, 2] = 170  # robot's white marker moving off: a larger grey one
        frames[k][62:70, 102:110] = 10
    box = _first_box(frames, window)
    assert box is not None and box[0] <= 119 < box[2] and box[1] <= 79 < box[3]


def test_without_an_led_the_robots_motion_is_not_taken_for_time_zero(dark_led_video):
    # no LED lit: the first rise on the robot is its markers moving off when the drive starts
    # (0.337 s against the drive's 0.3 s); it is not the LED's colour, and the track says so
    spec = load_track_spec(dark_led_video.sidecar)
    track = track_video(dark_led_video.video, spec)
    assert track.offset_s is None and track.gaps == 0
    reason = track.time_zero_missing
    assert reason is not None and "\n" not in reason
    assert "motion, not the LED" in reason and "offset_s" in reason


def test_a_camera_started_shortly_before_the_drive_finds_the_led_not_the_motion():
    # render-swim --lead 0.2: the LED on at frame 6, the robot's plate moving from frame 8,
    # so that seven of the first ten rises are the LED's and the motion's: their median sits
    # above the LED's own rise, the first three's does not. A white LED: no tint to find it by
    rng = np.random.default_rng(7)
    frames = _frames(30, rng)
    window = (100, 60, 140, 100)
    for k in range(6, 30):
        frames[k][78:81, 118:121] = 200
    for k in range(8, 30):  # the plate sliding along the window's top
        frames[k][64:70, 100 + 2 * (k - 8):108 + 2 * (k - 8)] = 250
    finder = LedFinder("white")
    box = None
    for frame in frames:
        finder.feed(frame, window)
        box = box or finder.found(160, 120)
    assert box is not None and box[0] <= 119 < box[2] and box[1] <= 79 < box[3]
