"""An uneven stroke (eps_T != 1, eps_P != 3): the drive torque at mid-recovery and mid-power.

Every preset has eps_T = 1, T_r = T_p, so swapping the recovery and power durations (or
reading eps_T upside down) changes nothing any preset run can see. Here the torque channel of
the engine, at states where the modulation of Eq. 17 vanishes (each fin exactly at its
reference angle), must equal the drive's peaks: +P_r at T_r / 2 (recovery, tau > 0) and -P_p
at T_r + T_p / 2 (power); and the stroke changes sign exactly at T_r.
"""

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.model import engine, packing
from foldfin.model.layout import I_THETA_L, I_THETA_R, N_OUT, OUTPUT_INDEX
from foldfin.model.reference import ReferenceModel

UNEVEN = [(0.4, 2.0), (2.5, 4.0), (1.0, 3.0)]


def torques_at(config, t):
    """(tau_L, tau_R) of the engine at time t with both fins at their reference angles."""
    ref = ReferenceModel(config)
    y = ref.y0.copy()
    assert y[I_THETA_R] == config.drive.theta_ref and y[I_THETA_L] == -config.drive.theta_ref
    nudot, out = np.zeros(9), np.zeros(N_OUT)
    engine.evaluate(t, y, packing.pack(config), ref.D0.copy(), engine.new_work(), nudot, out)
    return out[OUTPUT_INDEX["tau_L"]], out[OUTPUT_INDEX["tau_R"]]


@pytest.mark.parametrize("eps_t,eps_p", UNEVEN)
@pytest.mark.parametrize("cycle", [0, 3])
def test_torque_peaks_at_mid_recovery_and_mid_power(eps_t, eps_p, cycle):
    c = get_config("literal").with_overrides({"drive.eps_t": eps_t, "drive.eps_p": eps_p})
    d = c.drive
    # the drive's own durations and peaks (Sec. 4.3): T_r / T_p = eps_T, P_p / P_r = eps_P,
    # T_r + T_p = 1 / f, (P_r + P_p) / 2 = P_m
    assert d.recovery_time / d.power_time == pytest.approx(eps_t, rel=1e-14)
    assert d.power_peak / d.recovery_peak == pytest.approx(eps_p, rel=1e-14)
    assert d.recovery_time + d.power_time == pytest.approx(1 / d.frequency, rel=1e-14)
    assert d.recovery_peak + d.power_peak == pytest.approx(2 * d.mean_amplitude, rel=1e-14)
    start = cycle * d.period
    # sin(pi/2) = 1 to round-off: the peaks to 1e-12 relative
    tau_l, tau_r = torques_at(c, start + d.recovery_time / 2)
    assert tau_r == pytest.approx(d.recovery_peak, rel=1e-12)
    assert tau_l == pytest.approx(-d.recovery_peak, rel=1e-12)  # the left fin mirrors
    tau_l, tau_r = torques_at(c, start + d.recovery_time + d.power_time / 2)
    assert tau_r == pytest.approx(-d.power_peak, rel=1e-12)
    assert tau_l == pytest.approx(d.power_peak, rel=1e-12)
    # recovery is positive up to T_r and the power stroke negative after it (a quarter of
    # each stroke away from the switch, where |sin| = 0.71 of the peak)
    assert torques_at(c, start + 0.75 * d.recovery_time)[1] == pytest.approx(
        d.recovery_peak * np.sin(0.75 * np.pi), rel=1e-12)
    assert torques_at(c, start + d.recovery_time + 0.25 * d.power_time)[1] == pytest.approx(
        -d.power_peak * np.sin(0.25 * np.pi), rel=1e-12)


def test_swapped_durations_would_be_seen():
    """With eps_T = 0.4 the recovery stroke is shorter than the power stroke: at mid-power of
    the swapped reading (T_p / 2 after a start) the true waveform is already in its power
    stroke, so its torque is negative where the swapped one would be +P_r."""
    c = get_config("literal").with_overrides({"drive.eps_t": 0.4, "drive.eps_p": 2.0})
    d = c.drive
    assert d.recovery_time < d.power_time / 2
    _, tau_r = torques_at(c, d.power_time / 2)
    # 0.1 of the way into the power stroke: -P_p sin(0.1 pi) = -0.31 P_p
    assert tau_r == pytest.approx(-d.power_peak * np.sin(
        np.pi * (d.power_time / 2 - d.recovery_time) / d.power_time), rel=1e-12)
    assert tau_r < -0.3 * d.power_peak
