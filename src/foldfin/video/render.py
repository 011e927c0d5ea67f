"""Synthetic camera videos to test the trackers against: the tank from above, the bench panel
from the side, each written with its truth beside it.

:func:`render_swim` films a run (a :class:`~foldfin.result.Result`) as an overhead camera
would: the tank's floor seen under a perspective (:class:`TankCamera.corners_px`: where the
tank's corners fall in the image), lit unevenly (a brightness gradient across the frame), the
robot drawn from the run's geometry (:func:`foldfin.views.animate.robot_polygons`: hull, tail,
both fins with their folding panels) with ArUco markers on a white plate on its back (marker
images from ``cv2.aruco``; or none: an unmarked robot) and a red LED that switches on at the
drive start. Each frame integrates its exposure (``subsamples`` poses across
``exposure_s``, so the robot is motion-blurred and the LED frame that straddles the switch is
partly lit), is drawn 4 x supersampled and averaged down (anti-aliased edges), gets Gaussian
sensor noise and is compressed by the video codec (MPEG-4 part 2, ``mp4v``).

The frame time convention (shared with the tracker): frame ``k`` is the exposure centred on
``t_k = k / fps``.

:func:`render_panel` films a bench panel from the side (240 fps, 512 x 384): a dark panel
turning about a known pivot in front of a lit background, the same noise, blur and codec; a
free decay (:func:`foldfin.identification.bench.damped_oscillation`) or a load-deflection test
(static deflections held for a number of frames each).

:class:`Footage` makes a swim video less like a render and more like a real tank's: fish
(dark ellipses) crossing the tank from the first frame, a hand reaching in before the drive,
the light's flicker from frame to frame and a coarser codec (each frame through JPEG before
MPEG-4), composited with the robot.

Both write the video, a truth CSV and the sidecar the tracker reads (``VIDEO.toml``), whose
known points carry a click error (``click_noise_px``), as a person's would.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foldfin.formats import toml
from foldfin.formats.paths import write_bytes_atomic, write_text_atomic
from foldfin.identification.bench import damped_oscillation
from foldfin.video.homography import REFINE_WINDOW_PX, apply
from foldfin.video.markers import MarkerLayout, marker_image
from foldfin.video.opencv import cv2
from foldfin.views.animate import FinGeometry, robot_polygons

__all__ = ["MAX_RENDER_BYTES", "SUPERSAMPLE", "BenchCamera", "Footage", "PanelMotion", "SwimTruth",
           "TankCamera", "bench_motion", "check_frames", "free_decay_motion",
           "load_deflection_motion", "lighting_map", "noisy_frame", "render_panel", "render_swim",
           "video_writer"]

MAX_RENDER_BYTES = 16 * 2**30
"""The most raw frame data a render may produce (frames x width x height x 3 bytes), bytes:
about ten minutes of the tank camera (640 x 480 at 30 frames/s). The encoded file is smaller;
the time to render grows with it."""

SUPERSAMPLE = 4
"""Each side of a pixel is drawn this many times finer, then averaged (anti-aliased edges)."""
MARKERS = MarkerLayout()
"""The markers of the synthetic robot: two 70 mm markers 130 mm apart along its back."""
_POSE = ("X", "Y", "psi", "theta_L", "gamma_L1", "gamma_L2", "theta_R", "gamma_R1",
         "gamma_R2")
# BGR colours (OpenCV's order); the floor is light, the robot mid-grey, the panels coloured
_FLOOR = (200.0, 196.0, 180.0)
_RIM = (70.0, 72.0, 75.0)
_GRID = (184.0, 180.0, 164.0)
_BODY = (120.0, 128.0, 140.0)
_DARK_BODY = (55.0, 60.0, 70.0)
_PANEL1 = (43.0, 142.0, 242.0)
_PANEL2 = (154.0, 166.0, 38.0)
_PLATE = (238.0, 238.0, 238.0)
_TARGET_LIGHT = (235.0, 235.0, 235.0)
_TARGET_DARK = (25.0, 25.0, 25.0)


def check_frames(frames: float, width: int, height: int, what: str) -> None:
    """Refuse, before anything is filmed, a render of ``frames`` frames of ``width`` x
    ``height`` px whose raw frames exceed :data:`MAX_RENDER_BYTES` (or a count that is not a
    finite number): a ValueError of one line starting with ``what`` (the options or the
    file that asked for it)."""
    per_frame = 3 * width * height
    most = MAX_RENDER_BYTES // per_frame
    if not (math.isfinite(frames) and frames <= most):
        raise ValueError(f"{what}: {frames:.4g} frames of {width} x {height} px are "
                         f"{frames * per_frame / 2**30:.4g} GiB of raw frames; a render holds "
                         f"at most {MAX_RENDER_BYTES / 2**30:g} GiB ({most} frames)")


@dataclass(frozen=True)
class TankCamera:
    """An overhead camera over the tank (pixels: columns right, rows down)."""

    width: int = 640
    height: int = 480
    fps: float = 30.0
    exposure_s: float = 1.0 / 60.0
    """Shutter time of each frame (centred on the frame's time), s."""
    tank_m: tuple[float, float] = (3.0, 2.0)
    corners_px: tuple[tuple[float, float], ...] = ((30.0, 441.0), (611.0, 452.0),
                                                  (591.0, 58.0), (47.0, 39.0))
    """Image position of the tank corners (0, 0), (L, 0), (L, W), (0, W): a perspective."""
    noise_dn: float = 2.0
    """Standard deviation of the sensor noise, 8-bit levels."""
    lighting: float = 0.3
    """Fall of the brightness from the brightest corner of the frame to the darkest."""
    subsamples: int = 3
    """Poses averaged over each exposure (motion blur)."""
    click_noise_px: float = 0.3
    """Standard deviation of the error of the known points in the written sidecar, px."""
    fiducial_m: float = 0.06
    """Half side of the checker target (2 x 2 squares, dark where ``x y > 0`` about its
    centre) that marks each known point on the tank's rim, m (0: none)."""
    led_offset_m: tuple[float, float] = (-0.125, 0.0)
    """The LED in the body frame, m."""
    led_peak_dn: float = 320.0
    """Peak of the LED's spot (red channel) when lit for a whole exposure (above 255: its
    core saturates, as a real LED's does)."""

    def tank_to_image(self) -> np.ndarray:
        """3 x 3 homography from tank metres to image pixels."""
        lx, ly = self.tank_m
        src = np.array([[0, 0], [lx, 0], [lx, ly], [0, ly]], dtype=np.float64)
        return cv2().getPerspectiveTransform(src.astype(np.float32),
                                             np.asarray(self.corners_px, dtype=np.float32)
                                             ).astype(np.float64)

    def known_points_m(self) -> np.ndarray:
        """The marks on the tank's rim whose pixels the sidecar gives: corners and mid-sides."""
        lx, ly = self.tank_m
        return np.array([[0, 0], [lx / 2, 0], [lx, 0], [lx, ly / 2], [lx, ly], [lx / 2, ly],
                         [0, ly], [0, ly / 2]], dtype=np.float64)


@dataclass(frozen=True)
class Footage:
    """What a real tank adds to a swim video (:func:`render_swim`'s ``footage``)."""

    fish: int = 3
    """Fish crossing the tank: dark ellipses swimming straight, wrapping at its walls."""
    fish_length_m: float = 0.12
    fish_speed_m_s: float = 0.25
    fish_clearance_m: float = 0.35
    """Least distance of a fish's path from the robot's start, m."""
    hand_s: tuple[float, float] | None = (0.05, 0.45)
    """When a hand (a skin-coloured ellipse) reaches in from the tank's near wall and back
    out, camera clock, s (None: no hand)."""
    hand_reach_m: float = 0.3
    """How far the hand's tip comes into the tank, m."""
    flicker: float = 0.03
    """Standard deviation of the frame's brightness from one frame to the next (fraction)."""
    jpeg_quality: int = 35
    """JPEG quality each frame passes through before the video's codec (1 to 100)."""

    def __post_init__(self) -> None:
        if not 1 <= self.jpeg_quality <= 100:
            raise ValueError(f"footage.jpeg_quality: expected 1 to 100, got {self.jpeg_quality}")
        if self.fish < 0 or not 0 <= self.flicker < 0.5:
            raise ValueError(f"footage: fish must be >= 0 and flicker in [0, 0.5), got "
                             f"{self.fish}, {self.flicker}")


class _Scene:
    """The moving things of :class:`Footage`, drawn into each frame before the lighting."""

    def __init__(self, footage: Footage, camera: TankCamera, start_m: np.ndarray,
                 rng: np.random.Generator) -> None:
        self.footage, self.camera = footage, camera
        self.to_image = camera.tank_to_image()
        lx, ly = camera.tank_m
        self.fish: list[tuple[np.ndarray, np.ndarray]] = []
        while len(self.fish) < footage.fish:
            p = rng.uniform((0.1, 0.1), (lx - 0.1, ly - 0.1))
            a = rng.uniform(0.0, 2 * math.pi)
            d = np.array([math.cos(a), math.sin(a)])
            # the path's least distance from the robot's start (a line through p along d)
            rel = start_m - p
            if abs(rel[0] * d[1] - rel[1] * d[0]) > footage.fish_clearance_m:
                self.fish.append((p, d))
        self.hand_base = np.array([start_m[0], 0.0])
        self.hand_tip = max(0.0, min(footage.hand_reach_m, start_m[1] - footage.fish_clearance_m))
        self.gain = 1.0 + footage.flicker * rng.standard_normal(1 << 12)

    def _ellipse(self, frame: np.ndarray, centre: np.ndarray, heading: float,
                 half_axes: tuple[float, float], colour: tuple[float, float, float]) -> None:
        c, s = math.cos(heading), math.sin(heading)
        a = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
        local = np.column_stack([half_axes[0] * np.cos(a), half_axes[1] * np.sin(a)])
        world = centre + local @ np.array([[c, s], [-s, c]])
        pts = np.round(apply(self.to_image, world) * 16).astype(np.int32)
        cv2().fillPoly(frame, [pts], colour, lineType=cv2().LINE_AA, shift=4)

    def draw(self, frame: np.ndarray, t: float) -> None:
        f = self.footage
        lx, ly = self.camera.tank_m
        for p, d in self.fish:
            q = p + d * f.fish_speed_m_s * t
            q = np.array([q[0] % lx, q[1] % ly])
            wiggle = 0.3 * math.sin(2 * math.pi * 2.0 * t)
            self._ellipse(frame, q, math.atan2(d[1], d[0]) + wiggle,
                          (f.fish_length_m / 2, f.fish_length_m / 7), (60.0, 70.0, 80.0))
        if f.hand_s is not None and f.hand_s[0] < t < f.hand_s[1]:
            phase = math.sin(math.pi * (t - f.hand_s[0]) / (f.hand_s[1] - f.hand_s[0]))
            tip = self.hand_base + np.array([0.0, self.hand_tip * phase])
            self._ellipse(frame, tip - np.array([0.0, 0.06]), math.pi / 2, (0.09, 0.045),
                          (120.0, 150.0, 200.0))

    def finish(self, frame: np.ndarray, k: int) -> np.ndarray:
        """The frame with the flicker's gain, through JPEG (8-bit BGR)."""
        cv = cv2()
        frame *= np.float32(self.gain[k % self.gain.size])
        ok, data = cv.imencode(".jpg", np.clip(frame, 0, 255).astype(np.uint8),
                               [cv.IMWRITE_JPEG_QUALITY, self.footage.jpeg_quality])
        if not ok:
            raise OSError("footage: cannot encode a frame as JPEG")
        return cv.imdecode(data, cv.IMREAD_COLOR).astype(np.float32)


@dataclass(frozen=True)
class SwimTruth:
    """What a swim video shows, frame by frame (frame ``k`` at ``t = k / fps``)."""

    frame: np.ndarray
    t: np.ndarray
    """Frame time on the camera's clock, s."""
    x: np.ndarray
    """Body origin, tank m."""
    y: np.ndarray
    heading: np.ndarray
    """rad, counter-clockwise from the tank's x axis, unwrapped."""
    led_fraction: np.ndarray
    """Fraction of each exposure with the LED on."""
    led_onset_s: float
    """When the LED switched on (the drive start), camera clock, s."""
    video: Path
    sidecar: Path


def lighting_map(width: int, height: int, strength: float) -> np.ndarray:
    """The uneven lighting of a ``width`` x ``height`` frame: a gain (float32, H x W x 1)
    falling by ``strength`` from near the top-left corner to the farthest one."""
    u, v = np.meshgrid(np.arange(width, dtype=np.float32), np.arange(height, dtype=np.float32))
    d = np.hypot((u - 0.15 * width) / width, (v - 0.1 * height) / height)
    d = d / d.max()
    return (1.0 - strength * d ** 1.5)[..., None].astype(np.float32)


@functools.lru_cache(maxsize=4)
def _floor(camera: TankCamera) -> np.ndarray:
    """The albedo of the static scene (float32 BGR, read-only), 2 x supersampled then
    averaged; kept per camera, since every film of one camera starts from it."""
    s = 2
    w, h = camera.width * s, camera.height * s
    u, v = np.meshgrid((np.arange(w) + 0.5) / s - 0.5, (np.arange(h) + 0.5) / s - 0.5)
    inv = np.linalg.inv(camera.tank_to_image())
    xy = apply(inv, np.column_stack([u.ravel(), v.ravel()])).reshape(h, w, 2)
    lx, ly = camera.tank_m
    inside = (xy[..., 0] >= 0) & (xy[..., 0] <= lx) & (xy[..., 1] >= 0) & (xy[..., 1] <= ly)
    grid = (np.abs(((xy[..., 0] + 0.125) % 0.25) - 0.125) < 0.004) | \
        (np.abs(((xy[..., 1] + 0.125) % 0.25) - 0.125) < 0.004)
    img = np.empty((h, w, 3), dtype=np.float32)
    img[:] = _RIM
    img[inside] = _FLOOR
    img[inside & grid] = _GRID
    cv = cv2()
    img = cv.resize(img, (camera.width, camera.height), interpolation=cv.INTER_AREA)
    _fiducials(img, camera)
    img.flags.writeable = False
    return img


def _fiducials(img: np.ndarray, camera: TankCamera) -> None:
    """Draw a checker target into ``img`` at each known point (what a person marks the
    tank's points with, to click and to refine on): 2 x 2 squares of ``fiducial_m`` seen in
    perspective, 8 x supersampled around each so that the edges are anti-aliased."""
    half = camera.fiducial_m
    if half <= 0:
        return
    s = 8
    to_image = camera.tank_to_image()
    inv = np.linalg.inv(to_image)
    square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    for point in camera.known_points_m():
        box = apply(to_image, point + square)
        u0, v0 = np.maximum(np.floor(box.min(axis=0)).astype(int) - 1, 0)
        u1 = min(camera.width, int(np.ceil(box[:, 0].max())) + 2)
        v1 = min(camera.height, int(np.ceil(box[:, 1].max())) + 2)
        u, v = np.meshgrid(u0 + (np.arange((u1 - u0) * s) + 0.5) / s - 0.5,
                           v0 + (np.arange((v1 - v0) * s) + 0.5) / s - 0.5)
        d = apply(inv, np.column_stack([u.ravel(), v.ravel()])).reshape(*u.shape, 2) - point
        on = (np.abs(d[..., 0]) <= half) & (np.abs(d[..., 1]) <= half)
        dark = on & (d[..., 0] * d[..., 1] > 0)
        cover = np.stack([on, dark]).astype(np.float32).reshape(2, v1 - v0, s, u1 - u0, s)
        cover = cover.mean(axis=(2, 4))[..., None]
        patch = img[v0:v1, u0:u1]
        patch[:] = patch * (1.0 - cover[0]) + np.float32(_TARGET_LIGHT) * (cover[0] - cover[1]) \
            + np.float32(_TARGET_DARK) * cover[1]


def _poses(result: Any, t: np.ndarray, lead_s: float, origin: np.ndarray,
           rotation: float) -> dict[str, np.ndarray]:
    """The run's pose channels at camera times ``t`` (drive time ``t - lead_s``; at rest
    before the drive), placed in the tank."""
    tau = np.clip(t - lead_s, 0.0, float(result.time[-1]))
    time = np.asarray(result.time, dtype=np.float64)
    out = {name: np.interp(tau, time, np.asarray(result[name], dtype=np.float64))
           for name in _POSE}
    c, s = math.cos(rotation), math.sin(rotation)
    x, y = out["X"], out["Y"]
    out["X"], out["Y"] = origin[0] + c * x - s * y, origin[1] + s * x + c * y
    out["psi"] = out["psi"] + rotation
    return out


def _placement(result: Any, camera: TankCamera, rotation: float) -> np.ndarray:
    """The tank position of the run's origin that centres its path in the tank."""
    c, s = math.cos(rotation), math.sin(rotation)
    x, y = np.asarray(result["X"]), np.asarray(result["Y"])
    xr, yr = c * x - s * y, s * x + c * y
    centre = np.array([(xr.min() + xr.max()) / 2, (yr.min() + yr.max()) / 2])
    return np.asarray(camera.tank_m) / 2 - centre


class _Patch:
    """A supersampled window of the frame that the robot is drawn into."""

    def __init__(self, x0: int, y0: int, w: int, h: int, to_image: np.ndarray) -> None:
        self.x0, self.y0, self.w, self.h = x0, y0, w, h
        s = SUPERSAMPLE
        shift = np.array([[s, 0, s * (0.5 - x0) - 0.5], [0, s, s * (0.5 - y0) - 0.5],
                          [0, 0, 1]])
        self.matrix = shift @ to_image  # world m -> patch px

    def points(self, world: np.ndarray) -> np.ndarray:
        return apply(self.matrix, world)


def _fill(img: np.ndarray, patch: _Patch, world: np.ndarray, colour: Sequence[float]) -> None:
    cv = cv2()
    pts = np.round(patch.points(world) * 16).astype(np.int32)
    cv.fillPoly(img, [pts], tuple(float(c) for c in colour), lineType=cv.LINE_AA, shift=4)


def _robot(img: np.ndarray, patch: _Patch, geom: FinGeometry, pose: Mapping[str, float],
           markers: MarkerLayout | None, textures: Mapping[int, np.ndarray]) -> None:
    """Draw the robot in ``pose`` into the supersampled ``img`` of ``patch``."""
    cv = cv2()
    shapes = robot_polygons(geom, dict(pose))
    body_colour = _BODY if markers is not None else _DARK_BODY
    for side in ("L", "R"):
        _fill(img, patch, shapes[f"{side}_panel2"], _PANEL2)
        _fill(img, patch, shapes[f"{side}_panel1"], _PANEL1)
        hinge = np.round(patch.points(shapes[f"{side}_hinge"]) * 16).astype(np.int32)
        cv.line(img, tuple(hinge[0]), tuple(hinge[1]), (20.0, 20.0, 20.0),
                thickness=max(1, SUPERSAMPLE // 2), lineType=cv.LINE_AA, shift=4)
    _fill(img, patch, shapes["tail"], body_colour)
    _fill(img, patch, shapes["body"], body_colour)
    if markers is None:
        return
    c, s = math.cos(pose["psi"]), math.sin(pose["psi"])
    world = np.array([[c, -s, pose["X"]], [s, c, pose["Y"]], [0, 0, 1]])
    half = 0.62 * markers.size_m
    plate_local = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    for marker_id, offset, yaw in zip(markers.ids, markers.offsets_m, markers.yaw_deg):
        cy, sy = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        body = np.array([[cy, -sy, offset[0]], [sy, cy, offset[1]], [0, 0, 1]])
        plate = apply(world @ body, plate_local)
        _fill(img, patch, plate, _PLATE)
        tex = textures[marker_id]
        n = tex.shape[0]
        size = markers.size_m
        local = np.array([[size / n, 0, (0.5 / n - 0.5) * size],
                          [0, -size / n, (0.5 - 0.5 / n) * size], [0, 0, 1]])
        m = patch.matrix @ world @ body @ local
        cv.warpPerspective(tex, m, (img.shape[1], img.shape[0]), dst=img,
                           flags=cv.INTER_LINEAR, borderMode=cv.BORDER_TRANSPARENT)


def _silhouette_centroid(geom: FinGeometry, rest: Mapping[str, float]) -> tuple[float, float]:
    """The centroid of the robot's silhouette (hull, tail, fins at rest) in the body frame."""
    cv = cv2()
    scale, half = 1000.0, 600  # px/m, half-size of the raster (0.6 m)
    mask = np.zeros((2 * half, 2 * half), dtype=np.uint8)
    shapes = robot_polygons(geom, {**dict(rest), "X": 0.0, "Y": 0.0, "psi": 0.0})
    for name, pts in shapes.items():
        if name in ("body", "tail") or name.endswith(("panel1", "panel2")):
            px = np.round((pts * [scale, -scale] + half) * 16).astype(np.int32)
            cv.fillPoly(mask, [px], 1, lineType=cv.LINE_8, shift=4)
    vs, us = np.nonzero(mask)
    return (float(np.mean(us) - half) / scale, -float(np.mean(vs) - half) / scale)


def _led_spot(frame: np.ndarray, centre: np.ndarray, amplitude: float) -> None:
    """Add the LED's spot (a Gaussian of 1.1 px, red with a white core) at ``centre``."""
    if amplitude <= 0:
        return
    h, w = frame.shape[:2]
    cx, cy = float(centre[0]), float(centre[1])
    x0, x1 = max(0, int(cx) - 5), min(w, int(cx) + 6)
    y0, y1 = max(0, int(cy) - 5), min(h, int(cy) + 6)
    if x0 >= x1 or y0 >= y1:
        return
    u, v = np.meshgrid(np.arange(x0, x1), np.arange(y0, y1))
    g = np.exp(-((u - cx) ** 2 + (v - cy) ** 2) / (2 * 1.1 ** 2)).astype(np.float32)
    frame[y0:y1, x0:x1, 2] += amplitude * g
    frame[y0:y1, x0:x1, 1] += 0.3 * amplitude * g
    frame[y0:y1, x0:x1, 0] += 0.3 * amplitude * g


def video_writer(path: Path, fps: float, size: tuple[int, int]) -> Any:
    """An MPEG-4 part 2 (``mp4v``) writer of ``size`` (width, height) frames at ``fps``."""
    cv = cv2()
    writer = cv.VideoWriter(str(path), cv.VideoWriter_fourcc(*"mp4v"), float(fps), size)
    if not writer.isOpened():
        raise OSError(f"{path}: OpenCV cannot write an MP4 video here")
    return writer


def noisy_frame(frame: np.ndarray, sigma: float) -> np.ndarray:
    """``frame`` plus Gaussian noise of ``sigma`` levels, rounded to 8 bits. OpenCV's
    generator (``cv2.randn``, seeded by the renderers with ``cv2.setRNGSeed``) draws it five
    times faster than numpy's."""
    cv = cv2()
    noise = np.empty(frame.shape, dtype=np.float32)
    cv.randn(noise, 0.0, float(sigma))
    return cv.add(frame.astype(np.float32, copy=False), noise, dtype=cv.CV_8U)  # saturates


def render_swim(result: Any, video: str | Path, *, geometry: FinGeometry,
                camera: TankCamera = TankCamera(), markers: MarkerLayout | None = MARKERS,
                lead_s: float = 0.5, tail_s: float = 0.0, rotation_deg: float = 10.0,
                origin_m: tuple[float, float] | None = None, seed: int = 0,
                sidecar: Mapping[str, Any] | None = None,
                occlude: Sequence[int] = (), footage: Footage | None = None,
                on_frame: Any = None) -> SwimTruth:
    """Film ``result`` from above into ``video`` (MP4) and write the truth beside it.

    The camera starts ``lead_s`` before the drive (the robot at rest, the LED off) and stops
    ``tail_s`` after the run. The run's path is rotated by ``rotation_deg`` and placed at
    ``origin_m`` (default: its path centred in the tank). ``markers`` None films an unmarked
    robot (dark hull). ``occlude``: frames where a hand (a grey disk) hides the markers
    (gaps for the tests). ``footage``: fish, a hand, flicker and a coarser codec
    (:class:`Footage`; None: a clean render). ``sidecar``: ``[record]`` and
    ``[conditions]`` of the written sidecar. Writes ``VIDEO`` (MP4), ``VIDEO_truth.csv`` and
    ``VIDEO.toml`` (and, for an unmarked robot, ``VIDEO_empty.png``: the empty tank, a frame
    of the same camera).
    """
    cv = cv2()
    video = Path(video)
    rng = np.random.default_rng(seed)
    cv.setRNGSeed(seed)
    rotation = math.radians(rotation_deg)
    origin = _placement(result, camera, rotation) if origin_m is None else np.asarray(origin_m)
    duration = lead_s + float(result.time[-1]) + tail_s
    check_frames(duration * camera.fps + 1, camera.width, camera.height, str(video))
    n = int(math.floor(duration * camera.fps + 1e-9)) + 1
    t = np.arange(n) / camera.fps
    truth = _poses(result, t, lead_s, origin, rotation)
    to_image = camera.tank_to_image()
    albedo = _floor(camera)
    light = lighting_map(camera.width, camera.height, camera.lighting)
    textures = {}
    if markers is not None:
        textures = {i: cv.cvtColor(marker_image(markers, i, 96), cv.COLOR_GRAY2BGR
                                   ).astype(np.float32) for i in markers.ids}
    geom = geometry
    reach = geom.length + 0.05
    exposure = camera.exposure_s
    offsets = (np.arange(camera.subsamples) + 0.5) / camera.subsamples - 0.5
    led_fraction = np.clip((t + exposure / 2 - lead_s) / exposure, 0.0, 1.0)
    scene = None if footage is None else _Scene(
        footage, camera, np.array([truth["X"][0], truth["Y"][0]]),
        np.random.default_rng([seed, 17]))
    writer = video_writer(video, camera.fps, (camera.width, camera.height))
    try:
        for k in range(n):
            frame = albedo.copy()
            if scene is not None:
                scene.draw(frame, float(t[k]))
            sub_t = t[k] + offsets * exposure
            sub = _poses(result, sub_t, lead_s, origin, rotation)
            centre = apply(to_image, [[truth["X"][k], truth["Y"][k]]])[0]
            scale = np.linalg.norm(apply(to_image, [[truth["X"][k] + reach, truth["Y"][k]]])[0]
                                   - centre)
            r = int(math.ceil(scale)) + 2
            x0, y0 = max(0, int(centre[0]) - r), max(0, int(centre[1]) - r)
            x1 = min(camera.width, int(centre[0]) + r)
            y1 = min(camera.height, int(centre[1]) + r)
            if x1 > x0 and y1 > y0:
                patch = _Patch(x0, y0, x1 - x0, y1 - y0, to_image)
                big = cv.resize(frame[y0:y1, x0:x1], ((x1 - x0) * SUPERSAMPLE,
                                (y1 - y0) * SUPERSAMPLE), interpolation=cv.INTER_NEAREST)
                acc = np.zeros((y1 - y0, x1 - x0, 3), dtype=np.float32)
                for j in range(camera.subsamples):
                    img = big.copy()
                    _robot(img, patch, geom, {name: float(sub[name][j]) for name in _POSE},
                           markers, textures)
                    acc += cv.resize(img, (x1 - x0, y1 - y0), interpolation=cv.INTER_AREA)
                frame[y0:y1, x0:x1] = acc / camera.subsamples
            if k in occlude:  # a hand over the markers: a grey disk of 0.12 m
                cv.circle(frame, (int(centre[0]), int(centre[1])), int(0.45 * scale),
                          (150.0, 150.0, 150.0), -1, lineType=cv.LINE_AA)
            frame *= light
            c, s = math.cos(truth["psi"][k]), math.sin(truth["psi"][k])
            lx, ly = camera.led_offset_m
            led = apply(to_image, [[truth["X"][k] + c * lx - s * ly,
                                    truth["Y"][k] + s * lx + c * ly]])[0]
            _led_spot(frame, led, camera.led_peak_dn * float(led_fraction[k]))
            if scene is not None:
                frame = scene.finish(frame, k)
            writer.write(noisy_frame(frame, camera.noise_dn))
            if on_frame is not None:
                on_frame(k + 1, n)
    finally:
        writer.release()
    truth_path = video.with_name(video.stem + "_truth.csv")
    heading = np.unwrap(truth["psi"])
    lines = ["frame,t,X,Y,heading,led_fraction"]
    lines += [f"{k},{t[k]:.6f},{truth['X'][k]:.6f},{truth['Y'][k]:.6f},"
              f"{math.degrees(heading[k]):.5f},{led_fraction[k]:.4f}" for k in range(n)]
    write_text_atomic(truth_path, "\n".join(lines) + "\n")
    pts_m = camera.known_points_m()
    pts_px = apply(to_image, pts_m) + rng.normal(0.0, camera.click_noise_px, pts_m.shape)
    doc: dict[str, Any] = {
        "notes": f"synthetic overhead video (foldfin render-swim, seed {seed}); truth in "
                 f"{truth_path.name}",
        "tank": {"points_px": np.round(pts_px, 2).tolist(), "points_m": pts_m.tolist()},
        "homography": {"refine": camera.fiducial_m > 0, "window_px": REFINE_WINDOW_PX},
        "led": {"colour": "red", "exposure_s": round(exposure, 9)},
    }
    if markers is not None:
        doc["markers"] = {"dictionary": markers.dictionary, "ids": list(markers.ids),
                          "size_m": markers.size_m,
                          "offsets_m": [list(o) for o in markers.offsets_m],
                          "yaw_deg": list(markers.yaw_deg)}
    else:
        rest = {name: float(truth[name][0]) for name in _POSE}
        empty = video.with_name(video.stem + "_empty.png")
        ok, png = cv.imencode(".png", noisy_frame(albedo * light, camera.noise_dn))
        if not ok:
            raise OSError(f"{empty}: cannot encode the empty tank")
        write_bytes_atomic(empty, png.tobytes())
        doc["blob"] = {"polarity": "dark", "background": empty.name,
                       "offset_m": [round(v, 5) for v in _silhouette_centroid(geom, rest)]}
    doc.update({k: dict(v) for k, v in (sidecar or {}).items()})
    sidecar_path = video.with_suffix(".toml")
    write_text_atomic(sidecar_path, toml.dumps(doc))
    return SwimTruth(np.arange(n), t, truth["X"], truth["Y"], heading, led_fraction, lead_s,
                     video, sidecar_path)


# --------------------------------------------------------------------------- bench panel

@dataclass(frozen=True)
class BenchCamera:
    """A camera beside the bench, looking at the panel edge-on (pixels: rows down)."""

    width: int = 512
    height: int = 384
    fps: float = 240.0
    exposure_s: float = 1.0 / 480.0
    px_per_m: float = 2500.0
    pivot_px: tuple[float, float] = (170.0, 196.0)
    panel_length_m: float = 0.07
    panel_thickness_m: float = 0.003
    noise_dn: float = 2.0
    lighting: float = 0.3
    subsamples: int = 3
    click_noise_px: float = 0.3
    """Error of the pivot's pixel in the written sidecar, px."""


@dataclass(frozen=True)
class PanelMotion:
    """The panel's angle over time and what the record says about the test."""

    kind: str
    """``free_decay`` or ``load_deflection``."""
    angle_deg: Any
    """Callable ``t (s) -> angle (deg)``, counter-clockwise from the image's +u axis."""
    duration_s: float
    sidecar: Mapping[str, Any] = field(default_factory=dict)
    """Extra sidecar tables: ``[load]`` (load steps), ``[record]``, ``[conditions]``."""


def free_decay_motion(*, stiffness: float, damping: float, inertia: float,
                      rest_deg: float = 3.0, release_deg: float = 15.0, hold_s: float = 0.1,
                      duration_s: float = 2.0, conditions: Mapping[str, Any] | None = None
                      ) -> PanelMotion:
    """A panel held at ``rest + release`` for ``hold_s``, then released (the example tank's
    decay: :func:`~foldfin.identification.bench.damped_oscillation`)."""

    def angle(t: Any) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        free = damped_oscillation(np.maximum(t - hold_s, 0.0), stiffness=stiffness,
                                  damping=damping, inertia=inertia,
                                  amplitude=math.radians(release_deg))
        return np.where(t < hold_s, rest_deg + release_deg, rest_deg + np.degrees(free))

    return PanelMotion("free_decay", angle, duration_s,
                       {"conditions": dict(conditions or {})})


def load_deflection_motion(angles_deg: Sequence[float], forces: Sequence[float], *,
                           hold_s: float = 0.1, settle_s: float = 0.05, unit: str = "mN",
                           conditions: Mapping[str, Any] | None = None) -> PanelMotion:
    """Static deflections ``angles_deg`` held ``hold_s`` each (moving between them for
    ``settle_s``), loaded by ``forces`` (in ``unit``, the gauge's reading); the sidecar's
    ``[load]`` lists the frames of each hold and its force."""
    angles = np.asarray(angles_deg, dtype=np.float64)
    step = hold_s + settle_s
    duration = step * angles.size

    def angle(t: Any) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        k = np.clip((t // step).astype(int), 0, angles.size - 1)
        prev = angles[np.maximum(k - 1, 0)]
        into = t - k * step
        blend = np.clip(into / settle_s, 0.0, 1.0)
        blend = 0.5 - 0.5 * np.cos(math.pi * blend)
        return np.where(k == 0, angles[0], prev + (angles[k] - prev) * blend)

    def frames(fps: float) -> list[list[int]]:
        return [[int(math.ceil((i * step + settle_s) * fps)),
                 int(math.floor((i + 1) * step * fps)) - 1] for i in range(angles.size)]

    return PanelMotion("load_deflection", angle, duration, {
        "load": {"frames_at": frames, "force": [float(f) for f in forces], "unit": unit},
        "conditions": dict(conditions or {})})


def bench_motion(kind: str, fin: str, k_soft: float, k_stiff: float, damping: float,
                 inertia: float, *, seed: int = 0) -> PanelMotion:
    """The example tank's bench test of fin ``fin`` (as
    :func:`foldfin.identification.synthetic.write_bench_records` writes it): a free decay from
    18 deg to a rest of 3 deg on the soft side, or a load-deflection test from -25 to 25 deg in
    steps of 2.5 deg with a force gauge (mN, 0.05 mN noise) on a 40 mm lever."""
    if kind == "free_decay":
        return free_decay_motion(stiffness=k_soft, damping=damping, inertia=inertia,
                                 conditions={"fin": fin, "joint_side": "soft",
                                             "panel_inertia_kg_m2": inertia})
    arm = 0.040
    angles = np.arange(-25.0, 25.0 + 1e-9, 2.5)
    theta = np.radians(angles)
    torque = np.where(theta >= 0, k_soft * theta, k_stiff * theta)
    noise = np.random.default_rng(seed).normal(0.0, 0.05, angles.size)
    force = np.round(torque / arm * 1e3 + noise, 4)
    return load_deflection_motion(angles, force, conditions={
        "fin": fin, "soft_side": "positive", "lever_arm_m": arm})


def render_panel(motion: PanelMotion, video: str | Path, *, camera: BenchCamera = BenchCamera(),
                 seed: int = 0, record: Mapping[str, Any] | None = None) -> Path:
    """Film ``motion`` from the side into ``video`` (MP4); write ``VIDEO_truth.csv`` (frame,
    t, angle in deg at the frame's time) and the tracker's sidecar ``VIDEO.toml``; returns the
    sidecar's path."""
    cv = cv2()
    video = Path(video)
    rng = np.random.default_rng(seed)
    cv.setRNGSeed(seed)
    check_frames(motion.duration_s * camera.fps, camera.width, camera.height, str(video))
    n = int(math.floor(motion.duration_s * camera.fps + 1e-9))
    t = np.arange(n) / camera.fps
    s = SUPERSAMPLE
    w, h = camera.width, camera.height
    light = lighting_map(w, h, camera.lighting)
    big = np.empty((h * s, w * s, 3), dtype=np.float32)
    big[:] = (215.0, 212.0, 205.0)
    px, py = camera.pivot_px
    # the rig: a dark clamp left of the pivot
    clamp = np.array([[px - 40, py - 18], [px - 4, py - 18], [px - 4, py + 18],
                      [px - 40, py + 18]])
    cv.fillPoly(big, [np.round(((clamp + 0.5) * s - 0.5) * 16).astype(np.int32)],
                (90.0, 95.0, 100.0), lineType=cv.LINE_AA, shift=4)
    base = cv.resize(big, (w, h), interpolation=cv.INTER_AREA) * light
    panel = np.asarray((40.0, 45.0, 55.0), dtype=np.float32) * light
    length = camera.panel_length_m * camera.px_per_m
    half = 0.5 * camera.panel_thickness_m * camera.px_per_m
    offsets = (np.arange(camera.subsamples) + 0.5) / camera.subsamples - 0.5
    writer = video_writer(video, camera.fps, (w, h))
    angles = np.asarray(motion.angle_deg(t), dtype=np.float64)
    try:
        for k in range(n):
            boxes = []
            for a in np.atleast_1d(motion.angle_deg(t[k] + offsets * camera.exposure_s)):
                c, sn = math.cos(math.radians(a)), math.sin(math.radians(a))
                along, across = np.array([c, -sn]), np.array([sn, c])  # image rows down
                pts = np.array([px, py]) + np.array([along * 2 + across * half,
                                                     along * length + across * half,
                                                     along * length - across * half,
                                                     along * 2 - across * half])
                boxes.append(pts)
            allpts = np.concatenate(boxes)
            u0, v0 = np.maximum(np.floor(allpts.min(axis=0)).astype(int) - 2, 0)
            u1, v1 = np.minimum(np.ceil(allpts.max(axis=0)).astype(int) + 3, (w, h))
            cover = np.zeros((v1 - v0, u1 - u0), dtype=np.float32)  # the panel's coverage
            for pts in boxes:
                mask = np.zeros(((v1 - v0) * s, (u1 - u0) * s), dtype=np.uint8)
                local = ((pts - (u0, v0) + 0.5) * s - 0.5) * 16
                cv.fillPoly(mask, [np.round(local).astype(np.int32)], 255,
                            lineType=cv.LINE_AA, shift=4)
                cover += cv.resize(mask, (u1 - u0, v1 - v0), interpolation=cv.INTER_AREA)
            cover = (cover / (255.0 * camera.subsamples))[..., None]
            frame = base.copy()
            frame[v0:v1, u0:u1] = base[v0:v1, u0:u1] * (1.0 - cover) + panel[v0:v1, u0:u1] * cover
            writer.write(noisy_frame(frame, camera.noise_dn))
    finally:
        writer.release()
    truth = video.with_name(video.stem + "_truth.csv")
    write_text_atomic(truth, "frame,t,angle\n" + "".join(
        f"{k},{t[k]:.6f},{angles[k]:.5f}\n" for k in range(n)))
    pivot = np.asarray(camera.pivot_px) + rng.normal(0.0, camera.click_noise_px, 2)
    doc: dict[str, Any] = {
        "notes": f"synthetic bench video (foldfin render-panel, seed {seed}); truth in "
                 f"{truth.name}",
        "kind": motion.kind,
        "panel": {"pivot_px": np.round(pivot, 2).tolist(),
                  "radius_px": [round(0.45 * length, 1), round(0.95 * length, 1)],
                  "polarity": "dark"},
    }
    extra = {k: dict(v) for k, v in motion.sidecar.items()}
    if "load" in extra:
        extra["load"]["frames"] = extra["load"].pop("frames_at")(camera.fps)
    doc.update(extra)
    doc.update({k: dict(v) for k, v in (record or {}).items()})
    sidecar_path = video.with_suffix(".toml")
    write_text_atomic(sidecar_path, toml.dumps(doc))
    return sidecar_path
