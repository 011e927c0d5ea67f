"""Synthetic videos for the tracker and video-command tests, rendered once per test session
(and worker), registered for every test folder by ``tests/conftest.py``.

The run is :mod:`video_cases`' analytic arc; the camera, markers, LED, noise, blur and codec are
:mod:`foldfin.video.render`'s defaults: the same as the benchmark's. A test that asks for one
is skipped without the ``[video]`` extra (OpenCV).
"""

from __future__ import annotations

import pytest
from video_cases import CONDITIONS, LEAD_S, OCCLUDED, Run, geometry

NEEDS_OPENCV = "the video tests need the [video] extra (OpenCV)"


@pytest.fixture(scope="session")
def swim_video(tmp_path_factory: pytest.TempPathFactory):
    """A marked robot, the LED on at 0.3 s, the markers hidden in frames 40 and 41."""
    pytest.importorskip("cv2", reason=NEEDS_OPENCV)
    from foldfin.video.render import render_swim

    folder = tmp_path_factory.mktemp("swim")
    return render_swim(Run(), folder / "swim.mp4", geometry=geometry(), lead_s=LEAD_S, seed=1,
                       occlude=OCCLUDED, origin_m=(1.2, 0.7),
                       sidecar={"record": {"experiment": "arc"}, "conditions": CONDITIONS})


@pytest.fixture(scope="session")
def blob_video(tmp_path_factory: pytest.TempPathFactory):
    """The same arc, an unmarked robot."""
    pytest.importorskip("cv2", reason=NEEDS_OPENCV)
    from foldfin.video.render import render_swim

    folder = tmp_path_factory.mktemp("blob")
    return render_swim(Run(), folder / "blob.mp4", geometry=geometry(), markers=None,
                       lead_s=LEAD_S, seed=2, origin_m=(1.2, 0.7),
                       sidecar={"conditions": CONDITIONS})


@pytest.fixture(scope="session")
def decay_video(tmp_path_factory: pytest.TempPathFactory):
    """A free decay of the example's fin A, 1 s at 240 fps; returns (video, sidecar)."""
    pytest.importorskip("cv2", reason=NEEDS_OPENCV)
    from foldfin.config.params import FinPanel
    from foldfin.identification.synthetic import BENCH_FINS
    from foldfin.video.render import free_decay_motion, render_panel

    k, _, b = BENCH_FINS["A"]
    j = FinPanel().inertia_about_joint
    motion = free_decay_motion(stiffness=k, damping=b, inertia=j, duration_s=1.0,
                               conditions={"fin": "A", "joint_side": "soft",
                                           "panel_inertia_kg_m2": j})
    folder = tmp_path_factory.mktemp("decay")
    sidecar = render_panel(motion, folder / "A_free_decay.mp4", seed=3)
    return folder / "A_free_decay.mp4", sidecar
