"""The integral line-of-sight law (:func:`foldfin.control.los.ilos`) removes the standing
cross-track offset of a constant drift; the adaptive law at its tuned gain does not within
the same time. The plant is kinematic: a unicycle at the robot's straight speed whose
heading follows the law's psi_d with a first-order lag, pushed sideways by a constant drift
(a current across the path), so only the laws are under test."""

import math

import pytest

from foldfin.control.los import alos, ilos

SPEED = 0.187  # m/s, T2's straight speed at 0.75 Hz (the paper's figure)
DRIFT = 0.05  # m/s across the path, the current
LAG = 1.0  # s, the heading loop's time constant (a 90 degree step rises in a few s)
DT = 0.1  # s, the course's control period
LOOKAHEAD = 0.35  # m, ALOS.GAINS["lookahead"]


def _standing_offset(law, gain: float, duration: float = 150.0) -> float:
    """Mean cross-track error (m) over the last 20 s of a run along the x axis from the
    path, with the drift pushing towards +y."""
    y = psi = state = 0.0
    tail = []
    for k in range(round(duration / DT)):
        psi_d, state = law(0.0, y, state, LOOKAHEAD, gain, DT)
        psi += DT / LAG * (psi_d - psi)
        y += DT * (SPEED * math.sin(psi) + DRIFT)
        if k * DT >= duration - 20.0:
            tail.append(y)
    return sum(tail) / len(tail)


def test_ilos_removes_the_standing_offset_of_a_drift():
    # 1 mm: the integral's approach is exponential; after 130 s only rounding-level residue
    assert abs(_standing_offset(ilos, 0.05)) < 1e-3


def test_alos_at_its_tuned_gain_keeps_an_offset_the_integral_law_does_not():
    # without any state the offset is Delta tan(asin(drift / V)) = 0.097 m; ALOS at
    # gamma = 0.02 1/s removes only part of it in 150 s (its estimate moves by at most
    # gamma Delta e / sqrt(Delta^2 + e^2) per s)
    offset = _standing_offset(alos, 0.02)
    assert offset > 0.02
    assert _standing_offset(alos, 0.0) == pytest.approx(
        LOOKAHEAD * math.tan(math.asin(DRIFT / SPEED)), rel=1e-3)  # converged lag-free law


def test_alos_keeps_its_operations_in_order():
    # the adaptive law as the controller computed it inline, bit for bit
    e, beta, delta, gamma, dt = 0.123, 0.01, 0.35, 0.02, 0.1
    psi_d, nxt = alos(0.7, e, beta, delta, gamma, dt)
    assert psi_d == 0.7 - beta - math.atan(e / delta)
    assert nxt == beta + dt * gamma * delta * e / math.sqrt(delta * delta + e * e)
