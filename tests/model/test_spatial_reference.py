"""The six-degree-of-freedom body: compiled against the numpy reference, the planar reduction,
Lamb's coefficients.

* Compiled vs reference: :func:`foldfin.model.spatial.body_rhs` (Fossen's matrices) against
  :class:`foldfin.model.spatial.ReferenceBody` (Newton-Euler and Kirchhoff with vector
  products, scipy's rotation) at random states of random bodies (centre of gravity off the
  origin in all three axes, buoyant or heavy, both added-mass sources, random loads).
* Planar reduction: with the centre of gravity at the centre of buoyancy and neutral
  buoyancy, a planar state under a planar load has zero heave, roll and pitch accelerations
  and the surge, sway and yaw accelerations of the planar body (Eqs. 11-14 as
  :mod:`foldfin.model.reference` writes them); a run stays in the plane.
* Lamb: the spheroid's k-factors (one function, the identification's too) and Lamb's table.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from foldfin.config.params import Config
from foldfin.identification.body import LAMB_TABLE, spheroid_added_mass, spheroid_k_factors
from foldfin.model import reference_forces
from foldfin.model.layout import I_OMEGA_Z, I_PSI, I_V_X, I_V_Y
from foldfin.model.reference import ReferenceModel
from foldfin.model.spatial import ReferenceBody, SpatialBody, state
from foldfin.model.spatial.added_mass import added_mass_matrix, lamb_k_factors
from foldfin.model.spatial.kinematics import QUATERNION_GAIN, quaternion_from_euler

pytestmark = pytest.mark.usefixtures("spatial_kernels_compiled")

PLANAR = Config().with_overrides({"body3d.cg_z": 0.0})
"""Centre of gravity at the centre of buoyancy, neutral: the planar model's body."""


def random_body(rng):
    return Config().with_overrides({
        "body3d.cg_x": rng.uniform(-0.02, 0.02), "body3d.cg_y": rng.uniform(-0.01, 0.01),
        "body3d.cg_z": rng.uniform(-0.02, 0.01), "body3d.net_buoyancy": rng.uniform(-1, 1),
        "body3d.added_mass": str(rng.choice(["table", "spheroid"])),
        "body3d.roll_moment_coefficient": rng.uniform(0, 1e-3)})


def random_state(rng):
    q = rng.normal(size=4)
    return state(rng.uniform(-1, 1, 3), q / np.linalg.norm(q),
                 np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-3, 3, 3)]))


def test_compiled_body_matches_the_reference_at_random_states():
    rng = np.random.default_rng(19)
    for _ in range(40):
        config = random_body(rng)
        tau = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.02, 0.02, 3)])
        compiled = SpatialBody(config, tau)
        reference = ReferenceBody(config, tau, quaternion_gain=QUATERNION_GAIN)
        for _ in range(5):
            x = random_state(rng)
            got, want = compiled.rhs(0.0, x), reference.rhs(0.0, x)
            # the same equations in another order: round-off (1e-16) times the condition of M
            # (about 1e4: 2 kg against 3e-4 kg m^2) bounds the difference by ~1e-12 of the
            # largest rate; a wrong sign or a lost term is of the order of the rate itself
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-11 * np.abs(want).max())
        np.testing.assert_allclose(compiled.mass, reference.mass_matrix(), rtol=1e-14,
                                   atol=1e-18)


def test_the_mass_matrix_is_symmetric_positive_definite():
    for source in ("table", "spheroid"):
        config = random_body(np.random.default_rng(7)).with_overrides(
            {"body3d.added_mass": source})
        mass = SpatialBody(config).mass
        np.testing.assert_array_equal(mass, mass.T)
        assert np.linalg.eigvalsh(mass).min() > 0


def planar_accelerations(config, vx, vy, wz, force):
    """(v_x', v_y', omega_z') of the planar body (Eqs. 11-14) under ``force`` (F_x, F_y, M_z)."""
    model = ReferenceModel(config)
    y = model.y0.copy()
    y[I_V_X], y[I_V_Y], y[I_OMEGA_Z], y[I_PSI] = vx, vy, wz, 0.4
    mass, bias = model.body_terms(y)
    load = reference_forces.body_fluid_load(config, vx, vy, wz)
    return np.linalg.solve(mass, np.asarray(force) + load - bias)


def test_planar_states_under_planar_loads_follow_the_planar_body():
    rng = np.random.default_rng(12)
    for _ in range(50):
        vx, vy = rng.uniform(-0.3, 0.3, 2)
        wz = rng.uniform(-2, 2)
        force = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.01, 0.01)])
        tau = np.array([force[0], force[1], 0.0, 0.0, 0.0, force[2]])
        x = state((0.3, -0.2, -0.5), quaternion_from_euler(0.0, 0.0, 0.4), (vx, vy, 0, 0, 0, wz))
        rates = SpatialBody(PLANAR, tau).rhs(0.0, x)
        planar = planar_accelerations(PLANAR, vx, vy, wz, force)
        # two writings of the same three equations: round-off of a few operations
        np.testing.assert_allclose(rates[[7, 8, 12]], planar, rtol=1e-12,
                                   atol=1e-12 * np.abs(planar).max())
        # heave, roll and pitch accelerations and the out-of-plane rates: zero to round-off
        assert np.abs(rates[[2, 4, 5, 9, 10, 11]]).max() <= 1e-15


