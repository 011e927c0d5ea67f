"""The compiled linearly implicit (Rosenbrock-W) step for ``M(q) v' = f`` with stiff springs.

The methods are data (:mod:`foldfin.integrators.rosenbrock`); the step-size control, breaks
and outputs are the one loop of :mod:`foldfin.integrators.driver`
(:func:`~foldfin.integrators.driver.integrate_w`). The step is for states
``y`` that hold, among other slots, a generalised velocity ``nu`` (N entries) governed by
``M(q) nu' = f(t, y)``, with some of its entries the rates of positions that stiff linear
springs and dampers load: ``f = ... - K q_s - B v_s``. The matrix of the method is the
approximate Jacobian those springs give, ``J = [[0, I], [-M^-1 K, -M^-1 B]]`` on the pairs
``(q_s, v_s)`` and zero elsewhere, with ``M`` assembled at the step's start; each stage then
solves ``(I - gamma h J) x = r`` as one N x N system

    (M + gamma h B + gamma^2 h^2 K) x_nu = M r_nu - gamma h K r_q,   x_q = r_q + gamma h x_nu,

``x = r`` on every other slot, factored once per step (LU with partial pivoting). A
W-method keeps its order with any such J, so the rest of the dynamics (and the time
derivative of f) needs no Jacobian; the springs' modes no longer bound the step (L-stability).

The error estimate is filtered through the same matrix, ``(I - gamma h J)^-1 sum_i e_i u_i``
(the practice of stiff codes, HNW II, Sec. IV.8, (8.19)-(8.20), after Shampine): on the
springs' modes with ``h omega >> 1``, where the L-stable solution damps a transient that the
embedded solution (``R_hat(inf) = -0.48`` for ROS34PW2) would not, the raw difference
overstates the error by ``~gamma h omega``; on the slow dynamics the filter is the identity
to ``O(h)``.

Conventions (rules for an implementer of a model; those of
:mod:`foldfin.integrators.driver` hold for ``rhs``, ``on_break``, breaks, outputs, failures
and resuming, with the cubic Hermite interpolation of its rule 4 for the outputs)
---------------------------------------------------------------------------------------
1. ``stiff(t, y, P, D, W, out, M, K, B)`` writes dy/dt into ``out`` exactly as
   ``rhs(t, y, P, D, W, out)`` does (bitwise: the driver uses it for f at each step's start)
   and fills the N x N arrays ``M`` (the mass matrix at ``y``), ``K`` and ``B`` (the springs'
   stiffness and damping, in the units of ``f`` per unit position and per unit rate), every
   entry of the three.
2. ``vel[c]`` is the state slot of ``nu[c]``; ``pos[c]`` the state slot of the position
   whose rate ``nu[c]`` is, or -1 where column ``c`` of ``K`` and of ``B`` is zero.
3. ``M`` need not be the mass matrix that ``rhs`` solves with: a row of ``nu`` whose rate
   ``rhs`` sets to zero (a locked joint) may be an identity row and column there; any
   nonsingular ``M + gamma h B + gamma^2 h^2 K`` gives a valid W-method, the closer to the
   true one, the larger the steps.
4. A singular system or a non-finite stage counts as a rejected step (factor 0.2), as a
   non-finite stage does in the explicit driver.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["lu_factor", "lu_solve", "w_solve", "w_step"]


@njit(cache=True)
def lu_factor(A, piv):
    """LU factorisation of the square ``A`` in place, with partial pivoting (rows swapped as
    ``piv`` records); returns False when a pivot is zero or not finite."""
    n = A.shape[0]
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for r in range(k + 1, n):
            if abs(A[r, k]) > big:
                big = abs(A[r, k])
                p = r
        if not (big > 0.0 and np.isfinite(big)):
            return False
        piv[k] = p
        if p != k:
            for c in range(n):
                A[k, c], A[p, c] = A[p, c], A[k, c]
        inv = 1.0 / A[k, k]
        for r in range(k + 1, n):
            mult = A[r, k] * inv
            A[r, k] = mult
            if mult != 0.0:
                for c in range(k + 1, n):
                    A[r, c] -= mult * A[k, c]
    return True


@njit(cache=True)
def lu_solve(A, piv, x):
    """Solve ``A x = b`` in place (``x`` holds b on entry) with the factors of
    :func:`lu_factor`."""
    n = A.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    for r in range(n):
        acc = x[r]
        for c in range(r):
            acc -= A[r, c] * x[c]
        x[r] = acc
    for r in range(n - 1, -1, -1):
        acc = x[r]
        for c in range(r + 1, n):
            acc -= A[r, c] * x[c]
        x[r] = acc / A[r, r]


@njit(cache=True)
def w_solve(A, piv, M, K, vel, pos, gh, r, x, rv):
    """Solve ``(I - gh J) x = r`` (the module's formula; ``A`` the factors of
    ``M + gh B + gh^2 K``, ``rv`` scratch of N entries)."""
    N = vel.shape[0]
    for k in range(r.shape[0]):
        x[k] = r[k]
    for i in range(N):
        acc = 0.0
        for j in range(N):
            acc += M[i, j] * r[vel[j]]
        for j in range(N):
            if pos[j] >= 0:
                acc -= gh * K[i, j] * r[pos[j]]
        rv[i] = acc
    lu_solve(A, piv, rv)
    for j in range(N):
        x[vel[j]] = rv[j]
        if pos[j] >= 0:
            x[pos[j]] = r[pos[j]] + gh * rv[j]


@njit(inline="always")
def w_step(rhs, a, cm, m, e, gamma, nodes, t, h, t_new, y, f0, P, D, W, M, K, B, vel, pos,
           A, piv, U, y_stage, f_stage, r, rv, y_new, y_err):
    """One Rosenbrock-W step from (t, y) of size h (landing on ``t_new``), ``f0`` = f(t, y),
    ``M``, ``K``, ``B`` from the model's ``stiff`` hook at (t, y).

    Fills ``U`` (the transformed stages), ``y_new`` and the filtered error estimate
    ``y_err = (I - gamma h J)^-1 sum_i e_i U_i``. Returns
    ``(i_bad, t_bad, n_evals)`` as :func:`foldfin.integrators.driver.rk_step` does; a
    singular matrix reports component 0 at ``t``."""
    n = y.shape[0]
    N = vel.shape[0]
    s = m.shape[0]
    gh = gamma * h
    gh2 = gh * gh
    for i in range(N):
        for j in range(N):
            A[i, j] = M[i, j] + gh * B[i, j] + gh2 * K[i, j]
    if not lu_factor(A, piv):
        return 0, t, 0
    n_evals = 0
    for i in range(s):
        if i == 0:
            for k in range(n):
                r[k] = gh * f0[k]
        else:
            for k in range(n):
                acc = 0.0
                for j in range(i):
                    acc += a[i, j] * U[j, k]
                y_stage[k] = y[k] + acc
            ti = t_new if nodes[i] == 1.0 else t + nodes[i] * h
            for k in range(n):
                if not np.isfinite(y_stage[k]):
                    return k, ti, n_evals
            rhs(ti, y_stage, P, D, W, f_stage)
            n_evals += 1
            for k in range(n):
                if not np.isfinite(f_stage[k]):
                    return k, ti, n_evals
            for k in range(n):
                acc = 0.0
                for j in range(i):
                    acc += cm[i, j] * U[j, k]
                r[k] = gh * f_stage[k] + gamma * acc
        w_solve(A, piv, M, K, vel, pos, gh, r, U[i], rv)
    for k in range(n):
        acc = 0.0
        err = 0.0
        for j in range(s):
            acc += m[j] * U[j, k]
            err += e[j] * U[j, k]
        y_new[k] = y[k] + acc
        r[k] = err
        if not np.isfinite(y_new[k]):
            return k, t_new, n_evals
    w_solve(A, piv, M, K, vel, pos, gh, r, y_err, rv)
    return -1, t_new, n_evals
