"""The LED that marks the drive start: its level per frame and its onset to a fraction of a
frame.

The level of frame ``k`` is the sum of the LED's colour channel over a small region (given in
the sidecar, or found by itself: :class:`LedFinder`, the box where that channel first rises by
much over three frames, on the tracked robot: the LED rides on it, so fish, ripples or a hand
elsewhere in the tank neither set the threshold nor are taken for it). A camera integrates
light over its exposure ``T`` centred on the frame's time ``t_k = k / fps``, so the frame
during whose exposure the LED switches on at ``t_on`` is lit for the fraction ``f = (t_k + T/2
- t_on) / T`` of it, and its level lies that fraction of the way from the off level to the on
level: :func:`led_onset` fits ``t_on`` to the levels of the frames around the switch. Where no
frame straddles it (a short exposure, the switch between two exposures) the onset is the middle
of the dark interval between them. A saturated LED core makes the level rise faster than its
lit fraction; the onset is then early by a part of the exposure, within one frame (measured in
``benchmarks/bench_track.py``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from foldfin.video.opencv import cv2
from foldfin.video.source import VideoInfo, frames

__all__ = ["CHANNELS", "RELIABLE_CONTRAST", "LedFinder", "LedOnset", "LedSearch", "TINT_SHARE",
           "led_level", "led_onset", "motion_not_led", "tint_level"]

CHANNELS = {"blue": 0, "green": 1, "red": 2, "white": None}
"""LED colour -> BGR channel index (white: the grey level)."""
RELIABLE_CONTRAST = 10.0
"""The least contrast (on - off) / noise of a reliable onset: below it the noise, a codec's
flicker or something moving through the region, may have set the onset's frame."""
TINT_SHARE = 0.25
"""The least rise of a coloured LED's tint across its onset, a fraction of its channel's rise
(:func:`motion_not_led`)."""
_BOX = 9
"""Side of the region found by itself, px (an LED spot and its glow at 640 x 480)."""


def _channel(frame: np.ndarray, colour: str) -> np.ndarray:
    index = CHANNELS[colour]
    if index is None:
        return cv2().cvtColor(frame, cv2().COLOR_BGR2GRAY)
    return frame[:, :, index]


def led_level(frame: np.ndarray, colour: str, region: tuple[int, int, int, int]) -> float:
    """Sum of the LED's channel over ``region`` ``(u0, v0, u1, v1)`` (end exclusive)."""
    u0, v0, u1, v1 = region
    return float(_channel(frame, colour)[v0:v1, u0:u1].sum(dtype=np.float64))


def tint_level(frame: np.ndarray, colour: str, region: tuple[int, int, int, int]) -> float:
    """Sum over ``region`` of the LED's tint: its channel less the mean of the other two
    (levels; 0 for a white LED, which has no tint). A grey thing moving through the region (a
    marker, the hull, a shadow) or a change of the light barely moves it; a coloured LED
    switching on raises it as much as its own channel."""
    index = CHANNELS[colour]
    if index is None:
        return 0.0
    u0, v0, u1, v1 = region
    patch = frame[v0:v1, u0:u1].astype(np.float64)
    others = [i for i in range(3) if i != index]
    return float(np.sum(patch[:, :, index] - 0.5 * (patch[:, :, others[0]]
                                                     + patch[:, :, others[1]])))


Window = tuple[int, int, int, int]
"""``(u0, v0, u1, v1)``, px, end exclusive."""


def _inside(where: tuple[int, int], window: Window | None) -> bool:
    return window is None or (window[0] <= where[0] < window[2]
                              and window[1] <= where[1] < window[3])


