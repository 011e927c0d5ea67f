"""Tests of foldfin.integrators.driver: tableaus, convergence orders, error control, dense output,
breaks, failure reporting, agreement with scipy and the numba caching pattern.

Compile budget: every test that integrates goes through the one (rhs, on_break) pair
``(zoo, record_break)`` of ``tests/support/zoo.py`` (:func:`solve_zoo`), so the file compiles the
driver once (5-10 s of CPU), plus one fresh-process compile in the caching test, whose cached
model (``integrate_explicit`` on the same pair) this process then loads and runs against
``solve``.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
import textwrap

import numpy as np
import pytest
from numba_compiles import run_counting
from scipy.integrate import solve_ivp
from zoo import BLOWUP, NAN_AFTER, OSC, PIECEWISE, RICCATI, VDP, record_break, zoo

from foldfin.integrators import (
    DOPRI5,
    RK4,
    STATUS_TEXT,
    TABLEAUS,
    Integration,
    Solution,
    Tableau,
    Tolerances,
    integrate,
    method_of,
    no_break,
    order_of,
    rk_step,
    solve,
)
from foldfin.integrators.driver import STATUS_OUT_OF_BOUNDS


# ------------------------------------------------------------------------------------------
# Test problems, selected by P[0] so that one compiled specialisation serves them all (zoo).
# ------------------------------------------------------------------------------------------
def solve_zoo(t_span, y0, **kwargs):
    """``solve`` of ``zoo`` with ``record_break``: the file's one compiled driver."""
    return solve(zoo, t_span, y0, on_break=record_break, **kwargs)


FIXED_DOPRI5 = dataclasses.replace(DOPRI5, name="dopri5-fixed", adaptive=False)
HERMITE_DOPRI5 = dataclasses.replace(DOPRI5, name="dopri5-hermite", dense=np.zeros((7, 0)))


def _slopes(hs, errs):
    hs, errs = np.asarray(hs), np.asarray(errs)
    return np.log(errs[:-1] / errs[1:]) / np.log(hs[:-1] / hs[1:])


