"""A part's Kane terms (:func:`foldfin.model.flexible.chain.add_part`) against their dense
definition: ``m Jv^T Jv + Jw^T I Jw`` and ``-(m Jv^T a + Jw^T (I alpha + w x I w))`` on the
rows from ``first``, scattered on the part's columns, with the rotation partials of both
flexible engines' points (no rotation for the body's translations, then one axis per block
of columns: the body's rotations, theta's shaft, the folds' span axis). A wrong entry, a
wrong row filter or a wrong inertia product moves an entry by its own size."""

import numpy as np
import pytest

from foldfin.model.flexible.chain import add_part

PLANAR_BLOCKS = (2, 4)
"""Where a planar point's rotation blocks start (engine.point_kinematics): omega_z and theta
about e_z, the folds about u."""
SIX_DOF_BLOCKS = (3, 4, 5, 6, 7)
"""And a six-DOF point's (spatial.point_kinematics): e_x, e_y, e_z, the tilted shaft, the
tilted span axis."""


def structured_partials(rng, axis_start, ncols):
    """Random Jv and a Jw with the engines' block structure: no rotation before
    ``axis_start[0]``, then one random unit axis per block."""
    jv = rng.normal(size=(3, ncols))
    jw = np.zeros((3, ncols))
    for p, start in enumerate(axis_start):
        end = axis_start[p + 1] if p + 1 < len(axis_start) else ncols
        axis = rng.normal(size=3)
        jw[:, start:end] = (axis / np.linalg.norm(axis))[:, None]
    return jv, jw


@pytest.mark.parametrize("axis_start", [PLANAR_BLOCKS, SIX_DOF_BLOCKS],
                         ids=["planar", "six-dof"])
@pytest.mark.parametrize("first", [0, 3])
def test_add_part_is_the_dense_kane_terms(axis_start, first, rng):
    for extra in range(0, 5):  # the hinge bar (no fold column) and 1-4 fold columns
        ncols = axis_start[-1] + extra
        size = ncols + 4
        cols = np.sort(rng.choice(size, ncols, replace=False)).astype(np.int64)
        jv, jw = structured_partials(rng, axis_start, ncols)
        a_ = rng.normal(size=(3, 3))
        inertia = a_ @ a_.T
        m = 0.3
        acc, alpha, w = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        B = rng.normal(size=(size, size))
        M0, f0 = B + B.T, rng.normal(size=size)
        M, f = M0.copy(), f0.copy()
        ijw = np.full((3, ncols), np.nan)  # stale scratch
        add_part(M, f, first, cols, ncols, jv, jw, ijw, m, tuple(acc),
                 tuple(alpha), tuple(w),
                 (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
                  inertia[1, 2]))
        dense = m * jv.T @ jv + jw.T @ inertia @ jw
        load = m * jv.T @ acc + jw.T @ (inertia @ alpha + np.cross(w, inertia @ w))
        M_ref, f_ref = M0.copy(), f0.copy()
        for r, row in enumerate(cols):
            if row >= first:
                M_ref[row, cols] += dense[r]
                f_ref[row] -= load[r]
        # sums of a few products of O(1) numbers, reordered: round-off, 1e-13 of O(10)
        np.testing.assert_allclose(M, M_ref, rtol=0, atol=1e-13)
        np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-13)
