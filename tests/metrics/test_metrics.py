"""Tests of foldfin.metrics.performance against analytic signals.

Every tolerance is derived in a comment. Two bounds recur:

* Trapezoidal rule on samples with step <= h (with linear interpolation at the cycle edges)
  integrates the piecewise-linear interpolant exactly, and the interpolant differs from the
  signal by at most h² max|y''| / 8 pointwise, so a cycle mean is within h² max|y''| / 8 of
  the exact one.
* A sampled extremum of a sinusoid of amplitude a and angular frequency w is within
  a (1 - cos(w h / 2)) <= a (w h)² / 8 of the true one (the nearest sample is at most h/2 from
  the peak).
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from foldfin.config.params import Config
from foldfin.metrics import (
    METRIC_UNITS,
    Metrics,
    NotSteadyError,
    analyse,
    cycle_means,
    cycle_peak_to_peak,
    fit_circle,
    nrmse,
    steady_start,
    strouhal,
    strouhal_excursion,
    time_average,
)
from foldfin.result import Result

EXPECTED_FIELDS = [
    "mean_speed_m_s", "mean_speed_bl_s", "turning_radius_m", "turning_radius_bl",
    "turning_speed_m_s", "yaw_rate_rad_s", "input_power_w", "output_power_w",
    "mechanical_power_w", "cost_of_transport_j_kg_m", "cost_of_transport_j_kg_bl",
    "efficiency", "mechanical_efficiency", "strouhal", "excursion_m", "hinge_sweep_deg",
    "mean_hinge_deg", "max_fold_deg", "peak_torque_n_m", "min_clearance_deg",
    "min_clearance_m", "steady_from_s", "n_cycles", "status", "message",
]


# ----------------------------------------------------------------------------- cycle_means
def test_cycle_means_of_sinusoid_recovers_the_mean():
    period = 4.0 / 3.0
    a, b, phase = 0.3, 0.05, 0.4
    w = 2 * math.pi / period
    h = 0.007  # incommensurate with the period, so every cycle edge is interpolated
    t = 0.0031 + h * np.arange(4000)
    y = a + b * np.sin(w * t + phase)
    starts, means = cycle_means(t, y, period)
    # cycles start at k T, k >= 0, and must lie wholly in [t[0], t[-1]]; t[0] > 0 drops k = 0
    k_last = math.floor(t[-1] / period)
    np.testing.assert_allclose(starts, period * np.arange(1, k_last), rtol=0, atol=1e-12)
    bound = h**2 * b * w**2 / 8  # interpolation bound, max|y''| = b w²
    assert bound < 1e-5
    assert np.max(np.abs(means - a)) <= bound


def test_cycle_means_irregular_sampling_and_t_start():
    rng = np.random.default_rng(7)
    period, a, b = 1.0, -2.0, 1.5
    w = 2 * math.pi / period
    steps = rng.uniform(0.002, 0.01, 2000)
    t = np.concatenate(([0.0], np.cumsum(steps)))
    y = a + b * np.cos(w * t)
    starts, means = cycle_means(t, y, period, t_start=0.25)
    assert starts[0] == pytest.approx(0.25)
    assert np.all(np.diff(starts) == pytest.approx(period))
    assert starts[-1] + period <= t[-1] + 1e-12
    bound = np.max(steps) ** 2 * b * w**2 / 8  # interpolation bound with the largest step
    assert np.max(np.abs(means - a)) <= bound


def test_cycle_means_exact_on_linear_signal():
    # the trapezoidal rule is exact for linear signals: the mean over [kT, (k+1)T) of
    # c0 + c1 t is c0 + c1 (k + 1/2) T, up to round-off (1e-12 relative)
    t = np.linspace(0.0, 10.0, 1237)
    starts, means = cycle_means(t, 1.0 + 0.5 * t, 0.7)
    np.testing.assert_allclose(means, 1.0 + 0.5 * (starts + 0.35), rtol=1e-12)


def test_cycle_means_nan_is_local():
    t = np.linspace(0.0, 10.0, 1001)
    y = np.ones_like(t)
    y[150] = np.nan  # t = 1.5, inside the cycle [1, 2)
    starts, means = cycle_means(t, y, 1.0)
    assert starts[1] == 1.0 and np.isnan(means[1])
    np.testing.assert_array_equal(np.delete(means, 1), 1.0)


def test_cycle_means_short_record_and_bad_input():
    starts, means = cycle_means([0.0, 0.5, 0.9], [1.0, 1.0, 1.0], 1.0)
    assert starts.size == 0 and means.size == 0
    with pytest.raises(ValueError, match="period"):
        cycle_means([0.0, 1.0], [0.0, 1.0], 0.0)
    with pytest.raises(ValueError, match="length"):
        cycle_means([0.0, 1.0], [0.0], 1.0)
    with pytest.raises(ValueError, match="increasing"):
        cycle_means([0.0, 1.0, 0.5], [0.0, 1.0, 2.0], 1.0)


def test_time_average_and_peak_to_peak():
    t = np.linspace(0.0, 4.0, 4001)  # h = 1e-3
    w = 2 * math.pi
    y = 3.0 + 2.0 * np.sin(w * t)
    # quarter-period window: mean of 3 + 2 sin over [0, 1/4] is 3 + 4/pi;
    # interpolation bound h² (2 w²) / 8 = 1e-5
    assert time_average(t, y, 0.0, 0.25) == pytest.approx(3.0 + 4.0 / math.pi, abs=1e-5)
    with pytest.raises(ValueError):
        time_average(t, y, 1.0, 1.0)
    with pytest.raises(ValueError):
        time_average(t, y, 3.5, 4.5)
    _, ranges = cycle_peak_to_peak(t, y, 1.0)
    # the samples hit the peaks at t = k + 1/4 exactly (h divides 1/4): range = 4 to round-off
    np.testing.assert_allclose(ranges, 4.0, rtol=1e-12)


# ----------------------------------------------------------------------------- steady_start
def transient_cycle_means(v0: float, tau: float, period: float, k: np.ndarray) -> np.ndarray:
    """Exact mean of v0 (1 - exp(-t/tau)) over [kT, (k+1)T)."""
    c = v0 * tau / period * (1 - math.exp(-period / tau))
    return v0 - c * np.exp(-k * period / tau)


def test_steady_start_after_analytic_crossing():
    v0, tau, b = 0.2, 2.0, 0.05
    period = 4.0 / 3.0
    w = 2 * math.pi / period
    rel_tol = 0.02
    h = 0.005
    t = np.arange(0.0, 30.0 + h / 2, h)
    y = v0 * (1 - np.exp(-t / tau)) + b * np.sin(w * t)
    n_cycles = math.floor(30.0 / period)  # 22 whole cycles
    # analytic crossing: with m_k = v0 - c e^{-kT/tau} and m_f = m_{K-1}, cycle k is inside
    # the band iff m_f - m_k < rel_tol m_f, i.e. k > k_star
    c = v0 * tau / period * (1 - math.exp(-period / tau))
    m_f = v0 - c * math.exp(-(n_cycles - 1) * period / tau)
    k_star = -tau / period * math.log(math.exp(-(n_cycles - 1) * period / tau)
                                      + rel_tol * m_f / c)
    k_first = math.ceil(k_star)
    # premise of the test: the analytic means of the cycles either side of the crossing are
    # further from the band edge than the quadrature error of a cycle mean (derived from
    # max|y''| <= b w² + v0 / tau²), so the discrete answer must equal the analytic one
    quad = h**2 * (b * w**2 + v0 / tau**2) / 8
    edges = transient_cycle_means(v0, tau, period, np.array([k_first - 1, k_first]))
    assert np.min(np.abs(m_f - edges - rel_tol * m_f)) > 10 * quad
    start = steady_start(t, y, period, rel_tol=rel_tol, min_cycles=2)
    assert start == pytest.approx(k_first * period, abs=1e-9)
    assert start >= k_star * period  # lands after the transient has decayed below rel_tol
    # the measured cycle means agree with the analytic ones to the quadrature bound
    _, means = cycle_means(t, y, period)
    exact = transient_cycle_means(v0, tau, period, np.arange(n_cycles))
    assert np.max(np.abs(means - exact)) <= quad


def test_steady_start_constant_signal_is_steady_from_the_first_cycle():
    t = np.linspace(0.0, 10.0, 2001)
    assert steady_start(t, np.full_like(t, 0.3), 1.0) == 0.0
    # a signal that settles to exactly zero is steady thanks to the absolute floor
    assert steady_start(t, np.zeros_like(t), 1.0) == 0.0


def test_a_two_cycle_limit_cycle_is_steady_over_whole_pairs_of_cycles():
    from foldfin.metrics import steady_window

    period, n = 1.0, 15
    t = np.arange(round(n * 200) + 1) / 200.0
    # cycle means alternate 0.21 / 0.20 (5 % apart: never within 2 % of the last one) after
    # a decaying transient over the first 5 cycles; pairs of cycles all average 0.205
    cycle = np.minimum(np.floor(t / period), n - 1).astype(int)
    level = np.where(cycle % 2 == (n - 1) % 2, 0.20, 0.21)
    y = level + 0.05 * np.where(cycle < 5, 1.0, 0.0)
    start, multiple = steady_window(t, y, period)
    # the pairs end on the last cycle (14): (13, 14), (11, 12), ..., (5, 6) settle; the
    # pair (3, 4) holds the transient
    assert multiple == 2 and start == 5.0
    assert steady_start(t, y, period) == 5.0
    # a one-cycle steady signal is found as before, with multiple 1
    assert steady_window(t, np.full_like(t, 0.3), period) == (0.0, 1)
    # pairs that drift do not count: under a ramp of 0.03 per cycle, consecutive cycle means
    # differ by 0.02-0.04 and pairs by 0.06, against a band of 2 % of ~0.65 = 0.013
    with pytest.raises(NotSteadyError, match="nor do the means of pairs"):
        steady_window(t, level + 0.03 * t, period)


def test_analyse_averages_a_two_cycle_limit_cycle_over_an_even_number_of_cycles():
    config = Config()
    period = config.drive.period
    # speed alternating 0.21 / 0.19 by stroke cycle: its mean over whole pairs is 0.2
    def speed(t):
        return np.where(np.floor(t / period + 1e-9) % 2 == 0, 0.21, 0.19)
    m = analyse(synthetic(config, v_x=speed))
    assert m.status == "ok" and "two-cycle limit cycle" in m.message
    assert m.n_cycles % 2 == 0
    # each cycle mean is exact up to the samples at its two edges: the step of 0.02 m/s
    # lands on a boundary sample, shifting a cycle mean by at most 0.02 h / T
    assert m.mean_speed_m_s == pytest.approx(0.2, abs=0.02 * H / period)


def test_steady_start_raises_when_never_steady():
    t = np.linspace(0.0, 15.0, 3001)
    # a ramp: consecutive cycle means differ by T = 1 while the band is 2% of ~14.5,
    # so only the last cycle agrees with itself
    with pytest.raises(NotSteadyError, match="never settle"):
        steady_start(t, t.copy(), 1.0)
    # too few whole cycles to average over
    with pytest.raises(NotSteadyError, match="whole cycle"):
        steady_start(t[t <= 1.5], np.ones(np.count_nonzero(t <= 1.5)), 1.0, min_cycles=2)
    # NotSteadyError is a ValueError
    with pytest.raises(ValueError):
        steady_start(t, np.full_like(t, np.nan), 1.0)
    with pytest.raises(ValueError, match="min_cycles"):
        steady_start(t, t, 1.0, min_cycles=0)


# ----------------------------------------------------------------------------- fit_circle
def test_fit_circle_exact_points():
    phi = np.linspace(0.2, 2.0, 40)
    x, y = 1.5 + 0.7 * np.cos(phi), -3.0 + 0.7 * np.sin(phi)
    xc, yc, r, rms = fit_circle(x, y)
    # noise-free points: the fit is exact up to round-off of the SVD on O(1) data
    assert (xc, yc, r) == pytest.approx((1.5, -3.0, 0.7), abs=1e-10)
    assert rms < 1e-12


def test_fit_circle_noisy_three_quarter_arc():
    rng = np.random.default_rng(2024)
    n, sigma = 500, 1e-4
    xc0, yc0, r0 = 0.5, -0.2, 0.3
    phi = np.linspace(0.0, 1.5 * math.pi, n)
    x = xc0 + r0 * np.cos(phi) + sigma * rng.standard_normal(n)
    y = yc0 + r0 * np.sin(phi) + sigma * rng.standard_normal(n)
    xc, yc, r, rms = fit_circle(x, y)
    # the estimation error of centre and radius from n points with radial noise sigma is
    # ~ sigma sqrt(2/n) (6e-6 here; the 3/4 arc inflates it by a small factor); Taubin's bias
    # is O(sigma²/R) ~ 3e-8. 10 sigma sqrt(2/n) leaves several standard deviations of margin.
    tol = 10 * sigma * math.sqrt(2 / n)
    assert abs(xc - xc0) < tol
    assert abs(yc - yc0) < tol
    assert abs(r - r0) < tol
    # the residual is the radial noise component, std sigma; its sample RMS from n = 500
    # points has relative spread 1/sqrt(2n) ~ 3%, so 15% is a 5-sigma band
    assert rms == pytest.approx(sigma, rel=0.15)


def test_fit_circle_straight_line_gives_huge_radius():
    s = np.linspace(0.0, 1.0, 200)
    _, _, r, rms = fit_circle(2.0 + 0.6 * s, -1.0 + 0.8 * s)
    assert r > 1e6 and rms < 1e-12
    rng = np.random.default_rng(3)
    x = s + 1e-6 * rng.standard_normal(s.size)
    y = 0.5 * s + 1e-6 * rng.standard_normal(s.size)
    # a circle of radius R departs from a chord of length ~1.1 m by a sagitta 1.1²/(8R);
    # R < 1e3 would mean a sagitta > 1.5e-4 = 150 noise standard deviations
    _, _, r_noisy, _ = fit_circle(x, y)
    assert r_noisy > 1e3


def test_fit_circle_matches_a_lapack_taubin_fit_at_random_arcs(rng):
    # fit_circle's SVD is a one-sided Jacobi of its own (so that its bits do not depend on the
    # CPU's BLAS kernels); the plain reference here is the same Taubin fit with LAPACK's SVD.
    # Both are backward stable, so they agree to ~ eps * cond; for arcs of >= 0.5 rad with
    # 1e-3 relative noise the condition is < 1e4, so 1e-9 relative on centre and radius holds.
    for _ in range(20):
        n = int(rng.integers(3, 400))
        r0 = float(rng.uniform(0.05, 5.0))
        phi = rng.uniform(0.0, rng.uniform(0.5, 2 * math.pi), n)
        x = float(rng.normal()) + r0 * np.cos(phi) + 1e-3 * r0 * rng.standard_normal(n)
        y = float(rng.normal()) + r0 * np.sin(phi) + 1e-3 * r0 * rng.standard_normal(n)
        xm, ym = x.mean(), y.mean()
        u, v = x - xm, y - ym
        z = u * u + v * v
        zm = z.mean()
        a0, b, c = np.linalg.svd(np.column_stack(((z - zm) / (2 * math.sqrt(zm)), u, v)),
                                 full_matrices=False)[2][-1]
        a = a0 / (2 * math.sqrt(zm))
        want = (-b / (2 * a) + xm, -c / (2 * a) + ym,
                math.sqrt(b * b + c * c + 4 * a * a * zm) / (2 * abs(a)))
        got = fit_circle(x, y)[:3]
        assert got == pytest.approx(want, rel=1e-9, abs=1e-9 * r0)


def test_fit_circle_bad_input():
    with pytest.raises(ValueError, match="3 points"):
        fit_circle([0.0, 1.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        fit_circle([0.0, 1.0, np.nan], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="coincide"):
        fit_circle([1.0, 1.0, 1.0], [2.0, 2.0, 2.0])


# ----------------------------------------------------------------------------- Strouhal
def test_strouhal_excursion_limits():
    span, chord = 0.08, 0.01
    # theta = 0: A = d_s exactly
    assert strouhal_excursion(0.0, span, chord) == pytest.approx(chord, rel=1e-15)
    # d_s = 0: A = 2 L sin(theta/2)
    thetas = np.linspace(0.0, math.pi, 7)
    np.testing.assert_allclose(strouhal_excursion(thetas, span, 0.0),
                               2 * span * np.sin(thetas / 2), rtol=1e-14, atol=1e-17)
    # the radicand is a sum of squares, so A >= 0 everywhere and never NaN
    many = strouhal_excursion(np.linspace(-2 * math.pi, 2 * math.pi, 1001), span, chord)
    assert np.all(np.isfinite(many)) and np.all(many >= 0)


def test_strouhal_paper_check():
    # Sec. 5.4: at 0.75 Hz the fin T2 swims at 0.231 m/s (Sec. 5.1) with a hinge sweep of
    # about 150 deg, and the paper reports St = 0.5. The formula gives A = 0.1523 m and
    # St = 0.494; the paper prints one significant figure and the sweep is read from a figure,
    # so agreement to +-0.02 (a ~4% band, i.e. a sweep uncertainty of a few degrees) is the
    # honest check.
    excursion = strouhal_excursion(math.radians(150.0), 0.08, 0.01)
    assert excursion == pytest.approx(0.1523, abs=1e-4)
    assert strouhal(0.75, excursion, 0.231) == pytest.approx(0.5, abs=0.02)


def test_strouhal_zero_speed_is_nan():
    assert math.isnan(strouhal(1.0, 0.1, 0.0))
    np.testing.assert_allclose(strouhal(2.0, np.array([0.1, 0.2]), 0.4), [0.5, 1.0])


# ----------------------------------------------------------------------------- nrmse
def test_nrmse_identical_and_constant_offset():
    y_ref = 0.2 + 0.03 * np.sin(np.linspace(0, 20, 500))
    assert nrmse(y_ref, y_ref) == 0.0
    c = 0.004
    # every normalised error is c / mean(y_ref), so the RMS is that (round-off only)
    assert nrmse(y_ref + c, y_ref) == pytest.approx(c / np.mean(y_ref), rel=1e-12)
    assert nrmse(y_ref - c, y_ref) == pytest.approx(c / np.mean(y_ref), rel=1e-12)
    assert nrmse(y_ref + c, y_ref, ref_mean=0.25) == pytest.approx(c / 0.25, rel=1e-12)


def test_nrmse_interpolates_onto_reference_times():
    t = np.linspace(0.0, 10.0, 1001)
    t_ref = np.linspace(0.5, 9.5, 37)  # e.g. a 30-fps camera record, not on the model grid
    c = 0.01
    y = 1.0 + 0.1 * t + c  # linear, so linear interpolation onto t_ref is exact
    y_ref = 1.0 + 0.1 * t_ref
    assert nrmse(y, y_ref, t, t_ref) == pytest.approx(c / np.mean(y_ref), rel=1e-12)
    # same times: no interpolation needed, same answer
    assert nrmse(y, 1.0 + 0.1 * t, t, t) == pytest.approx(c / np.mean(1.0 + 0.1 * t),
                                                          rel=1e-12)


def test_nrmse_errors():
    with pytest.raises(ValueError, match="length"):
        nrmse(np.ones(3), np.ones(4))
    with pytest.raises(ValueError, match="mean"):
        nrmse(np.ones(4), np.array([1.0, -1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="both"):
        nrmse(np.ones(3), np.ones(3), t=np.arange(3.0))
    with pytest.raises(ValueError, match="extrapolate"):
        nrmse(np.ones(3), np.ones(3), np.arange(3.0), np.arange(3.0) + 1.0)


# ----------------------------------------------------------------------------- analyse
FS = 200.0
H = 1.0 / FS


def synthetic(config: Config, *, duration: float = 20.0, v_x=None, v_y=None, **overrides):
    """A hand-built Result sampled at 200 Hz with analytic channels."""
    t = np.arange(round(duration * FS) + 1) / FS
    w = 2 * math.pi * config.drive.frequency
    n = t.size
    channels = {name: np.zeros(n) for name in ("X", "Y", "psi", "omega_z")}
    channels["v_x"] = np.full(n, 0.2) if v_x is None else v_x(t)
    channels["v_y"] = np.zeros(n) if v_y is None else v_y(t)
    channels["X"] = np.cumsum(channels["v_x"]) * H
    channels["theta_R"] = math.pi / 2 + math.radians(75.0) * np.sin(w * t)
    channels["gamma_R1"] = 0.5 * np.sin(w * t)
    channels["gamma_R2"] = -1.2 * np.sin(w * t + 0.3)
    channels["theta_L"] = -math.pi / 2 + math.radians(40.0) * np.sin(w * t)
    channels["gamma_L1"] = 0.2 * np.sin(w * t)
    channels["gamma_L2"] = -0.3 * np.sin(w * t)
    channels["tau_R"] = 0.02 * np.sin(w * t + 0.1)
    channels["tau_L"] = -0.035 * np.cos(w * t)
    channels["power_in"] = np.full(n, 0.08)
    channels["power_out"] = np.full(n, 0.01)
    channels["power_mech"] = np.full(n, 0.012)
    for name, value in overrides.items():
        channels[name] = value(t) if callable(value) else value
    return Result(t, channels, config=config)


def test_analyse_peak_torque_and_hinge_clearance():
    config = Config()
    w = 2 * math.pi * config.drive.frequency
    m = analyse(synthetic(config))
    assert m.status == "ok", m.message
    # |tau_L| peaks at 0.035 N m; a sampled extremum of a cos of amplitude a sits within
    # a (w h)²/2 of it (1e-6 relative at 200 Hz)
    assert m.peak_torque_n_m == pytest.approx(0.035, abs=0.035 * (w * H) ** 2 / 2)
    # right fin 90 +- 75 deg comes 15 deg from the body side, left 90 +- 40 only 50: the
    # smallest is the right one's, to the sampled-extremum bound 75 deg (w h)²/2
    assert m.min_clearance_deg == pytest.approx(15.0, abs=75.0 * (w * H) ** 2 / 2)
    # the tip's distance from the side: (L_0 + L) sin(15 deg), same bound through sin' <= 1
    assert m.min_clearance_m == pytest.approx(
        config.hinge_length * math.sin(math.radians(15.0)),
        abs=config.hinge_length * math.radians(75.0) * (w * H) ** 2 / 2)
    # a left fin that swings 10 deg into the hull (-theta_L = 90 - 100 sin) is negative
    into = synthetic(config, theta_L=lambda t: -math.pi / 2 + math.radians(100.0) * np.sin(w * t))
    m = analyse(into)
    assert m.min_clearance_deg == pytest.approx(-10.0, abs=100.0 * (w * H) ** 2 / 2)
    assert m.min_clearance_m < 0.0
    # without the torque channels the torque is NaN and named, the clearance still measured
    bare = synthetic(config)
    bare = Result(bare.time, {k: bare[k] for k in bare.names if not k.startswith("tau_")},
                  config=config)
    m = analyse(bare)
    assert math.isnan(m.peak_torque_n_m) and "tau_L" in m.message
    assert m.min_clearance_deg == pytest.approx(15.0, abs=75.0 * (w * H) ** 2 / 2)


def test_analyse_straight_swimming():
    config = Config()
    v0, ripple = 0.2, 0.02
    w = 2 * math.pi * config.drive.frequency
    result = synthetic(config, v_x=lambda t: v0 + ripple * np.sin(w * t))
    m = analyse(result)
    assert m.status == "ok", m.message
    # every cycle mean is v0 to the quadrature bound, so the steady state starts at once and
    # all 20 s / (4/3 s) = 15 cycles are averaged
    assert m.steady_from_s == 0.0
    assert m.n_cycles == 15
    quad = H**2 * ripple * w**2 / 8  # 1.4e-6 m/s
    assert m.mean_speed_m_s == pytest.approx(v0, abs=quad)
    assert m.mean_speed_bl_s == pytest.approx(v0 / config.body.length, abs=quad / 0.4)
    # constant power channels integrate exactly (round-off only: 1e-12 relative)
    assert m.input_power_w == pytest.approx(0.08, rel=1e-12)
    assert m.output_power_w == pytest.approx(0.01, rel=1e-12)
    assert m.mechanical_power_w == pytest.approx(0.012, rel=1e-12)
    assert m.efficiency == pytest.approx(0.01 / 0.08, rel=1e-12)
    assert m.mechanical_efficiency == pytest.approx(0.01 / 0.012, rel=1e-12)
    m_r = config.body.mass + 4 * config.panel.mass + 2 * config.hinge.mass  # Sec. 5.4
    # COT inherits the relative error of the mean speed, quad / v0 = 7e-6
    assert m.cost_of_transport_j_kg_m == pytest.approx(0.08 / (m_r * v0), rel=1e-5)
    assert m.cost_of_transport_j_kg_bl == pytest.approx(0.08 / (m_r * v0) * 0.4, rel=1e-5)
    # straight swimming: no turning metrics
    assert m.turning_radius_m is None and m.turning_radius_bl is None
    assert m.turning_speed_m_s is None
    assert m.yaw_rate_rad_s == 0.0
    # driven fin = right: sweep 2 x 75 deg; sampled extremes are within
    # (75 deg)(w h)²/8 of the peaks each, hence the sweep within 150 deg (w h)²/8 = 0.01 deg
    sweep_tol = 150.0 * (w * H) ** 2 / 8
    assert m.hinge_sweep_deg == pytest.approx(150.0, abs=sweep_tol)
    # mean of pi/2 + a sin over whole cycles: quadrature bound a w² h²/8 (in degrees)
    assert m.mean_hinge_deg == pytest.approx(90.0, abs=75.0 * (w * H) ** 2 / 8)
    # max |gamma| of the right panels = 1.2 rad, to the sampled-extremum bound
    assert m.max_fold_deg == pytest.approx(math.degrees(1.2),
                                           abs=math.degrees(1.2) * (w * H) ** 2 / 8)
    # Strouhal: A from the paper's formula with L = 0.08, d_s = 0.01, St = f A / V
    theta = math.radians(m.hinge_sweep_deg)
    span, chord = config.panel.span, config.panel.root_chord
    a_expected = math.sqrt(4 * span**2 * math.sin(theta / 2) ** 2
                           - 2 * span * chord * math.sin(theta) + chord**2)
    assert m.excursion_m == pytest.approx(a_expected, rel=1e-12)
    assert m.strouhal == pytest.approx(config.drive.frequency * a_expected / m.mean_speed_m_s,
                                       rel=1e-12)
    # and against the exact 150 deg sweep: A varies by < 1e-4 relative over the 0.01 deg
    # sweep tolerance and the speed by 7e-6, so 1e-3 is generous
    a150 = strouhal_excursion(math.radians(150.0), span, chord)
    assert m.strouhal == pytest.approx(0.75 * a150 / v0, rel=1e-3)


def test_analyse_excludes_the_transient():
    config = Config()
    v0, tau = 0.2, 1.0
    period = config.drive.period
    result = synthetic(config, v_x=lambda t: v0 * (1 - np.exp(-t / tau)))
    m = analyse(result, steady_tol=0.02, min_cycles=2)
    assert m.status == "ok", m.message
    # analytic crossing (see test_steady_start_after_analytic_crossing), 15 cycles in 20 s
    n_cycles = 15
    c = v0 * tau / period * (1 - math.exp(-period / tau))
    m_f = v0 - c * math.exp(-(n_cycles - 1) * period / tau)
    k_star = -tau / period * math.log(math.exp(-(n_cycles - 1) * period / tau)
                                      + 0.02 * m_f / c)
    k_first = math.ceil(k_star)
    # premise: the analytic means either side of the crossing clear the band edge by far more
    # than the quadrature error h² v0 / (8 tau²) = 6e-7 m/s
    quad = H**2 * v0 / tau**2 / 8  # interpolation bound with max|y''| = v0/tau²
    edges = transient_cycle_means(v0, tau, period, np.array([k_first - 1, k_first]))
    assert np.min(np.abs(m_f - edges - 0.02 * m_f)) > 10 * quad
    assert m.steady_from_s == pytest.approx(k_first * period, abs=1e-9)
    assert m.n_cycles == n_cycles - k_first
    # exact mean of v0 (1 - e^{-t/tau}) over [t0, t1]
    t0, t1 = k_first * period, n_cycles * period
    exact = v0 - v0 * tau * (math.exp(-t0 / tau) - math.exp(-t1 / tau)) / (t1 - t0)
    assert m.mean_speed_m_s == pytest.approx(exact, abs=quad)
    assert m.mean_speed_m_s < v0 * (1 - 1e-6)  # the transient is not fully gone ...
    assert m.mean_speed_m_s > v0 * (1 - 0.02)  # ... but it is below the tolerance


def test_analyse_turning_circle():
    config = Config().with_overrides({"drive.mode": "turn-left"})
    speed, radius, beta = 0.15, 0.3, 0.1
    omega = speed / radius
    xc, yc = 0.1, -0.2

    result = synthetic(
        config,
        v_x=lambda t: speed * math.cos(beta) * np.ones_like(t),
        v_y=lambda t: speed * math.sin(beta) * np.ones_like(t),
        X=lambda t: xc + radius * np.sin(omega * t),
        Y=lambda t: yc - radius * np.cos(omega * t),
        omega_z=lambda t: np.full_like(t, omega),
    )
    m = analyse(result)
    assert m.status == "ok", m.message
    # exact points on the circle: fit exact to SVD round-off
    assert m.turning_radius_m == pytest.approx(radius, abs=1e-10)
    assert m.turning_radius_bl == pytest.approx(radius / config.body.length, abs=1e-9)
    # V = hypot(v_x, v_y) = speed exactly (round-off)
    assert m.turning_speed_m_s == pytest.approx(speed, rel=1e-12)
    assert m.mean_speed_m_s == pytest.approx(speed, rel=1e-12)
    assert m.yaw_rate_rad_s == pytest.approx(omega, rel=1e-12)
    # turn-left drives the right fin, as in straight swimming
    w = 2 * math.pi * config.drive.frequency
    assert m.hinge_sweep_deg == pytest.approx(150.0, abs=150.0 * (w * H) ** 2 / 8)


def test_analyse_turn_right_uses_the_left_fin():
    config = Config().with_overrides({"drive.mode": "turn-right"})
    result = synthetic(config, X=lambda t: 0.4 * np.cos(0.5 * t),
                       Y=lambda t: 0.4 * np.sin(0.5 * t))
    m = analyse(result)
    assert m.status == "ok", m.message
    w = 2 * math.pi * config.drive.frequency
    tol = 80.0 * (w * H) ** 2 / 8  # sampled-extremum bound for a 2 x 40 deg sweep
    assert m.hinge_sweep_deg == pytest.approx(80.0, abs=tol)
    assert m.mean_hinge_deg == pytest.approx(-90.0, abs=40.0 * (w * H) ** 2 / 8)
    assert m.max_fold_deg == pytest.approx(math.degrees(0.3),
                                           abs=math.degrees(0.3) * (w * H) ** 2 / 8)
    assert m.turning_radius_m == pytest.approx(0.4, abs=1e-10)


def test_analyse_failed_run_returns_nan_metrics():
    config = Config()
    good = synthetic(config)
    failed = Result(good.time, good.channels, status="failed", message="step size underflow",
                    config=config)
    m = analyse(failed)
    assert m.status == "failed"
    assert "step size underflow" in m.message
    assert math.isnan(m.mean_speed_m_s) and math.isnan(m.cost_of_transport_j_kg_m)
    assert m.turning_radius_m is None  # straight
    assert m.n_cycles == 0


def test_analyse_not_steady():
    config = Config()
    short = synthetic(config, duration=2.0)  # one whole 4/3-s cycle, min_cycles = 2
    m = analyse(short)
    assert m.status == "not-steady"
    assert "cycle" in m.message and math.isnan(m.mean_speed_m_s)
    turning = synthetic(Config().with_overrides({"drive.mode": "turn-left"}),
                        v_x=lambda t: 0.01 * t)  # accelerating forever
    m = analyse(turning)
    assert m.status == "not-steady"
    assert math.isnan(m.turning_radius_m)


def test_analyse_zero_input_power_and_missing_channels():
    config = Config()
    result = synthetic(config, power_in=lambda t: np.zeros_like(t))
    m = analyse(result)
    assert m.status == "ok"
    assert m.input_power_w == 0.0 and m.cost_of_transport_j_kg_m == 0.0
    assert math.isnan(m.efficiency)  # P_o / 0
    t = np.linspace(0.0, 10.0, 2001)
    bare = Result(t, {"v_x": np.full_like(t, 0.1), "v_y": np.zeros_like(t)}, config=config)
    m = analyse(bare)
    assert m.status == "ok"
    assert m.mean_speed_m_s == pytest.approx(0.1, rel=1e-12)
    assert math.isnan(m.input_power_w) and math.isnan(m.hinge_sweep_deg)
    assert "missing channels" in m.message and "power_in" in m.message


def test_metrics_fields_dict_and_units():
    assert [f.name for f in dataclasses.fields(Metrics)] == EXPECTED_FIELDS
    assert set(METRIC_UNITS) == set(EXPECTED_FIELDS) - {"status", "message"}
    m = analyse(synthetic(Config()))
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.status = "x"  # type: ignore[misc]
    d = m.to_dict()
    assert list(d) == EXPECTED_FIELDS
    assert d["turning_radius_m"] is None
    assert isinstance(d["n_cycles"], int)
    json.dumps(d, allow_nan=False)
    failed = analyse(Result(np.arange(3.0), {"v_x": np.zeros(3), "v_y": np.zeros(3)},
                            status="failed"))
    d = failed.to_dict()
    assert d["mean_speed_m_s"] is None and d["status"] == "failed"
    json.dumps(d, allow_nan=False)


def test_metrics_to_dict_is_exact_and_strict_json():
    # numpy scalars become the Python values they hold, bit for bit; NaN and inf become None
    m = analyse(synthetic(Config()))
    values = {f.name: getattr(m, f.name) for f in dataclasses.fields(Metrics)}
    values.update(mean_speed_m_s=np.float64(0.1 + 0.2), input_power_w=np.float32(0.1),
                  efficiency=math.inf, strouhal=np.float64(math.nan), n_cycles=np.int64(4))
    d = Metrics(**values).to_dict()
    assert type(d["mean_speed_m_s"]) is float and d["mean_speed_m_s"].hex() == (0.1 + 0.2).hex()
    assert d["input_power_w"] == float(np.float32(0.1))
    assert d["efficiency"] is None and d["strouhal"] is None
    assert type(d["n_cycles"]) is int and d["n_cycles"] == 4
    json.dumps(d, allow_nan=False)


@pytest.mark.parametrize("larger", ["gamma_R1", "gamma_R2"])
def test_max_fold_is_over_both_panels_of_the_driven_fin(larger):
    """The largest |gamma| is taken over both panels of the driven fin: whichever panel folds
    further sets it (to the sampled-extremum bound a (w h)^2 / 8), and the other fin's panels
    (here folding further still) do not count."""
    config = Config()
    w = 2 * math.pi * config.drive.frequency
    other = "gamma_R2" if larger == "gamma_R1" else "gamma_R1"
    m = analyse(synthetic(config, **{larger: lambda t: 1.4 * np.sin(w * t),
                                     other: lambda t: 0.4 * np.sin(w * t),
                                     "gamma_L1": lambda t: 1.5 * np.sin(w * t)}))
    assert m.status == "ok", m.message
    assert m.max_fold_deg == pytest.approx(math.degrees(1.4),
                                           abs=math.degrees(1.4) * (w * H) ** 2 / 8)
