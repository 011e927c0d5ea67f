"""Linearly implicit (Rosenbrock-W) methods as data, validated against their order conditions.

A Rosenbrock method of s stages for y' = f(y) with a matrix J (HNW II, Sec. IV.7, (7.4))::

    (I - gamma h J) k_i = h f(y + sum_{j<i} alpha_ij k_j) + h J sum_{j<i} gamma_ij k_j,
    y_1 = y + sum_i b_i k_i,

is a *W-method* when its order holds for any J (Steihaug & Wolfbrandt 1979; HNW II,
Sec. IV.7, "W-methods"): then J may be an approximation of the Jacobian, held fixed over the
step, and the time derivative of a non-autonomous f may be left out (it is the column of an
approximate Jacobian of the autonomous system with t appended). The driver
(:mod:`foldfin.integrators.implicit`) uses the transformed form (HNW II, (7.25)) with
``u_i = sum_{j<=i} gamma_ij k_j``::

    (I - gamma h J) u_i = gamma h f(y + sum_{j<i} a_ij u_j) + gamma sum_{j<i} c_ij u_j,
    y_1 = y + sum_i m_i u_i,   error estimate sum_i (m_i - m_hat_i) u_i,

``a = alpha Gamma^-1``, ``c = diag(1 / gamma) - Gamma^-1``, ``m = b Gamma^-1`` (``Gamma`` the
lower-triangular ``gamma_ij`` with ``gamma`` on its diagonal).

Methods
-------
``ROS34PW2``
    J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial differential
    algebraic equations of index 1", BIT Numer. Math. 45(4), 761-787, 2005, Table 4.2
    (``ROS34PW2``): four stages, order 3 for any J (a W-method), stiffly accurate and
    L-stable (R(inf) = 0), with an embedded W-method of order 2.

HNW II = E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II: Stiff and
Differential-Algebraic Problems*, 2nd ed., Springer 1996.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ROS34PW2", "ROSENBROCKS", "Rosenbrock", "w_order"]

_TOL = 1e-12


def w_order(alpha, gamma_mat, b) -> int:
    """The order (0 .. 3) of the weights ``b`` as a W-method: the largest p such that the
    order conditions of every tree of order <= p hold for an arbitrary matrix J
    (Steihaug & Wolfbrandt 1979; HNW II, Sec. IV.7): with ``A = alpha`` (strictly lower),
    ``G = Gamma`` (its diagonal included), ``a = A 1``::

        p = 1: b.1 = 1;
        p = 2: b.a = 1/2, b.G1 = 0;
        p = 3: b.a^2 = 1/3, b.A a = 1/6, b.A G1 = 0, b.G a = 0, b.G G1 = 0.
    """
    A = np.asarray(alpha, float)
    G = np.asarray(gamma_mat, float)
    w = np.asarray(b, float)
    one = np.ones(w.shape[0])
    a = A @ one
    g1 = G @ one
    conditions = ((1, w @ one - 1.0), (2, w @ a - 0.5), (2, w @ g1),
                  (3, w @ a ** 2 - 1.0 / 3.0), (3, w @ A @ a - 1.0 / 6.0), (3, w @ A @ g1),
                  (3, w @ G @ a), (3, w @ G @ g1))
    order = 3
    for p, residual in conditions:
        if abs(residual) > _TOL:
            return p - 1
    return order


def _frozen(x, name: str, field: str) -> np.ndarray:
    arr = np.array(x, dtype=np.float64, copy=True, order="C")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"Rosenbrock {name!r}: {field} has non-finite entries: {arr!r}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class Rosenbrock:
    """A Rosenbrock-W method with an embedded error estimate, held as data.

    Attributes
    ----------
    name : str
        Short name (the key in :data:`ROSENBROCKS`).
    alpha : ndarray (s, s)
        Strictly lower-triangular stage coefficients ``alpha_ij``.
    gamma_off : ndarray (s, s)
        Strictly lower-triangular coefficients ``gamma_ij`` of the J terms.
    gamma : float
        The diagonal ``gamma_ii`` (all equal: one matrix per step).
    b, b_hat : ndarray (s,)
        Weights of the propagated solution and of the embedded one.
    order, error_order : int
        W-method orders of ``b`` and ``b_hat`` (:func:`w_order`); the local error estimate
        scales like ``h**(error_order + 1)``.

    Derived (read-only arrays): ``a``, ``c`` (s, s) and ``m``, ``e = m - m_hat`` (s,) of the
    transformed form, ``nodes = alpha 1`` (the stages' times in units of h) and
    ``r_inf``, the stability function at infinity ``1 - b (alpha + Gamma)^-1 1``.

    Construction checks shapes, structure, ``gamma > 0``, the declared orders against
    :func:`w_order` and that ``error_order`` < ``order``; a ValueError names the field.
    """

    name: str
    alpha: np.ndarray
    gamma_off: np.ndarray
    gamma: float
    b: np.ndarray
    b_hat: np.ndarray
    order: int
    error_order: int

    def __post_init__(self) -> None:
        name = self.name
        alpha = _frozen(self.alpha, name, "alpha")
        goff = _frozen(self.gamma_off, name, "gamma_off")
        b = _frozen(self.b, name, "b")
        b_hat = _frozen(self.b_hat, name, "b_hat")
        s = b.shape[0]
        if (b.ndim != 1 or alpha.shape != (s, s) or goff.shape != (s, s)
                or b_hat.shape != (s,)):
            raise ValueError(f"Rosenbrock {name!r}: inconsistent shapes alpha{alpha.shape} "
                             f"gamma_off{goff.shape} b{b.shape} b_hat{b_hat.shape}")
        for field, v in (("alpha", alpha), ("gamma_off", goff)):
            if np.any(np.triu(v) != 0.0):
                raise ValueError(f"Rosenbrock {name!r}: {field} must be strictly lower "
                                 "triangular")
        if not (np.isfinite(self.gamma) and self.gamma > 0.0):
            raise ValueError(f"Rosenbrock {name!r}: gamma must be > 0, got {self.gamma!r}")
        G = goff + float(self.gamma) * np.eye(s)
        order = w_order(alpha, G, b)
        err_order = w_order(alpha, G, b_hat)
        if int(self.order) != order:
            raise ValueError(f"Rosenbrock {name!r}: order={self.order!r} but the W-method "
                             f"order conditions give {order}")
        if int(self.error_order) != err_order or err_order >= order:
            raise ValueError(f"Rosenbrock {name!r}: error_order={self.error_order!r} but the "
                             f"order conditions of b_hat give {err_order} (order {order})")
        g_inv = np.linalg.inv(G)
        derived = {"alpha": alpha, "gamma_off": goff, "b": b, "b_hat": b_hat,
                   "a": alpha @ g_inv, "c": np.diag(1.0 / np.diag(G)) - g_inv,
                   "m": b @ g_inv, "e": (b - b_hat) @ g_inv, "nodes": alpha.sum(axis=1)}
        for field, v in derived.items():
            v = np.array(v, dtype=np.float64, order="C")
            v.flags.writeable = False
            object.__setattr__(self, field, v)
        object.__setattr__(self, "gamma", float(self.gamma))
        object.__setattr__(self, "r_inf",
                           float(1.0 - b @ np.linalg.solve(alpha + G, np.ones(s))))

    @property
    def stages(self) -> int:
        return int(self.b.shape[0])


def _ros34pw2() -> Rosenbrock:
    alpha = np.zeros((4, 4))
    alpha[1, 0] = 8.7173304301691801e-01
    alpha[2, :2] = [8.4457060015369423e-01, -1.1299064236484185e-01]
    alpha[3, :3] = [0.0, 0.0, 1.0]
    goff = np.zeros((4, 4))
    goff[1, 0] = -8.7173304301691801e-01
    goff[2, :2] = [-9.0338057013044082e-01, 5.4180672388095326e-02]
    goff[3, :3] = [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01]
    return Rosenbrock(
        name="ros34pw2", alpha=alpha, gamma_off=goff, gamma=4.3586652150845900e-01,
        b=np.array([2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00,
                    4.3586652150845900e-01]),
        b_hat=np.array([3.7810903145819369e-01, -9.6042292212423178e-02, 0.5,
                        2.1793326075422950e-01]),
        order=3, error_order=2)


ROS34PW2: Rosenbrock = _ros34pw2()
"""Rang & Angermann (2005) ROS34PW2: 4 stages, W-order 3(2), L-stable, stiffly accurate."""

ROSENBROCKS: dict[str, Rosenbrock] = {"ros34pw2": ROS34PW2}
