"""Fitting model parameters to free-swimming experiments, with confidence (Secs. 4.4, 5.2).

* :class:`Parameter` -- a configuration key with a starting value, bounds and a frozen flag.
* :func:`fit_parameters` -- one stage: a global start (``"multistart"``: a scrambled Sobol
  sample of the bounds plus the initial point, the best ``refine`` of them refined; ``"de"``:
  scipy's differential evolution with its population evaluated in parallel; ``"local"``: the
  initial point only), then bounded least squares (``scipy.optimize.least_squares``, trust-
  region reflective) with a finite-difference Jacobian whose columns are simulated in
  parallel.
* Confidence: at the optimum a central-difference Jacobian ``J`` gives the linearised
  covariance ``A^-1 B A^-1`` with ``A = J^T J`` and ``B = J^T diag(sigma_i^2) J`` (the
  "sandwich", valid for any choice of weights): each residual group (radius, speed, each hinge
  channel of each experiment) gets its own noise variance ``sigma_g^2 = SSR_g / (n_g - h_g)``,
  ``h_g`` the group's share of the hat-matrix trace; time-series groups are inflated by
  ``(1 + rho)/(1 - rho)`` for their lag-1 autocorrelation ``rho``; radius and speed are floored
  by the measurement noise of the camera (:meth:`SwimProblem.scalar_noise`). Intervals are
  ``value +- t_{(1+c)/2, n-p} se``.
* Identifiability (:func:`identifiability`): zero-sensitivity parameters, relative standard
  errors above ``max_rel_se``, correlations above ``max_corr`` and a condition number of the
  noise-weighted, column-normalised Jacobian above ``max_condition`` each raise an
  :class:`IdentifiabilityWarning` saying which parameters and why.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.config.files import check_key
from foldfin.formats.text import shown
from foldfin.identification.evaluate import Evaluator
from foldfin.identification.swim import SwimProblem

__all__ = [
    "LABELS",
    "Estimate",
    "FitResult",
    "Identifiability",
    "IdentifiabilityWarning",
    "Parameter",
    "covariance_from_jacobian",
    "fit_parameters",
    "identifiability",
]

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


class IdentifiabilityWarning(UserWarning):
    """A fitted parameter (or a combination of them) is not determined by the data."""


@dataclass(frozen=True)
class Parameter:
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


@dataclass(frozen=True)
class Estimate:
    """A fitted (or frozen) parameter with its standard error and confidence interval."""

    name: str
    label: str
    value: float
    se: float
    ci: tuple[float, float]
    initial: float
    lower: float
    upper: float
    frozen: bool
    at_bound: bool
    se_data: float = math.nan
    """Standard error from the data of this stage alone (``se`` adds the upstream stages')."""

    @property
    def rel_se(self) -> float:
        return self.se / abs(self.value) if self.value != 0 else math.inf

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "label": self.label, "value": self.value, "se": self.se,
                "ci_low": self.ci[0], "ci_high": self.ci[1], "initial": self.initial,
                "lower": self.lower, "upper": self.upper, "frozen": self.frozen,
                "at_bound": self.at_bound, "se_data": self.se_data}


@dataclass
class Identifiability:
    """How well the data determine the free parameters."""

    names: list[str]
    singular_values: np.ndarray
    condition_number: float
    relative_se: dict[str, float]
    correlation: np.ndarray
    weakest_direction: dict[str, float]
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"names": self.names, "singular_values": self.singular_values.tolist(),
                "condition_number": self.condition_number, "relative_se": self.relative_se,
                "correlation": self.correlation.tolist(),
                "weakest_direction": self.weakest_direction, "warnings": list(self.warnings)}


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


# --------------------------------------------------------------------------- statistics

