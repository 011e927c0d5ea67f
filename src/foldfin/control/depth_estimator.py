"""The six-degree-of-freedom robot's vertical estimate: depth, roll and pitch from the
pressure sensor and the IMU (:mod:`foldfin.control.depth_sensors`; docs/control.md, "Depth
sensing").

* depth: an alpha-beta filter (a critically damped second-order loop of natural frequency
  ``depth_crossover``) on the pressure readings; it holds the depth and its rate and
  predicts both between readings; a constant dive rate is followed without lag (type 2);
* roll and pitch: a complementary filter (Mahony, Hamel and Pflimlin, "Nonlinear
  complementary filters on the special orthogonal group", IEEE TAC 53(5), 2008, in its
  Euler-angle form): the gyros' p, q, r integrated through the zyx Euler kinematics
  (Fossen 2021, Eq. 2.41: phi' = p + tan(theta) (q sin(phi) + r cos(phi)),
  theta' = q cos(phi) - r sin(phi)), pulled below ``attitude_crossover`` towards the
  accelerometer's gravity-referenced angles phi_a = atan2(f_y, f_z),
  theta_a = atan2(-f_x, |(f_y, f_z)|); the same critically damped second-order loop
  estimates each gyro's bias. The accelerometer alone would read the stroke's surge and
  heave accelerations as tilt; the gyro alone would drift with its bias: the crossover
  sits below the stroke (4.7 rad/s at 0.75 Hz) and above the bias's drift.

A pressure port off the origin reads the depth of its mount r = (r_x, r_y, r_z) (m, body
frame): d_p = d + r_x sin(theta) - r_y cos(theta) sin(phi) - r_z cos(theta) cos(phi) (the
third row of R(phi, theta, psi), with z up). With ``correct_mount`` (the default) each reading
is taken back to the origin with the attitude filter's roll and pitch at its instant
(:func:`origin_depth`), so the depth loop holds the origin's depth whatever the body's
pitch; the correction's own error is the arm times the attitude's error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from foldfin.control.sensors import Measurement

__all__ = ["AttitudeFilter", "DepthFilter", "Vertical", "origin_depth"]


def origin_depth(reading: float, mount: tuple[float, float, float], roll: float,
                 pitch: float) -> float:
    """The body origin's depth (m) of a pressure ``reading`` (m) at the port ``mount`` (m,
    body frame) with the body at ``roll`` and ``pitch`` (rad): the reading less
    r_x sin(theta) - r_y cos(theta) sin(phi) - r_z cos(theta) cos(phi)."""
    r_x, r_y, r_z = mount
    ct = math.cos(pitch)
    return reading - (r_x * math.sin(pitch) - r_y * ct * math.sin(roll)
                      - r_z * ct * math.cos(roll))


@dataclass(frozen=True)
class Vertical:
    """The vertical filters' crossover frequencies (``[navigation.estimator]``)."""

    depth_crossover: float = 3.0
    """rad/s: the depth loop's natural frequency (above it the readings' noise is cut)."""
    attitude_crossover: float = 0.5
    """rad/s: below it the accelerometer's roll and pitch win, above it the gyros'."""
    correct_mount: bool = True
    """Take each pressure reading from its port back to the body origin with the estimated
    roll and pitch (:func:`origin_depth`); False: the depth filter tracks the port's depth."""

    def __post_init__(self):
        if not isinstance(self.correct_mount, bool):
            raise ValueError(f"estimator.correct_mount: expected true or false, got "
                             f"{self.correct_mount!r}")
        for name in ("depth_crossover", "attitude_crossover"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not (math.isfinite(value) and value > 0):
                raise ValueError(f"estimator.{name}: expected a number > 0 (rad/s), got "
                                 f"{value!r}")


class DepthFilter:
    """The running depth filter (see the module's docstring); ``period`` the pressure
    sensor's sample interval, s."""

    def __init__(self, crossover: float, period: float):
        self.k_depth, self.k_rate = 2.0 * crossover * period, crossover ** 2 * period

    def reset(self, t: float, depth: float, rate: float) -> None:
        """Start at ``t`` (s) from ``depth`` (m) and its ``rate`` (m/s, positive: diving)."""
        self.t, self.depth, self.rate = t, depth, rate

    def take(self, m: Measurement) -> None:
        """Apply the pressure reading ``m``."""
        self.depth += (m.t - self.t) * self.rate
        self.t = m.t
        error = m.values[0] - self.depth
        self.depth += self.k_depth * error
        self.rate += self.k_rate * error

    def at(self, t: float) -> tuple[float, float]:
        """(depth m, its rate m/s) predicted to ``t`` (s)."""
        return self.depth + max(0.0, t - self.t) * self.rate, self.rate


class AttitudeFilter:
    """The running roll and pitch filter (see the module's docstring); ``period`` the IMU's
    sample interval, s."""

    def __init__(self, crossover: float, period: float):
        self.k_angle, self.k_bias = 2.0 * crossover * period, crossover ** 2 * period

    def reset(self, t: float, roll: float, pitch: float) -> None:
        """Start at ``t`` (s) from ``roll`` and ``pitch`` (rad), the biases unknown (0) and
        the body at rest."""
        self.t, self.roll, self.pitch = t, roll, pitch
        self.bias = [0.0, 0.0]
        self.rates = (0.0, 0.0, 0.0)

    @staticmethod
    def _euler_rates(roll: float, pitch: float, rates: tuple[float, float, float]
                     ) -> tuple[float, float]:
        p, q, r = rates
        sr, cr = math.sin(roll), math.cos(roll)
        return p + math.tan(pitch) * (q * sr + r * cr), q * cr - r * sr

    def take(self, m: Measurement) -> None:
        """Apply the IMU reading ``m`` (p, q, r rad/s; f_x, f_y, f_z m/s^2): integrate the
        angles to its instant with the mean of the last and the new rates (the trapezoidal
        rule: a hold of the last rate alone would lag by half a sample), pull the angles and
        the biases towards the accelerometer's angles, take its rates from now on."""
        p, q, r, fx, fy, fz = m.values
        rates = (p - self.bias[0], q - self.bias[1], r)
        dt = m.t - self.t
        if dt > 0:
            before = self._euler_rates(self.roll, self.pitch, self.rates)
            after = self._euler_rates(self.roll, self.pitch, rates)
            self.roll += 0.5 * dt * (before[0] + after[0])
            self.pitch += 0.5 * dt * (before[1] + after[1])
            self.t = m.t
        errors = (math.atan2(fy, fz) - self.roll,
                  math.atan2(-fx, math.hypot(fy, fz)) - self.pitch)
        self.roll += self.k_angle * errors[0]
        self.pitch += self.k_angle * errors[1]
        self.bias[0] -= self.k_bias * errors[0]
        self.bias[1] -= self.k_bias * errors[1]
        self.rates = (p - self.bias[0], q - self.bias[1], r)

    def at(self, t: float) -> tuple[float, float, float, float]:
        """(roll rad, pitch rad, roll rate p rad/s, pitch rate q rad/s) at ``t`` (s): the
        angles predicted with the last rates, the rates less the estimated biases."""
        dt = max(0.0, t - self.t)
        d_roll, d_pitch = self._euler_rates(self.roll, self.pitch, self.rates)
        return (self.roll + dt * d_roll, self.pitch + dt * d_pitch, self.rates[0],
                self.rates[1])
