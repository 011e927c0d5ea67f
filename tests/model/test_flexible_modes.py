"""The bending panels reduced to their lowest clamped modes (``panel.modes``,
:mod:`foldfin.model.flexible.modes`).

* Every mode kept (``modes = n - 1``: Phi square and invertible) is the chain: the same
  equations in another basis, so the accelerations and channels equal ``modes = 0``'s at
  random states to round-off, planar and six-DOF, both couplings, a locked turning fin.
* Energy with the fluid off under ``modes = 1``: kinetic energy plus the springs' changes by
  the motors' work less what the dampers dissipate (the constraint forces do no work).
* The reduced clamped panel: its frequencies are the chain's lowest, and its static tip
  deflection under a uniform pressure is the chain's with every mode and, with the first
  alone, within the first mode's share derived from Euler-Bernoulli.
* A run stays in span(Phi_k): the dropped modal coordinates stay at round-off.
* The refusals name the field and the value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from foldfin.config import get_config
from foldfin.model.flexible import engine as fe
from foldfin.model.flexible import spatial as fs
from foldfin.model.flexible.beam import clamped_panel, pressure_load, static_tip_deflection
from foldfin.model.flexible.modes import STRIDE, dropped, modal, solve_modes
from foldfin.model.flexible.packing import F_PHI, n_nu, n_state, pack_flexible
from foldfin.model.flexible.segments import (
    Outline,
    bending_stiffness,
    chain,
    outline_of,
    panel_modes,
    segments,
)
from foldfin.model.layout import N_OUT, N_STATE
from foldfin.model.scenario import initial_discrete
from foldfin.simulation import Stepper, simulate, state_table
from tests.model.test_flexible_spatial import random_state as spatial_state
from tests.support import euler_bernoulli as eb
from tests.support.energy_balance import balance, fluid_off

pytestmark = pytest.mark.usefixtures("flexible_kernels_compiled")

CASES = {"paper coupling": {}, "full coupling": {"options.coupling": "full"},
         "locked passive fin turning": {"drive.mode": "turn-left",
                                        "options.passive_fin": "locked"}}
TPU = {"panel.material": "TPU"}


def planar_state(rng, n):
    y = rng.normal(size=n) * 0.5
    y[3] -= np.pi / 2
    y[6] += np.pi / 2
    return y


@pytest.mark.parametrize("n", [2, 4])
@pytest.mark.parametrize("name", list(CASES))
def test_every_mode_kept_is_the_chain_planar(name, n, rng):
    config = get_config("paper").with_overrides({**CASES[name], **TPU, "panel.segments": n})
    P0, P1 = pack_flexible(config), pack_flexible(config.with_overrides({"panel.modes": n - 1}))
    D, W = initial_discrete(config), fe.new_work(n_nu(config))
    size = n_state(config)
    for _ in range(8):
        y = planar_state(rng, size)
        a, b = np.zeros(size), np.zeros(size)
        fe.rhs(0.3, y, P0, D, W, a)
        fe.rhs(0.3, y, P1, D, W, b)
        # the same equations solved in the modal basis (mass-normalised, so conditioned like
        # the chain's): measured within 3e-15 of the largest rate; 1e-11 of it holds that
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-11 * np.max(np.abs(a)))
        nu_a, nu_b = np.zeros(n_nu(config)), np.zeros(n_nu(config))
        out_a, out_b = np.zeros(N_OUT), np.zeros(N_OUT)
        fe.evaluate(0.3, y, P0, D, W, nu_a, out_a)
        fe.evaluate(0.3, y, P1, D, W, nu_b, out_b)
        np.testing.assert_allclose(nu_b, nu_a, rtol=0, atol=1e-11 * np.max(np.abs(nu_a)))
        np.testing.assert_allclose(out_b, out_a, rtol=1e-10, atol=1e-11 * np.max(np.abs(out_a)))


@pytest.mark.parametrize("n", [2, 4])
@pytest.mark.parametrize("name", list(CASES))
def test_every_mode_kept_is_the_chain_six_dof(name, n, rng):
    config = get_config("paper").with_overrides({**CASES[name], **TPU, "panel.segments": n,
                                                 "body3d.dynamics": "six-dof"})
    P0 = fs.pack_spatial_flexible(config)
    P1 = fs.pack_spatial_flexible(config.with_overrides({"panel.modes": n - 1}))
    D, W = initial_discrete(config), fs.new_work(fs.n_nu(config))
    size = fs.start_state(config).size
    for _ in range(8):
        y = spatial_state(rng, size)
        y[size - 8 * (n - 1):] = rng.normal(size=8 * (n - 1)) * 0.3
        a, b = np.zeros(size), np.zeros(size)
        fs.rhs(0.3, y, P0, D, W, a)
        fs.rhs(0.3, y, P1, D, W, b)
        # the 12 + 4 (n - 1) dense solve in either basis: measured within 4e-14 of the
        # largest rate; 1e-11 of it holds that
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-11 * np.max(np.abs(a)))


@pytest.fixture(scope="module")
def conservative_run():
    # 1.5 Hz halves the run that four strokes need; a loss factor of 0.5 gives the bending
    # dampers the share of the work they take at 0.75 Hz with TPU's 0.1
    config = fluid_off(**{"panel.segments": 4, "panel.modes": 1, "panel.loss_factor": 0.5,
                          "drive.frequency": 1.5, "run.duration": 2.7})
    return config, simulate(config)


def test_energy_is_conserved_with_the_fluid_off_on_the_first_mode(conservative_run):
    config, result = conservative_run
    assert result.status == "success"
    energy, work, dissipated, bending = balance(config, result)
    assert np.max(np.abs(result["beta_L1_1"])) > 1e-3  # the panels bend
    drift = energy - energy[0] - (work - dissipated)
    # rtol 1e-10 makes the integration error negligible; the trapezoid rule on the 400 Hz
    # samples of smooth signals at 1.5 Hz with the first bending mode in them leaves 6.1e-5
    # of the work done, measured. The bending dampers take 1.5e-3 of it (asserted), so the
    # bound catches an error of 10 % in their power
    assert bending[-1] > 1.4e-3 * work[-1]
    assert np.max(np.abs(drift)) < 1.5e-4 * np.max(np.abs(work))
    assert work[-1] > 0  # the motors did work


def clamped_solve(P, M_panel, f_panel):
    """:func:`solve_modes` on four copies of one panel's clamped system and no rigid speed:
    the reduced solution of ``M x = f`` for the first panel."""
    nb = M_panel.shape[0]
    M = np.kron(np.eye(4), M_panel)
    f = np.tile(f_panel, 4)
    x = np.zeros(4 * nb)
    solve_modes(P, 0, 0, M, f, x)
    for p in range(1, 4):  # the copies solve alike
        np.testing.assert_array_equal(x[p * nb:(p + 1) * nb], x[:nb])
    return x[:nb]


@pytest.mark.parametrize("n", [4, 6])
@pytest.mark.parametrize("modes", [1, 2])
def test_reduced_clamped_panel_rings_at_the_chains_lowest_frequencies(n, modes):
    config = get_config("paper").with_overrides({"panel.segments": n, "panel.modes": modes})
    panel = clamped_panel(segments(config))
    omega, phi = panel.modes()
    P = pack_flexible(config)
    # the reduced panel's stiffness and mass: T^T K T, T^T M T by the engine's own solve
    # (free vibration M beta'' = -K beta in the kept modes: beta'' = -omega_i^2 beta)
    for i in range(modes):
        accel = clamped_solve(P, panel.mass, -panel.stiffness @ phi[:, i])
        # a projection and a small solve of well-scaled (mass-normalised) numbers: 1e-12
        np.testing.assert_allclose(accel, -omega[i] ** 2 * phi[:, i], rtol=0,
                                   atol=1e-12 * omega[i] ** 2 * np.max(np.abs(phi[:, i])))
    assert math.sqrt(-clamped_solve(P, panel.mass, -panel.stiffness @ phi[:, 0])[0]
                     / phi[0, 0]) == pytest.approx(omega[0], rel=1e-12)


def reduced_tip(seg, modes):
    """The tip deflection (m) of the clamped panel of ``seg`` under 1 Pa on the lowest
    ``modes`` clamped modes, by the engine's solve of ``T^T K T eta = T^T Q``."""
    config = get_config("paper").with_overrides({"panel.segments": seg.n, "panel.modes": modes})
    P = pack_flexible(config)
    nb = seg.n - 1
    phi = panel_modes(seg)[1]  # the packed Phi is the paper panel's: this chain's instead
    for a in range(nb):
        P[F_PHI + a * STRIDE:F_PHI + a * STRIDE + nb] = phi[a]
    beta = clamped_solve(P, np.diag(seg.stiffness), pressure_load(seg, 1.0))
    return float(beta @ (seg.edges[-1] - seg.edges[1:-1]))


