"""The bending panels' modes at a state of the robot: the eigenvalues an explicit step meets.

At a state of either engine, its assembly (``terms``) gives the mass matrix ``M`` (fluid added
mass included); the bending springs ``K`` and the loss factor's dampers ``B`` are the
segments' (:func:`foldfin.model.flexible.segments.segments`, which the engines' parameter
block copies), on the bending rates' columns (the engines' ``stiff_slots``); a locked fin's
row and column are the identity's, as in the W-method's matrix (it does not move). The rigid
robot's speeds carry no spring, so in a mode of eigenvalue ``lambda != 0`` they follow the
panels inertially, ``M_rr x_r = -M_rb x_b``, and the eigenvalues are those of the bending
block alone with the Schur complement as its mass:

    (lambda^2 S + lambda B_bb + K_bb) x_b = 0,    S = M_bb - M_br M_rr^-1 M_rb,

solved as the companion matrix ``[[0, I], [-S^-1 K_bb, -S^-1 B_bb]]``. Under
``panel.modes = k`` the panels move on their lowest clamped modes ``beta = Phi_k eta``
(:mod:`foldfin.model.flexible.modes`), and ``S``, ``K_bb``, ``B_bb`` are projected on them
(``Phi^T . Phi``, panel by panel). These are the modes of the springs and dampers only: the
fluid's drag and the body's motion add slower terms, which bound no explicit step here. The
fastest of these eigenvalues sets an explicit method's stability limit
(:func:`foldfin.integrators.stability.step_limit`).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import block_diag

from foldfin.config.params import Config
from foldfin.model.engine import locked_fin
from foldfin.model.flexible import engine as planar
from foldfin.model.flexible import spatial
from foldfin.model.flexible.packing import n_nu
from foldfin.model.flexible.segments import panel_modes, segments
from foldfin.model.spatial import robot

__all__ = ["bending_eigenvalues", "eigenvalues_of"]


def bending_eigenvalues(config: Config, t: float, y: np.ndarray, P: np.ndarray, D: np.ndarray,
                        W: tuple) -> np.ndarray:
    """:func:`eigenvalues_of` the robot's matrices at time ``t`` (s) and state ``y`` of the
    bending-panel robot of ``config`` (planar or six-DOF), ``P``, ``D``, ``W`` its parameter
    vector, discrete state and work arrays (as a :class:`foldfin.simulation.Stepper` holds
    them; ``W`` is written)."""
    six_dof = config.body3d.dynamics == "six-dof"
    engine = spatial if six_dof else planar
    n = spatial.n_nu(config) if six_dof else n_nu(config)
    M = np.zeros((n, n))
    engine.terms(float(t), np.ascontiguousarray(y, dtype=float), P, D, W, M, np.zeros(n))
    planar.unlock(robot.locked_fin(P) if six_dof else locked_fin(P), M)
    pos = engine.stiff_slots(P)[1]
    bend = np.flatnonzero(pos >= 0)
    seg = segments(config)
    return eigenvalues_of(config, M, bend[np.argsort(pos[bend], kind="stable")],
                          block_diag(*[np.diag(seg.stiffness)] * 4),
                          block_diag(*[seg.damping] * 4))


def eigenvalues_of(config: Config, M: np.ndarray, bend: np.ndarray, K: np.ndarray,
                   B: np.ndarray) -> np.ndarray:
    """The eigenvalues (rad/s, complex, ``2 x 4 (n - 1)``, or ``2 x 4 k`` under ``panel.modes
    = k``) of the bending springs and dampers on the mass matrix: ``M`` (SI, N x N) the mass
    matrix of a state, ``bend`` its bending rates' columns (panel by panel, each root joint
    first), ``K`` (N m/rad) and ``B`` (N m s/rad) the springs and dampers on them (square, of
    ``bend``'s size); every other column is a rigid robot's speed, free of springs."""
    rigid = np.setdiff1d(np.arange(M.shape[0]), bend)
    S = M[np.ix_(bend, bend)] - M[np.ix_(bend, rigid)] @ np.linalg.solve(
        M[np.ix_(rigid, rigid)], M[np.ix_(rigid, bend)])
    k = config.panel.modes
    if k > 0:
        T = block_diag(*[panel_modes(segments(config))[1][:, :k]] * 4)
        S, K, B = T.T @ S @ T, T.T @ K @ T, T.T @ B @ T
    size = S.shape[0]
    companion = np.zeros((2 * size, 2 * size))
    companion[:size, size:] = np.eye(size)
    companion[size:, :size] = -np.linalg.solve(S, K)
    companion[size:, size:] = -np.linalg.solve(S, B)
    return np.linalg.eigvals(companion)
