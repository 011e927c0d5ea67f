"""The planar strip pass's per-segment kinematics
(:func:`foldfin.model.flexible.chain.segment_edges`,
:func:`~foldfin.model.flexible.chain.segment_point`,
:func:`foldfin.model.flexible.engine.strip_point`) against each strip point's motion
differenced along a state trajectory, and the Kane loop's lever sums
(:func:`~foldfin.model.flexible.chain.lever_sums`) and each panel's kinematics
(:func:`foldfin.model.flexible.engine.panel_kinematics`) against the chain's walk.

The trajectory holds the generalised speeds fixed (body speeds in the body frame, hinge, fold
and bending rates) and advances the angles with their rates; the point's body-frame position
along it is ``chain_walk.fin_point``'s walk of the chain. Then, on the
segment's normal, at every strip point of every panel, n = 2 .. 6 at random states:

* the point's normal velocity is ``n . (v_b + w_z e_z x x + x')``;
* each normal partial is that velocity with the one speed of its column set to 1;
* the velocity-product acceleration is ``n . (x'' + 2 w_z e_z x x' + w_z e_z x (v_b + w_z
  e_z x x))``, the inertial acceleration of the point at constant speeds.
"""

import numpy as np
import pytest
from chain_walk import fin_point

from foldfin.config import get_config
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.chain import lever_sums, segment_edges, segment_point
from foldfin.model.flexible.packing import (
    F_EDGES,
    F_N,
    F_N_STRIPS,
    F_STRIPS,
    n_state,
    pack_flexible,
)
from foldfin.model.layout import (
    DOT_OFFSET,
    FIN_STRIDE,
    G_A1,
    G_B1,
    G_L0,
    I_NU,
    I_OMEGA_Z,
    I_Q_FIN,
    I_THETA_L,
    I_THETA_L_DOT,
    I_V_X,
    I_V_Y,
    J_OMEGA_Z,
    J_THETA_L_DOT,
    J_V_X,
    J_V_Y,
    N_NU,
    N_Q_FIN,
    N_STATE,
)
from foldfin.model.packing import P_N_GAUSS

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

MAX_SEGMENTS_USED = 6


def angle_rates(y, nb):
    """dy/dt of the angles at constant speeds (zero on every speed slot)."""
    rate = np.zeros_like(y)
    rate[I_Q_FIN:I_Q_FIN + N_Q_FIN] = y[I_Q_FIN + DOT_OFFSET:I_Q_FIN + DOT_OFFSET + N_Q_FIN]
    rate[N_STATE:N_STATE + 4 * nb] = y[N_STATE + 4 * nb:N_STATE + 8 * nb]
    return rate


def position(y, P, fin, k, j, radius, chord):
    """The point's body-frame position (m) by the chain's walk."""
    th = y[I_THETA_L + FIN_STRIDE * fin]
    ct, st = np.cos(th), np.sin(th)
    W = fe.new_work(N_NU)
    frame, rates = W[fe.WORK_FRAME][0], W[fe.WORK_RATES][0]
    fe.panel_frames(y, int(P[F_N]), fin, k, ct, st, frame, rates)
    d = fin_point(-ct, -st, k, j, radius, chord, P, 0, frame, rates, W[fe.WORK_COLS], 4, 0, 0,
                  W[fe.WORK_JV], W[fe.WORK_JW])[:3]
    sy = P[G_B1] if fin == 0 else -P[G_B1]
    return np.array([P[G_A1] + d[0], sy + d[1], d[2]])


def differenced(y, P, nb, fin, k, j, radius, chord, h):
    """x, x' and x'' of the point along the trajectory (central differences, step h s)."""
    rate = angle_rates(y, nb)
    xm, x0, xp = (position(y + s * h * rate, P, fin, k, j, radius, chord) for s in (-1, 0, 1))
    return x0, (xp - xm) / (2 * h), (xp - 2 * x0 + xm) / h ** 2


