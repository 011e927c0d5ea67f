"""``foldfin track`` and ``foldfin track-panel`` end to end on the synthetic videos: the
record, the preview, the summary; ``foldfin bench-table`` reads what track-panel wrote."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from foldfin import cli
from foldfin.identification.record_load import load_record


def invoke(*args: str):
    return CliRunner().invoke(cli.app, list(args), prog_name="foldfin")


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
