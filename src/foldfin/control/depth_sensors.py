"""The six-degree-of-freedom robot's vertical sensors: a pressure depth sensor and the IMU's
roll and pitch channels (docs/control.md, "Depth sensing").

As :mod:`foldfin.control.sensors`: each sensor is a frozen dataclass of its specification
(SI units, validated on construction, one-line errors naming the field) that samples the
plant's true six-DOF state ``y`` (:data:`foldfin.model.layout.SPATIAL_STATE_TABLE`) at its own
instants k / rate with its own seeded numpy Generator.

* :class:`Pressure` -- the depth of its port at ``mount`` (r_p) from the water's pressure,
  d = (p - p_surface) / (rho g) = -(z + (R r_p)_z), as the MS5837 of BlueRobotics' Bar30
  (MS5837-30BA) and Bar02 (MS5837-02BA) delivers it: white noise of standard deviation
  ``noise``, a constant ``bias`` (what the surface zeroing leaves) and the output quantised
  to ``resolution``.
  The MS5837-30BA (TE Connectivity datasheet, MS5837-30BA, ADC at OSR 8192) resolves
  0.2 mbar RMS (20 Pa: 2.0 mm of fresh water) with 0.1 mbar output counts (1.0 mm) and
  converts pressure and temperature in 2 x 17.2 ms, so about 25 readings a second at most
  (the Bar30's product page: "depth resolution 2 mm"); the MS5837-02BA resolves
  0.016 mbar (0.16 mm).
* :class:`IMU` -- the accelerometer and the gyro's x and y axes (roll rate p, pitch rate q),
  white noise of densities ``accel_noise_density`` and ``gyro_noise_density`` (a sample's
  standard deviation density * sqrt(rate), IEEE Std 952-1997), constant rate biases plus a
  bias random walk. The accelerometer at ``mount`` (r) measures the specific force
  f = R^T (a - g) in the body frame (Groves 2013, ch. 4.4), a the mean inertial acceleration
  of its mount over the sample interval (the change of R (v + omega x r) over 1 / rate: an
  averaging sensor, whose limit is a_O + omega' x r + omega x (omega x r)), g = (0, 0, -g)
  with z up; the gyros read the body's rates wherever they sit. A TDK InvenSense
  ICM-20948 (datasheet DS-000189) has 230 ug/sqrt(Hz) (2.3e-3 m/s^2/sqrt(Hz)) and
  0.015 deg/s/sqrt(Hz) (2.6e-4 rad/s/sqrt(Hz)).

Every default is the ideal sensor (no noise, no bias, no quantisation) at the body origin
(the centre of buoyancy), as the planar sensors'; ``examples/dive_sensors.toml`` sets the
parts' values. A mount is a body-frame point (x_B forward, y_B left, z_B up; m), taken from
the robot's drawing (the port's and the IMU chip's positions); :func:`check_mount` keeps it
inside the hull's bounding box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.control.sensors import MAX_RATE, Measurement
from foldfin.formats.schema import ListOf, Number, Table
from foldfin.model.layout import K_NU, K_QUATERNION, K_Z
from foldfin.model.spatial.kinematics import rotation

__all__ = ["IMU", "IMU_TABLE", "ORIGIN", "PRESSURE_TABLE", "ImuDrift", "Pressure",
           "check_mount", "imu_from_table", "imu_sample", "mount_velocity",
           "pressure_from_table"]

ORIGIN = (0.0, 0.0, 0.0)
"""The body origin (the centre of buoyancy), every sensor's default mount, m."""