def covariance_from_jacobian(jac: np.ndarray, resid: np.ndarray, labels: Sequence[str],
                             group_kind: Mapping[str, str],
                             floors: Mapping[str, float] | None = None,
                             ) -> tuple[np.ndarray, np.ndarray, dict[str, dict[str, float]]]:
    """Sandwich covariance of a weighted least-squares estimate (module docstring).

    ``jac`` (n, p) in parameter units, ``resid`` (n,), ``labels[i]`` the group of residual i,
    ``group_kind[g]`` ``"series"`` or ``"scalar"``, ``floors[g]`` a lower bound on the group's
    residual variance. Returns ``(covariance, per-residual variance, group table)``.
    Directions the Jacobian does not see at all get infinite variance.
    """
    jac = np.asarray(jac, dtype=np.float64)
    resid = np.asarray(resid, dtype=np.float64)
    n, p = jac.shape
    labels = np.asarray(labels)
    floors = dict(floors or {})
    u, s, vt = np.linalg.svd(jac, full_matrices=False)
    tol = s[0] * max(n, p) * np.finfo(float).eps if s.size and s[0] > 0 else 0.0
    rank = s > tol
    lev = np.sum(u[:, rank] ** 2, axis=1)
    var = np.empty(n)
    table: dict[str, dict[str, float]] = {}
    for g in dict.fromkeys(labels.tolist()):
        idx = np.flatnonzero(labels == g)
        rg = resid[idx]
        ssr = float(rg @ rg)
        dof = float(idx.size - lev[idx].sum())
        s2 = ssr / dof if dof >= 0.5 else math.nan
        inflation = 1.0
        if group_kind.get(g) == "series" and idx.size > 3 and ssr > 0:
            rho = float(rg[:-1] @ rg[1:]) / ssr
            if rho > 0:
                inflation = float(min((1 + rho) / (1 - rho) if rho < 1 else 1e3, 1e3))
        floor = floors.get(g, math.nan)
        if math.isnan(s2) and math.isnan(floor):
            s2_used = ssr / max(idx.size, 1)
        else:
            s2_used = float(np.nanmax([s2, floor]))
        var[idx] = s2_used * inflation
        table[g] = {"n": int(idx.size), "rms": math.sqrt(ssr / max(idx.size, 1)),
                    "dof": dof, "sigma": math.sqrt(s2_used), "floor": math.sqrt(floor)
                    if floor == floor else math.nan, "inflation": inflation}
    # A^-1 B A^-1 in the SVD basis: J = U S V^T, A^-1 = V S^-2 V^T
    sinv = np.zeros_like(s)
    sinv[rank] = 1.0 / s[rank]
    ju = u * sinv  # J A^-1 ... = U S^-1 (n, p) restricted to rank
    b = (ju * var[:, None]).T @ ju  # S^-1 U^T diag(var) U S^-1
    cov = vt.T @ b @ vt
    if not rank.all():
        null = vt[~rank]
        touched = np.any(np.abs(null) > 1e-8, axis=0)
        for j in np.flatnonzero(touched):
            cov[j, :] = np.nan
            cov[:, j] = np.nan
            cov[j, j] = math.inf
    return cov, var, table


