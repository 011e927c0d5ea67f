"""The chordwise added mass of bending panels (``panel.added_mass = "potential"``): the
closed form of the plate's fluid energy against a panel method, and the engines against an
independent numpy evaluation (docs/model.md, "Flexible panels")."""

from __future__ import annotations

import numpy as np
import pytest
from support.plate_potential import closed_form_energy, panel_energy

RHO, HALF = 1000.0, 0.02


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
