"""The sidecar of a video (``VIDEO.toml``): what the trackers must know that the pixels do not.

A swim video's sidecar (``foldfin track``; docs/video.md)::

    [tank]                      # four or more known points: pixels and tank metres
    points_px = [[30.1, 441.2], [611.0, 451.8], [590.7, 58.3], [47.2, 39.0]]
    points_m = [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]]

    [camera]                    # optional: the lens (OpenCV's model)
    matrix = [[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]]
    distortion = [-0.1, 0.01, 0.0, 0.0]

    [homography]                # optional: refine the clicks on the video (default off)
    refine = true               # each known point onto the corner within window_px of it
    window_px = 5               # half side of the search window, px

    [markers]                   # ArUco markers on the robot's back (body frame, m) ...
    dictionary = "DICT_4X4_50"
    ids = [0, 1]
    size_m = 0.07
    offsets_m = [[0.065, 0.0], [-0.065, 0.0]]
    yaw_deg = [0.0, 0.0]        # optional, default 0

    # [blob]                    # ... or an unmarked robot: background subtraction
    # polarity = "dark"         # the robot is darker (or "bright": lighter) than the floor
    # threshold_dn = 25         # grey levels of difference that count as the robot
    # min_area_px = 30
    # offset_m = [-0.021, 0.0]  # the silhouette's centroid in the body frame (m)
    # background = "empty.png"  # the empty tank from this camera (else from the video)

    [led]                       # the LED that marks the drive start
    colour = "red"              # red | green | blue | white: the channel it lights
    exposure_s = 0.0167         # shutter time, for the sub-frame onset (default 1/fps)
    region_px = [280, 260, 300, 280]   # optional [u0, v0, u1, v1]; else found by itself
    # offset_s = 0.52           # instead of an LED: the drive start on the video's clock

    [smoothing]                 # Savitzky-Golay for the velocities
    window_s = 0.3
    order = 2

    [record]                    # the camera record written
    experiment = "turn-left_0.75Hz"
    sensor = "overhead camera"
    format = "csv"              # or "parquet"
    max_gap_samples = 2         # written into the record: identify interpolates gaps up to this

    [conditions]                # the drive of the run, as in every swim record
    fin = "A"
    mode = "turn-left"
    frequency_hz = 0.75

A bench video's sidecar (``foldfin track-panel``)::

    kind = "free_decay"         # or "load_deflection"
    [panel]
    pivot_px = [170.0, 196.0]   # the joint's axis, seen end-on
    radius_px = [52.5, 157.5]   # the annulus about the pivot where the panel is measured
    polarity = "dark"           # the panel against the background
    zero_deg = 0.0              # image direction of angle 0, counter-clockwise from +u
    [load]                      # load_deflection only: the frames of each held load
    frames = [[12, 35], [48, 71]]
    force = [-95.9, -86.3]
    unit = "mN"
    [record]
    [conditions]                # joint_side, panel_inertia_kg_m2 (decay); soft_side,
                                # lever_arm_m (load); fin

A bending panel's (``foldfin track-panel`` by :mod:`foldfin.video.bending`) has no annulus;
``pivot_px`` is its clamped root and ``[bending]`` names its points::

    [bending]
    px_per_m = 5000.0           # the image scale at the panel
    tip_m = 0.039               # chord stations of the tip and mid-chord points, m
    mid_m = 0.02
    band_px = 3.0               # optional: half length along the chord of each point's band
    reach_px = 30.0             # optional: half width across it
    [truth]                     # optional, a render's: what it filmed (not read)

Every key is typed by :data:`TRACK_FILE` / :data:`PANEL_FILE` and checked by the one
validator of :mod:`foldfin.formats.schema` (``FILE: section.field: expected ..., got ...``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from foldfin.formats.paths import PathError, file_name
from foldfin.formats.schema import (
    Anything,
    Boolean,
    Integer,
    ListOf,
    Number,
    SchemaError,
    Table,
    Text,
    validate,
)
from foldfin.formats.toml import read_toml
from foldfin.identification.record_format import KINDS, SIDECAR
from foldfin.metrics.signals import savgol_window
from foldfin.video.homography import (
    LENS_ROUND_TRIP_PX,
    REFINE_WINDOW_PX,
    lens_problem,
    lens_round_trip_px,
)
from foldfin.video.markers import DICTIONARIES, MarkerLayout

if TYPE_CHECKING:
    from foldfin.video.source import VideoInfo

__all__ = ["EXPOSURE_ROUNDING", "FPS_RANGE", "PANEL_FILE", "PANEL_KINDS", "TRACK_FILE",
           "BendingSpec", "BlobSpec", "LedSpec", "PanelSpec", "SpecError", "TrackSpec",
           "check_against_video",           "load_panel_spec", "load_track_spec", "sidecar_of"]

PANEL_KINDS = ("free_decay", "load_deflection")
"""The records a bench video gives (``kind`` of its sidecar; ``foldfin render-panel --kind``)."""

FPS_RANGE = (1.0, 10_000.0)
"""Frame rates a camera films at, frames/s: a video whose container gives a rate outside them
has a wrong header (every time of its record would be off by the same factor)."""

EXPOSURE_ROUNDING = 0.01
"""How far ``[led] exposure_s`` may exceed the frame period (a fraction of it): a shutter time
written to two or three digits (0.0167 s at 60 frames/s, 0.2 % over); a shutter is never open
longer than one frame, so anything beyond is a wrong value."""


class SpecError(ValueError):
    """A video sidecar that cannot be used; one line, ``FILE: key: problem``."""


_POINT = ListOf(Number(), min_len=2, max_len=2, what="a point [u, v] or [x, y]")
_POINTS = ListOf(_POINT, min_len=1, what="a list of points [[a, b], ...]")
_POSITIVE = Number(low=0.0, low_open=True)
_NAME = Text(what="a name")
_RECORD = Table({"experiment": _NAME, "sensor": _NAME,
                 "format": Text(choices=("csv", "parquet")),
                 "max_gap_samples": Integer(minimum=0)})
_CONDITIONS = SIDECAR.fields["conditions"]

TRACK_FILE = Table({
    "notes": Anything(),
    "tank": Table({"points_px": _POINTS, "points_m": _POINTS},
                  required=("points_px", "points_m")),
    "camera": Table({
        "matrix": ListOf(ListOf(Number(), min_len=3, max_len=3), min_len=3, max_len=3,
                         what="a 3 x 3 matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]"),
        "distortion": ListOf(Number(), min_len=4, max_len=14,
                             what="4 to 14 coefficients k1 k2 p1 p2 [k3 ...]"),
    }, required=("matrix",)),
    "homography": Table({"refine": Boolean(),
                         "window_px": Integer(minimum=2, maximum=30)}),
    "markers": Table({
        "dictionary": Text(choices=DICTIONARIES),
        "ids": ListOf(Integer(minimum=0), min_len=1, what="a list of marker ids"),
        "size_m": Number(low=0.0, low_open=True, unit="m"),
        "offsets_m": _POINTS,
        "yaw_deg": ListOf(Number(unit="deg"), min_len=1),
    }, required=("ids", "size_m", "offsets_m")),
    "blob": Table({"polarity": Text(choices=("dark", "bright")),
                   "threshold_dn": Number(low=0.0, high=255.0, low_open=True),
                   "min_area_px": Integer(minimum=1),
                   "offset_m": _POINT,
                   "background": Text(what="an image file of the empty tank (relative to "
                                           "the sidecar)")}),
    "led": Table({"colour": Text(choices=("red", "green", "blue", "white")),
                  "exposure_s": Number(low=0.0, low_open=True, unit="s"),
                  "region_px": ListOf(Integer(minimum=0), min_len=4, max_len=4,
                                      what="a region [u0, v0, u1, v1] (px)"),
                  "offset_s": Number(unit="s")}),
    "smoothing": Table({"window_s": Number(low=0.0, low_open=True, unit="s"),
                        "order": Integer(minimum=1, maximum=5)}),
    "record": _RECORD,
    "conditions": _CONDITIONS,
}, required=("tank",))
"""Every key of a swim video's sidecar (``foldfin track``)."""

