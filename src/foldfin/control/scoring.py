"""What a closed-loop run is scored by: heading-step response and energy (the cross-track
error is :func:`foldfin.control.guidance.path_distance`).

Pure functions of sampled series (SI units); :func:`foldfin.control.run.run_course` applies
them to a course's record.

* :func:`step_response` -- of one heading step: rise time (10 % to 90 % of the step),
  settling time (the step's start to the last time the error leaves the +-5 degree band),
  overshoot (the largest excursion past the target, % of the step);
* :func:`energy` -- the motors' input energy, the integral of ``power_in`` (A10), J.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foldfin.control.guidance import wrap_angle

__all__ = ["SETTLING_BAND", "StepResponse", "energy", "step_response"]

SETTLING_BAND = math.radians(5.0)
"""Half-width of the settling band of a heading step, rad (+-5 degrees)."""


@dataclass(frozen=True)
class StepResponse:
    """The response to one heading step (times in s from the step; NaN: never)."""

    start: float
    """Time of the step, s."""
    size_deg: float
    """The error at the step, deg (positive: a left turn)."""
    rise_time: float
    """From 10 % to 90 % of the step, s."""
    settling_time: float
    """From the step to the last entry into the +-5 degree band, s; NaN if the error is
    outside the band at the window's end."""
    overshoot_pct: float
    """Largest excursion past the target, % of the step (0: none)."""

    def to_dict(self) -> dict[str, float]:
        return {"start_s": self.start, "size_deg": self.size_deg,
                "rise_time_s": self.rise_time, "settling_time_s": self.settling_time,
                "overshoot_pct": self.overshoot_pct}


def step_response(t: np.ndarray, psi: np.ndarray, target: float, start: float,
                  end: float) -> StepResponse:
    """The response of the heading ``psi`` (rad, at times ``t`` s) to a step to ``target``
    (rad) at ``start``, measured in the window [start, end] (s)."""
    keep = (t >= start) & (t <= end)
    tt, error = t[keep], wrap_angle(target - psi[keep])
    if tt.size < 2:
        return StepResponse(start, math.nan, math.nan, math.nan, math.nan)
    size = error[0]
    if abs(size) < 1e-12:
        return StepResponse(start, 0.0, 0.0, 0.0, 0.0)
    progress = 1.0 - error / size  # 0 at the step, 1 on target, > 1 past it
    rise = math.nan
    i10 = np.flatnonzero(progress >= 0.1)
    i90 = np.flatnonzero(progress >= 0.9)
    if i10.size and i90.size:
        rise = float(tt[i90[0]] - tt[i10[0]])
    outside = np.flatnonzero(np.abs(error) > SETTLING_BAND)
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] == tt.size - 1:
        settling = math.nan
    else:
        settling = float(tt[outside[-1] + 1] - start)
    overshoot = max(0.0, float(np.max(progress) - 1.0)) * 100.0
    return StepResponse(start, math.degrees(size), rise, settling, overshoot)


def energy(t: np.ndarray, power: np.ndarray) -> float:
    """The trapezoidal integral of ``power`` (W) over ``t`` (s), J."""
    if t.size < 2:
        return 0.0
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))
