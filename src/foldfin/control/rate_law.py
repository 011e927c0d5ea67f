"""The heading loop's rate law: the yaw rate the robot can swim at each turn command, and the
rate a heading error asks for (docs/control.md, "The heading loop across the range").

The steady yaw rate r(u) (rad/s) at a held turn command u is measured with the model
(:func:`rate_curve`, once per configuration); its inverse (:func:`curve_command`) maps a
desired rate to the command that swims it, so that the loop is linear in the rate however
far from linear r(u) is (feedback linearisation of a static input nonlinearity: Fossen,
*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Wiley 2021, ch. 16).
:class:`RateProfile` shapes the desired rate: linear in the heading error near the target,
steeper far from it, and limited to a fraction of the fastest steady turn (the rate a
large step turns at).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.control.plant import Plant
from foldfin.model.command import Actuation

__all__ = ["PROFILE", "RATE_COMMANDS", "RateProfile", "curve_command", "desired_rate",
           "held_turn", "rate_curve", "rising_curve"]

RATE_COMMANDS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.625, 0.75, 0.875, 1.0)
"""The turn commands u (1) at which :func:`rate_curve` measures the steady yaw rate: finer
at small u, where the rate bends most."""

RATE_RUN = 20.0
"""How long each held command of :func:`rate_curve` is run from rest, s."""

RATE_STROKES = 6
"""Over how many whole strokes at the end of each run the steady rate is taken."""


def held_turn(config: Config, u: float, duration: float):
    """The record (20 samples/s) of ``duration`` s from rest with the turn command ``u`` held
    (the left fin's amplitude 1 - u, the right fin's 1: a left turn), in still water (the
    robot's own turn, whatever current the course has), or None if the run fails. What
    :func:`rate_curve` and :func:`foldfin.control.planning.turn_curve` measure."""
    plant = Plant(config.with_overrides({"run.sample_rate": 20.0, "current.kind": "none"}),
                  record=True)
    plant.reset()
    plant.command(Actuation.of(config).replace(amplitude_l=1.0 - u, amplitude_r=1.0),
                  "immediate")
    return plant.result() if plant.advance(duration) else None


def rising_curve(config: Config, commands: Sequence[float], duration: float,
                 measure: Callable[[Any], float]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(u, value): ``measure(record)`` of the :func:`held_turn` of ``duration`` s at each
    command of ``commands`` after the first (0: the value 0), up to the last command whose
    value still grows, so that the curve can be inverted (:func:`curve_command`)."""
    got_u, values = [0.0], [0.0]
    for u in commands[1:]:
        record = held_turn(config, u, duration)
        if record is None:
            break
        value = measure(record)
        if not value > values[-1]:
            break
        got_u.append(u)
        values.append(value)
    return tuple(got_u), tuple(values)


def curve_command(curve: tuple[tuple[float, ...], tuple[float, ...]], value: float) -> float:
    """The turn command u in [-1, 1] that swims the signed ``value`` on a measured ``curve``
    (:func:`rising_curve`: a yaw rate of :func:`rate_curve`, a curvature of
    :func:`foldfin.control.planning.turn_curve`; linear between its points, its last command
    beyond it; negative for a right turn)."""
    commands, values = curve
    return math.copysign(float(np.interp(abs(value), values, commands)), value)


@functools.lru_cache(maxsize=64)
def rate_curve(config: Config) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(u, r): the steady yaw rate r (rad/s) at each turn command u of
    :data:`RATE_COMMANDS` (the left fin's amplitude 1 - u, the right fin's 1: a left turn),
    up to the command of the fastest turn, so that r increases with u. Each from a run of
    :data:`RATE_RUN` s from rest held at u: the heading's change over its last
    :data:`RATE_STROKES` strokes over their duration (:func:`held_turn`, in still water).
    Cached per configuration."""
    period = config.drive.period

    def rate(record: Any) -> float:
        steady = record.time >= RATE_RUN - RATE_STROKES * period
        t, psi = record.time[steady], record["psi"][steady]
        return float((psi[-1] - psi[0]) / (t[-1] - t[0]))

    return rising_curve(config, RATE_COMMANDS, RATE_RUN, rate)


@dataclass(frozen=True)
class RateProfile:
    """The desired yaw rate of a heading error e (rad), with the near gain k (1/s, the
    loop's ``kp``): r_d = sign(e) min(fraction r_top, k |e| + (far_gain - k)
    max(0, |e| - near)), r_top the fastest steady rate (rad/s)."""

    far_gain: float = 0.7
    """Slope of the desired rate beyond ``near``, 1/s."""
    near: float = math.radians(20.0)
    """Heading error within which the desired rate is k e, rad."""
    fraction: float = 0.85
    """The largest desired rate as a fraction of the fastest steady turn's, 1."""

    def __post_init__(self) -> None:
        for name in ("far_gain", "near"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"RateProfile.{name}: expected a number >= 0, got {value!r}")
        if not 0.0 < self.fraction <= 1.0:
            raise ValueError(f"RateProfile.fraction: expected a number in (0, 1], got "
                             f"{self.fraction!r}")


PROFILE = RateProfile()
"""The heading loop's rate profile (its defaults)."""


def desired_rate(error: float, gain: float, top: float,
                 profile: RateProfile = PROFILE) -> float:
    """The yaw rate (rad/s) the heading ``error`` (rad) asks for under ``profile`` with the
    near ``gain`` (1/s) and the fastest steady rate ``top`` (rad/s)."""
    size = abs(error)
    rate = gain * size + (profile.far_gain - gain) * max(0.0, size - profile.near)
    return math.copysign(min(profile.fraction * top, rate), error)
