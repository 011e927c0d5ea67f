"""Fitting model parameters to free-swimming experiments, with confidence (Secs. 4.4, 5.2).

* :class:`FitParameter` -- a configuration key with a starting value, bounds and a frozen
  flag.
* :func:`fit_parameters` -- one stage: the starting points of its method
  (:mod:`~foldfin.identification.fit_methods`: :class:`Multistart`,
  :class:`DifferentialEvolution`, :class:`Local`), then bounded least squares
  (``scipy.optimize.least_squares``, trust-region reflective) with a finite-difference
  Jacobian whose columns are simulated in parallel.
* Confidence: at the optimum a central-difference Jacobian gives the sandwich covariance of
  :func:`~foldfin.identification.fit_stats.covariance_from_jacobian`, radius and speed floored
  by the measurement noise of the camera (:meth:`SwimProblem.scalar_noise`), the upstream
  stages' uncertainty added; intervals are ``value +- t_{(1+c)/2, n-p} se``; the
  identifiability diagnostics of :func:`~foldfin.identification.fit_stats.identifiability`
  warn where the data do not determine a parameter.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.config.files import check_key
from foldfin.formats.text import shown
from foldfin.identification.evaluate import Evaluator
from foldfin.identification.fit_methods import DifferentialEvolution, FitMethod, Local, Multistart
from foldfin.identification.fit_stats import (
    Estimate,
    Identifiability,
    IdentifiabilityLimits,
    covariance_from_jacobian,
    identifiability,
)
from foldfin.identification.swim import SwimProblem

__all__ = ["LABELS", "FitParameter", "FitResult", "fit_parameters"]

LABELS = {
    "body_hydro.lift_coefficient": "C_L",
    "body_hydro.moment_coefficient": "C_M",
    "body_hydro.drag_coefficient": "C_D",
    "fin_hydro.inertia_coefficient": "C_a",
    "fin_hydro.drag_coefficient": "C_d",
    "actuator.damping": "b_M",
    "joint.k_soft": "k_f",
    "joint.k_stiff": "k_b",
    "joint.damping": "b_f",
    "joint.rest_angle": "gamma_0",
    "body_hydro.added_mass_x": "m_x",
    "body_hydro.added_mass_y": "m_y",
    "body_hydro.added_inertia_z": "J_z",
}
"""Paper symbols of the usual fit parameters."""


@dataclass(frozen=True)
class FitParameter:
    """A configuration field to fit (or hold): starting value, bounds, frozen flag."""

    name: str
    """Configuration key, ``section.field`` (e.g. ``body_hydro.lift_coefficient``)."""
    initial: float
    lower: float = -math.inf
    upper: float = math.inf
    frozen: bool = False
    """Held at ``initial`` (applied to every simulation, not fitted)."""
    scale: float | None = None
    """Typical magnitude; the optimiser works on ``value / scale`` (default ``|initial|``)."""
    label: str | None = None

    def __post_init__(self) -> None:

        check_key(self.name)
        for attr in ("initial", "lower", "upper"):
            v = getattr(self, attr)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
                raise ValueError(f"parameter {self.name}: {attr} must be a number, got {shown(v)}")
        if not math.isfinite(self.initial):
            raise ValueError(f"parameter {self.name}: initial must be finite, got "
                             f"{shown(self.initial)}")
        if not self.lower < self.upper:
            raise ValueError(f"parameter {self.name}: lower {shown(self.lower)} must be below "
                             f"upper {shown(self.upper)}")
        if not self.lower <= self.initial <= self.upper:
            raise ValueError(f"parameter {self.name}: initial {shown(self.initial)} is outside "
                             f"[{shown(self.lower)}, {shown(self.upper)}]")
        if self.scale is not None and not (math.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"parameter {self.name}: scale must be > 0, got {shown(self.scale)}")

    @property
    def display(self) -> str:
        return self.label or LABELS.get(self.name, self.name)

    @property
    def typical(self) -> float:
        if self.scale is not None:
            return float(self.scale)
        if self.initial != 0:
            return abs(float(self.initial))
        if math.isfinite(self.upper - self.lower):
            return float(self.upper - self.lower)
        return 1.0

    @property
    def log_sampling(self) -> bool:
        """Global starts sample log-uniformly when the bounds span a decade or more above 0."""
        return self.lower > 0 and math.isfinite(self.upper) and self.upper / self.lower >= 10


@dataclass
class FitResult:
    """The outcome of one fit stage."""

    stage: str
    method: str
    estimates: list[Estimate]
    free: list[str]
    covariance: np.ndarray
    correlation: np.ndarray
    cost: float
    initial_cost: float
    n_residuals: int
    n_simulations: int
    wall_s: float
    identifiability: Identifiability
    groups: dict[str, dict[str, float]]
    experiments: list[dict[str, Any]]
    confidence: float
    success: bool
    message: str
    warnings: list[str] = field(default_factory=list)
    upstream: list[str] = field(default_factory=list)
    """Upstream parameters whose uncertainty the intervals include."""
    residuals: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    jacobian: np.ndarray = field(default_factory=lambda: np.empty((0, 0)), repr=False)

    @property
    def values(self) -> dict[str, float]:
        """Every parameter of the stage (fitted and frozen): ``{config key: value}``."""
        return {e.name: e.value for e in self.estimates}

    def estimate(self, key: str) -> Estimate:
        """The estimate of ``key`` (a configuration key or a label such as ``"C_L"``)."""
        for e in self.estimates:
            if key in (e.name, e.label):
                return e
        raise KeyError(key)

    def to_dict(self) -> dict[str, Any]:
        return {
            "stage": self.stage, "method": self.method,
            "estimates": [e.to_dict() for e in self.estimates], "free": self.free,
            "correlation": self.correlation.tolist(), "cost": self.cost,
            "initial_cost": self.initial_cost, "n_residuals": self.n_residuals,
            "n_simulations": self.n_simulations, "wall_s": self.wall_s,
            "identifiability": self.identifiability.to_dict(), "groups": self.groups,
            "experiments": self.experiments, "confidence": self.confidence,
            "success": self.success, "message": self.message, "warnings": self.warnings,
            "upstream": self.upstream,
        }


# --------------------------------------------------------------------------- the fit

class _ScaledResiduals:
    """FitParameter vectors (scaled) -> residual vectors, cached, batched, counted."""

    def __init__(self, problem: SwimProblem, evaluator: Evaluator, free: Sequence[FitParameter],
                 fixed: Mapping[str, float]) -> None:
        self.problem = problem
        self.evaluator = evaluator
        self.free = list(free)
        self.fixed = dict(fixed)
        self.scale = np.array([p.typical for p in free])
        self.cache: dict[bytes, tuple[np.ndarray, list[dict[str, Any]]]] = {}
        self.best: tuple[float, np.ndarray] | None = None
        self.best_sims: list[Any] = []
        self.history: list[float] = []

    def store(self, u: np.ndarray, r: np.ndarray, infos: list[dict[str, Any]],
              sims: list[Any]) -> None:
        key = np.asarray(u, dtype=np.float64).tobytes()
        self.cache[key] = (r, infos)
        cost = 0.5 * float(r @ r)
        self.history.append(cost)
        if self.best is None or cost < self.best[0]:
            self.best = (cost, np.array(u, dtype=np.float64))
            self.best_sims = list(sims)

    def values(self, u: np.ndarray) -> dict[str, float]:
        return {**self.fixed, **{p.name: float(x * s) for p, x, s in
                                 zip(self.free, u, self.scale)}}

    def batch(self, us: Sequence[np.ndarray]) -> list[np.ndarray]:
        todo = []
        for u in us:
            key = np.asarray(u, dtype=np.float64).tobytes()
            if key not in self.cache and key not in [k for k, _ in todo]:
                todo.append((key, u))
        if todo:
            results = self.problem.evaluate(self.evaluator, [self.values(u) for _, u in todo])
            for (_key, u), (r, infos, sims) in zip(todo, results):
                self.store(u, r, infos, sims)
        return [self.cache[np.asarray(u, dtype=np.float64).tobytes()][0] for u in us]

    def info(self, u: np.ndarray) -> list[dict[str, Any]]:
        self.batch([u])
        return self.cache[np.asarray(u, dtype=np.float64).tobytes()][1]

    def cost(self, u: np.ndarray) -> float:
        r = self.batch([u])[0]
        return 0.5 * float(r @ r)


def _jacobian(obj: _ScaledResiduals, u: np.ndarray, lb: np.ndarray, ub: np.ndarray, step: float,
              central: bool) -> np.ndarray:
    h = step * np.maximum(np.abs(u), 0.1)
    points, plan = [], []
    for j in range(u.size):
        up_ok = u[j] + h[j] <= ub[j]
        dn_ok = u[j] - h[j] >= lb[j]
        e = np.zeros_like(u)
        e[j] = h[j]
        if central and up_ok and dn_ok:
            points += [u + e, u - e]
            plan.append(("c", len(points) - 2))
        elif up_ok:
            points.append(u + e)
            plan.append(("f", len(points) - 1))
        else:
            points.append(u - e)
            plan.append(("b", len(points) - 1))
    rs = obj.batch([u] + points)
    f0, rs = rs[0], rs[1:]
    jac = np.empty((f0.size, u.size))
    for j, (how, k) in enumerate(plan):
        if how == "c":
            jac[:, j] = (rs[k] - rs[k + 1]) / (2 * h[j])
        elif how == "f":
            jac[:, j] = (rs[k] - f0) / h[j]
        else:
            jac[:, j] = (f0 - rs[k]) / h[j]
    return jac


def _check_setup(parameters: Sequence[FitParameter], method: FitMethod,
                 stage: str) -> list[FitParameter]:
    """The free parameters; ValueError for an unusable set-up (see :func:`fit_parameters`)."""
    if not isinstance(method, (Multistart, DifferentialEvolution, Local)):
        raise ValueError(f"method: must be Multistart, DifferentialEvolution or Local, got "
                         f"{shown(method)}")
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise ValueError(f"parameters: {sorted({n for n in names if names.count(n) > 1})[0]} "
                         "is listed twice")
    free = [p for p in parameters if not p.frozen]
    if not free:
        raise ValueError(f"stage {shown(stage)}: every parameter is frozen; nothing to fit")
    method.check_cost(len(free))
    if method.needs_bounds:
        for p in free:
            if not (math.isfinite(p.lower) and math.isfinite(p.upper)):
                raise ValueError(f"parameter {p.name}: method {shown(method.name)} needs finite "
                                 "lower and upper bounds")
    return free


def _refine(obj: _ScaledResiduals, evaluator: Evaluator, candidates: Sequence[np.ndarray],
            bounds: tuple[np.ndarray, np.ndarray], *, stage: str, fd_step: float,
            max_nfev: int, ftol: float, xtol: float) -> tuple[np.ndarray, Any]:
    """Step 2: least squares from every candidate; ``(best point, its solver result)``,
    never worse than the best point seen on the way."""
    from scipy.optimize import least_squares

    lb, ub = bounds
    best_sol = None
    for k, uc in enumerate(candidates):
        evaluator.set_description(f"{stage}: least squares {k + 1}/{len(candidates)}")
        uc = np.clip(uc, lb, ub)

        def fun(u: np.ndarray) -> np.ndarray:
            return obj.batch([u])[0]

        def jac(u: np.ndarray) -> np.ndarray:
            return _jacobian(obj, u, lb, ub, fd_step, central=False)

        sol = least_squares(fun, uc, jac=jac, bounds=(lb, ub), method="trf",
                            x_scale=1.0, ftol=ftol, xtol=xtol, gtol=1e-10,
                            max_nfev=max_nfev)
        if best_sol is None or sol.cost < best_sol.cost:
            best_sol = sol
    if best_sol is None:  # pragma: no cover - candidates always holds the initial point
        raise RuntimeError("no candidate to refine")
    u_best = np.asarray(best_sol.x)
    if obj.best is not None and obj.best[0] < obj.cost(u_best) * (1 - 1e-12):
        u_best = obj.best[1]  # never report worse than the best point seen
    return u_best, best_sol


def _noise_floors(obj: _ScaledResiduals, evaluator: Evaluator, problem: SwimProblem,
                  u_best: np.ndarray) -> dict[str, float]:
    """Measurement-noise floors (variances) of the radius/speed groups, from the best
    point's simulations."""
    floors: dict[str, float] = {}
    if any(k == "scalar" for k in problem.group_kind.values()):
        sims_best = obj.best_sims if obj.best is not None and np.array_equal(
            obj.best[1], u_best) else evaluator.run(problem.configs([obj.values(u_best)]))
        noise = problem.scalar_noise(sims_best)
        for g, ses in noise.items():
            ses = [s for s in ses if math.isfinite(s)]
            if ses:
                floors[g] = float(np.mean(np.square(ses)))
    return floors