PANEL_FILE = Table({
    "notes": Anything(),
    "kind": Text(choices=PANEL_KINDS),
    "panel": Table({"pivot_px": _POINT,
                    "radius_px": ListOf(_POSITIVE, min_len=2, max_len=2,
                                        what="[inner, outer] radii (px)"),
                    "polarity": Text(choices=("dark", "bright")),
                    "zero_deg": Number(unit="deg")}, required=("pivot_px",)),
    "bending": Table({"px_per_m": Number(low=0.0, low_open=True, unit="px/m"),
                      "tip_m": Number(low=0.0, low_open=True, unit="m"),
                      "mid_m": Number(low=0.0, low_open=True, unit="m"),
                      "band_px": Number(low=0.5, unit="px"),
                      "reach_px": Number(low=12.0, unit="px")},
                     required=("px_per_m", "tip_m", "mid_m")),
    "truth": Table(extra=Number(), what="a table {name = value} of what a render filmed"),
    "load": Table({"frames": ListOf(ListOf(Integer(minimum=0), min_len=2, max_len=2),
                                    min_len=1, what="a list of [first, last] frames"),
                   "force": ListOf(Number(), min_len=1),
                   "unit": Text(what="a force unit")}, required=("frames", "force", "unit")),
    "record": _RECORD,
    "conditions": _CONDITIONS,
}, required=("kind", "panel"))
"""Every key of a bench video's sidecar (``foldfin track-panel``)."""


