"""The homography from known points: exact on exact points, its residual, the lens, and the
points that give none."""

from __future__ import annotations

import numpy as np
import pytest

from foldfin.video.homography import HomographyError, apply, fit_homography

TANK = np.array([[0, 0], [1.5, 0], [3, 0], [3, 1], [3, 2], [1.5, 2], [0, 2], [0, 1]], float)
H_TRUE = np.array([[190.0, -6.0, 30.0], [4.0, -200.0, 441.0], [0.004, 0.01, 1.0]])
"""Tank m -> image px: a perspective (the last row is not (0, 0, 1))."""


def test_exact_points_give_the_homography_and_no_residual():
    px = apply(H_TRUE, TANK)
    h = fit_homography(px, TANK)
    # exact points fit exactly, to the stopping tolerance of OpenCV's Levenberg-Marquardt
    # refinement (5e-8 m measured): a micron is 1/5000 of a pixel
    assert np.max(np.abs(h.to_tank(px) - TANK)) < 1e-6
    assert h.rms_m < 1e-6 and h.rms_px < 1e-3
    assert np.allclose(h.to_image(TANK), px, atol=1e-3)
    inner = np.array([[0.7, 0.4], [2.2, 1.9]])
    assert np.allclose(h.to_tank(apply(H_TRUE, inner)), inner, atol=1e-6)


def test_the_residual_reports_the_click_error(rng):
    px = apply(H_TRUE, TANK)
    noisy = px + rng.normal(0.0, 0.5, px.shape)
    h = fit_homography(noisy, TANK)
    # 8 points and 8 parameters of H: 16 coordinates, 8 degrees of freedom left, so the RMS
    # residual is about sqrt(8/16) = 0.7 of the 0.5 px click error; 0.15-0.6 px covers the
    # spread of 16 squared normal draws
    assert 0.15 < h.rms_px < 0.6
    assert h.residual_px.shape == (8,) and h.residual_m.shape == (8,)
    scale = h.scale_px_per_m(px[0])  # ~190-200 px/m near the origin
    assert 150 < scale < 250
    assert h.rms_m == pytest.approx(h.rms_px / 200, rel=0.4)


def test_the_lens_is_undone_before_the_fit():
    import cv2

    k = np.array([[500.0, 0, 320.0], [0, 500.0, 240.0], [0, 0, 1]])
    d = np.array([-0.25, 0.08, 0.001, -0.0005])
    ideal = apply(H_TRUE, TANK)
    norm = (ideal - k[:2, 2]) / 500.0
    pts3 = np.column_stack([norm, np.ones(len(norm))])
    distorted, _ = cv2.projectPoints(pts3, np.zeros(3), np.zeros(3), k, d)
    distorted = distorted.reshape(-1, 2)
    assert np.max(np.abs(distorted - ideal)) > 5  # the lens moves the corners by pixels
    h = fit_homography(distorted, TANK, camera_matrix=k, distortion=d)
    # undistortPoints iterates to ~1e-3 px here: 1e-4 m is a twentieth of a pixel
    assert h.rms_m < 1e-4
    without = fit_homography(distorted, TANK)
    assert without.rms_m > 20 * h.rms_m


@pytest.mark.parametrize(("px", "pm", "needle"), [
    (TANK[:3] * 100, TANK[:3], "3 known point(s); a homography needs at least 4"),
    (TANK[:4] * 100, TANK[:5], "4 pixel points but 5 tank points"),
    ([[0, 0], [100, 0], [200, 0], [0, 100]], [[0, 0], [1, 0], [2, 0.001], [0, 1]],
     "points 1, 2 and 3 lie on one line"),
    ([[0, 0], [1, 1], [2, 2], [3, 3], [4, 4]], TANK[:5], "all lie on one line"),
    ([[0, 0], [1]], TANK[:2], "expected lists"),
])
def test_points_that_give_no_homography_are_refused_in_one_line(px, pm, needle):
    with pytest.raises(HomographyError) as info:
        fit_homography(px, pm, where="v.toml: tank")
    message = str(info.value)
    assert needle in message and message.startswith("v.toml: tank: ") and "\n" not in message