class LedFinder:
    """Finds the LED by itself: feed it every frame, with the window where the tracked robot
    is; the region where the LED's channel first rose much over three frame intervals (a
    switch that straddles an exposure spreads its rise over two frames), box-filtered over
    5 px, a saturated pixel (>= 250) counting as 1000 levels: a lit LED saturates its core, a
    white plate or an orange fin sliding over the floor does not.

    The rise is measured over the whole frame and inside the robot's window. The noise of the
    whole frame is the typical rise of its first ten frames; where something moves elsewhere
    in them (fish, ripples, a hand), that exceeds :attr:`MOVING` times the window's own, and
    the LED is looked for in the window only, against the window's noise. Either way a rise
    counts only inside the robot's window of its frame (a frame where the robot is not known
    has none: anywhere counts)."""

    SPAN = 3
    """Frame intervals over which a rise is measured."""
    MOVING = 5.0
    """Ratio of the whole frame's first rises to the robot window's above which something
    other than noise moves in the frame (the sensor's and the codec's noise alone make the
    whole frame's about twice a 140 px window's; a fish's edge, tens of times)."""

    HISTORY = 6
    """Frames over which each pixel's own spread of the LED's tint is taken."""
    TINT_SCORE = 8.0
    """Rise of the tint, in that pixel's spread plus one level, that may be the LED's."""
    PERSIST = 2
    """Frames after such a rise during which it must stay at least half up."""

    def __init__(self, colour: str) -> None:
        self.colour = colour
        self.rises: list[tuple[float, tuple[int, int]]] = []
        self.near: list[tuple[float, tuple[int, int], Window] | None] = []
        """Per frame with a rise: the largest rise inside the robot's window, where it is and
        the window (None: the robot's place not known)."""
        self._recent: deque[np.ndarray] = deque(maxlen=self.SPAN)
        self._tint: deque[np.ndarray] = deque(maxlen=self.HISTORY + self.SPAN)
        self._pending: list[tuple[tuple[int, int], float, float]] = []
        """Rises of the tint not yet confirmed: where, the level before and the rise."""
        self._watched = 0
        self.steady: tuple[int, int] | None = None
        """Where the LED's colour rose and stayed (see :meth:`_watch_tint`; None: not yet)."""

    def feed(self, frame: np.ndarray, window: Window | None = None) -> None:
        """The next frame and the window around the robot in it (None: not known)."""
        cv = cv2()
        channel = _channel(frame, self.colour)
        feature = channel.astype(np.float32) + 1000.0 * (channel >= 250)
        now = cv.boxFilter(feature, -1, (5, 5))
        if len(self._recent) == self.SPAN:
            rise = now - self._recent[0]
            _, peak, _, loc = cv.minMaxLoc(rise)
            self.rises.append((float(peak), (int(loc[0]), int(loc[1]))))
            near = None
            if window is not None:
                u0, v0, u1, v1 = window
                if u1 > u0 and v1 > v0:
                    _, p, _, at = cv.minMaxLoc(rise[v0:v1, u0:u1])
                    near = (float(p), (int(at[0]) + u0, int(at[1]) + v0), window)
            self.near.append(near)
        self._recent.append(now)
        if self.colour != "white" and self.steady is None:
            self._watch_tint(frame, window)

    def _watch_tint(self, frame: np.ndarray, window: Window | None) -> None:
        """The LED's tint (its channel less the mean of the other two, box-filtered over
        5 px) per pixel against its own past, inside the robot's window: a rise over
        :attr:`SPAN` frames is significant at :attr:`TINT_SCORE` times that pixel's spread
        over the :attr:`HISTORY` frames before, plus one level. A change of the light scales
        the floor's grey and a codec's blocks change every channel alike, so neither moves
        the tint; a dark fish or the robot's black and white markers have little. The
        largest significant rise of each of the :attr:`PERSIST` frames from the first is a
        candidate (the drive starts with the LED, so the robot's first motion competes with
        it); a candidate that falls under half its rise within :attr:`PERSIST` more frames
        is dropped (a codec's flicker at a key frame), and the largest one left is the
        LED's."""
        if window is None:
            self._pending.clear()
            return
        cv = cv2()
        index = CHANNELS[self.colour]
        others = [i for i in range(3) if i != index]
        bgr = frame.astype(np.float32)
        tint = cv.boxFilter(bgr[:, :, index] - 0.5 * (bgr[:, :, others[0]]
                                                       + bgr[:, :, others[1]]), -1, (5, 5))
        self._pending = [(at, base, rise) for at, base, rise in self._pending
                         if tint[at[1], at[0]] - base >= 0.5 * rise]
        if self._pending:
            self._watched += 1
            if self._watched > 2 * self.PERSIST:
                self.steady = max(self._pending, key=lambda c: c[2])[0]
                return
        else:
            self._watched = 0
        self._tint.append(tint)
        u0, v0, u1, v1 = window
        if len(self._tint) < self.HISTORY + self.SPAN or self._watched > self.PERSIST \
                or u1 <= u0 or v1 <= v0:
            return
        past = np.stack([t[v0:v1, u0:u1] for t in list(self._tint)[:self.HISTORY]])
        base = past[-1]
        rise = tint[v0:v1, u0:u1] - base
        rise[rise < self.TINT_SCORE * (past.std(axis=0) + 1.0)] = 0.0
        _, peak, _, at = cv.minMaxLoc(rise)
        if peak > 0.0:
            u, v = int(at[0]), int(at[1])
            self._pending.append(((u + u0, v + v0), float(base[v, u]), float(peak)))

    def _near_floor(self) -> float | None:
        first = [n[0] for n in self.near[:10] if n is not None]
        return float(np.median(first)) if len(first) >= 5 else None

    def found(self, width: int, height: int) -> tuple[int, int, int, int] | None:
        """The box around the first rise on the robot above eight times the noise (see the
        class), as soon as there is one: the robot rests until the drive starts, which the LED
        marks, so the LED is the first thing on it to change; once on it moves with the
        robot, which changes more. Where something moves elsewhere in the frame, a coloured
        LED is the confirmed rise of its tint (:meth:`_watch_tint`) alone, which neither a
        grey change nor a blink makes; where nothing does and no rise stands out, the tint's
        too. None until then."""
        if len(self.rises) < 10:
            return None
        # the first three rises alone where they are lower: a camera started shortly before
        # the drive has the LED's and the robot's first rises among the first ten
        first = [p for p, _ in self.rises[:10]]
        floor = min(float(np.median(first)), float(np.median(first[:3])))
        near_floor = self._near_floor()
        if near_floor is not None and floor > self.MOVING * max(near_floor, 1.0):
            if self.colour != "white":
                return None if self.steady is None else self._box(self.steady, width, height)
            above = [n[1] for n in self.near
                     if n is not None and n[0] > 8.0 * max(near_floor, 1.0)]
        else:
            above = [loc for (p, loc), n in zip(self.rises, self.near)
                     if p > 8.0 * max(floor, 1.0) and _inside(loc, None if n is None else n[2])]
        if above:
            return self._box(above[0], width, height)
        return None if self.steady is None else self._box(self.steady, width, height)

    def largest(self, width: int, height: int) -> tuple[int, int, int, int] | None:
        """The box around the largest rise on the robot (when no rise stands out; anywhere
        when the robot's place was never known), or None."""
        near = [(n[0], n[1]) for n in self.near if n is not None]
        if near:
            return self._box(max(near)[1], width, height)
        if not self.rises:
            return None
        return self._box(max(self.rises)[1], width, height)

    @staticmethod
    def _box(where: tuple[int, int], width: int, height: int) -> tuple[int, int, int, int]:
        u, v = where
        h = _BOX // 2
        return (max(0, u - h), max(0, v - h), min(width, u + h + 1), min(height, v + h + 1))


