"""The chordwise added mass of bending panels (``panel.added_mass = "potential"``): the
closed form of the plate's fluid energy against a panel method, and the engines against an
independent numpy evaluation (docs/model.md, "Flexible panels")."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh

from foldfin.config import get_config
from foldfin.model import layout as L
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible import spatial as fs
from foldfin.model.flexible.packing import F_MODE_COUNT, n_nu, n_state, pack_flexible
from foldfin.model.flexible.segments import CHORD_MODES, segments
from foldfin.model.layout import G_A1, G_B1, G_BH, G_L0, N_NU, N_OUT, N_STATE, OUTPUT_NAMES
from foldfin.model.scenario import initial_discrete
from tests.model.test_flexible_spatial import random_state as random_state_3d
from tests.support.panel_points import PanelGeometry, arc_moments, chordwise_added_mass
from tests.support.plate_potential import closed_form_energy, panel_energy

RHO, HALF = 1000.0, 0.02
EPS = np.finfo(float).eps
PARTS = ("HL", "L1", "L2", "HR", "R1", "R2")


@pytest.mark.parametrize("seed", range(6))
def test_closed_form_matches_panel_method(seed):
    # random cubic and quartic shapes: every Chebyshev mode up to m = 5 is excited
    rng = np.random.default_rng(seed)
    w = np.polynomial.Polynomial(rng.normal(size=4 + seed % 2))
    exact = closed_form_energy(w, HALF, RHO, modes=6)
    # 400 panels: the error measured at random quartics is 5e-6 (1.4e-4 at 100 panels, 4e-5
    # at 200), so 1e-4 holds with room and still fails a law off by a mode's 1/m
    assert panel_energy(w, HALF, RHO, 400) == pytest.approx(exact, rel=1e-4)


def test_closed_form_heave_and_pitch():
    # heave: rho pi a^2; pitch about mid-chord (w = a s): rho pi a^4 / 8 per unit rate^2
    one = closed_form_energy(lambda s: np.ones_like(s), HALF, RHO, modes=3)
    assert one == pytest.approx(0.5 * RHO * np.pi * HALF**2, rel=1e-14)
    pitch = closed_form_energy(lambda s: HALF * s, HALF, RHO, modes=3)
    assert pitch == pytest.approx(0.5 * RHO * np.pi * HALF**4 / 8, rel=1e-14)


def test_panel_method_converges():
    # halving the panels' size cuts the error: the reference is converging, not agreeing
    w = np.polynomial.Polynomial([0.3, -1.0, 0.5, 2.0])
    exact = closed_form_energy(w, HALF, RHO, modes=6)
    errors = [abs(panel_energy(w, HALF, RHO, n) / exact - 1) for n in (50, 100, 200)]
    assert errors[0] > errors[1] > errors[2]


# --- the planar bending engine under panel.added_mass = "potential" ---------------------------

TPU = {"panel.material": "TPU", "options.coupling": "full"}


def flexible(n, law, extra=None):
    config = get_config("paper").with_overrides({**TPU, "panel.segments": n,
                                                 "panel.added_mass": law, **(extra or {})})
    return config, pack_flexible(config), initial_discrete(config), n_nu(config)


def random_state(rng, config):
    y = rng.normal(size=n_state(config)) * 0.5
    y[3] -= np.pi / 2
    y[6] += np.pi / 2
    return y


def terms(P, D, size, y, t=0.3):
    M, f = np.zeros((size, size)), np.zeros(size)
    fe.terms(t, y, P, D, fe.new_work(size), M, f)
    return M, f


def test_the_law_is_validated_by_name():
    with pytest.raises(ValueError, match=r"panel\.added_mass: must be one of strip, potential"):
        get_config("paper").with_overrides({"panel.added_mass": "Potential"})


@pytest.mark.parametrize("n", [1, 2, 4])
def test_the_strip_law_packs_no_chordwise_rows(n):
    # "strip" is today's vector bitwise; "potential" adds rows only where a strip has a kink
    _, strip, _, _ = flexible(n, "strip")
    _, potential, _, _ = flexible(n, "potential")
    assert not np.any(strip[F_MODE_COUNT:])
    rows = potential[F_MODE_COUNT:F_MODE_COUNT + 16]
    assert (np.all(rows == 0) if n == 1 else rows.max() == 2 * n - 2)
    np.testing.assert_array_equal(strip[:F_MODE_COUNT], potential[:F_MODE_COUNT])


@pytest.mark.parametrize("n", [2, 4])
def test_a_straight_panel_moving_rigidly_is_loaded_alike(n, rng):
    # every beta and beta' zero: the normal velocity and acceleration are linear along the
    # chord, so every chordwise mode m >= 3 vanishes; M's rigid rows and columns and f agree
    # to the round-off of the factor's null space (1e-13 of its largest eigenvalue) times
    # the entries' sizes
    config, P1, D, size = flexible(n, "strip")
    _, P2, _, _ = flexible(n, "potential")
    for _ in range(5):
        y = random_state(rng, config)
        y[N_STATE:] = 0.0
        M1, f1 = terms(P1, D, size, y)
        M2, f2 = terms(P2, D, size, y)
        np.testing.assert_allclose(M2[:, :N_NU], M1[:, :N_NU], rtol=0, atol=1e-12 * abs(M1).max())
        np.testing.assert_allclose(f2, f1, rtol=0, atol=1e-12 * abs(f1).max())
        # the bending columns do see the modes: a joint's rotation kinks the chord
        assert np.all(np.diag(M2)[N_NU:] > np.diag(M1)[N_NU:])


@pytest.mark.parametrize("n", [2, 4])
def test_the_chordwise_added_mass_is_the_numpy_reference(n, rng):
    config, P1, D, size = flexible(n, "strip")
    _, P2, _, _ = flexible(n, "potential")
    seg = segments(config)
    geometry = PanelGeometry(P1[G_A1], P1[G_B1], P1[G_BH], P1[G_L0], seg.edges)
    for _ in range(3):
        y = random_state(rng, config)
        M1, f1 = terms(P1, D, size, y)
        M2, f2 = terms(P2, D, size, y)
        Ma, fa = chordwise_added_mass(geometry, seg.strips, config.panel.chord, y,
                                      config.fluid.density, CHORD_MODES)
        fin = np.ones_like(Ma, dtype=bool)
        fin[:3, :3] = False
        # outside the body's 3 x 3 block the difference of the two engines' M is exact;
        # measured 1e-14 of the largest entry
        np.testing.assert_allclose((M2 - M1)[fin], Ma[fin], rtol=0, atol=1e-12 * abs(Ma).max())
        # the body block and f are differences of entries ~5e4 (M) and ~1e7 (f) times larger
        # than the added terms: round-off of 64 eps of those entries, and the reference's
        # central difference for h (step 1e-5: relative 1e-10)
        np.testing.assert_allclose((M2 - M1)[:3, :3], Ma[:3, :3], rtol=1e-12,
                                   atol=64 * EPS * abs(M1).max())
        np.testing.assert_allclose(f2 - f1, fa, rtol=1e-8, atol=64 * EPS * abs(f1).max())
        assert abs(Ma).max() > 1e-3 * abs(M1[N_NU:, N_NU:]).max()  # a check worth making


def test_mass_matrix_stays_symmetric_positive_definite(rng):
    config, P1, D, size = flexible(4, "strip")
    _, P2, _, _ = flexible(4, "potential")
    for _ in range(5):
        y = random_state(rng, config)
        M1, _ = terms(P1, D, size, y)
        M2, _ = terms(P2, D, size, y)
        np.testing.assert_allclose(M2, M2.T, rtol=0, atol=1e-15 * abs(M2).max())
        assert np.linalg.eigvalsh(M2).min() > 0
        # the added part is a sum of squares: positive semidefinite
        assert np.linalg.eigvalsh(M2 - M1).min() > -1e-13 * abs(M2 - M1).max()


def test_clamped_modes_in_still_water_drop_as_the_theory_predicts():
    # one panel clamped at its hinge, straight, at rest: the bending block of M and the
    # springs. The expected frequencies: the air mass of the beam module plus the strip
    # law's added mass and the Chebyshev modes of the joints' lever shapes max(x - x_i, 0)
    # from the closed-form arc integrals (tests/support/panel_points.py): with the engine's
    # 64 modes they are its frequencies to round-off (measured 4e-15), and the tail beyond
    # them moves the frequencies by 2.3e-6 (400 modes)
    config, P, D, size = flexible(4, "potential")
    _, PS, _, _ = flexible(4, "strip")
    seg = segments(config)
    block = slice(N_NU, N_NU + 3)
    K = np.diag(seg.stiffness)
    M, _ = terms(P, D, size, np.zeros(n_state(config)), t=0.0)
    MS, _ = terms(PS, D, size, np.zeros(n_state(config)), t=0.0)
    water = np.sqrt(eigh(K, M[block, block], eigvals_only=True))
    strip = np.sqrt(eigh(K, MS[block, block], eigvals_only=True))
    for modes, rtol in ((CHORD_MODES, 1e-12), (400, 1e-5)):
        expected = np.sqrt(eigh(K, MS[block, block] + lever_added_mass(config, seg, modes),
                                eigvals_only=True))
        np.testing.assert_allclose(water, expected, rtol=rtol)
    # the first mode's shape is nearly linear along each strip's chord: it keeps its
    # frequency (measured 0.993 of the strip law's); the kinked higher modes load the water,
    # 455 against 754 and 4576 against 6122 rad/s for TPU n = 4
    ratio = water / strip
    assert 0.98 < ratio[0] < 1.0
    assert 0.5 < ratio[1] < 0.7 and 0.65 < ratio[2] < 0.85


def lever_added_mass(config, seg, modes):
    """The chordwise added mass (kg m^2) of one clamped, straight panel's bending angles."""
    m = np.arange(3, modes + 1)
    joints = seg.edges[1:-1]
    A = np.zeros((joints.size, joints.size))
    for station in np.unique(seg.strips[:, 0]):
        rows = seg.strips[seg.strips[:, 0] == station]
        a = config.panel.chord(rows[0, 2]) / 2
        wm = np.zeros((m.size, joints.size))
        # the lever of joint i is linear on each segment's arc: s - s_i where x > x_i
        for lo, hi in zip(seg.edges[:-1], seg.edges[1:]):
            top = min(hi, 2 * a)
            if top <= lo:
                continue
            one, cos = arc_moments(m, np.arccos(top / a - 1), np.arccos(lo / a - 1))
            for i, x in enumerate(joints):
                if x < hi:  # segments beyond joint i
                    wm[:, i] += 2 / np.pi * a * (cos - (x / a - 1) * one)
        A += np.einsum("m,mi,mj->ij", config.fluid.density * np.pi * a**2 * rows[0, 3] / m,
                       wm, wm)
    return A


