"""The heading loop's rate law (``controller.law = "rate"``, docs/control.md, "The heading
loop across the range"): the inverse of the measured rate curve swims the rate it is asked
for, small steps stay under 10 % overshoot at opposite stroke phases and on the stiffest
fin, a 90 degree step settles within 8 s and a half turn within 14 s. Short runs at 20
samples/s, about 1 s each (the rate curve: about 3 s per configuration, cached)."""

import math

import pytest

from foldfin.config.presets import get_config
from foldfin.control.controllers import HeadingPID, make_controller
from foldfin.control.course import course_from_dict
from foldfin.control.plant import Plant
from foldfin.control.rate_law import (
    RATE_RUN,
    RATE_STROKES,
    RateProfile,
    curve_command,
    desired_rate,
    rate_curve,
)
from foldfin.control.run import run_course
from foldfin.control.schedule import scheduled_gains
from foldfin.control.scoring import step_response
from foldfin.model.command import Actuation

RATE = {"schedule": "auto", "filter": "stroke-mean", "half_turn": "hysteresis", "law": "rate"}
"""The rate law with its scheduled gains, one decision per stroke."""
BAND = math.radians(3.0)
"""The issue's settling band, rad."""


def step(size_deg: float, *, phase: float = 0.0, fin: str = "T2", window: float = 12.0):
    """The response to a ``size_deg`` step under the rate law at 0.75 Hz, arriving ``phase``
    of a stroke after the stroke boundary at 4 s, measured over ``window`` s into +-3 deg,
    and the heading record (rad)."""
    start = 4.0 + phase / 0.75
    doc = {"preset": "paper", "fin": fin, "time_limit": start + window,
           "fixed": {"run.sample_rate": 20.0},
           "headings": [[0.0, 0.0], [start, size_deg]],
           "controller": {"name": "heading-pid", **RATE}}
    run = run_course(course_from_dict(doc, "step.toml"))
    t, psi = run.result.time, run.result["psi"]
    return step_response(t, psi, math.radians(size_deg), start, float(t[-1]), band=BAND), psi


def held_rate(config, u: float) -> float:
    """The steady yaw rate (rad/s) at the held turn command ``u``, measured as
    :func:`rate_curve` measures it."""
    plant = Plant(config.with_overrides({"run.sample_rate": 20.0}), record=True)
    plant.reset()
    plant.command(Actuation.of(config).replace(amplitude_l=1.0 - u, amplitude_r=1.0),
                  "immediate")
    assert plant.advance(RATE_RUN)
    record = plant.result()
    steady = record.time >= RATE_RUN - RATE_STROKES * config.drive.period
    t, psi = record.time[steady], record["psi"][steady]
    return float((psi[-1] - psi[0]) / (t[-1] - t[0]))


def test_the_inverse_of_the_rate_curve_swims_the_rate_asked_for():
    config = get_config("paper", "T2")
    commands, rates = curve = rate_curve(config)
    assert all(b > a for a, b in zip(rates, rates[1:]))  # increasing: an inverse exists
    # at the measured points the inverse is exact, with the sign of the turn
    for u, r in zip(commands, rates):
        assert curve_command(curve, r) == u
        assert curve_command(curve, -r) == -u
    # between them: held, the command swims the rate within 5 % (measured 0.3-1.4 %: the
    # curve is nearly straight between its points); a map linear in u (u proportional to
    # the rate, through the fastest turn) is 30-50 % off at these rates
    top_u, top = commands[-1], rates[-1]
    for wanted in (math.radians(8.0), math.radians(12.0)):
        assert held_rate(config, curve_command(curve, wanted)) == pytest.approx(wanted,
                                                                               rel=0.05)
        assert abs(held_rate(config, top_u * wanted / top) / wanted - 1.0) > 0.25


