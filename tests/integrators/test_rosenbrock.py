"""Tests of the Rosenbrock-W method (foldfin.integrators.rosenbrock) and its linearly implicit
driver (foldfin.integrators.implicit): the coefficients against their order conditions and
stability function, the convergence order with exact and wrong matrices (the W property), the
embedded estimate, a stiff oscillator whose mode does not bound the step, either kind of
method as a ``Method`` value, and ``solve`` with the W-method.

The two test problems are one right-hand side (:func:`oscillator`), selected by the state's
size, so that each driver is compiled once for the file: ``y = (q, x, v)``, the nonlinear
spring, with ``q' = v``, ``x' = -x + cos q`` (a slot outside the springs) and
``m v' = -k q - c v - P[4] sin q + x + sin(P[5] t)``, the driver's matrix ``K = P[3] k``,
``B = P[3] c`` (``P[3]`` = 1: the springs' exact block); ``y = (q, v)``, the linear forced
oscillator ``m q'' + c q' + k q = sin t`` (``P = (m, k, c)``, the exact block).

Compile budget: three copies of the step-control loop, one per entry point under test
(:func:`run_explicit`, DOPRI5's, :func:`run_implicit`, each cached, and ``integrate_w`` called
from Python, as ``solve`` calls it, so that the two share one compilation), and one of the W
step alone (:func:`w_steps`). That the explicit Method value runs as ``integrate`` does,
bitwise, is checked in ``test_integrators.py``, where ``integrate`` is compiled anyway.
"""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest
from numba import njit

from foldfin.integrators import (
    DOPRI5,
    ROS34PW2,
    Tolerances,
    integrate_explicit,
    integrate_implicit,
    integrate_w,
    method_of,
    no_break,
    solve,
)
from foldfin.integrators.implicit import lu_factor, lu_solve, w_step
from foldfin.integrators.rosenbrock import Rosenbrock, w_order

R = ROS34PW2
VEL = np.array([2])
POS = np.array([0])


@njit(cache=True)
def oscillator(t, y, P, D, W, out):
    if y.shape[0] == 3:  # the nonlinear spring
        m, k, c = P[0], P[1], P[2]
        out[0] = y[2]
        out[1] = -y[1] + np.cos(y[0])
        out[2] = (-k * y[0] - c * y[2] - P[4] * np.sin(y[0]) + y[1] + np.sin(P[5] * t)) / m
    else:  # the linear forced oscillator
        out[0] = y[1]
        out[1] = (-P[1] * y[0] - P[2] * y[1] + np.sin(t)) / P[0]


@njit(cache=True)
def oscillator_stiff(t, y, P, D, W, out, M, K, B):
    oscillator(t, y, P, D, W, out)
    M[0, 0] = P[0]
    if y.shape[0] == 3:
        K[0, 0] = P[3] * P[1]
        B[0, 0] = P[3] * P[2]
    else:
        K[0, 0] = P[1]
        B[0, 0] = P[2]


@njit(cache=True)
def w_steps(a, c, m, e, gamma, nodes, y0, P, h, n_steps):
    """``n_steps`` W steps of size ``h`` of the spring from t = 0: the end state and the
    last step's error estimate."""
    n = y0.shape[0]
    y = y0.copy()
    f0 = np.empty(n)
    M, K, B, A = np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1))
    piv = np.zeros(1, dtype=np.int64)
    U = np.empty((m.shape[0], n))
    ys, fs, r, rv = np.empty(n), np.empty(n), np.empty(n), np.empty(1)
    y_new, y_err = np.empty(n), np.empty(n)
    D, W = np.zeros(0), np.zeros(0)
    t = 0.0
    for _ in range(n_steps):
        oscillator_stiff(t, y, P, D, W, f0, M, K, B)
        w_step(oscillator, a, c, m, e, gamma, nodes, t, h, t + h, y, f0, P, D, W, M, K, B,
               VEL, POS, A, piv, U, ys, fs, r, rv, y_new, y_err)
        y[:] = y_new
        t += h
    return y, y_err


@njit(cache=True)
def run_implicit(method, y0, P, t_out, tol):
    """The W-method as a Method value (the entry points' calling convention), on the linear
    oscillator."""
    return integrate_implicit(oscillator, no_break, oscillator_stiff, method, 0.0, t_out[-1],
                              y0, P, np.zeros(0), np.zeros(0), np.zeros(0), t_out, 0.0, tol,
                              np.full(2, np.inf), np.array([1]), np.array([0]))


