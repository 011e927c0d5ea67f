"""How a fit stage finds the points its least squares start from: one object per method.

A stage (:func:`foldfin.identification.fit.fit_parameters`) takes one of

* :class:`Multistart` -- a scrambled Sobol sample of the bounds plus the initial point, the
  best ``refine`` of them refined (the default);
* :class:`DifferentialEvolution` -- scipy's differential evolution, its population evaluated
  in parallel, its best point refined;
* :class:`Local` -- the initial point only;

and calls its :meth:`starting_points`. Every point is in the optimiser's scaled units
(``value / scale`` of each free parameter). ``FIT.toml`` names them ``method = "multistart"``,
``"de"`` and ``"local"`` (:data:`METHODS`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from foldfin.formats.text import shown

__all__ = ["MAX_EVALUATIONS", "METHODS", "DifferentialEvolution", "FitMethod", "Local",
           "Multistart"]

MAX_EVALUATIONS = 100_000
"""The most points a stage's global search may evaluate. Each point is one simulation of every
experiment of the stage (0.05 s to 1 s each): 100,000 points is at least 1.4 hours of one
core per experiment, far above what a fit needs (the defaults evaluate 8 and 40); a count
above it is a slip of a digit, refused before any simulation."""


class Residuals(Protocol):
    """What a method evaluates: scaled parameter vectors to residual vectors, in batches."""

    scale: np.ndarray

    def batch(self, us: Sequence[np.ndarray]) -> list[np.ndarray]: ...

    def cost(self, u: np.ndarray) -> float: ...


class Bounded(Protocol):
    """A free parameter as a method sees it: its bounds, in parameter units."""

    lower: float
    upper: float

    @property
    def log_sampling(self) -> bool: ...


def _count(owner: str, name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{owner}.{name}: must be an integer >= 1, got {shown(value)}")


def _cost(owner: str, name: str, value: int, evaluations: int, how: str) -> None:
    if evaluations > MAX_EVALUATIONS:
        raise ValueError(f"{owner}.{name}: {shown(value)} asks for {evaluations:,} evaluations "
                         f"({how}), each a simulation of every experiment; at most "
                         f"{MAX_EVALUATIONS:,}")


@dataclass(frozen=True)
class Multistart:
    """Sobol starts: ``starts`` points of the bounds plus the initial point, evaluated in one
    parallel batch; the ``refine`` best are refined by least squares."""

    starts: int = 8
    """Sobol points drawn in the bounds (log-uniform where they span a decade above 0)."""
    refine: int = 1
    """How many of the best points (the initial one included) least squares refines."""

    name: ClassVar[str] = "multistart"
    needs_bounds: ClassVar[bool] = True
    stage_keys: ClassVar[tuple[str, ...]] = ("starts", "refine")
    """Its options' keys in a FIT.toml ``[[stage]]``."""

    def __post_init__(self) -> None:
        _count("multistart", "starts", self.starts)
        _count("multistart", "refine", self.refine)
        self.check_cost(1)

    def evaluations(self, n_free: int) -> int:
        """The points the search evaluates for ``n_free`` free parameters: ``starts``."""
        return self.starts

    def check_cost(self, n_free: int) -> None:
        """ValueError naming ``starts`` when :meth:`evaluations` exceeds
        :data:`MAX_EVALUATIONS`."""
        _cost("multistart", "starts", self.starts, self.evaluations(n_free), "one per start")

    def starting_points(self, residuals: Residuals, free: Sequence[Bounded], u0: np.ndarray,
                        bounds: tuple[np.ndarray, np.ndarray], initial_cost: float, *,
                        seed: int, describe: Callable[[str], None]) -> list[np.ndarray]:
        """The ``refine`` lowest-cost points of the initial one and the Sobol sample."""
        describe(f"{self.starts} global starts")
        pts = _sobol(free, self.starts, seed) / residuals.scale
        costs = [0.5 * float(r @ r) for r in residuals.batch(list(pts))]
        order = np.argsort(costs)
        pool = [(initial_cost, u0)] + [(costs[i], pts[i]) for i in order]
        pool.sort(key=lambda cu: cu[0])
        return [u for _, u in pool[:self.refine]]


