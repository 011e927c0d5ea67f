"""Behaviour the mutation campaign found untested in ``control/``, on values that tell right
from wrong."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.control.scoring import step_response


def test_a_step_response_is_measured_inside_its_window_only():
    # a 90 degree step at 2 s reached by a 2 s ramp, then a jump back to 0 at the window's
    # end (the next step): only [start, end] is measured
    dt, start, end, target = 0.01, 2.0, 6.0, math.pi / 2
    t = np.round(np.arange(0.0, 10.0 + dt / 2, dt), 10)
    psi = np.where(t < start, 0.0, target * np.minimum(1.0, (t - start) / 2.0))
    psi = np.where(t > end, 0.0, psi)
    r = step_response(t, psi, target, start, end)
    assert r.size_deg == pytest.approx(90.0, rel=1e-12)  # round-off of degrees() only
    # one sample (dt) either way: where a sample lands on a threshold is round-off;
    # 10 % to 90 % of a 2 s ramp is 1.6 s, and the last entry into the 5 degree band is at
    # 85 / 90 of the ramp (1.889 s, so the sample 1.89 s); the window after `end` has no
    # rise at all and never enters the band
    assert r.rise_time == pytest.approx(1.6, abs=1.01 * dt)
    assert r.settling_time == pytest.approx(1.89, abs=1.01 * dt)
    assert r.overshoot_pct == 0.0