def _propagate_upstream(obj: _ScaledResiduals, evaluator: Evaluator, problem: SwimProblem,
                        u_best: np.ndarray, jac_p: np.ndarray, cov: np.ndarray,
                        upstream: Mapping[str, tuple[float, float]] | None, stage: str
                        ) -> tuple[np.ndarray, list[str]]:
    """Step 4: add the uncertainty of upstream estimates, ``G diag(se^2) G^T``; returns the
    covariance and the upstream keys used."""
    if not upstream:
        return cov, []
    evaluator.set_description(f"{stage}: upstream uncertainty")
    base_values = obj.values(u_best)
    ups = [(k, float(v), float(e)) for k, (v, e) in upstream.items()
           if k not in base_values and math.isfinite(e) and e > 0]
    if not ups:
        return cov, []
    pts = []
    for k, v, e in ups:
        pts += [{**base_values, k: v + e}, {**base_values, k: v - e}]
    res = problem.evaluate(evaluator, pts)
    j_up = np.column_stack([(res[2 * i][0] - res[2 * i + 1][0]) / (2 * e)
                            for i, (_k, _v, e) in enumerate(ups)])
    gain = -np.linalg.pinv(jac_p.T @ jac_p) @ (jac_p.T @ j_up)
    cov = cov + gain @ np.diag([e * e for _k, _v, e in ups]) @ gain.T
    return cov, [k for k, _v, _e in ups]