@pytest.mark.parametrize("extra", [{}, {"current.kind": "uniform", "current.speed": 0.05}],
                         ids=["still", "current"])
def test_outputs_carry_the_chordwise_forces(extra, rng):
    # full coupling: the fluid power A11 the outputs report is minus the power of the fins'
    # fluid forces, Q . nu, with Q the generalised force of every strip (drag, the strip
    # law's and the chordwise added mass) = the difference between the engine with water
    # and with the fins' Morison terms off. A current's normal velocity enters the strips'
    # relative velocities and so A11; without a current the identity is exact
    config, P, D, size = flexible(4, "potential", extra)
    _, P0, _, _ = flexible(4, "strip", {**extra, "fin_hydro.inertia_coefficient": 0.0,
                                        "fin_hydro.drag_coefficient": 0.0})
    W = fe.new_work(size)
    for _ in range(4):
        y = random_state(rng, config)
        nudot, out = np.zeros(size), np.zeros(N_OUT)
        fe.evaluate(0.3, y, P, D, W, nudot, out)
        M, f = terms(P, D, size, y)
        M0, f0 = terms(P0, D, size, y)
        nu = np.concatenate([y[9:18], y[N_STATE + size - N_NU:]])
        Q = (f - f0) - (M - M0) @ nudot
        drag = out[[OUTPUT_NAMES.index(f"drag_power_{p}") for p in PARTS]]
        assert np.all(drag <= 0)  # the drag takes power out of the fins, never gives it
        if not extra:
            assert out[OUTPUT_NAMES.index("power_mech")] == pytest.approx(-Q @ nu, rel=1e-10,
                                                                          abs=1e-12)


