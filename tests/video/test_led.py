"""The LED's onset from its level per frame: sub-frame where an exposure straddles it."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.video.led import led_onset

FPS = 30.0


def levels(t_on: float, exposure: float, n: int = 40, off: float = 100.0, on: float = 400.0,
           noise: float = 0.0, rng=None) -> np.ndarray:
    t = np.arange(n) / FPS
    lit = np.clip((t + exposure / 2 - t_on) / exposure, 0.0, 1.0)
    x = off + (on - off) * lit
    return x + (rng.normal(0.0, noise, n) if noise else 0.0)


@pytest.mark.parametrize("t_on", [0.3, 0.3123, 0.3291, 0.51])
def test_a_straddling_exposure_gives_the_onset_to_a_thousandth_of_a_frame(t_on):
    onset = led_onset(levels(t_on, 1 / FPS), FPS, 1 / FPS)
    # the search grid is a thousandth of a frame; the model is the renderer's exactly
    assert abs(onset.time_s - t_on) * FPS <= 1e-3
    # frame k is lit for k + 1/2 - t_on fps of its exposure: at least half from ceil(t_on fps)
    assert onset.frame == int(np.ceil(t_on * FPS - 1e-9))


def test_noise_costs_a_small_part_of_a_frame(rng):
    onset = led_onset(levels(0.41, 1 / FPS, noise=3.0, rng=rng), FPS, 1 / FPS)
    # 3 levels of noise on a 300-level step: the straddling level is off by 1 %, i.e. 1 % of
    # the exposure: 0.01 frames; 0.05 is five times that
    assert abs(onset.time_s - 0.41) * FPS < 0.05


def test_a_switch_between_exposures_is_put_in_the_middle_of_the_dark_interval():
    exposure = 1 / 240  # a short shutter: exposures [t_k - 1/480, t_k + 1/480]
    onset = led_onset(levels(0.3 + 0.5 / FPS, exposure), FPS, exposure)
    # no frame straddles it: the onset is known to the dark interval between exposures
    # 9 and 10, whose middle is (t_9 + t_10) / 2
    assert onset.time_s == pytest.approx((9 + 10) / 2 / FPS, abs=1e-3 / FPS)
    assert onset.fraction == 1.0


def test_with_noise_a_switch_between_exposures_stays_in_the_dark_interval(rng):
    exposure = 1 / 60  # exposures cover half of each frame interval
    onset = led_onset(levels(0.41, exposure, noise=3.0, rng=rng), FPS, exposure)
    # 0.41 s is 12.3 frames, between exposure 12 (ends at 12.25) and 13 (starts at 12.75):
    # the middle, 12.5, to within the noise's share of an exposure (a few hundredths)
    assert abs(onset.time_s * FPS - 12.5) < 0.05

def test_an_led_that_never_switches_on_gives_none(rng):
    assert led_onset(100.0 + rng.normal(0.0, 2.0, 50), FPS, 1 / FPS) is None


@pytest.mark.parametrize("t_on", [0.1, 0.2, 0.25])
def test_a_camera_started_shortly_before_the_switch_still_gives_the_onset(rng, t_on):
    # render-swim --lead 0.2 over 170 frames: the off level is read from the first 15 frames,
    # 9 of which are lit; from the lit ones it would be the on level, and the onset frames late
    x = levels(t_on, 1 / 60, n=170, noise=2.0, rng=rng)
    onset = led_onset(x, FPS, 1 / 60)
    # 2 levels of noise on a 300-level step: a hundredth of a frame; 0.05 is five times that
    assert onset is not None and abs(onset.time_s - t_on) * FPS < 0.05
    # the LED moving on the robot once lit: its level swings by 40 either way, which the
    # head's spread takes for noise (some 80 levels: the dark frames are 3, not 10, of it below)
    k = np.arange(x.size)
    swing = np.where(k / FPS > t_on + 1 / 60, 40.0 * np.sin(1.3 * k), 0.0)
    onset = led_onset(x + swing, FPS, 1 / 60)
    assert onset is not None and abs(onset.time_s - t_on) * FPS < 0.05


def test_a_dip_in_the_first_frames_is_not_taken_for_a_camera_started_lit(rng):
    x = levels(0.4, 1 / 60, n=170, noise=2.0, rng=rng)
    x[3] -= 80.0  # a codec's dark key frame inside the head, not a prefix of dark frames
    onset = led_onset(x, FPS, 1 / 60)
    assert onset is not None and abs(onset.time_s - 0.4) * FPS < 0.05


def test_a_rise_without_the_leds_tint_is_motion_not_the_led():
    from foldfin.video.led import LedOnset, motion_not_led

    onset = LedOnset(0.3, 9, 0.5, 30.0)
    x = np.r_[np.full(9, 1000.0), np.full(11, 1800.0)]
    # a red LED: its tint rises by half its channel's rise (the render's 0.53)
    assert motion_not_led(onset, x, np.r_[np.zeros(9), np.full(11, 400.0)]) is None
    # grey motion: the tint rises by 0.05 of it: one line saying time zero is from motion
    why = motion_not_led(onset, x, np.r_[np.zeros(9), np.full(11, 40.0)])
    assert why is not None and "\n" not in why and "motion, not the LED" in why
    assert "0.05" in why
    # the same rise seen from frame 4 on (first_frame): the same answer
    assert motion_not_led(onset, x[4:], np.r_[np.zeros(5), np.full(11, 40.0)], 4) == why
