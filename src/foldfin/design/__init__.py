"""Designing a fin: the design problem of a DESIGN.toml (variables over the configuration,
scenarios, objectives and constraints on the metrics), its optimisation
(:mod:`~foldfin.design.optimize`), its report (:mod:`~foldfin.design.report`) and the global
sensitivity of a SENS.toml (:mod:`~foldfin.design.sensitivity`), which share the variables,
their configurations and the store runs (:mod:`~foldfin.design.store_run`).

Layer 9, a sibling of :mod:`foldfin.studies`, :mod:`foldfin.identification` and
:mod:`foldfin.control`: it may import layers 0-8 and no sibling. The geometry-consistent
masses and inertias of a design are :func:`foldfin.model.inertia.with_geometry`'s.
"""

from foldfin.design.problem import ALGORITHMS as ALGORITHMS
from foldfin.design.problem import DESIGN_FILE as DESIGN_FILE
from foldfin.design.problem import Constraint as Constraint
from foldfin.design.problem import DesignProblem as DesignProblem
from foldfin.design.problem import Objective as Objective
from foldfin.design.problem import Scenario as Scenario
from foldfin.design.problem import Score as Score
from foldfin.design.problem import Variable as Variable
from foldfin.design.problem import load_design as load_design
from foldfin.design.problem import problem_from_dict as problem_from_dict

__all__ = ["ALGORITHMS", "DESIGN_FILE", "Constraint", "DesignProblem", "Objective", "Scenario",
           "Score", "Variable", "load_design", "problem_from_dict"]
