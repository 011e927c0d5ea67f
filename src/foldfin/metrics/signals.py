"""Signal tools on plain arrays: cycle averages, steady state, circle fits, nRMSE (Eq. 18),
the Savitzky-Golay derivative.

Generic array-in, number-out functions; :mod:`foldfin.metrics.performance` applies them to a
run, and :mod:`foldfin.identification` to records.

Conventions
-----------
* Cycles are ``[t_start + k T, t_start + (k + 1) T)`` for ``k = 0, 1, ...``; only cycles lying
  wholly inside the sampled interval count (a tolerance of
  :data:`foldfin.model.scenario.STROKE_TOLERANCE` periods absorbs round-off at the ends).
* Every integral is the trapezoidal rule on the samples, with the integrand linearly
  interpolated at the cycle edges, i.e. the exact integral of the piecewise-linear interpolant.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from foldfin.model.scenario import STROKE_TOLERANCE

__all__ = [
    "EDGE_TOL",
    "STEADY_ABS_FLOOR",
    "NotSteadyError",
    "clip_window",
    "cycle_means",
    "cycle_peak_to_peak",
    "fit_circle",
    "nrmse",
    "savgol_derivative",
    "savgol_window",
    "steady_start",
    "steady_window",
    "strouhal",
    "strouhal_excursion",
    "time_average",
]

EDGE_TOL = 1e-9
"""Relative (to the averaging window ``t1 - t0``) tolerance for an end of the window of
:func:`time_average` to lie on the sampled range (dimensionless); a window need not be whole
stroke periods, so this is not the stroke clock's tolerance."""

STEADY_ABS_FLOOR = 1e-9
"""Absolute floor of the steady-state band, in the signal's units: the band is
``max(rel_tol * |final mean|, STEADY_ABS_FLOOR)``, so a signal that settles to (numerically)
zero is still recognised as steady rather than failing on round-off. It is far below any speed
the model resolves (1e-9 m/s)."""

class NotSteadyError(ValueError):
    """The signal has too few whole cycles, or its cycle means never settle."""


# --------------------------------------------------------------------------- helpers
def _series(t: Any, y: Any, name: str = "y") -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if t.ndim != 1 or y.ndim != 1:
        raise ValueError(f"t and {name} must be 1-D; got shapes {t.shape} and {y.shape}")
    if t.shape != y.shape:
        raise ValueError(f"t and {name} differ in length: {t.size} and {y.size}")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    return t, y


def _check_period(period: float) -> float:
    period = float(period)
    if not (math.isfinite(period) and period > 0):
        raise ValueError(f"period must be a finite number > 0; got {period!r}")
    return period


def _integral(t: np.ndarray, y: np.ndarray, a: float, b: float) -> float:
    """∫_a^b of the piecewise-linear interpolant of (t, y); requires t[0] <= a < b <= t[-1]."""
    i0 = int(np.searchsorted(t, a, side="right"))
    i1 = int(np.searchsorted(t, b, side="left"))
    tt = np.concatenate(([a], t[i0:i1], [b]))
    yy = np.concatenate(([np.interp(a, t, y)], y[i0:i1], [np.interp(b, t, y)]))
    return float(np.trapezoid(yy, tt))


def _cycle_edges(t: np.ndarray, period: float, t_start: float) -> np.ndarray:
    """Start times of the whole cycles ``[t_start + kT, t_start + (k+1)T)``, k >= 0, in t."""
    if t.size < 2:
        return np.empty(0)
    tol = STROKE_TOLERANCE * period
    k0 = max(0, math.ceil((t[0] - t_start) / period - STROKE_TOLERANCE))
    k1 = math.floor((t[-1] - t_start) / period + STROKE_TOLERANCE)  # exclusive end index of cycles
    if k1 <= k0:
        return np.empty(0)
    starts = t_start + period * np.arange(k0, k1, dtype=np.float64)
    # guard the round-off cases the tolerance lets through
    starts = starts[(starts >= t[0] - tol) & (starts + period <= t[-1] + tol)]
    return starts


def clip_window(t: np.ndarray, a: float, b: float) -> tuple[float, float]:
    """The window [a, b] clipped to the sampled interval [t[0], t[-1]] (s)."""
    return max(a, float(t[0])), min(b, float(t[-1]))


