"""The heading loop across the range, run on the model: small steps that do not ring
whatever the stroke phase they arrive at, a 135 degree step on the stiffest fin that
settles, a half turn that goes the way the rule decides and is scored without a false
overshoot (docs/control.md, "The heading loop across the range"). Short runs at 20
samples/s: about 1 s each."""

import math

import pytest

from foldfin.control.course import course_from_dict
from foldfin.control.run import run_course
from foldfin.control.scoring import step_response

ACROSS = {"schedule": "auto", "filter": "stroke-mean", "half_turn": "hysteresis"}
"""The loop across the range: scheduled gains, one decision per stroke."""
BAND = math.radians(3.0)
"""The issue's settling band, rad."""


def step(size_deg: float, *, phase: float = 0.0, fin: str = "T2", frequency: float = 0.75,
         window: float = 12.0, controller=ACROSS):
    """The response to a ``size_deg`` step arriving ``phase`` of a stroke after the stroke
    boundary at 4 s (three strokes at 0.75 Hz), measured over ``window`` s into +-3 deg."""
    start = 3.0 / frequency + phase / frequency
    doc = {"preset": "paper", "fin": fin, "time_limit": start + window,
           "fixed": {"run.sample_rate": 20.0, "drive.frequency": frequency},
           "headings": [[0.0, 0.0], [start, size_deg]],
           "controller": {"name": "heading-pid", **controller}}
    run = run_course(course_from_dict(doc, "step.toml"))
    t, psi = run.result.time, run.result["psi"]
    return step_response(t, psi, math.radians(size_deg), start, float(t[-1]), band=BAND), psi


def test_a_small_step_does_not_ring_at_opposite_stroke_phases():
    # 10 % is the target; the loop gives 2-7 % at every phase (the table's search
    # kept at most 8 %), the default loop about 60 % at the stroke boundary
    for phase in (0.0, 0.5):
        response, _ = step(10.0, phase=phase)
        assert response.overshoot_pct <= 10.0, phase
        assert response.settling_time <= 6.0, phase  # into +-3 deg: it does not creep
    ringing, _ = step(10.0, controller={"name": "heading-pid"})
    assert ringing.overshoot_pct > 30.0  # the default's ringing, what the options remove


def test_a_135_degree_step_settles_on_the_stiffest_fin():
    response, _ = step(135.0, fin="T4", window=20.0)
    # the target: it settles within +-3 deg (in 14.0 s; NaN: still outside at the
    # window's end, 20 s after the step)
    assert not math.isnan(response.settling_time)
    assert response.overshoot_pct <= 10.0


def test_a_half_turn_goes_left_and_has_no_false_overshoot():
    response, psi = step(180.0, window=16.0)
    assert response.size_deg == pytest.approx(180.0)  # left, the rule's way
    # within the band on the left side: +pi, not -pi
    assert abs(psi[-1] - math.pi) < BAND
    assert response.overshoot_pct <= 10.0  # the wrap's count would read about 100 %
    # it settles within the 16 s window (NaN: not); the target is 14 s, which this
    # loop misses (15.2 s, docs/control.md)
    assert not math.isnan(response.settling_time)
