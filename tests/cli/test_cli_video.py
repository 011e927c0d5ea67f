"""The video commands: ``foldfin track`` and ``foldfin track-panel`` end to end on the synthetic
videos (the record, the preview, the summary; ``foldfin bench-table`` reads what track-panel
wrote), and their refusals of bad input, one line, exit 2, nothing written: an unreadable or
missing video, a missing or invalid sidecar, points that give no homography, a marker never
found, a bench sidecar without its kind."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli
from foldfin.identification.record_load import load_record

cv2 = pytest.importorskip("cv2", reason="the video commands need the [video] extra (OpenCV)")

SIDECAR = """
[tank]
points_px = [[10, 40], [60, 40], [60, 5], [10, 5]]
points_m = [[0, 0], [3, 0], [3, 2], [0, 2]]
[markers]
ids = [0, 1]
size_m = 0.07
offsets_m = [[0.065, 0.0], [-0.065, 0.0]]
[led]
offset_s = 0.0
[conditions]
mode = "turn-left"
frequency_hz = 0.75
"""


def invoke(*args: str):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


@pytest.fixture
def blank(tmp_path: Path) -> Path:
    """Ten grey 64 x 48 frames: a video that decodes, with no robot in it."""
    path = tmp_path / "blank.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (64, 48))
    for _ in range(10):
        writer.write(np.full((48, 64, 3), 128, dtype=np.uint8))
    writer.release()
    path.with_suffix(".toml").write_text(SIDECAR)
    return path


def test_a_marker_never_found_is_refused(blank, tmp_path):
    out = tmp_path / "out"
    assert_refused(invoke("track", str(blank), "--out", str(out)), "blank.mp4",
                   "marker(s) 0, 1 of DICT_4X4_50 never found in 10 frames")
    assert not out.exists()


def test_an_unreadable_video_is_refused(tmp_path):
    video = tmp_path / "notes.mp4"
    video.write_text("not a video\n")
    video.with_suffix(".toml").write_text(SIDECAR)
    out = tmp_path / "out"
    assert_refused(invoke("track", str(video), "--out", str(out)), "notes.mp4",
                   "cannot be read as a video")
    assert_refused(invoke("track", str(tmp_path / "gone.mp4"), "--out", str(out),
                          "--sidecar", str(video.with_suffix(".toml"))), "video not found")
    assert not out.exists()


@pytest.mark.parametrize(("edit", "needles"), [
    (lambda s: s.replace("[10, 40], [60, 40], [60, 5], [10, 5]", "[10, 40], [60, 40], [60, 5]")
     .replace("[0, 0], [3, 0], [3, 2], [0, 2]", "[0, 0], [3, 0], [3, 2]"),
     ("tank", "3 known point(s); a homography needs at least 4")),
    # three of the pixel points on one line, all inside the 64 x 48 frame (a point outside it
    # is refused first, by the check against the video)
    (lambda s: s.replace("[60, 5], [10, 5]", "[35, 40], [10, 5]"),
     ("the pixel points give no homography", "lie on one line")),
    (lambda s: s.replace("points_px = [", 'points_px = "corners"\n# ['),
     ("tank.points_px: expected a list of points",)),
    (lambda s: s.replace('mode = "turn-left"\n', ""), ("conditions.mode: missing",)),
    (lambda s: s.replace("[markers]\nids = [0, 1]\nsize_m = 0.07\n"
                         "offsets_m = [[0.065, 0.0], [-0.065, 0.0]]\n", ""),
     ("markers: missing; give [markers]",)),
    (lambda s: s.replace("offsets_m = [[0.065, 0.0], [-0.065, 0.0]]", "offsets_m = [[0.0, 0.0]]"),
     ("markers.offsets_m: expected 2 item(s)",)),
    (lambda s: s + '[homography]\nrefine = "yes"\n',
     ("homography.refine: expected true or false",)),
    (lambda s: s + "[homography]\nrefine = true\nwindow_px = 1\n",
     ("homography.window_px: expected",)),
    # the blank video has no corner anywhere, and the first point is 10 px from its edge
    (lambda s: s + "[homography]\nrefine = true\n",
     ("tank.points_px[1] ([10, 40] px, the point [0, 0] m)", "reaches outside the 64 x 48")),
])
def test_a_bad_sidecar_is_refused_in_one_line(blank, tmp_path, edit, needles):
    sidecar = tmp_path / "bad.toml"
    sidecar.write_text(edit(SIDECAR))
    out = tmp_path / "out"
    line = assert_refused(invoke("track", str(blank), "--out", str(out), "--sidecar",
                                 str(sidecar)), *needles)
    assert "bad.toml" in line
    assert not out.exists()


def test_a_missing_sidecar_is_refused(blank, tmp_path):
    blank.with_suffix(".toml").unlink()
    assert_refused(invoke("track", str(blank), "--out", str(tmp_path / "out")),
                   "blank.toml: sidecar not found")


def test_a_bench_sidecar_needs_its_kind_and_pivot(blank, tmp_path):
    sidecar = tmp_path / "panel.toml"
    sidecar.write_text("[panel]\npivot_px = [30, 20]\nradius_px = [5, 15]\n")
    out = tmp_path / "out"
    assert_refused(invoke("track-panel", str(blank), "--out", str(out), "--sidecar",
                          str(sidecar)), "panel.toml: kind: missing")
    sidecar.write_text('kind = "load_deflection"\n[panel]\npivot_px = [30, 20]\n'
                       "radius_px = [5, 15]\n")
    assert_refused(invoke("track-panel", str(blank), "--out", str(out), "--sidecar",
                          str(sidecar)), "load: missing")
    sidecar.write_text('kind = "free_decay"\n[panel]\npivot_px = [30, 20]\n'
                       "radius_px = [5, 15]\n")
    assert_refused(invoke("track-panel", str(blank), "--out", str(out), "--sidecar",
                          str(sidecar)), "the panel is never found")
    assert not out.exists()


def test_render_commands_refuse_a_bad_choice(tmp_path):
    assert_refused(invoke("render-panel", "--out", str(tmp_path / "o"), "--kind", "twist"),
                   "--kind: expected free_decay or load_deflection")
    assert_refused(invoke("render-panel", "--out", str(tmp_path / "o"), "--fin", "Z"),
                   "--fin: expected one of A, B")
    assert not (tmp_path / "o").exists()


PANEL_SIDECAR = 'kind = "free_decay"\n[panel]\npivot_px = [30, 20]\nradius_px = [5, 15]\n'


def _both(video: Path, tmp_path: Path) -> list[str]:
    """The refusal line of ``track`` and of ``track-panel`` on ``video``."""
    track, panel = tmp_path / "track.toml", tmp_path / "panel.toml"
    track.write_text(SIDECAR)
    panel.write_text(PANEL_SIDECAR)
    out = tmp_path / "out"
    lines = [assert_refused(invoke(command, str(video), "--out", str(out), "--sidecar",
                                   str(sidecar)))
             for command, sidecar in (("track", track), ("track-panel", panel))]
    assert not out.exists()
    return lines


def test_both_commands_refuse_an_unreadable_video_alike(tmp_path):
    video = tmp_path / "notes.mp4"
    video.write_text("not a video\n")
    track, panel = _both(video, tmp_path)
    assert track == panel and "notes.mp4: cannot be read as a video" in track


def test_both_commands_refuse_a_video_unreadable_while_tracked_alike(blank, tmp_path,
                                                                     monkeypatch):
    import foldfin.video.source as source

    def denied(info):
        raise PermissionError(13, "Permission denied", str(info.path))

    # the video opens, then its frames cannot be read: the tracking pass, not the opening
    monkeypatch.setattr(source, "frames", denied)
    track, panel = _both(blank, tmp_path)
    assert track == panel == f"error: {blank}: Permission denied"


def test_track_writes_the_record_and_the_contact_sheet(swim_video, tmp_path):
    out = tmp_path / "tracked"
    result = invoke("track", str(swim_video.video), "--out", str(out), "--preview", "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["method"] == "markers" and summary["gaps"] == 2
    assert summary["frames"] == swim_video.frame.size and summary["led_frame"] == 9
    # 0.3 px clicks refined onto the targets: each moves about the click error, well inside
    # its 5 px window
    assert len(summary["refined_moved_px"]) == 8 and max(summary["refined_moved_px"]) < 2
    assert (out / "preview.png").stat().st_size > 10_000
    record = load_record(summary["record"])
    assert record.kind == "camera" and record.offset_s == summary["time_zero_s"]


def test_track_prints_one_summary_line_and_the_files(swim_video, tmp_path):
    result = invoke("track", str(swim_video.video), "--out", str(tmp_path / "o"))
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert len(lines) == 3 and "2 gap(s)" in lines[0] and "homography residual" in lines[0]
    # the renderer's sidecar says refine = true: how far each of its 8 points moved
    assert lines[1].startswith("known points refined on the video, moved (px): ")
    assert len(lines[1].split(": ")[1].split(", ")) == 8
    assert lines[2] == f"wrote {tmp_path / 'o' / 'arc_camera.toml'}"


def test_track_panel_writes_what_bench_table_reads(decay_video, tmp_path):
    video, sidecar = decay_video
    out = tmp_path / "bench"
    result = invoke("track-panel", str(video), "--out", str(out), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["kind"] == "free_decay"
    assert (out / "A_free_decay.toml").is_file()
    table = invoke("bench-table", str(out), "--json")
    assert table.exit_code == 0, table.output
    (row,) = json.loads(table.stdout)
    # a decay alone: b_f with the stiffness its frequency implies (J_p w_n^2); fin A's truth
    # is 4.9e-6 N m s/rad, and the tracked decay gives it within 3 % (test_panel.py)
    assert row["fin"] == "A" and row["n_decay_records"] == 1 and row["k_soft"] is None
    assert abs(row["damping"] / 4.9e-6 - 1) < 0.03