@dataclass(frozen=True)
class BlobSpec:
    """Background subtraction for an unmarked robot."""

    polarity: str = "dark"
    threshold_dn: float = 25.0
    """Grey-level difference from the background that counts as the robot."""
    min_area_px: int = 30
    offset_m: tuple[float, float] = (0.0, 0.0)
    """The silhouette's centroid in the body frame (``x_B`` forward, ``y_B`` left), m: the
    body origin is the centroid less this offset turned by the heading."""
    background: Path | None = None
    """An image of the empty tank from the same camera, or None: the empty scene from the
    video itself (:func:`~foldfin.video.source.empty_scene`; the robot must leave every place
    it has been in the sampled frames, so a short video needs the image)."""


@dataclass(frozen=True)
class LedSpec:
    """The LED that marks the drive start."""

    colour: str = "red"
    exposure_s: float | None = None
    """Shutter time, s (None: the frame period)."""
    region_px: tuple[int, int, int, int] | None = None
    """Image region ``(u0, v0, u1, v1)`` to watch, or None: found by itself."""
    offset_s: float | None = None
    """A known drive start on the video's clock instead of an LED, s."""


@dataclass(frozen=True)
class TrackSpec:
    """A swim video's sidecar, validated."""

    path: Path
    points_px: tuple[tuple[float, float], ...]
    points_m: tuple[tuple[float, float], ...]
    camera_matrix: tuple[tuple[float, ...], ...] | None
    distortion: tuple[float, ...] | None
    markers: MarkerLayout | None
    blob: BlobSpec | None
    led: LedSpec
    window_s: float = 0.3
    """Savitzky-Golay window for the velocities, s."""
    order: int = 2
    record: dict[str, Any] = field(default_factory=dict)
    conditions: dict[str, Any] = field(default_factory=dict)
    refine: bool = False
    """Refine the known points on the video's first frames (``[homography] refine``)."""
    refine_window_px: int = REFINE_WINDOW_PX
    """Half side of the window each is refined in, px."""