def identifiability(jac: np.ndarray, sigma: np.ndarray, values: Sequence[float],
                    names: Sequence[str], cov: np.ndarray, *, max_rel_se: float = 0.5,
                    max_corr: float = 0.95, max_condition: float = 1e4,
                    warn: bool = True) -> Identifiability:
    """Identifiability diagnostics of a fit (module docstring); warns unless ``warn=False``.

    ``jac`` (n, p) in parameter units; ``sigma`` (n,) the residuals' noise levels; ``values``
    the fitted values (the Jacobian is scaled by them: relative sensitivities).
    """
    jac = np.asarray(jac, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    names = list(names)
    mag = np.where(values != 0, np.abs(values), 1.0)
    jn = jac / np.where(sigma > 0, sigma, 1.0)[:, None] * mag[None, :]
    col = np.linalg.norm(jn, axis=0)
    zero = (col == 0) | (col <= 1e-10 * (col.max() if col.size else 0.0))
    msgs: list[str] = []
    for j in np.flatnonzero(zero):
        msgs.append(f"{names[j]}: not identifiable: the data do not depend on it (zero "
                    "sensitivity); freeze it or add records that see it")
    live = ~zero
    sv = np.array([])
    cond = math.inf if zero.any() else math.nan
    weakest: dict[str, float] = {}
    if live.any():
        jc = jn[:, live] / col[live]
        _, sv, vt = np.linalg.svd(jc, full_matrices=False)
        cond_live = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
        cond = cond_live if not zero.any() else math.inf
        live_names = [n for n, ok in zip(names, live) if ok]
        weakest = {n: float(v) for n, v in zip(live_names, vt[-1])}
        if cond_live > max_condition and len(live_names) > 1:
            combo = " ".join(f"{v:+.2f} {n}" for n, v in weakest.items() if abs(v) > 0.2)
            msgs.append(f"ill-conditioned: condition number {cond_live:.3g} of the scaled "
                        f"Jacobian; the data barely fix the combination {combo} (relative "
                        "changes)")
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    rel = {n: (float(se[j] / mag[j]) if math.isfinite(se[j]) else math.inf)
           for j, n in enumerate(names)}
    for j, n in enumerate(names):
        if not zero[j] and rel[n] > max_rel_se:
            msgs.append(f"{n}: not identifiable from these data: relative standard error "
                        f"{100 * rel[n]:.0f} % (a flat direction of the objective)")
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, 1.0)
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            c = corr[a, b]
            if np.isfinite(c) and abs(c) > max_corr:
                msgs.append(f"{names[a]} and {names[b]} are collinear (correlation {c:+.3f}): "
                            "the data fix mainly a combination of them")
    if warn:
        for m in msgs:
            warnings.warn(m, IdentifiabilityWarning, stacklevel=3)
    return Identifiability(names, sv, cond, rel, corr, weakest, msgs)


# --------------------------------------------------------------------------- the fit