@njit(cache=True)
def run_explicit(method, y0, P, t_out, tol):
    """An explicit method as a Method value, on either problem."""
    return integrate_explicit(oscillator, no_break, method, 0.0, t_out[-1], y0, P, np.zeros(0),
                              np.zeros(0), np.zeros(0), t_out, 0.0, tol,
                              np.full(y0.shape[0], np.inf))


def run_w(y0, P, t_out, tol):
    """ROS34PW2 on the linear oscillator through ``integrate_w`` called from Python with the
    argument types ``solve`` passes, so that both use one compilation."""
    return integrate_w(oscillator, no_break, oscillator_stiff, R.a, R.c, R.m, R.e,
                       float(R.gamma), R.nodes, int(R.error_order), 0.0, float(t_out[-1]), y0,
                       P, np.zeros(0), np.zeros(0), np.zeros(0), t_out, 0.0, tol,
                       np.full(2, np.inf), np.array([1]), np.array([0]))


def dopri(y0, P, t_out, tol):
    """DOPRI5 through :func:`run_explicit`."""
    return run_explicit(method_of(DOPRI5), y0, P, t_out, tol)


def _coefficients(ros=R):
    return ros.a, ros.c, ros.m, ros.e, ros.gamma, ros.nodes


def _slopes(hs, errs):
    hs, errs = np.asarray(hs), np.asarray(errs)
    return np.log(errs[:-1] / errs[1:]) / np.log(hs[:-1] / hs[1:])


# ------------------------------------------------------------------------------------------
# Coefficients
# ------------------------------------------------------------------------------------------
def test_ros34pw2_is_an_l_stable_w_method_of_order_3():
    G = R.gamma_off + R.gamma * np.eye(4)
    assert (R.stages, R.order, R.error_order) == (4, 3, 2)
    assert w_order(R.alpha, G, R.b) == 3 and w_order(R.alpha, G, R.b_hat) == 2
    # L-stable: R(inf) = 0 (round-off of 16-digit coefficients), |R(z)| <= 1 on the imaginary
    # axis (A-stability, by the maximum principle with the poles at 1/gamma > 0)
    assert abs(R.r_inf) < 1e-13
    S = R.alpha + G

    def stab(z):
        return 1.0 + z * R.b @ np.linalg.solve(np.eye(4) - z * S, np.ones(4))

    assert max(abs(stab(1j * w)) for w in np.logspace(-3, 6, 400)) <= 1.0 + 1e-12
    # the transformed form reproduces the method: a = alpha G^-1, m = b G^-1
    np.testing.assert_allclose(R.a @ G, R.alpha, atol=1e-15)
    np.testing.assert_allclose(R.m @ G, R.b, atol=1e-15)
    # stiffly accurate: b is the last row of alpha + Gamma, so y_1 is the last stage's state
    np.testing.assert_allclose(S[3], R.b, atol=1e-15)


def test_rosenbrock_validation_catches_transcription_errors():
    alpha = np.array(R.alpha)
    alpha[2, 0] += 1e-6  # node kept (row sum), so only order 3 breaks: b . A a = 1/6
    alpha[2, 1] -= 1e-6
    with pytest.raises(ValueError, match="order=3 but the W-method order conditions give 2"):
        dataclasses.replace(R, alpha=alpha)
    goff = np.array(R.gamma_off)
    goff[3, 1] += 1e-6  # a J-term coefficient off: only the W conditions (b.G1 = 0) see it
    with pytest.raises(ValueError, match="give 1"):
        dataclasses.replace(R, gamma_off=goff)
    with pytest.raises(ValueError, match="error_order"):
        dataclasses.replace(R, error_order=3)
    with pytest.raises(ValueError, match="gamma must be > 0"):
        dataclasses.replace(R, gamma=-0.4)
    assert isinstance(R, Rosenbrock)


def test_lu_solves_a_system_needing_pivots():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(7, 7))
    A[0, 0] = 0.0  # the first pivot must be swapped in
    x = rng.normal(size=7)
    b = A @ x
    F = A.copy()
    piv = np.zeros(7, dtype=np.int64)
    assert lu_factor(F, piv)
    lu_solve(F, piv, b)
    np.testing.assert_allclose(b, x, rtol=0, atol=1e-12)
    assert not lu_factor(np.zeros((3, 3)), np.zeros(3, dtype=np.int64))


