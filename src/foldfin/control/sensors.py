"""The robot's sensors: the overhead camera's pose, the gyro's yaw rate, the hinge encoder.

Each sensor is a frozen dataclass of its specification (SI units, validated on
construction) that samples the plant's true state ``y`` (:mod:`foldfin.model.layout`) at
its own instants k / rate (s, exact multiples, so that no drift accumulates) with a numpy
Generator the run's seed makes (:func:`sensor_streams`: one stream per sensor, so that a
course run is reproducible bitwise and one sensor's draws never shift another's).

* :class:`Camera` -- the pose (x, y, heading wrapped into [-pi, pi)) as ``foldfin track``
  delivers it: at the frame rate, each frame ``latency`` s after its exposure, with white
  noise on position and heading and frames lost with probability ``dropout``;
* :class:`Gyro` -- the yaw rate with white noise of density ``noise_density``
  (per sample standard deviation ``noise_density * sqrt(rate)``), a constant ``bias`` plus a
  bias random walk of density ``bias_walk`` (IEEE Std 952-1997, the rate random walk term;
  Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation Systems*,
  2nd ed., 2013, ch. 4.4);
* :class:`Encoder` -- the two hinge angles quantised to ``counts`` per revolution.

A :class:`Measurement` is what a sensor delivers: its kind, the instant it is valid at
(``t``, the exposure), the instant it arrives (``arrival``) and its values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.control.guidance import wrap_angle
from foldfin.formats.schema import Integer, Number, Table
from foldfin.model.layout import I_OMEGA_Z, I_PSI, I_THETA_L, I_THETA_R, I_X, I_Y

__all__ = ["CAMERA_TABLE", "ENCODER_TABLE", "GYRO_TABLE", "Camera", "Encoder", "Gyro",
           "GyroDrift", "Measurement", "camera_from_table", "encoder_from_table", "gyro_from_table",
           "gyro_sample", "sample_indices", "sensor_streams"]

MAX_RATE = 10_000.0
"""The highest sample rate a sensor may have, Hz (a MEMS gyro's output data rate)."""


def _nonnegative(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}: expected a number >= 0 ({unit}), got {value!r}")


def _rate(name: str, value: float) -> None:
    if not (math.isfinite(value) and 0 < value <= MAX_RATE):
        raise ValueError(f"{name}: expected a number in (0, {MAX_RATE:g}] (Hz), got "
                         f"{value!r}")


@dataclass(frozen=True)
class Measurement:
    """One sensor reading: ``kind`` (``"camera"``, ``"gyro"``, ``"encoder"``), valid at
    ``t`` (s), delivered at ``arrival`` (s, ``>= t``), its ``values`` (camera: x m, y m,
    heading rad; gyro: yaw rate rad/s; encoder: left and right hinge angles rad)."""

    kind: str
    t: float
    arrival: float
    values: tuple[float, ...]


@dataclass(frozen=True)
class Camera:
    """The overhead camera's pose of the robot."""

    rate: float = 25.0
    """Frame rate, Hz."""
    latency: float = 0.0
    """From a frame's exposure to its pose reaching the estimator, s."""
    position_noise: float = 0.0
    """Standard deviation of the white noise on x and on y, m."""
    heading_noise: float = 0.0
    """Standard deviation of the white noise on the heading, rad."""
    dropout: float = 0.0
    """Probability that a frame gives no pose (in [0, 1))."""

    def __post_init__(self):
        _rate("camera.rate", self.rate)
        _nonnegative("camera.latency", self.latency, "s")
        _nonnegative("camera.position_noise", self.position_noise, "m")
        _nonnegative("camera.heading_noise", self.heading_noise, "rad")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"camera.dropout: expected a number in [0, 1), got "
                             f"{self.dropout!r}")

    def sample(self, t: float, y: np.ndarray, rng: np.random.Generator
               ) -> Measurement | None:
        """The frame exposed at ``t`` (s) of the state ``y``, or None if it is lost."""
        noise = rng.standard_normal(3)
        if rng.random() < self.dropout:
            return None
        return Measurement("camera", t, t + self.latency, (
            float(y[I_X]) + self.position_noise * float(noise[0]),
            float(y[I_Y]) + self.position_noise * float(noise[1]),
            float(wrap_angle(float(y[I_PSI]) + self.heading_noise * float(noise[2])))))


