"""Explicit Runge-Kutta methods as data: Butcher tableaus validated against the order
conditions of every rooted tree up to order 5.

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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["DOPRI5", "RK4", "TABLEAUS", "Tableau", "compiled_orders", "is_fsal", "order_of"]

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


compiled_orders = njit(cache=True)(_orders_py)
"""``(order, error order)`` of a tableau's arrays, compiled (for the driver)."""


def order_of(a, b, c, e) -> tuple[int, int]:
    """Return ``(order, error_order)`` of a tableau from its order conditions (capped at 5)."""
    o, q = _orders_py(np.asarray(a, float), np.asarray(b, float), np.asarray(c, float),
                      np.asarray(e, float))
    return int(o), int(q)


@njit(cache=True)
def is_fsal(a, b, c):
    """Whether the method is first-same-as-last: its last stage is the next step's first."""
    s = b.shape[0]
    if s < 2 or c[s - 1] != 1.0 or b[s - 1] != 0.0:
        return False
    for j in range(s):
        if a[s - 1, j] != b[j]:
            return False
    return True


# ---------------------------------------------------------------------------------------------
# Tableaus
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
        fsal = bool(is_fsal.py_func(a, b, c))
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