def _finite(name: str, value: float, unit: str, low: float | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or (low is not None and value < low):
        bound = "a finite number" if low is None else f"a number >= {low:g}"
        raise ValueError(f"{name}: expected {bound} ({unit}), got {value!r}")


def _rate(name: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not (math.isfinite(value) and 0 < value <= MAX_RATE):
        raise ValueError(f"{name}: expected a number in (0, {MAX_RATE:g}] (Hz), got "
                         f"{value!r}")


def _mount(name: str, value: Any) -> tuple[float, float, float]:
    """``value`` as a tuple if it is 3 finite numbers (a tuple, or a list as JSON and TOML
    give it back); a one-line ValueError naming ``name`` otherwise."""
    if not isinstance(value, (tuple, list)) or len(value) != 3 or not all(
            not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
            for v in value):
        raise ValueError(f"{name}: expected 3 finite numbers (m, body frame), got "
                         f"{value!r}")
    return tuple(value)


def check_mount(name: str, mount: tuple[float, float, float], semi_axis_a: float,
                semi_axis_b: float) -> None:
    """Refuse (one line naming ``name``) a ``mount`` (m, body frame) outside the hull's
    bounding box: |x| <= ``semi_axis_a``, |y| and |z| <= ``semi_axis_b`` (the spheroid's
    semi-axes, m)."""
    for axis, value, half in zip("xyz", mount, (semi_axis_a, semi_axis_b, semi_axis_b)):
        if abs(value) > half:
            raise ValueError(f"{name}: its {axis} = {value:g} m lies outside the hull "
                             f"(|{axis}| <= {half:g} m, the spheroid's semi-axis), got "
                             f"{mount!r}")


@dataclass(frozen=True)
class Pressure:
    """The pressure depth sensor."""

    rate: float = 20.0
    """Sample rate, Hz."""
    noise: float = 0.0
    """Standard deviation of each reading's white noise, m of water."""
    bias: float = 0.0
    """Constant offset of every reading, m (positive: reads deeper)."""
    resolution: float = 0.0
    """One output count, m: the reading is floor(d / q + 1/2) q; 0: not quantised."""
    mount: tuple[float, float, float] = ORIGIN
    """The port's position in the body frame (x_B forward, y_B left, z_B up), m: where the
    robot's drawing puts the hole the water's pressure reaches the sensor through."""

    def __post_init__(self):
        _rate("pressure.rate", self.rate)
        _finite("pressure.noise", self.noise, "m", 0.0)
        _finite("pressure.bias", self.bias, "m")
        _finite("pressure.resolution", self.resolution, "m", 0.0)
        object.__setattr__(self, "mount", _mount("pressure.mount", self.mount))

    def depth(self, y: np.ndarray) -> float:
        """The true depth of the port of the six-DOF state ``y``, -(z + (R r_p)_z), m."""
        if self.mount == ORIGIN:
            return -float(y[K_Z])
        R = rotation(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4]))
        return -float(y[K_Z]) - float(R[2] @ np.array(self.mount))

    def sample(self, t: float, y: np.ndarray, rng: np.random.Generator) -> Measurement:
        """The reading at ``t`` (s) of the six-DOF state ``y``: (depth m,)."""
        depth = self.depth(y) + self.bias + self.noise * float(rng.standard_normal())
        q = self.resolution
        if q > 0:
            depth = math.floor(depth / q + 0.5) * q
        return Measurement("pressure", t, t, (depth,))


@dataclass(frozen=True)
class IMU:
    """The IMU's accelerometer and its roll and pitch gyros."""

    rate: float = 100.0
    """Sample rate, Hz."""
    accel_noise_density: float = 0.0
    """Accelerometer white noise, m/s^2/sqrt(Hz), on each axis."""
    gyro_noise_density: float = 0.0
    """Roll and pitch gyros' angle random walk, rad/s/sqrt(Hz)."""
    roll_rate_bias: float = 0.0
    """The roll gyro's bias at t = 0, rad/s."""
    pitch_rate_bias: float = 0.0
    """The pitch gyro's bias at t = 0, rad/s."""
    bias_walk: float = 0.0
    """Rate random walk of both gyros' biases, rad/s/sqrt(s)."""
    mount: tuple[float, float, float] = ORIGIN
    """The accelerometer's position in the body frame (x_B forward, y_B left, z_B up), m:
    where the robot's drawing puts the IMU chip (its gyros read the same anywhere)."""

    def __post_init__(self):
        _rate("imu.rate", self.rate)
        _finite("imu.accel_noise_density", self.accel_noise_density, "m/s^2/sqrt(Hz)", 0.0)
        _finite("imu.gyro_noise_density", self.gyro_noise_density, "rad/s/sqrt(Hz)", 0.0)
        _finite("imu.roll_rate_bias", self.roll_rate_bias, "rad/s")
        _finite("imu.pitch_rate_bias", self.pitch_rate_bias, "rad/s")
        _finite("imu.bias_walk", self.bias_walk, "rad/s/sqrt(s)", 0.0)
        object.__setattr__(self, "mount", _mount("imu.mount", self.mount))

    @property
    def accel_noise(self) -> float:
        """Standard deviation of one accelerometer sample's noise, m/s^2."""
        return self.accel_noise_density * math.sqrt(self.rate)

    @property
    def gyro_noise(self) -> float:
        """Standard deviation of one gyro sample's noise, rad/s."""
        return self.gyro_noise_density * math.sqrt(self.rate)


@dataclass
class ImuDrift:
    """What an IMU carries from sample to sample: the gyros' biases (rad/s) and the last
    sample's time (s) and its mount's inertial velocity (m/s) for the mean acceleration."""

    roll_bias: float
    pitch_bias: float
    t: float
    velocity: np.ndarray


