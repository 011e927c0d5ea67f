"""Sub-pixel refinement of the known points on a rendered frame (``[homography] refine``):
perturbed clicks come back onto the checker targets the renderer draws at the tank's corners
and mid-sides; a window that holds no corner is refused, naming the point."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.video.homography import HomographyError, apply, refine_points
from foldfin.video.render import TankCamera
from foldfin.video.source import open_video
from foldfin.video.track import reference_frame

CAMERA = TankCamera()  # the camera of the test videos (tests/video/conftest.py)
TRUE_PX = apply(CAMERA.tank_to_image(), CAMERA.known_points_m())


@pytest.fixture(scope="module")
def grey(swim_video):
    return reference_frame(open_video(swim_video.video))


def test_refinement_recovers_the_points_from_perturbed_clicks(grey, rng):
    clicks = TRUE_PX + rng.uniform(-2.5, 2.5, TRUE_PX.shape)  # up to 3.5 px off
    refined = refine_points(grey, clicks, CAMERA.known_points_m(), window_px=5)
    error = np.linalg.norm(refined.points_px - TRUE_PX, axis=1)
    # the saddle point of an anti-aliased checker, rendered exactly, would be found to a few
    # hundredths of a pixel; the codec quantises the targets' 200-level edges in its 8 x 8
    # blocks (ringing that the median of 9 frames does not average out), the uneven light
    # tilts the squares' levels: measured 0.07 px RMS, 0.11 px at worst, from any start within
    # 3.5 px. Bounds: 0.1 px RMS, a third of the 0.3 px click error the refinement replaces,
    # and 0.2 px on each point
    assert np.sqrt(np.mean(error ** 2)) < 0.1 and np.max(error) < 0.2
    assert np.allclose(refined.moved_px, np.linalg.norm(refined.points_px - clicks, axis=1))


def test_the_refined_homography_halves_the_residual(swim_video):
    from foldfin.video import load_track_spec
    from foldfin.video.track import homography_of

    spec = load_track_spec(swim_video.sidecar)  # the renderer writes refine = true
    assert spec.refine and spec.refine_window_px == 5
    info = open_video(swim_video.video)
    clicked, refined = homography_of(spec), homography_of(spec, info)
    assert clicked.moved_px is None and refined.moved_px.shape == (8,)
    # 0.3 px clicks leave ~0.2 px RMS residual (8 points, 8 dof left); points refined to
    # < 0.1 px leave less than half of that
    assert refined.rms_px < 0.5 * clicked.rms_px


@pytest.mark.parametrize(("tank_m", "why"), [
    ((1.125, 1.125), "grey levels span"),                # the middle of a floor tile: flat
    ((0.875, 0.0), "gradients run one way, an edge"),    # the rim's edge, between targets
])
def test_a_window_without_a_corner_is_refused_naming_the_point(grey, tank_m, why):
    points_m = np.vstack([CAMERA.known_points_m()[:3], [tank_m]])
    points_px = np.vstack([TRUE_PX[:3], apply(CAMERA.tank_to_image(), [tank_m])])
    with pytest.raises(HomographyError) as info:
        refine_points(grey, points_px, points_m, where="v.toml: tank")
    line = str(info.value)
    assert "\n" not in line and line.startswith("v.toml: tank.points_px[4] (")
    assert f"the point [{tank_m[0]:g}, {tank_m[1]:g}] m" in line
    assert "no corner to refine on within 5 px" in line and why in line


def test_a_window_reaching_outside_the_image_is_refused(grey):
    points = TRUE_PX.copy()
    points[2] = (636.0, 452.0)
    with pytest.raises(HomographyError, match=r"points_px\[3\] .*reaches outside the 640 x "
                                              "480 image"):
        refine_points(grey, points, CAMERA.known_points_m())


def test_a_click_off_by_more_than_the_window_is_refused_not_snapped_elsewhere(grey):
    points = TRUE_PX.copy()
    points[1] += (8.0, 2.0)  # the checker's centre out of the 5 px window, its outer corner in
    with pytest.raises(HomographyError, match=r"points_px\[2\] .*is no checker centre or cross "
                                              r"\(symmetry under a half turn"):
        refine_points(grey, points, CAMERA.known_points_m())
