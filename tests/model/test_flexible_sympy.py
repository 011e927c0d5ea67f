"""The compiled engine of bending panels against a symbolic Lagrangian of the same tree.

:mod:`sympy_flexible` (tests/support) derives the fins' mass matrix, velocity-product vector
and the generalised forces of the bending springs, dampers and weights from the parts'
positions and rotation matrices, with no code of :mod:`foldfin.model.flexible.engine`. With
the fluid off (no strip drag or added mass, no body hydrodynamics), the engine's ``M`` and
``f`` of ``M nu' = f`` (:func:`foldfin.model.flexible.engine.terms`) are that reference plus
the planar engine's own body, drive and rubber-joint pieces, entry by entry:

* at random states, for n = 2, 3 and 4 (the recommended n), in both couplings (the fins'
  inertia on every row with ``coupling = "full"``, on the fin and bending rows only with the
  paper's);
* and for another fin: a TPU panel tapering the other way (longest chord at the root), of
  another span and hinge offset, so that no parameter agrees by a coincidence of the paper's;
* one segment per panel: the reference is the generated rigid model, which checks the
  reference's own conventions;
* the comparison is sharp: the engine with one segment's span-chord product of inertia of
  the wrong sign, or without the segments' weight, fails it by orders of magnitude.
"""

import numpy as np
import pytest

from foldfin.config import get_config
from foldfin.model import _generated_eom as gen
from foldfin.model import engine
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible.packing import F_INERTIA, F_WEIGHT, n_nu, n_state, pack_flexible
from foldfin.model.inertia import with_geometry
from foldfin.model.kernels.joints import buoyancy_torque
from foldfin.model.layout import FIN_STRIDE, J_GAMMA_L1_DOT, N_BODY, N_NU, N_STATE
from foldfin.model.packing import P_WEIGHT_MOMENT, pack
from foldfin.model.scenario import initial_discrete

pytest.importorskip("sympy")
import sympy_flexible  # noqa: E402  (needs sympy)

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

FLUID_OFF = {"fin_hydro.inertia_coefficient": 0.0, "fin_hydro.drag_coefficient": 0.0,
             "body_hydro.added_mass_x": 0.0, "body_hydro.added_mass_y": 0.0,
             "body_hydro.added_inertia_z": 0.0, "body_hydro.drag_coefficient": 0.0,
             "body_hydro.lift_coefficient": 0.0, "body_hydro.moment_coefficient": 0.0}
"""No strip or body fluid load. The water's density stays, so each segment's weight less its
buoyancy is not zero (PLA, 1209 kg/m^3), and the PLA loss factor gives the bending dampers."""

RTOL = 1e-10
"""Each entry against the sum of the magnitudes of its reference's terms (its round-off scale
in any order of evaluation; with the planar pieces' own magnitudes added). Two float64
evaluations of the same quantity by different formulas differ by a few eps = 2.2e-16 of that
scale (measured: at most 6.3e-16 over every case here). A wrong term shows far above it: one
segment's mass off by 1e-6 of itself at 2e-7, the sign of the middle segment's span-chord
product at 0.1, the weight left out at 0.5 (the last two: test_the_comparison_sees_a_wrong_term).
1e-10 leaves five decades of margin over the round-off and three under a part-per-million
error."""

T = 0.3
"""Time of the checks (s): the drive torque is not zero there."""


@pytest.fixture(scope="module")
def trees():
    """The symbolic tree of each n (sympy: 0.3, 0.6, 1.5 s for n = 2, 3, 4)."""
    cache = {}

    def tree(config):
        n = config.panel.segments
        if n not in cache:
            cache[n] = sympy_flexible.flexible_tree(config)
        return cache[n]

    return tree


def random_state(rng, n):
    y = rng.normal(size=n) * 0.5
    y[3] -= np.pi / 2
    y[6] += np.pi / 2
    return y