def _estimates(parameters: Sequence[FitParameter], values: np.ndarray, se: np.ndarray,
               se_data: np.ndarray, u_best: np.ndarray,
               bounds: tuple[np.ndarray, np.ndarray], q: float
               ) -> tuple[list[Estimate], list[str]]:
    """Step 5: one :class:`Estimate` per parameter (frozen ones as given) and the warnings of
    estimates at a bound."""
    lb, ub = bounds
    estimates: list[Estimate] = []
    msgs: list[str] = []
    j = 0
    for p in parameters:
        if p.frozen:
            estimates.append(Estimate(p.name, p.display, p.initial, math.nan,
                                      (math.nan, math.nan), p.initial, p.lower, p.upper,
                                      True, False))
            continue
        v, s = float(values[j]), float(se[j])
        s_data = float(se_data[j])
        at_bound = bool(np.isclose(u_best[j], lb[j], rtol=0, atol=1e-6 * max(1, abs(lb[j])))
                        or np.isclose(u_best[j], ub[j], rtol=0,
                                      atol=1e-6 * max(1, abs(ub[j]))))
        if at_bound:
            msgs.append(f"{p.display}: at its bound ({v:.6g}); its interval assumes an "
                        "interior optimum and is not valid")
        estimates.append(Estimate(p.name, p.display, v, s, (v - q * s, v + q * s),
                                  p.initial, p.lower, p.upper, False, at_bound, s_data))
        j += 1
    return estimates, msgs


