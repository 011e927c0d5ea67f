"""A linear yaw model identified from the model's step responses, and the heading loop's
gain and phase margins.

The stroke-averaged yaw rate r (rad/s) answers a step of the turn command u (1, the heading
loop's :func:`~foldfin.control.controllers.differential_amplitudes`) as Nomoto's first-order
model (K. Nomoto et al., "On the steering qualities of ships", Int. Shipbuilding Progress 4,
1957; Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Wiley
2021, section 7.2) with a dead time tau:

    r(s) / u(s) = K e^(-tau s) / (1 + T s),    psi(s) = r(s) / s.

The heading loop (:class:`~foldfin.control.controllers.HeadingPID`: u = kp e + ki int(e) -
kd r, decided every control period h and held) is, around the loop,

    L(s) = (kp + ki / s + kd s) ZOH(s) K e^(-tau s) / (s (1 + T s)),
    ZOH(s) = (1 - e^(-h s)) / (h s),

whose gain and phase margins (Skogestad & Postlethwaite, *Multivariable Feedback Control*,
2nd ed., Wiley 2005, section 2.4) :func:`margins` finds on the frequency axis.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, least_squares, minimize_scalar

from foldfin.config.params import Config
from foldfin.control.controllers import differential_amplitudes
from foldfin.control.plant import Plant
from foldfin.control.run import start_state

__all__ = ["Margins", "NomotoModel", "fit_nomoto", "heading_loop", "identify_yaw_model",
           "margins", "stroke_averaged_rate"]

Response = Callable[[np.ndarray], np.ndarray]
"""A frequency response: angular frequencies (rad/s) -> complex values."""


@dataclass(frozen=True)
class NomotoModel:
    """r / u = K e^(-tau s) / (1 + T s): the stroke-averaged yaw rate's answer to the turn
    command."""

    gain: float
    """K, rad/s per unit of turn command (positive: u > 0 turns left)."""
    time_constant: float
    """T, s."""
    delay: float
    """tau, s."""

    def __post_init__(self) -> None:
        for name in ("gain", "time_constant", "delay"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"yaw model: {name}: expected a finite number, got {value!r}")
        if self.time_constant <= 0:
            raise ValueError(f"yaw model: time_constant: expected a number > 0 (s), got "
                             f"{self.time_constant!r}")
        if self.delay < 0:
            raise ValueError(f"yaw model: delay: expected a number >= 0 (s), got "
                             f"{self.delay!r}")

    def step(self, t: np.ndarray, u: float) -> np.ndarray:
        """The yaw rate (rad/s) at times ``t`` (s) after a step of ``u`` at t = 0."""
        lag = np.clip(np.asarray(t, dtype=float) - self.delay, 0.0, None)
        return self.gain * u * (1.0 - np.exp(-lag / self.time_constant))

    def response(self, w: np.ndarray) -> np.ndarray:
        """r / u at angular frequencies ``w`` (rad/s)."""
        s = 1j * np.asarray(w, dtype=float)
        return self.gain * np.exp(-self.delay * s) / (1.0 + self.time_constant * s)


def fit_nomoto(t: np.ndarray, r: np.ndarray, u: float, delay: float | None = None,
               max_delay: float | None = None) -> NomotoModel:
    """The Nomoto model of a yaw-rate step response ``r`` (rad/s, at times ``t`` s after a
    step of ``u`` at t = 0): K and T by least squares on the samples after the dead time
    (K is linear, T searched on a log scale), with the dead time ``delay`` (s) given, or
    (None) the one in [0, ``max_delay``] s (default: a third of the record) that fits
    best."""
    if delay is None:
        t = np.asarray(t, dtype=float)
        top = float(t[-1]) / 3.0 if max_delay is None else max_delay
        found = minimize_scalar(lambda d: _misfit(t, r, u, d), bounds=(0.0, top),
                                method="bounded", options={"xatol": 1e-6})
        return fit_nomoto(t, r, u, float(found.x))
    return _fit_fixed(t, r, u, delay)


def _misfit(t: np.ndarray, r: np.ndarray, u: float, delay: float) -> float:
    """The RMS residual over every sample of the model fitted with ``delay``."""
    model = _fit_fixed(t, r, u, delay)
    return float(np.sqrt(np.mean((model.step(t, u) - np.asarray(r, dtype=float)) ** 2)))


def _fit_fixed(t: np.ndarray, r: np.ndarray, u: float, delay: float) -> NomotoModel:
    t, r = np.asarray(t, dtype=float), np.asarray(r, dtype=float)
    keep = t > delay
    if np.count_nonzero(keep) < 3:
        raise ValueError(f"yaw model: expected at least 3 samples after the delay {delay:g} "
                         f"s, got {np.count_nonzero(keep)}")
    if u == 0:
        raise ValueError("yaw model: u: expected a non-zero step, got 0")
    tt, rr = t[keep] - delay, r[keep]

    def gain_of(time_constant: float) -> tuple[float, np.ndarray]:
        shape = u * (1.0 - np.exp(-tt / time_constant))
        k = float(shape @ rr / (shape @ shape))
        return k, k * shape - rr

    span = float(tt[-1])
    fit = least_squares(lambda x: gain_of(math.exp(x[0]))[1], [math.log(span / 5.0)],
                        bounds=([math.log(span * 1e-4)], [math.log(span * 1e2)]),
                        x_scale=1.0, xtol=1e-14, ftol=1e-14, gtol=1e-14)
    time_constant = math.exp(float(fit.x[0]))
    return NomotoModel(gain_of(time_constant)[0], time_constant, delay)


def stroke_averaged_rate(t: np.ndarray, psi: np.ndarray, period: float
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(times s, yaw rate rad/s): the mean yaw rate over one stroke ``period`` (s) centred
    on each time, (psi(t + T/2) - psi(t - T/2)) / T, at the samples where the whole window
    lies in the record (``psi`` unwrapped, rad)."""
    t, psi = np.asarray(t, dtype=float), np.asarray(psi, dtype=float)
    half = 0.5 * period
    keep = (t - half >= t[0]) & (t + half <= t[-1])
    tc = t[keep]
    rate = (np.interp(tc + half, t, psi) - np.interp(tc - half, t, psi)) / period
    return tc, rate


