"""The segments of a bending panel: stations, mass properties, springs and strips.

A panel (the trapezoid of A6: span ``l`` in [0, L] from the short edge, chord ``c`` in
[0, d(l)] from the joint line, ``d(l) = d_s + l (d_p - d_s) / L``) is cut along lines parallel
to the joint line into ``n`` rigid segments. The cuts, which are the bending joints, sit at the
``n - 1`` Gauss-Legendre nodes ``x_j`` of the longest chord [0, D] (D = max(d_s, d_p)), and the
joint at ``x_j`` gets the spring ``k_j = E I(x_j) / w_j`` with ``w_j`` its Gauss weight (m)
and ``E I(s) = E t^3 b(s) / 12`` the bending stiffness of the beam along the chord whose
width ``b(s)`` is the panel's span at chord station ``s`` (L up to the shorter edge, then
tapering to 0 at the longest): the chain's tip deflection under any load is then the Gauss
quadrature of the unit-load integral of Euler-Bernoulli, exact for a uniform rectangle from
n = 3 (docs/model.md, "Flexible panels").

Every quantity is SI. The segment ``j`` spans the chord band [x_j, x_{j+1}] (x_0 = 0,
x_n = D) of the trapezoid; its mass, centroid and inertia follow from the plate's areal
density ``rho_F t`` by Gauss quadrature over the span sub-intervals where the band's chord
portion is linear, which is exact for these polynomial moments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from foldfin.config.params import Config

_GAUSS_8 = np.polynomial.legendre.leggauss(8)
"""Gauss-Legendre nodes and weights on [-1, 1], 8 points: exact for the cubic moments."""


@dataclass(frozen=True)
class Outline:
    """The trapezoid of one panel: span ``span`` (m), chords ``root_chord`` (at l = 0) and
    ``tip_chord`` (at l = L) (m); a rectangle when they are equal."""

    span: float
    root_chord: float
    tip_chord: float

    @property
    def longest(self) -> float:
        """D: the longest chord, m."""
        return max(self.root_chord, self.tip_chord)

    def chord(self, ell):
        """d(l), m."""
        return self.root_chord + ell * (self.tip_chord - self.root_chord) / self.span

    def width(self, s):
        """b(s): the span (m) of the panel at chord station ``s`` (m): the length of the set
        of l where d(l) >= s."""
        s = np.asarray(s, dtype=float)
        short = min(self.root_chord, self.tip_chord)
        if self.tip_chord == self.root_chord:
            return np.where(s <= short, self.span, 0.0)
        taper = self.span * (self.longest - s) / (self.longest - short)
        return np.clip(np.where(s <= short, self.span, taper), 0.0, self.span)

    def span_at(self, s: float) -> float:
        """The span station l (m) where d(l) = ``s`` (clipped to [0, L])."""
        if self.tip_chord == self.root_chord:
            return 0.0 if s <= self.root_chord else self.span
        ell = self.span * (s - self.root_chord) / (self.tip_chord - self.root_chord)
        return min(max(ell, 0.0), self.span)


def stations(n: int, longest: float) -> tuple[np.ndarray, np.ndarray]:
    """The chord stations ``x_1 .. x_{n-1}`` (m) of the bending joints of an ``n``-segment
    panel and their Gauss-Legendre weights (m) on [0, ``longest``]; empty for n = 1."""
    if n == 1:
        return np.zeros(0), np.zeros(0)
    x, w = np.polynomial.legendre.leggauss(n - 1)
    return 0.5 * longest * (x + 1.0), 0.5 * longest * w


@dataclass(frozen=True)
class Segments:
    """The ``n`` rigid segments of one panel (all four panels are alike), SI units.

    ``edges`` (n + 1): chord stations x_0 = 0 .. x_n = D of the segments' edges, m;
    ``mass`` (n): kg; ``centroid_span`` (n): span coordinate l of each centroid, m;
    ``centroid_chord`` (n): chord coordinate of each centroid measured from the segment's own
    inner edge x_j, m; ``inertia`` (n, 4): centroidal (about the span axis, about the chord
    axis, about the normal, span-chord product) in kg m^2, as
    :func:`foldfin.model.inertia.part_inertias` gives the whole panel; ``stiffness`` and
    ``damping`` (n - 1): the bending joint at x_1 .. x_{n-1}, N m/rad and N m s/rad;
    ``strips`` (rows, 5): the Morison strips, one row per segment a span station reaches
    (:func:`strip_rows`).
    """

    edges: np.ndarray
    mass: np.ndarray
    centroid_span: np.ndarray
    centroid_chord: np.ndarray
    inertia: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    strips: np.ndarray

    @property
    def n(self) -> int:
        return self.mass.size


def _intervals(outline: Outline, lo: float, hi: float) -> list[tuple[float, float]]:
    """The span sub-intervals of [0, L] on which the chord portion of the band [lo, hi]
    (``clip(d(l) - lo, 0, hi - lo)``) is linear and positive."""
    cuts = sorted({0.0, outline.span_at(lo), outline.span_at(hi), outline.span})
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        mid = 0.5 * (a + b)
        if b > a and outline.chord(mid) > lo:
            out.append((a, b))
    return out


def _portion(outline: Outline, ell, lo: float, hi: float):
    """The chord portion (m) of the band [lo, hi] at span stations ``ell``."""
    return np.clip(outline.chord(ell) - lo, 0.0, hi - lo)


def band_moments(outline: Outline, lo: float, hi: float, thickness: float,
                 density: float) -> tuple[float, float, float, tuple[float, ...]]:
    """Mass (kg), centroid (span l, chord from ``lo``) (m) and centroidal inertia (about span,
    about chord, about normal, span-chord product; kg m^2) of the chord band [lo, hi] of the
    uniform plate ``outline`` of ``thickness`` (m) and ``density`` (kg/m^3)."""
    sums = np.zeros(6)  # area, int l, int c, int l^2, int c^2, int l c (c from lo)
    node, weight = _GAUSS_8
    for a, b in _intervals(outline, lo, hi):
        ell = a + 0.5 * (b - a) * (node + 1.0)
        w = 0.5 * (b - a) * weight
        p = _portion(outline, ell, lo, hi)
        sums += [np.sum(w * p), np.sum(w * ell * p), np.sum(w * p**2 / 2),
                 np.sum(w * ell**2 * p), np.sum(w * p**3 / 3), np.sum(w * ell * p**2 / 2)]
    area = sums[0]
    ls, cs = sums[1] / area, sums[2] / area
    var_l = sums[3] / area - ls**2
    var_c = sums[4] / area - cs**2
    cov = sums[5] / area - ls * cs
    m = density * thickness * area
    t2 = thickness**2 / 12
    return m, ls, cs, (m * (var_c + t2), m * (var_l + t2), m * (var_c + var_l), -m * cov)


def strip_rows(outline: Outline, edges: np.ndarray, n_gauss: int) -> np.ndarray:
    """The Morison strips of a panel: at each of the ``n_gauss`` Gauss-Legendre stations of
    the span (the rigid panel's, so that a straight panel is loaded exactly as the rigid
    one), one row per segment the chord d(l) reaches: (station index, segment, l (m), dl
    (m), the segment's chord portion (m)); the portions of a station add up to d(l)."""
    node, weight = np.polynomial.legendre.leggauss(n_gauss)
    ell = 0.5 * outline.span * (node + 1.0)
    dl = 0.5 * outline.span * weight
    rows = []
    for i in range(n_gauss):
        for j in range(edges.size - 1):
            p = float(_portion(outline, ell[i], edges[j], edges[j + 1]))
            if p > 0.0:
                rows.append((i, j, ell[i], dl[i], p))
    return np.array(rows, dtype=np.float64).reshape(-1, 5)


CHORD_MODES = 64
"""The Chebyshev modes m = 3 .. CHORD_MODES of a strip's normal velocity that its chordwise
added mass sums: a bent chain's normal velocity jumps at its kinks, so w_m ~ 1/m and the
energy's tail beyond M is ~1/(2 M^2) of the kinks' share (1e-4 here)."""

_GAUSS_THETA = np.polynomial.legendre.leggauss(96)
"""Gauss-Legendre in theta on each segment's arc: sin(m theta) sin(theta) up to m = 64 is
integrated to round-off."""


def chord_modes(strips: np.ndarray, edges: np.ndarray) -> list[np.ndarray]:
    """The chordwise added mass of each span station's strip (rows of :func:`strip_rows`,
    segment ``edges``), as the rows S (r, 2 points) of a factor ``Q = S^T S``.

    A strip of chord d (half-chord a, ``s = x / a - 1``) has one point per segment portion,
    at its centre ``s_j``; segment j's normal velocity is linear along the chord,
    ``w = v_j + a sigma_j (s - s_j)`` on its arc, ``sigma_j`` its slope (1/s). With
    ``z = (v_1 .. v_P, a sigma_1 .. a sigma_P)`` the coefficient of ``U_{m-1}`` is
    ``w_m = A_m z``, ``A_m = (2/pi) int_arc U_{m-1} sqrt(1 - s^2) (1, s - s_j) ds``, and the
    fluid's energy per unit span beyond the strip law's modes is
    ``1/2 rho pi a^2 sum_{m >= 3} w_m^2 / m = 1/2 rho pi a^2 z^T Q z`` (Newman, *Marine
    Hydrodynamics*, 1977, ch. 4). Q's null space holds every linear w (a straight panel),
    so S has at most 2 P - 2 rows; a station with one point has none."""
    node, weight = _GAUSS_THETA
    m = np.arange(3, CHORD_MODES + 1)
    out = []
    for i in range(int(strips[-1, 0]) + 1):
        rows = strips[strips[:, 0] == i]
        points = rows.shape[0]
        if points < 2:
            out.append(np.zeros((0, 2 * points)))
            continue
        chord = float(np.sum(rows[:, 4]))
        lo = edges[rows[:, 1].astype(int)]
        x = lo + 0.5 * rows[:, 4]
        centre = 2.0 * x / chord - 1.0
        A = np.zeros((m.size, 2 * points))
        for j in range(points):
            # the arc of the portion [lo_j, lo_j + p_j]: theta from arccos(s_hi) to arccos(s_lo)
            t_hi = np.arccos(np.clip(2.0 * lo[j] / chord - 1.0, -1.0, 1.0))
            t_lo = np.arccos(np.clip(2.0 * (lo[j] + rows[j, 4]) / chord - 1.0, -1.0, 1.0))
            theta = t_lo + 0.5 * (t_hi - t_lo) * (node + 1.0)
            w = 0.5 * (t_hi - t_lo) * weight
            # U_{m-1}(s) sqrt(1 - s^2) ds = sin(m theta) sin(theta) dtheta (s = cos theta)
            kernel = np.sin(np.outer(m, theta)) * (np.sin(theta) * w)
            A[:, j] = 2.0 / np.pi * kernel.sum(axis=1)
            A[:, points + j] = 2.0 / np.pi * kernel @ (np.cos(theta) - centre[j])
        Q = A.T @ (A / m[:, None])
        lam, vec = np.linalg.eigh(Q)
        keep = lam > 1e-13 * lam[-1]
        out.append((np.sqrt(lam[keep]) * vec[:, keep]).T)
    return out


def outline_of(config: Config) -> Outline:
    """The panel outline of ``config``."""
    p = config.panel
    return Outline(p.span, p.root_chord, p.tip_chord)


def bending_stiffness(config: Config) -> float:
    """E t^3 / 12: the plate's bending stiffness per unit width, N m (beam theory; the
    plate's own E t^3 / (12 (1 - nu^2)) is left to the fit, docs/model.md)."""
    p = config.panel
    return p.youngs_modulus * p.thickness**3 / 12


def segments(config: Config) -> Segments:
    """The :class:`Segments` of ``config``'s panel (``panel.segments`` of them)."""
    p = config.panel
    return chain(outline_of(config), p.segments, thickness=p.thickness, density=p.density,
                 youngs_modulus=p.youngs_modulus, loss_factor=p.loss_factor,
                 n_gauss=config.fin_hydro.quadrature_points)


def chain(outline: Outline, n: int, *, thickness: float, density: float,
          youngs_modulus: float, loss_factor: float, n_gauss: int) -> Segments:
    """The :class:`Segments` of ``n`` segments of the plate ``outline`` of ``thickness`` (m),
    ``density`` (kg/m^3), ``youngs_modulus`` (Pa) and ``loss_factor`` (1), with ``n_gauss``
    Morison strips per linear span piece."""
    x, w = stations(n, outline.longest)
    edges = np.concatenate([[0.0], x, [outline.longest]])
    moments = [band_moments(outline, edges[j], edges[j + 1], thickness, density)
               for j in range(n)]
    stiffness = youngs_modulus * thickness**3 / 12 * outline.width(x) / w
    mass = np.array([m[0] for m in moments])
    centroid_chord = np.array([m[2] for m in moments])
    inertia = np.array([m[3] for m in moments]).reshape(n, 4)
    bending = bending_mass(edges, mass, centroid_chord, inertia)
    return Segments(
        edges=edges, mass=mass, centroid_span=np.array([m[1] for m in moments]),
        centroid_chord=centroid_chord, inertia=inertia, stiffness=stiffness,
        damping=modal_damping(bending, stiffness, loss_factor),
        strips=strip_rows(outline, edges, n_gauss))


def bending_mass(edges: np.ndarray, mass: np.ndarray, centroid_chord: np.ndarray,
                 inertia: np.ndarray) -> np.ndarray:
    """The mass matrix (kg m^2, (n-1) x (n-1)) of the bending angles of the clamped, straight
    panel in air: the centroid of segment j moves along the normal by
    ``sum_{a <= j} beta_a r_ja`` (``r_ja`` its chord distance from joint a) and turns by
    ``sum_{a <= j} beta_a``, so ``M_ab = sum_{j >= max(a, b)} (m_j r_ja r_jb + I_j)`` with
    ``I_j`` its centroidal inertia about the span axis."""
    n = mass.size
    x = edges[1:-1]
    centre = edges[:-1] + centroid_chord
    out = np.zeros((n - 1, n - 1))
    for j in range(1, n):
        r = centre[j] - x[:j]
        out[:j, :j] += mass[j] * np.outer(r, r) + inertia[j, 0]
    return out


def modal_damping(mass: np.ndarray, stiffness: np.ndarray, loss_factor: float) -> np.ndarray:
    """The bending dampers (N m s/rad, (n-1) x (n-1)) that give every mode of the clamped
    panel in air the damping ratio ``eta / 2``: ``B = M Phi diag(eta omega_i) Phi^T M`` with
    the mass-normalised modes Phi of ``(K, M)`` (``K = diag(stiffness)``). A structural loss
    factor dissipates a fraction of the stored energy per cycle at every frequency alike;
    stiffness-proportional dampers would damp the i-th mode ``omega_i / omega_1`` times more
    and turn the chain's short end segments into a stiff, overdamped mode."""
    if mass.size == 0:
        return np.zeros((0, 0))
    omega, phi = clamped_modes(mass, stiffness)
    shape = mass @ phi
    return shape @ np.diag(loss_factor * omega) @ shape.T


def clamped_modes(mass: np.ndarray, stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The clamped straight panel's modes in air: the natural frequencies omega (rad/s,
    ascending, (n-1)) and the mass-normalised mode shapes Phi ((n-1) x (n-1), columns,
    ``Phi^T M Phi = I``) of ``(K, M)``, ``M`` the bending ``mass`` (:func:`bending_mass`,
    kg m^2) and ``K = diag(stiffness)`` (N m/rad). The loss factor's dampers
    (:func:`modal_damping`) and the reduction to the lowest modes (``panel.modes``,
    :mod:`foldfin.model.flexible.modes`) both use them."""
    lam, phi = eigh(np.diag(stiffness), mass)
    return np.sqrt(lam), phi


def panel_modes(seg: Segments) -> tuple[np.ndarray, np.ndarray]:
    """:func:`clamped_modes` of the panel of segments ``seg`` (at least 2)."""
    return clamped_modes(bending_mass(seg.edges, seg.mass, seg.centroid_chord, seg.inertia),
                         seg.stiffness)


def tip_offset(edges: np.ndarray, angles: np.ndarray) -> tuple[float, float]:
    """The tip of a segment chain in its own plane, (along the root's chord, along its
    normal) (m), for the segments' absolute angles ``angles`` (rad) from the root's chord."""
    h = np.diff(edges)
    return float(np.sum(h * np.cos(angles))), float(np.sum(h * np.sin(angles)))


__all__ = ["CHORD_MODES", "Outline", "Segments", "band_moments", "bending_mass",
           "bending_stiffness", "chain", "chord_modes", "clamped_modes", "modal_damping",
           "outline_of", "panel_modes", "segments", "stations", "strip_rows", "tip_offset"]
