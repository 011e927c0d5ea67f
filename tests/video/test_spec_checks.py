"""The video sidecars' checks beyond their types: the values each field can hold against the
lens, the marker dictionary and the video itself, and the record names that become files.

Each check is held at its bound: a value just inside is accepted, one just beyond is refused in
one line naming the field, so a check that is missing, off by one or on the wrong field fails.
The video is a :class:`~foldfin.video.source.VideoInfo` (what ``open_video`` reads from a
container); the command line's use of the same checks is the corpus ``cases_h-video.toml``.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from foldfin import cli
from foldfin.formats import toml
from foldfin.formats.paths import MAX_NAME_BYTES, NAME_ROOM, PathError, file_name
from foldfin.identification.record_format import write_record
from foldfin.video.homography import HomographyError, fit_homography
from foldfin.video.markers import DICTIONARY_SIZES, MarkerLayout
from foldfin.video.render import MAX_RENDER_BYTES, TankCamera, check_frames
from foldfin.video.source import VideoInfo
from foldfin.video.spec import (
    EXPOSURE_ROUNDING,
    FPS_RANGE,
    SpecError,
    check_against_video,
    load_panel_spec,
    load_track_spec,
)

PROPERTY = settings(max_examples=60, deadline=None, derandomize=True, database=None)

TRACK = {
    "tank": {"points_px": [[2.0, 46.0], [62.0, 46.0], [62.0, 2.0], [2.0, 2.0]],
             "points_m": [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]]},
    "markers": {"ids": [0, 1], "size_m": 0.07, "offsets_m": [[0.065, 0.0], [-0.065, 0.0]]},
    "led": {"colour": "red"},
    "conditions": {"fin": "A", "mode": "turn-left", "frequency_hz": 0.75},
}
PANEL = {
    "kind": "load_deflection",
    "panel": {"pivot_px": [32.0, 24.0], "radius_px": [5.0, 20.0]},
    "load": {"frames": [[0, 4], [5, 9]], "force": [1.0, 2.0], "unit": "mN"},
    "conditions": {"fin": "A", "soft_side": "positive", "lever_arm_m": 0.04},
}
VIDEO = VideoInfo(Path("v.mp4"), 30.0, 64, 48, 10)
"""A 64 x 48 video of 10 frames at 30 frames/s."""


def _with(doc: dict, section: str, key: str, value) -> dict:
    out = copy.deepcopy(doc)
    out.setdefault(section, {})[key] = value
    return out


def _load(tmp_path: Path, doc: dict, loader=load_track_spec):
    path = tmp_path / "v.toml"
    path.write_text(toml.dumps(doc), encoding="utf-8")
    return loader(path)


def _refused(exc: pytest.ExceptionInfo, field: str) -> None:
    message = str(exc.value)
    assert "\n" not in message and f": {field}: " in message, message


# ----------------------------------------------------------------------- record names

_BAD_NAMES = st.one_of(
    st.sampled_from(["", " ", ".", "..", "../escape", "/abs", "a/b", "a\\b", "a\x00b", "a\nb",
                     " lead", "trail ", "x" * (MAX_NAME_BYTES - NAME_ROOM + 1),
                     "é" * ((MAX_NAME_BYTES - NAME_ROOM) // 2 + 1)]),
    st.tuples(st.text(max_size=5), st.sampled_from(["/", "\\", "\x00", "\x1f", "\x7f"]),
              st.text(max_size=5)).map("".join),
)


@PROPERTY
@given(name=_BAD_NAMES)
def test_a_name_that_is_not_one_file_name_is_refused_naming_its_field(name):
    with pytest.raises(PathError) as info:
        file_name(name, "f.toml: record.experiment")
    assert str(info.value).startswith("f.toml: record.experiment: expected one file name")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", ["turn-left_0.75Hz", "A_free_decay", "run 3",
                                  "é" * ((MAX_NAME_BYTES - NAME_ROOM) // 2),
                                  "x" * (MAX_NAME_BYTES - NAME_ROOM), "..x", "a.b"])
def test_a_file_name_is_accepted(name):
    assert file_name(name, "f") == name


def test_every_name_a_sidecar_accepts_fits_the_file_system_with_its_longest_suffix(tmp_path):
    """The longest experiment the sidecar accepts, with the longest suffix a record gets, is
    a file this file system writes (and what write_record checks at write, it accepts)."""
    name = "x" * (MAX_NAME_BYTES - NAME_ROOM)
    write_record(tmp_path, f"{name}_load_deflection", "load_deflection",
                 {"frame": np.arange(3)}, {}, fmt="parquet")
    assert (tmp_path / f"{name}_load_deflection.parquet").is_file()


def test_write_record_refuses_a_name_that_leaves_the_folder_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(PathError, match="record name"):
        write_record(out, "../escape_camera", "camera", {"frame": np.arange(3)}, {})
    assert sorted(tmp_path.rglob("*")) == [out]


@pytest.mark.parametrize("loader, doc", [(load_track_spec, TRACK), (load_panel_spec, PANEL)])
def test_a_sidecar_whose_experiment_is_a_path_is_refused_at_load(tmp_path, loader, doc):
    _load(tmp_path, _with(doc, "record", "experiment", "fine"), loader)
    with pytest.raises(SpecError) as info:
        _load(tmp_path, _with(doc, "record", "experiment", "../fine"), loader)
    _refused(info, "record.experiment")


def test_the_default_experiment_the_sidecar_name_is_checked_too(tmp_path):
    path = tmp_path / (" lead" + ".toml")
    path.write_text(toml.dumps(TRACK), encoding="utf-8")
    with pytest.raises(SpecError, match=r"record\.experiment \(by default the sidecar's name\)"):
        load_track_spec(path)


# ----------------------------------------------------------------------- the lens and markers

@PROPERTY
@given(fx=st.floats(1.0, 5000.0), fy=st.floats(1.0, 5000.0),
       entry=st.sampled_from([(0, 0), (1, 0), (1, 1), (2, 0), (2, 1), (2, 2)]),
       value=st.sampled_from([0.0, -1.0, 2.0, 1200.0]))
def test_a_camera_matrix_not_of_a_lens_is_refused_by_name(tmp_path_factory, fx, fy, entry,
                                                          value):
    """OpenCV's form with fx, fy > 0 loads; changing one entry a lens fixes (fx, fy > 0, the
    zero below fx, the bottom row 0 0 1) to another value is refused: that covers a singular
    matrix (fx or fy = 0), a rank-2 one (a row a multiple of another) and a projective one."""
    tmp = tmp_path_factory.mktemp("camera")
    good = [[fx, 0.0, 320.0], [0.0, fy, 240.0], [0.0, 0.0, 1.0]]
    assert _load(tmp, _with(TRACK, "camera", "matrix", good)).camera_matrix is not None
    i, j = entry
    if good[i][j] == value or (value > 0 and (i, j) in ((0, 0), (1, 1))):
        return  # still a lens
    bad = copy.deepcopy(good)
    bad[i][j] = value
    with pytest.raises(SpecError) as info:
        _load(tmp, _with(TRACK, "camera", "matrix", bad))
    _refused(info, "camera.matrix")


def test_fit_homography_names_a_camera_matrix_that_is_no_lens():
    px = [[30.1, 441.2], [611.0, 451.8], [590.7, 58.3], [47.2, 39.0]]
    pm = [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]]
    fit_homography(px, pm, camera_matrix=[[600.0, 0.0, 320.0], [0.0, 600.0, 240.0],
                                          [0.0, 0.0, 1.0]])
    with pytest.raises(HomographyError, match=r"^f: tank: the camera matrix: expected "):
        fit_homography(px, pm, camera_matrix=[[600.0, 0.0, 320.0], [1200.0, 0.0, 640.0],
                                              [0.0, 0.0, 1.0]], where="f: tank")


@pytest.mark.parametrize("distortion, ok", [
    ([-0.1, 0.01, 0.0, 0.0], True), ([-0.3, 0.1, 0.0, 0.0], True), ([0.2, 0.0, 0.0, 0.0], True),
    ([1e6, 0.0, 0.0, 0.0], False), ([-1e3, 1e3, 0.0, 0.0], False),
    ([0.0, 0.0, 1e3, 1e3], False),  # NaN out of the undistortion
])
def test_a_distortion_that_does_not_invert_on_the_known_points_is_refused(tmp_path,
                                                                          distortion, ok):
    """The known points of a 640 x 480 camera (its corners' regions, where distortion is
    largest); the coefficients of real lenses invert within a fraction of a pixel there."""
    doc = _with(TRACK, "camera", "matrix", [[600.0, 0.0, 320.0], [0.0, 600.0, 240.0],
                                            [0.0, 0.0, 1.0]])
    doc["camera"]["distortion"] = distortion
    doc["tank"]["points_px"] = [[30.1, 441.2], [611.0, 451.8], [590.7, 58.3], [47.2, 39.0]]
    spec = _load(tmp_path, doc)
    info = VideoInfo(Path("v.mp4"), 30.0, 640, 480, 100)
    if ok:
        check_against_video(spec, info)
        return
    with pytest.raises(SpecError) as exc:
        check_against_video(spec, info)
    _refused(exc, "camera.distortion")


@pytest.mark.parametrize("dictionary", sorted(DICTIONARY_SIZES))
def test_marker_ids_end_at_the_dictionary_size(dictionary):
    size = DICTIONARY_SIZES[dictionary]
    MarkerLayout((0, size - 1), dictionary=dictionary)
    with pytest.raises(ValueError, match=rf"^markers\.ids: {dictionary} holds ids 0 to "
                                         rf"{size - 1}, got \[{size}\]$"):
        MarkerLayout((0, size), dictionary=dictionary)


# ----------------------------------------------------------------------- against the video

_PERIOD = 1.0 / VIDEO.fps
# (loader, base document, section, key, a value just inside, one just beyond)
_BOUNDS = [
    (load_track_spec, TRACK, "led", "region_px", [60, 40, 64, 48], [60, 40, 65, 48]),
    (load_track_spec, TRACK, "led", "region_px", [60, 40, 64, 48], [60, 40, 64, 49]),
    (load_track_spec, TRACK, "led", "exposure_s", _PERIOD * (1 + EXPOSURE_ROUNDING),
     _PERIOD * (1 + 2 * EXPOSURE_ROUNDING)),
    (load_track_spec, TRACK, "led", "offset_s", 0.33, 1.0 / 3.0),  # the video is 1/3 s
    (load_track_spec, TRACK, "tank", "points_px", [[2.0, 46.0], [64.0, 46.0], [62.0, 2.0],
     [2.0, 2.0]], [[2.0, 46.0], [64.5, 46.0], [62.0, 2.0], [2.0, 2.0]]),
    (load_track_spec, TRACK, "tank", "points_px", [[2.0, 48.0], [62.0, 46.0], [62.0, 2.0],
     [2.0, 2.0]], [[2.0, 48.5], [62.0, 46.0], [62.0, 2.0], [2.0, 2.0]]),
    (load_track_spec, TRACK, "tank", "points_px", [[0.0, 46.0], [62.0, 46.0], [62.0, 2.0],
     [2.0, 0.0]], [[0.0, 46.0], [62.0, 46.0], [62.0, 2.0], [2.0, -0.5]]),
    # 0.3 s at 30 frames/s: 9 frames (fits 10); 0.34 s: 11 frames (the window is odd)
    (load_track_spec, TRACK, "smoothing", "window_s", 0.3, 0.34),
    # the annulus against each edge of the frame alone: left, right, top, bottom
    (load_panel_spec, _with(PANEL, "panel", "pivot_px", [20.0, 24.0]), "panel", "radius_px",
     [5.0, 20.0], [5.0, 20.5]),
    (load_panel_spec, _with(PANEL, "panel", "pivot_px", [44.0, 24.0]), "panel", "radius_px",
     [5.0, 20.0], [5.0, 20.5]),
    (load_panel_spec, _with(PANEL, "panel", "pivot_px", [32.0, 20.0]), "panel", "radius_px",
     [5.0, 20.0], [5.0, 20.5]),
    (load_panel_spec, _with(PANEL, "panel", "pivot_px", [32.0, 28.0]), "panel", "radius_px",
     [5.0, 20.0], [5.0, 20.5]),
    (load_panel_spec, PANEL, "panel", "pivot_px", [20.0, 24.0], [64.0, 24.0]),
    (load_panel_spec, PANEL, "load", "frames", [[0, 4], [5, 9]], [[0, 4], [5, 10]]),
]


@pytest.mark.parametrize("loader, doc, section, key, inside, beyond", _BOUNDS,
                         ids=[f"{b[2]}.{b[3]}-{k}" for k, b in enumerate(_BOUNDS)])
def test_each_value_the_video_bounds_is_refused_just_beyond_its_bound(
        tmp_path, loader, doc, section, key, inside, beyond):
    if key == "pivot_px":  # a pivot at the edge: an annulus that fits about it
        doc = _with(doc, "panel", "radius_px", [1.0, 2.0])
    check_against_video(_load(tmp_path, _with(doc, section, key, inside), loader), VIDEO)
    spec = _load(tmp_path, _with(doc, section, key, beyond), loader)
    with pytest.raises(SpecError) as info:
        check_against_video(spec, VIDEO)
    _refused(info, f"{section}.{key}")


def test_a_blob_area_larger_than_the_frame_is_refused(tmp_path):
    doc = {k: v for k, v in TRACK.items() if k != "markers"}
    check_against_video(_load(tmp_path, _with(doc, "blob", "min_area_px", 64 * 48)), VIDEO)
    with pytest.raises(SpecError) as info:
        check_against_video(_load(tmp_path, _with(doc, "blob", "min_area_px", 64 * 48 + 1)),
                            VIDEO)
    _refused(info, "blob.min_area_px")


@pytest.mark.parametrize("fps, ok", [(FPS_RANGE[0], True), (FPS_RANGE[1], True),
                                     (FPS_RANGE[0] * 0.999, False), (FPS_RANGE[1] * 1.001, False),
                                     (1e9, False), (1e-3, False)])
def test_a_frame_rate_no_camera_films_at_is_refused(tmp_path, fps, ok):
    spec = _load(tmp_path, _with(TRACK, "smoothing", "window_s", 1e-6))
    info = VideoInfo(Path("v.mp4"), fps, 64, 48, 10)
    if ok:
        check_against_video(spec, info)
        return
    with pytest.raises(SpecError, match=r"^v\.mp4: the video's frame rate .* lies outside"):
        check_against_video(spec, info)


# ----------------------------------------------------------------------- render sizes

def test_a_render_is_bounded_by_its_raw_frames():
    w, h = 640, 480
    most = MAX_RENDER_BYTES // (3 * w * h)
    check_frames(most, w, h, "r")
    for frames in (most + 1, float("inf"), float("nan")):
        with pytest.raises(ValueError, match=r"^r: .* frames of 640 x 480 px .* at most 16 GiB"):
            check_frames(frames, w, h, "r")


@pytest.mark.parametrize("args, text", [
    (["--lead", "1e9"], "--lead 1e+09 s and --duration 6 s: "),
    (["--duration", "1e7"], "--lead 0.5 s and --duration 1e+07 s: "),
    (["--lead", "nan"], "--lead must be a finite time"),
    (["--duration", "inf"], "--lead must be a finite time"),
])
def test_render_swim_refuses_a_film_too_large_before_anything_runs(tmp_path, args, text):
    out = tmp_path / "out"
    result = CliRunner().invoke(cli.app, ["render-swim", "--out", str(out), *args],
                                prog_name="foldfin")
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"error: {text}") and result.stderr.count("\n") == 1
    assert not out.exists()
    assert TankCamera().fps == 30.0  # the frames the messages count are the tank camera's