class LedSearch:
    """The LED's level per frame as the video is read: :meth:`feed` it every frame.

    In the given ``region`` ``(u0, v0, u1, v1)`` (px, end exclusive) from the first frame;
    without one, in the region :class:`LedFinder` finds (on the robot: each frame is fed with
    the window where the robot is), from the last :attr:`RECENT` frames before it was found
    on; where no rise stands out, :meth:`finish` takes the largest one and reads the video
    again for its levels. :meth:`steady_levels` takes the light's flicker out of them.
    """

    RECENT = 48
    """Frames kept while the LED is looked for (it is found within ten frames of the first ten
    from its switch on), so that its level before the switch is known."""
    FLICKER = 0.005
    """Spread of the frame's mean level, a fraction of it, above which the light flickers
    (the sensor's noise, the codec, fish and a hand reaching in move the mean of 20,000
    pixels by under 0.05 % in :class:`~foldfin.video.render.Footage`'s render; a flicker of
    3 % by 2.6 %)."""

    def __init__(self, colour: str, region: tuple[int, int, int, int] | None,
                 info: VideoInfo) -> None:
        self.colour = colour
        self.region = region
        self.info = info
        self.finder = LedFinder(colour) if region is None else None
        self.levels: list[float] = []
        """Level per frame from frame :attr:`first` (sum of the channel over the region)."""
        self.tints: list[float] = []
        """The LED's tint per frame from frame :attr:`first` (:func:`tint_level`)."""
        self.first = 0
        self._recent: deque[np.ndarray] = deque(maxlen=self.RECENT)
        self._light: list[float] = []
        """Mean level of the LED's channel over the frame (every fourth pixel), per frame."""

    def feed(self, k: int, frame: np.ndarray, window: Window | None = None) -> None:
        """Frame ``k`` (BGR), the frames being fed in order from 0, and the window around the
        robot in it (None: not known)."""
        self._light.append(float(_channel(frame, self.colour)[::4, ::4].mean()))
        if self.region is not None:
            self.levels.append(led_level(frame, self.colour, self.region))
            self.tints.append(tint_level(frame, self.colour, self.region))
            return
        assert self.finder is not None
        self.finder.feed(frame, window)
        self._recent.append(frame)
        self.region = self.finder.found(self.info.width, self.info.height)
        if self.region is not None:
            self.first = k + 1 - len(self._recent)
            self.levels = [led_level(f, self.colour, self.region) for f in self._recent]
            self.tints = [tint_level(f, self.colour, self.region) for f in self._recent]
            self._recent.clear()

    def finish(self) -> None:
        """After the last frame: where nothing stood out, the largest rise's levels."""
        if self.region is not None or self.finder is None:
            return
        self.region = self.finder.largest(self.info.width, self.info.height)
        if self.region is not None:
            self.first = 0
            self.levels, self.tints = [], []
            for f in frames(self.info):
                self.levels.append(led_level(f, self.colour, self.region))
                self.tints.append(tint_level(f, self.colour, self.region))

    def steady_levels(self) -> np.ndarray:
        """:attr:`levels`, each divided by its frame's light relative to the first frames'
        where the light flickers (the frame's mean level over the first :attr:`RECENT`
        frames spreads by more than :attr:`FLICKER`): a flicker scales the LED's region as
        the whole frame. Where it does not, the levels as read."""
        levels = np.array(self.levels, dtype=np.float64)
        light = np.array(self._light[self.first:self.first + levels.size])
        head = np.array(self._light[:self.RECENT])
        if light.size != levels.size or head.size < 10 \
                or float(np.std(head)) <= self.FLICKER * float(np.mean(head)):
            return levels
        return levels * (float(np.mean(head)) / light)


