"""The six-degree-of-freedom robot's rigid tree against a Kane multibody built with sympy.

:mod:`kane_robot` builds the tree (body, two tilted fins of a hinge base and two panels each)
with :class:`sympy.physics.mechanics.KanesMethod` from frames and points, sharing no code with
the Lagrangian derivations. Here it is checked

* against the planar numpy reference (:class:`foldfin.model.reference.ReferenceModel`, a
  Newton-Euler/Kane derivation from vectors) in the plane, which proves its geometry;
* on its own: a free tree keeps its kinetic energy and Kirchhoff's invariants at a fixed
  tilt, and Kirchhoff's invariants with the shafts swinging (the tilt servo is internal);
* against the robot's compiled tree (:class:`foldfin.model.spatial.robot.Robot`) at random
  tilts, tilt rates and tilt accelerations.

Entries are compared at their natural scales: ``M_ij`` against ``sqrt(M_ii M_jj)`` (the bound
of a positive definite matrix), ``c_i`` against the largest ``|c_i|`` of the sample; the fins'
rows are 1e-5 of the body's, so one scale for the whole matrix would not see them.
"""

import numpy as np
import pytest
from kane_robot import BODY, derived, fin_values, kane_terms
from scipy.integrate import solve_ivp

from foldfin.config.params import Config
from foldfin.model.layout import (
    I_NU,
    I_Q_FIN,
    K_BETA_L,
    K_BETA_R,
    K_NU,
    K_Q_FIN,
    N_NU,
    N_Q_FIN,
    N_SPATIAL_NU,
    N_SPATIAL_STATE,
    N_STATE,
    SPATIAL_NU_NAMES,
)
from foldfin.model.reference import ReferenceModel
from foldfin.model.spatial.robot import Robot

CONFIG = Config()
"""The default robot: its centre of gravity 5 mm below the centre of buoyancy."""

NO_ADDED_MASS = Config().with_overrides({
    "body_hydro.added_mass_x": 0.0, "body_hydro.added_mass_y": 0.0,
    "body_hydro.added_inertia_z": 0.0})
"""The planar reference's body without its added mass (the Kane tree has none)."""

PLANAR = [SPATIAL_NU_NAMES.index(name) for name in ("v_x", "v_y", "omega_z")] \
    + list(range(6, N_SPATIAL_NU))
"""The planar generalised speeds (u, v, r, the fin rates) among the robot's 12."""


def random_state(rng, planar=False):
    """A 30-slot robot state: fin angles anywhere, body speeds up to 0.3 m/s and 2 rad/s, fin
    rates up to 5 rad/s, tilts up to 0.8 rad; in the plane (``planar``) w = p = q = 0 and no
    tilt."""
    y = np.zeros(N_SPATIAL_STATE)
    y[K_Q_FIN:K_Q_FIN + N_Q_FIN] = rng.uniform(-np.pi, np.pi, N_Q_FIN)
    nu = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-2, 2, 3),
                         rng.uniform(-5, 5, 6)])
    if planar:
        nu[2:5] = 0.0
    else:
        y[K_BETA_L], y[K_BETA_R] = rng.uniform(-0.8, 0.8, 2)
    y[K_NU:K_NU + N_SPATIAL_NU] = nu
    return y


def planar_state(y):
    """The planar model's 20-slot state of a planar robot state (the pose left at zero)."""
    x = np.zeros(N_STATE)
    x[I_Q_FIN:I_Q_FIN + N_Q_FIN] = y[K_Q_FIN:K_Q_FIN + N_Q_FIN]
    x[I_NU:I_NU + N_NU] = y[K_NU:K_NU + N_SPATIAL_NU][PLANAR]
    return x


def deviations(got, want):
    """Largest deviation of the mass matrices (each entry over sqrt(M_ii M_jj)) and of the
    velocity terms (each row over its largest |c_i| in the sample); ``got`` and ``want`` are
    lists of (M, c)."""
    dm = max(np.max(np.abs(m - w) / np.sqrt(np.outer(np.diag(w), np.diag(w))))
             for (m, _), (w, _) in zip(got, want))
    got_c, want_c = np.array([c for _, c in got]), np.array([c for _, c in want])
    scale = np.max(np.abs(want_c), axis=0)
    assert np.all(scale > 0), scale
    return dm, float(np.max(np.abs(got_c - want_c) / scale))


def test_kane_tree_in_the_plane_is_the_planar_reference():
    """u, v, r and the fin rates of the Kane tree are the planar reference's body and fins
    (its added mass set to zero; its body mass at the origin, which the ballast's z_g below
    it does not change in these rows: m S(r_g) couples only w, p and q)."""
    rng = np.random.default_rng(7)
    reference = ReferenceModel(NO_ADDED_MASS)
    got, want = [], []
    for _ in range(20):
        y = random_state(rng, planar=True)
        m, c = kane_terms(CONFIG, y)
        got.append((m[np.ix_(PLANAR, PLANAR)], c[PLANAR]))
        x = planar_state(y)
        _, bias = reference.rigid_terms(x)
        bias[:3] += reference.body_terms(x)[1]  # the body's rows
        want.append((reference.system_mass(x), bias))
    dm, dc = deviations(got, want)
    # two derivations of the same sums of products: round-off (1e-16) times the few hundred
    # terms of the longest entry
    assert dm < 1e-10 and dc < 1e-10, (dm, dc)



