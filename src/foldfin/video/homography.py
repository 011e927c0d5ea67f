"""Pixels to tank metres: a plane-to-plane homography from known points, with the lens.

The sidecar of a video gives four or more points whose pixel coordinates ``(u, v)`` (image
columns right, rows down) and tank coordinates ``(x, y)`` (m, right-handed: ``y`` up) are
known: the tank's corners, marks on its rim. :func:`fit_homography` undistorts the pixels
with the camera matrix and distortion coefficients when they are given (OpenCV's model:
``k1 k2 p1 p2 [k3 ...]``), fits the 3 x 3 matrix ``H`` with ``[x y 1] ~ H [u v 1]`` by least
squares (the direct linear transform, refined by Levenberg-Marquardt on the reprojection
error; ``cv2.findHomography``, method 0), and reports the residual of every point in metres
and in pixels. A homography maps one plane: the points and the markers must lie in it (the
water surface, where the markers ride), or the height difference shows as parallax.

Points that give no homography (fewer than four, three of them on one line, a fit that is not
invertible) raise :class:`HomographyError` with one line naming them.

:func:`refine_points` moves clicked points onto the corner feature (a checker corner, a cross)
within a window of each in an image of the tank (``[homography] refine``), to a fraction of
the error a person's click leaves; a point with no corner in its window is refused, named.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.video.opencv import cv2

__all__ = ["LENS_ROUND_TRIP_PX", "REFINE_WINDOW_PX", "Homography", "HomographyError",
           "Refinement", "fit_homography", "lens_problem", "lens_round_trip_px",
           "refine_points"]

LENS_ROUND_TRIP_PX = 3.0
"""How far a known point may move when undistorted and distorted again, px: OpenCV's iterative
undistortion leaves up to about 1 px at the corner of a strongly distorted frame (k1 = -0.4),
while distortion coefficients no lens has (k1 = 1e6) move the points by hundreds of pixels or
to NaN."""

REFINE_WINDOW_PX = 5
"""Default half side of the window a known point is refined in, px (an 11 x 11 window):
recovers a click up to about 3 px off while staying inside a checker square of 8 px or more
(the renderer's 60 mm targets are 11 px)."""
_CONVERGED_PX = 0.05
"""A refinement restarted from its own result must stay within this, px (cornerSubPix stops
at 0.01 px steps; a saddle point it found moves less, a drift along an edge more)."""
_MIN_CONTRAST_DN = 40.0
"""The window's grey levels must span this much (a checker target spans ~200 levels, the
floor's tile grid 16, sensor noise a few)."""
_MIN_SYMMETRY = 0.9
"""The window about the refined point must correlate (normalised) with itself turned half a
turn: a checker's centre and a cross are symmetric so (0.99 at the renderer's targets), a
target's outer corner or edge, where a click more than the window off settles, is not (0.83 at
most), nor an L corner (-0.4: a bare tank corner, which the floor's edge biases by 0.3 px)."""
_MIN_ISOTROPY = 0.2
"""The smaller eigenvalue of the window's gradient structure tensor over the larger: ~1 at a
checker corner or a cross, ~0.5 at an L corner, below 0.05 along an edge."""


class HomographyError(ValueError):
    """Known points that do not determine a homography; the message is one line."""


@dataclass(frozen=True)
class Homography:
    """The map from image pixels to tank metres, and how well the known points fit it."""

    matrix: np.ndarray
    """3 x 3, tank ``[x, y, 1]`` ~ ``matrix @ [u, v, 1]`` (undistorted pixels)."""
    camera_matrix: np.ndarray | None
    """3 x 3 intrinsic matrix (px), or None: the pixels are taken as undistorted."""
    distortion: np.ndarray | None
    """OpenCV distortion coefficients ``k1 k2 p1 p2 [k3 ...]``, or None."""
    residual_m: np.ndarray
    """Distance between each known point and its mapped pixel, m."""
    residual_px: np.ndarray
    """The same, in pixels (the tank point mapped back into the image)."""
    moved_px: np.ndarray | None = None
    """How far the refinement on the image moved each known point from its click, px; None:
    the points were taken as given."""

    @property
    def rms_m(self) -> float:
        """RMS residual of the known points, m."""
        return float(np.sqrt(np.mean(self.residual_m ** 2)))

    @property
    def rms_px(self) -> float:
        """RMS residual of the known points, px."""
        return float(np.sqrt(np.mean(self.residual_px ** 2)))

    def undistort(self, pixels: Any) -> np.ndarray:
        """``(n, 2)`` pixels with the lens distortion removed (unchanged without a lens)."""
        px = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        if self.camera_matrix is None or px.size == 0:
            return px
        out = cv2().undistortPoints(px.reshape(-1, 1, 2), self.camera_matrix, self.distortion,
                                    P=self.camera_matrix)
        return out.reshape(-1, 2)

    def to_tank(self, pixels: Any) -> np.ndarray:
        """``(n, 2)`` pixels to ``(n, 2)`` tank metres."""
        return apply(self.matrix, self.undistort(pixels))

    def to_image(self, points_m: Any) -> np.ndarray:
        """``(n, 2)`` tank metres to undistorted pixels."""
        return apply(np.linalg.inv(self.matrix), np.asarray(points_m, dtype=np.float64))

    def scale_px_per_m(self, pixel: Sequence[float]) -> float:
        """Local scale at ``pixel``: the square root of the Jacobian's determinant, px/m."""
        u, v = float(pixel[0]), float(pixel[1])
        h = 0.5
        p = self.to_tank([[u - h, v], [u + h, v], [u, v - h], [u, v + h]])
        jac = np.column_stack([(p[1] - p[0]) / (2 * h), (p[3] - p[2]) / (2 * h)])
        return 1.0 / math.sqrt(abs(float(np.linalg.det(jac))))


def apply(matrix: np.ndarray, points: Any) -> np.ndarray:
    """``(n, 2)`` points through the 3 x 3 projective ``matrix``."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    q = p @ matrix[:, :2].T + matrix[:, 2]
    return q[:, :2] / q[:, 2:3]


def _collinear_triple(points: np.ndarray, tol: float) -> tuple[int, int, int] | None:
    n = len(points)
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                a, b, c = points[i], points[j], points[k]
                u, w = b - a, c - a
                area = abs(float(u[0] * w[1] - u[1] * w[0]))
                span = max(float(np.linalg.norm(b - a)), float(np.linalg.norm(c - a)),
                           float(np.linalg.norm(c - b)))
                if area <= tol * span * span:
                    return i, j, k
    return None


def lens_problem(camera_matrix: Any) -> str | None:
    """What keeps ``camera_matrix`` from being a lens, or None: OpenCV's form
    ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]`` with ``fx, fy > 0`` and finite entries is the only
    one a lens has, and it is invertible (its determinant is ``fx fy``), so a singular or
    rank-deficient matrix is named here rather than by the undistortion's SVD."""
    k = np.asarray(camera_matrix, dtype=np.float64)
    if k.shape != (3, 3) or not np.isfinite(k).all() or not (k[0, 0] > 0 and k[1, 1] > 0) \
            or k[1, 0] != 0 or list(k[2]) != [0.0, 0.0, 1.0]:
        return (f"expected [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0 (an "
                f"invertible lens), got {k.tolist()}")
    return None


