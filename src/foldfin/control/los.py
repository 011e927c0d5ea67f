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
"""

from __future__ import annotations

import math

__all__ = ["alos", "ilos"]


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
