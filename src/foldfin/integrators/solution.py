"""The Python entry point of the integrators: :func:`solve` and its :class:`Solution`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba.extending import is_jitted

from foldfin.integrators.driver import (
    STATUS_MAX_STEPS,
    STATUS_NONFINITE,
    STATUS_OUT_OF_BOUNDS,
    STATUS_STEP_COLLAPSE,
    STATUS_SUCCESS,
    STATUS_TEXT,
    Tolerances,
    integrate,
    integrate_w,
    no_break,
)
from foldfin.integrators.rosenbrock import ROSENBROCKS, Rosenbrock
from foldfin.integrators.tableau import TABLEAUS, Tableau

__all__ = ["Solution", "solve"]


# ---------------------------------------------------------------------------------------------
# Python wrapper
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Solution:
    """Result of :func:`solve`.

    ``t`` (n_t,) output times; ``y`` (n_t, n) states and ``d`` (n_t, nd) discrete states at
    those times (rows beyond the failure point are NaN); ``status`` 0 success, 1 non-finite
    value, 2 step collapse, 3 max_steps exceeded, 4 a state component beyond ``y_max``;
    ``message`` says what happened;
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
    if status == STATUS_OUT_OF_BOUNDS:
        return f"state component {i_fail} beyond its bound y_max at t = {t_fail:.10g} s"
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


def _slots(name: str, value: Any, n: int, lowest: int) -> np.ndarray:
    arr = np.asarray(value)
    if arr.ndim != 1 or arr.dtype.kind not in "iu" or (arr.size and (
            arr.min() < lowest or arr.max() >= n)):
        raise ValueError(f"{name}: expected a 1-D array of integer state slots in "
                         f"[{lowest}, {n}), got {value!r}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _stiff_part(tab: Rosenbrock, stiff, vel, pos, n: int):
    """The problem's stiff part for a Rosenbrock-W method, checked: (stiff, vel, pos)."""
    if stiff is None:
        raise ValueError(f"stiff: method {tab.name!r} is linearly implicit and needs the "
                         f"problem's stiff part (a jitted stiff(t, y, P, D, W, out, M, K, B) "
                         f"and its slots vel, pos), got stiff=None")
    if not is_jitted(stiff):
        raise ValueError(f"stiff: must be a numba @njit function "
                         f"stiff(t, y, P, D, W, out, M, K, B), got {stiff!r}")
    if vel is None or pos is None:
        raise ValueError(f"vel, pos: method {tab.name!r} needs the state slots of the stiff "
                         f"part's velocities and positions, got vel={vel!r}, pos={pos!r}")
    vela = _slots("vel", vel, n, 0)
    posa = _slots("pos", pos, n, -1)
    if vela.size == 0 or posa.shape != vela.shape:
        raise ValueError(f"pos: expected {vela.size} slots (one per entry of vel, which has "
                         f"at least one), got {pos!r}")
    return stiff, vela, posa


def solve(rhs, t_span, y0, *, method: str | Tableau | Rosenbrock = "dopri5", t_out=None,
          P=None, D=None, W=None, breaks=None, on_break=None, rtol: float = 1e-6,
          atol: float = 1e-8, h: float | None = None, h_min: float = 1e-12,
          max_steps: int = 10_000_000, y_max=None, stiff=None, vel=None, pos=None
          ) -> Solution:
    """Integrate ``y' = rhs(t, y, P, D)`` over ``t_span`` with a compiled Runge-Kutta method,
    or with the Rosenbrock-W method where the problem gives its stiff part.

    Parameters
    ----------
    rhs : numba-jitted ``rhs(t, y, P, D, W, out)``.
    t_span : (t0, t_end) with t_end > t0.
    y0 : initial state, finite.
    method : "dopri5" (adaptive), "rk4" (fixed step ``h``), a :class:`Tableau`, or
        "ros34pw2" / a :class:`~foldfin.integrators.rosenbrock.Rosenbrock` (adaptive,
        linearly implicit: needs ``stiff``, ``vel`` and ``pos``).
    t_out : sorted output times in [t0, t_end]; default ``[t0, t_end]``.
    P : float parameter vector (default empty). D : initial discrete state (default empty).
    W : scratch memory handed to every ``rhs`` call (default an empty float64 array).
    breaks : sorted break times in (t0, t_end]; ``on_break`` (jitted, default
        :func:`no_break`) is called at each.
    rtol, atol : tolerances (atol > 0, rtol >= 0). h : step of a fixed-step method
        (required), initial step of an adaptive one (default: HNW II.4 heuristic).
    h_min : smallest admissible adaptive step. max_steps : limit on step attempts.
    y_max : bounds (n,) of ``|y|`` (> 0, ``inf`` allowed; default none): a component beyond
        its bound after an accepted step ends the integration with status 4.
    stiff, vel, pos : the stiff part of ``M(q) v' = f`` for a Rosenbrock-W method (jitted
        ``stiff(t, y, P, D, W, out, M, K, B)`` and the integer slots of its velocities and of
        the positions they are the rates of, -1 for none; the rules of
        :mod:`foldfin.integrators.implicit`); an explicit method ignores them.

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
    if isinstance(method, (Tableau, Rosenbrock)):
        tab = method
    elif isinstance(method, str) and method.lower() in TABLEAUS:
        tab = TABLEAUS[method.lower()]
    elif isinstance(method, str) and method.lower() in ROSENBROCKS:
        tab = ROSENBROCKS[method.lower()]
    else:
        raise ValueError(f"method: unknown method {method!r}; choose one of "
                         f"{', '.join([*TABLEAUS, *ROSENBROCKS])} or pass a Tableau or a "
                         f"Rosenbrock")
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
    if y_max is None:
        y_maxa = np.full(y0a.size, np.inf)
    else:
        y_maxa = _vector("y_max", y_max, finite=False)
        if y_maxa.shape != y0a.shape or not np.all(y_maxa > 0):
            raise ValueError(f"y_max: expected {y0a.size} bounds > 0, got {y_max!r}")
    implicit = isinstance(tab, Rosenbrock)
    if implicit:
        stiff, vela, posa = _stiff_part(tab, stiff, vel, pos, y0a.size)
    if implicit or tab.adaptive:
        h_init = 0.0 if h is None else _positive("h", h)
    else:
        if h is None:
            raise ValueError(f"h: method {tab.name!r} is fixed-step and needs a step h > 0, "
                             f"got None")
        h_init = _positive("h", h)

    tol = Tolerances(rtol, atol, h_min, int(max_steps))
    if implicit:
        out = integrate_w(rhs, on_break, stiff, tab.a, tab.c, tab.m, tab.e, float(tab.gamma),
                          tab.nodes, int(tab.error_order), t0, t_end, y0a, Pa, Da, Wa,
                          breaksa, t_outa, h_init, tol, y_maxa, vela, posa)
    else:
        out = integrate(rhs, on_break, tab.a, tab.b, tab.c, tab.e, tab.dense,
                        bool(tab.adaptive), t0, t_end, y0a, Pa, Da, Wa, breaksa, t_outa,
                        h_init, tol, y_maxa)
    status = int(out.status)
    return Solution(t=t_outa, y=out.Y, d=out.D_out, status=status,
                    message=_message(status, float(out.t_fail), int(out.i_fail), h_min,
                                     int(max_steps)),
                    t_fail=float(out.t_fail), i_fail=int(out.i_fail), n_steps=int(out.n_steps),
                    n_rejected=int(out.n_rejected), n_rhs=int(out.n_rhs),
                    h_next=float(out.h_next))