@dataclass(frozen=True)
class PanelSpec:
    """A bench video's sidecar, validated."""

    path: Path
    kind: str
    pivot_px: tuple[float, float]
    radius_px: tuple[float, float] | None
    """The annulus of the angle tracker, px (None for a bending panel)."""
    polarity: str = "dark"
    zero_deg: float = 0.0
    load_frames: tuple[tuple[int, int], ...] = ()
    load_force: tuple[float, ...] = ()
    load_unit: str = "mN"
    record: dict[str, Any] = field(default_factory=dict)
    conditions: dict[str, Any] = field(default_factory=dict)
    bending: BendingSpec | None = None
    """A bending panel's points to track (``[bending]``), or None: the angle on its joint."""


@dataclass(frozen=True)
class BendingSpec:
    """The points of a bending panel a bench video tracks (``[bending]``): the panel runs
    from ``pivot_px`` (its clamped root, chord station 0) along ``zero_deg``."""

    px_per_m: float
    """The image scale at the panel, px/m."""
    tip_m: float
    """Chord station of the tip point, m (inside the free edge by more than ``band_px``)."""
    mid_m: float
    """Chord station of the mid-chord point, m."""
    band_px: float = 3.0
    """Half length along the chord of the band each point is measured in, px."""
    reach_px: float = 30.0
    """Half width across the chord of that band, px (at least 12): more than the deflection
    and the half thickness, less than the distance to anything else dark; its outer 6 px on
    each side are the local background."""


def sidecar_of(video: str | Path) -> Path:
    """The default sidecar of ``video``: the same name with ``.toml``."""
    return Path(video).with_suffix(".toml")


def _read(path: Path, schema: Table) -> dict[str, Any]:
    try:
        return validate(schema, read_toml(path), str(path))
    except FileNotFoundError:
        raise SpecError(f"{path}: sidecar not found (give --sidecar, or put VIDEO.toml "
                        "beside the video)") from None
    except SchemaError as exc:
        raise SpecError(str(exc)) from None
    except ValueError as exc:  # malformed TOML, a directory, a pipe
        raise SpecError(str(exc)) from None


def _check_record(path: Path, doc: dict[str, Any]) -> None:
    """``[record] experiment`` (default: the sidecar's stem) becomes the record's file name:
    one file name, with room for the record's suffix, checked here (before any work) as
    :func:`~foldfin.identification.record_format.write_record` checks it."""
    given = "experiment" in doc.get("record", {})
    experiment = doc["record"]["experiment"] if given else path.stem
    try:
        file_name(experiment, f"{path}: record.experiment"
                  + ("" if given else " (by default the sidecar's name)"))
    except PathError as exc:
        raise SpecError(str(exc)) from None


def load_track_spec(path: str | Path) -> TrackSpec:
    """Read and validate a swim video's sidecar; :class:`SpecError` with one line."""
    path = Path(path)
    doc = _read(path, TRACK_FILE)
    _check_record(path, doc)
    tank = doc["tank"]
    if "markers" in doc and "blob" in doc:
        raise SpecError(f"{path}: markers, blob: give one of them (markers on the robot, or "
                        "blob for an unmarked one)")
    if "markers" not in doc and "blob" not in doc:
        raise SpecError(f"{path}: markers: missing; give [markers] (ArUco markers on the "
                        "robot) or [blob] (an unmarked robot)")
    layout = None
    if "markers" in doc:
        m = doc["markers"]
        n = len(m["ids"])
        yaw = m.get("yaw_deg", [0.0] * n)
        for key, value in (("offsets_m", m["offsets_m"]), ("yaw_deg", yaw)):
            if len(value) != n:
                raise SpecError(f"{path}: markers.{key}: expected {n} item(s), one per "
                                f"marker id, got {len(value)}")
        try:
            layout = MarkerLayout(tuple(m["ids"]), tuple(tuple(o) for o in m["offsets_m"]),
                                  tuple(yaw), m["size_m"], m.get("dictionary", "DICT_4X4_50"))
        except ValueError as exc:
            raise SpecError(f"{path}: {exc}") from None
    blob = None
    if "blob" in doc:
        b = doc["blob"]
        background = b.get("background")
        blob = BlobSpec(**{**b, "offset_m": tuple(b.get("offset_m", (0.0, 0.0))),
                           "background": None if background is None
                           else path.parent / background})
    led_doc = doc.get("led", {})
    region = led_doc.get("region_px")
    if region is not None and not (region[2] > region[0] and region[3] > region[1]):
        raise SpecError(f"{path}: led.region_px: expected [u0, v0, u1, v1] with u1 > u0 and "
                        f"v1 > v0, got {region}")
    led = LedSpec(led_doc.get("colour", "red"), led_doc.get("exposure_s"),
                  None if region is None else tuple(region), led_doc.get("offset_s"))
    conditions = doc.get("conditions", {})
    for key in KINDS["camera"].required_conditions:
        if key not in conditions:
            raise SpecError(f"{path}: conditions.{key}: missing; the camera record needs the "
                            "drive of the run (mode, frequency_hz)")
    camera = doc.get("camera")
    problem = None if camera is None else lens_problem(camera["matrix"])
    if problem is not None:
        raise SpecError(f"{path}: camera.matrix: {problem}")
    smoothing = doc.get("smoothing", {})
    refine = doc.get("homography", {})
    return TrackSpec(path, tuple(tuple(p) for p in tank["points_px"]),
                     tuple(tuple(p) for p in tank["points_m"]),
                     None if camera is None else tuple(tuple(r) for r in camera["matrix"]),
                     None if camera is None else tuple(camera.get("distortion", ())),
                     layout, blob, led, smoothing.get("window_s", 0.3),
                     smoothing.get("order", 2), doc.get("record", {}), conditions,
                     refine.get("refine", False), refine.get("window_px", REFINE_WINDOW_PX))