# --------------------------------------------------------------------------- cycle averages
def time_average(t: Any, y: Any, t0: float, t1: float) -> float:
    """(1/(t1 - t0)) ∫_{t0}^{t1} y dt, trapezoidal on the samples, interpolated at the ends.

    ``t0``/``t1`` within ``1e-9 (t1 - t0)`` of the sampled range are clipped to it.

    Raises
    ------
    ValueError
        If ``t1 <= t0`` or the window is outside the sampled range.
    """
    t, y = _series(t, y)
    t0, t1 = float(t0), float(t1)
    if not t1 > t0:
        raise ValueError(f"time_average: need t1 > t0; got [{t0!r}, {t1!r}]")
    tol = EDGE_TOL * (t1 - t0)
    if t.size < 2 or t0 < t[0] - tol or t1 > t[-1] + tol:
        raise ValueError(f"time_average: window [{t0!r}, {t1!r}] is outside the sampled range")
    a, b = clip_window(t, t0, t1)
    return _integral(t, y, a, b) / (t1 - t0)


def cycle_means(t: Any, y: Any, period: float,
                t_start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``y`` over each whole cycle ``[t_start + kT, t_start + (k+1)T)``, k >= 0.

    The mean is the paper's ``(1/T_w) ∫ y dt`` (Sec. 4.3), computed with the trapezoidal rule
    on the samples and linear interpolation of ``y`` at the cycle edges, divided by T. Only
    cycles that lie wholly within ``[t[0], t[-1]]`` are returned. A NaN sample makes only the
    cycles that contain it NaN.

    Returns
    -------
    (starts, means):
        Cycle start times (s) and the cycle means, both of shape (n_cycles,).
    """
    t, y = _series(t, y)
    period = _check_period(period)
    starts = _cycle_edges(t, period, float(t_start))
    means = np.empty(starts.size)
    for k, a in enumerate(starts):
        lo, hi = clip_window(t, a, a + period)
        means[k] = _integral(t, y, lo, hi) / period
    return starts, means


def cycle_peak_to_peak(t: Any, y: Any, period: float,
                       t_start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``max(y) - min(y)`` within each whole cycle (same cycles as :func:`cycle_means`).

    The extremes are taken over the samples inside the cycle and the values interpolated at its
    two edges.
    """
    t, y = _series(t, y)
    period = _check_period(period)
    starts = _cycle_edges(t, period, float(t_start))
    ranges = np.empty(starts.size)
    for k, a in enumerate(starts):
        lo, hi = clip_window(t, a, a + period)
        inside = y[(t >= lo) & (t <= hi)]
        edges = np.interp([lo, hi], t, y)
        values = np.concatenate((inside, edges))
        ranges[k] = np.max(values) - np.min(values)
    return starts, ranges


def _first_settled(means: np.ndarray, rel_tol: float) -> int:
    """Index of the first of the means from which every one lies within
    ``max(rel_tol |m_f|, STEADY_ABS_FLOOR)`` of the last, ``m_f`` (``means.size`` if the last
    is not finite)."""
    final = means[-1]
    if not math.isfinite(final):
        return means.size
    band = max(rel_tol * abs(final), STEADY_ABS_FLOOR)
    outside = np.flatnonzero(~(np.abs(means - final) < band))  # NaN is outside
    return int(outside[-1]) + 1 if outside.size else 0


def steady_window(t: Any, y: Any, period: float, rel_tol: float = 0.02,
                  min_cycles: int = 2, t_start: float = 0.0) -> tuple[float, int]:
    """Start time of the steady state of ``y`` and the cycles in one of its periods (1, or 2
    for a two-cycle limit cycle), judged on whole-cycle means.

    With ``m_k`` the cycle means (:func:`cycle_means`) and ``m_f`` the last one, the steady
    state begins at the first cycle ``k`` such that every cycle ``j >= k`` satisfies
    ``|m_j - m_f| < max(rel_tol |m_f|, STEADY_ABS_FLOOR)``, provided at least ``min_cycles``
    cycles (``k`` up to the last, inclusive) remain to average over.

    When the cycle means never settle, the means of consecutive *pairs* of cycles (aligned
    to the last cycle) are judged the same way, with ``min_cycles`` pairs: a state that
    repeats every two stroke cycles (period doubling: the cycle-averaged modulation of Eq. 17
    is a feedback sampled once a cycle, docs/model.md) is steady, and averages over it span
    whole pairs. Longer limit cycles are not looked for.

    Raises
    ------
    NotSteadyError
        If there are fewer than ``min_cycles`` whole cycles, or fewer than ``min_cycles`` of
        the last cycles agree with the final one and fewer than ``min_cycles`` of the last
        pairs with the final pair (the signal never settles).
    ValueError
        For malformed input (``rel_tol < 0``, ``min_cycles < 1``, bad arrays).
    """
    if not (math.isfinite(rel_tol) and rel_tol >= 0):
        raise ValueError(f"rel_tol must be a finite number >= 0; got {rel_tol!r}")
    if isinstance(min_cycles, bool) or int(min_cycles) != min_cycles or min_cycles < 1:
        raise ValueError(f"min_cycles must be an integer >= 1; got {min_cycles!r}")
    min_cycles = int(min_cycles)
    starts, means = cycle_means(t, y, period, t_start)
    n = means.size
    if n < min_cycles:
        raise NotSteadyError(f"only {n} whole cycle(s) of period {period:.6g} s in the record "
                             f"(need at least {min_cycles}); run longer")
    final = means[-1]
    if not math.isfinite(final):
        raise NotSteadyError("the last cycle mean is not finite; the signal never settles")
    first = _first_settled(means, rel_tol)
    if n - first >= min_cycles:
        return float(starts[first]), 1
    offset = n % 2  # pairs end on the last cycle
    pairs = 0.5 * (means[offset::2] + means[offset + 1::2])
    if pairs.size >= min_cycles:
        first_pair = _first_settled(pairs, rel_tol)
        if pairs.size - first_pair >= min_cycles:
            return float(starts[offset + 2 * first_pair]), 2
    raise NotSteadyError(
        f"the cycle means never settle: only the last {n - first} of {n} cycle(s) lie within "
        f"{rel_tol:.3g} (relative) of the final mean {final:.6g} (need {min_cycles}), nor do "
        f"the means of pairs of cycles; run longer or loosen the tolerance")


def steady_start(t: Any, y: Any, period: float, rel_tol: float = 0.02,
                 min_cycles: int = 2, t_start: float = 0.0) -> float:
    """Start time of the steady state of ``y``: :func:`steady_window`'s start."""
    return steady_window(t, y, period, rel_tol, min_cycles, t_start)[0]


# --------------------------------------------------------------------------- geometry
def _least_singular_vector(columns: tuple[np.ndarray, ...]) -> tuple[float, ...]:
    """The right singular vector of the smallest singular value of the matrix whose columns
    are ``columns``, by one-sided Jacobi (Hestenes) rotations.

    LAPACK's SVD runs on BLAS kernels chosen for the CPU, so its last bits differ between
    machines; here every operation is an element-wise numpy operation (one IEEE rounding per
    element) or a ``math.fsum`` (exactly rounded), so the result is the same on every machine.
    One-sided Jacobi keeps the SVD's accuracy (it never forms ``A^T A``): column pairs are
    rotated until orthogonal to round-off, the rotations accumulate in ``V``, and the column
    of least norm gives the vector.
    """
    cols = [np.array(c, dtype=np.float64) for c in columns]
    n = len(cols)
    vec = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for _sweep in range(64):  # converges quadratically; a handful of sweeps in practice
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha = math.fsum((cols[p] * cols[p]).tolist())
                beta = math.fsum((cols[q] * cols[q]).tolist())
                gamma = math.fsum((cols[p] * cols[q]).tolist())
                if abs(gamma) <= 1e-15 * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                if abs(zeta) > 1e150:  # zeta**2 would overflow; t -> 1 / (2 zeta)
                    t = 0.5 / zeta
                else:
                    t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                cp, cq = cols[p], cols[q]
                cols[p], cols[q] = cs * cp - sn * cq, sn * cp + cs * cq
                for row in vec:
                    row[p], row[q] = cs * row[p] - sn * row[q], sn * row[p] + cs * row[q]
        if not rotated:
            break
    norms = [math.fsum((c * c).tolist()) for c in cols]
    k = min(range(n), key=norms.__getitem__)
    return tuple(row[k] for row in vec)


def fit_circle(x: Any, y: Any) -> tuple[float, float, float, float]:
    """Algebraic least-squares circle through the points (x, y): Taubin's fit.

    Taubin's method (G. Taubin 1991; SVD form of N. Chernov, "Circular and linear regression",
    2010) minimises the algebraic distance ``A(x²+y²) + Bx + Cy + D`` under the normalisation
    ``4A²·mean(z) + B² + C² = 1`` (z = x²+y², about the centroid). Unlike the Kasa fit it has no
    essential bias towards small radii when the points cover only part of the circle (a turning
    robot may be recorded over less than a full turn), it is invariant to translation and
    rotation, and like every algebraic fit it needs no initial guess or iteration. It degrades
    gracefully for collinear points: ``A`` tends to zero and the radius to infinity.

    Returns
    -------
    (xc, yc, radius, rms_residual):
        Centre (in the units of x and y), radius, and the RMS geometric residual
        ``sqrt(mean((|p - c| - R)²))``. For exactly collinear points the radius is ``inf``,
        the centre ``nan`` and the residual is the RMS distance from the fitted line.

    Raises
    ------
    ValueError
        For fewer than three points, mismatched lengths or non-finite values.
    """
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    if x.shape != y.shape:
        raise ValueError(f"fit_circle: x and y differ in length: {x.size} and {y.size}")
    if x.size < 3:
        raise ValueError(f"fit_circle: need at least 3 points, got {x.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("fit_circle: points must be finite")
    xm, ym = float(np.mean(x)), float(np.mean(y))
    u, v = x - xm, y - ym
    z = u * u + v * v
    z_mean = float(np.mean(z))
    if z_mean == 0.0:
        raise ValueError("fit_circle: all points coincide")
    z0 = (z - z_mean) / (2.0 * math.sqrt(z_mean))
    a0, b, c = _least_singular_vector((z0, u, v))
    a = a0 / (2.0 * math.sqrt(z_mean))
    d = -z_mean * a
    scale = max(abs(b), abs(c), 1.0e-300)
    if abs(a) * math.sqrt(z_mean) <= 1e-14 * scale:  # collinear within round-off
        # the singular vector is the line's normal (b, c); the residual is the line distance
        norm = math.hypot(b, c)
        rms = float(np.sqrt(np.mean(((u * b + v * c) / norm) ** 2)))
        return math.nan, math.nan, math.inf, rms
    xc = -b / (2.0 * a) + xm
    yc = -c / (2.0 * a) + ym
    radius = math.sqrt(b * b + c * c - 4.0 * a * d) / (2.0 * abs(a))
    rms = float(np.sqrt(np.mean((np.hypot(x - xc, y - yc) - radius) ** 2)))
    return float(xc), float(yc), float(radius), rms


def strouhal_excursion(sweep_rad: Any, span: float, root_chord: float) -> Any:
    """Peak-to-peak excursion of the fin tip, A (Sec. 5.4).

    ``A = sqrt(4 L² sin²(θ/2) - 2 L d_s sin θ + d_s²)`` with θ the peak-to-peak hinge sweep
    (rad), L the panel span and d_s the root chord (m). The radicand equals
    ``(2L sin(θ/2) - d_s cos(θ/2))² + d_s² sin²(θ/2) >= 0``; it is clipped at 0 against
    round-off. Limits: θ = 0 gives A = d_s; d_s = 0 gives A = 2 L sin(θ/2). Accepts arrays.
    """
    theta = np.asarray(sweep_rad, dtype=np.float64)
    radicand = (4.0 * span**2 * np.sin(theta / 2.0) ** 2
                - 2.0 * span * root_chord * np.sin(theta) + root_chord**2)
    value = np.sqrt(np.maximum(radicand, 0.0))
    return float(value) if value.ndim == 0 else value


def strouhal(frequency: Any, excursion: Any, speed: Any) -> Any:
    """Strouhal number ``St = f A / v`` (Sec. 5.4); NaN where the speed is 0 or not finite."""
    f = np.asarray(frequency, dtype=np.float64)
    a = np.asarray(excursion, dtype=np.float64)
    v = np.asarray(speed, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        value = np.where((v != 0) & np.isfinite(v), f * a / np.where(v == 0, 1.0, v), np.nan)
    return float(value) if value.ndim == 0 else value


# --------------------------------------------------------------------------- model error
def nrmse(y: Any, y_ref: Any, t: Any = None, t_ref: Any = None, *,
          ref_mean: float | None = None) -> float:
    """Normalised RMS error of Eq. 18: ``sqrt(mean(((y - y_ref) / mean(y_ref))²))``.

    Parameters
    ----------
    y, y_ref:
        Model and reference series.
    t, t_ref:
        Optional sample times of each (give both or neither). When they differ, ``y`` is
        linearly interpolated onto ``t_ref``, which must lie within the range of ``t``.
    ref_mean:
        The normaliser; defaults to the mean of ``y_ref``. The paper normalises by the
        reference's steady-state mean, which a caller may pass here.

    Raises
    ------
    ValueError
        For a length mismatch, only one of ``t``/``t_ref``, ``t_ref`` outside ``t``, an empty
        series, or a zero (or non-finite) normaliser.
    """
    y = np.asarray(y, dtype=np.float64)
    y_ref = np.asarray(y_ref, dtype=np.float64)
    if y.ndim != 1 or y_ref.ndim != 1:
        raise ValueError(f"nrmse: y and y_ref must be 1-D; got shapes {y.shape} and "
                         f"{y_ref.shape}")
    if (t is None) != (t_ref is None):
        raise ValueError("nrmse: give both t and t_ref, or neither")
    if t is not None:
        t, y = _series(t, y, "y")
        t_ref, y_ref = _series(t_ref, y_ref, "y_ref")
        if t.shape != t_ref.shape or not np.array_equal(t, t_ref):
            if t_ref.size and (t_ref[0] < t[0] or t_ref[-1] > t[-1]):
                raise ValueError(f"nrmse: t_ref [{t_ref[0]!r}, {t_ref[-1]!r}] extends beyond "
                                 f"t [{t[0]!r}, {t[-1]!r}]; cannot extrapolate")
            y = np.interp(t_ref, t, y)
    if y.shape != y_ref.shape:
        raise ValueError(f"nrmse: y and y_ref differ in length: {y.size} and {y_ref.size}")
    if y.size == 0:
        raise ValueError("nrmse: empty series")
    mean = float(np.mean(y_ref)) if ref_mean is None else float(ref_mean)
    if mean == 0.0 or not math.isfinite(mean):
        raise ValueError(f"nrmse: the reference mean is {mean!r}; Eq. 18 needs a finite, "
                         f"non-zero mean to normalise by")
    return float(np.sqrt(np.mean(((y - y_ref) / mean) ** 2)))


# --------------------------------------------------------------------------- derivative
def savgol_window(window_s: float, rate_hz: float, order: int) -> int:
    """The Savitzky-Golay window of ``window_s`` seconds at ``rate_hz`` samples per second:
    ``round(window_s * rate_hz)`` samples, raised to ``order + 2`` and then to the next odd
    number."""
    if not (window_s > 0 and math.isfinite(window_s)):
        raise ValueError(f"window_s: expected a finite duration > 0 s, got {window_s!r}")
    if not (rate_hz > 0 and math.isfinite(rate_hz)):
        raise ValueError(f"rate_hz: expected a finite rate > 0 Hz, got {rate_hz!r}")
    n = max(order + 2, int(round(window_s * rate_hz)))
    return n + 1 - n % 2


def savgol_derivative(y: Any, dt: float, window: int, order: int, *,
                      valid: Any = None) -> np.ndarray:
    """First derivative of the uniformly sampled ``y`` (units of ``y`` per s) by a
    Savitzky-Golay filter: the least-squares polynomial of ``order`` over a sliding ``window``
    of samples (odd, more than ``order``; :func:`savgol_window` converts seconds), differentiated
    (``scipy.signal.savgol_filter``; at a segment's ends, the polynomial of its first or last
    window).

    ``dt`` is the sample spacing, s. A gap is a sample that is not finite or, when given, is
    False in ``valid`` (same shape as ``y``): the filter runs on each gap-free segment alone, so
    it never smooths across a gap, and the result is NaN at every gap sample and over every
    segment shorter than the window.
    """
    from scipy.signal import savgol_filter  # on use: slow to import

    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 1:
        raise ValueError(f"y: expected a 1-D series, got shape {y.shape}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt: expected a finite spacing > 0 s, got {dt!r}")
    if order < 1:
        raise ValueError(f"order: expected a polynomial order >= 1, got {order!r}")
    if window <= order or window % 2 == 0:
        raise ValueError(f"window: expected an odd number of samples > order ({order}), "
                         f"got {window!r}")
    good = np.isfinite(y)
    if valid is not None:
        valid = np.asarray(valid, dtype=bool)
        if valid.shape != y.shape:
            raise ValueError(f"valid: expected shape {y.shape}, got {valid.shape}")
        good &= valid
    out = np.full(y.shape, np.nan)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], good.astype(np.int8), [0]))))
    for a, b in zip(edges[::2], edges[1::2]):
        if b - a >= window:
            out[a:b] = savgol_filter(y[a:b], window, order, deriv=1, delta=dt)
    return out
