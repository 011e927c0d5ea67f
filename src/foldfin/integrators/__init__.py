"""Runge-Kutta and Rosenbrock-W integrators compiled with numba; they know nothing of fish.

* :mod:`~foldfin.integrators.tableau` -- methods as data: :class:`Tableau` (validated against
  the order conditions of every rooted tree up to order 5), :data:`RK4`, :data:`DOPRI5`;
* :mod:`~foldfin.integrators.driver` -- the compiled explicit step and the one step-control
  loop of both kinds of method (:func:`integrate`, :func:`integrate_w`,
  :func:`integrate_explicit`, :func:`integrate_implicit`, inlined into the caller so that
  numba caches it), its named inputs and output (:class:`Tolerances`, :class:`Integration`),
  its numbered conventions and status codes (:data:`STATUS_TEXT`);
* :mod:`~foldfin.integrators.rosenbrock` -- linearly implicit methods as data:
  :class:`Rosenbrock` (validated against the W-method order conditions), :data:`ROS34PW2`;
* :mod:`~foldfin.integrators.implicit` -- their compiled step for ``M(q) v' = f`` with stiff
  linear springs, and its rules for a model's hook;
* :mod:`~foldfin.integrators.method` -- either kind of method as one compiled value
  (:class:`Method`, :func:`method_of`);
* :mod:`~foldfin.integrators.solution` -- :func:`solve`, the Python entry point, and its
  :class:`Solution`.

Layer 2: imports nothing from foldfin.
"""

from foldfin.integrators.driver import STATUS_TEXT as STATUS_TEXT
from foldfin.integrators.driver import Integration as Integration
from foldfin.integrators.driver import Tolerances as Tolerances
from foldfin.integrators.driver import integrate as integrate
from foldfin.integrators.driver import integrate_explicit as integrate_explicit
from foldfin.integrators.driver import integrate_implicit as integrate_implicit
from foldfin.integrators.driver import integrate_w as integrate_w
from foldfin.integrators.driver import no_break as no_break
from foldfin.integrators.driver import rk_step as rk_step
from foldfin.integrators.method import Method as Method
from foldfin.integrators.method import method_of as method_of
from foldfin.integrators.rosenbrock import ROS34PW2 as ROS34PW2
from foldfin.integrators.rosenbrock import ROSENBROCKS as ROSENBROCKS
from foldfin.integrators.rosenbrock import Rosenbrock as Rosenbrock
from foldfin.integrators.solution import Solution as Solution
from foldfin.integrators.solution import solve as solve
from foldfin.integrators.tableau import DOPRI5 as DOPRI5
from foldfin.integrators.tableau import RK4 as RK4
from foldfin.integrators.tableau import TABLEAUS as TABLEAUS
from foldfin.integrators.tableau import Tableau as Tableau
from foldfin.integrators.tableau import order_of as order_of

__all__ = ["DOPRI5", "RK4", "ROS34PW2", "ROSENBROCKS", "STATUS_TEXT", "TABLEAUS", "Integration",
           "Method", "Rosenbrock", "Solution", "Tableau", "Tolerances", "integrate",
           "integrate_explicit", "integrate_implicit", "integrate_w", "method_of", "no_break",
           "order_of", "rk_step", "solve"]
