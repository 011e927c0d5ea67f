"""The water current's velocity at a point of the tank (docs/model.md, "Currents").

The fields are steady (no dependence on time) and planar, in the inertial frame of the tank:
positions in m, velocities in m/s. They enter the hydrodynamic terms through the relative
velocity nu_r = nu - nu_c of Fossen (2021), Ch. 10 (Sec. 10.3, Property 8.1), and the strips'
normal velocity relative to the water in Eqs. 1-2. The codes and the fields are those of
:class:`foldfin.config.params.Current`; ``(ex, ey)`` is the unit vector of its direction.
"""

from __future__ import annotations

import math

from numba import njit

CURRENT_NONE, CURRENT_UNIFORM, CURRENT_SHEAR, CURRENT_JET, CURRENT_VORTEX = range(5)
"""Codes of ``current.kind`` (``"none"``, ``"uniform"``, ``"shear"``, ``"jet"``,
``"vortex"``), stored in the parameter vector as floats."""


@njit(cache=True)
def water_velocity(x, y, kind, speed, ex, ey, gradient, cx, cy, width, circulation, core):
    """(u_x, u_y), m/s: the current at the inertial point (x, y) (m).

    ``speed`` m/s; ``gradient`` 1/s; centre (``cx``, ``cy``), ``width`` and ``core`` m;
    ``circulation`` m^2/s. Uniform: speed e; shear: (speed + gradient s) e; jet:
    speed exp(-(s/width)^2) e, with s the distance across the flow from the centre line;
    vortex: the Lamb-Oseen field Gamma/(2 pi r^2) (1 - exp(-r^2/r_c^2)) (-dy, dx), which is
    Gamma/(2 pi r_c^2) (-dy, dx) to first order near the centre and zero at it.
    """
    if kind == CURRENT_UNIFORM:
        return speed * ex, speed * ey
    dx = x - cx
    dy = y - cy
    if kind == CURRENT_VORTEX:
        r2 = dx * dx + dy * dy
        if r2 == 0.0:
            return 0.0, 0.0
        k = -circulation * math.expm1(-r2 / (core * core)) / (2.0 * math.pi * r2)
        return -k * dy, k * dx
    s = ex * dy - ey * dx  # (dx, dy) . n with n = (-ey, ex)
    if kind == CURRENT_SHEAR:
        u = speed + gradient * s
    elif kind == CURRENT_JET:
        u = speed * math.exp(-(s / width) ** 2)
    else:
        return 0.0, 0.0
    return u * ex, u * ey