def fit_parameters(problem: SwimProblem, parameters: Sequence[FitParameter], *,
                   method: FitMethod | None = None, evaluator: Evaluator | None = None,
                   seed: int = 0, fd_step: float = 5e-3, max_nfev: int = 40,
                   ftol: float = 1e-7, xtol: float = 1e-5, confidence: float = 0.95,
                   stage: str = "fit", upstream: Mapping[str, tuple[float, float]] | None = None,
                   limits: IdentifiabilityLimits | None = None,
                   warn: bool = True) -> FitResult:
    """Fit the free ``parameters`` to the experiments of ``problem`` (module docstring).

    ``method``: where the least squares start (:class:`Multistart`, the default
    ``Multistart()``, :class:`DifferentialEvolution` or :class:`Local`, of
    :mod:`~foldfin.identification.fit_methods`); ``seed`` seeds its random draws.
    ``fd_step``: relative finite-difference step. ``max_nfev``: residual evaluations per local
    refinement (Jacobians not counted); ``ftol``, ``xtol``: least squares' relative tolerances
    on the cost and the step. The evaluator (created with all cores if None) runs the
    simulations. ``upstream``: ``{config key: (value, standard error)}`` of parameters an
    earlier stage fixed (bench, drop test); their uncertainty is propagated into the
    intervals, ``G diag(se^2) G^T`` with ``G = -(J^T J)^-1 J^T J_up`` from central differences
    of one standard error (two-step estimator). ``limits``: where the identifiability
    diagnostics warn (default ``IdentifiabilityLimits()``; ``warn=False`` keeps them in the
    result only). Raises ValueError for an unusable set-up (nothing free, a global start
    without finite bounds, an unknown method).

    The steps: the initial simulations, (1) the method's starting points, (2) the local least
    squares, (3) the covariance at the optimum with measurement-noise floors, (4) the upstream
    uncertainty, (5) the estimates with their intervals and identifiability.
    """
    from scipy.stats import t as student_t

    method = Multistart() if method is None else method
    limits = IdentifiabilityLimits() if limits is None else limits
    free = _check_setup(parameters, method, stage)
    own = evaluator is None
    evaluator = evaluator or Evaluator()
    start_sims = evaluator.n_simulations
    t_start = time.perf_counter()
    try:
        fixed = {p.name: p.initial for p in parameters if p.frozen}
        obj = _ScaledResiduals(problem, evaluator, free, fixed)
        scale = obj.scale
        u0 = np.array([p.initial for p in free]) / scale
        bounds = (np.array([p.lower for p in free]) / scale,
                  np.array([p.upper for p in free]) / scale)
        evaluator.set_description(f"{stage}: initial simulations")
        sims0 = problem.prepare(evaluator, obj.values(u0))
        r0, infos0 = problem.residuals(sims0)
        obj.store(u0, r0, infos0, sims0)
        initial_cost = obj.cost(u0)

        candidates = method.starting_points(
            obj, free, u0, bounds, initial_cost, seed=seed,
            describe=lambda text: evaluator.set_description(f"{stage}: {text}"))
        u_best, best_sol = _refine(obj, evaluator, candidates, bounds, stage=stage,
                                   fd_step=fd_step, max_nfev=max_nfev, ftol=ftol, xtol=xtol)

        # (3) confidence at the optimum
        evaluator.set_description(f"{stage}: Jacobian at the optimum")
        jac_u = _jacobian(obj, u_best, bounds[0], bounds[1], fd_step, central=True)
        r_best = obj.batch([u_best])[0]
        jac_p = jac_u / scale[None, :]
        floors = _noise_floors(obj, evaluator, problem, u_best)
        cov, var, groups = covariance_from_jacobian(jac_p, r_best, problem.labels,
                                                    problem.group_kind, floors)
        values = u_best * scale
        se_data = np.sqrt(np.clip(np.diag(cov), 0, None))
        cov, upstream_used = _propagate_upstream(obj, evaluator, problem, u_best, jac_p, cov,
                                                 upstream, stage)
        se = np.sqrt(np.clip(np.diag(cov), 0, None))
        n_res, n_free = r_best.size, len(free)
        q = float(student_t.ppf(0.5 + confidence / 2, max(n_res - n_free, 1)))
        ident = identifiability(jac_p, np.sqrt(var), values, [p.display for p in free], cov,
                                limits=limits, warn=warn)
        estimates, bound_msgs = _estimates(parameters, values, se, se_data, u_best, bounds, q)
        experiments = _experiment_table(problem, obj.info(u_best), r_best)
        return FitResult(
            stage=stage, method=method.name, estimates=estimates, free=[p.name for p in free],
            covariance=cov, correlation=ident.correlation, cost=0.5 * float(r_best @ r_best),
            initial_cost=initial_cost, n_residuals=n_res,
            n_simulations=evaluator.n_simulations - start_sims,
            wall_s=time.perf_counter() - t_start, identifiability=ident, groups=groups,
            experiments=experiments, confidence=confidence, success=bool(best_sol.success),
            message=str(best_sol.message), warnings=[*ident.warnings, *bound_msgs],
            upstream=upstream_used, residuals=r_best, jacobian=jac_p)
    finally:
        if own:
            evaluator.close()


def _experiment_table(problem: SwimProblem, infos: Sequence[dict[str, Any]],
                      resid: np.ndarray) -> list[dict[str, Any]]:
    labels = np.asarray(problem.labels)
    rows = []
    for setup, info in zip(problem.setups, infos):
        exp = setup.experiment
        row: dict[str, Any] = {"experiment": exp.name, "mode": exp.mode,
                               "frequency_hz": exp.frequency, "window_s": list(setup.window),
                               "offsets_s": {**setup.clock_offsets, **info.get("offsets", {})}}
        if setup.measured is not None:
            row["radius_measured_m"] = setup.measured.radius
            row["speed_measured_m_s"] = setup.measured.speed
            summary = info.get("summary")
            row["radius_model_m"] = summary.radius if summary is not None else math.nan
            row["speed_model_m_s"] = summary.speed if summary is not None else math.nan
        for block in setup.blocks:
            for c in block.channels:
                g = f"{block.kind}:{exp.name}:{c}"
                rg = resid[labels == g]
                row[f"nrmse_{c}"] = float(math.sqrt(float(rg @ rg)) / block.weight)
        rows.append(row)
    return rows
