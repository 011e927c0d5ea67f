"""An attitude written out by hand for the sensor tests (independent of the package's own)."""

from __future__ import annotations

import math

import numpy as np


def quaternion(phi: float, theta: float, psi: float) -> np.ndarray:
    """The unit quaternion of the zyx Euler angles (rad), R = R_z(psi) R_y(theta) R_x(phi)."""
    c = [math.cos(0.5 * a) for a in (phi, theta, psi)]
    s = [math.sin(0.5 * a) for a in (phi, theta, psi)]
    return np.array([c[0] * c[1] * c[2] + s[0] * s[1] * s[2],
                     s[0] * c[1] * c[2] - c[0] * s[1] * s[2],
                     c[0] * s[1] * c[2] + s[0] * c[1] * s[2],
                     c[0] * c[1] * s[2] - s[0] * s[1] * c[2]])
