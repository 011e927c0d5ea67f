"""The generated, compiled code equals the symbolic expressions, and the compiled engine equals
the independently derived numpy reference (Kane / Newton-Euler), at random states."""

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.model import _generated_eom as gen
from foldfin.model import engine, packing
from foldfin.model.layout import GEN_PARAM_NAMES
from foldfin.model.reference import ReferenceModel

sp = pytest.importorskip("sympy")
from foldfin.model import derivation  # noqa: E402  (needs sympy)

# Round-off: the generated code and sympy's lambdified expressions evaluate the same formulas
# in a different order; with O(10) operations per term in float64 (eps 2.2e-16), agreement to
# 1e-12 relative to the largest entry leaves four decades of margin.
RTOL_SAME_FORMULA = 1e-12


def random_state(rng):
    y = rng.normal(size=20) * 0.7
    y[3] -= np.pi / 2  # near the reference angles, but anywhere is valid
    y[6] += np.pi / 2
    return y


@pytest.fixture(scope="module")
def symbolic():
    sym = derivation.symbols()
    qf, qfd, nu = derivation.coordinates(sym)
    mass, bias = derivation.equations_of_motion(sym)
    params = [sym["par"][n] for n in GEN_PARAM_NAMES]
    args = [*qf, *nu, *params]
    return (sp.lambdify(args, mass, "numpy"), sp.lambdify(args, bias, "numpy"), sym, params)


def test_generated_rigid_terms_equal_symbolic(symbolic):
    f_mass, f_bias, _, _ = symbolic
    rng = np.random.default_rng(1)
    P = packing.gen_params(get_config("literal"))
    for _ in range(20):
        y = random_state(rng)
        # random positive parameters too: the generated code must not depend on the preset
        Pr = P * rng.uniform(0.5, 2.0, size=P.size)
        qf, nu = y[3:9], y[9:18]
        M = np.empty((9, 9))
        c = np.empty(9)
        gen.rigid_mass(np.sin(qf), np.cos(qf), Pr, M)
        gen.rigid_bias(np.sin(qf), np.cos(qf), nu, Pr, c)
        args = [*qf, *nu, *Pr]
        M_ref = np.array(f_mass(*args), dtype=float)
        c_ref = np.array(f_bias(*args), dtype=float).ravel()
        assert np.max(np.abs(M - M_ref)) <= RTOL_SAME_FORMULA * np.max(np.abs(M_ref))
        assert np.max(np.abs(c - c_ref)) <= RTOL_SAME_FORMULA * np.max(np.abs(c_ref))


@pytest.mark.parametrize("side", ["L", "R"])
@pytest.mark.parametrize("part", [0, 1, 2])
def test_generated_strip_kinematics_equal_symbolic(symbolic, side, part):
    _, _, sym, params = symbolic
    vn, g, h, n = derivation.strip_kinematics(sym, side, part)
    th, thd = sym["th"][side], sym["thd"][side]
    ga = sym["ga"][(side, part)] if part else sp.Symbol("unused_g")
    gad = sym["gad"][(side, part)] if part else sp.Symbol("unused_gd")
    args = [sym["ell"], th, ga, thd, gad, sym["vx"], sym["vy"], sym["wz"], *params]
    fn = sp.lambdify(args, [vn, *g, h, *n], "numpy")
    compiled = getattr(gen, f"strip_{side}{part}")
    rng = np.random.default_rng(2)
    P = packing.gen_params(get_config("literal"))
    for _ in range(20):
        x = rng.normal(size=7)
        ell = rng.uniform(0, 0.095)
        th, ga = x[0], x[1]
        got = np.array(compiled(ell, np.sin(th), np.cos(th), np.sin(ga), np.cos(ga), *x[2:], P))
        want = np.array([float(v) for v in fn(ell, *x, *P)])
        assert np.max(np.abs(got - want)) <= RTOL_SAME_FORMULA * max(1.0, np.max(np.abs(want)))


