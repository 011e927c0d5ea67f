"""Tests of ``foldfin animate``: frames rendered for known poses, files, command-line input.

Frames are rendered at a fixed scale of 1000 px/m (1 px = 1 mm), centred on the world origin,
without supersampling, so that the geometry of the paper's robot (a = 160 mm, b = 26 mm,
shafts at (34, +-32) mm, hinge bars to L_0 + L = 95 mm) lands on known pixels.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image
from refusals import assert_refused as assert_one_line_error
from studies_app import invoke

from foldfin.cli import common
from foldfin.config.params import Config
from foldfin.result import Result
from foldfin.views import animate as anim

W, H, SCALE = 640, 480, 1000.0
REST = {"X": 0.0, "Y": 0.0, "psi": 0.0, "v_x": 0.1, "v_y": 0.0, "omega_z": 0.0,
        "theta_L": -math.pi / 2, "gamma_L1": 0.0, "gamma_L2": 0.0,
        "theta_R": math.pi / 2, "gamma_R1": 0.0, "gamma_R2": 0.0,
        "thrust_L": 0.0, "thrust_R": 0.0}


def pose_result(n: int = 3, dt: float = 0.05, **channels) -> Result:
    """A result holding the same pose (REST, updated by ``channels``) at every sample."""
    t = np.arange(n) * dt
    values = {}
    for name, default in REST.items():
        value = np.asarray(channels.get(name, default), dtype=float)
        values[name] = np.broadcast_to(value, (n,)).copy()
    return Result(t, values, config=Config())


def frame(result: Result, i: int = 0, **kwargs) -> np.ndarray:
    options = {"width": W, "height": H, "scale": SCALE, "center": (0.0, 0.0),
               "supersample": 1, "minimap": False, "text": False}
    options.update(kwargs)
    return anim.render_frame(result, i, **options)


def px(x: float, y: float) -> tuple[int, int]:
    """(row, column) of the world point (x, y) m in a frame of :func:`frame`."""
    return int(round(H / 2 - y * SCALE)), int(round(W / 2 + x * SCALE))


def colour_at(image: np.ndarray, x: float, y: float) -> tuple[int, ...]:
    row, col = px(x, y)
    return tuple(int(c) for c in image[row, col])


def is_colour(image: np.ndarray, x: float, y: float, name: str, tol: int = 12) -> bool:
    return max(abs(a - b) for a, b in zip(colour_at(image, x, y), anim.COLOURS[name])) <= tol


def saturated(image: np.ndarray) -> np.ndarray:
    """Pixels with a strong colour: only the panels (and path, thrust) are saturated."""
    rgb = image.astype(int)
    return (rgb.max(axis=2) - rgb.min(axis=2)) > 60


# --------------------------------------------------------------------------- frames

def test_frame_shape_dtype_and_purity():
    result = pose_result()
    a = anim.render_frame(result, 1)
    b = anim.render_frame(result, 1)
    assert a.shape == (480, 640, 3) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    with pytest.raises(IndexError):
        anim.render_frame(result, 3)


def test_body_pixels_where_the_pose_puts_them():
    image = frame(pose_result())
    # on the long axis, inside a = 0.16 m; off it beyond b = 0.026 m: background
    for x in (-0.12, -0.05, 0.01, 0.12):
        assert is_colour(image, x, 0.004, "body"), (x, colour_at(image, x, 0.004))
    assert is_colour(image, 0.01, 0.06, "background")
    assert is_colour(image, 0.19, 0.004, "background")  # beyond the nose
    # heading 90 deg: the body lies along world y
    turned = frame(pose_result(psi=math.pi / 2))
    assert is_colour(turned, 0.004, 0.12, "body")
    assert not is_colour(turned, 0.12, 0.004, "body")
    # moved to X = 0.2 m (camera fixed at the origin)
    moved = frame(pose_result(X=0.2))
    assert is_colour(moved, 0.2 + 0.1, 0.004, "body")
    assert is_colour(moved, -0.13, 0.004, "background")


def test_camera_follows_the_robot_by_default():
    result = pose_result(X=1.5, Y=-0.7)
    image = anim.render_frame(result, 0, width=W, height=H, scale=SCALE, supersample=1,
                              minimap=False, text=False)
    centre = tuple(int(c) for c in image[H // 2, W // 2 + 10])
    assert max(abs(a - b) for a, b in zip(centre, anim.COLOURS["body"])) <= 12


def test_fin_pixels_move_with_theta():
    half = 0.015 + 0.080 / 2  # hinge-bar point midway along the panels
    at_90 = frame(pose_result(theta_R=math.pi / 2))
    at_45 = frame(pose_result(theta_R=math.pi / 4))
    # theta_R = 90 deg: u = (0, -1), the right fin points straight out to the right
    p90 = (0.034, -0.032 - half)
    # theta_R = 45 deg: u = -(cos 45, sin 45), swept back
    p45 = (0.034 - half / math.sqrt(2), -0.032 - half / math.sqrt(2))
    assert is_colour(at_90, *p90, "hinge", tol=40)
    assert not is_colour(at_45, *p90, "hinge", tol=40)
    assert is_colour(at_45, *p45, "hinge", tol=40)
    assert not is_colour(at_90, *p45, "hinge", tol=40)
    # the left fin did not move
    p_left = (0.034, 0.032 + half)
    assert is_colour(at_90, *p_left, "hinge", tol=40)
    assert is_colour(at_45, *p_left, "hinge", tol=40)
    changed = np.any(at_90 != at_45, axis=2)
    assert changed[H // 2:, :].sum() > 100 and changed[:H // 2 - 40, :].sum() == 0


def test_folded_panel_covers_more_pixels_than_an_open_one():
    open_ = saturated(frame(pose_result()))
    folded = saturated(frame(pose_result(gamma_R1=-math.radians(85),
                                         gamma_R2=math.radians(85))))
    # the right fin's trapezoid: 80 mm span, 10-40 mm chord -> about 2000 px at 1 px/mm
    right = slice(H // 2, H)
    assert folded[right].sum() > 1500
    assert folded[right].sum() > 5 * open_[right].sum()
    # gamma_R1 = -85 deg: panel 1 reaches -sin(gamma_R1) d(l) > 0 along n_H = (1, 0)
    # (theta_R = 90 deg), and panel 2 +sin(gamma_R2) d(l) > 0: both lie ahead of the hinge bar
    rows, cols = np.nonzero(folded[right])
    assert np.median(cols) > W / 2 + 0.034 * SCALE
    # the left fin stayed open: no large saturated area above the body
    assert folded[:H // 2].sum() == open_[:H // 2].sum()


def test_thrust_arrow_along_the_hinge_normal():
    red = np.array(anim.COLOURS["thrust"])

    def red_pixels(image):
        return np.nonzero(np.abs(image.astype(int) - red).max(axis=2) <= 30)

    without = frame(pose_result(thrust_R=1.0), thrust_arrows=False)
    assert red_pixels(without)[0].size == 0
    image = frame(pose_result(thrust_R=1.0), thrust_arrows=True, thrust_scale=0.05)
    rows, cols = red_pixels(image)
    assert rows.size > 30
    # n_H = (sin 90, -cos 90) = (1, 0): the arrow starts on the right fin, points forward
    base_col = W / 2 + 0.034 * SCALE
    assert cols.min() >= base_col - 5 and cols.max() > base_col + 0.04 * SCALE
    assert rows.min() > H / 2  # on the right (y < 0) side


def test_text_overlay_prints_time_and_speed():
    result = pose_result(n=40)
    box = (slice(0, 70), slice(0, 260))
    plain = frame(result, 0)
    text0 = frame(result, 0, text=True)
    text30 = frame(result, 30, text=True)
    dark = (text0[box].astype(int).max(axis=2) < 80).sum()
    assert dark > 50
    assert (plain[box].astype(int).max(axis=2) < 80).sum() == 0
    assert np.any(text0[box] != text30[box])  # t = 0.00 s vs t = 1.50 s


def test_minimap_shows_the_whole_path():
    t = np.linspace(0, 2, 41)
    result = pose_result(n=41, X=0.1 * t)
    with_map = anim.render_frame(result, 20, width=W, height=H, supersample=1, text=False)
    without = anim.render_frame(result, 20, width=W, height=H, supersample=1, text=False,
                                minimap=False)
    corner = (slice(H - H // 4 - 8, H), slice(W - H // 4 - 8, W))
    assert np.any(with_map[corner] != without[corner])


# --------------------------------------------------------------------------- files

def test_frame_indices():
    t = np.arange(0, 2.0 + 1e-9, 0.005)
    idx = anim.frame_indices(t, fps=10, speedup=1)
    assert idx.size == 21
    assert np.allclose(t[idx], np.arange(21) * 0.1)
    assert anim.frame_indices(t, fps=10, speedup=2).size == 11
    with pytest.raises(ValueError):
        anim.frame_indices(t, fps=0)


def test_gif_has_the_right_number_of_frames(tmp_path):
    t = np.arange(0, 2.0 + 1e-9, 0.01)
    result = pose_result(n=t.size, dt=0.01, theta_R=math.pi / 2 + 0.5 * np.sin(2 * np.pi * t))
    path = tmp_path / "run.gif"
    n = anim.animate(result, path, fps=10, speedup=1, width=160, height=120)
    assert n == 21
    with Image.open(path) as gif:
        assert gif.n_frames == 21
        assert gif.size == (160, 120)
        assert gif.info["duration"] == 100


def test_mp4(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    try:
        anim.ffmpeg_exe()
    except anim.MP4Unavailable:
        pytest.skip("imageio-ffmpeg has no ffmpeg here")
    path = tmp_path / "run.mp4"
    result = pose_result(n=101, dt=0.01)
    assert anim.animate(result, path, fps=10, width=160, height=120) == 11
    assert path.stat().st_size > 1000
    assert b"ftyp" in path.read_bytes()[:64]


def test_bad_extension_is_refused(tmp_path):
    with pytest.raises(ValueError, match="gif"):
        anim.animate(pose_result(), tmp_path / "run.avi")


# --------------------------------------------------------------------------- CLI



@pytest.mark.parametrize("args, needles", [
    (["--out", "run.avi"], [".gif", ".mp4"]),
    (["--out", "run.gif", "--fps", "0"], ["--fps"]),
    (["--out", "run.gif", "--speedup", "-1"], ["--speedup"]),
    (["--out", "run.gif", "--speedup", "abc"], ["--speedup"]),
    (["--out", "run.gif", "--size", "10x10"], ["--size"]),
    (["--out", "run.gif", "--frequency", "abc"], ["frequency", "abc"]),
    (["--out", "run.gif", "--duration", "0.5"], ["too short"]),
    (["--out", "run.gif", "--fin", "T9"], ["T9"]),
    (["--out", "run.gif", "--set", "body.nokey=1"], ["body.nokey"]),
    (["--fps", "10"], ["--out"]),
])
def test_animate_bad_input_exits_2(tmp_path, monkeypatch, args, needles):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("simulated"))
    assert_one_line_error(invoke("animate", *args), *needles)


def test_mp4_without_ffmpeg_exits_2(tmp_path, monkeypatch):
    def missing():
        raise anim.MP4Unavailable("MP4 needs an ffmpeg from the Python package imageio-ffmpeg")

    monkeypatch.setattr(anim, "ffmpeg_exe", missing)
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("simulated"))
    assert_one_line_error(invoke("animate", "--out", str(tmp_path / "run.mp4")),
                          "imageio-ffmpeg")
    assert not (tmp_path / "run.mp4").exists()


def test_animate_command_writes_a_gif(tmp_path):
    path = tmp_path / "out" / "run.gif"
    result = invoke("animate", "--frequency", "2", "--duration", "2", "--fps", "5",
                    "--size", "200x150", "--thrust-arrows", "--out", str(path))
    assert result.exit_code == 0, (result.stdout, result.stderr)
    assert "11 frames" in result.stdout
    with Image.open(path) as gif:
        assert gif.n_frames == 11 and gif.size == (200, 150)