def identify_yaw_model(config: Config, u: float = 0.5, settle: float | None = None,
                       duration: float | None = None) -> NomotoModel:
    """The Nomoto model of ``config`` (its fin type and drive) from a simulated step: swim
    straight for ``settle`` s (default 8 strokes), then hold the turn command ``u`` for
    ``duration`` s (default 12 strokes); the stroke-averaged yaw rate (centred: it adds no
    lag) after the step, less its value before it, fitted with its dead time found in [0,
    one stroke]."""
    period = config.drive.period
    settle = 8 * period if settle is None else settle
    duration = 12 * period if duration is None else duration
    plant = Plant(config.with_overrides({"run.duration": settle + duration}), record=True)
    plant.reset(start_state(config, (0.0, 0.0, 0.0)))
    if not plant.advance(settle):
        raise RuntimeError(f"yaw model: the straight run failed: {plant.result().message}")
    left, right = differential_amplitudes(u)
    plant.set_amplitudes(left, right)
    if not plant.advance(settle + duration):
        raise RuntimeError(f"yaw model: the turning run failed: {plant.result().message}")
    result = plant.result()
    tc, rate = stroke_averaged_rate(result.time, result["psi"], period)
    before = rate[tc <= settle - 0.5 * period]
    base = float(before[-1]) if before.size else 0.0
    after = tc >= settle
    return fit_nomoto(tc[after] - settle, rate[after] - base, u, max_delay=period)


def heading_loop(model: NomotoModel, gains: Mapping[str, float], control_period: float
                 ) -> Response:
    """L(jw) of the heading loop (the module's docstring) with ``gains`` (kp 1/rad, ki
    1/(rad s), kd s/rad; others ignored) decided every ``control_period`` s."""
    kp, ki, kd = gains["kp"], gains.get("ki", 0.0), gains.get("kd", 0.0)
    h = control_period

    def loop(w: np.ndarray) -> np.ndarray:
        s = 1j * np.asarray(w, dtype=float)
        hold = (1.0 - np.exp(-h * s)) / (h * s)
        return (kp + ki / s + kd * s) * hold * model.response(w) / s

    return loop


@dataclass(frozen=True)
class Margins:
    """The stability margins of a loop (NaN: no crossing in the searched band)."""

    gain_margin: float
    """1 / |L| where the phase crosses -180 degrees (the factor the gain may grow by), 1."""
    phase_margin_deg: float
    """180 degrees + the phase where |L| crosses 1, deg."""
    crossover: float
    """Gain-crossover frequency (|L| = 1), rad/s."""
    phase_crossover: float
    """Phase-crossover frequency (phase -180 degrees), rad/s."""

    @property
    def gain_margin_db(self) -> float:
        """The gain margin in dB."""
        return 20.0 * math.log10(self.gain_margin) if self.gain_margin > 0 else math.nan

    def to_dict(self) -> dict[str, float]:
        return {"gain_margin": self.gain_margin, "gain_margin_db": self.gain_margin_db,
                "phase_margin_deg": self.phase_margin_deg, "crossover_rad_s": self.crossover,
                "phase_crossover_rad_s": self.phase_crossover}


def margins(loop: Response, w_low: float = 1e-3, w_high: float = 1e3,
            points: int = 4000) -> Margins:
    """The first gain and phase crossings of ``loop`` from ``w_low`` to ``w_high`` (rad/s),
    bracketed on a log grid of ``points`` frequencies (the phase unwrapped along it) and
    refined with Brent's method."""
    w = np.geomspace(w_low, w_high, points)
    values = loop(w)
    magnitude = np.log(np.abs(values))
    phase = np.unwrap(np.angle(values))
    # the unwrapped phase at any w, continuous with the grid's
    def phase_at(x: float) -> float:
        p = float(np.angle(loop(np.array([x]))[0]))
        ref = float(np.interp(math.log(x), np.log(w), phase))
        return p + 2 * math.pi * round((ref - p) / (2 * math.pi))

    def first_root(f: np.ndarray, g: Callable[[float], float]) -> float:
        cross = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) <= 0)
        if cross.size == 0:
            return math.nan
        i = int(cross[0])
        if f[i] == 0:
            return float(w[i])
        return float(brentq(g, w[i], w[i + 1], xtol=1e-14, rtol=1e-13))

    wc = first_root(magnitude, lambda x: math.log(abs(loop(np.array([x]))[0])))
    wp = first_root(phase + math.pi, lambda x: phase_at(x) + math.pi)
    pm = math.degrees(phase_at(wc) + math.pi) if math.isfinite(wc) else math.nan
    gm = 1.0 / abs(loop(np.array([wp]))[0]) if math.isfinite(wp) else math.nan
    return Margins(float(gm), pm, wc, wp)