def first_mode_share():
    """Euler-Bernoulli's uniform cantilever: the first mode's share of the tip deflection under
    a uniform load, ``phi(1) int phi / (beta_1^4 int phi^2)`` over ``1 / 8`` (unit length,
    EI, load; ``omega_1^2 = beta_1^4``)."""
    b = 1.8751040687119611  # first root of cos b cosh b = -1
    s = (math.cosh(b) + math.cos(b)) / (math.sinh(b) + math.sin(b))

    def shape(x):
        return math.cosh(b * x) - math.cos(b * x) - s * (math.sinh(b * x) - math.sin(b * x))

    mean = quad(shape, 0, 1)[0]
    norm = quad(lambda x: shape(x) ** 2, 0, 1)[0]
    return shape(1.0) * mean / (b**4 * norm) * 8


PLA = {"thickness": 1.24e-3, "density": 1209.0, "youngs_modulus": 3.5e9, "loss_factor": 0.02,
       "n_gauss": 4}


@pytest.mark.parametrize("n", [4, 6])
def test_static_tip_deflection_of_the_reduced_rectangle(n):
    seg = chain(Outline(0.08, 0.04, 0.04), n, **PLA)
    ei = PLA["youngs_modulus"] * PLA["thickness"] ** 3 / 12 * 0.08
    exact = 1.0 * 0.08 * 0.04**4 / (8 * ei)
    full = static_tip_deflection(seg, 1.0)
    assert full == pytest.approx(exact, rel=1e-12)  # the chain is exact from 3 segments
    # every mode: the chain's solution in another basis, to round-off
    assert reduced_tip(seg, n - 1) == pytest.approx(full, rel=1e-12)
    # the first mode alone overshoots: Euler-Bernoulli's share is 1.0134 (the second mode
    # takes back 1.3 %); the chain's first mode converges to Euler-Bernoulli's (frequency
    # within 1e-3 from three segments, test_flexible_beam.py), measured 1.0141 (n = 4) and
    # 1.0134 (n = 6): 1e-3 holds them
    share = first_mode_share()
    assert share == pytest.approx(1.0134, abs=1e-4)
    assert reduced_tip(seg, 1) / exact == pytest.approx(share, abs=1e-3)
    # two modes: within 0.1 % (measured -1.2e-4 and -8.8e-4)
    assert reduced_tip(seg, 2) == pytest.approx(exact, rel=1e-3)