def load_panel_spec(path: str | Path) -> PanelSpec:
    """Read and validate a bench video's sidecar; :class:`SpecError` with one line."""
    path = Path(path)
    doc = _read(path, PANEL_FILE)
    _check_record(path, doc)
    panel = doc["panel"]
    bending = doc.get("bending")
    radius = panel.get("radius_px")
    if radius is None and bending is None:
        raise SpecError(f"{path}: panel.radius_px: missing; the angle tracker needs the "
                        "annulus (or give [bending] for a bending panel)")
    if radius is not None and not radius[1] > radius[0]:
        raise SpecError(f"{path}: panel.radius_px: expected [inner, outer] with outer > inner, "
                        f"got {radius}")
    points = None
    if bending is not None:
        points = BendingSpec(**bending)
        if not points.mid_m < points.tip_m:
            raise SpecError(f"{path}: bending.mid_m: expected a station before tip_m "
                            f"({points.tip_m:g} m), got {points.mid_m:g} m")
    load = doc.get("load")
    if doc["kind"] == "load_deflection":
        if load is None:
            raise SpecError(f"{path}: load: missing; a load_deflection video needs the frames "
                            "of each held load and its force")
        if len(load["frames"]) != len(load["force"]):
            raise SpecError(f"{path}: load.force: expected {len(load['frames'])} item(s), one "
                            f"per load.frames entry, got {len(load['force'])}")
        for k, (a, b) in enumerate(load["frames"], 1):
            if b < a:
                raise SpecError(f"{path}: load.frames[{k}]: expected [first, last] with last "
                                f">= first, got {[a, b]}")
    elif load is not None:
        raise SpecError(f"{path}: load: only a load_deflection video has loads")
    return PanelSpec(path, doc["kind"], tuple(panel["pivot_px"]),
                     None if radius is None else tuple(radius),
                     panel.get("polarity", "dark"), panel.get("zero_deg", 0.0),
                     tuple(tuple(f) for f in load["frames"]) if load else (),
                     tuple(load["force"]) if load else (), load["unit"] if load else "mN",
                     doc.get("record", {}), doc.get("conditions", {}), points)


