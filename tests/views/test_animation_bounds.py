"""An animation's size is bounded before anything is simulated or drawn
(``views.animate.check_animation``): its frame count (``MAX_FRAMES``) and the memory its
writer would hold (a GIF keeps every frame), against the limit of one run."""

from __future__ import annotations

import numpy as np
import pytest
from refusals import assert_refused
from studies_app import invoke

from foldfin.cli import common
from foldfin.config.params import Config
from foldfin.model import scenario
from foldfin.result import Result
from foldfin.views import animate as anim


@pytest.fixture
def nothing_runs(monkeypatch):
    monkeypatch.setattr(common, "simulate", lambda *a, **k: pytest.fail("simulated"))
    monkeypatch.setattr(anim, "render_frame", lambda *a, **k: pytest.fail("drew a frame"))


def test_the_frame_count_is_bounded_and_a_count_no_int_holds_is_refused():
    assert anim.frame_count(20.0, 20.0, 1.0) == 401
    assert anim.frame_count(anim.MAX_FRAMES / 20.0, 20.0, 1.0) == anim.MAX_FRAMES + 1
    for speedup in (1e-6, 5e-324):  # 4e8 frames; an infinite count (int() would overflow)
        with pytest.raises(ValueError, match=r"^speedup: .* frames of the 20 s run at 20 fps, "
                                             r"more than 100000 .* at least 0\.004"):
            anim.frame_count(20.0, 20.0, speedup)


def test_a_gif_holds_every_frame_and_an_mp4_one():
    gif = anim.animation_memory(100, 640, 480, ".gif")
    mp4 = anim.animation_memory(100, 640, 480, ".mp4")
    assert gif - mp4 == 100 * 640 * 480
    assert mp4 == 100 * anim.FRAME_INDEX_BYTES + 12 * 640 * 480
    assert anim.animation_memory(100, 640, 480, ".GIF") == gif


def test_the_memory_limit_decides_exactly():
    need = int(anim.animation_memory(401, 640, 480, ".gif"))
    assert anim.check_animation(20.0, 20.0, 1.0, 640, 480, ".gif", max_bytes=need) == 401
    with pytest.raises(ValueError, match=r"^size: 401 frames of 640x480 \(the 20 s run at 20 "
                       r"fps, speedup 1\.0\) as a \.gif would need 121 MiB; the limit is .* "
                       r"FOLDFIN_MAX_RUN_MEMORY .* or write an \.mp4"):
        anim.check_animation(20.0, 20.0, 1.0, 640, 480, ".gif", max_bytes=need - 1)


def test_the_default_animation_is_far_inside_the_default_limit():
    # 401 frames of 640x480 as a GIF: some 120 MiB, well under the 8 GiB cap
    assert anim.animation_memory(401, 640, 480, ".gif") < scenario.DEFAULT_MEMORY_CAP / 50


def test_the_library_refuses_before_drawing(tmp_path, nothing_runs):
    t = np.arange(3) * 0.05
    names = ("X", "Y", "psi", "v_x", "v_y", "omega_z", "theta_L", "theta_R")
    result = Result(t, {k: np.zeros(3) for k in names}, config=Config())
    with pytest.raises(ValueError, match=r"^speedup: 1e-09 gives 1e\+09 frames of the 0\.1 s run"):
        anim.animate(result, tmp_path / "run.gif", fps=10.0, speedup=1e-9)
    assert not (tmp_path / "run.gif").exists()


@pytest.mark.parametrize(("args", "needles"), [
    (["--speedup", "1e-6"], ["speedup: 1e-06 gives 4e+08 frames", "more than 100000"]),
    (["--speedup", "5e-324"], ["speedup:", "inf frames"]),
    (["--speedup", "0.01", "--size", "4096x4096"], ["size: 40001 frames of 4096x4096",
                                                    "625 GiB", "FOLDFIN_MAX_RUN_MEMORY"]),
])
def test_the_command_refuses_a_huge_animation_before_simulating(tmp_path, monkeypatch,
                                                                nothing_runs, args, needles):
    monkeypatch.chdir(tmp_path)
    assert_refused(invoke("animate", "--out", "run.gif", *args), *needles, where=tmp_path)
