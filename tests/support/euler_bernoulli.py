"""An Euler-Bernoulli cantilever by cubic Hermite finite elements, for the flexible panel's
checks: it shares no code with foldfin's segment chain.

The beam along x in [0, length] is clamped at 0 and free at ``length``; its bending stiffness
is ``EI(x) = bending * width(x)`` (N m^2) and its mass per length ``mu(x) = areal * width(x)``
(kg/m), ``width`` (m) any function. Element matrices are integrated with 6-point Gauss-Legendre
per element, so a linear width is integrated exactly.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eigh


def matrices(length, width, bending, areal, elements=400):
    """Stiffness, mass and uniform-load vector of the free degrees of freedom (deflection and
    slope at each node but the clamped one)."""
    xs = np.linspace(0.0, length, elements + 1)
    size = 2 * (elements + 1)
    K = np.zeros((size, size))
    M = np.zeros((size, size))
    F = np.zeros(size)
    g, gw = np.polynomial.legendre.leggauss(6)
    for e in range(elements):
        a, b = xs[e], xs[e + 1]
        h = b - a
        for xi, wi in zip(g, gw):
            t = (xi + 1) / 2
            x = a + t * h
            w = wi * h / 2
            shape = np.array([1 - 3 * t**2 + 2 * t**3, h * (t - 2 * t**2 + t**3),
                              3 * t**2 - 2 * t**3, h * (-t**2 + t**3)])
            curv = np.array([-6 + 12 * t, h * (-4 + 6 * t), 6 - 12 * t, h * (-2 + 6 * t)]) / h**2
            idx = slice(2 * e, 2 * e + 4)
            K[idx, idx] += bending * width(x) * np.outer(curv, curv) * w
            M[idx, idx] += areal * width(x) * np.outer(shape, shape) * w
            F[idx] += width(x) * shape * w
    free = slice(2, size)
    return K[free, free], M[free, free], F[free]


def tip_deflection(length, width, bending, pressure, elements=400):
    """Tip deflection (m) under a uniform ``pressure`` (Pa) on the face of width ``width``."""
    K, _, F = matrices(length, width, bending, 1.0, elements)
    return float(np.linalg.solve(K, pressure * F)[-2])


def first_frequency(length, width, bending, areal, elements=400):
    """First bending frequency, rad/s."""
    K, M, _ = matrices(length, width, bending, areal, elements)
    return float(np.sqrt(eigh(K, M, eigvals_only=True, subset_by_index=[0, 0])[0]))