@pytest.mark.parametrize("n", [4, 6])
def test_static_tip_deflection_of_the_reduced_trapezoid(n):
    config = get_config("paper").with_overrides({"panel.segments": n})
    outline = outline_of(config)
    seg = segments(config)
    full = static_tip_deflection(seg, 1.0)
    reference = eb.tip_deflection(outline.longest, lambda s: float(outline.width(s)),
                                  bending_stiffness(config), 1.0)
    assert reduced_tip(seg, n - 1) == pytest.approx(full, rel=1e-12)
    # the paper's trapezoid is widest at the tip, where the load's lever is longest: the first
    # mode's share grows to 1.047 (n = 4) and 1.046 (n = 6) of the chain's; the chain itself
    # is within 1.3 % of the beam (test_flexible_beam.py); 6 % against the chain and 7.5 %
    # against the beam hold them
    one = reduced_tip(seg, 1)
    assert 1.0 < one / full < 1.06
    assert abs(one / reference - 1) < 0.075
    # two modes: within 0.6 % of the chain (measured -3.8e-4 and -5.2e-3)
    assert reduced_tip(seg, 2) == pytest.approx(full, rel=6e-3)


def test_a_run_stays_in_the_kept_modes():
    config = get_config("paper").with_overrides({"panel.segments": 4, "panel.modes": 1,
                                                 **TPU, "run.duration": 6.0})
    result = simulate(config)
    assert result.status == "success"
    names = [slot.name for slot in state_table(config)]
    Y = np.column_stack([result[name] if name in result.channels else
                         np.zeros(result.time.size) for name in names])
    kept = np.max(np.abs(modal(config, Y, N_STATE)[..., :1]))
    rest = np.max(np.abs(dropped(config, Y, N_STATE)))
    # the panels bend: beta ~ 1e-2 rad (modal coordinates in rad sqrt(kg m^2): Phi^T M beta)
    assert np.max(np.abs(Y[:, N_STATE:N_STATE + 12])) > 1e-3
    # every stage derivative lies in span(Phi_k) to round-off (~1e-16 of it); the dropped
    # coordinates of the angles grow at most linearly with the dropped rates' round-off
    # over the run's steps: below 1e-12 of the kept ones (measured 4e-16), 1e-10 leaves room
    assert rest < 1e-10 * kept


def test_refusals_name_the_field_and_the_value():
    paper = get_config("paper").with_overrides({"panel.segments": 4})
    with pytest.raises(ValueError, match=r"^panel\.modes: .* got 4$"):
        paper.with_overrides({"panel.modes": 4})
    with pytest.raises(ValueError, match=r"^panel\.modes: .*-1"):
        paper.with_overrides({"panel.modes": -1})
    # read only with segments > 1, as the other bending fields
    assert get_config("paper").with_overrides({"panel.modes": 3}).panel.modes == 3
    with pytest.raises(ValueError, match=r"^panel\.modes: .*'ros34pw2'.* got 1$"):
        paper.with_overrides({"panel.modes": 1, "solver.method": "ros34pw2"})
    config = paper.with_overrides({"panel.modes": 2, **TPU})
    y0 = Stepper(config).y.copy()
    y0[N_STATE:N_STATE + 3] = panel_modes(segments(config))[1][:, 2] * 1e-3  # the third mode
    with pytest.raises(ValueError, match=r"^y0: .*panel\.modes = 2"):
        Stepper(config, y0)
    with pytest.raises(ValueError, match=r"^y0: .*panel\.modes = 2"):
        simulate(config, y0=y0)
    y0[N_STATE:N_STATE + 3] = panel_modes(segments(config))[1][:, 1] * 1e-3  # a kept mode
    Stepper(config, y0)