OPTION_SETS = [
    {},
    {"options.coupling": "full"},
    {"options.inertia": "table"},
    {"options.soft_side": "power-trailing", "joint.rest_angle": 0.1},
    {"options.passive_fin": "locked", "drive.mode": "turn-left"},
    {"options.passive_fin": "servo", "drive.mode": "turn-right"},
    {"options.hinge_stops": "spring-damper", "options.body_drag": "printed"},
    {"options.modulation_sign": "printed", "options.modulation_error": "cycle-average"},
    {"fin_hydro.quadrature_points": 7},
    # an uneven stroke (every preset has eps_T = 1): swapping T_r and T_p, or P_r and P_p,
    # changes the torque at most times, which the default sets cannot see
    {"drive.eps_t": 0.4, "drive.eps_p": 2.0},
    {"drive.eps_t": 2.5, "drive.eps_p": 4.0, "drive.mode": "turn-left",
     "options.hinge_stops": "spring-damper", "options.modulation_error": "cycle-average"},
    # each kind of current (the random states put the body up to ~2 m from the centres, so
    # the strips of one fin sample a field that varies across the robot)
    {"current.kind": "uniform", "current.speed": 0.08, "current.direction": 0.7},
    {"current.kind": "shear", "current.speed": 0.05, "current.direction": -1.2,
     "current.shear_gradient": 0.4, "current.centre_x": 0.1, "current.centre_y": -0.2,
     "options.coupling": "full"},
    {"current.kind": "jet", "current.speed": 0.1, "current.direction": 2.0,
     "current.centre_x": 0.2, "current.centre_y": 0.3, "current.width": 0.3},
    {"current.kind": "vortex", "current.circulation": 0.05, "current.core_radius": 0.2,
     "current.centre_x": -0.1, "current.centre_y": 0.2, "drive.mode": "turn-left"},
]


@pytest.mark.parametrize("overrides", OPTION_SETS, ids=lambda o: ",".join(o) or "literal")
def test_compiled_rhs_equals_numpy_reference(overrides):
    """Two derivations (symbolic Lagrange + A1-A6 as printed vs. vector Newton-Euler) agree."""
    config = get_config("literal").with_overrides(overrides)
    ref = ReferenceModel(config)
    P = packing.pack(config)
    rng = np.random.default_rng(3)
    W = engine.new_work()
    for _ in range(10):
        y = random_state(rng)
        D = np.array([rng.normal() * 0.1, rng.normal() * 0.1, config.drive.period])
        t = rng.uniform(0, 5)
        out = np.empty(20)
        engine.rhs(t, y, P, D, W, out)
        want = ref.rhs(t, y, D)
        # both solve a 9x9 system with condition number up to ~1e5 (fin vs body inertia):
        # round-off amplified by it stays below 1e-9 of the largest rate
        assert np.max(np.abs(out - want)) <= 1e-9 * np.max(np.abs(want))
        M = np.empty((9, 9))
        f = np.empty(9)
        engine.assemble(t, y, P, D, M, f, W, False)
        M_ref, f_ref, _, _ = ref.terms(t, y, D)
        assert np.max(np.abs(M - M_ref)) <= RTOL_SAME_FORMULA * np.max(np.abs(M_ref))
        assert np.max(np.abs(f - f_ref)) <= 1e-11 * np.max(np.abs(f_ref))


def test_reference_jacobians_are_the_acceleration_map():
    """The reference's analytic Jacobians equal d(acceleration)/d(nu') from its own recursive
    kinematics (exactly linear, so a unit nu' gives the column to round-off)."""
    ref = ReferenceModel(get_config("literal"))
    rng = np.random.default_rng(4)
    y = random_state(rng)
    for fin in range(2):
        for part in range(3):
            _, _, a_bar, _, jv, _, al_bar, jw = ref._jacobians(fin, part, 0.05, 0.01, y)
            for j in range(9):
                e = np.zeros(9)
                e[j] = 1.0
                _, _, a, _, _, al = ref.point(fin, part, 0.05, 0.01, y, e)
                np.testing.assert_allclose(a - a_bar, jv[:, j], atol=1e-12)
                np.testing.assert_allclose(al - al_bar, jw[:, j], atol=1e-12)