@dataclass(frozen=True)
class LedOnset:
    """When the LED switched on."""

    time_s: float
    """Onset on the video's clock (frame ``k`` at ``k / fps``), s."""
    frame: int
    """The first frame lit for at least half its exposure."""
    fraction: float
    """Lit fraction of the exposure of the straddling frame (0 or 1: none straddles)."""
    contrast: float
    """(on - off) / noise of the level: below :data:`RELIABLE_CONTRAST` the onset is
    unreliable."""


def _off_level(head: np.ndarray) -> tuple[float, float]:
    """The off level of the LED (the median of ``head``) and its noise (the median absolute
    deviation, scaled to a standard deviation)."""
    off = float(np.median(head))
    # a codec repeats a still frame exactly (no noise at all), then flickers at its next key
    # frame: the noise is floored at 0.5 % of the off level
    return off, max(1.4826 * float(np.median(np.abs(head - off))), 0.005 * abs(off), 1.0)


def led_onset(levels: np.ndarray, fps: float, exposure_s: float, first_frame: int = 0
              ) -> LedOnset | None:
    """The LED's onset from its level per frame (from frame ``first_frame`` on), or None when
    it never switches on (no rise of at least 10 noise levels above the first frames' level).

    The off level and its noise come from the first frames (the median and the median
    absolute deviation, at least 0.5 % of the off level; where those frames begin with three
    or more under the middle of their range and end over it, the latter 10 of the former's
    noise levels above them, from the dark ones alone: the camera started shortly before
    the switch); the first frame 10 noise levels above it is
    the LED's. The onset is the ``t_on`` whose modelled levels
    ``off + (on - off) f_j(t_on)``, the on level fitted with it, best fit (least squares, a
    search to a thousandth of a frame) the two frames before that one, it, and the one
    after: the middle of the onsets whose squared error is within one noise level squared of
    the least.
    """
    x = np.asarray(levels, dtype=np.float64)
    if x.size < 4:
        return None
    head = x[: max(3, min(x.size // 10, 15))]
    off, noise = _off_level(head)
    dark = np.flatnonzero(head < 0.5 * (head.min() + head.max()))
    if dark.size >= 3 and dark[-1] == dark.size - 1:
        # the head's first frames dark and the rest lit, 10 of the dark ones' noise above
        # them (a camera started shortly before the switch): the dark ones are the off level
        dark_off, dark_noise = _off_level(head[:dark.size])
        if float(np.median(head[dark.size:])) - dark_off > 10 * dark_noise:
            off, noise = dark_off, dark_noise
    above = np.flatnonzero(x - off > 10 * noise)
    if above.size == 0:
        return None
    k1 = int(above[0])
    period = 1.0 / fps
    frames = np.arange(max(0, k1 - 2), min(x.size, k1 + 2))
    t_j = (frames + first_frame) * period
    candidates = np.linspace(t_j[0] - period, t_j[-1] + period,
                             int(round((t_j[-1] - t_j[0] + 2 * period) / period * 1000)) + 1)
    lit = np.clip((t_j[None, :] + exposure_s / 2 - candidates[:, None]) / exposure_s, 0, 1)
    rise = x[frames] - off
    # the on level is fitted with the onset (least squares, closed form for each onset): the
    # frames after the switch also change as the LED, on the robot, starts to move
    weight = np.sum(lit * lit, axis=1)
    span_c = np.where(weight > 0, np.sum(lit * rise, axis=1) / np.maximum(weight, 1e-12), 0.0)
    sse = np.sum((rise[None, :] - span_c[:, None] * lit) ** 2, axis=1)
    # the middle of the onsets that fit within one noise level: a point where an exposure
    # straddles the switch, the dark interval between two exposures where none does
    best = np.flatnonzero(sse <= sse.min() + noise ** 2)
    t_on = float(0.5 * (candidates[best[0]] + candidates[best[-1]]))
    span = float(span_c[np.argmin(sse)])
    f = np.clip((t_j + exposure_s / 2 - t_on) / exposure_s, 0, 1)
    half = f >= 0.5 - 1e-9
    k = int(frames[np.flatnonzero(half)[0]] if half.any() else k1) + first_frame
    straddle = f[(f > 0) & (f < 1)]
    return LedOnset(t_on, k, float(straddle[0]) if straddle.size else 1.0, span / noise)


def motion_not_led(onset: LedOnset, levels: np.ndarray, tints: np.ndarray,
                   first_frame: int = 0) -> str | None:
    """Why the rise at ``onset`` is not a coloured LED's, one line, or None where it is. Across
    the onset (the median of the two frames after it over that of the two frames before the
    one it straddles) the region's tint (``tints``, :func:`tint_level`) must rise by at least
    :data:`TINT_SHARE` of its channel's level (``levels``, :func:`led_level`; both per frame
    from frame ``first_frame``). A red LED raises its tint by about half its channel's rise
    (the render's, its spot's core 0.3 white; 0.53 measured), a grey or black-and-white part
    of the robot moving through the region when the drive starts, with no LED lit, by 0.04."""
    x = np.asarray(levels, dtype=np.float64)
    t = np.asarray(tints, dtype=np.float64)
    k = onset.frame - first_frame
    if k - 3 < 0 or k + 3 > x.size:
        return None
    before, after = slice(k - 3, k - 1), slice(k + 1, k + 3)
    rise = float(np.median(x[after]) - np.median(x[before]))
    tint = float(np.median(t[after]) - np.median(t[before]))
    if rise > 0 and tint >= TINT_SHARE * rise:
        return None
    return (f"the rise at frame {onset.frame} is not the LED's colour (its tint rises by "
            f"{tint / rise if rise > 0 else 0.0:.2f} of its level's, a coloured LED's by "
            f"{TINT_SHARE:g} at least): time zero would come from motion, not the LED")