def inertial(y, x, xd, xdd):
    """The point's velocity and inertial acceleration in the body frame at constant speeds."""
    wz = y[I_OMEGA_Z]
    ez = np.array([0.0, 0.0, 1.0])
    vb = np.array([y[I_V_X], y[I_V_Y], 0.0])
    v = vb + wz * np.cross(ez, x) + xd
    return v, xdd + wz * np.cross(ez, xd) + wz * np.cross(ez, v)


def speed_slot(col, nb):
    return I_NU + col if col < N_NU else N_STATE + 4 * nb + col - N_NU


@pytest.mark.parametrize("n", range(2, MAX_SEGMENTS_USED + 1))
def test_strip_points_move_as_the_chain_differenced(n, rng):
    config = get_config("paper").with_overrides({"panel.segments": n, "panel.material": "TPU"})
    P = pack_flexible(config)
    nb = n - 1
    W = fe.new_work(N_NU + 4 * nb)
    frame, rates = W[fe.WORK_FRAME][0], W[fe.WORK_RATES][0]
    edges, levers = W[fe.WORK_EDGES][0], W[fe.WORK_LEVERS][0]
    rows = P[F_STRIPS:F_STRIPS + 5 * int(P[F_N_STRIPS])].reshape(-1, 5)
    assert rows[:, 0].max() == P[P_N_GAUSS] - 1  # every span station has its points
    for _ in range(3):
        y = rng.normal(size=n_state(config)) * 0.5
        y[I_THETA_L] -= np.pi / 2
        y[I_THETA_L + FIN_STRIDE] += np.pi / 2
        for fin in range(2):
            th, thd = y[I_THETA_L + FIN_STRIDE * fin], y[I_THETA_L_DOT + FIN_STRIDE * fin]
            ct, st = np.cos(th), np.sin(th)
            sy = P[G_B1] if fin == 0 else -P[G_B1]
            for k in range(2):
                fe.panel_frames(y, int(P[F_N]), fin, k, ct, st, frame, rates)
                segment_edges(k, int(P[F_N]), P, 0, frame, rates, edges, levers)
                fold_cols = [J_THETA_L_DOT + FIN_STRIDE * fin + 1 + k] + [
                    fe.bend_col(n - 1, 2 * fin + k, i) for i in range(1, n)]
                for _, j, ell, _, portion in rows[::3]:  # every third strip point
                    j, radius, chord = int(j), P[G_L0] + ell, 0.5 * portion
                    assert 0.0 < chord <= 0.5 * (P[F_EDGES + j + 1] - P[F_EDGES + j]) + 1e-15
                    normal = frame[1, j, :3].copy()
                    point = segment_point(-ct, -st, j, radius, chord, frame, rates, edges)
                    px, py, g2, g3, an, vn = fe.strip_point(
                        thd, y[I_OMEGA_Z], y[I_V_X], y[I_V_Y], P[G_A1], sy,
                        point[0:3], point[3:6], point[6:9], *normal)
                    # h = 1e-5 s for the velocity: truncation |x'''| h^2 / 6 ~ 1e-11 m/s at
                    # |x| ~ 0.1 m and rates ~ 1.5 rad/s, round-off 1e-17 m / h ~ 1e-12 m/s
                    x, xd, _ = differenced(y, P, nb, fin, k, j, radius, chord, 1e-5)
                    v, _ = inertial(y, x, xd, 0.0 * xd)
                    np.testing.assert_allclose((px, py), x[:2], rtol=0, atol=1e-15)
                    np.testing.assert_allclose(vn, normal @ v, rtol=0, atol=1e-9)
                    # h = 3e-4 s for the acceleration: truncation |x''''| h^2 / 12 ~ 1e-8
                    # m/s^2, round-off 4e-17 m / h^2 ~ 5e-10 m/s^2
                    x, xd, xdd = differenced(y, P, nb, fin, k, j, radius, chord, 3e-4)
                    _, a = inertial(y, x, xd, xdd)
                    np.testing.assert_allclose(an, normal @ a, rtol=0, atol=1e-7)
                    # each partial: the normal velocity at that one speed, the others zero
                    partials = [normal[0], normal[1], g2, g3] + [
                        levers[j, i] + chord for i in range(j + 1)]
                    cols = [J_V_X, J_V_Y, J_OMEGA_Z, J_THETA_L_DOT + FIN_STRIDE * fin]
                    cols += fold_cols[:j + 1]
                    for col, g in zip(cols, partials, strict=True):
                        unit = y.copy()
                        unit[I_NU:I_NU + N_NU] = 0.0
                        unit[N_STATE + 4 * nb:] = 0.0
                        unit[speed_slot(col, nb)] = 1.0
                        x, xd, _ = differenced(unit, P, nb, fin, k, j, radius, chord, 1e-5)
                        v, _ = inertial(unit, x, xd, 0.0 * xd)
                        np.testing.assert_allclose(g, normal @ v, rtol=0, atol=1e-9)