@dataclass(frozen=True)
class Gyro:
    """The IMU's yaw-rate gyro."""

    rate: float = 100.0
    """Sample rate, Hz."""
    noise_density: float = 0.0
    """Angle random walk, rad/s/sqrt(Hz): each sample's white noise has the standard
    deviation noise_density * sqrt(rate) (rad/s)."""
    bias: float = 0.0
    """Bias at t = 0, rad/s."""
    bias_walk: float = 0.0
    """Rate random walk, rad/s/sqrt(s): the bias drifts by bias_walk * sqrt(1 / rate)
    (rad/s, one standard deviation) from one sample to the next."""

    def __post_init__(self):
        _rate("gyro.rate", self.rate)
        _nonnegative("gyro.noise_density", self.noise_density, "rad/s/sqrt(Hz)")
        if not math.isfinite(self.bias):
            raise ValueError(f"gyro.bias: expected a finite number (rad/s), got "
                             f"{self.bias!r}")
        _nonnegative("gyro.bias_walk", self.bias_walk, "rad/s/sqrt(s)")

    @property
    def noise(self) -> float:
        """Standard deviation of one sample's white noise, rad/s."""
        return self.noise_density * math.sqrt(self.rate)


@dataclass
class GyroDrift:
    """The bias a gyro has reached (rad/s): the one sensor state that changes."""

    bias: float


def gyro_sample(gyro: Gyro, drift: GyroDrift, t: float, y: np.ndarray,
                rng: np.random.Generator) -> Measurement:
    """The gyro's reading at ``t`` (s) of the state ``y``; advances ``drift`` one sample."""
    noise = rng.standard_normal(2)
    value = float(y[I_OMEGA_Z]) + drift.bias + gyro.noise * float(noise[0])
    drift.bias += gyro.bias_walk * math.sqrt(1.0 / gyro.rate) * float(noise[1])
    return Measurement("gyro", t, t, (value,))


@dataclass(frozen=True)
class Encoder:
    """The hinge encoders of both fins."""

    counts: int = 4096
    """Counts per revolution: the angle is floor(theta / q + 1/2) q, q = 2 pi / counts."""
    rate: float = 100.0
    """Sample rate, Hz."""

    def __post_init__(self):
        if isinstance(self.counts, bool) or not isinstance(self.counts, int) \
                or self.counts < 2:
            raise ValueError(f"encoder.counts: expected an integer >= 2, got "
                             f"{self.counts!r}")
        _rate("encoder.rate", self.rate)

    @property
    def resolution(self) -> float:
        """One count, rad."""
        return 2.0 * math.pi / self.counts

    def sample(self, t: float, y: np.ndarray) -> Measurement:
        """Both hinge angles at ``t`` (s) of the state ``y``, quantised (rad)."""
        q = self.resolution
        return Measurement("encoder", t, t, tuple(
            math.floor(float(y[i]) / q + 0.5) * q for i in (I_THETA_L, I_THETA_R)))


def sample_indices(rate: float, t0: float, t1: float) -> range:
    """The indices k of the instants k / rate (s) in (t0, t1]."""
    return range(math.floor(t0 * rate + 1e-9) + 1, math.floor(t1 * rate + 1e-9) + 1)


def sensor_streams(seed: int | None, n: int = 3) -> list[np.random.Generator]:
    """``n`` independent numpy Generators of ``seed`` (None: fresh entropy), one per
    sensor."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


_RATE = Number(low=0.0, low_open=True, high=MAX_RATE, unit="Hz")

CAMERA_TABLE = Table({
    "rate": _RATE, "latency": Number(low=0.0, high=10.0, unit="s"),
    "position_noise": Number(low=0.0, unit="m"),
    "heading_noise_deg": Number(low=0.0, high=180.0, unit="deg"),
    "dropout": Number(low=0.0, high=1.0, high_open=True),
})
"""``[navigation.camera]``: rate Hz, latency s, position_noise m, heading_noise_deg,
dropout (a probability)."""

GYRO_TABLE = Table({
    "rate": _RATE, "noise_density": Number(low=0.0, unit="rad/s/sqrt(Hz)"),
    "bias": Number(unit="rad/s"), "bias_walk": Number(low=0.0, unit="rad/s/sqrt(s)"),
})
"""``[navigation.gyro]``: rate Hz, noise_density rad/s/sqrt(Hz), bias rad/s, bias_walk
rad/s/sqrt(s)."""

ENCODER_TABLE = Table({"counts": Integer(minimum=2, maximum=1 << 32), "rate": _RATE})
"""``[navigation.encoder]``: counts per revolution, rate Hz."""


def camera_from_table(table: dict[str, Any]) -> Camera:
    """The :class:`Camera` of a validated ``[navigation.camera]`` table."""
    values = dict(table)
    if "heading_noise_deg" in values:
        values["heading_noise"] = math.radians(values.pop("heading_noise_deg"))
    return Camera(**values)


def gyro_from_table(table: dict[str, Any]) -> Gyro:
    """The :class:`Gyro` of a validated ``[navigation.gyro]`` table."""
    return Gyro(**table)


def encoder_from_table(table: dict[str, Any]) -> Encoder:
    """The :class:`Encoder` of a validated ``[navigation.encoder]`` table."""
    return Encoder(**table)