def test_the_desired_rate_is_linear_near_the_target_and_limited_far_from_it():
    profile = RateProfile(far_gain=0.7, near=math.radians(20.0), fraction=0.85)
    top = 0.4
    # within the near band: k e, each sign
    assert desired_rate(0.1, 0.2, top, profile) == pytest.approx(0.02, rel=1e-12)
    assert desired_rate(-0.1, 0.2, top, profile) == pytest.approx(-0.02, rel=1e-12)
    # beyond it the far slope: continuous at the band's edge, steeper after
    edge = profile.near
    assert desired_rate(edge + 0.1, 0.2, top, profile) == pytest.approx(
        0.2 * edge + 0.07, rel=1e-12)
    # far: the fraction of the fastest turn
    assert desired_rate(math.pi, 0.2, top, profile) == pytest.approx(0.85 * top, rel=1e-12)
    with pytest.raises(ValueError, match=r"RateProfile.fraction: .* got 1.5"):
        RateProfile(fraction=1.5)


def test_the_law_is_an_option_of_the_heading_loop():
    config = get_config("paper", "T2")
    loop = make_controller("heading-pid", config, options={"law": "rate"})
    assert isinstance(loop, HeadingPID) and loop.law == "rate"
    assert make_controller("heading-pid", config).rate_curve is None  # the default: PID
    with pytest.raises(ValueError, match=r"^controller.law: expected one of pid, rate, "
                                         r"got 'bang'$"):
        make_controller("heading-pid", config, options={"law": "bang"})
    # the rate law's own table: kp in 1/s, kd the prediction time in s
    assert scheduled_gains("T2", 0.75, "rate") != scheduled_gains("T2", 0.75)


def test_small_steps_do_not_ring_at_opposite_stroke_phases():
    # 10 % is the target (measured 0 % at both phases)
    for phase in (0.0, 0.5):
        response, _ = step(10.0, phase=phase)
        assert response.overshoot_pct <= 10.0, phase
        assert response.settling_time <= 6.0, phase  # into +-3 deg: it does not creep


def test_small_steps_on_the_stiffest_fin_do_not_ring():
    # T4 at 0.75 Hz, where the PID loop's table overshoots 26.6 % on the eight-phase course
    # (the rate law: at most 3.9 % there, 2.9 % on this step); 10 % is the target
    first, _ = step(10.0, fin="T4", window=8.0)
    assert first.overshoot_pct <= 10.0
    assert not math.isnan(first.settling_time)


def test_a_90_degree_step_settles_within_8_s():
    response, _ = step(90.0, window=12.0)
    # the target: within +-3 deg in <= 8 s (measured 5.65 s; the PID loop across
    # the range 10.3 s)
    assert response.settling_time <= 8.0
    assert response.overshoot_pct <= 10.0


def test_a_half_turn_settles_within_14_s_the_rules_way():
    response, psi = step(180.0, window=16.0)
    assert response.size_deg == pytest.approx(180.0)  # left, the half-turn rule's way
    assert abs(psi[-1] - math.pi) < BAND
    # the target: <= 14 s (measured 10.3 s)
    assert response.settling_time <= 14.0


@pytest.mark.slow
def test_small_steps_do_not_ring_on_any_fin_or_frequency():
    # the eight 10 degree steps of examples/heading_small_steps.toml on T1-T4 at 0.5, 0.75
    # and 1.25 Hz (scripts/heading_targets.py's course); 10 % is the target, the
    # table was searched at <= 8 % (measured worst 6.5 %, T1 at 0.75 Hz); about 30 s
    import sys
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    sys.path.insert(0, str(root / "scripts"))
    try:
        from heading_targets import small_steps
    finally:
        sys.path.remove(str(root / "scripts"))
    example = tomllib.loads((root / "examples" / "heading_small_steps.toml").read_text())
    assert example["controller"]["law"] == "rate"
    for fin in ("T1", "T2", "T3", "T4"):
        for frequency in (0.5, 0.75, 1.25):
            run = run_course(course_from_dict(small_steps(example, fin, frequency), fin))
            worst = max(s.response.overshoot_pct for s in run.metrics.steps)
            assert worst <= 10.0, (fin, frequency, worst)