# --- the six-DOF bending engine -------------------------------------------------------------

SIX_DOF = {"body3d.dynamics": "six-dof", "options.coupling": "full", "panel.material": "TPU",
           "body3d.tilt_left": 0.3, "body3d.tilt_right": -0.2}


def spatial(n, law):
    config = get_config("paper").with_overrides({**SIX_DOF, "panel.segments": n,
                                                 "panel.added_mass": law})
    return config, fs.pack_spatial_flexible(config), initial_discrete(config), fs.n_nu(config)


def spatial_state(rng, config):
    y = random_state_3d(rng, len(fs.spatial_flexible_state_table(config)))
    y[L.N_SPATIAL_STATE:] = rng.normal(size=y.size - L.N_SPATIAL_STATE) * 0.5
    return y


def spatial_terms(P, D, size, y):
    M, f = np.zeros((size, size)), np.zeros(size)
    fs.terms(0.3, y, P, D, fs.new_work(size), M, f)
    return M, f


ENGINES = {"planar": (flexible, random_state, terms),
           "six-dof": (spatial, spatial_state, spatial_terms)}
"""Each bending engine's (configuration and packing, random state, ``M`` and ``f``)."""


@pytest.mark.parametrize("kind", list(ENGINES))
def test_one_segment_is_bitwise_the_same_under_either_law(kind, rng):
    build, state, assemble = ENGINES[kind]
    config, P1, D, size = build(1, "strip")
    _, P2, _, _ = build(1, "potential")
    for _ in range(5):
        y = state(rng, config)
        M1, f1 = assemble(P1, D, size, y)
        M2, f2 = assemble(P2, D, size, y)
        np.testing.assert_array_equal(M1, M2)
        np.testing.assert_array_equal(f1, f2)


