"""Explicit Runge-Kutta integrators compiled with numba, with Butcher tableaus held as data.

Numba caching: findings and the recommended pattern (numba 0.68)
----------------------------------------------------------------
* Passing a jitted function as an *argument value* to a compiled function defeats
  ``cache=True``: (1) called from Python, the signature contains a ``types.Dispatcher`` whose
  cache key involves a per-process uuid, so every new process misses and appends another
  entry to the on-disk index; (2) inside a caller such as ``run_model`` below, lowering the
  dispatcher as a value embeds its address, and numba refuses to cache the caller
  ("Cannot cache compiled function ... as it uses dynamic globals"). Measured with the
  first version of this module (driver ``cache=True``, not inlined): the model pattern
  recompiled in every process, ~12 s each time.
* Fix used here: every function that receives ``rhs``/``on_break`` (:func:`integrate`,
  :func:`rk_step`, :func:`_initial_step`) is ``@njit(inline="always")``. Numba then splices
  the driver's IR into the caller, the calls ``rhs(...)`` become direct calls of the
  caller's global function, and the caller caches normally. The rhs-independent helpers are
  ``cache=True``. Measured (2 cores): the pattern below compiles once in ~5 s; every later
  process loads it from the cache, ``run_model.stats.cache_hits`` = 1, first call ~0.3 s
  including imports. ``tests/integrators/test_integrators.py::test_model_pattern_is_cached``
  checks this in two fresh processes.
* Consequently the driver itself is deliberately *not* ``cache=True``: a direct Python call
  (this is what :func:`solve` does) compiles once per process and per (rhs, on_break) pair
  (~3 s) and could never hit the cache anyway. Use :func:`solve` for exploration and tests,
  and the pattern below for anything run repeatedly.
* Numba only checks the source file of the cached function itself: after editing *this*
  module, delete the model's ``__pycache__/*.nbi``/``*.nbc`` (or touch the model file), or
  the model keeps the old integrator code (verified: an inlined callee edited in another file
  is not picked up).

Recommended pattern (module-level functions, tableau arrays passed as arguments)::

    from numba import njit
    from foldfin.integrators.driver import DOPRI5, integrate

    @njit(cache=True)
    def model_rhs(t, y, P, D, W, out):
        out[0] = y[1]
        out[1] = -P[0] * y[0] + D[0]

    @njit(cache=True)
    def model_on_break(t, y, P, D):
        D[0] += 1.0

    @njit(cache=True)
    def run_model(a, b, c, e, dense, y0, P, D, W, breaks, t_out):
        return integrate(model_rhs, model_on_break, a, b, c, e, dense, True, 0.0, 10.0,
                         y0, P, D, W, breaks, t_out, 0.0, 1e-8, 1e-10, 1e-12, 1_000_000)

    tab = DOPRI5
    out = run_model(tab.a, tab.b, tab.c, tab.e, tab.dense, y0, P, D, np.zeros(0), breaks,
                    t_out)

The tableau arrays are read-only; pass them the same way every time (read-only and writable
arrays are different numba types, hence separate compilations).

Methods
-------
``RK4``
    The classic four-stage method of order 4 (Kutta 1901; HNW I, Sec. II.1),
    fixed step, no embedded error estimate.
``DOPRI5``
    The Dormand-Prince 5(4) pair (J. R. Dormand, P. J. Prince, "A family of embedded
    Runge-Kutta formulae", J. Comput. Appl. Math. 6(1), 19-26, 1980; HNW I, Sec. II.5):
    seven stages, first-same-as-last (FSAL), local extrapolation (the step is taken with the
    5th-order weights, the error is estimated from the difference with the embedded
    4th-order weights), with the 4th-order continuous extension of
    L. F. Shampine, "Some practical Runge-Kutta formulas", Math. Comp. 46(173), 135-150,
    1986 (the coefficients scipy's ``RK45`` uses; HNW I, Sec. II.6).

HNW I = E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I:
Nonstiff Problems*, 2nd ed., Springer 1993. Step-size control follows HNW I, Sec. II.4
(scaled RMS norm; step factor 0.9 * err**(-1/(q+1)) bounded to [0.2, 10]; no growth
right after a rejection), and the starting step is the heuristic of HNW I, Sec. II.4
("Starting step size", also used by scipy's ``select_initial_step``).

Conventions of the driver
-------------------------
* ``rhs(t, y, P, D, W, out)`` writes dy/dt into ``out``; it must not modify ``y``, ``P``,
  ``D``. ``W`` is the right-hand side's scratch memory (any numba value: a float64 array or a
  tuple of arrays), allocated once by the caller and handed unchanged to every call, which
  may overwrite its contents; so the right-hand side need allocate nothing per call. The
  driver never reads it.
* ``on_break(t, y, P, D)`` is called once per entry of ``breaks`` when the integration reaches
  that time; it may change ``y`` and ``D`` in place. Steps are clipped to land exactly on
  every break, and the derivative is re-evaluated after each break (also for FSAL methods).
* The state at a break time is the state *after* ``on_break`` (right-continuous): an output
  time equal to a break time reports the post-break ``y`` and ``D``. Stages evaluated at the
  break time itself (the last stage of a step that lands on it) still see the old ``D``.
* Adaptive methods do not clip steps to output times; outputs are interpolated with the
  method's continuous extension (``dense``), or, for an adaptive tableau with no dense
  coefficients, with cubic Hermite interpolation from y and f at both step ends (HNW I,
  Sec. II.6). Fixed-step methods (``adaptive`` False) take steps of ``h_init``
  clipped to the next output time, break or ``t_end``, so every output is an exact step end.
* ``fsal`` and the order of the error estimate are inferred from the arrays themselves
  (``a[-1] == b``, ``c[-1] == 1``; the lowest-order rooted tree with ``e . Phi(t) != 0``), so
  the tableau is entirely data.
* Failures are never silent NaNs, see :func:`integrate` for the status codes.
* A run may be split at break times and resumed from the returned ``y``, ``D`` and
  ``h_next`` with the step attempts left: the pieces take exactly the unsplit run's steps
  (see :func:`integrate`); ``foldfin.simulation`` integrates that way to report progress.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numba.extending import is_jitted

__all__ = [
    "DOPRI5",
    "RK4",
    "TABLEAUS",
    "Solution",
    "Tableau",
    "integrate",
    "no_break",
    "order_of",
    "rk_step",
    "solve",
    "STATUS_TEXT",
]

STATUS_SUCCESS = 0
STATUS_NONFINITE = 1
STATUS_STEP_COLLAPSE = 2
STATUS_MAX_STEPS = 3

STATUS_TEXT = {STATUS_SUCCESS: "integration successful",
               STATUS_NONFINITE: "non-finite value",
               STATUS_STEP_COLLAPSE: "step size collapsed",
               STATUS_MAX_STEPS: "step budget exhausted"}
"""What each status code of :func:`integrate` means, in a few words (the one table: the driver
writes the codes by these names, :func:`solve` and :func:`foldfin.simulate` read the text)."""

_SAFETY = 0.9
_FAC_MIN = 0.2
_FAC_MAX = 10.0
_EPS = float(np.finfo(np.float64).eps)
_TINY = float(np.finfo(np.float64).tiny)


# ---------------------------------------------------------------------------------------------
# Order conditions (HNW I, Sec. II.2): elementary weights Phi(t) and densities
# gamma(t) of the 17 rooted trees of order <= 5 (with c = A 1). The code is plain numpy that
# numba also compiles, so the same source validates a Tableau in Python and infers the error
# order inside the driver.
# ---------------------------------------------------------------------------------------------
def _orders_py(a, b, c, e):
    """(order of the weights b, order of the error estimate e), both capped at 5.

    ``order`` is the largest p such that b . Phi(t) = 1/gamma(t) for every tree of order <= p.
    The error estimate h * sum_j e_j k_j is O(h^(q+1)) where q+1 is the lowest order of a tree
    with e . Phi(t) != 0; q = 0 when e is identically zero (no embedded pair).
    Written with scalar loops only, so that numba compiles it quickly.
    """
    s = c.shape[0]
    phi = np.zeros((17, s))
    for i in range(s):
        phi[0, i] = 1.0
        phi[1, i] = c[i]
        phi[2, i] = c[i] ** 2
        phi[4, i] = c[i] ** 3
        phi[8, i] = c[i] ** 4
        for j in range(s):
            phi[3, i] += a[i, j] * c[j]               # A c
            phi[6, i] += a[i, j] * c[j] ** 2          # A c^2
            phi[13, i] += a[i, j] * c[j] ** 3         # A c^3
    for i in range(s):
        for j in range(s):
            phi[7, i] += a[i, j] * phi[3, j]          # A A c
            phi[14, i] += a[i, j] * c[j] * phi[3, j]  # A (c . A c)
            phi[15, i] += a[i, j] * phi[6, j]         # A A c^2
        phi[5, i] = c[i] * phi[3, i]                  # c . A c
        phi[9, i] = c[i] ** 2 * phi[3, i]             # c^2 . A c
        phi[10, i] = c[i] * phi[6, i]                 # c . A c^2
        phi[12, i] = phi[3, i] ** 2                   # (A c)^2
    for i in range(s):
        phi[11, i] = c[i] * phi[7, i]                 # c . A A c
        for j in range(s):
            phi[16, i] += a[i, j] * phi[7, j]         # A A A c
    gamma = (1.0, 2.0, 3.0, 6.0, 4.0, 8.0, 12.0, 24.0,
             5.0, 10.0, 15.0, 30.0, 20.0, 20.0, 40.0, 60.0, 120.0)
    tree_order = (1, 2, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 5, 5, 5, 5, 5)
    tol = 1e-10
    order = 5
    for k in range(17):
        acc = 0.0
        for i in range(s):
            acc += b[i] * phi[k, i]
        if abs(acc - 1.0 / gamma[k]) > tol:
            order = tree_order[k] - 1
            break
    nonzero = False
    for i in range(s):
        if e[i] != 0.0:
            nonzero = True
    err_order = 0
    if nonzero:
        err_order = 5
        for k in range(17):
            acc = 0.0
            for i in range(s):
                acc += e[i] * phi[k, i]
            if abs(acc) > tol:
                err_order = tree_order[k] - 1
                break
    return order, err_order


_orders = njit(cache=True)(_orders_py)


def order_of(a, b, c, e) -> tuple[int, int]:
    """Return ``(order, error_order)`` of a tableau from its order conditions (capped at 5)."""
    o, q = _orders_py(np.asarray(a, float), np.asarray(b, float), np.asarray(c, float),
                      np.asarray(e, float))
    return int(o), int(q)


@njit(cache=True)
def _is_fsal(a, b, c):
    s = b.shape[0]
    if s < 2 or c[s - 1] != 1.0 or b[s - 1] != 0.0:
        return False
    for j in range(s):
        if a[s - 1, j] != b[j]:
            return False
    return True


# ---------------------------------------------------------------------------------------------
# Tableaus
# ---------------------------------------------------------------------------------------------
def _frozen(x, ndim: int, name: str, field: str) -> np.ndarray:
    arr = np.array(x, dtype=np.float64, copy=True, order="C")
    if arr.ndim != ndim:
        raise ValueError(f"Tableau {name!r}: {field} must be {ndim}-D, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"Tableau {name!r}: {field} has non-finite entries: {arr!r}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class Tableau:
    """Butcher tableau of an explicit Runge-Kutta method, held as data.

    Attributes
    ----------
    name : str
        Short name (the key in :data:`TABLEAUS`).
    a : ndarray (s, s)
        Strictly lower-triangular stage coefficients.
    b : ndarray (s,)
        Weights of the propagated solution.
    c : ndarray (s,)
        Nodes; ``c == a.sum(axis=1)``, ``c[0] == 0``.
    e : ndarray (s,)
        Error weights ``b - b_hat`` (zeros when there is no embedded pair).
    order : int
        Order of the weights ``b``.
    error_order : int
        Order of the embedded weights ``b_hat`` (0 when there is none); the local error
        estimate scales like ``h**(error_order + 1)``.
    fsal : bool
        First-same-as-last: ``a[-1] == b`` and ``c[-1] == 1``, so the last stage is f at the
        new point and becomes stage 0 of the next step.
    dense : ndarray (s, k)
        Continuous extension: ``y(t + theta h) = y + h sum_j k_j sum_m dense[j, m] theta**(m+1)``;
        ``k == 0`` when the method has none.
    adaptive : bool
        Whether the driver controls the step size with the embedded error estimate.

    Construction checks the shapes, the explicit structure, ``c == row sums of a``, the declared
    ``fsal`` flag, ``order``/``error_order`` against the order conditions of all rooted trees of
    order <= 5 (HNW I, Sec. II.2) and that the continuous extension reproduces ``b`` at
    ``theta = 1``; a ValueError names the inconsistent field.
    """

    name: str
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    e: np.ndarray
    order: int
    error_order: int
    fsal: bool
    dense: np.ndarray
    adaptive: bool

    def __post_init__(self) -> None:
        name = self.name
        a = _frozen(self.a, 2, name, "a")
        b = _frozen(self.b, 1, name, "b")
        c = _frozen(self.c, 1, name, "c")
        e = _frozen(self.e, 1, name, "e")
        dense = _frozen(self.dense, 2, name, "dense")
        for f, v in (("a", a), ("b", b), ("c", c), ("e", e), ("dense", dense)):
            object.__setattr__(self, f, v)
        s = b.shape[0]
        if a.shape != (s, s) or c.shape != (s,) or e.shape != (s,) or dense.shape[0] != s:
            raise ValueError(
                f"Tableau {name!r}: inconsistent shapes a{a.shape} b{b.shape} c{c.shape} "
                f"e{e.shape} dense{dense.shape}")
        if np.any(np.triu(a) != 0.0):
            raise ValueError(f"Tableau {name!r}: a must be strictly lower triangular (explicit)")
        if c[0] != 0.0 or not np.allclose(a.sum(axis=1), c, rtol=0.0, atol=1e-14):
            raise ValueError(f"Tableau {name!r}: c must equal the row sums of a, c[0] = 0")
        fsal = bool(_is_fsal.py_func(a, b, c))
        if bool(self.fsal) != fsal:
            raise ValueError(f"Tableau {name!r}: fsal={self.fsal!r} but the data say {fsal}")
        order, err_order = order_of(a, b, c, e)
        if int(self.order) != order:
            raise ValueError(
                f"Tableau {name!r}: order={self.order!r} but the order conditions give {order}")
        if int(self.error_order) != err_order:
            raise ValueError(f"Tableau {name!r}: error_order={self.error_order!r} but the order "
                             f"conditions of e give {err_order}")
        if self.adaptive and err_order == 0:
            raise ValueError(f"Tableau {name!r}: adaptive=True needs an embedded pair (e != 0)")
        if dense.shape[1] > 0 and not np.allclose(dense.sum(axis=1), b, rtol=0, atol=1e-12):
            raise ValueError(f"Tableau {name!r}: dense output at theta=1 must reproduce b")

    @property
    def stages(self) -> int:
        return int(self.b.shape[0])


def _rk4() -> Tableau:
    a = np.zeros((4, 4))
    a[1, 0] = 0.5
    a[2, 1] = 0.5
    a[3, 2] = 1.0
    return Tableau(
        name="rk4", a=a, b=np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6]), c=np.array([0, 0.5, 0.5, 1.0]),
        e=np.zeros(4), order=4, error_order=0, fsal=False, dense=np.zeros((4, 0)),
        adaptive=False)


def _dopri5() -> Tableau:
    b = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
    a = np.zeros((7, 7))
    a[1, :1] = [1 / 5]
    a[2, :2] = [3 / 40, 9 / 40]
    a[3, :3] = [44 / 45, -56 / 15, 32 / 9]
    a[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
    a[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
    a[6, :] = b
    c = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
    # e = b - b_hat with the embedded 4th-order weights
    # b_hat = (5179/57600, 0, 7571/16695, 393/640, -92097/339200, 187/2100, 1/40),
    # written as the exact rationals so that each entry is rounded only once.
    e = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
    # Shampine (1986) quartic continuous extension, the optimum-c6 variant used by scipy RK45.
    dense = np.array([
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ])
    return Tableau(name="dopri5", a=a, b=b, c=c, e=e, order=5, error_order=4, fsal=True,
                   dense=dense, adaptive=True)


RK4: Tableau = _rk4()
"""Classic Runge-Kutta method of order 4 (fixed step; HNW I, Sec. II.1)."""

DOPRI5: Tableau = _dopri5()
"""Dormand & Prince (1980) 5(4) pair, FSAL, 7 stages, Shampine (1986) dense output."""

TABLEAUS: dict[str, Tableau] = {"rk4": RK4, "dopri5": DOPRI5}


# ---------------------------------------------------------------------------------------------
# Compiled kernels
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def no_break(t, y, P, D):
    """The do-nothing break handler (used when ``solve`` gets ``on_break=None``)."""


@njit(inline="always")
def rk_step(rhs, a, b, c, e, fsal, with_error, t, h, t_new, y, P, D, W, K, y_stage, y_new,
            y_err):
    """Take one explicit Runge-Kutta step from (t, y) of size h (landing on ``t_new``).

    On entry ``K[0]`` must hold f(t, y). Fills ``K[1:]``, ``y_new`` and, when ``with_error``,
    ``y_err = h * sum_j e_j K[j]`` (the embedded local error estimate). A stage whose node
    is 1 is evaluated at exactly ``t_new`` (so the last stage of a step clipped to a break
    sees the break time itself). Returns ``(i_bad, t_bad, n_evals)``: ``i_bad`` is -1 when
    every stage state, stage derivative and ``y_new`` is finite, else the first non-finite
    component of the first offending vector, which belongs to time ``t_bad``.
    """
    n = y.shape[0]
    s = b.shape[0]
    n_evals = 0
    for i in range(1, s):
        for k in range(n):
            acc = 0.0
            for j in range(i):
                acc += a[i, j] * K[j, k]
            y_stage[k] = y[k] + h * acc
        ti = t_new if c[i] == 1.0 else t + c[i] * h
        for k in range(n):
            if not np.isfinite(y_stage[k]):
                return k, ti, n_evals
        rhs(ti, y_stage, P, D, W, K[i])
        n_evals += 1
        for k in range(n):
            if not np.isfinite(K[i, k]):
                return k, ti, n_evals
    if fsal:
        for k in range(n):
            y_new[k] = y_stage[k]
    else:
        for k in range(n):
            acc = 0.0
            for j in range(s):
                acc += b[j] * K[j, k]
            y_new[k] = y[k] + h * acc
        for k in range(n):
            if not np.isfinite(y_new[k]):
                return k, t_new, n_evals
    if with_error:
        for k in range(n):
            acc = 0.0
            for j in range(s):
                acc += e[j] * K[j, k]
            y_err[k] = h * acc
    return -1, t_new, n_evals


@njit(cache=True)
def _error_norm(y, y_new, y_err, rtol, atol):
    """Scaled RMS norm (HNW I, Sec. II.4) and the index of the largest scaled component."""
    n = y.shape[0]
    acc = 0.0
    i_max = 0
    r_max = -1.0
    for k in range(n):
        sc = atol + rtol * max(abs(y[k]), abs(y_new[k]))
        r = y_err[k] / sc
        r2 = r * r
        acc += r2
        if r2 > r_max:
            r_max = r2
            i_max = k
    return math.sqrt(acc / n), i_max


@njit(inline="always")
def _initial_step(rhs, t0, y0, f0, P, D, W, q, rtol, atol, h_max, y1, f1):
    """Starting step size heuristic of HNW I, Sec. II.4 (returns (h, n_rhs_evaluations)).

    ``h_max`` (s) is the distance to the first stop (break or end); the probe step and the
    result are capped at it.
    """
    n = y0.shape[0]
    d0 = 0.0
    d1 = 0.0
    for k in range(n):
        sc = atol + rtol * abs(y0[k])
        d0 += (y0[k] / sc) ** 2
        d1 += (f0[k] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, h_max)
    for k in range(n):
        y1[k] = y0[k] + h0 * f0[k]
    rhs(t0 + h0, y1, P, D, W, f1)
    d2 = 0.0
    for k in range(n):
        sc = atol + rtol * abs(y0[k])
        d2 += ((f1[k] - f0[k]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if not np.isfinite(d2):
        return min(h0, h_max), 1
    dmax = max(d1, d2)
    if dmax <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / dmax) ** (1.0 / (q + 1))
    return min(100.0 * h0, h1, h_max), 1


@njit(cache=True)
def _copy(dst, src):
    for k in range(src.shape[0]):
        dst[k] = src[k]


@njit(cache=True)
def _first_nonfinite(v):
    for k in range(v.shape[0]):
        if not np.isfinite(v[k]):
            return k
    return -1


@njit(cache=True)
def _accepted_factor(err, expo, rejected_last):
    """Step-size factor after an accepted step of scaled error ``err`` <= 1 (HNW II.4,
    (4.13)): ``safety * err^(-1/(q+1))`` within [fac_min, fac_max], never growing right
    after a rejection."""
    if err == 0.0:
        factor = _FAC_MAX
    else:
        factor = min(_FAC_MAX, max(_FAC_MIN, _SAFETY * err ** (-expo)))
    if rejected_last:
        factor = min(1.0, factor)
    return factor


@njit(cache=True)
def _rejected_factor(err, expo):
    """Step-size factor after a rejected step (``err`` > 1, or infinite for a non-finite
    stage: then the smallest factor)."""
    return max(_FAC_MIN, _SAFETY * err ** (-expo)) if err < np.inf else _FAC_MIN


@njit(inline="always")
def _continuous_output(row, theta, h, y, y_new, K, f_new, dense, w):
    """Write into ``row`` the state at ``t + theta h`` inside an accepted step: the method's
    dense output where it has one (``dense`` coefficients, ``w`` scratch of its stages),
    else cubic Hermite interpolation of (y, K[0]) and (y_new, f_new)."""
    n = y.shape[0]
    s = K.shape[0]
    n_dense = dense.shape[1]
    if n_dense > 0:
        for j in range(s):
            acc = 0.0
            for m in range(n_dense - 1, -1, -1):
                acc = acc * theta + dense[j, m]
            w[j] = acc * theta
        for k in range(n):
            acc = 0.0
            for j in range(s):
                acc += w[j] * K[j, k]
            row[k] = y[k] + h * acc
    else:
        th2 = theta * theta
        th3 = th2 * theta
        h00 = 2.0 * th3 - 3.0 * th2 + 1.0
        h10 = th3 - 2.0 * th2 + theta
        h01 = -2.0 * th3 + 3.0 * th2
        h11 = th3 - th2
        for k in range(n):
            row[k] = (h00 * y[k] + h10 * h * K[0, k] + h01 * y_new[k]
                      + h11 * h * f_new[k])


@njit(inline="always")
def integrate(rhs, on_break, a, b, c, e, dense, adaptive, t0, t_end, y0, P, D, W, breaks,
              t_out, h_init, rtol, atol, h_min, max_steps):
    """Integrate y' = rhs(t, y) from t0 to t_end with the explicit RK method (a, b, c, e, dense).

    Parameters
    ----------
    rhs : jitted ``rhs(t, y, P, D, W, out)`` writing dy/dt into ``out``.
    on_break : jitted ``on_break(t, y, P, D)``, may modify ``y`` and ``D`` in place.
    a, b, c, e, dense : Butcher tableau arrays (see :class:`Tableau`).
    adaptive : bool, step-size control with the embedded estimate ``e`` (needs e != 0).
    t0, t_end : float, t_end > t0.
    y0 : float64 (n,), initial state (not modified).
    P : float64 (m,), parameters. D : float64 (nd,), initial discrete state (not modified;
        the driver works on a copy).
    W : the right-hand side's scratch memory, handed to every ``rhs`` call unchanged.
    breaks : sorted float64 times in (t0, t_end]; on_break is called once per entry.
    t_out : sorted float64 output times in [t0, t_end].
    h_init : initial step (adaptive; <= 0 selects the HNW II.4 heuristic) or the step
        (fixed-step, must be > 0).
    rtol, atol : tolerances of the scaled norm, sc_i = atol + rtol * max(|y_i|, |y_new_i|).
    h_min : adaptive steps below max(h_min, 16 eps |t|) count as a collapse.
    max_steps : limit on step attempts (accepted + rejected).

    Returns
    -------
    (Y_out, D_out, n_out, status, t_fail, i_fail, n_steps, n_rejected, n_rhs, h_next, y, D)
        ``Y_out`` (len(t_out), n) and ``D_out`` (len(t_out), nd): the first ``n_out`` rows are
        valid, the rest NaN. ``status``: 0 success; 1 non-finite state or derivative at
        ``t_fail`` in component ``i_fail``; 2 adaptive step fell below h_min at ``t_fail``
        (``i_fail`` = component with the largest scaled error); 3 more than ``max_steps`` step
        attempts (``t_fail`` = time reached, ``i_fail`` = -1). On success ``t_fail`` is NaN and
        ``i_fail`` -1. ``h_next``: the step the integration would take next (the controller's
        proposal after the last accepted step; ``h_init`` for a fixed-step method); ``y``,
        ``D``: the state reached (at ``t_end`` on success, after its breaks).

    Resuming: a run split at break times into pieces, each started from the previous piece's
    ``y``, ``D`` and ``h_next`` (as ``h_init``) with the step attempts left of ``max_steps``,
    takes exactly the steps of the unsplit run, bitwise: at a break the derivative is
    re-evaluated and the step size kept either way, and the starting-step heuristic is capped
    at the first stop, never at ``t_end`` (a larger step would be clipped to that stop anyway).

    In adaptive mode a non-finite stage value is treated as a rejected step (factor 0.2), so a
    right-hand side that is undefined beyond some time is approached until the step collapses;
    the status is then 1 (not 2) and ``t_fail`` is the time of the non-finite evaluation. In
    fixed-step mode a non-finite value stops the integration at once.
    """
    n = y0.shape[0]
    s = b.shape[0]
    nd = D.shape[0]
    n_t = t_out.shape[0]
    nb = breaks.shape[0]
    n_dense = dense.shape[1]

    Y_out = np.empty((n_t, n))
    Y_out.fill(np.nan)
    D_out = np.empty((n_t, nd))
    D_out.fill(np.nan)
    y = np.empty(n)
    _copy(y, y0)
    Dw = np.empty(nd)
    _copy(Dw, D)
    K = np.empty((s, n))
    y_stage = np.empty(n)
    y_new = np.empty(n)
    y_err = np.zeros(n)
    f_new = np.empty(n)
    w = np.empty(s)

    fsal = _is_fsal(a, b, c)
    q = 0
    if adaptive:
        q = _orders(a, b, c, e)[1]
        if q == 0:
            raise ValueError("integrate: adaptive=True needs an embedded error estimate (e != 0)")
    elif not h_init > 0.0:
        raise ValueError("integrate: a fixed-step method needs h_init > 0")
    hermite = adaptive and n_dense == 0
    expo = 1.0 / (q + 1)

    status = STATUS_SUCCESS
    t_fail = np.nan
    i_fail = -1
    n_steps = 0
    n_rej = 0
    n_rhs = 0
    n_out = 0
    t = t0

    i_bad = _first_nonfinite(y)
    if i_bad >= 0:
        return Y_out, D_out, n_out, STATUS_NONFINITE, t, i_bad, n_steps, n_rej, n_rhs, h_init, y, Dw
    rhs(t, y, P, Dw, W, K[0])
    n_rhs += 1
    i_bad = _first_nonfinite(K[0])
    if i_bad >= 0:
        return Y_out, D_out, n_out, STATUS_NONFINITE, t, i_bad, n_steps, n_rej, n_rhs, h_init, y, Dw

    while n_out < n_t and t_out[n_out] <= t:
        _copy(Y_out[n_out], y)
        _copy(D_out[n_out], Dw)
        n_out += 1
    ib = 0
    while ib < nb and breaks[ib] <= t:
        ib += 1

    if adaptive:
        if h_init > 0.0:
            h = h_init
        else:
            first_stop = t_end
            if ib < nb and breaks[ib] < first_stop:
                first_stop = breaks[ib]
            h, ne = _initial_step(rhs, t, y, K[0], P, Dw, W, q, rtol, atol, first_stop - t,
                                  y_stage, f_new)
            n_rhs += ne
    else:
        h = h_init
    h_next = h
    rejected_last = False
    stretch = 1.01 if adaptive else 1.0 + 1e-6  # land on a stop instead of leaving a sliver

    while t < t_end:
        if n_steps + n_rej >= max_steps:
            status = STATUS_MAX_STEPS
            t_fail = t
            break
        t_stop = t_end
        if ib < nb and breaks[ib] < t_stop:
            t_stop = breaks[ib]
        if not adaptive and n_out < n_t and t_out[n_out] < t_stop:
            t_stop = t_out[n_out]
        if t + stretch * h >= t_stop:
            h_try = t_stop - t
            t_new = t_stop
        else:
            h_try = h
            t_new = t + h

        i_bad, t_bad, ne = rk_step(rhs, a, b, c, e, fsal, adaptive, t, h_try, t_new, y, P, Dw,
                                   W, K, y_stage, y_new, y_err)
        n_rhs += ne
        if not adaptive:
            if i_bad >= 0:
                status = STATUS_NONFINITE
                t_fail = t_bad
                i_fail = i_bad
                break
        else:
            i_max = i_bad
            if i_bad >= 0:
                err = np.inf
            else:
                err, i_max = _error_norm(y, y_new, y_err, rtol, atol)
                if not np.isfinite(err):
                    err = np.inf
            if err <= 1.0:
                h_next = h_try * _accepted_factor(err, expo, rejected_last)
                rejected_last = False
            else:
                h = h_try * _rejected_factor(err, expo)
                n_rej += 1
                rejected_last = True
                if h < max(h_min, 16.0 * _EPS * abs(t), _TINY):
                    if i_bad >= 0:
                        status = STATUS_NONFINITE
                        t_fail = t_bad
                    else:
                        status = STATUS_STEP_COLLAPSE
                        t_fail = t
                    i_fail = i_max
                    break
                continue

        # ---- the step is accepted ----
        n_steps += 1
        at_break = ib < nb and t_new >= breaks[ib]
        have_f_new = False
        if fsal:
            _copy(f_new, K[s - 1])
            have_f_new = True
        elif hermite or (not at_break and t_new < t_end):
            rhs(t_new, y_new, P, Dw, W, f_new)
            n_rhs += 1
            have_f_new = True
            i_bad = _first_nonfinite(f_new)
            if i_bad >= 0:
                status = STATUS_NONFINITE
                t_fail = t_new
                i_fail = i_bad
                break

        # outputs strictly inside (t, t_new): continuous extension (adaptive mode only)
        while adaptive and n_out < n_t and t_out[n_out] < t_new:
            _continuous_output(Y_out[n_out], (t_out[n_out] - t) / h_try, h_try, y, y_new,
                               K, f_new, dense, w)
            _copy(D_out[n_out], Dw)
            n_out += 1

        _copy(y, y_new)
        t = t_new
        if at_break:
            while ib < nb and breaks[ib] <= t:
                on_break(t, y, P, Dw)
                ib += 1
            i_bad = _first_nonfinite(y)
            if i_bad >= 0:
                status = STATUS_NONFINITE
                t_fail = t
                i_fail = i_bad
                break
            if t < t_end:
                rhs(t, y, P, Dw, W, K[0])
                n_rhs += 1
                i_bad = _first_nonfinite(K[0])
                if i_bad >= 0:
                    status = STATUS_NONFINITE
                    t_fail = t
                    i_fail = i_bad
                    break
        elif have_f_new:
            _copy(K[0], f_new)

        while n_out < n_t and t_out[n_out] <= t:
            _copy(Y_out[n_out], y)
            _copy(D_out[n_out], Dw)
            n_out += 1
        if adaptive:
            h = h_next

    return Y_out, D_out, n_out, status, t_fail, i_fail, n_steps, n_rej, n_rhs, h, y, Dw


# ---------------------------------------------------------------------------------------------
# Python wrapper
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Solution:
    """Result of :func:`solve`.

    ``t`` (n_t,) output times; ``y`` (n_t, n) states and ``d`` (n_t, nd) discrete states at
    those times (rows beyond the failure point are NaN); ``status`` 0 success, 1 non-finite
    value, 2 step collapse, 3 max_steps exceeded; ``message`` says what happened;
    ``t_fail``/``i_fail`` locate a failure (NaN/-1 on success); ``n_steps`` accepted steps,
    ``n_rejected`` rejected steps, ``n_rhs`` right-hand-side evaluations; ``h_next`` the step
    (s) a continuation from ``t_end`` would start with (see :func:`integrate`).
    """

    t: np.ndarray
    y: np.ndarray
    d: np.ndarray
    status: int
    message: str
    t_fail: float
    i_fail: int
    n_steps: int
    n_rejected: int
    n_rhs: int
    h_next: float

    @property
    def success(self) -> bool:
        return self.status == STATUS_SUCCESS


def _message(status: int, t_fail: float, i_fail: int, h_min: float, max_steps: int) -> str:
    if status == STATUS_SUCCESS:
        return STATUS_TEXT[status]
    if status == STATUS_NONFINITE:
        return f"non-finite value in state component {i_fail} at t = {t_fail:.10g} s"
    if status == STATUS_STEP_COLLAPSE:
        return (f"step size fell below h_min = {h_min:g} s at t = {t_fail:.10g} s "
                f"(largest scaled error in state component {i_fail})")
    if status == STATUS_MAX_STEPS:
        return f"max_steps = {max_steps} step attempts exceeded at t = {t_fail:.10g} s"
    return f"unknown status {status}"


def _vector(name: str, value: Any, *, finite: bool) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64, copy=True, order="C")
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a 1-D array of floats, got {value!r}") from exc
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"{name}: non-finite value {float(arr[bad])!r} at index {bad}")
    return arr


def _positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        # ValueError (not TypeError) throughout: every bad argument raises the same type.
        raise ValueError(f"{name}: expected a number, got {value!r}")  # noqa: TRY004
    v = float(value)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ValueError(f"{name}: must be finite and {'>=' if allow_zero else '>'} 0, "
                         f"got {value!r}")
    return v


def _sorted_times(name: str, value: Any, lo: float, hi: float, lo_open: bool) -> np.ndarray:
    arr = _vector(name, value, finite=True)
    if arr.size > 1 and np.any(np.diff(arr) < 0.0):
        i = int(np.flatnonzero(np.diff(arr) < 0.0)[0])
        raise ValueError(f"{name}: must be sorted, but {name}[{i}] = {float(arr[i])!r} > "
                         f"{name}[{i + 1}] = {float(arr[i + 1])!r}")
    if arr.size:
        below = arr <= lo if lo_open else arr < lo
        bad = np.flatnonzero(below | (arr > hi))
        if bad.size:
            i = int(bad[0])
            rng = f"({lo!r}, {hi!r}]" if lo_open else f"[{lo!r}, {hi!r}]"
            raise ValueError(f"{name}: {name}[{i}] = {float(arr[i])!r} is outside {rng}")
    return arr


def solve(rhs, t_span, y0, *, method: str | Tableau = "dopri5", t_out=None, P=None, D=None,
          W=None, breaks=None, on_break=None, rtol: float = 1e-6, atol: float = 1e-8,
          h: float | None = None, h_min: float = 1e-12,
          max_steps: int = 10_000_000) -> Solution:
    """Integrate ``y' = rhs(t, y, P, D)`` over ``t_span`` with a compiled Runge-Kutta method.

    Parameters
    ----------
    rhs : numba-jitted ``rhs(t, y, P, D, W, out)``.
    t_span : (t0, t_end) with t_end > t0.
    y0 : initial state, finite.
    method : "dopri5" (adaptive), "rk4" (fixed step ``h``) or a :class:`Tableau`.
    t_out : sorted output times in [t0, t_end]; default ``[t0, t_end]``.
    P : float parameter vector (default empty). D : initial discrete state (default empty).
    W : scratch memory handed to every ``rhs`` call (default an empty float64 array).
    breaks : sorted break times in (t0, t_end]; ``on_break`` (jitted, default
        :func:`no_break`) is called at each.
    rtol, atol : tolerances (atol > 0, rtol >= 0). h : step of a fixed-step method
        (required), initial step of an adaptive one (default: HNW II.4 heuristic).
    h_min : smallest admissible adaptive step. max_steps : limit on step attempts.

    Invalid arguments raise ValueError naming the argument and the bad value; integration
    failures are reported in ``Solution.status``/``message``, never as silent NaNs.
    """
    if not is_jitted(rhs):
        raise ValueError(f"rhs: must be a numba @njit function rhs(t, y, P, D, W, out), "
                         f"got {rhs!r}")
    if on_break is None:
        on_break = no_break
    elif not is_jitted(on_break):
        raise ValueError(f"on_break: must be a numba @njit function on_break(t, y, P, D), "
                         f"got {on_break!r}")
    if isinstance(method, Tableau):
        tab = method
    elif isinstance(method, str) and method.lower() in TABLEAUS:
        tab = TABLEAUS[method.lower()]
    else:
        raise ValueError(f"method: unknown method {method!r}; choose one of "
                         f"{', '.join(TABLEAUS)} or pass a Tableau")
    try:
        t0, t_end = (float(v) for v in t_span)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"t_span: expected (t0, t_end), got {t_span!r}") from exc
    if not (math.isfinite(t0) and math.isfinite(t_end)):
        raise ValueError(f"t_span: must be finite, got {t_span!r}")
    if not t_end > t0:
        raise ValueError(f"t_span: t_end must be > t0, got t0 = {t0!r}, t_end = {t_end!r}")
    y0a = _vector("y0", y0, finite=True)
    if y0a.size == 0:
        raise ValueError("y0: must have at least one component")
    Pa = np.zeros(0) if P is None else _vector("P", P, finite=False)
    Da = np.zeros(0) if D is None else _vector("D", D, finite=False)
    Wa = np.zeros(0) if W is None else W
    t_outa = (np.array([t0, t_end]) if t_out is None
              else _sorted_times("t_out", t_out, t0, t_end, lo_open=False))
    breaksa = (np.zeros(0) if breaks is None
               else _sorted_times("breaks", breaks, t0, t_end, lo_open=True))
    rtol = _positive("rtol", rtol, allow_zero=True)
    atol = _positive("atol", atol)
    h_min = _positive("h_min", h_min, allow_zero=True)
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) \
            or max_steps < 1:
        raise ValueError(f"max_steps: must be an integer >= 1, got {max_steps!r}")
    if tab.adaptive:
        h_init = 0.0 if h is None else _positive("h", h)
    else:
        if h is None:
            raise ValueError(f"h: method {tab.name!r} is fixed-step and needs a step h > 0, "
                             f"got None")
        h_init = _positive("h", h)

    Y, Dout, _n_out, status, t_fail, i_fail, n_steps, n_rej, n_rhs, h_next, _y, _d = integrate(
        rhs, on_break, tab.a, tab.b, tab.c, tab.e, tab.dense, bool(tab.adaptive), t0, t_end,
        y0a, Pa, Da, Wa, breaksa, t_outa, h_init, rtol, atol, h_min, int(max_steps))
    status = int(status)
    return Solution(t=t_outa, y=Y, d=Dout, status=status,
                    message=_message(status, float(t_fail), int(i_fail), h_min, int(max_steps)),
                    t_fail=float(t_fail), i_fail=int(i_fail), n_steps=int(n_steps),
                    n_rejected=int(n_rej), n_rhs=int(n_rhs), h_next=float(h_next))

