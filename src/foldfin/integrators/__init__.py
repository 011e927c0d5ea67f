"""Explicit Runge-Kutta integrators compiled with numba; they know nothing of fish.

* :mod:`~foldfin.integrators.driver` -- Butcher tableaus as validated data (:class:`Tableau`,
  :data:`RK4`, :data:`DOPRI5`), the compiled step and driver (:func:`integrate`, inlined into
  the model's caller so that numba caches it), and :func:`solve`, the Python entry point.

Layer 2: imports nothing from foldfin.
"""

from foldfin.integrators.driver import DOPRI5 as DOPRI5
from foldfin.integrators.driver import RK4 as RK4
from foldfin.integrators.driver import TABLEAUS as TABLEAUS
from foldfin.integrators.driver import Solution as Solution
from foldfin.integrators.driver import Tableau as Tableau
from foldfin.integrators.driver import integrate as integrate
from foldfin.integrators.driver import no_break as no_break
from foldfin.integrators.driver import order_of as order_of
from foldfin.integrators.driver import rk_step as rk_step
from foldfin.integrators.driver import solve as solve

__all__ = ["DOPRI5", "RK4", "TABLEAUS", "Solution", "Tableau", "integrate", "no_break",
           "order_of", "rk_step", "solve"]
