"""``track_panel`` on a synthetic bench video: the angle against the truth, and the records
that bench-table fits, against the same fits of the true angle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from video_cases import read_truth

from foldfin.config.params import FinPanel
from foldfin.identification.bench import bench_table, fit_free_decay
from foldfin.identification.record_load import load_record
from foldfin.identification.synthetic import BENCH_FINS
from foldfin.video import load_panel_spec, track_panel, write_panel_record
from foldfin.video.render import load_deflection_motion, render_panel


@pytest.fixture(scope="module")
def decay(decay_video):
    video, sidecar = decay_video
    spec = load_panel_spec(sidecar)
    return video, spec, track_panel(video, spec)


def test_the_panel_angle_is_tracked_to_a_fraction_of_a_degree(decay):
    video, _, track = decay
    truth = read_truth(video.with_name("A_free_decay_truth.csv"))
    err = np.degrees(track.angle) - truth["angle"]
    # a 175 px panel: its centreline from ~800 partly covered pixels; the pivot's 0.3 px click
    # error is 0.15 deg at the annulus's mean radius. The bound is 0.5 deg RMS
    assert track.status == "success"
    assert math.sqrt(np.mean(err ** 2)) < 0.5
    assert np.max(np.abs(err)) < 1.0


def test_the_free_decay_record_gives_the_damping_of_the_true_angle(decay, tmp_path):
    video, spec, track = decay
    sidecar = write_panel_record(track, spec, tmp_path)
    record = load_record(sidecar)
    assert record.kind == "free_decay" and record.sample_rate_hz == 240.0
    truth = read_truth(video.with_name("A_free_decay_truth.csv"))
    k, _, b = BENCH_FINS["A"]
    j = FinPanel().inertia_about_joint
    tracked = fit_free_decay(record.time, record["angle"], inertia=j, stiffness=k)
    true = fit_free_decay(truth["t"], np.radians(truth["angle"]), inertia=j, stiffness=k)
    # the bound: within 3 % of the damping fitted from the true angle
    assert tracked.damping == pytest.approx(true.damping, rel=0.03)
    assert true.damping == pytest.approx(b, rel=0.03)  # the truth fit recovers the joint


def test_load_deflection_video_gives_the_stiffness(tmp_path):
    k_soft, k_stiff, _ = BENCH_FINS["A"]
    angles = np.array([-15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0])
    theta = np.radians(angles)
    force = np.where(theta >= 0, k_soft, k_stiff) * theta / 0.04 * 1e3  # mN on a 40 mm arm
    motion = load_deflection_motion(angles, force, conditions={
        "fin": "A", "soft_side": "positive", "lever_arm_m": 0.04})
    sidecar = render_panel(motion, tmp_path / "A_load.mp4", seed=4,
                           record={"record": {"experiment": "A_load_deflection"}})
    spec = load_panel_spec(sidecar)
    track = track_panel(tmp_path / "A_load.mp4", spec)
    out = tmp_path / "records"
    record = load_record(write_panel_record(track, spec, out))
    # the mean over ~24 held frames: 0.05 deg of noise, plus the pivot's click error (0.15 deg)
    assert np.max(np.abs(np.degrees(record["angle"]) - angles)) < 0.3
    rows = bench_table(out)
    assert rows[0].fin == "A" and rows[0].n_load_points == 7
    # exact forces: the stiffness errs only by the angles' ~0.1 deg over 15 deg, < 1 %; 3 %
    # is the bound
    assert rows[0].k_stiff == pytest.approx(k_stiff, rel=0.03)
    assert rows[0].k_soft == pytest.approx(k_soft, rel=0.03)
