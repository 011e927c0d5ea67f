"""The fluid's kinetic energy about a flat plate moving normal to itself, two ways, sharing no
code with foldfin: a panel method and the Chebyshev closed form.

The plate is the segment ``x`` in [-a, a] of the line y = 0 in an unbounded ideal fluid of
density ``rho`` (kg/m^3) at rest at infinity; its normal velocity is ``w(s)`` (m/s) at
``s = x / a``. The flow is acyclic (no Kutta condition), so the potential is odd in y and its
jump across the plate vanishes at both edges.

* :func:`panel_energy`: constant-strength doublet panels (each one a pair of point vortices at
  its ends), cosine-spaced. ``T = -1/2 rho int [phi] w dx``
  (per unit span, J/m), ``[phi]`` the potential's jump (upper minus lower side).
* :func:`closed_form_energy`: ``w = sum_m w_m U_{m-1}(s)`` with the Chebyshev polynomials of the
  second kind (orthogonal with the weight sqrt(1 - s^2), norm pi/2) has the potential jump
  ``-(2 a w_m / m) sin(m theta)`` (``s = cos theta``), so ``T = 1/2 sum_m rho pi a^2 w_m^2 / m``
  (Newman, *Marine Hydrodynamics*, 1977, ch. 4).
"""

from __future__ import annotations

import numpy as np


def panel_energy(w, a: float, rho: float, panels: int = 400) -> float:
    """T (J/m) by ``panels`` doublet panels for the normal velocity ``w`` (a function of s,
    m/s) of the plate of half-chord ``a`` (m).

    The panels' ends sit at ``a cos((2k - 1) pi / (2 (N + 1)))``, k = 1 .. N + 1, and the
    collocation points at ``a cos(i pi / (N + 1))`` between them (Lan's semicircle rule, which
    resolves the square-root edges; the two edge gaps carry no doublet, as the jump vanishes
    there)."""
    k = np.arange(1, panels + 2)
    nodes = a * np.cos((2 * k - 1) * np.pi / (2 * (panels + 1)))[::-1]
    i = np.arange(1, panels + 1)
    mid = a * np.cos(i * np.pi / (panels + 1))[::-1]
    # panel i (doublet mu_i) = vortex -mu_i at its left end and +mu_i at its right end
    # (gamma = -d[phi]/dx); a counter-clockwise vortex Gamma at x_k induces the upward
    # velocity Gamma / (2 pi (x - x_k)) on the line
    left = 1.0 / (2 * np.pi * (mid[:, None] - nodes[None, :-1]))
    right = 1.0 / (2 * np.pi * (mid[:, None] - nodes[None, 1:]))
    jump = np.linalg.solve(right - left, w(mid / a))
    return float(-0.5 * rho * np.sum(jump * w(mid / a) * np.diff(nodes)))


def chebyshev_u(m: int, s):
    """U_m(s), by the recurrence U_{m+1} = 2 s U_m - U_{m-1}."""
    s = np.asarray(s, dtype=float)
    prev, cur = np.zeros_like(s), np.ones_like(s)
    for _ in range(m):
        prev, cur = cur, 2 * s * cur - prev
    return cur


def coefficients(w, modes: int) -> np.ndarray:
    """w_1 .. w_modes of ``w`` (m/s): (2/pi) int w U_{m-1} sqrt(1 - s^2) ds by Gauss-Chebyshev
    quadrature of the second kind, exact for a polynomial w of degree < ``modes`` + 2."""
    q = 2 * modes + 4
    theta = np.arange(1, q + 1) * np.pi / (q + 1)
    s = np.cos(theta)
    weight = np.pi / (q + 1) * np.sin(theta) ** 2
    values = w(s)
    return np.array([2 / np.pi * np.sum(weight * values * chebyshev_u(m - 1, s))
                     for m in range(1, modes + 1)])


def closed_form_energy(w, a: float, rho: float, modes: int) -> float:
    """T (J/m) = 1/2 sum_{m <= modes} rho pi a^2 w_m^2 / m for a polynomial ``w`` of degree
    < ``modes``."""
    wm = coefficients(w, modes)
    m = np.arange(1, modes + 1)
    return float(0.5 * np.sum(rho * np.pi * a**2 * wm**2 / m))
