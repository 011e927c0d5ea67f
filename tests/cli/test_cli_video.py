"""``foldfin track`` and ``foldfin track-panel`` refuse bad input with one line, exit 2, and
write nothing: an unreadable or missing video, a missing or invalid sidecar, points that give
no homography, a marker never found, a bench sidecar without its kind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from refusals import assert_refused
from typer.testing import CliRunner

from foldfin import cli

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
    (lambda s: s.replace("[60, 5], [10, 5]", "[110, 40], [10, 5]"),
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
