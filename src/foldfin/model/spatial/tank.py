"""The tank's surface and floor as limits of the spheroidal hull (docs/model.md, "Six degrees of
freedom: the body").

Inertial z is up, the surface at z = 0 and the floor at z = -``body3d.tank_depth``. The hull is
the spheroid with semi-axes (a, b, b) along the body axes, centred on the origin; its vertical
half-extent at attitude R is the support function h = sqrt(sum_j (R_3j s_j)^2) with
s = (a, b, b), so its highest point is at z + h and its lowest at z - h.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foldfin.config.params import Config


def half_height(quaternions: np.ndarray, a: float, b: float) -> np.ndarray:
    """h (m) of the spheroid (``a``, ``b``: semi-axes, m) at each unit quaternion of
    ``quaternions`` (n x 4, scalar first)."""
    qs = np.atleast_2d(np.asarray(quaternions, dtype=float))
    eta, e1, e2, e3 = qs.T
    r31 = 2.0 * (e1 * e3 - eta * e2)  # third row of R(q): the body axes' vertical components
    r32 = 2.0 * (e2 * e3 + eta * e1)
    r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    return np.sqrt((a * r31) ** 2 + (b * r32) ** 2 + (b * r33) ** 2)


@dataclass(frozen=True)
class TankLimits:
    """When a run's hull met the tank's surface and floor."""

    surface_time: float
    """First sample time at which the hull's highest point reached the surface, s (nan:
    never)."""
    floor_time: float
    """First sample time at which its lowest point reached the floor, s (nan: never)."""
    surface_clearance: float
    """Least depth of the highest point below the surface over the run, m (negative: out of
    the water)."""
    floor_clearance: float
    """Least height of the lowest point above the floor over the run, m (negative: in it)."""

    @property
    def met(self) -> bool:
        """Whether the hull met the surface or the floor."""
        return not (math.isnan(self.surface_time) and math.isnan(self.floor_time))


def tank_limits(config: Config, times: np.ndarray, heights: np.ndarray,
                quaternions: np.ndarray) -> TankLimits:
    """The :class:`TankLimits` of a run sampled at ``times`` (n, s) with the origin's heights
    ``heights`` (n, m, inertial z, up) and attitudes ``quaternions`` (n x 4)."""
    times, heights = np.asarray(times, dtype=float), np.asarray(heights, dtype=float)
    h = half_height(quaternions, config.body.semi_axis_a, config.body.semi_axis_b)
    below_surface = -(heights + h)
    above_floor = heights - h + config.body3d.tank_depth

    def first(clearance: np.ndarray) -> float:
        hit = np.flatnonzero(clearance <= 0.0)
        return float(times[hit[0]]) if hit.size else math.nan

    return TankLimits(first(below_surface), first(above_floor), float(below_surface.min()),
                      float(above_floor.min()))