# ------------------------------------------------------------------------------------------
# Convergence
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("j_scale", [1.0, 0.3, 0.0])
def test_converges_with_order_3_for_any_matrix(j_scale):
    # smooth nonlinear problem (k = 4, c = 0.5, a pendulum term and a forcing), to T = 2; the
    # reference is DOPRI5 at rtol 1e-13. The matrix is the springs' exact block (1), a wrong
    # one (0.3) and none (0): a W-method keeps order 3 with each (a classical Rosenbrock
    # method, whose order needs the exact Jacobian, drops to 2 with the wrong ones).
    P = np.array([1.0, 4.0, 0.5, j_scale, 2.0, 3.0])
    y0 = np.array([0.4, 0.1, 0.0])
    ref = dopri(y0, P, np.array([0.0, 2.0]), Tolerances(1e-13, 1e-15, 1e-14, 10**6)).Y[-1]
    ns = [40, 80, 160]
    errs = [np.abs(w_steps(*_coefficients(), y0, P, 2.0 / n, n)[0] - ref).max() for n in ns]
    slopes = _slopes([2.0 / n for n in ns], errs)
    # measured 3.01 .. 3.03 for the three matrices; errors 6e-5 .. 9e-7, far above the
    # reference's (1e-12). [2.7, 3.4] leaves room for the O(h^4) remainder only.
    assert np.all((slopes > 2.7) & (slopes < 3.4)), (errs, slopes)


def test_embedded_estimate_scales_like_h3():
    # one step of the smooth problem: the (filtered) estimate is the local error of the
    # 2nd-order embedded method, O(h^3); the propagated 3rd-order value is O(h^4)
    P = np.array([1.0, 4.0, 0.5, 1.0, 2.0, 3.0])
    y0 = np.array([0.4, 0.1, 0.0])
    hs = [0.04, 0.02, 0.01]
    ests = [np.abs(w_steps(*_coefficients(), y0, P, h, 1)[1]).max() for h in hs]
    slopes = _slopes(hs, ests)
    # measured 2.82, 2.92 (approaching 3 from below): pre-asymptotic drift below 0.25
    assert np.all((slopes > 2.75) & (slopes < 3.25)), (ests, slopes)


# ------------------------------------------------------------------------------------------
# Stiffness
# ------------------------------------------------------------------------------------------
def _forced_response(k, c, m, t, q0, v0):
    """Exact solution of m q'' + c q' + k q = sin t (the linear problem: x dropped, no
    pendulum term): the particular part plus the homogeneous transient of (q0, v0)."""
    den = (k - m) ** 2 + c ** 2
    a, b = (k - m) / den, -c / den
    lam = np.roots([m, c, k])[0]  # complex pair: the mode, omega = Im lam
    ca, cb = q0 - b, v0 - a
    wr, wi = lam.real, lam.imag
    B2 = (cb - wr * ca) / wi
    hom = np.exp(wr * t) * (ca * np.cos(wi * t) + B2 * np.sin(wi * t))
    return a * np.sin(t) + b * np.cos(t) + hom


def test_the_stiff_mode_does_not_bound_the_step():
    # a lightly damped mode of 1e4 rad/s (zeta = 5e-4) forced at 1 rad/s, started on the
    # forced response: DOPRI5's step is bounded by the mode (~3.3 / omega), the W-method's by
    # the forcing only
    m, k, c = 1.0, 1e8, 10.0
    P = np.array([m, k, c])
    t_out = np.linspace(0.0, 10.0, 101)
    y0 = np.array([-c / ((k - m) ** 2 + c ** 2), (k - m) / ((k - m) ** 2 + c ** 2)])
    tol = Tolerances(1e-6, 1e-14, 1e-14, 10**7)
    out = run_w(y0, P, t_out, tol)
    dop = dopri(y0, P, t_out, tol)
    assert out.status == 0 and dop.status == 0
    exact = _forced_response(k, c, m, t_out, *y0)
    amp = np.abs(exact).max()  # 1e-8 m
    # measured: 478 steps (h ~ 0.02 s = 200 / omega) against DOPRI5's 78362 (h ~ 1.3e-4 s =
    # 1.3 / omega: the mode bounds it)
    assert out.n_steps < 1000 and dop.n_steps > 50 * out.n_steps
    # and the estimate honest about the slow part: the error stays below rtol times the
    # amplitude (measured 3.5e-8 of it; DOPRI5's 7e-8)
    assert np.abs(out.Y[:, 0] - exact).max() < 1e-6 * amp