def mismatch(config, PF, tree, y):
    """The largest entry of |engine - reference| / scale over M and f at the state ``y``."""
    n = config.panel.segments
    size = n_nu(config)
    D = initial_discrete(config)
    M, f = np.zeros((size, size)), np.zeros(size)
    fe.terms(T, y, PF, D, fe.new_work(size), M, f)
    # the planar engine's own pieces: the body (Kirchhoff rows of its rigid hull), the drive,
    # actuator damping and hinge stops, the rubber joints
    M_ref, f_ref = np.zeros((size, size)), np.zeros(size)
    engine.body_terms(y, PF, M_ref, f_ref)
    engine.hinge_terms(T, y, PF, D, f_ref)
    for fin in range(2):
        for k in range(2):
            f_ref[J_GAMMA_L1_DOT + FIN_STRIDE * fin + k] += engine.rubber_joint(y, PF, fin, k)
    M_scale, f_scale = np.abs(M_ref), np.abs(f_ref)
    nb = 4 * (n - 1)
    q = np.concatenate([y[3:9], y[N_STATE:N_STATE + nb]])
    nu = np.concatenate([y[9:18], y[N_STATE + nb:]])
    (mass, bias, forces), (mass_mag, bias_mag, forces_mag) = tree.evaluate(q, nu)
    first = 0 if config.options.coupling == "full" else N_BODY
    M_ref[first:] += mass[first:]
    f_ref[first:] += forces[first:] - bias[first:]
    M_scale[first:] += mass_mag[first:]
    f_scale[first:] += forces_mag[first:] + bias_mag[first:]
    worst = 0.0
    for got, want, scale in ((M, M_ref, M_scale), (f, f_ref, f_scale)):
        err = np.abs(got - want)
        # an entry with no term in the reference is structurally zero: exactly so in both
        assert np.all(err[scale == 0.0] == 0.0)
        worst = max(worst, np.max(err[scale > 0] / scale[scale > 0]))
    return worst


@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_engine_is_the_symbolic_lagrangian(n, coupling, trees, rng):
    config = get_config("paper").with_overrides({**FLUID_OFF, "panel.segments": n,
                                                 "options.coupling": coupling})
    PF, tree = pack_flexible(config), trees(config)
    for _ in range(10):
        assert mismatch(config, PF, tree, random_state(rng, n_state(config))) < RTOL


@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_engine_is_the_symbolic_lagrangian_for_another_fin(coupling, rng):
    base = get_config("paper").with_overrides({**FLUID_OFF, "panel.segments": 3,
                                               "panel.material": "TPU",
                                               "options.coupling": coupling})
    config = with_geometry(base, span=0.07, root_chord=0.035, tip_chord=0.015,
                           root_offset=0.02)
    PF, tree = pack_flexible(config), sympy_flexible.flexible_tree(config)
    for _ in range(10):
        assert mismatch(config, PF, tree, random_state(rng, n_state(config))) < RTOL


def test_one_segment_reference_is_the_generated_rigid_model(trees, rng):
    config = get_config("paper").with_overrides({**FLUID_OFF, "panel.segments": 1})
    tree = trees(config)
    P = pack(config)
    for _ in range(10):
        y = random_state(rng, N_STATE)
        qf, nu = y[3:9], y[9:18]
        M, c = np.empty((N_NU, N_NU)), np.empty(N_NU)
        gen.rigid_mass(np.sin(qf), np.cos(qf), P, M)
        gen.rigid_bias(np.sin(qf), np.cos(qf), nu, P, c)
        Q = np.zeros(N_NU)
        for fin in range(2):
            for k in range(2):
                Q[J_GAMMA_L1_DOT + FIN_STRIDE * fin + k] = buoyancy_torque(
                    qf[3 * fin + 1 + k], k + 1, P[P_WEIGHT_MOMENT])
        (mass, bias, forces), (mass_mag, bias_mag, forces_mag) = tree.evaluate(qf, nu)
        # the same tree by two derivations (sympy on the rigid panel's symbols, sympy on the
        # one segment's numbers): round-off of each entry's terms, as RTOL says
        assert np.all(np.abs(mass - M) <= RTOL * mass_mag)
        assert np.all(np.abs(bias - c) <= RTOL * bias_mag)
        assert np.all(np.abs(forces - Q) <= RTOL * forces_mag)


@pytest.mark.parametrize("slot", ["product", "weight"])
def test_the_comparison_sees_a_wrong_term(slot, trees, rng):
    config = get_config("paper").with_overrides({**FLUID_OFF, "panel.segments": 3,
                                                 "options.coupling": "full"})
    PF = pack_flexible(config)
    if slot == "product":
        PF[F_INERTIA + 4 * 1 + 3] *= -1.0  # the middle segment's span-chord product
    else:
        PF[F_WEIGHT:F_WEIGHT + 3] = 0.0
    y = random_state(rng, n_state(config))
    assert mismatch(config, PF, trees(config), y) > 1e-3