def lens_round_trip_px(camera_matrix: Any, distortion: Any, points_px: Any) -> np.ndarray:
    """``(n,)`` distance, px, between each of ``points_px`` and itself undistorted and distorted
    again by the lens (``inf`` where that is not finite): a lens model that cannot be inverted
    on the points moves them (see :data:`LENS_ROUND_TRIP_PX`). ``camera_matrix`` must pass
    :func:`lens_problem`."""
    k = np.asarray(camera_matrix, dtype=np.float64)
    d = np.asarray(distortion if distortion is not None else [], dtype=np.float64)
    px = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
    und = Homography(np.eye(3), k, d, np.zeros(0), np.zeros(0)).undistort(px)
    rays = np.linalg.solve(k, np.column_stack([und, np.ones(len(und))]).T).T
    back, _ = cv2().projectPoints(rays.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), k, d)
    moved = np.linalg.norm(back.reshape(-1, 2) - px, axis=1)
    return np.where(np.isfinite(moved), moved, np.inf)


def fit_homography(points_px: Any, points_m: Any, *, camera_matrix: Any = None,
                   distortion: Any = None, where: str = "points") -> Homography:
    """The homography that maps ``points_px`` onto ``points_m`` (``(n, 2)`` each, n >= 4).

    ``where`` starts every message (the sidecar and its key). Raises :class:`HomographyError`
    for fewer than four points, lists of different lengths, non-finite values, a degenerate
    set (no four points in general position), a camera matrix that is no lens
    (:func:`lens_problem`) or a fit that is singular.
    """
    try:
        px = np.asarray(points_px, dtype=np.float64)
        pm = np.asarray(points_m, dtype=np.float64)
    except (TypeError, ValueError):  # ragged or non-numeric lists
        px = pm = np.zeros(0)
    if px.ndim != 2 or px.shape[1:] != (2,) or pm.ndim != 2 or pm.shape[1:] != (2,):
        raise HomographyError(f"{where}: expected lists of [u, v] pixels and [x, y] metres")
    if len(px) != len(pm):
        raise HomographyError(f"{where}: {len(px)} pixel points but {len(pm)} tank points; "
                              "give one of each per known point")
    if len(px) < 4:
        raise HomographyError(f"{where}: {len(px)} known point(s); a homography needs at "
                              "least 4 (the tank's corners, or marks on its rim)")
    if not (np.isfinite(px).all() and np.isfinite(pm).all()):
        raise HomographyError(f"{where}: non-finite coordinates")
    k = None if camera_matrix is None else np.asarray(camera_matrix, dtype=np.float64)
    problem = None if k is None else lens_problem(k)
    if problem is not None:
        raise HomographyError(f"{where}: the camera matrix: {problem}")
    d = None if k is None else np.asarray(distortion if distortion is not None else [],
                                          dtype=np.float64)
    lens = Homography(np.eye(3), k, d, np.zeros(0), np.zeros(0))
    und = lens.undistort(px)
    for name, pts in (("pixel", und), ("tank", pm)):
        triple = _collinear_triple(pts, 1e-3) if len(pts) == 4 else None
        if triple is not None or np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9) < 2:
            which = "all lie on one line" if triple is None else \
                f"{triple[0] + 1}, {triple[1] + 1} and {triple[2] + 1} lie on one line"
            raise HomographyError(f"{where}: the {name} points give no homography (points "
                                  f"{which}); give four or more points, no three on a line")
    matrix, _ = cv2().findHomography(und, pm, 0)
    if matrix is None or not np.isfinite(matrix).all() or abs(np.linalg.det(matrix)) < 1e-300:
        raise HomographyError(f"{where}: the points give no homography (singular fit); "
                              "check that pixels and tank points are listed in the same order")
    matrix = matrix / matrix[2, 2]
    fitted = Homography(matrix, k, d, np.zeros(0), np.zeros(0))
    res_m = np.linalg.norm(apply(matrix, und) - pm, axis=1)
    res_px = np.linalg.norm(fitted.to_image(pm) - und, axis=1)
    return Homography(matrix, k, d, res_m, res_px)


