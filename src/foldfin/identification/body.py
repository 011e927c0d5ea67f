"""Body coefficients (Sec. 4.4): the drop-test drag fit and the added masses of a spheroid.

Added masses (Table II): the hull is approximated by a prolate spheroid of semi-axes a > b
(Lamb, *Hydrodynamics*, art. 373; Lamb, "The inertia-coefficients of an ellipsoid moving in
fluid", ARC R&M 623, 1918). With ``e = sqrt(1 - b^2/a^2)``::

    alpha0 = 2 (1 - e^2) / e^3 (1/2 ln((1+e)/(1-e)) - e)
    beta0  = 1/e^2 - (1 - e^2) / (2 e^3) ln((1+e)/(1-e))
    k1 = alpha0 / (2 - alpha0)                       (axial, surge)
    k2 = beta0 / (2 - beta0)                         (transverse, sway)
    k' = e^4 (beta0 - alpha0) / ((2 - e^2) (2 e^2 - (2 - e^2)(beta0 - alpha0)))   (yaw)

    m_x = k1 m_d,  m_y = k2 m_d,  J_z = k' I_d,
    m_d = rho (4/3) pi a b^2,  I_d = m_d (a^2 + b^2) / 5.

The k-factors are :func:`foldfin.model.spatial.added_mass.lamb_k_factors` (their one owner,
with the sphere's limit), here under the name ``spheroid_k_factors``.

Drop test: the body (mass m, surge added mass m_x) is pulled through still water by a mass M
falling in air over a pulley (massless, frictionless; inextensible rope)::

    (m + m_x + M) dv/dt = M g - 1/2 rho S C_D v^2,      v(t0) = 0, x(t0) = x0,

whose solution is ``x = x0 + v_t tau ln cosh((t - t0)/tau)`` with the terminal speed
``v_t = sqrt(2 M g / (rho S C_D))`` and ``tau = (m + m_x + M) v_t / (M g)``. The whole record
x(t) is fitted by least squares in (C_D, t0, x0); the standard error of C_D comes from the
Jacobian at the optimum, ``s^2 (J^T J)^-1`` with ``s^2 = SSR / (n - 3)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.formats.text import shown
from foldfin.identification.record_format import RecordError
from foldfin.model.spatial.added_mass import lamb_k_factors as spheroid_k_factors

__all__ = [
    "LAMB_TABLE",
    "AddedMass",
    "DropFit",
    "drop_position",
    "fit_drop_test",
    "spheroid_added_mass",
    "spheroid_k_factors",
]

LAMB_TABLE: tuple[tuple[float, float, float, float], ...] = (
    # (a/b, k1, k2, k') as tabulated by Lamb (R&M 623, 1918; Hydrodynamics art. 373); Lamb
    # chose the axis ratios so that no interpolation was needed, hence 4.99, 6.01, ...
    (1.00, 0.500, 0.500, 0.000),
    (1.50, 0.305, 0.621, 0.094),
    (2.00, 0.209, 0.702, 0.240),
    (2.51, 0.156, 0.763, 0.367),
    (2.99, 0.122, 0.803, 0.465),
    (3.99, 0.082, 0.860, 0.608),
    (4.99, 0.059, 0.895, 0.701),
    (6.01, 0.045, 0.918, 0.764),
    (6.97, 0.036, 0.933, 0.805),
    (8.01, 0.029, 0.945, 0.840),
    (9.02, 0.024, 0.954, 0.865),
    (9.97, 0.021, 0.960, 0.883),
)
"""Lamb's k-factors of a prolate spheroid against its axis ratio a/b (3 decimals)."""


@dataclass(frozen=True)
class AddedMass:
    """Added masses of a prolate spheroid (Eq. 11): surge m_x, sway m_y (kg), yaw J_z (kg m^2)."""

    m_x: float
    m_y: float
    j_z: float
    k1: float
    k2: float
    k_rot: float
    displaced_mass: float
    displaced_inertia: float
    a: float
    b: float
    density: float

    def overrides(self) -> dict[str, float]:
        """``body_hydro.added_mass_x/_y`` and ``body_hydro.added_inertia_z`` for a Config."""
        return {"body_hydro.added_mass_x": self.m_x, "body_hydro.added_mass_y": self.m_y,
                "body_hydro.added_inertia_z": self.j_z}


def spheroid_added_mass(a: float, b: float, density: float = 1000.0) -> AddedMass:
    """m_x = k1 m_d, m_y = k2 m_d, J_z = k' I_d of the spheroid (a, b) in fluid of ``density``."""
    k1, k2, kr = spheroid_k_factors(a, b)
    m_d = density * 4.0 / 3.0 * math.pi * a * b * b
    i_d = m_d * (a * a + b * b) / 5.0
    return AddedMass(k1 * m_d, k2 * m_d, kr * i_d, k1, k2, kr, m_d, i_d, a, b, density)


# --------------------------------------------------------------------------- drop test