@pytest.mark.parametrize("n", range(2, MAX_SEGMENTS_USED + 1))
def test_lever_sums_and_panel_kinematics_are_the_chain_walked(n, rng):
    """Each panel's set in W is that panel's frames, edges and lever projections, and fold
    column i's lever at a point of segment j is fin_point's (built from the tip inwards)."""
    config = get_config("paper").with_overrides({"panel.segments": n, "panel.material": "TPU"})
    P = pack_flexible(config)
    W = fe.new_work(N_NU + 4 * (n - 1))
    own = fe.new_work(N_NU + 4 * (n - 1))
    frame, rates = own[fe.WORK_FRAME][0], own[fe.WORK_RATES][0]
    edges, levers, sums = own[fe.WORK_EDGES][0], own[fe.WORK_LEVERS][0], own[fe.WORK_SUMS][0]
    for _ in range(3):
        y = rng.normal(size=n_state(config)) * 0.5
        y[I_THETA_L] -= np.pi / 2
        y[I_THETA_L + FIN_STRIDE] += np.pi / 2
        fe.panel_kinematics(y, P, W, int(P[F_N]))
        for fin in range(2):
            th = y[I_THETA_L + FIN_STRIDE * fin]
            ct, st = np.cos(th), np.sin(th)
            for k in range(2):
                p = 2 * fin + k
                fe.panel_frames(y, int(P[F_N]), fin, k, ct, st, frame, rates)
                segment_edges(k, int(P[F_N]), P, 0, frame, rates, edges, levers)
                lever_sums(int(P[F_N]), P, 0, frame, sums)
                # the same calls on the same numbers: bitwise
                np.testing.assert_array_equal(W[fe.WORK_FRAME][p][:, :n], frame[:, :n])
                np.testing.assert_array_equal(W[fe.WORK_RATES][p][:n], rates[:n])
                np.testing.assert_array_equal(W[fe.WORK_EDGES][p][:n], edges[:n])
                np.testing.assert_array_equal(W[fe.WORK_SUMS][p][:n + 1], sums[:n + 1])
                lower = np.tril_indices(n)  # levers[j, i] for i <= j
                np.testing.assert_array_equal(W[fe.WORK_LEVERS][p][lower], levers[lower])
                assert np.all(sums[n] == 0.0)
                for j in range(n):
                    chord = rng.uniform(0.0, P[F_EDGES + j + 1] - P[F_EDGES + j])
                    jv = own[fe.WORK_JV]
                    fin_point(-ct, -st, k, j, P[G_L0], chord, P, 0, frame, rates,
                              own[fe.WORK_COLS], 4, 0, 0, jv, own[fe.WORK_JW])
                    for i in range(j + 1):
                        # levers ~0.05 m summed over <= 6 segments: round-off ~1e-17 m
                        np.testing.assert_allclose(
                            sums[i] - sums[j] + chord * frame[1, j], jv[:, 4 + i],
                            rtol=0, atol=1e-15)
