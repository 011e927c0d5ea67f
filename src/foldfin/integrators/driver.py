"""The compiled driver: the explicit Runge-Kutta step and the one step-control loop of every
method (step clipping to the next stop, rejection, acceptance, breaks, outputs).

The methods are data (:mod:`foldfin.integrators.tableau`, :mod:`foldfin.integrators.rosenbrock`);
the loop (:func:`drive`) takes the method's step as the part that differs: :func:`rk_step`
or the Rosenbrock-W step of :mod:`foldfin.integrators.implicit`. :func:`integrate` runs an
explicit tableau, :func:`integrate_w` a W-method; :func:`integrate_explicit` and
:func:`integrate_implicit` take either as a :class:`~foldfin.integrators.method.Method`
value (the entry points' one calling convention).
:func:`foldfin.integrators.solve` is the Python entry point.

Numba caching: findings and the recommended pattern (numba 0.68)
----------------------------------------------------------------
* Passing a jitted function as an *argument value* to a compiled function defeats
  ``cache=True``: (1) called from Python, the signature contains a ``types.Dispatcher`` whose
  cache key involves a per-process uuid, so every new process misses and appends another
  entry to the on-disk index; (2) inside a caller such as ``run_model`` below, lowering the
  dispatcher as a value embeds its address, and numba refuses to cache the caller
  ("Cannot cache compiled function ... as it uses dynamic globals"). Measured with the
  driver ``cache=True`` and not inlined: the model pattern recompiles in every process,
  ~12 s each time.
* Fix used here: every function that receives ``rhs``/``on_break`` (:func:`integrate`,
  :func:`integrate_w`, :func:`integrate_explicit`, :func:`integrate_implicit`, the loop
  :func:`drive`, its steps and derivatives, :func:`rk_step`, :func:`initial_step`,
  :func:`_cross_breaks`) is ``@njit(inline="always")``. Numba then splices the driver's IR
  into the caller, the calls ``rhs(...)`` become direct calls of the caller's global function,
  and the caller caches normally. The rhs-independent helpers are ``cache=True``. Measured (2
  cores): the pattern below compiles once in ~5 s; every later process loads it from the
  cache, ``run_model.stats.cache_hits`` = 1, first call ~0.3 s including imports.
  ``tests/integrators/test_integrators.py::test_model_pattern_is_cached`` checks this in two
  fresh processes (the second compiles nothing at all).
* Consequently the driver itself is deliberately *not* ``cache=True``: a direct Python
  call (this is what :func:`foldfin.integrators.solve` does) compiles once per process and
  per (rhs, on_break) pair (~3 s) and could never hit the cache anyway. Use ``solve`` for
  exploration and tests, and the pattern below for anything run repeatedly.
* Numba only checks the source file of the cached function itself: after editing *this*
  module, delete the model's ``__pycache__/*.nbi``/``*.nbc`` (or touch the model file), or
  the model keeps the old integrator code (verified: an inlined callee edited in another file
  is not picked up).

Recommended pattern (module-level functions, tableau arrays passed as arguments)::

    from numba import njit
    from foldfin.integrators import DOPRI5, integrate

    @njit(cache=True)
    def model_rhs(t, y, P, D, W, out):
        out[0] = y[1]
        out[1] = -P[0] * y[0] + D[0]

    @njit(cache=True)
    def model_on_break(t, y, P, D):
        D[0] += 1.0

    @njit(cache=True)
    def run_model(a, b, c, e, dense, y0, P, D, W, breaks, t_out, tol):
        return integrate(model_rhs, model_on_break, a, b, c, e, dense, True, 0.0, 10.0,
                         y0, P, D, W, breaks, t_out, 0.0, tol,
                         np.full(y0.shape[0], np.inf))  # y_max: no bounds

    tab = DOPRI5
    out = run_model(tab.a, tab.b, tab.c, tab.e, tab.dense, y0, P, D, np.zeros(0), breaks,
                    t_out, Tolerances(rtol=1e-8, atol=1e-10, h_min=1e-12,
                                      max_steps=1_000_000))
    out.Y[:out.n_out]                      # an Integration: every output by name

The tableau arrays are read-only; pass them the same way every time (read-only and writable
arrays are different numba types, hence separate compilations). Likewise build
:class:`Tolerances` of the same field types every time (floats, and an int ``max_steps``).

Conventions of the driver (rules for an implementer of a right-hand side or a method)
-------------------------------------------------------------------------------------
1. ``rhs(t, y, P, D, W, out)`` writes dy/dt into ``out``; it must not modify ``y``, ``P``,
   ``D``. ``W`` is the right-hand side's scratch memory (any numba value: a float64 array or a
   tuple of arrays), allocated once by the caller and handed unchanged to every call, which
   may overwrite its contents; so the right-hand side need allocate nothing per call. The
   driver never reads it.
2. ``on_break(t, y, P, D)`` is called once per entry of ``breaks`` when the integration reaches
   that time; it may change ``y`` and ``D`` in place. Steps are clipped to land exactly on
   every break, and the derivative is re-evaluated after each break (also for FSAL methods).
3. The state at a break time is the state *after* ``on_break`` (right-continuous): an output
   time equal to a break time reports the post-break ``y`` and ``D``. Stages evaluated at the
   break time itself (the last stage of a step that lands on it) still see the old ``D``.
4. Adaptive methods do not clip steps to output times; outputs are interpolated with the
   method's continuous extension (``dense``), or, for an adaptive tableau with no dense
   coefficients, with cubic Hermite interpolation from y and f at both step ends (HNW I,
   Sec. II.6). Fixed-step methods (``adaptive`` False) take steps of ``h_init``
   clipped to the next output time, break or ``t_end``, so every output is an exact step end.
5. ``fsal`` and the order of the error estimate are inferred from the arrays themselves
   (``a[-1] == b``, ``c[-1] == 1``; the lowest-order rooted tree with ``e . Phi(t) != 0``), so
   the tableau is entirely data.
6. Failures are never silent NaNs, see :func:`integrate` for the status codes.
7. A run may be split at break times and resumed from the returned ``y``, ``D`` and
   ``h_next`` with the step attempts left: the pieces take exactly the unsplit run's steps
   (see :func:`integrate`); ``foldfin.simulation`` integrates that way to report progress.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from foldfin.integrators.implicit import w_step
from foldfin.integrators.tableau import compiled_orders, is_fsal

__all__ = ["STATUS_MAX_STEPS", "STATUS_NONFINITE", "STATUS_OUT_OF_BOUNDS", "STATUS_STEP_COLLAPSE",
           "STATUS_SUCCESS", "STATUS_TEXT", "Integration", "Tolerances", "accepted_factor",
           "collapsed", "combine", "copy_into", "drive", "emit_inside", "emit_reached",
           "error_norm", "explicit_step", "first_beyond", "first_nonfinite", "implicit_step",
           "initial_step", "integrate", "integrate_explicit", "integrate_implicit", "integrate_w",
           "no_break", "rejected_factor", "rhs_derivative", "rk_step", "start_rows", "step_error",
           "stiff_derivative"]

STATUS_SUCCESS = 0
STATUS_NONFINITE = 1
STATUS_STEP_COLLAPSE = 2
STATUS_MAX_STEPS = 3
STATUS_OUT_OF_BOUNDS = 4

STATUS_TEXT = {STATUS_SUCCESS: "integration successful",
               STATUS_NONFINITE: "non-finite value",
               STATUS_STEP_COLLAPSE: "step size collapsed",
               STATUS_MAX_STEPS: "step budget exhausted",
               STATUS_OUT_OF_BOUNDS: "state out of bounds"}
"""What each status code of :func:`integrate` means, in a few words (the one table: the driver
writes the codes by these names, :func:`solve` and :func:`foldfin.simulate` read the text)."""



class Tolerances(NamedTuple):
    """What an integration may spend and must reach: the error tolerances, the smallest
    step and the step budget (a named tuple: numba passes it to compiled code as it is)."""

    rtol: float
    """Relative tolerance of the scaled norm, ``sc_i = atol + rtol * max(|y_i|, |y_new_i|)``
    (dimensionless)."""
    atol: float
    """Absolute tolerance of the scaled norm (the units of each state component)."""
    h_min: float
    """Adaptive steps below ``max(h_min, 16 eps |t|)`` count as a collapse (s)."""
    max_steps: int
    """Limit on step attempts, accepted and rejected together."""


class Integration(NamedTuple):
    """What :func:`integrate` returns (a named tuple, built in compiled code)."""

    Y: np.ndarray
    """(len(t_out), n): the states at the output times; the first ``n_out`` rows are valid,
    the rest NaN."""
    D_out: np.ndarray
    """(len(t_out), nd): the discrete states at the output times, likewise."""
    n_out: int
    """How many output rows are valid."""
    status: int
    """0 success, else a failure code of :data:`STATUS_TEXT`."""
    t_fail: float
    """Where the integration failed (s); NaN on success."""
    i_fail: int
    """The state component that failed, or -1."""
    n_steps: int
    """Accepted steps."""
    n_rejected: int
    """Rejected steps."""
    n_rhs: int
    """Evaluations of the right-hand side."""
    h_next: float
    """The step the integration would take next (s)."""
    y: np.ndarray
    """The state reached."""
    D: np.ndarray
    """The discrete state reached."""


_SAFETY = 0.9
_FAC_MIN = 0.2
_FAC_MAX = 10.0
_EPS = float(np.finfo(np.float64).eps)
_TINY = float(np.finfo(np.float64).tiny)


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
    for i in range(1, s):  # each sum over the stages j in turn, in rows over k: vectorised
        combine(a[i], i, K, y_stage)
        for k in range(n):
            y_stage[k] = y[k] + h * y_stage[k]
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
        combine(b, s, K, y_new)
        for k in range(n):
            y_new[k] = y[k] + h * y_new[k]
        for k in range(n):
            if not np.isfinite(y_new[k]):
                return k, t_new, n_evals
    if with_error:
        combine(e, s, K, y_err)
        for k in range(n):
            y_err[k] = h * y_err[k]
    return -1, t_new, n_evals


@njit(cache=True, inline="always")
def combine(w, m, K, out):
    """``out[k] = sum_{j < m} w[j] K[j, k]``, the terms added from j = 0 up, starting from
    0.0 (the order of a scalar sum over j for each k, hence the same bits)."""
    n = out.shape[0]
    for k in range(n):
        out[k] = 0.0
    for j in range(m):
        wj = w[j]
        for k in range(n):
            out[k] += wj * K[j, k]


@njit(cache=True)
def error_norm(y, y_new, y_err, rtol, atol):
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
def initial_step(rhs, t0, y0, f0, P, D, W, q, rtol, atol, h_max, y1, f1):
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
def copy_into(dst, src):
    for k in range(src.shape[0]):
        dst[k] = src[k]


@njit(cache=True)
def first_nonfinite(v):
    for k in range(v.shape[0]):
        if not np.isfinite(v[k]):
            return k
    return -1


@njit(cache=True)
def first_beyond(v, v_max):
    """The first k with |v[k]| > v_max[k], or -1 (a NaN is never beyond: it is caught as
    non-finite)."""
    for k in range(v.shape[0]):
        if abs(v[k]) > v_max[k]:
            return k
    return -1


@njit(cache=True)
def accepted_factor(err, expo, rejected_last):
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
def rejected_factor(err, expo):
    """Step-size factor after a rejected step (``err`` > 1, or infinite for a non-finite
    stage: then the smallest factor)."""
    return max(_FAC_MIN, _SAFETY * err ** (-expo)) if err < np.inf else _FAC_MIN


@njit(cache=True)
def collapsed(h, h_min, t):
    """Whether an adaptive step ``h`` (s) at time ``t`` (s) is below the floor
    ``max(h_min, 16 eps |t|)``: a step collapse."""
    return h < max(h_min, 16.0 * _EPS * abs(t), _TINY)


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


@njit(cache=True)
def step_error(i_bad, y, y_new, y_err, rtol, atol):
    """The scaled error of a step and the component that dominates it: infinite when a stage
    was not finite (``i_bad`` >= 0, which is then the component named) or the norm is not."""
    if i_bad >= 0:
        return np.inf, i_bad
    err, i_max = error_norm(y, y_new, y_err, rtol, atol)
    if not np.isfinite(err):
        err = np.inf
    return err, i_max


@njit(cache=True)
def start_rows(n_t, y0, D):
    """The output rows of an integration (``n_t`` x len(y0) states and ``n_t`` x len(D)
    discrete states, NaN until written) and working copies of ``y0`` and ``D``."""
    Y_out = np.empty((n_t, y0.shape[0]))
    Y_out.fill(np.nan)
    D_out = np.empty((n_t, D.shape[0]))
    D_out.fill(np.nan)
    return Y_out, D_out, y0.copy(), D.copy()


@njit(cache=True)
def emit_reached(Y_out, D_out, n_out, t_out, t, y, D):
    """Write the state ``y`` and discrete state ``D`` at time ``t`` into every output row
    from ``n_out`` on whose time is <= t; returns the next row to write."""
    n_t = t_out.shape[0]
    while n_out < n_t and t_out[n_out] <= t:
        copy_into(Y_out[n_out], y)
        copy_into(D_out[n_out], D)
        n_out += 1
    return n_out


@njit(cache=True)
def emit_inside(Y_out, D_out, n_out, t_out, t, t_new, h, y, y_new, K, f_new, dense, w, D):
    """Write the continuous extension of the accepted step (t, y) -> (t_new, y_new) of size
    ``h`` into every output row from ``n_out`` on whose time is < t_new (the discrete state
    ``D`` does not change inside a step); returns the next row to write."""
    n_t = t_out.shape[0]
    while n_out < n_t and t_out[n_out] < t_new:
        _continuous_output(Y_out[n_out], (t_out[n_out] - t) / h, h, y, y_new, K, f_new, dense,
                           w)
        copy_into(D_out[n_out], D)
        n_out += 1
    return n_out


@njit(inline="always")
def rhs_derivative(rhs, stiff, implicit, t, y, P, D, W, f, M, K, B):
    """f(t, y) into ``f`` through ``rhs`` (an explicit method's derivative; the other
    arguments are those of :func:`stiff_derivative`)."""
    rhs(t, y, P, D, W, f)


@njit(inline="always")
def stiff_derivative(rhs, stiff, implicit, t, y, P, D, W, f, M, K, B):
    """f(t, y) into ``f`` through the model's ``stiff`` hook, which fills ``M``, ``K``, ``B``
    for the next step too (a Rosenbrock-W method's derivative)."""
    stiff(t, y, P, D, W, f, M, K, B)


@njit(inline="always")
def explicit_step(rhs, stiff, implicit, a, b, c, e, cm, gamma, fsal, adaptive, t, h, t_new, y,
                  P, D, W, F, y_stage, y_new, y_err, vel, pos, work):
    """:func:`rk_step` from (t, y), ``F[0]`` = f(t, y), ``F`` its stage derivatives (the other
    arguments are those of :func:`implicit_step`). Returns ``(i_bad, t_bad, n_evals)``."""
    return rk_step(rhs, a, b, c, e, fsal, adaptive, t, h, t_new, y, P, D, W, F, y_stage, y_new,
                   y_err)


@njit(inline="always")
def implicit_step(rhs, stiff, implicit, a, b, c, e, cm, gamma, fsal, adaptive, t, h, t_new, y,
                  P, D, W, F, y_stage, y_new, y_err, vel, pos, work):
    """:func:`~foldfin.integrators.implicit.w_step` from (t, y), ``F[0]`` = f(t, y) (``b`` its
    ``m``, ``c`` its ``nodes``, ``cm`` its ``c``; ``work`` its matrices and scratch
    ``(M, K, B, A, piv, U, f_stage, r, rv)``). Returns ``(i_bad, t_bad, n_evals)``."""
    M, K, B, A, piv, U, f_stage, r, rv = work
    return w_step(rhs, a, cm, b, e, gamma, c, t, h, t_new, y, F[0], P, D, W, M, K, B, vel, pos,
                  A, piv, U, y_stage, f_stage, r, rv, y_new, y_err)


@njit(inline="always")
def _cross_breaks(rhs, on_break, stiff, deriv, implicit, t, t_end, y, P, D, W, f, M, K, B,
                  breaks, ib):
    """At a break time ``t``: ``on_break`` once per entry of ``breaks`` from ``ib`` on that
    is <= t, then, unless ``t`` is the end, the derivative f(t, y) into ``f`` for the next
    step (``deriv``: :func:`rhs_derivative` or :func:`stiff_derivative`). Returns
    ``(ib, i_bad, n_rhs)``: the next break entry, the first non-finite component of the state
    or of the derivative (-1: none) and the evaluations of ``rhs`` or ``stiff``."""
    nb = breaks.shape[0]
    while ib < nb and breaks[ib] <= t:
        on_break(t, y, P, D)
        ib += 1
    i_bad = first_nonfinite(y)
    if i_bad >= 0 or not t < t_end:
        return ib, i_bad, 0
    deriv(rhs, stiff, implicit, t, y, P, D, W, f, M, K, B)
    return ib, first_nonfinite(f), 1


@njit(inline="always")
def drive(rhs, on_break, stiff, step, deriv, implicit, a, b, c, e, dense, cm, gamma, q,
          adaptive, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max, vel, pos):
    """The one step-control loop of both kinds of method: steps clipped to the next stop,
    rejection and acceptance, breaks, output rows, failures; the method's step is ``step``
    and its derivative ``deriv`` (compiled functions passed as values, inlined):
    :func:`explicit_step` and :func:`rhs_derivative` for an explicit method,
    :func:`implicit_step` and :func:`stiff_derivative` for a Rosenbrock-W method
    (``implicit`` True), so that each caller compiles its own method's step alone.

    The arguments are those of :func:`integrate` plus, for a Rosenbrock-W method
    (``implicit``, always adaptive; ``b`` its ``m``, ``c`` its ``nodes``, ``cm`` its ``c``,
    ``gamma``, ``dense`` with no columns), the model's ``stiff`` hook and ``vel``, ``pos``
    (:mod:`foldfin.integrators.implicit`, rules 1-3); ``q`` is the order of the embedded
    error estimate (unused by a fixed-step method).
    """
    rtol = tol.rtol
    atol = tol.atol
    h_min = tol.h_min
    max_steps = tol.max_steps
    n = y0.shape[0]
    s = b.shape[0]
    n_t = t_out.shape[0]
    nb = breaks.shape[0]
    n_dense = dense.shape[1]
    s_w = s if implicit else 0
    N = vel.shape[0] if implicit else 0

    Y_out, D_out, y, Dw = start_rows(n_t, y0, D)
    F = np.empty((s, n))  # F[0] = f(t, y) at the step's start; an explicit method's stages
    y_stage = np.empty(n)
    y_new = np.empty(n)
    y_err = np.zeros(n)
    f_new = np.empty(n)
    w = np.empty(s)
    U = np.empty((s_w, n))
    f_stage = np.empty(n if implicit else 0)
    r = np.empty(n if implicit else 0)
    M = np.zeros((N, N))
    K = np.zeros((N, N))
    B = np.zeros((N, N))
    A = np.zeros((N, N))
    piv = np.zeros(N, dtype=np.int64)
    rv = np.empty(N)
    work = (M, K, B, A, piv, U, f_stage, r, rv)

    fsal = False if implicit else is_fsal(a, b, c)
    if not adaptive and not h_init > 0.0:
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

    i_bad = first_nonfinite(y)
    if i_bad >= 0:
        return Integration(Y_out, D_out, n_out, STATUS_NONFINITE, t, i_bad, n_steps, n_rej,
                           n_rhs, h_init, y, Dw)
    deriv(rhs, stiff, implicit, t, y, P, Dw, W, F[0], M, K, B)
    n_rhs += 1
    i_bad = first_nonfinite(F[0])
    if i_bad >= 0:
        return Integration(Y_out, D_out, n_out, STATUS_NONFINITE, t, i_bad, n_steps, n_rej,
                           n_rhs, h_init, y, Dw)

    n_out = emit_reached(Y_out, D_out, n_out, t_out, t, y, Dw)
    ib = 0
    while ib < nb and breaks[ib] <= t:
        ib += 1

    if adaptive and not h_init > 0.0:
        first_stop = t_end
        if ib < nb and breaks[ib] < first_stop:
            first_stop = breaks[ib]
        h, ne = initial_step(rhs, t, y, F[0], P, Dw, W, q, rtol, atol, first_stop - t,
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

        i_bad, t_bad, ne = step(rhs, stiff, implicit, a, b, c, e, cm, gamma, fsal, adaptive, t,
                                h_try, t_new, y, P, Dw, W, F, y_stage, y_new, y_err, vel, pos,
                                work)
        n_rhs += ne
        if not adaptive:
            if i_bad >= 0:
                status = STATUS_NONFINITE
                t_fail = t_bad
                i_fail = i_bad
                break
        else:
            err, i_max = step_error(i_bad, y, y_new, y_err, rtol, atol)
            if err <= 1.0:
                h_next = h_try * accepted_factor(err, expo, rejected_last)
                rejected_last = False
            else:
                h = h_try * rejected_factor(err, expo)
                n_rej += 1
                rejected_last = True
                if collapsed(h, h_min, t):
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
            copy_into(f_new, F[s - 1])
            have_f_new = True
        elif hermite or (not at_break and t_new < t_end):
            deriv(rhs, stiff, implicit, t_new, y_new, P, Dw, W, f_new, M, K, B)
            n_rhs += 1
            have_f_new = True
            i_bad = first_nonfinite(f_new)
            if i_bad >= 0:
                status = STATUS_NONFINITE
                t_fail = t_new
                i_fail = i_bad
                break

        if adaptive:  # outputs strictly inside (t, t_new): the continuous extension
            n_out = emit_inside(Y_out, D_out, n_out, t_out, t, t_new, h_try, y, y_new, F,
                                 f_new, dense, w, Dw)

        copy_into(y, y_new)
        t = t_new
        i_bad = first_beyond(y, y_max)
        if i_bad >= 0:
            status = STATUS_OUT_OF_BOUNDS
            t_fail = t
            i_fail = i_bad
            break
        if at_break:
            ib, i_bad, ne = _cross_breaks(rhs, on_break, stiff, deriv, implicit, t, t_end, y, P,
                                          Dw, W, F[0], M, K, B, breaks, ib)
            n_rhs += ne
            if i_bad >= 0:
                status = STATUS_NONFINITE
                t_fail = t
                i_fail = i_bad
                break
        elif have_f_new:
            copy_into(F[0], f_new)

        n_out = emit_reached(Y_out, D_out, n_out, t_out, t, y, Dw)
        if adaptive:
            h = h_next

    return Integration(Y_out, D_out, n_out, status, t_fail, i_fail, n_steps, n_rej, n_rhs, h, y,
                       Dw)


@njit(inline="always")
def integrate(rhs, on_break, a, b, c, e, dense, adaptive, t0, t_end, y0, P, D, W, breaks,
              t_out, h_init, tol, y_max):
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
    tol : :class:`Tolerances` ``(rtol, atol, h_min, max_steps)``: the tolerances of the
        scaled norm, sc_i = atol + rtol * max(|y_i|, |y_new_i|); adaptive steps below
        max(h_min, 16 eps |t|) count as a collapse; the limit on step attempts (accepted +
        rejected).
    y_max : float64 (n,), bounds of the state: after every accepted step (before its breaks)
        the first component with ``|y_k| > y_max[k]`` ends the integration with status 4
        (``np.inf`` leaves a component unbounded). The check only stops a run; it never
        changes a step of one it does not stop.

    Returns
    -------
    :class:`Integration` ``(Y, D_out, n_out, status, t_fail, i_fail, n_steps, n_rejected,
    n_rhs, h_next, y, D)``
        ``Y`` (len(t_out), n) and ``D_out`` (len(t_out), nd): the first ``n_out`` rows are
        valid, the rest NaN. ``status``: 0 success; 1 non-finite state or derivative at
        ``t_fail`` in component ``i_fail``; 2 adaptive step fell below h_min at ``t_fail``
        (``i_fail`` = component with the largest scaled error); 3 more than ``max_steps`` step
        attempts (``t_fail`` = time reached, ``i_fail`` = -1); 4 state component ``i_fail``
        beyond ``y_max`` at the end ``t_fail`` of an accepted step (the state at
        ``t_fail`` is the returned ``y``). On success ``t_fail`` is NaN and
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
    q = 0
    if adaptive:
        q = compiled_orders(a, b, c, e)[1]
        if q == 0:
            raise ValueError("integrate: adaptive=True needs an embedded error estimate (e != 0)")
    no_slots = np.empty(0, dtype=np.int64)
    no_cm = np.empty((0, 0))
    return drive(rhs, on_break, None, explicit_step, rhs_derivative, False, a, b, c, e, dense,
                 no_cm, 0.0, q, adaptive, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol,
                 y_max, no_slots, no_slots)


@njit(inline="always")
def integrate_w(rhs, on_break, stiff, a, cm, m, e, gamma, nodes, error_order, t0, t_end, y0,
                P, D, W, breaks, t_out, h_init, tol, y_max, vel, pos):
    """Integrate y' = rhs(t, y) from t0 to t_end with the Rosenbrock-W method
    (``a``, ``cm`` = c, ``m``, ``e``, ``gamma``, ``nodes`` of a
    :class:`~foldfin.integrators.rosenbrock.Rosenbrock`; ``error_order`` its embedded order).

    The arguments and the returned :class:`Integration` are those of :func:`integrate` for an
    adaptive method (``h_init`` <= 0: the HNW I, II.4 starting step), plus ``stiff``, ``vel``
    and ``pos`` (:mod:`foldfin.integrators.implicit`, rules 1-3). ``n_rhs`` counts the
    evaluations of ``rhs`` and of ``stiff`` together. Splitting a run at break times and
    resuming from ``y``, ``D`` and ``h_next`` takes the unsplit run's steps, bitwise: after a
    break, f and M are evaluated anew either way.
    """
    no_dense = np.empty((m.shape[0], 0))
    return drive(rhs, on_break, stiff, implicit_step, stiff_derivative, True, a, m, nodes, e,
                 no_dense, cm, gamma, error_order, True, t0, t_end, y0, P, D, W, breaks, t_out,
                 h_init, tol, y_max, vel, pos)


@njit(inline="always")
def integrate_implicit(rhs, on_break, stiff, method, t0, t_end, y0, P, D, W, breaks, t_out,
                       h_init, tol, y_max, vel, pos):
    """:func:`integrate_w` of the Rosenbrock-W :class:`~foldfin.integrators.method.Method`
    ``method`` (``stiff``, ``vel``, ``pos`` as there); an explicit ``method`` is refused."""
    if not method.implicit:
        raise ValueError("method: integrate_implicit runs a Rosenbrock-W method only")
    return drive(rhs, on_break, stiff, implicit_step, stiff_derivative, True, method.a,
                 method.b, method.c, method.e, method.dense, method.cm, method.gamma,
                 method.order, True, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max,
                 vel, pos)


@njit(inline="always")
def integrate_explicit(rhs, on_break, method, t0, t_end, y0, P, D, W, breaks, t_out, h_init,
                       tol, y_max):
    """:func:`integrate` of the explicit :class:`~foldfin.integrators.method.Method`
    ``method``, for a model with no stiff part (no implicit code compiled); an implicit
    ``method`` is refused."""
    if method.implicit:
        raise ValueError("method: a Rosenbrock-W method needs the model's stiff part")
    no_slots = np.empty(0, dtype=np.int64)
    return drive(rhs, on_break, None, explicit_step, rhs_derivative, False, method.a, method.b,
                 method.c, method.e, method.dense, method.cm, method.gamma, method.order,
                 method.adaptive, t0, t_end, y0, P, D, W, breaks, t_out, h_init, tol, y_max,
                 no_slots, no_slots)