def test_a_planar_run_stays_in_the_plane():
    tau = np.array([0.05, 0.02, 0.0, 0.0, 0.0, 0.002])
    x0 = state((0, 0, -0.3), (1, 0, 0, 0), (0.1, 0.01, 0, 0, 0, 0.3))
    sol = solve_ivp(SpatialBody(PLANAR, tau).rhs, (0, 3), x0, method="DOP853", rtol=1e-10,
                    atol=1e-12)
    assert sol.success
    # z stays at its start, q keeps eps_1 = eps_2 = 0, w = p = q = 0: to round-off
    assert np.abs(sol.y[2] + 0.3).max() <= 1e-15
    assert np.abs(sol.y[[4, 5, 9, 10, 11]]).max() <= 1e-15
    assert np.ptp(sol.y[0]) > 0.1  # and it moved in the plane


def test_lamb_factors_have_one_owner():
    # the identification's k-factors are the model's function, not a second copy
    assert spheroid_k_factors is lamb_k_factors


def test_lamb_factors_match_lambs_table():
    for ratio, *table in LAMB_TABLE:
        # Lamb printed 3 decimals: half a unit of the third is 5e-4; the table's largest
        # deviation is 2.2e-3 (k2 at a/b = 2.00), docs/identification.md
        np.testing.assert_allclose(lamb_k_factors(1.0, 1.0 / ratio), table, atol=2.3e-3)


def test_spheroid_added_mass_holds_the_planar_three_and_axial_symmetry():
    config = Config().with_overrides({"body3d.added_mass": "spheroid"})
    diagonal = np.diag(added_mass_matrix(config))
    b = config.body
    lamb = spheroid_added_mass(b.semi_axis_a, b.semi_axis_b)
    np.testing.assert_allclose(diagonal[[0, 1, 5]], [lamb.m_x, lamb.m_y, lamb.j_z], rtol=1e-12)
    assert diagonal[2] == diagonal[1] and diagonal[4] == diagonal[5] and diagonal[3] == 0.0
    # Table II is not the spheroid of its own semi-axes (docs/model.md): 3.8x, 2.2x, 2.0x
    table = np.diag(added_mass_matrix(Config()))
    np.testing.assert_allclose(table[[0, 1, 5]] / diagonal[[0, 1, 5]], [3.80, 2.19, 1.96],
                               rtol=5e-3)  # the three ratios as docs/model.md prints them
    bh = config.body_hydro
    np.testing.assert_array_equal(table, [bh.added_mass_x, bh.added_mass_y, bh.added_mass_y,
                                          0.0, bh.added_inertia_z, bh.added_inertia_z])


def test_a_sphere_has_half_its_displaced_mass_and_no_added_inertia():
    assert lamb_k_factors(0.1, 0.1) == (0.5, 0.5, 0.0)
    assert math.isclose(lamb_k_factors(1.0, 0.9999)[0], 0.5, rel_tol=1e-3)


def test_body3d_section_validates_each_field():
    for key, value, text in [("body3d.inertia_x", 0.0, "body3d.inertia_x: must be > 0"),
                             ("body3d.tank_depth", -1.0, "body3d.tank_depth: must be > 0"),
                             ("body3d.roll_damping", -1e-4, "body3d.roll_damping: must be >= 0"),
                             ("body3d.added_mass", "lamb", "body3d.added_mass: must be one of"),
                             ("body3d.dynamics", "3d", "body3d.dynamics: must be one of")]:
        with pytest.raises(ValueError, match=text.replace(".", r"\.")):
            Config().with_overrides({key: value})
    assert Config().body3d.metacentric_height == 0.005
    assert Config().body3d.dynamics == "planar"  # the planar model is the default


def test_the_reference_imports_no_compiled_kernel():
    # if it called body_rhs's kernels, a bug in one would sit on both sides of the
    # compiled-vs-reference test; the one name it takes from the package is Lamb's plain
    # closed form, checked above against the identification's and Lamb's table
    import ast
    from pathlib import Path

    import foldfin.model.spatial.reference as reference

    tree = ast.parse(Path(reference.__file__).read_text())
    imported = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported.update({alias.name: () for alias in node.names})
        elif isinstance(node, ast.ImportFrom):
            imported[node.module] = tuple(alias.name for alias in node.names)
    assert "numba" not in imported
    assert {m: names for m, names in imported.items() if m.startswith("foldfin.model")} == {
        "foldfin.model.spatial.added_mass": ("lamb_k_factors",)}
