"""Line-of-sight laws: the desired heading from the path angle and the cross-track error.

Both take the path angle pi_p (rad) and the cross-track error e (m, positive: left of the
path) of the active piece, the look-ahead distance Delta (m) and the control period dt (s),
and carry one state variable from one decision to the next (forward Euler):

* :func:`alos` -- adaptive LOS (Fossen 2021, *Handbook of Marine Craft Hydrodynamics and
  Motion Control*, 2nd ed., ch. 12; Fossen, Pettersen & Galeazzi, IEEE TCST 23(2), 2015):
  psi_d = pi_p - beta_hat - atan(e / Delta), beta_hat' = gamma Delta e / sqrt(Delta^2 + e^2),
  the state the sideslip estimate beta_hat (rad), gamma in 1/s;
* :func:`ilos` -- integral LOS (Fossen 2021, ch. 12; E. Borhaug, A. Pavlov & K. Y.
  Pettersen, "Integral LOS control for path following of underactuated marine surface
  vessels in the presence of constant ocean currents", IEEE CDC 2008):
  psi_d = pi_p - atan((e + sigma y_int) / Delta),
  y_int' = Delta e / ((e + sigma y_int)^2 + Delta^2), the state y_int (m s), sigma in 1/s.

Neither reads a current or a speed: a drift in the plant (a current, a sideslip) shows only
as a cross-track error, which the state integrates away.

* :func:`vertical_los` -- the vertical plane of Fossen's 3-D LOS (Fossen 2021, ch. 12): on a
  segment that descends by ``d1 - d0`` over its horizontal length, the desired descent angle
  gamma_d = pi_v - atan(e_v / Delta_v) from the vertical cross-track error e_v (m, positive:
  deeper than the path); no state.
"""

from __future__ import annotations

import math

__all__ = ["alos", "ilos", "vertical_los"]


def alos(pi_p: float, e: float, beta_hat: float, lookahead: float, adaptation: float,
         dt: float) -> tuple[float, float]:
    """(psi_d rad, the next beta_hat rad) of the adaptive law (see the module)."""
    psi_d = pi_p - beta_hat - math.atan(e / lookahead)
    return psi_d, beta_hat + dt * adaptation * lookahead * e \
        / math.sqrt(lookahead * lookahead + e * e)


def ilos(pi_p: float, e: float, y_int: float, lookahead: float, sigma: float,
         dt: float) -> tuple[float, float]:
    """(psi_d rad, the next y_int m s) of the integral law (see the module)."""
    z = e + sigma * y_int
    return (pi_p - math.atan(z / lookahead),
            y_int + dt * lookahead * e / (z * z + lookahead * lookahead))


def vertical_los(along: float, depth: float, d0: float, d1: float, length: float,
                 lookahead: float) -> tuple[float, float]:
    """(gamma_d rad, e_v m) on the segment whose depth goes from ``d0`` to ``d1`` (m, positive
    down) over its horizontal ``length`` (m), at the horizontal along-track distance ``along``
    (m) and the depth ``depth`` (m), with the vertical look-ahead distance ``lookahead`` (m).

    In the vertical plane of the segment, with the along-track distance s and the depth below
    the segment's start h = depth - d0, the path's descent angle is
    pi_v = atan2(d1 - d0, length), the vertical cross-track error
    e_v = -s sin(pi_v) + h cos(pi_v) (positive: below the path), and the desired descent
    angle gamma_d = pi_v - atan(e_v / lookahead) (positive: diving; Fossen 2021, ch. 12,
    with depth for Fossen's z)."""
    pi_v = math.atan2(d1 - d0, length)
    e_v = -along * math.sin(pi_v) + (depth - d0) * math.cos(pi_v)
    return pi_v - math.atan(e_v / lookahead), e_v