def drop_position(t: Any, drag_coefficient: float, t0: float, x0: float, *, falling_mass: float,
                  body_mass: float, added_mass: float, wetted_area: float,
                  density: float = 1000.0, gravity: float = 9.81) -> np.ndarray:
    """Body position of the drop-test model (module docstring); ``x0`` before the release."""
    t = np.asarray(t, dtype=np.float64)
    m_tot = body_mass + added_mass + falling_mass
    cd = max(float(drag_coefficient), 1e-12)
    vt = math.sqrt(2 * falling_mass * gravity / (density * wetted_area * cd))
    tau = m_tot * vt / (falling_mass * gravity)
    s = np.maximum(t - t0, 0.0) / tau
    # ln cosh s, overflow-safe
    lncosh = s + np.log1p(np.exp(-2 * s)) - math.log(2.0)
    return x0 + vt * tau * lncosh


@dataclass(frozen=True)
class DropFit:
    """The fitted drop test."""

    drag_coefficient: float
    drag_coefficient_se: float
    ci95: tuple[float, float]
    release_time: float
    release_time_se: float
    x0: float
    terminal_speed: float
    time_constant: float
    rms_residual: float
    n: int
    model: dict[str, float] = field(default_factory=dict)
    correlation_cd_t0: float = math.nan


DRAG_BAND = (1e-3, 10.0)
"""The C_D (on the wetted area) a drop test can give: a streamlined hull is near 0.002-0.05,
a bluff plate near 1-2; outside this band a unit is wrong."""


def fit_drop_test(t: Any, x: Any, *, falling_mass: float, body_mass: float,
                  added_mass: float, wetted_area: float, density: float = 1000.0,
                  gravity: float = 9.81, drag_guess: float | None = None,
                  where: str = "drop test", check: bool = True) -> DropFit:
    """Least-squares fit of the whole drop-test record ``x(t)`` (m) for (C_D, t0, x0).

    The release ``t0`` is initialised where the body starts to move (the first sample a few
    noise levels from the resting position), C_D from the mean acceleration of the last third;
    the interval is ``C_D +- t_{0.975, n-3} se``. A fitted C_D outside
    :data:`DRAG_BAND` is refused (:class:`RecordError`, one line naming ``where``) unless
    ``check`` is false: a wrong unit of the positions, the time, a mass or the area gives
    values such as 3e-83 or 4e4, which no body has.
    """
    from scipy.optimize import least_squares
    from scipy.stats import t as student_t

    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    if t.size != x.size or t.size < 10:
        raise ValueError("drop test: need matching time and position arrays of >= 10 samples")
    for name, value in (("falling_mass", falling_mass), ("body_mass", body_mass),
                        ("wetted_area", wetted_area), ("density", density),
                        ("gravity", gravity)):
        if not value > 0:
            raise ValueError(f"drop test: {name} must be > 0, got {shown(value)}")
    if x[-1] < x[0]:
        x = -x  # the body may move towards smaller x in the camera frame
        sign = -1.0
    else:
        sign = 1.0
    model = dict(falling_mass=falling_mass, body_mass=body_mass, added_mass=added_mass,
                 wetted_area=wetted_area, density=density, gravity=gravity)
    noise = float(np.std(np.diff(x[: max(5, x.size // 10)]))) + 1e-12
    moving = np.flatnonzero(np.abs(x - x[0]) > 5 * noise + 1e-9)
    t0_guess = float(t[max(int(moving[0]) - 1, 0)]) if moving.size else float(t[0])
    if drag_guess is None:
        # terminal-ish speed over the last third -> C_D
        n3 = max(3, x.size // 3)
        v_end = float(np.polyfit(t[-n3:], x[-n3:], 1)[0])
        drag_guess = 2 * falling_mass * gravity / (density * wetted_area * max(v_end, 1e-3) ** 2)
        drag_guess = float(np.clip(drag_guess, 1e-4, 10.0))

    def resid(p):
        return drop_position(t, math.exp(p[0]), p[1], p[2], **model) - x

    p0 = np.array([math.log(drag_guess), t0_guess, float(x[0])])
    sol = least_squares(resid, p0, method="lm", x_scale=[1.0, 0.1, 0.01])
    n = x.size
    r = sol.fun
    s2 = float(r @ r) / (n - 3)
    jac = sol.jac.copy()
    cd = math.exp(sol.x[0])
    jac[:, 0] /= cd  # d/dC_D = d/dlnC_D / C_D
    cov = s2 * np.linalg.pinv(jac.T @ jac)
    se = math.sqrt(max(cov[0, 0], 0.0))
    q = float(student_t.ppf(0.975, n - 3))
    vt = math.sqrt(2 * falling_mass * gravity / (density * wetted_area * cd))
    tau = (body_mass + added_mass + falling_mass) * vt / (falling_mass * gravity)
    corr = cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1]) if cov[0, 0] > 0 and cov[1, 1] > 0 \
        else math.nan
    if check and not DRAG_BAND[0] <= cd <= DRAG_BAND[1]:
        raise RecordError(f"{where}: fitted C_D = {cd:.6g} is outside the physical band "
                          f"[{DRAG_BAND[0]:g}, {DRAG_BAND[1]:g}]; are the units of the "
                          "positions, the time, the masses and the area right? set "
                          "allow_implausible = true in the sidecar to accept it")
    return DropFit(cd, se, (cd - q * se, cd + q * se), float(sol.x[1]),
                   math.sqrt(max(cov[1, 1], 0.0)), sign * float(sol.x[2]), vt, tau,
                   float(np.sqrt(np.mean(r**2))), n, model, float(corr))