def test_six_dof_straight_panel_on_moving_tilted_shafts_is_loaded_alike(rng):
    # the tilt servos move the shafts (their rates and accelerations enter every point's
    # velocity and velocity-product acceleration, and the slopes' through Omega and alpha):
    # a straight panel moving rigidly still has a linear normal velocity and acceleration
    # along each chord, so the modes vanish (round-off as in the planar test)
    config, P1, D, size = spatial(4, "strip")
    _, P2, _, _ = spatial(4, "potential")
    for _ in range(4):
        y = spatial_state(rng, config)
        y[L.N_SPATIAL_STATE:] = 0.0
        M1, f1 = spatial_terms(P1, D, size, y)
        M2, f2 = spatial_terms(P2, D, size, y)
        rigid = L.N_SPATIAL_NU
        np.testing.assert_allclose(M2[:, :rigid], M1[:, :rigid], rtol=0,
                                   atol=1e-12 * abs(M1).max())
        np.testing.assert_allclose(f2, f1, rtol=0, atol=1e-12 * abs(f1).max())
        assert np.all(np.diag(M2)[rigid:] > np.diag(M1)[rigid:])


def test_six_dof_added_part_is_symmetric_positive_semidefinite(rng):
    config, P1, D, size = spatial(4, "strip")
    _, P2, _, _ = spatial(4, "potential")
    for _ in range(4):
        y = spatial_state(rng, config)
        M1, _ = spatial_terms(P1, D, size, y)
        M2, _ = spatial_terms(P2, D, size, y)
        added = M2 - M1
        np.testing.assert_allclose(added, added.T, rtol=0, atol=64 * EPS * abs(M1).max())
        assert np.linalg.eigvalsh(added).min() > -64 * EPS * abs(M1).max()
        assert abs(added).max() > 1e-8  # the bent panels do load the water