def test_the_estimate_sees_a_ringing_mode():
    # the same mode started 1e-7 m off its forced response: the transient decays at
    # zeta omega = 5 /s, so it lasts the whole run, and an honest estimate must resolve it
    # (an L-stable step over it would damp it away and be wrong by its whole amplitude)
    m, k, c = 1.0, 1e8, 10.0
    P = np.array([m, k, c])
    t_out = np.linspace(0.0, 0.2, 41)
    y0 = np.array([1e-7, (k - m) / ((k - m) ** 2 + c ** 2)])
    out = run_w(y0, P, t_out, Tolerances(1e-6, 1e-14, 1e-16, 10**7))
    assert out.status == 0
    exact = _forced_response(k, c, m, t_out, *y0)
    # measured 2.4e-4 of the amplitude 1e-7 m, in 95768 steps (h ~ 2e-6 s, 300 a period):
    # the ringing is resolved, not damped away (that would be an error of ~1)
    assert np.abs(out.Y[:, 0] - exact).max() < 1e-2 * 1e-7


def _stiff_problem():
    m, k, c = 1.0, 1e8, 10.0
    y0 = np.array([-c / ((k - m) ** 2 + c ** 2), (k - m) / ((k - m) ** 2 + c ** 2)])
    return np.array([m, k, c]), y0, np.linspace(0.0, 1.0, 21), Tolerances(1e-6, 1e-14, 1e-14,
                                                                           10**7)


def test_the_method_values_run_as_their_own_drivers_do():
    # the W-method and DOPRI5 as Method values (one compiled type for both): the W-method
    # through the loop bitwise what integrate_w gives (DOPRI5's against integrate is in
    # test_integrators.py); each caller refuses the other's kind
    P, y0, t_out, tol = _stiff_problem()
    w = run_implicit(method_of(R), y0, P, t_out, tol)
    d = run_explicit(method_of(DOPRI5), y0, P, t_out, tol)
    assert numba.typeof(method_of(R)) == numba.typeof(method_of(DOPRI5))
    want = run_w(y0, P, t_out, tol)
    assert w.status == want.status == d.status == 0
    assert np.array_equal(w.Y, want.Y) and np.array_equal(w.y, want.y)
    assert (w.n_steps, w.n_rejected, w.n_rhs, w.h_next) == (
        want.n_steps, want.n_rejected, want.n_rhs, want.h_next)
    assert d.n_steps > 50 * w.n_steps  # and they are different methods: the mode bounds DOPRI5
    with pytest.raises(ValueError, match="Rosenbrock-W method needs the model's stiff part"):
        run_explicit(method_of(R), y0, P, t_out, tol)
    with pytest.raises(ValueError, match="integrate_implicit runs a Rosenbrock-W method only"):
        run_implicit(method_of(DOPRI5), y0, P, t_out, tol)


def test_solve_runs_the_w_method_on_the_problem_s_stiff_part():
    P, y0, t_out, tol = _stiff_problem()
    sol = solve(oscillator, (0.0, 1.0), y0, method="ros34pw2", P=P, t_out=t_out, rtol=tol.rtol,
                atol=tol.atol, h_min=tol.h_min, stiff=oscillator_stiff, vel=[1], pos=[0])
    want = run_w(y0, P, t_out, tol)
    assert sol.success and sol.n_steps == want.n_steps
    assert np.array_equal(sol.y, want.Y)


def test_solve_refuses_the_w_method_without_a_stiff_part():
    P, y0, t_out, _ = _stiff_problem()
    with pytest.raises(ValueError, match="stiff: method 'ros34pw2' is linearly implicit and "
                                         "needs the problem's stiff part"):
        solve(oscillator, (0.0, 1.0), y0, method="ros34pw2", P=P)
    with pytest.raises(ValueError, match="vel, pos: method 'ros34pw2' needs the state slots"):
        solve(oscillator, (0.0, 1.0), y0, method=R, P=P, stiff=oscillator_stiff)
    with pytest.raises(ValueError, match=r"pos: expected 1 slots"):
        solve(oscillator, (0.0, 1.0), y0, method=R, P=P, stiff=oscillator_stiff, vel=[1],
              pos=[0, 1])
    with pytest.raises(ValueError, match=r"vel: expected a 1-D array of integer state slots "
                                         r"in \[0, 2\)"):
        solve(oscillator, (0.0, 1.0), y0, method=R, P=P, stiff=oscillator_stiff, vel=[2],
              pos=[0])