# ------------------------------------------------------------------------------------------
# Tableaus
# ------------------------------------------------------------------------------------------
def test_tableaus_are_consistent_data():
    assert TABLEAUS == {"rk4": RK4, "dopri5": DOPRI5}
    assert (RK4.stages, RK4.order, RK4.error_order, RK4.fsal, RK4.adaptive) == (4, 4, 0, False,
                                                                                False)
    assert RK4.dense.shape == (4, 0) and not RK4.e.any()
    assert (DOPRI5.stages, DOPRI5.order, DOPRI5.error_order, DOPRI5.fsal, DOPRI5.adaptive) == (
        7, 5, 4, True, True)
    assert DOPRI5.dense.shape == (7, 4)
    # order conditions of all 17 trees of order <= 5, recomputed from the data
    assert order_of(RK4.a, RK4.b, RK4.c, RK4.e) == (4, 0)
    assert order_of(DOPRI5.a, DOPRI5.b, DOPRI5.c, DOPRI5.e) == (5, 4)
    # e = b - b_hat with the published embedded weights (Dormand & Prince 1980); the rationals
    # are rounded once each, so agreement is to a few ulp (1e-16)
    b_hat = np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100,
                      1 / 40])
    np.testing.assert_allclose(DOPRI5.b - DOPRI5.e, b_hat, rtol=0, atol=1e-16)
    # continuous extension: theta = 1 reproduces b, and the quartic is 4th order (its
    # theta-dependent weights satisfy the conditions b(theta) . c^(k-1) = theta^k / k, k <= 4)
    for theta in (0.3, 0.7):
        w = (DOPRI5.dense * theta ** np.arange(1, 5)).sum(axis=1)
        for k in range(1, 5):
            assert abs(w @ DOPRI5.c ** (k - 1) - theta ** k / k) < 1e-14
    # arrays are frozen
    with pytest.raises(ValueError):
        DOPRI5.a[1, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        DOPRI5.order = 3  # type: ignore[misc]


def test_tableau_validation_catches_transcription_errors():
    a = DOPRI5.a.copy()
    a[3, 1] *= 1.0 + 1e-6  # one coefficient slightly wrong: row sum and order conditions break
    with pytest.raises(ValueError, match="row sums"):
        dataclasses.replace(DOPRI5, a=a)
    b = RK4.b.copy()
    b[1], b[2] = 0.25, 5 / 12  # sum still 1 and b.c = 1/2, but the order drops to 2
    with pytest.raises(ValueError, match="order=4 but the order conditions give 2"):
        dataclasses.replace(RK4, b=b)
    with pytest.raises(ValueError, match="error_order"):
        dataclasses.replace(DOPRI5, error_order=5)
    with pytest.raises(ValueError, match="fsal"):
        dataclasses.replace(DOPRI5, fsal=False)
    with pytest.raises(ValueError, match="adaptive=True needs an embedded pair"):
        dataclasses.replace(RK4, adaptive=True)
    with pytest.raises(ValueError, match="strictly lower triangular"):
        dataclasses.replace(RK4, a=RK4.a + np.eye(4))


# ------------------------------------------------------------------------------------------
# Convergence orders
# ------------------------------------------------------------------------------------------
def test_rk4_fixed_step_converges_with_order_4():
    # y' = -2 t y^2 on [0, 2]; the output grid (spacing 0.2) is a multiple of every h, so the
    # outputs are plain step ends. Errors are 2e-8 .. 1e-10, far above round-off (~1e-15).
    t_out = np.linspace(0.0, 2.0, 11)
    exact = 1.0 / (1.0 + t_out ** 2)
    hs = [0.04, 0.02, 0.01]
    errs = []
    for h in hs:
        sol = solve_zoo((0.0, 2.0), [1.0, 0.0], method="rk4", h=h, t_out=t_out, P=[RICCATI])
        assert sol.status == 0
        assert sol.n_steps == round(2.0 / h) and sol.n_rejected == 0
        # no FSAL: 4 evaluations per step (the step that ends at t_end skips f(t_end))
        assert sol.n_rhs == 4 * sol.n_steps
        errs.append(np.abs(sol.y[:, 0] - exact).max())
    slopes = _slopes(hs, errs)
    # measured 4.01, 4.005; [3.8, 4.2] leaves room for the O(h^5) remainder only
    assert np.all((slopes >= 3.8) & (slopes <= 4.2)), (errs, slopes)


def test_dopri5_fixed_step_converges_with_order_5():
    # oscillator over 10 periods, h = 2 pi / N so the outputs (every period) are step ends;
    # errors 6e-6 .. 5e-9, far above round-off. A 4th-order propagation (b_hat instead of b)
    # would give slope 4 and fail.
    w_end = 20.0 * np.pi
    t_out = np.linspace(0.0, w_end, 11)
    hs = [2.0 * np.pi / n for n in (31, 63, 126)]
    errs = []
    for h in hs:
        sol = solve_zoo((0.0, w_end), [1.0, 0.0], method=FIXED_DOPRI5, h=h, t_out=t_out,
                        P=[OSC, 1.0])
        assert sol.status == 0 and sol.n_rejected == 0
        errs.append(np.abs(sol.y[:, 0] - np.cos(t_out)).max())
    slopes = _slopes(hs, errs)
    # measured 5.06, 4.99 (h ~ 0.2, 0.1, 0.05)
    assert np.all((slopes >= 4.8) & (slopes <= 5.3)), (errs, slopes)


def test_dopri5_embedded_error_estimate_scales_like_h5():
    # one step of y' = -2 t y^2 from t = 0.3 on the exact solution: the estimate
    # h * sum(e_j k_j) is the local error of the 4th-order embedded method, O(h^5)
    P, D, W = np.array([RICCATI]), np.zeros(0), np.zeros(0)
    t = 0.3
    y = np.array([1.0 / (1.0 + t * t), 0.0])
    K = np.zeros((7, 2))
    zoo(t, y, P, D, W, K[0])
    y_stage, y_new, y_err = np.zeros(2), np.zeros(2), np.zeros(2)
    hs = [0.1, 0.05, 0.025]
    ests, local = [], []
    tab = DOPRI5
    for h in hs:
        i_bad, t_bad, n_ev = rk_step(zoo, tab.a, tab.b, tab.c, tab.e, True, True, t, h, t + h, y,
                                     P, D, W, K, y_stage, y_new, y_err)
        assert i_bad == -1 and t_bad == t + h and n_ev == 6
        ests.append(abs(y_err[0]))
        local.append(abs(y_new[0] - 1.0 / (1.0 + (t + h) ** 2)))
    slopes = _slopes(hs, ests)
    # measured 5.13, 5.06: pre-asymptotic drift from 5 is < 0.2
    assert np.all((slopes >= 4.8) & (slopes <= 5.2)), (ests, slopes)
    # local extrapolation: the propagated 5th-order value is more accurate than the estimate
    # says (its local error is O(h^6)), by more than 10x at these h (measured 40x .. 150x)
    assert all(lo < 0.1 * es for lo, es in zip(local, ests, strict=True))


# ------------------------------------------------------------------------------------------
# Adaptive control and dense output
# ------------------------------------------------------------------------------------------
def test_dopri5_adaptive_error_is_proportional_to_tolerance():
    t_end = 20.0 * np.pi  # 10 periods
    t_out = np.linspace(0.0, t_end, 201)
    errs = {}
    for rtol in (1e-6, 1e-8, 1e-10):
        sol = solve_zoo((0.0, t_end), [1.0, 0.0], t_out=t_out, P=[OSC, 1.0], rtol=rtol,
                        atol=rtol)
        assert sol.status == 0 and sol.success
        # FSAL: f(t0), one heuristic probe, then 6 new stages per attempted step
        assert sol.n_rhs == 2 + 6 * (sol.n_steps + sol.n_rejected)
        errs[rtol] = max(np.abs(sol.y[:, 0] - np.cos(t_out)).max(),
                         np.abs(sol.y[:, 1] + np.sin(t_out)).max())
    # error per unit rtol is ~26 for each tolerance (measured 2.7e-5, 2.6e-7, 2.6e-9): a 100x
    # tighter rtol must buy at least 20x (the brief's "roughly proportional")
    assert errs[1e-6] / errs[1e-8] >= 20.0
    assert errs[1e-8] / errs[1e-10] >= 20.0
    assert errs[1e-10] < 1e-8


def test_dense_output_between_steps():
    t_end = 10.0
    t_out = np.linspace(0.0, t_end, 1000)
    kw = {"P": [OSC, 1.0], "rtol": 1e-8, "atol": 1e-10}
    sol = solve_zoo((0.0, t_end), [1.0, 0.0], t_out=t_out, **kw)
    ends = solve_zoo((0.0, t_end), [1.0, 0.0], t_out=[t_end], **kw)
    assert sol.status == 0
    # outputs do not clip the adaptive steps: same step sequence with 1000 outputs or one
    assert (sol.n_steps, sol.n_rejected) == (ends.n_steps, ends.n_rejected)
    assert sol.n_steps < 200  # so nearly all 1000 outputs lie strictly inside steps
    np.testing.assert_array_equal(sol.y[-1], ends.y[-1])
    err = np.abs(sol.y[:, 0] - np.cos(t_out)).max()
    # the quartic extension adds an O(h^5) interpolation error to the O(rtol) global error:
    # measured 1.2e-8 (global error at t_end alone: 1.1e-8). 5 * rtol fails for cubic Hermite
    # (1.8e-7) and by orders of magnitude for linear interpolation (h^2/8 ~ 1e-3)
    assert err < 5.0 * 1e-8
    # the Hermite fallback (adaptive tableau without dense coefficients) is 3rd order between
    # steps: error <= h^4/384 max|y''''| ~ (10/126)^4/384 = 1e-7 plus the global error
    herm = solve_zoo((0.0, t_end), [1.0, 0.0], t_out=t_out, method=HERMITE_DOPRI5, **kw)
    assert herm.n_steps == sol.n_steps
    err_h = np.abs(herm.y[:, 0] - np.cos(t_out)).max()
    assert 5e-8 < err_h < 1e-6


def test_agrees_with_scipy_dop853_on_van_der_pol():
    t_out = np.linspace(0.0, 20.0, 41)
    ref = solve_ivp(lambda t, y: [y[1], (1.0 - y[0] ** 2) * y[1] - y[0]], (0.0, 20.0),
                    [2.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_out)
    assert ref.success
    sol = solve_zoo((0.0, 20.0), [2.0, 0.0], t_out=t_out, P=[VDP, 1.0], rtol=1e-9, atol=1e-9)
    assert sol.status == 0
    # global error ~ rtol times the phase-error growth along the limit cycle over ~3 periods;
    # measured 2.4e-8, bound 1e-6 as specified
    assert np.abs(sol.y - ref.y.T).max() < 1e-6


# ------------------------------------------------------------------------------------------
# Breaks
# ------------------------------------------------------------------------------------------
def _piecewise_exact(t, breaks, y1_0):
    """y0(t) for y0' = y1 + D0 + cos t with y1 += 1 and D0 += 1 at every break (y0(0) = 0)."""
    out = np.sin(t)
    edges = np.concatenate(([0.0], breaks))
    for k in range(len(edges)):
        lo = edges[k]
        hi = edges[k + 1] if k + 1 < len(edges) else np.inf
        out = out + (y1_0 + 2.0 * k) * np.clip(t - lo, 0.0, hi - lo)
    return out


@pytest.mark.parametrize("method,h,tol", [
    # adaptive: global error ~ rtol = 1e-10 times O(1) (cos term), bound 1e-8
    ("dopri5", None, 1e-8),
    # fixed h = 0.013 (not aligned with the breaks): RK4 error ~ h^4 |cos^(4)| * T / 180 ~ 3e-10
    ("rk4", 0.013, 1e-8),
])
def test_breaks_are_hit_exactly_and_applied(method, h, tol):
    breaks = np.array([0.3, 0.7, 0.7, 1.5, 2.0])  # a double event at 0.7, one at t_end
    t_end = 2.0
    P = np.concatenate(([PIECEWISE, len(breaks)], breaks))
    D0 = np.zeros(1 + len(breaks))
    t_out = np.unique(np.concatenate((np.linspace(0.0, t_end, 41), breaks)))
    y1_0 = 0.5
    sol = solve_zoo((0.0, t_end), [0.0, y1_0], method=method, h=h, t_out=t_out, P=P, D=D0,
                    breaks=breaks, rtol=1e-10, atol=1e-10)
    # any stage evaluated past a not-yet-applied break returns NaN, so status 0 also proves
    # that no step crossed a break
    assert sol.status == 0, sol.message
    d_end = sol.d[-1]
    assert d_end[0] == len(breaks)
    # called at exactly the break times (bitwise), once per entry
    np.testing.assert_array_equal(d_end[1:], breaks)
    # the state at a break time is the post-break state, D as in force from that time on
    n_before = np.searchsorted(breaks, t_out, side="right")
    np.testing.assert_array_equal(sol.d[:, 0], n_before)
    np.testing.assert_allclose(sol.y[:, 1], y1_0 + n_before, rtol=0, atol=0)
    np.testing.assert_allclose(sol.y[:, 0], _piecewise_exact(t_out, breaks[:-1], y1_0),
                               rtol=0, atol=tol)
    # the caller's D is not modified
    assert not D0.any()


@pytest.mark.parametrize("method,h", [("dopri5", None), ("rk4", 0.013)])
def test_a_run_split_at_a_break_takes_the_same_steps(method, h):
    """Resuming from a break with the returned state, D and h_next, and the step attempts
    left, reproduces the unsplit run bitwise (outputs, final state, statistics)."""
    breaks = np.array([0.3, 0.7, 0.7, 1.5, 2.0])
    t_end, t_split = 2.0, 1.5
    P = np.concatenate(([PIECEWISE, len(breaks)], breaks))
    t_out = np.linspace(0.0, t_end, 41)
    args = {"method": method, "P": P, "rtol": 1e-8, "atol": 1e-10}
    whole = solve_zoo((0.0, t_end), [0.0, 0.5], h=h, t_out=t_out, D=np.zeros(6),
                      breaks=breaks, **args)
    first = solve_zoo((0.0, t_split), [0.0, 0.5], h=h, t_out=t_out[t_out <= t_split],
                      D=np.zeros(6), breaks=breaks[breaks <= t_split], max_steps=10_000, **args)
    assert first.t[-1] == t_split
    second = solve_zoo((t_split, t_end), first.y[-1], h=first.h_next,
                       t_out=t_out[t_out >= t_split], D=first.d[-1],
                       breaks=breaks[breaks > t_split],
                       max_steps=10_000 - first.n_steps - first.n_rejected, **args)
    assert whole.status == first.status == second.status == 0
    split_y = np.concatenate((first.y, second.y[1:]))
    split_d = np.concatenate((first.d, second.d[1:]))
    assert split_y.tobytes() == whole.y.tobytes() and split_d.tobytes() == whole.d.tobytes()
    for stat in ("n_steps", "n_rejected", "n_rhs"):
        assert getattr(first, stat) + getattr(second, stat) == getattr(whole, stat), stat
    assert second.h_next == whole.h_next


# ------------------------------------------------------------------------------------------
# Failures
# ------------------------------------------------------------------------------------------
def _assert_rows_finite_then_nan(y):
    finite = np.all(np.isfinite(y), axis=1)
    nan = np.all(np.isnan(y), axis=1)
    assert np.all(finite | nan), "a row mixes finite and NaN values"
    n_valid = int(finite.sum())
    assert np.all(finite[:n_valid]) and np.all(nan[n_valid:])
    return n_valid


@pytest.mark.parametrize("method,h,t_tol,n_valid_expected", [
    # adaptive: a non-finite stage is a rejection; the step shrinks onto t = 0.5 until it is
    # below h_min = 1e-12, so t_fail is within a few h_min of 0.5 (measured 9.5e-13); t = 0.5
    # itself is never reached, so the outputs t = 0 .. 0.4 are valid
    ("dopri5", None, 1e-10, 5),
    # fixed step 0.03 clipped to the outputs: lands on t = 0.5, then stops at the first stage
    # past it (t = 0.515), at most one step later
    ("rk4", 0.03, 0.03, 6),
])
def test_nan_in_rhs_reports_status_1(method, h, t_tol, n_valid_expected):
    t_out = np.linspace(0.0, 1.0, 11)
    sol = solve_zoo((0.0, 1.0), [1.0, 0.0], method=method, h=h, t_out=t_out,
                    P=[NAN_AFTER, 0.5, 1.0])
    assert sol.status == 1
    assert sol.i_fail == 1
    assert 0.5 < sol.t_fail <= 0.5 + t_tol
    assert "non-finite value in state component 1 at t = 0.5" in sol.message
    n_valid = _assert_rows_finite_then_nan(sol.y)
    assert n_valid == n_valid_expected
    np.testing.assert_allclose(sol.y[:n_valid, 0], np.cos(t_out[:n_valid]), atol=1e-5)


@pytest.mark.parametrize("rtol", [1e-3, 1e-6, 1e-10])
def test_blow_up_reports_failure_not_nan(rtol):
    t_out = np.linspace(0.0, 2.0, 21)
    sol = solve_zoo((0.0, 2.0), [1.0, 0.0], t_out=t_out, P=[BLOWUP], rtol=rtol, atol=rtol)
    # measured: status 2 (rtol 1e-3, 1e-6; step collapse within 6e-5 of t = 1), status 1
    # (rtol 1e-10; overflow to inf at t = 1 - 3e-11)
    assert sol.status in (1, 2), sol.message
    assert abs(sol.t_fail - 1.0) < 1e-3
    n_valid = _assert_rows_finite_then_nan(sol.y)
    assert 10 <= n_valid <= 11
    before = t_out[:n_valid] < 0.95
    np.testing.assert_allclose(sol.y[:n_valid][before, 0], 1.0 / (1.0 - t_out[:n_valid][before]),
                               rtol=100 * rtol)
    if sol.status == 2:
        assert "step size fell below h_min" in sol.message and sol.i_fail == 0


def test_max_steps_reports_status_3():
    sol = solve_zoo((0.0, 20.0 * np.pi), [1.0, 0.0], P=[OSC, 1.0], max_steps=50)
    assert sol.status == 3
    assert sol.n_steps + sol.n_rejected == 50
    # t_fail is where the 50 attempts got to: integrating to it without a cap retraces the
    # same steps (the controller sees the same errors) and lands there in 50 attempts, with
    # the oscillator's exact state to DOPRI5's global error at rtol 1e-6 over < 2 periods
    # (measured 1.2e-7; 1e-5 leaves a factor 80)
    assert 0.0 < sol.t_fail < 20.0 * np.pi
    again = solve_zoo((0.0, sol.t_fail), [1.0, 0.0], P=[OSC, 1.0])
    assert again.status == 0 and again.n_steps + again.n_rejected == 50
    np.testing.assert_allclose(again.y[-1], [np.cos(sol.t_fail), -np.sin(sol.t_fail)],
                               atol=1e-5)
    assert sol.i_fail == -1
    assert "max_steps = 50" in sol.message
    np.testing.assert_array_equal(sol.y[0], [1.0, 0.0])
    assert np.all(np.isnan(sol.y[1]))


def test_the_driver_reports_a_state_beyond_its_bound():
    # y0 = 1 / (1 - t) passes its bound 100 at t = 0.99; t_fail is the end of the step
    # that crossed it, within the adaptive step there (5 % is far wider than that step)
    sol = solve_zoo((0.0, 2.0), [1.0, 0.0], P=[BLOWUP], y_max=[100.0, 1.0])
    assert sol.status == STATUS_OUT_OF_BOUNDS == 4
    assert STATUS_TEXT[4] == "state out of bounds"
    assert sol.t_fail == pytest.approx(0.99, rel=0.05)
    assert "state component 0 beyond its bound" in sol.message
    free = solve_zoo((0.0, 0.5), [1.0, 0.0], P=[BLOWUP])
    assert free.success
    with pytest.raises(ValueError, match="y_max"):
        solve_zoo((0.0, 0.5), [1.0, 0.0], P=[BLOWUP], y_max=[-1.0, 1.0])


def test_driver_returns_partial_output_on_failure():
    # the raw driver, as the model calls it: n_out rows valid, the rest NaN
    tab = DOPRI5
    t_out = np.linspace(0.0, 1.0, 11)
    out = integrate(
        zoo, record_break, tab.a, tab.b, tab.c, tab.e, tab.dense, True, 0.0, 1.0,
        np.array([1.0, 0.0]), np.array([NAN_AFTER, 0.5, 0.0]), np.zeros(0), np.zeros(0),
        np.zeros(0), t_out, 0.0, Tolerances(rtol=1e-6, atol=1e-8, h_min=1e-12, max_steps=100_000),
        np.full(2, np.inf))
    assert isinstance(out, Integration)
    assert (out.status, out.i_fail, out.n_out) == (1, 0, 5)
    assert out.Y.shape == (11, 2) and out.D_out.shape == (11, 0)
    assert np.all(np.isfinite(out.Y[:out.n_out])) and np.all(np.isnan(out.Y[out.n_out:]))
    assert out.n_steps > 0 and out.n_rejected > 0 and out.n_rhs > 6 * out.n_steps


# ------------------------------------------------------------------------------------------
# Wrapper validation
# ------------------------------------------------------------------------------------------
def _plain_rhs(t, y, P, D, W, out):
    out[0] = 0.0


@pytest.mark.parametrize("kwargs,match", [
    ({"y0": [1.0, np.nan]}, r"y0: non-finite value nan at index 1"),
    ({"t_span": (1.0, 1.0)}, r"t_span: t_end must be > t0"),
    ({"t_span": (0.0, np.inf)}, r"t_span: must be finite"),
    ({"method": "rk4"}, r"h: method 'rk4' is fixed-step and needs a step h > 0"),
    ({"method": "rk4", "h": 0.0}, r"h: must be finite and > 0, got 0.0"),
    ({"method": "rk4", "h": -0.1}, r"h: must be finite and > 0, got -0.1"),
    ({"method": "euler"}, r"method: unknown method 'euler'"),
    ({"t_out": [0.0, 0.5, 0.2]}, r"t_out: must be sorted, but t_out\[1\] = 0.5 > t_out\[2\]"),
    ({"t_out": [0.0, 1.5]}, r"t_out: t_out\[1\] = 1.5 is outside \[0.0, 1.0\]"),
    ({"breaks": [0.6, 0.4]}, r"breaks: must be sorted"),
    ({"breaks": [0.0, 0.5]}, r"breaks: breaks\[0\] = 0.0 is outside \(0.0, 1.0\]"),
    ({"rtol": -1.0}, r"rtol: must be finite and >= 0, got -1.0"),
    ({"atol": 0.0}, r"atol: must be finite and > 0, got 0.0"),
    ({"max_steps": 0}, r"max_steps: must be an integer >= 1, got 0"),
    ({"rhs": _plain_rhs}, r"rhs: must be a numba @njit function"),
    ({"on_break": _plain_rhs}, r"on_break: must be a numba @njit function"),
])
def test_solve_validates_arguments(kwargs, match):
    args = {"rhs": zoo, "t_span": (0.0, 1.0), "y0": [1.0, 0.0]}
    for key in ("rhs", "t_span", "y0"):
        if key in kwargs:
            args[key] = kwargs.pop(key)
    with pytest.raises(ValueError, match=match):
        solve(args["rhs"], args["t_span"], args["y0"], P=[OSC, 1.0], **kwargs)


def test_solution_fields_and_defaults():
    sol = solve_zoo((0.0, 1.0), [1.0, 0.0], P=[OSC, 1.0], h=0.01)  # h: initial step
    assert isinstance(sol, Solution)
    assert [f.name for f in dataclasses.fields(sol)] == [
        "t", "y", "d", "status", "message", "t_fail", "i_fail", "n_steps", "n_rejected",
        "n_rhs", "h_next"]
    np.testing.assert_array_equal(sol.t, [0.0, 1.0])  # default outputs: both ends
    assert sol.y.shape == (2, 2) and sol.d.shape == (2, 0)
    assert sol.message == "integration successful" and np.isnan(sol.t_fail)
    assert sol.i_fail == -1
    np.testing.assert_allclose(sol.y[1], [np.cos(1.0), -np.sin(1.0)], atol=1e-6)
    assert isinstance(RK4, Tableau)
    # solve's default on_break, integrated by test_rosenbrock's solve tests: callable, does nothing
    no_break(0.0, np.zeros(1), np.zeros(0), np.zeros(0))


def test_scratch_memory_reaches_every_rhs_call():
    W = np.zeros(1)
    sol = solve_zoo((0.0, 1.0), [1.0, 0.0], P=[OSC, 1.0], W=W)
    assert sol.success and W[0] == sol.n_rhs > 0


# ------------------------------------------------------------------------------------------
# Numba caching of the model pattern
# ------------------------------------------------------------------------------------------
_MODEL = '''
import numpy as np
from numba import njit
from zoo import record_break, zoo
from foldfin.integrators import integrate_explicit

@njit(cache=True)
def run_model(method, t_end, y0, P, D, W, breaks, t_out, tol):
    return integrate_explicit(zoo, record_break, method, 0.0, t_end, y0, P, D, W, breaks, t_out,
                              0.0, tol, np.full(y0.shape[0], np.inf))
'''

_DRIVER = '''
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from numba_compiles import count_compilations
compiled = count_compilations()
import fishmodel
from foldfin.integrators import DOPRI5, Integration, Tolerances, method_of
r = fishmodel.run_model(method_of(DOPRI5), 2.0, np.array([1.0, 0.0]), np.array([0.0, 2.0]),
                        np.zeros(2), np.zeros(0), np.array([1.0]), np.linspace(0.0, 2.0, 5),
                        Tolerances(1e-8, 1e-10, 1e-12, 100000))
st = fishmodel.run_model.stats
assert isinstance(r, Integration)
print(json.dumps({"hits": sum(st.cache_hits.values()), "misses": sum(st.cache_misses.values()),
                  "compiled": len(compiled),
                  "status": int(r.status), "y": r.Y[-1].tolist(), "d": r.D_out[-1].tolist()}))
'''


@pytest.fixture(scope="module")
def model_pattern(tmp_path_factory):
    """The model's pattern (a cached jitted caller that passes module-level jitted rhs and
    on_break to ``integrate_explicit`` with a Method value, as ``foldfin.simulation`` does), run
    by :data:`_DRIVER` in two new processes, the first on an empty cache; then imported here,
    where it loads from the cache the first process wrote: ``(first, second, module)``."""
    folder = tmp_path_factory.mktemp("model")
    (folder / "fishmodel.py").write_text(textwrap.dedent(_MODEL))
    script = textwrap.dedent(_DRIVER)
    first, second = run_counting(script, str(folder)), run_counting(script, str(folder))
    spec = importlib.util.spec_from_file_location("fishmodel", folder / "fishmodel.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["fishmodel"] = module  # numba's cache names the module it loads into
    spec.loader.exec_module(module)
    yield first, second, module
    del sys.modules["fishmodel"]


def test_model_pattern_is_cached(model_pattern):
    """The model's pattern compiles once and is loaded from the on-disk cache by a new
    process. Its cost (~9 s of CPU) is the first process's compilation of the inlined driver,
    the thing checked, at numba's default optimisation level (with NUMBA_OPT=0 numba refuses
    to cache the caller); this process then loads it (the next test runs it)."""
    first, second, _ = model_pattern
    assert (first["hits"], first["misses"]) == (0, 1) and first["compiled"] >= 1
    # the second process loads the model from the cache and compiles nothing at all
    assert (second["hits"], second["misses"], second["compiled"]) == (1, 0, 0)
    assert first["status"] == second["status"] == 0
    # one break at t = 1, recorded in D = (count, time)
    assert first["y"] == second["y"] and first["d"] == second["d"] == [1.0, 1.0]
    # y0'' = -4 y0, y0 = cos 2t, and the break adds 1 to y0' at t = 1: then
    # y0 = cos 2 cos 2(t-1) + (1/2 - sin 2) sin 2(t-1), at t = 2 cos 4 + sin(2) / 2; rtol 1e-8
    # over one period of the oscillator leaves a global error far below 1e-6
    exact = np.cos(4.0) + 0.5 * np.sin(2.0)
    assert abs(first["y"][0] - exact) < 1e-6


def test_the_method_value_runs_as_integrate_does(model_pattern):
    # DOPRI5 as a Method value through the model's entry point (integrate_explicit), bitwise
    # what solve's integrate gives on the same problem, break and scratch memory included
    _, _, model = model_pattern
    y0, P, t_out = np.array([1.0, 0.0]), np.array([OSC, 2.0]), np.linspace(0.0, 2.0, 5)
    D, breaks = np.zeros(2), np.array([1.0])
    got = model.run_model(method_of(DOPRI5), 2.0, y0, P, D, np.zeros(0), breaks, t_out,
                          Tolerances(1e-8, 1e-10, 1e-12, 100000))
    want = solve_zoo((0.0, 2.0), y0, P=P, D=D, breaks=breaks, t_out=t_out, rtol=1e-8,
                     atol=1e-10, h_min=1e-12, max_steps=100000)
    assert got.status == want.status == 0
    assert np.array_equal(got.Y, want.y) and np.array_equal(got.D_out, want.d)
    assert (got.n_steps, got.n_rejected, got.n_rhs, got.h_next) == (
        want.n_steps, want.n_rejected, want.n_rhs, want.h_next)
    assert np.array_equal(D, np.zeros(2))  # the caller's discrete state is not modified


def _hnw_starting_step(f, y0, rtol, atol, q, t0=0.0):
    """The starting step of Hairer, Norsett & Wanner I, Sec. II.4, written from the book:
    a probe h0 = 0.01 d0 / d1 (1e-6 if either is tiny), then h1 = (0.01 / max(d1, d2))^(1/(q+1))
    from the second derivative estimate d2; the step is min(100 h0, h1)."""
    y0 = np.asarray(y0, float)
    f0 = f(t0, y0)
    sc = atol + rtol * np.abs(y0)
    d0, d1 = np.sqrt(np.mean((y0 / sc) ** 2)), np.sqrt(np.mean((f0 / sc) ** 2))
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    d2 = np.sqrt(np.mean(((f(t0 + h0, y0 + h0 * f0) - f0) / sc) ** 2)) / h0
    dmax = max(d1, d2)
    h1 = max(1e-6, h0 * 1e-3) if dmax <= 1e-15 else (0.01 / dmax) ** (1.0 / (q + 1))
    return min(100.0 * h0, h1)


@pytest.mark.parametrize("rtol,atol", [(1e-3, 1e-6), (1e-6, 1e-8)])
@pytest.mark.parametrize("problem", ["blowup", "oscillator"])
def test_first_step_is_the_hnw_starting_step(problem, rtol, atol):
    """With a budget of one attempt (max_steps = 1 is a valid budget) the one accepted step
    ends at the starting step of HNW II.4 with q = DOPRI5's error order (4): both are the same
    few float operations, equal to round-off (1e-12 relative). On y' = y^2 the derivative
    changes fast (d2 > d1), on the oscillator it does not (d1 decides)."""
    if problem == "blowup":
        P, y0 = [BLOWUP], [1.0, 0.0]

        def f(t, y):
            return np.array([y[0] ** 2, 0.0])
    else:
        P, y0 = [OSC, 3.0], [1.0, 0.5]

        def f(t, y):
            return np.array([y[1], -9.0 * y[0]])
    q = order_of(DOPRI5.a, DOPRI5.b, DOPRI5.c, DOPRI5.e)[1]
    sol = solve_zoo((0.0, 0.9), y0, P=P, rtol=rtol, atol=atol, max_steps=1)
    assert sol.status == 3 and (sol.n_steps, sol.n_rejected) == (1, 0)
    assert sol.t_fail == pytest.approx(_hnw_starting_step(f, y0, rtol, atol, q), rel=1e-12)
    with pytest.raises(ValueError, match="max_steps"):
        solve_zoo((0.0, 0.9), y0, P=P, max_steps=0)


@pytest.mark.parametrize("breaks", [None, [1.0, 2.0], [0.5, 1.0, 2.5]])
def test_rhs_evaluations_are_counted_and_none_is_wasted(breaks):
    """Where the right-hand side is evaluated: DOPRI5 (first same as last) evaluates 6 new
    stages per step attempt, plus f(t0) and the starting step's probe, plus once after each
    break (on_break may change the state, so the last stage cannot be reused there); RK4
    with a fixed step evaluates 4 per step. A driver that took every step for a break, or
    re-evaluated what it already has, costs more calls and fails this."""
    nb = 0 if breaks is None else len(breaks)
    sol = solve_zoo((0.0, 3.0), [1.0, 0.0], P=[OSC, 1.0], breaks=breaks)
    assert sol.status == 0
    assert sol.n_rhs == 6 * (sol.n_steps + sol.n_rejected) + 2 + nb
    fixed = solve_zoo((0.0, 3.0), [1.0, 0.0], P=[OSC, 1.0], breaks=breaks, method="rk4",
                      h=0.01)
    assert fixed.status == 0 and fixed.n_steps == 300 and fixed.n_rhs == 4 * 300


def test_state_bounds_end_the_run_where_a_component_passes_its_bound():
    """y' = y^2, y(0) = 1 gives y = 1 / (1 - t), which passes 5 at t = 0.8: with y_max = 5 the
    run ends there with status 4 (out of bounds) naming component 0, at the first step past
    0.8 (DOPRI5's steps there are < 0.05 at rtol 1e-6); positive bounds are valid, others not."""
    sol = solve_zoo((0.0, 0.95), [1.0, 0.0], P=[BLOWUP], y_max=[5.0, 1.0])
    assert sol.status == 4 and sol.i_fail == 0
    assert 0.8 < sol.t_fail < 0.85
    for bad in ([0.0, 1.0], [5.0, -1.0], [5.0]):
        with pytest.raises(ValueError, match="y_max"):
            solve_zoo((0.0, 0.95), [1.0, 0.0], P=[BLOWUP], y_max=bad)
