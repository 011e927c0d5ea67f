"""The bending panels reduced to their lowest clamped modes (``panel.modes`` > 0).

Each panel's bending angles are constrained to ``beta = Phi_k eta``: ``Phi_k`` the lowest
``k`` mass-normalised modes of the clamped straight panel in air
(:func:`foldfin.model.flexible.segments.panel_modes`, packed at ``F_PHI``), ``eta`` the ``k``
modal coordinates (rad). The constraint is linear with a constant ``Phi_k``, so Kane's method
with the reduced speeds ``(nu_rigid, eta')`` gives the exact constrained equations
``T^T M T (nu_rigid', eta'') = T^T f`` with ``T`` the identity on the rigid robot's speeds
and ``Phi_k`` on each panel's bending rates, and no velocity-product term (Rayleigh-Ritz,
assumed modes: Shabana, *Dynamics of Multibody Systems*, 3rd ed., 2005, ch. 5;
docs/model.md, "Flexible panels", "Choice: the lowest clamped modes"). The engines keep the
joint angles and rates in the state and write ``beta'' = Phi_k eta''``: a state whose bending
angles and rates lie in span(Phi_k) stays there.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foldfin.config.params import MAX_SEGMENTS, Config
from foldfin.model.engine import solve_in_place
from foldfin.model.flexible.packing import F_KEEP, F_N, F_PHI, n_bending
from foldfin.model.flexible.segments import panel_modes, segments
from foldfin.model.layout import FIN_STRIDE, J_THETA_L_DOT, N_BODY, N_NU

STRIDE = MAX_SEGMENTS - 1
"""Row stride of ``F_PHI``."""


@njit(cache=True, inline="always")
def phi(P, off, a, i):
    """``Phi[a, i]``: joint ``a``'s angle per unit modal coordinate ``i`` (rad/rad); ``off``
    the offset of the flexible parameter vector in ``P`` (0 for the planar robot,
    ``spatial.OFF_FLEX`` for the six-DOF one)."""
    return P[off + F_PHI + a * STRIDE + i]


@njit(cache=True)
def solve_modes(P, off, n_rigid, M, f, x):
    """Solve ``M x = f`` (``n_rigid`` rigid speeds, then 4 panels' bending rates) on the
    kept modes into ``x``: ``T^T M T z = T^T f``, ``x = T z``, the projection dense and the
    reduced system solved with partial pivoting (the six-DOF robot's solve). ``M`` and ``f``
    are overwritten (the reduced system is formed in place in their leading rows and
    columns: panel p's reduced entries ``n_rigid + p k + i`` precede its joints'
    ``n_rigid + p nb + a``); ``off`` as in :func:`phi`."""
    nb = int(P[off + F_N]) - 1
    k = int(P[off + F_KEEP])
    size = M.shape[0]
    m = n_rigid + 4 * k
    tmp = x  # free until the solve: k entries per row's panel
    for r in range(size):  # M T
        for p in range(4):
            b = n_rigid + p * nb
            for i in range(k):
                acc = 0.0
                for a in range(nb):
                    acc += phi(P, off, a, i) * M[r, b + a]
                tmp[i] = acc
            for i in range(k):
                M[r, n_rigid + p * k + i] = tmp[i]
    for c in range(m):  # T^T (M T)
        for p in range(4):
            b = n_rigid + p * nb
            for i in range(k):
                acc = 0.0
                for a in range(nb):
                    acc += phi(P, off, a, i) * M[b + a, c]
                tmp[i] = acc
            for i in range(k):
                M[n_rigid + p * k + i, c] = tmp[i]
    project_forces(P, off, n_rigid, f, tmp, nb, k)
    solve_in_place(M[:m, :m], f[:m], x[:m])
    expand(P, off, n_rigid, x, f, nb, k)


@njit(cache=True, inline="always")
def project_forces(P, off, n_rigid, f, tmp, nb, k):
    """``T^T f`` in place (``nb`` bending rates and ``k`` kept modes per panel): panel p's
    reduced entries at ``n_rigid + p k + i`` (``tmp``: k scratch entries)."""
    for p in range(4):
        b = n_rigid + p * nb
        for i in range(k):
            acc = 0.0
            for a in range(nb):
                acc += phi(P, off, a, i) * f[b + a]
            tmp[i] = acc
        for i in range(k):
            f[n_rigid + p * k + i] = tmp[i]


@njit(cache=True, inline="always")
def expand(P, off, n_rigid, x, tmp, nb, k):
    """``x = T z`` in place (``nb`` bending rates and ``k`` kept modes per panel): each
    panel's bending rates ``Phi_k eta`` from its reduced entries ``n_rigid + p k + i``
    (``tmp``: k scratch entries)."""
    for p in range(3, -1, -1):  # the last panel first: z's entries lie below
        for i in range(k):
            tmp[i] = x[n_rigid + p * k + i]
        for a in range(nb):
            acc = 0.0
            for i in range(k):
                acc += phi(P, off, a, i) * tmp[i]
            x[n_rigid + p * nb + a] = acc


@njit(cache=True, inline="always")
def project_fins(P, M, f, tmp, nb, k):
    """``T^T M T`` and ``T^T f`` of the planar robot in place (``nb`` bending rates and ``k``
    kept modes per panel), on the entries the fin-block solve
    (:func:`foldfin.model.flexible.engine.solve_arrow`) reads, laid out as the full system
    with ``k`` columns per panel (panel p's reduced entries at ``N_NU + p k + i``).

    Panel p's bending columns meet only its fin's rows (theta, gamma_1, gamma_2, its own
    bending rows) and the body's: ``M T`` is formed on those rows, ``T^T (M T)`` on the
    body's, the fin's and the panel's reduced columns. The entries between the two fins and
    between the two panels of a fin are left as they are (the solve never reads them).
    ``tmp`` holds the reduced entries of a row (column) where one overwrites a joint's entry
    that a later reduced entry reads (k scratch entries, m/s^2, kg)."""
    for p in range(4):  # M T on the rows panel p's columns meet
        b = N_NU + p * nb
        joints = J_THETA_L_DOT + FIN_STRIDE * (p // 2)
        direct = k == 1 or k - 1 <= p * (nb - k)  # no reduced entry lands on a joint read later
        for s in range(N_BODY + 3 + nb):
            if s < N_BODY:
                r = s
            elif s < N_BODY + 3:
                r = joints + s - N_BODY
            else:
                r = b + s - N_BODY - 3
            for i in range(k):
                acc = 0.0
                for a in range(nb):
                    acc += phi(P, 0, a, i) * M[r, b + a]
                if direct:
                    M[r, N_NU + p * k + i] = acc
                else:
                    tmp[i] = acc
            if not direct:
                for i in range(k):
                    M[r, N_NU + p * k + i] = tmp[i]
    for p in range(4):  # T^T (M T) on the columns of the body, the fin and the panel
        b = N_NU + p * nb
        joints = J_THETA_L_DOT + FIN_STRIDE * (p // 2)
        direct = k == 1 or k - 1 <= p * (nb - k)
        for s in range(N_BODY + 3 + k):
            if s < N_BODY:
                c = s
            elif s < N_BODY + 3:
                c = joints + s - N_BODY
            else:
                c = N_NU + p * k + s - N_BODY - 3
            for i in range(k):
                acc = 0.0
                for a in range(nb):
                    acc += phi(P, 0, a, i) * M[b + a, c]
                if direct:
                    M[N_NU + p * k + i, c] = acc
                else:
                    tmp[i] = acc
            if not direct:
                for i in range(k):
                    M[N_NU + p * k + i, c] = tmp[i]
    project_forces(P, 0, N_NU, f, tmp, nb, k)


def modal(config: Config, y: np.ndarray, first: int) -> np.ndarray:
    """The modal coordinates ``Phi^T M_air beta`` of every clamped mode of the state ``y``
    (rad, and rad/s for the rates; ``first`` the state slot of the first bending angle; the
    last axis of ``y`` the state): shape ``y.shape[:-1] + (2, 4, n - 1)``, the angles then
    the rates, panels L1, L2, R1, R2."""
    nb = n_bending(config)
    y = np.asarray(y, dtype=float)
    # Phi^T M Phi = I: the modal coordinates of beta are Phi^-1 beta = Phi^T M beta
    inverse = np.linalg.inv(panel_modes(segments(config))[1])
    return y[..., first:first + 8 * nb].reshape(y.shape[:-1] + (2, 4, nb)) @ inverse.T


def dropped(config: Config, y: np.ndarray, first: int) -> np.ndarray:
    """The dropped modal coordinates ``Phi_rest^T M_air beta`` of :func:`modal` (the modes
    above ``panel.modes``): zero to round-off for a state in span(Phi_k)."""
    return modal(config, y, first)[..., config.panel.modes:]


def check_span(config: Config, y: np.ndarray, first: int) -> None:
    """ValueError unless the bending angles and rates of ``y`` lie in span(Phi_k) under
    ``panel.modes`` > 0: every dropped modal coordinate within 1e-9 of the largest modal
    coordinate of its panel's angles (rates), or 1e-12 rad (rad/s)."""
    if config.panel.segments < 2 or config.panel.modes == 0:
        return
    q = modal(config, y, first)
    scale = np.max(np.abs(q), axis=-1)
    # a state carried from a reduced run holds its dropped coordinates at the round-off of
    # the modal transform, about 1e-15 of the kept ones; 1e-9 leaves that room a million times
    rest = np.max(np.abs(q[..., config.panel.modes:]), axis=-1)
    if np.any(rest > 1e-9 * scale + 1e-12):
        raise ValueError(f"y0: its bending angles or rates leave the lowest panel.modes = "
                         f"{config.panel.modes} clamped modes (largest dropped modal "
                         f"coordinate {float(np.max(rest)):.3g})")


__all__ = ["STRIDE", "check_span", "dropped", "expand", "modal", "phi", "project_fins",
           "project_forces", "solve_modes"]