@dataclass(frozen=True)
class DifferentialEvolution:
    """``scipy.optimize.differential_evolution`` (Sobol initialisation, deferred updating, no
    polish, relative tolerance 1e-3, seeded by the initial point), then least squares from
    its best point."""

    popsize: int = 5
    """Population size per free parameter (``popsize x n_free`` individuals)."""
    maxiter: int = 8
    """Generations."""

    name: ClassVar[str] = "de"
    needs_bounds: ClassVar[bool] = True
    stage_keys: ClassVar[tuple[str, ...]] = ("de_popsize", "de_maxiter")
    """Its options' keys in a FIT.toml ``[[stage]]``."""

    def __post_init__(self) -> None:
        _count("de", "popsize", self.popsize)
        _count("de", "maxiter", self.maxiter)
        self.check_cost(1)

    def evaluations(self, n_free: int) -> int:
        """The most points the search evaluates for ``n_free`` free parameters: scipy's
        population (``popsize x n_free``, at least 5, rounded up to a power of two for the
        Sobol initialisation) for the initial generation and each of ``maxiter`` more."""
        population = 1 << (max(5, self.popsize * max(n_free, 1)) - 1).bit_length()
        return population * (self.maxiter + 1)

    def check_cost(self, n_free: int) -> None:
        """ValueError naming ``popsize`` (or ``maxiter``, the larger) when
        :meth:`evaluations` for ``n_free`` free parameters exceeds :data:`MAX_EVALUATIONS`."""
        name, value = (("popsize", self.popsize) if self.popsize >= self.maxiter
                       else ("maxiter", self.maxiter))
        _cost("de", name, value, self.evaluations(n_free),
              f"a population of popsize {self.popsize} x {max(n_free, 1)} free, at least 5, "
              f"rounded up to a power of two, x (maxiter {self.maxiter} + 1) generations")

    def starting_points(self, residuals: Residuals, free: Sequence[Bounded], u0: np.ndarray,
                        bounds: tuple[np.ndarray, np.ndarray], initial_cost: float, *,
                        seed: int, describe: Callable[[str], None]) -> list[np.ndarray]:
        """The best point of the evolution."""
        from scipy.optimize import differential_evolution

        describe("differential evolution")

        def mapper(_func: Any, population: Any) -> list[float]:
            return [0.5 * float(r @ r) for r in residuals.batch([np.asarray(x)
                                                                 for x in population])]

        lb, ub = bounds
        de = differential_evolution(residuals.cost, list(zip(lb, ub)), popsize=self.popsize,
                                    maxiter=self.maxiter, seed=seed, workers=mapper,
                                    updating="deferred", polish=False, init="sobol",
                                    tol=1e-3, x0=u0)
        return [np.asarray(de.x)]


@dataclass(frozen=True)
class Local:
    """No global search: least squares from the initial point (bounds may be infinite)."""

    name: ClassVar[str] = "local"
    needs_bounds: ClassVar[bool] = False
    stage_keys: ClassVar[tuple[str, ...]] = ()
    """No options."""

    def evaluations(self, n_free: int) -> int:
        """No global search: no points."""
        return 0

    def check_cost(self, n_free: int) -> None:
        """Nothing to bound."""

    def starting_points(self, residuals: Residuals, free: Sequence[Bounded], u0: np.ndarray,
                        bounds: tuple[np.ndarray, np.ndarray], initial_cost: float, *,
                        seed: int, describe: Callable[[str], None]) -> list[np.ndarray]:
        """The initial point."""
        return [u0]


FitMethod = Multistart | DifferentialEvolution | Local
"""Any of the methods a stage can take."""

METHODS: dict[str, type[Multistart] | type[DifferentialEvolution] | type[Local]] = {
    cls.name: cls for cls in (Multistart, DifferentialEvolution, Local)}
"""FIT.toml's ``method`` name -> its class."""


def _sobol(free: Sequence[Bounded], n: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    d = len(free)
    m = max(1, math.ceil(math.log2(max(n, 1))))
    unit = qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)[:n]
    out = np.empty_like(unit)
    for j, p in enumerate(free):
        if p.log_sampling:
            out[:, j] = np.exp(math.log(p.lower) + unit[:, j] * math.log(p.upper / p.lower))
        else:
            out[:, j] = p.lower + unit[:, j] * (p.upper - p.lower)
    return out
