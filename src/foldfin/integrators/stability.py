"""Linear stability of the explicit Runge-Kutta methods: how large a step a mode allows.

One step of an explicit method on the test equation ``y' = lambda y`` multiplies ``y`` by its
stability polynomial ``R(z)``, ``z = h lambda`` (HNW II, Sec. IV.2):

    R(z) = 1 + sum_{k=1..s} z^k b^T A^(k-1) 1.

A mode of eigenvalue ``lambda`` (rad/s, complex) stays bounded under steps ``h`` (s) while
``|R(h lambda)| <= 1``. Along the ray of ``lambda``'s direction that holds up to the ray's
stability radius ``r*(arg lambda)``, so the mode allows steps ``h <= r* / |lambda|``; a set of
modes allows the least of theirs (:func:`step_limit`). For a lightly damped oscillator
(``lambda = omega (-zeta +- i sqrt(1 - zeta^2))``) the ray lies near the imaginary axis,
where the radii differ from the real axis's: RK4's is ``2 sqrt(2)`` (2.83) on the axis and
2.79 on the real axis; DOPRI5's 0.997 on the axis, 2.40 on the ray of ``zeta = 0.05`` and 3.31
on the real axis.

HNW II = E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II: Stiff and
Differential-Algebraic Problems*, 2nd ed., Springer 1996.
"""

from __future__ import annotations

import math

import numpy as np

from foldfin.integrators.tableau import Tableau

__all__ = ["stability_polynomial", "stability_radius", "step_limit"]


def stability_polynomial(tableau: Tableau) -> np.ndarray:
    """The coefficients ``[1, b.1, b.A1, b.A^2 1, ...]`` of ``R(z)`` in rising powers of z
    (``s + 1`` of them, ``s`` the stages; dimensionless)."""
    a, b = np.asarray(tableau.a), np.asarray(tableau.b)
    coefficients = [1.0]
    v = np.ones(b.size)
    for _ in range(b.size):
        coefficients.append(float(b @ v))
        v = a @ v
    return np.array(coefficients)


def _growth(coefficients: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``|R(z)|`` at the points ``z``."""
    return np.abs(np.polynomial.polynomial.polyval(z, coefficients))


def stability_radius(tableau: Tableau, angle: float) -> float:
    """``r*``: how far the ray ``z = r e^(i angle)`` (``angle`` in rad from the positive real
    axis; ``pi`` the negative real axis, ``pi/2`` the imaginary axis) runs from 0 inside the
    stability region ``|R(z)| <= 1`` (dimensionless; 0 where it leaves at once, as on every ray
    into the right half-plane).

    The ray is scanned on a grid of 1e-3 out to ``4 s`` (an explicit method's region lies
    within ``|z| <= 2 s``) and its first exit refined by bisection to 1e-12. Points within
    1e-12 of ``|R| = 1`` count as inside: on the imaginary axis near 0, ``|R|`` of a method of
    order p departs from 1 only by ``O(r^(p+1))``."""
    return _radius(stability_polynomial(tableau), angle)


def _radius(coefficients: np.ndarray, angle: float) -> float:
    """:func:`stability_radius` of the polynomial ``coefficients``."""
    direction = complex(math.cos(angle), math.sin(angle))

    def inside(r: float) -> bool:
        return bool(_growth(coefficients, np.array([r * direction]))[0] <= 1.0 + 1e-12)

    if not inside(1e-9):
        return 0.0
    r = np.arange(1, 4000 * (coefficients.size - 1) + 1) * 1e-3
    outside = np.flatnonzero(_growth(coefficients, r * direction) > 1.0 + 1e-12)
    if outside.size == 0:
        return math.inf
    lo, hi = (float(r[outside[0] - 1]) if outside[0] > 0 else 1e-9), float(r[outside[0]])
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if inside(mid) else (lo, mid)
    return lo


def step_limit(tableau: Tableau, eigenvalues: np.ndarray) -> tuple[float, complex]:
    """The largest step (s) under which every mode of ``eigenvalues`` (rad/s, complex) stays
    bounded, ``min r*(arg lambda) / |lambda|``, and the eigenvalue that sets it; ``(inf,
    nan)`` when none bounds the step (no eigenvalue, or only zero ones). A growing mode (``Re
    lambda > 0``) grows under every step, as the equations say it does, and bounds none: only
    the modes of ``Re lambda <= 0`` count."""
    coefficients = stability_polynomial(tableau)
    best, which = math.inf, complex(math.nan, math.nan)
    for lam in np.asarray(eigenvalues, dtype=complex).ravel():
        size = abs(lam)
        if size == 0.0 or lam.real > 0.0 or not np.isfinite(size):
            continue
        h = _radius(coefficients, math.atan2(lam.imag, lam.real)) / size
        if h < best:
            best, which = h, complex(lam)
    return best, which
