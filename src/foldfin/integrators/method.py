"""One integration method as a value of one compiled type: :class:`Method` and
:func:`method_of`, the one calling convention of the entry points that run an explicit
Runge-Kutta tableau (:func:`foldfin.integrators.driver.integrate_explicit`) or a Rosenbrock-W
method (:func:`foldfin.integrators.driver.integrate_implicit`)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from foldfin.integrators.rosenbrock import Rosenbrock
from foldfin.integrators.tableau import Tableau, compiled_orders

__all__ = ["Method", "method_of"]


class Method(NamedTuple):
    """The arrays and numbers the driver's loop takes (a named tuple: numba passes it as it
    is). Every array is read-only float64, so an explicit and an implicit method have the
    same compiled type."""

    implicit: bool
    """Whether the method is a Rosenbrock-W method (linearly implicit)."""
    a: np.ndarray
    """(s, s): the tableau's ``a``, or the W-method's ``a`` (stage coefficients of the
    transformed stages)."""
    b: np.ndarray
    """(s,): the weights ``b``, or the W-method's ``m``."""
    c: np.ndarray
    """(s,): the nodes ``c``, or the W-method's ``nodes``."""
    e: np.ndarray
    """(s,): the weights of the embedded error estimate."""
    dense: np.ndarray
    """(s, k): the continuous extension; no columns for a W-method."""
    cm: np.ndarray
    """(s, s): the W-method's ``c`` (the J terms of the transformed stages); (0, 0) for an
    explicit method."""
    gamma: float
    """The W-method's diagonal ``gamma``; 0 for an explicit method."""
    order: int
    """The order of the embedded error estimate; 0 for a fixed-step method."""
    adaptive: bool
    """Whether the step size is controlled (always, for a W-method)."""


def _frozen(x) -> np.ndarray:
    arr = np.array(x, dtype=np.float64, order="C")
    arr.flags.writeable = False
    return arr


def method_of(tab: Tableau | Rosenbrock) -> Method:
    """The :class:`Method` of a :class:`~foldfin.integrators.tableau.Tableau` or a
    :class:`~foldfin.integrators.rosenbrock.Rosenbrock`."""
    if isinstance(tab, Rosenbrock):
        s = tab.m.shape[0]
        return Method(True, _frozen(tab.a), _frozen(tab.m), _frozen(tab.nodes), _frozen(tab.e),
                      _frozen(np.zeros((s, 0))), _frozen(tab.c), float(tab.gamma),
                      int(tab.error_order), True)
    if not isinstance(tab, Tableau):
        raise ValueError(f"method: expected a Tableau or a Rosenbrock, got {tab!r}")
    order = int(compiled_orders(tab.a, tab.b, tab.c, tab.e)[1]) if tab.adaptive else 0
    return Method(False, _frozen(tab.a), _frozen(tab.b), _frozen(tab.c), _frozen(tab.e),
                  _frozen(tab.dense), _frozen(np.zeros((0, 0))), 0.0, order, bool(tab.adaptive))