def inertial_velocity(y: np.ndarray) -> np.ndarray:
    """R(q) (v_x, v_y, v_z) of the six-DOF state ``y``: the body origin's velocity in the
    inertial frame, m/s."""
    q = np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4])
    return rotation(q) @ y[K_NU:K_NU + 3]


def _point_velocity(R: np.ndarray, y: np.ndarray, mount: tuple[float, float, float]
                    ) -> np.ndarray:
    v = y[K_NU:K_NU + 3]
    return R @ (v if mount == ORIGIN else v + np.cross(y[K_NU + 3:K_NU + 6], np.array(mount)))


def mount_velocity(y: np.ndarray, mount: tuple[float, float, float]) -> np.ndarray:
    """R(q) (v + omega x r) of the six-DOF state ``y``: the inertial velocity of the body
    point ``mount`` (r, m, body frame), m/s."""
    return _point_velocity(rotation(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4])),
                           y, mount)


def imu_sample(imu: IMU, drift: ImuDrift, t: float, y: np.ndarray, gravity: float,
               rng: np.random.Generator) -> Measurement:
    """The IMU's reading at ``t`` (s) of the six-DOF state ``y`` under ``gravity`` (m/s^2):
    (p rad/s, q rad/s, r rad/s, f_x, f_y, f_z m/s^2); the z gyro (r) with the roll and pitch
    gyros' noise and no bias (its bias is :class:`foldfin.control.sensors.Gyro`'s, which the
    heading filter estimates). Advances ``drift`` one sample."""
    noise = rng.standard_normal(8)
    q = np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4])
    R = rotation(q)
    velocity = _point_velocity(R, y, imu.mount)
    dt = t - drift.t
    accel = (velocity - drift.velocity) / dt if dt > 0 else np.zeros(3)
    accel[2] += gravity  # f = a - g, g = (0, 0, -gravity) with z up
    f = R.T @ accel
    nu = y[K_NU:K_NU + 6]
    sg, sa = imu.gyro_noise, imu.accel_noise
    values = (float(nu[3]) + drift.roll_bias + sg * float(noise[0]),
              float(nu[4]) + drift.pitch_bias + sg * float(noise[1]),
              float(nu[5]) + sg * float(noise[2]),
              *(float(f[i]) + sa * float(noise[3 + i]) for i in range(3)))
    step = imu.bias_walk * math.sqrt(1.0 / imu.rate)
    drift.roll_bias += step * float(noise[6])
    drift.pitch_bias += step * float(noise[7])
    drift.t, drift.velocity = t, velocity
    return Measurement("imu", t, t, values)


_RATE = Number(low=0.0, low_open=True, high=MAX_RATE, unit="Hz")
_MOUNT = ListOf(Number(unit="m"), min_len=3, max_len=3,
                what="a list of 3 finite numbers [x, y, z] (m, body frame)")

PRESSURE_TABLE = Table({
    "rate": _RATE, "noise": Number(low=0.0, unit="m"), "bias": Number(unit="m"),
    "resolution": Number(low=0.0, unit="m"), "mount": _MOUNT,
})
"""``[navigation.pressure]``: rate Hz, noise m, bias m, resolution m, mount [x, y, z] m."""

IMU_TABLE = Table({
    "rate": _RATE, "accel_noise_density": Number(low=0.0, unit="m/s^2/sqrt(Hz)"),
    "gyro_noise_density": Number(low=0.0, unit="rad/s/sqrt(Hz)"),
    "roll_rate_bias": Number(unit="rad/s"), "pitch_rate_bias": Number(unit="rad/s"),
    "bias_walk": Number(low=0.0, unit="rad/s/sqrt(s)"), "mount": _MOUNT,
})
"""``[navigation.imu]``: rate Hz, accel_noise_density m/s^2/sqrt(Hz), gyro_noise_density
rad/s/sqrt(Hz), roll_rate_bias and pitch_rate_bias rad/s, bias_walk rad/s/sqrt(s), mount
[x, y, z] m."""


def _with_mount(table: dict[str, Any]) -> dict[str, Any]:
    return {**table, "mount": tuple(table["mount"])} if "mount" in table else table


def pressure_from_table(table: dict[str, Any]) -> Pressure:
    """The :class:`Pressure` of a validated ``[navigation.pressure]`` table."""
    return Pressure(**_with_mount(table))


def imu_from_table(table: dict[str, Any]) -> IMU:
    """The :class:`IMU` of a validated ``[navigation.imu]`` table."""
    return IMU(**_with_mount(table))