def check_against_video(spec: TrackSpec | PanelSpec, info: VideoInfo) -> None:
    """Refuse, with one line naming the sidecar's field (or the video), what the video cannot
    hold: a frame rate outside :data:`FPS_RANGE`; for a swim video a lens whose distortion
    does not invert on the known points (:data:`LENS_ROUND_TRIP_PX`), a known point or an LED
    region outside the frame, an LED exposure longer than the frame period, a drive start
    (``offset_s``) after the video's end, a smoothing window longer than the video, a blob
    area larger than the frame; for a bench video a pivot or an annulus reaching outside the
    frame, load frames beyond the video's last. Called before any frame is tracked."""
    if not FPS_RANGE[0] <= info.fps <= FPS_RANGE[1]:
        raise SpecError(f"{info.path}: the video's frame rate {info.fps:g} frames/s lies "
                        f"outside [{FPS_RANGE[0]:g}, {FPS_RANGE[1]:g}] (no camera films at it); "
                        "re-encode it with its true rate")
    w, h, path = info.width, info.height, spec.path
    frame = f"the video's {w} x {h} frame"
    if isinstance(spec, PanelSpec):
        px, py = spec.pivot_px
        if not (0 <= px < w and 0 <= py < h):
            raise SpecError(f"{path}: panel.pivot_px: {list(spec.pivot_px)} lies outside {frame}")
        r_out = spec.radius_px[1] if spec.radius_px is not None else 0.0
        if px - r_out < 0 or py - r_out < 0 or px + r_out > w or py + r_out > h:
            raise SpecError(f"{path}: panel.radius_px: an outer radius of {r_out:g} px about "
                            f"{list(spec.pivot_px)} reaches outside {frame}")
        last = max((b for _, b in spec.load_frames), default=-1)
        if last >= info.frame_count:
            raise SpecError(f"{path}: load.frames: frame {last} lies beyond the video's "
                            f"{info.frame_count} frames (0 to {info.frame_count - 1})")
        return
    outside = [k for k, (u, v) in enumerate(spec.points_px, 1)
               if not (0 <= u <= w and 0 <= v <= h)]
    if outside:
        raise SpecError(f"{path}: tank.points_px: point {outside[0]} "
                        f"{list(spec.points_px[outside[0] - 1])} lies outside {frame}")
    if spec.camera_matrix is not None:
        moved = lens_round_trip_px(spec.camera_matrix, spec.distortion, spec.points_px)
        worst = int(np.argmax(moved))
        if moved[worst] > LENS_ROUND_TRIP_PX:
            raise SpecError(f"{path}: camera.distortion: {list(spec.distortion or ())} does "
                            f"not invert on the known points: undistorted and distorted again, "
                            f"point {worst + 1} moves {moved[worst]:.3g} px (at most "
                            f"{LENS_ROUND_TRIP_PX:g}); check the lens' calibration")
    region = spec.led.region_px
    if region is not None and (region[2] > w or region[3] > h):
        raise SpecError(f"{path}: led.region_px: {list(region)} reaches outside {frame}")
    period = 1.0 / info.fps
    exposure = spec.led.exposure_s
    if exposure is not None and exposure > period * (1.0 + EXPOSURE_ROUNDING):
        raise SpecError(f"{path}: led.exposure_s: {exposure:g} s is longer than the frame "
                        f"period {period:.6g} s ({info.fps:g} frames/s); a shutter is open at "
                        "most one frame")
    length = info.frame_count / info.fps
    if spec.led.offset_s is not None and spec.led.offset_s >= length:
        raise SpecError(f"{path}: led.offset_s: {spec.led.offset_s:g} s is after the video's "
                        f"end ({length:.6g} s, {info.frame_count} frames at {info.fps:g} "
                        "frames/s): every frame would be before the drive")
    window = savgol_window(spec.window_s, info.fps, spec.order)
    if window > info.frame_count:
        raise SpecError(f"{path}: smoothing.window_s: {spec.window_s:g} s is a window of "
                        f"{window} frames at {info.fps:g} frames/s, longer than the video's "
                        f"{info.frame_count} frames")
    if spec.blob is not None and spec.blob.min_area_px > w * h:
        raise SpecError(f"{path}: blob.min_area_px: {spec.blob.min_area_px} px is more than "
                        f"{frame} ({w * h} px)")
