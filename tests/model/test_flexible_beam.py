"""The bending panel against beam theory, in air with the hinge clamped
(:mod:`foldfin.model.flexible.beam`, docs/model.md, "Flexible panels").

* A uniform rectangle: the tip deflection under a uniform load equals Euler-Bernoulli's
  q L^4 / (8 E I) exactly from n = 3 (the joints at Gauss-Legendre stations integrate the
  quartic unit-load integrand exactly), and the first frequency approaches
  1.875^2 / (2 pi) sqrt(E I / (rho A L^4)).
* The paper's trapezoid (a beam along the chord whose width tapers from the span to 0):
  against a cubic-Hermite finite-element beam (tests/support/euler_bernoulli.py, no shared
  code), within 2 % (deflection) and 3 % (frequency) from the recommended n = 4 on.
* The engine's own bending block of M at the straight, clamped panel without water is the
  beam module's mass matrix, so the checks above are checks of the engine's inertia.
"""

import math

import numpy as np
import pytest

from foldfin.config import Config
from foldfin.model.flexible.beam import clamped_panel, free_decay, static_tip_deflection
from foldfin.model.flexible.segments import Outline, chain, outline_of, segments
from tests.support import euler_bernoulli as eb

PLA = {"thickness": 1.24e-3, "density": 1209.0, "youngs_modulus": 3.5e9, "loss_factor": 0.02,
       "n_gauss": 4}
BETA_1 = 1.8751040687119611  # first root of cos b cosh b = -1


def rectangle(n):
    return chain(Outline(0.08, 0.04, 0.04), n, **PLA)


def test_rectangle_tip_deflection_is_euler_bernoulli_from_three_segments():
    ei = PLA["youngs_modulus"] * PLA["thickness"] ** 3 / 12 * 0.08
    exact = 1.0 * 0.08 * 0.04**4 / (8 * ei)
    assert static_tip_deflection(rectangle(2), 1.0) == pytest.approx(exact / 2, rel=1e-12)
    for n in (3, 4, 6, 8):  # Gauss with n - 1 >= 2 nodes is exact for the quartic integrand
        assert static_tip_deflection(rectangle(n), 1.0) == pytest.approx(exact, rel=1e-12)


def test_rectangle_first_frequency_converges_to_euler_bernoulli():
    ei = PLA["youngs_modulus"] * PLA["thickness"] ** 3 / 12 * 0.08
    rho_a = PLA["density"] * PLA["thickness"] * 0.08
    exact = BETA_1**2 * math.sqrt(ei / (rho_a * 0.04**4))
    errors = [abs(clamped_panel(rectangle(n)).modes()[0][0] / exact - 1) for n in (3, 4, 8)]
    assert errors[0] < 0.03  # the 3 %: 1.0 % at n = 3
    # n = 4 and beyond: 3e-4 and 2e-4, the rotary inertia of the segments (t^2/12 and their
    # chord extent), which Euler-Bernoulli leaves out; 1e-3 holds it with room
    assert errors[1] < 1e-3 and errors[2] < 1e-3


@pytest.mark.parametrize("n, deflection_tol, frequency_tol", [(4, 0.02, 0.03), (8, 0.005, 0.005)])
def test_tapered_panel_against_a_finite_element_beam(n, deflection_tol, frequency_tol):
    config = Config().with_overrides({"panel.segments": n})
    outline = outline_of(config)
    p = config.panel
    bending = p.youngs_modulus * p.thickness**3 / 12
    width = lambda s: float(outline.width(s))  # noqa: E731
    reference = eb.tip_deflection(outline.longest, width, bending, 1.0)
    omega = eb.first_frequency(outline.longest, width, bending, p.density * p.thickness)
    seg = segments(config)
    assert static_tip_deflection(seg, 1.0) == pytest.approx(reference, rel=deflection_tol)
    assert clamped_panel(seg).modes()[0][0] == pytest.approx(omega, rel=frequency_tol)


def test_free_decay_rings_at_the_first_frequency_with_the_loss_factor():
    config = Config().with_overrides({"panel.segments": 4, "panel.material": "TPU"})
    from foldfin.model.flexible.beam import first_frequency

    omega = first_frequency(config)
    seg = segments(config)
    panel = clamped_panel(seg)
    t = np.linspace(0, 20 * 2 * math.pi / omega, 4001)
    tip = panel.tip_deflection(free_decay(seg, t, 1e-3))
    assert tip[0] == pytest.approx(1e-3, rel=1e-12)
    peaks = [i for i in range(1, t.size - 1) if tip[i] > tip[i - 1] and tip[i] > tip[i + 1]]
    period = np.mean(np.diff(t[peaks[2:12]]))
    zeta = config.panel.loss_factor / 2
    # the higher modes die out within a few cycles; the first mode then rings at its damped
    # frequency (sample spacing 1/200 of a period bounds the error of a peak's time)
    assert 2 * math.pi / period == pytest.approx(omega * math.sqrt(1 - zeta**2), rel=0.01)
    decrement = math.log(tip[peaks[2]] / tip[peaks[12]]) / 10
    assert decrement == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=0.02)
