"""What a controller may set on the drive at a control instant: :class:`Actuation`,
the command the engine reads from its parameter vector (the torque laws themselves are
:mod:`foldfin.model.kernels.actuation`).

Open loop, the drive is the configuration's (:meth:`Actuation.of`): both fins at amplitude 1,
the configuration's eps_T, eps_P, frequency and mode, and the engine's run is bitwise the
run of that configuration with no controller (``docs/model.md``, "Actuation a controller can
set").
A closed loop (:mod:`foldfin.control`) writes an Actuation into the parameter vector with
:func:`foldfin.model.packing.set_actuation`; the numpy reference reads the same object
(:class:`foldfin.model.reference.ReferenceModel`'s ``actuation``), so that the
engine-vs-reference tests cover it.

When a change takes effect: the amplitudes immediately or at the next stroke boundary, as
the controller declares (:data:`APPLY`); the stroke timing (frequency, eps_T, eps_P) and the
mode always at the next stroke boundary, where a new stroke cycle starts (a mid-stroke
change of the timing would make the waveform's phase jump).

This module imports nothing of the engine (the reference may read it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from foldfin.config.params import MODES, Config, Drive

__all__ = ["APPLY", "MAX_AMPLITUDE", "TIMING_FIELDS", "Actuation", "fin_drive"]

MAX_AMPLITUDE = 2.0
"""Largest amplitude a controller may set (dimensionless): twice the configuration's Eq. 17
torque, a margin above the paper's motors' use of their torque (Sec. 4.3)."""

APPLY = ("immediate", "stroke")
"""When an amplitude change takes effect: at the control instant, or at the next stroke
boundary."""

TIMING_FIELDS = ("eps_t_l", "eps_t_r", "eps_p_l", "eps_p_r", "frequency", "mode")
"""The fields that change the stroke waveform's timing or the mode: applied at the next
stroke boundary whatever the controller declares."""


@dataclass(frozen=True)
class Actuation:
    """The settable drive: per-fin amplitude and stroke ratios, frequency and mode.

    Errors name a field as ``actuation.<field>``."""

    amplitude_l: float = 1.0
    """a_L: scale of the left fin's Eq. 17 torque, dimensionless, in [0, MAX_AMPLITUDE]
    (1: the configuration's torque; 0: no drive torque, the fin left free)."""
    amplitude_r: float = 1.0
    """a_R: scale of the right fin's Eq. 17 torque, dimensionless, in [0, MAX_AMPLITUDE]."""
    eps_t_l: float = 1.0
    """eps_T of the left fin, T_r / T_p, dimensionless (> 0)."""
    eps_t_r: float = 1.0
    """eps_T of the right fin, dimensionless (> 0)."""
    eps_p_l: float = 3.0
    """eps_P of the left fin, P_p / P_r, dimensionless (> 0)."""
    eps_p_r: float = 3.0
    """eps_P of the right fin, dimensionless (> 0)."""
    frequency: float = 0.75
    """f: stroke frequency of both fins, Hz (> 0)."""
    mode: str = "straight"
    """The paper's mode: "straight", "turn-left" (right fin driven, left passive) or
    "turn-right"."""

    def __post_init__(self) -> None:
        for name in ("amplitude_l", "amplitude_r"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not 0.0 <= value <= MAX_AMPLITUDE:
                raise ValueError(f"actuation.{name}: expected a number in [0, "
                                 f"{MAX_AMPLITUDE:g}], got {value!r}")
        for name in ("eps_t_l", "eps_t_r", "eps_p_l", "eps_p_r", "frequency"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not (math.isfinite(value) and value > 0):
                raise ValueError(f"actuation.{name}: expected a finite number > 0, got "
                                 f"{value!r}")
        if self.mode not in MODES:
            raise ValueError(f"actuation.mode: expected one of {', '.join(MODES)}, got "
                             f"{self.mode!r}")

    @classmethod
    def of(cls, config: Config) -> Actuation:
        """The open-loop actuation of ``config``: amplitudes 1, the drive's eps_T, eps_P,
        frequency and mode for both fins."""
        d = config.drive
        return cls(1.0, 1.0, d.eps_t, d.eps_t, d.eps_p, d.eps_p, d.frequency, d.mode)

    def replace(self, **changes: float | str) -> Actuation:
        """A copy with ``changes`` (validated)."""
        return dataclasses.replace(self, **changes)

    def timing(self) -> tuple[float | str, ...]:
        """The values of :data:`TIMING_FIELDS` (equal timings: no new stroke epoch)."""
        return tuple(getattr(self, name) for name in TIMING_FIELDS)


def fin_drive(drive: Drive, actuation: Actuation, fin: int) -> Drive:
    """The drive of fin ``fin`` (0 left, 1 right) under ``actuation``: ``drive`` with the
    actuation's frequency and that fin's eps_T and eps_P, so that its period, T_r, T_p, P_r
    and P_p (Eq. 16) come from the very formulas of :class:`~foldfin.config.params.Drive`
    (bitwise the configuration's when the values are)."""
    eps_t = actuation.eps_t_l if fin == 0 else actuation.eps_t_r
    eps_p = actuation.eps_p_l if fin == 0 else actuation.eps_p_r
    if (drive.frequency, drive.eps_t, drive.eps_p, drive.mode) == \
            (actuation.frequency, eps_t, eps_p, actuation.mode):
        return drive
    return dataclasses.replace(drive, frequency=actuation.frequency, eps_t=eps_t, eps_p=eps_p,
                               mode=actuation.mode)
