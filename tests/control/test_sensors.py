"""The sensor models (foldfin.control.sensors): noise, bias, dropouts, latency, quantisation,
sample instants and seeded streams."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foldfin.control.sensors import (
    Camera,
    Encoder,
    Gyro,
    GyroDrift,
    gyro_sample,
    sample_indices,
    sensor_streams,
)
from foldfin.model.layout import I_OMEGA_Z, I_PSI, I_THETA_L, I_THETA_R, I_X, I_Y, N_STATE

N = 4000
"""Samples per statistical check: a sample standard deviation's relative standard error is
1 / sqrt(2 N) = 1.1 %, a proportion's standard error at p = 0.2 is 0.0063."""


def _state(x=1.0, y=0.5, psi=3.1, omega=0.2, theta_l=0.3, theta_r=-0.7) -> np.ndarray:
    s = np.zeros(N_STATE)
    s[I_X], s[I_Y], s[I_PSI], s[I_OMEGA_Z] = x, y, psi, omega
    s[I_THETA_L], s[I_THETA_R] = theta_l, theta_r
    return s


@pytest.mark.parametrize("kwargs, field", [
    ({"rate": 0.0}, "camera.rate"), ({"latency": -0.1}, "camera.latency"),
    ({"position_noise": math.nan}, "camera.position_noise"), ({"dropout": 1.0}, "camera.dropout"),
])
def test_camera_refuses_a_bad_field_naming_it(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}: expected"):
        Camera(**kwargs)


def test_gyro_and_encoder_refuse_bad_fields():
    with pytest.raises(ValueError, match="^gyro.noise_density: expected"):
        Gyro(noise_density=-1.0)
    with pytest.raises(ValueError, match="^encoder.counts: expected an integer >= 2, got 1"):
        Encoder(counts=1)


def test_camera_noise_dropout_and_latency():
    camera = Camera(rate=25.0, latency=0.08, position_noise=0.05, heading_noise=0.1,
                    dropout=0.2)
    rng = sensor_streams(1)[0]
    y = _state()
    frames = [camera.sample(2.0, y, rng) for _ in range(N)]
    kept = [f for f in frames if f is not None]
    # the dropout proportion within 5 standard errors (0.032) of 0.2
    assert abs(1 - len(kept) / N - 0.2) < 0.032
    assert all(f.t == 2.0 and f.arrival == 2.0 + 0.08 for f in kept)
    values = np.array([f.values for f in kept])
    # noise standard deviations within 6 % (5 relative standard errors of ~3200 samples)
    assert np.std(values[:, 0] - 1.0) == pytest.approx(0.05, rel=0.06)
    assert np.std(values[:, 1] - 0.5) == pytest.approx(0.05, rel=0.06)
    # heading wrapped into [-pi, pi): 3.1 rad plus noise crosses pi, its error does not
    assert np.all((values[:, 2] >= -math.pi) & (values[:, 2] < math.pi))
    assert np.any(values[:, 2] < 0)
    error = (values[:, 2] - 3.1 + math.pi) % (2 * math.pi) - math.pi
    assert np.std(error) == pytest.approx(0.1, rel=0.06)


def test_gyro_white_noise_bias_and_bias_walk():
    gyro = Gyro(rate=100.0, noise_density=0.005, bias=0.02, bias_walk=0.01)
    assert gyro.noise == pytest.approx(0.05)  # 0.005 rad/s/sqrt(Hz) * sqrt(100 Hz)
    rng = sensor_streams(2)[1]
    drift = GyroDrift(gyro.bias)
    y = _state(omega=0.2)
    readings, biases = [], []
    for k in range(N):
        biases.append(drift.bias)
        readings.append(gyro_sample(gyro, drift, k / gyro.rate, y, rng).values[0])
    errors = np.array(readings) - 0.2 - np.array(biases)
    # the white part: standard deviation within 6 % (5 relative standard errors)
    assert np.std(errors) == pytest.approx(0.05, rel=0.06)
    assert biases[0] == 0.02
    # the bias's steps: bias_walk * sqrt(1 / rate) = 0.001 rad/s, within 6 %
    assert np.std(np.diff(biases)) == pytest.approx(0.001, rel=0.06)


def test_encoder_quantises_to_its_counts():
    encoder = Encoder(counts=64)
    q = 2 * math.pi / 64
    values = encoder.sample(0.0, _state(theta_l=0.3, theta_r=-0.7)).values
    for value, true in zip(values, (0.3, -0.7)):
        assert abs(value - true) <= q / 2
        assert value / q == pytest.approx(round(value / q), abs=1e-9)
    assert values == (3 * q, -7 * q)  # 0.3 / q = 3.06 and -0.7 / q = -7.13 counts


def test_sample_indices_are_the_instants_in_the_half_open_period():
    # 25 Hz in (0.1, 0.2] s: 0.12, 0.16 and 0.2 s (the end is in, the start is not)
    assert list(sample_indices(25.0, 0.1, 0.2)) == [3, 4, 5]
    assert list(sample_indices(100.0, 0.0, 0.1)) == list(range(1, 11))
    # 30 fps does not divide 0.1 s: every frame falls in exactly one period
    frames = [k for i in range(30) for k in sample_indices(30.0, i * 0.1, (i + 1) * 0.1)]
    assert frames == list(range(1, 91))


def test_streams_are_reproducible_and_independent():
    a, b = sensor_streams(7), sensor_streams(7)
    assert [g.standard_normal(3).tolist() for g in a] == \
        [g.standard_normal(3).tolist() for g in b]
    first = [g.standard_normal(3).tolist() for g in sensor_streams(7)]
    assert first[0] != first[1] != first[2]
    assert first[0] != sensor_streams(8)[0].standard_normal(3).tolist()