class _Objective:
    """Parameter vectors (scaled) -> residual vectors, cached, batched, counted."""

    def __init__(self, problem: SwimProblem, evaluator: Evaluator, free: Sequence[Parameter],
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


def _sobol(free: Sequence[Parameter], n: int, seed: int) -> np.ndarray:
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


def _jacobian(obj: _Objective, u: np.ndarray, lb: np.ndarray, ub: np.ndarray, step: float,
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


def _check_setup(parameters: Sequence[Parameter], method: str, stage: str) -> list[Parameter]:
    """The free parameters; ValueError for an unusable set-up (see :func:`fit_parameters`)."""
    if method not in ("multistart", "de", "local"):
        raise ValueError(f"method: must be 'multistart', 'de' or 'local', got {shown(method)}")
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise ValueError(f"parameters: {sorted({n for n in names if names.count(n) > 1})[0]} "
                         "is listed twice")
    free = [p for p in parameters if not p.frozen]
    if not free:
        raise ValueError(f"stage {shown(stage)}: every parameter is frozen; nothing to fit")
    if method != "local":
        for p in free:
            if not (math.isfinite(p.lower) and math.isfinite(p.upper)):
                raise ValueError(f"parameter {p.name}: method {shown(method)} needs finite lower "
                                 "and upper bounds")
    return free


def _global_start(obj: _Objective, evaluator: Evaluator, free: Sequence[Parameter],
                  u0: np.ndarray, bounds: tuple[np.ndarray, np.ndarray], initial_cost: float,
                  *, method: str, stage: str, starts: int, refine: int, seed: int,
                  de_popsize: int, de_maxiter: int) -> list[np.ndarray]:
    """Step 1: the starting points of the local refinement (scaled units)."""
    if method == "multistart" and starts > 0:
        evaluator.set_description(f"{stage}: {starts} global starts")
        pts = _sobol(free, starts, seed) / obj.scale
        costs = [0.5 * float(r @ r) for r in obj.batch(list(pts))]
        order = np.argsort(costs)
        pool = [(initial_cost, u0)] + [(costs[i], pts[i]) for i in order]
        pool.sort(key=lambda cu: cu[0])
        return [u for _, u in pool[:max(1, refine)]]
    if method == "de":
        from scipy.optimize import differential_evolution

        evaluator.set_description(f"{stage}: differential evolution")

        def mapper(_func: Any, population: Any) -> list[float]:
            return [0.5 * float(r @ r) for r in obj.batch([np.asarray(x)
                                                           for x in population])]

        lb, ub = bounds
        de = differential_evolution(obj.cost, list(zip(lb, ub)), popsize=de_popsize,
                                    maxiter=de_maxiter, seed=seed, workers=mapper,
                                    updating="deferred", polish=False, init="sobol",
                                    tol=1e-3, x0=u0)
        return [np.asarray(de.x)]
    return [u0]


def _refine(obj: _Objective, evaluator: Evaluator, candidates: Sequence[np.ndarray],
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


def _noise_floors(obj: _Objective, evaluator: Evaluator, problem: SwimProblem,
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


def _propagate_upstream(obj: _Objective, evaluator: Evaluator, problem: SwimProblem,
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


def _estimates(parameters: Sequence[Parameter], values: np.ndarray, se: np.ndarray,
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


def fit_parameters(problem: SwimProblem, parameters: Sequence[Parameter], *,
                   evaluator: Evaluator | None = None, method: str = "multistart",
                   starts: int = 8, refine: int = 1, seed: int = 0, fd_step: float = 5e-3,
                   max_nfev: int = 40, ftol: float = 1e-7, xtol: float = 1e-5,
                   confidence: float = 0.95, stage: str = "fit",
                   upstream: Mapping[str, tuple[float, float]] | None = None,
                   de_popsize: int = 5, de_maxiter: int = 8, max_rel_se: float = 0.5,
                   max_corr: float = 0.95, max_condition: float = 1e4,
                   warn: bool = True) -> FitResult:
    """Fit the free ``parameters`` to the experiments of ``problem`` (module docstring).

    ``method``: ``"multistart"`` (``starts`` Sobol points plus the initial one, the best
    ``refine`` refined by least squares), ``"de"`` (differential evolution, ``de_popsize`` x
    n_free individuals for ``de_maxiter`` generations, then least squares) or ``"local"``.
    ``fd_step``: relative finite-difference step. ``max_nfev``: residual evaluations per local
    refinement (Jacobians not counted). The evaluator (created with all cores if None) runs
    the simulations. ``upstream``: ``{config key: (value, standard error)}`` of parameters an
    earlier stage fixed (bench, drop test); their uncertainty is propagated into the
    intervals, ``G diag(se^2) G^T`` with ``G = -(J^T J)^-1 J^T J_up`` from central differences
    of one standard error (two-step estimator). Raises ValueError for an unusable set-up
    (nothing free, a global start without finite bounds, an unknown method).

    The steps: the initial simulations, (1) the global start, (2) the local least squares,
    (3) the covariance at the optimum with measurement-noise floors, (4) the upstream
    uncertainty, (5) the estimates with their intervals and identifiability.
    """
    from scipy.stats import t as student_t

    free = _check_setup(parameters, method, stage)
    own = evaluator is None
    evaluator = evaluator or Evaluator()
    start_sims = evaluator.n_simulations
    t_start = time.perf_counter()
    try:
        fixed = {p.name: p.initial for p in parameters if p.frozen}
        obj = _Objective(problem, evaluator, free, fixed)
        scale = obj.scale
        u0 = np.array([p.initial for p in free]) / scale
        bounds = (np.array([p.lower for p in free]) / scale,
                  np.array([p.upper for p in free]) / scale)
        evaluator.set_description(f"{stage}: initial simulations")
        sims0 = problem.prepare(evaluator, obj.values(u0))
        r0, infos0 = problem.residuals(sims0)
        obj.store(u0, r0, infos0, sims0)
        initial_cost = obj.cost(u0)

        candidates = _global_start(obj, evaluator, free, u0, bounds, initial_cost,
                                   method=method, stage=stage, starts=starts, refine=refine,
                                   seed=seed, de_popsize=de_popsize, de_maxiter=de_maxiter)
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
                                max_rel_se=max_rel_se, max_corr=max_corr,
                                max_condition=max_condition, warn=warn)
        estimates, bound_msgs = _estimates(parameters, values, se, se_data, u_best, bounds, q)
        experiments = _experiment_table(problem, obj.info(u_best), r_best)
        return FitResult(
            stage=stage, method=method, estimates=estimates, free=[p.name for p in free],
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