def test_kane_shafts_lean_forward_with_a_positive_tilt():
    """docs/model.md: fin K's shaft axis is R_beta e_z = (sin beta, 0, cos beta). Every point
    of the fin turns about it under theta_K', so the linear momentum per unit theta_K' (the
    body rows u, v, w of M's theta_K column) is perpendicular to it; a shaft leaning the other
    way would leave a share 2 sin(beta) cos(beta) of the momentum's x and z parts."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        y = random_state(rng)
        m, _ = kane_terms(CONFIG, y)
        for column, beta in ((6, y[K_BETA_L]), (9, y[K_BETA_R])):
            momentum = m[:3, column]
            axis = np.array([np.sin(beta), 0.0, np.cos(beta)])
            mirrored = np.array([-np.sin(beta), 0.0, np.cos(beta)])
            # the component along the axis is round-off of a momentum's components (1e-16)
            assert abs(axis @ momentum) < 1e-14 * np.linalg.norm(momentum), (beta, momentum)
            # and the test sees the other lean: its axis is well off perpendicular
            assert abs(mirrored @ momentum) > 1e-3 * np.linalg.norm(momentum), (beta, momentum)


def test_kane_tilt_turns_a_fin_about_y_through_its_shaft_point():
    """A fin's tilt rate moves its parts as the rigid motion omega = e_y, v_O = -e_y x s_K
    would (the axis parallel to y_B through s_K = (a_1, +-b_1, 0)), so the beta'' column of
    the fin alone equals M's body columns times that motion, in all nine rows of the tree of
    a fin (:func:`kane_robot.derived` with the body's mass and inertia zero)."""
    rng = np.random.default_rng(13)
    tree = derived()
    for _ in range(10):
        for side in (1, -1):
            q, nu = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 9)
            beta, rate = rng.uniform(-0.8, 0.8), rng.uniform(-3, 3)
            fin = fin_values(CONFIG, side)
            body = [0.0] * len(BODY)
            m, f0 = (np.array(a, dtype=float) for a in tree(q, nu, beta, rate, 0.0, body, fin))
            _, f1 = (np.array(a, dtype=float) for a in tree(q, nu, beta, rate, 1.0, body, fin))
            column = (f0 - f1).ravel()  # c = -forcing holds m_beta beta''
            motion = np.array([0.0, 0.0, CONFIG.body.hinge_x, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
            want = m @ motion
            # each entry against its Cauchy-Schwarz bound sqrt(M_jj motion^T M motion);
            # round-off of the few hundred terms of an entry
            bound = np.sqrt(np.diag(m) * (motion @ want))
            assert np.max(np.abs(column - want) / bound) < 1e-12, (side, column, want)

def invariants(y):
    """Kinetic energy 1/2 nu^T M nu (J), and Kirchhoff's |P| (kg m/s) and P . H (kg^2 m^3/s^2)
    of the free tree, with (P, H) = the body rows of M nu: under no load
    P' + omega x P = 0 and H' + omega x H + v x P = 0, so |P| and P . H stay constant."""
    nu = y[K_NU:K_NU + N_SPATIAL_NU]
    m, _ = kane_terms(CONFIG, y)
    momenta = m @ nu
    p, h = momenta[:3], momenta[3:6]
    return np.array([0.5 * nu @ momenta, np.linalg.norm(p), p @ h])


def test_free_kane_tree_at_a_fixed_tilt_keeps_its_energy_and_kirchhoff_invariants():
    rng = np.random.default_rng(3)
    y0 = random_state(rng)
    fins = slice(K_Q_FIN, K_Q_FIN + N_Q_FIN)
    speeds = slice(K_NU, K_NU + N_SPATIAL_NU)

    def rhs(_, x):
        y = y0.copy()
        y[fins], y[speeds] = x[:N_Q_FIN], x[N_Q_FIN:]
        m, c = kane_terms(CONFIG, y)
        return np.concatenate([x[N_Q_FIN + 6:], np.linalg.solve(m, -c)])

    # half a second: a mutant drifts as far as over a whole second (measured: 5.7e-4 against
    # 5.5e-4 for a velocity product 1 % off, 6.0e-8 against 6.3e-8 for M's diagonal 1e-6
    # relative off), at a quarter of the CPU
    sol = solve_ivp(rhs, (0.0, 0.5), np.concatenate([y0[fins], y0[speeds]]),
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=np.linspace(0, 0.5, 11))
    assert sol.success
    start = invariants(y0)
    drift = 0.0
    for x in sol.y.T:
        y = y0.copy()
        y[fins], y[speeds] = x[:N_Q_FIN], x[N_Q_FIN:]
        drift = max(drift, np.max(np.abs(invariants(y) - start) / np.abs(start)))
    # DOP853 at rtol 1e-12 over 0.5 s of fin motion (rates up to 5 rad/s): a global error of
    # order 1e-11 (measured 3e-14); 1e-9 leaves room for round-off in M's
    # solve (condition about 1e6: panels of 1e-7 kg m^2 against a 1 kg body) and fails a
    # velocity product 1 % off (5.6e-4) or a mass matrix off by 1e-6 on its diagonal (5e-7)
    assert drift < 1e-9, drift


@pytest.mark.usefixtures("spatial_kernels_compiled")
def test_compiled_tree_is_the_kane_tree_at_random_tilts_rates_and_accelerations():
    """The robot's rigid terms (the body's M_RB and C_RB nu and the fins' inertia, no fluid)
    equal Kane's at 50 random states, tilts, tilt rates and tilt accelerations."""
    robot = Robot(CONFIG)
    rng = np.random.default_rng(19)
    got, want = [], []
    for _ in range(50):
        y = random_state(rng)
        rate, accel = rng.uniform(-3, 3, 2), rng.uniform(-20, 20, 2)
        got.append(robot.rigid_terms(y, rate, accel))
        want.append(kane_terms(CONFIG, y, rate, accel))
    dm, dc = deviations(got, want)
    # two derivations (Lagrange-Kirchhoff and Kane) of the same sums of products: round-off
    # (1e-16) times the few hundred terms of the longest entry (1e-15 against the planar
    # reference)
    assert dm < 1e-10 and dc < 1e-10, (dm, dc)


def test_free_kane_tree_with_moving_tilts_keeps_kirchhoff_invariants():
    """The tilt servos are internal: with the shafts swinging, the body rows are still
    Kirchhoff's P' + omega x P = 0, H' + omega x H + v x P = 0, with the momenta taking the
    tilt rates in, P, H = body rows of (M nu + m_beta beta'), m_beta the beta'' columns of c;
    so |P| and P . H stay constant. This holds the prescribed-motion terms of the body rows."""
    rng = np.random.default_rng(5)
    y0 = random_state(rng)
    fins = slice(K_Q_FIN, K_Q_FIN + N_Q_FIN)
    speeds = slice(K_NU, K_NU + N_SPATIAL_NU)
    mean, amplitude, omega = rng.uniform(-0.4, 0.4, 2), np.array([0.3, 0.5]), 2 * np.pi * 0.75

    def tilt(t):  # beta, beta', beta'' of the two shafts (rad, rad/s, rad/s^2)
        phase = omega * t + np.array([0.0, 1.0])
        return (mean + amplitude * np.sin(phase), amplitude * omega * np.cos(phase),
                -amplitude * omega**2 * np.sin(phase))

    def robot_state(t, x):
        y = y0.copy()
        y[fins], y[speeds] = x[:N_Q_FIN], x[N_Q_FIN:]
        y[K_BETA_L], y[K_BETA_R] = tilt(t)[0]
        return y

    def rhs(t, x):
        _, rate, accel = tilt(t)
        m, c = kane_terms(CONFIG, robot_state(t, x), rate, accel)
        return np.concatenate([x[N_Q_FIN + 6:], np.linalg.solve(m, -c)])

    def kirchhoff(t, x):
        y, (_, rate, _) = robot_state(t, x), tilt(t)
        m, c0 = kane_terms(CONFIG, y, rate, (0.0, 0.0))
        columns = np.array([kane_terms(CONFIG, y, rate, e)[1] - c0 for e in np.eye(2)]).T
        momenta = m @ y[speeds] + columns @ rate
        p, h = momenta[:3], momenta[3:6]
        return np.array([np.linalg.norm(p), p @ h])

    x0 = np.concatenate([y0[fins], y0[speeds]])
    # 0.5 s, 3/8 of a tilt period: a mutant still drifts 1e5 times the bound or more
    # (measured over 0.5 s, and 1 s: tilt rates 1 % off 9.9e-5, 7.1e-4; tilt accelerations
    # 1 % off 1.9e-4, 1.7e-4; dropped 1.8e-2, 1.7e-2; a velocity product 1 % off 1.1e-3 both),
    # at a third of the CPU
    sol = solve_ivp(rhs, (0.0, 0.5), x0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=np.linspace(0, 0.5, 11))
    assert sol.success
    start = kirchhoff(0.0, x0)
    drift = max(np.max(np.abs(kirchhoff(t, x) - start) / np.abs(start))
                for t, x in zip(sol.t, sol.y.T))
    # as for the fixed tilt (the same steps and conditioning); the beta'' columns come from
    # differences of c at accelerations 0 and 1 rad/s^2, exact to round-off since c is linear
    # in them
    assert drift < 1e-9, drift
