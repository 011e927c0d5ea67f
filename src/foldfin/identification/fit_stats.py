"""The statistics of a least-squares fit: covariance, intervals' inputs, identifiability.

Pure linear algebra on a Jacobian and its residuals; no simulator.

* Confidence (:func:`covariance_from_jacobian`): at the optimum a Jacobian ``J`` gives the
  linearised covariance ``A^-1 B A^-1`` with ``A = J^T J`` and ``B = J^T diag(sigma_i^2) J``
  (the "sandwich", valid for any choice of weights): each residual group (radius, speed, each
  hinge channel of each experiment) gets its own noise variance ``sigma_g^2 = SSR_g / (n_g -
  h_g)``, ``h_g`` the group's share of the hat-matrix trace; time-series groups are inflated
  by ``(1 + rho)/(1 - rho)`` for their lag-1 autocorrelation ``rho``; a group's variance can
  be floored (the swim fit floors radius and speed by the camera's measurement noise).
* Identifiability (:func:`identifiability`): zero-sensitivity parameters, relative standard
  errors above :attr:`IdentifiabilityLimits.max_rel_se`, correlations above ``max_corr`` and
  a condition number of the noise-weighted, column-normalised Jacobian above
  ``max_condition`` each raise an :class:`IdentifiabilityWarning` saying which parameters and
  why.
* :class:`Estimate`: a fitted (or frozen) parameter with its standard error and interval.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.formats.text import shown

__all__ = [
    "Estimate",
    "Identifiability",
    "IdentifiabilityLimits",
    "IdentifiabilityWarning",
    "covariance_from_jacobian",
    "identifiability",
]


class IdentifiabilityWarning(UserWarning):
    """A fitted parameter (or a combination of them) is not determined by the data."""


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




@dataclass(frozen=True)
class IdentifiabilityLimits:
    """Where :func:`identifiability` starts to warn (FIT.toml ``[fit]``)."""

    max_rel_se: float = 0.5
    """Largest relative standard error ``se / |value|`` of a determined parameter (> 0)."""
    max_corr: float = 0.95
    """Largest absolute correlation of two determined parameters, in (0, 1]."""
    max_condition: float = 1e4
    """Largest condition number of the scaled Jacobian (>= 1)."""

    def __post_init__(self) -> None:
        for name, ok, need in (("max_rel_se", lambda v: v > 0, "> 0"),
                               ("max_corr", lambda v: 0 < v <= 1, "in (0, 1]"),
                               ("max_condition", lambda v: v >= 1, ">= 1")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or not ok(value):
                raise ValueError(f"{name}: must be a number {need}, got {shown(value)}")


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
                    names: Sequence[str], cov: np.ndarray, *,
                    limits: IdentifiabilityLimits = IdentifiabilityLimits(),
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
        if cond_live > limits.max_condition and len(live_names) > 1:
            combo = " ".join(f"{v:+.2f} {n}" for n, v in weakest.items() if abs(v) > 0.2)
            msgs.append(f"ill-conditioned: condition number {cond_live:.3g} of the scaled "
                        f"Jacobian; the data barely fix the combination {combo} (relative "
                        "changes)")
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    rel = {n: (float(se[j] / mag[j]) if math.isfinite(se[j]) else math.inf)
           for j, n in enumerate(names)}
    for j, n in enumerate(names):
        if not zero[j] and rel[n] > limits.max_rel_se:
            msgs.append(f"{n}: not identifiable from these data: relative standard error "
                        f"{100 * rel[n]:.0f} % (a flat direction of the objective)")
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, 1.0)
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            c = corr[a, b]
            if np.isfinite(c) and abs(c) > limits.max_corr:
                msgs.append(f"{names[a]} and {names[b]} are collinear (correlation {c:+.3f}): "
                            "the data fix mainly a combination of them")
    if warn:
        for m in msgs:
            warnings.warn(m, IdentifiabilityWarning, stacklevel=3)
    return Identifiability(names, sv, cond, rel, corr, weakest, msgs)

