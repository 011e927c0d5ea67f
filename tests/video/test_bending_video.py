"""A bending panel on the bench, end to end: a synthetic side-view video of a silicone panel
(4 segments, 320 x 128 px at 5000 px/m, 240 fps, sensor noise, motion blur, a 3 % flicker of
the light, the MPEG-4 codec, a click error on the root) tracked at its tip and mid-chord, and
E t^3 and eta fitted from the records against the truth the render wrote; a TPU panel's decay
at 7 frames a cycle; the sidecar's refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner
from video_cases import read_truth

from foldfin import cli
from foldfin.config import Config
from foldfin.formats.toml import read_toml
from foldfin.identification.bending import bending_table
from foldfin.identification.record_load import load_records
from foldfin.video.bending import track_bending, write_bending_record
from foldfin.video.render_bending import BendingCamera, bending_bench_motion, render_bending
from foldfin.video.spec import SpecError, load_panel_spec
from foldfin.video.track import TrackError

SILICONE = {"panel.material": "silicone", "panel.segments": 4}


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """The decay (288 frames) and the load test (7 loads, 252 frames), tracked and written."""
    folder = tmp_path_factory.mktemp("bending")
    config = Config().with_overrides(SILICONE)
    tracks = {}
    for seed, kind in enumerate(("free_decay", "load_deflection"), 1):
        video = folder / f"{kind}.mp4"
        sidecar = render_bending(bending_bench_motion(kind, config), video, seed=seed,
                                 camera=BendingCamera(flicker=0.03))
        spec = load_panel_spec(sidecar)
        tracks[kind] = track_bending(video, spec)
        write_bending_record(tracks[kind], spec, folder / "records")
    return folder, tracks, read_toml(folder / "free_decay.toml")["truth"]


def test_the_tip_and_mid_chord_are_tracked_to_a_fraction_of_a_pixel(bench):
    folder, tracks, _ = bench
    truth = read_truth(folder / "free_decay_truth.csv")
    track = tracks["free_decay"]
    assert track.status == "success"
    for name in ("tip", "mid"):
        err = getattr(track, name) * 1e3 - truth[f"{name}_mm"]
        # the root's click error (0.3 px = 0.06 mm) offsets both; the rest is the codec and
        # the noise over a 6 px thick panel: 0.1 mm is half a pixel
        assert math.sqrt(np.mean(err**2)) < 0.1
    # the points are where the sidecar says: the tip swings ~2.8 times the mid-chord
    # (the model's shape under the release), not 1 (one point twice) nor its inverse
    ratio = np.ptp(track.tip) / np.ptp(track.mid)
    assert ratio == pytest.approx(np.ptp(truth["tip_mm"]) / np.ptp(truth["mid_mm"]), rel=0.02)


def test_the_fit_recovers_et3_and_eta_from_the_video(bench):
    folder, _, truth = bench
    (row,) = bending_table(load_records(folder / "records"))
    et3 = truth["et3_n_m"]
    # the bound, 3 %, on each estimate; measured: static -0.02 % (its standard error
    # 0.6 %: the codec's pixel-locking at each hold; the exact geometry the render draws
    # reads 0.5 % more deflection than linear theory at the 3 mm loads), decay -0.03 %
    assert row.et3_static == pytest.approx(et3, rel=0.03)
    assert row.et3_dynamic == pytest.approx(et3, rel=0.03)
    assert 12 * row.bending_stiffness == pytest.approx(et3, rel=0.03)
    assert row.youngs_modulus == pytest.approx(truth["youngs_modulus_pa"], rel=0.03)
    # eta from the decay rate over ~8 cycles of a 3 mm release: 3 % (measured +0.13 %)
    assert row.loss_factor == pytest.approx(truth["loss_factor"], rel=0.03)
    # half the 3 % on E t^3 ~ f^2 (measured -0.02 %)
    assert row.natural_frequency_hz == pytest.approx(truth["first_frequency_hz"], rel=0.015)
    # the mid-chord bends as the chain does, to the tracking's ~1 % at 1 mm
    assert row.shape_ratio == pytest.approx(1.0, abs=0.05)
    assert row.notes == ()


def test_a_tpu_decay_at_seven_frames_a_cycle_gives_et3_and_eta(tmp_path):
    # TPU rings at 35 Hz: 7 frames a cycle at 240 fps, too few for the extremes of a joint's
    # decay (they miss peaks: -10 to -25 % on f), enough for the ring-down fit
    config = Config().with_overrides({"panel.material": "TPU", "panel.segments": 4})
    video = tmp_path / "tpu.mp4"
    sidecar = render_bending(bending_bench_motion("free_decay", config), video, seed=3,
                             camera=BendingCamera(flicker=0.03))
    spec = load_panel_spec(sidecar)
    write_bending_record(track_bending(video, spec), spec, tmp_path / "records")
    (row,) = bending_table(load_records(tmp_path / "records"))
    truth = read_toml(sidecar)["truth"]
    # the 3 % (measured -0.07 % on E t^3, +0.2 % on eta)
    assert row.et3_dynamic == pytest.approx(truth["et3_n_m"], rel=0.03)
    assert row.loss_factor == pytest.approx(truth["loss_factor"], rel=0.03)
    assert "no load-deflection record" in row.notes[0]


def test_bench_table_writes_the_bending_table(bench, tmp_path):
    folder, _, _ = bench
    out = tmp_path / "table"
    result = CliRunner().invoke(cli.app, ["bench-table", str(folder / "records"), "--out",
                                          str(out)])
    assert result.exit_code == 0, result.output
    assert "Bending panels" in result.output and "table_I" not in result.output
    assert (out / "bending.md").exists() and not (out / "table_I.md").exists()
    assert "| flex |" in (out / "bending.md").read_text()


def _sidecar(tmp_path, **bending):
    path = tmp_path / "v.toml"
    table = "".join(f"{k} = {v}\n" for k, v in bending.items())
    path.write_text('kind = "free_decay"\n[panel]\npivot_px = [60, 64]\n'
                    + (f"[bending]\n{table}" if bending else ""))
    return path


def test_a_bending_sidecar_needs_no_annulus_but_its_points_in_order(tmp_path):
    spec = load_panel_spec(_sidecar(tmp_path, px_per_m=5000, tip_m=0.039, mid_m=0.02))
    assert spec.radius_px is None and spec.bending.band_px == 3.0
    with pytest.raises(SpecError, match="v.toml: panel.radius_px: missing"):
        load_panel_spec(_sidecar(tmp_path))
    with pytest.raises(SpecError, match="v.toml: bending.mid_m: expected a station before"):
        load_panel_spec(_sidecar(tmp_path, px_per_m=5000, tip_m=0.02, mid_m=0.03))


def test_a_band_outside_the_frame_is_refused(bench, tmp_path):
    folder, _, _ = bench
    # 0.07 m at 5000 px/m from u = 60 is u = 410, past the 320 px frame
    spec = load_panel_spec(_sidecar(tmp_path, px_per_m=5000, tip_m=0.07, mid_m=0.02))
    with pytest.raises(TrackError, match="bending.tip_m: the band at 0.07 m"):
        track_bending(folder / "free_decay.mp4", spec)


@pytest.mark.parametrize(("args", "line"), [
    (["--material", "wood"], "--material/--segments: panel.material"),
    (["--material", "TPU", "--segments", "1"], "--segments: a bending panel needs >= 2, got 1"),
    # PLA's first frequency, ~0.4 kHz, has fewer than 4 frames a cycle at 240 frames/s
    (["--material", "PLA"], "--material: a PLA panel rings at"),
])
def test_render_panel_refuses_a_bending_panel_it_cannot_film(tmp_path, args, line):
    out = tmp_path / "o"
    result = CliRunner().invoke(cli.app, ["render-panel", "--out", str(out), *args])
    assert result.exit_code == 2 and line in result.output, result.output
    assert not out.exists()


def test_the_angle_tracker_refuses_a_bending_sidecar(bench, tmp_path):
    from foldfin.video.panel import track_panel

    folder, _, _ = bench
    spec = load_panel_spec(_sidecar(tmp_path, px_per_m=5000, tip_m=0.039, mid_m=0.02))
    with pytest.raises(TrackError, match="v.toml: panel.radius_px: missing; a \\[bending\\]"):
        track_panel(folder / "free_decay.mp4", spec)


def test_a_decay_that_would_alias_is_not_filmed(tmp_path):
    motion = bending_bench_motion("free_decay", Config().with_overrides(
        {"panel.material": "PLA", "panel.segments": 4}))
    with pytest.raises(ValueError, match="needs at least .* frames/s \\(4 a cycle\\)"):
        render_bending(motion, tmp_path / "pla.mp4")
    assert not (tmp_path / "pla.mp4").exists()