@dataclass(frozen=True)
class Refinement:
    """Known points refined to sub-pixel on an image of the tank."""

    points_px: np.ndarray
    """``(n, 2)`` refined pixels (distorted, as in the image)."""
    moved_px: np.ndarray
    """``(n,)`` distance of each from its click, px."""


def refine_points(grey: np.ndarray, points_px: Any, points_m: Any, *,
                  window_px: int = REFINE_WINDOW_PX, where: str = "points") -> Refinement:
    """Each of ``points_px`` moved onto the corner feature (a checker corner, a cross) within
    ``window_px`` of it in ``grey`` (8-bit), by ``cv2.cornerSubPix``: the point where every
    gradient of its ``2 window_px + 1`` square window is orthogonal to the line from the point
    (exact at the saddle point of a checker, the crossing of a cross). ``points_m`` names the
    points in the messages. Raises :class:`HomographyError` naming the first point whose
    window reaches outside the image, holds no corner (too little contrast, or gradients all
    one way: an edge), whose refinement moves it more than ``window_px`` or does not settle,
    or settles on a corner that is not symmetric under a half turn (a target's outer corner,
    an L corner).
    """
    cv = cv2()
    px = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
    pm = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
    img = np.ascontiguousarray(grey, dtype=np.uint8)
    h, w = img.shape[:2]
    win = int(window_px)
    criteria = (cv.TERM_CRITERIA_EPS + cv.TERM_CRITERIA_MAX_ITER, 50, 0.01)
    out = px.copy()
    for k, (p, m) in enumerate(zip(px, pm)):
        name = (f"{where}.points_px[{k + 1}] ([{p[0]:g}, {p[1]:g}] px, the point "
                f"[{m[0]:g}, {m[1]:g}] m)")
        u, v = int(round(p[0])), int(round(p[1]))
        reach = 2 * win + 2  # the window, and where the refinement may move it
        if u - reach < 0 or v - reach < 0 or u + reach >= w or v + reach >= h:
            raise HomographyError(f"{name}: its refinement window of {win} px reaches outside "
                                  f"the {w} x {h} image; set homography.refine = false")
        box = img[v - win:v + win + 1, u - win:u + win + 1].astype(np.float32)
        contrast = float(box.max() - box.min())
        gu = cv.Sobel(box, cv.CV_32F, 1, 0, ksize=3)[1:-1, 1:-1]
        gv = cv.Sobel(box, cv.CV_32F, 0, 1, ksize=3)[1:-1, 1:-1]
        tensor = np.array([[np.sum(gu * gu), np.sum(gu * gv)], [np.sum(gu * gv), np.sum(gv * gv)]])
        low, high = np.linalg.eigvalsh(tensor)
        if contrast < _MIN_CONTRAST_DN or low < _MIN_ISOTROPY * high:
            why = (f"its grey levels span {contrast:.0f} (need {_MIN_CONTRAST_DN:g})"
                   if contrast < _MIN_CONTRAST_DN else
                   f"its gradients run one way, an edge: isotropy {low / high:.2f}, need "
                   f"{_MIN_ISOTROPY:g}")
            raise HomographyError(f"{name}: no corner to refine on within {win} px ({why}); "
                                  "mark the point with a checker corner or a cross, correct "
                                  "the click, or set homography.refine = false")
        start = p.reshape(1, 1, 2).astype(np.float32)
        first = cv.cornerSubPix(img, start.copy(), (win, win), (-1, -1), criteria)
        again = cv.cornerSubPix(img, first.copy(), (win, win), (-1, -1), criteria)
        q = first.reshape(2).astype(np.float64)
        # cornerSubPix puts a point that leaves its window back where it started
        if not np.isfinite(q).all() or np.array_equal(first, start) \
                or np.linalg.norm(q - p) > win:
            raise HomographyError(f"{name}: the refinement moves it out of its window of "
                                  f"{win} px; correct the click, or set "
                                  "homography.refine = false")
        settle = float(np.linalg.norm(again.reshape(2) - q))
        if settle > _CONVERGED_PX:
            raise HomographyError(f"{name}: the refinement does not settle (restarted from "
                                  f"its result it moves {settle:.2f} px more); correct the "
                                  "click, or set homography.refine = false")
        patch = cv.getRectSubPix(img.astype(np.float32), (2 * win + 1, 2 * win + 1),
                                 (float(q[0]), float(q[1])))
        a, b = patch - patch.mean(), patch[::-1, ::-1] - patch.mean()
        symmetry = float(np.sum(a * b) / max(float(np.sum(a * a)), 1e-12))
        if symmetry < _MIN_SYMMETRY:
            raise HomographyError(f"{name}: the corner the refinement settles on, at "
                                  f"[{q[0]:.2f}, {q[1]:.2f}] px, is no checker centre or cross "
                                  f"(symmetry under a half turn {symmetry:.2f}, need "
                                  f"{_MIN_SYMMETRY:g}: a target's outer corner, or an L); "
                                  "click nearer the point, or set homography.refine = false")
        out[k] = q
    return Refinement(out, np.linalg.norm(out - px, axis=1))
