"""Navigation: the state estimate a controller reads, from the sensors or the truth.

Fossen's guidance-navigation-control split (Fossen, *Handbook of Marine Craft Hydrodynamics
and Motion Control*, 2nd ed., Wiley 2021, ch. 1.1 and ch. 13): the run loop gives the plant's
true state to a navigation, which returns the :class:`~foldfin.control.plant.Observation` the
controller sees.

* :class:`Ideal` -- the truth passed through unchanged (the default: a course without
  ``[navigation]``);
* :class:`Sensed` -- the sensors of :mod:`foldfin.control.sensors` sampled at their own
  instants, their readings delivered after their latency to a filter:

  - :class:`EKF` -- an extended Kalman filter on the planar body (Fossen 2021, ch. 13.3):
    the state (x, y, psi, v_x, v_y, omega_z, b) with b the gyro's bias, a constant-velocity
    process model (body velocities and yaw rate random walks, the bias a random walk); the
    camera's (x, y, psi) and the gyro's omega_z + b are measurements at their own rates; a
    late camera frame is handled by buffering and re-propagating (the filter goes back to
    the frame's exposure, applies it, and replays every later reading);
  - :class:`Complementary` -- a second-order complementary filter on heading (the gyro
    integrated, the camera heading pulling it and the bias) and an alpha-beta filter on the
    position, its velocity held in the body frame (so that it turns with the heading); a
    late frame's error is taken against the estimate stored at its exposure and added to
    the current estimate and to the stored ones (to first order: the velocity correction's
    effect over the latency is left out).

Both filters start from the course's start pose and the configuration's initial velocities
(what the operator sets up), the EKF with the covariance of its ``initial_*`` fields.

On the six-degree-of-freedom robot the camera, the gyro and the encoder sense its planar pose
(:meth:`Sensed.planar_state`) and feed the same filters, and the pressure sensor and the IMU
(:mod:`foldfin.control.depth_sensors`) feed the depth and attitude filters of
:mod:`foldfin.control.depth_estimator` (docs/control.md, "Depth sensing").
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.control.depth_estimator import AttitudeFilter, DepthFilter, Vertical, origin_depth
from foldfin.control.depth_sensors import (
    IMU,
    IMU_TABLE,
    ORIGIN,
    PRESSURE_TABLE,
    ImuDrift,
    Pressure,
    check_mount,
    imu_from_table,
    imu_sample,
    inertial_velocity,
    mount_velocity,
    pressure_from_table,
)
from foldfin.control.guidance import wrap_angle
from foldfin.control.plant import Observation
from foldfin.control.sensors import (
    CAMERA_TABLE,
    ENCODER_TABLE,
    GYRO_TABLE,
    Camera,
    Encoder,
    Gyro,
    GyroDrift,
    Measurement,
    camera_from_table,
    encoder_from_table,
    gyro_from_table,
    gyro_sample,
    sample_indices,
    sensor_streams,
)
from foldfin.formats.schema import Boolean, Number, Table, Text, fail
from foldfin.model.layout import (
    I_OMEGA_Z,
    I_PSI,
    I_THETA_L,
    I_THETA_R,
    I_V_X,
    I_V_Y,
    I_X,
    I_Y,
    K_NU,
    K_QUATERNION,
    K_X,
    K_Z,
    N_STATE,
    SPATIAL_STATE_INDEX,
)
from foldfin.model.spatial.kinematics import euler_angles
from foldfin.simulation import spatial

__all__ = ["ESTIMATORS", "EKF", "NAVIGATION_TABLE", "VERTICAL_SENSORS", "Complementary",
           "Ideal", "Navigation", "NavigationSpec", "Sensed", "navigation_from_table"]

ESTIMATORS = ("ideal", "ekf", "complementary")
"""What ``[navigation.estimator] kind`` may say."""

N_EKF = 7
"""The EKF's state: x m, y m, psi rad, v_x m/s, v_y m/s, omega_z rad/s, gyro bias rad/s."""

HISTORY_S = 1.0
"""How far back (s) beyond the camera's latency a filter keeps what it needs to take a late
frame at its exposure."""

_EYE = np.eye(N_EKF)

MIN_SIGMA = 1e-4
"""The smallest measurement standard deviation a filter assumes (m, rad, rad/s): a sensor
without noise still gets a non-singular innovation covariance."""


def _check_nonnegative(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}: expected a number >= 0 ({unit}), got {value!r}")


@dataclass(frozen=True)
class EKF:
    """The extended Kalman filter's tuning: process noise densities and initial standard
    deviations."""

    velocity_walk: float = 0.03
    """Random walk of v_x and v_y, m/s/sqrt(s) (the body's speed ripple over a stroke: on
    the square with the issue's sensors, 0.03 gives a position error of 2.2-2.5 cm RMS
    against 2.9-3.0 cm at 0.1, the errors still within their 3 sigma)."""
    yaw_rate_walk: float = 1.0
    """Random walk of omega_z, rad/s/sqrt(s) (the stroke's yaw-rate ripple)."""
    bias_walk: float = 1e-3
    """Random walk of the gyro's bias, rad/s/sqrt(s)."""
    initial_position: float = 0.01
    """m."""
    initial_heading: float = 0.01
    """rad."""
    initial_velocity: float = 0.05
    """m/s."""
    initial_yaw_rate: float = 0.1
    """rad/s."""
    initial_bias: float = 0.05
    """rad/s."""
    compensate_latency: bool = True
    """Take a late frame at its exposure (True) or as if exposed when it arrives."""

    def __post_init__(self):
        for name, unit in (("velocity_walk", "m/s/sqrt(s)"), ("yaw_rate_walk", "rad/s/sqrt(s)"),
                           ("bias_walk", "rad/s/sqrt(s)"), ("initial_position", "m"),
                           ("initial_heading", "rad"), ("initial_velocity", "m/s"),
                           ("initial_yaw_rate", "rad/s"), ("initial_bias", "rad/s")):
            _check_nonnegative(f"estimator.{name}", getattr(self, name), unit)


@dataclass(frozen=True)
class Complementary:
    """The complementary filter's crossover frequencies (critically damped second-order
    loops)."""

    heading_crossover: float = 1.0
    """rad/s: below it the camera's heading wins, above it the gyro's."""
    position_crossover: float = 1.5
    """rad/s: the alpha-beta position loop's natural frequency."""
    compensate_latency: bool = True
    """Take a late frame's error at its exposure (True) or at its arrival."""

    def __post_init__(self):
        for name in ("heading_crossover", "position_crossover"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"estimator.{name}: expected a number > 0 (rad/s), got "
                                 f"{value!r}")


@dataclass(frozen=True)
class NavigationSpec:
    """A course's ``[navigation]``: the sensors and the estimator."""

    camera: Camera = field(default_factory=Camera)
    gyro: Gyro = field(default_factory=Gyro)
    encoder: Encoder = field(default_factory=Encoder)
    estimator: str = "ekf"
    """One of :data:`ESTIMATORS`."""
    ekf: EKF = field(default_factory=EKF)
    complementary: Complementary = field(default_factory=Complementary)
    pressure: Pressure = field(default_factory=Pressure)
    """The six-DOF robot's depth sensor (:mod:`foldfin.control.depth_sensors`)."""
    imu: IMU = field(default_factory=IMU)
    """The six-DOF robot's accelerometer and roll and pitch gyros."""
    vertical: Vertical = field(default_factory=Vertical)
    """The six-DOF robot's depth and attitude filters (:mod:`foldfin.control.
    depth_estimator`)."""

    def __post_init__(self):
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator.kind: expected one of {', '.join(ESTIMATORS)}, got "
                             f"{self.estimator!r}")

    def check_mounts(self, config: Config) -> None:
        """Refuse (one line naming the field) a pressure port or an IMU mounted outside the
        hull of ``config``'s robot (:func:`~foldfin.control.depth_sensors.check_mount`)."""
        body = config.body
        for name, sensor in (("pressure", self.pressure), ("imu", self.imu)):
            check_mount(f"{name}.mount", sensor.mount, body.semi_axis_a, body.semi_axis_b)

    def make(self, config: Config | None = None) -> Navigation:
        """A fresh navigation of this specification on the robot of ``config`` (None: the
        planar robot)."""
        return Ideal() if self.estimator == "ideal" else Sensed(self, config)


class Navigation:
    """What the run loop calls: ``reset`` at t = 0, ``instants`` (the sensor instants in a
    control period, where the loop stops the plant), ``sense`` at each of them,
    ``estimate`` at each control instant and ``telemetry`` for the log."""

    def reset(self, t: float, y: np.ndarray, seed: int | None = None) -> None:
        """Start at ``t`` (s) from the state ``y``; ``seed`` seeds the sensors' noise."""

    def instants(self, t0: float, t1: float) -> list[float]:
        """The sensor instants in (t0, t1] (s), increasing."""
        return []

    def sense(self, t: float, y: np.ndarray) -> None:
        """Sample the sensors due at ``t`` (s) on the true state ``y``."""

    def estimate(self, truth: Observation) -> Observation:
        """What the controller sees at ``truth.t``."""
        return truth

    def telemetry(self, truth: Observation) -> dict[str, float]:
        """The estimate's error against ``truth`` (log columns with units in their names)."""
        return {}


class Ideal(Navigation):
    """The truth, unchanged."""


def _rotation(psi: float) -> tuple[float, float]:
    return math.cos(psi), math.sin(psi)


class EKFFilter:
    """The running :class:`EKF` (see the module's docstring for the model)."""

    def __init__(self, spec: EKF, camera: Camera, gyro: Gyro):
        self.spec = spec
        self.R_camera = np.diag([max(camera.position_noise, MIN_SIGMA) ** 2] * 2
                                + [max(camera.heading_noise, MIN_SIGMA) ** 2])
        self.R_gyro = max(gyro.noise, MIN_SIGMA) ** 2
        self.window = camera.latency + HISTORY_S

    def reset(self, t: float, x0: np.ndarray) -> None:
        s = self.spec
        self.t, self.x = t, x0.astype(float).copy()
        self.P = np.diag(np.array([s.initial_position, s.initial_position, s.initial_heading,
                                   s.initial_velocity, s.initial_velocity, s.initial_yaw_rate,
                                   s.initial_bias]) ** 2)
        self.base = (self.t, self.x.copy(), self.P.copy())
        self.history: list[tuple[Measurement, float, np.ndarray, np.ndarray]] = []

    # --- the model ---------------------------------------------------------------------
    def _predict(self, x: np.ndarray, P: np.ndarray, dt: float
                 ) -> tuple[np.ndarray, np.ndarray]:
        """x and P propagated by dt (s): the constant-velocity model, Euler-discretised."""
        if dt <= 0:
            return x, P
        c, s = _rotation(x[2])
        u, v = x[3], x[4]
        xn = x.copy()
        xn[0] += dt * (u * c - v * s)
        xn[1] += dt * (u * s + v * c)
        xn[2] += dt * x[5]
        F = _EYE.copy()
        F[0, 2], F[0, 3], F[0, 4] = -dt * (u * s + v * c), dt * c, -dt * s
        F[1, 2], F[1, 3], F[1, 4] = dt * (u * c - v * s), dt * s, dt * c
        F[2, 5] = dt
        q_v, q_r, q_b = (self.spec.velocity_walk ** 2, self.spec.yaw_rate_walk ** 2,
                         self.spec.bias_walk ** 2)
        Q = np.zeros((N_EKF, N_EKF))
        Q[3, 3] = Q[4, 4] = q_v * dt
        Q[2, 2], Q[2, 5], Q[5, 2], Q[5, 5] = (q_r * dt ** 3 / 3, q_r * dt ** 2 / 2,
                                              q_r * dt ** 2 / 2, q_r * dt)
        Q[6, 6] = q_b * dt
        return xn, F @ P @ F.T + Q

    def _update(self, x: np.ndarray, P: np.ndarray, m: Measurement
                ) -> tuple[np.ndarray, np.ndarray]:
        """x and P after the reading ``m``: K = P H^T S^-1, S = H P H^T + R,
        x + K nu, P - K H P (kept symmetric); the heading innovation wrapped."""
        if m.kind == "camera":  # H picks x, y, psi
            PH = P[:, :3]
            nu = np.array([m.values[0] - x[0], m.values[1] - x[1],
                           wrap_angle(m.values[2] - x[2])])
            K = np.linalg.solve(PH[:3] + self.R_camera, PH.T).T
            x, P = x + K @ nu, P - K @ PH.T
        else:  # H picks omega_z + b
            PH = P[:, 5] + P[:, 6]
            K = PH / (PH[5] + PH[6] + self.R_gyro)
            x, P = x + K * (m.values[0] - x[5] - x[6]), P - np.outer(K, PH)
        return x, 0.5 * (P + P.T)

    # --- readings in time order ---------------------------------------------------------
    def take(self, m: Measurement) -> None:
        """Apply the reading ``m`` at its exposure (re-propagating the later ones), or at
        the latest time taken without latency compensation."""
        last = self.history[-1][0].t if self.history else self.base[0]
        if not self.spec.compensate_latency:
            m = replace(m, t=max(m.arrival, last))
        if m.t >= last:
            self._apply(m)
        else:
            times = [h[0].t for h in self.history]
            j = bisect.bisect_right(times, m.t)
            later = [h[0] for h in self.history[j:]]
            self.t, self.x, self.P = (self.history[j - 1][1:] if j else self.base)
            del self.history[j:]
            for reading in (m, *later):
                self._apply(reading)
        self._prune()

    def _apply(self, m: Measurement) -> None:
        x, P = self._predict(self.x, self.P, m.t - self.t)
        self.x, self.P = self._update(x, P, m)
        self.t = m.t
        self.history.append((m, self.t, self.x, self.P))

    def _prune(self) -> None:
        cut = self.t - self.window
        k = 0
        while k < len(self.history) and self.history[k][1] < cut:
            k += 1
        if k:
            self.base = self.history[k - 1][1:]
            del self.history[:k]

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The state and covariance predicted to ``t`` (s)."""
        return self._predict(self.x, self.P, t - self.t)


class ComplementaryFilter:
    """The running :class:`Complementary` (see the module's docstring)."""

    def __init__(self, spec: Complementary, camera: Camera):
        self.spec = spec
        T = 1.0 / camera.rate
        self.k_psi, self.k_bias = 2 * spec.heading_crossover * T, spec.heading_crossover ** 2 * T
        self.k_pos, self.k_vel = (2 * spec.position_crossover * T,
                                  spec.position_crossover ** 2 * T)
        self.window = camera.latency + HISTORY_S

    def reset(self, t: float, x0: np.ndarray) -> None:
        self.t = t
        self.psi, self.bias, self.rate = float(x0[2]), float(x0[6]), float(x0[5])
        self.p = np.array([x0[0], x0[1]], dtype=float)
        self.v = np.array([x0[3], x0[4]], dtype=float)
        self.history: list[tuple[float, float, np.ndarray]] = [(t, self.psi, self.p.copy())]

    def _advance(self, t: float) -> None:
        dt = t - self.t
        if dt > 0:
            c, s = _rotation(self.psi)
            self.p = self.p + dt * np.array([c * self.v[0] - s * self.v[1],
                                             s * self.v[0] + c * self.v[1]])
            self.psi += dt * self.rate
            self.t = t
            self.history.append((t, self.psi, self.p.copy()))
            while self.history and self.history[0][0] < t - self.window:
                self.history.pop(0)

    def take(self, m: Measurement) -> None:
        """Apply the reading ``m``: a gyro reading sets the rate from now on; a frame's
        errors (against the estimate stored at its exposure) correct the estimate."""
        self._advance(max(m.arrival, self.t))
        if m.kind == "gyro":
            self.rate = m.values[0] - self.bias
            return
        if self.spec.compensate_latency:
            times = [h[0] for h in self.history]
            j = max(0, bisect.bisect_right(times, m.t + 1e-12) - 1)
            _, psi_then, p_then = self.history[j]
        else:
            psi_then, p_then = self.psi, self.p
        e_psi = wrap_angle(m.values[2] - psi_then)
        e_p = np.array(m.values[:2]) - p_then
        self.psi += self.k_psi * e_psi
        self.bias -= self.k_bias * e_psi
        c, s = _rotation(self.psi)
        self.p = self.p + self.k_pos * e_p
        self.v = self.v + self.k_vel * np.array([c * e_p[0] + s * e_p[1],
                                                 -s * e_p[0] + c * e_p[1]])
        self.history = [(h[0], h[1] + self.k_psi * e_psi, h[2] + self.k_pos * e_p)
                        for h in self.history]

    def at(self, t: float) -> tuple[np.ndarray, None]:
        """The state (as the EKF's: x, y, psi, v_x, v_y, omega_z, b) predicted to ``t``."""
        dt = max(0.0, t - self.t)
        c, s = _rotation(self.psi)
        p = self.p + dt * np.array([c * self.v[0] - s * self.v[1],
                                    s * self.v[0] + c * self.v[1]])
        return np.array([p[0], p[1], self.psi + dt * self.rate, self.v[0], self.v[1],
                         self.rate, self.bias]), None


class Sensed(Navigation):
    """The sensors of ``spec`` sampled on the truth, their readings filtered. On the six-DOF
    robot (``config`` with ``body3d.dynamics = "six-dof"``) the camera, the gyro and the
    encoder sense the planar pose of its state (x, y, yaw, surge, sway, the body's z rate,
    the hinges) and the pressure sensor and the IMU feed the depth and attitude filters."""

    def __init__(self, spec: NavigationSpec, config: Config | None = None):
        self.spec = spec
        self.six_dof = config is not None and spatial(config)
        self.gravity = config.fluid.gravity if self.six_dof else 0.0
        if self.six_dof:
            spec.check_mounts(config)
        self.sensors = (("camera", spec.camera.rate), ("gyro", spec.gyro.rate),
                        ("encoder", spec.encoder.rate))
        if self.six_dof:
            self.sensors += (("pressure", spec.pressure.rate), ("imu", spec.imu.rate))

    def reset(self, t: float, y: np.ndarray, seed: int | None = None) -> None:
        spec = self.spec
        names = [name for name, _ in self.sensors]
        self.rng = dict(zip(names, sensor_streams(seed, len(names))))
        self.drift = GyroDrift(spec.gyro.bias)
        self.next = {name: 0 for name, _ in self.sensors}
        self.pending: list[Measurement] = []
        self.encoder: tuple[float, ...] = (math.nan, math.nan)
        self.filter = (EKFFilter(spec.ekf, spec.camera, spec.gyro) if spec.estimator == "ekf"
                       else ComplementaryFilter(spec.complementary, spec.camera))
        yp = self.planar_state(y)
        self.filter.reset(t, np.array([yp[I_X], yp[I_Y], yp[I_PSI], yp[I_V_X], yp[I_V_Y],
                                       yp[I_OMEGA_Z], 0.0]))
        if self.six_dof:
            roll, pitch, _ = euler_angles(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION
                                                                 + 4]))
            self.depth = DepthFilter(spec.vertical.depth_crossover, 1.0 / spec.pressure.rate)
            if spec.vertical.correct_mount:  # the origin's depth and rate
                self.depth.reset(t, -float(y[K_Z]), -float(inertial_velocity(y)[2]))
            else:  # the port's
                self.depth.reset(t, spec.pressure.depth(y),
                                 -float(mount_velocity(y, spec.pressure.mount)[2]))
            self.attitude = AttitudeFilter(spec.vertical.attitude_crossover,
                                           1.0 / spec.imu.rate)
            self.attitude.reset(t, float(roll), float(pitch))
            self.imu_drift = ImuDrift(spec.imu.roll_rate_bias, spec.imu.pitch_rate_bias, t,
                                      mount_velocity(y, spec.imu.mount))
        self.sense(t, y)

    def planar_state(self, y: np.ndarray) -> np.ndarray:
        """The state the planar sensors sample: ``y`` itself, or the six-DOF state's planar
        pose in the planar layout (yaw from the quaternion, the body's z rate as the yaw
        rate)."""
        if not self.six_dof:
            return y
        yp = np.zeros(N_STATE)
        _, _, yaw = euler_angles(np.ascontiguousarray(y[K_QUATERNION:K_QUATERNION + 4]))
        yp[I_X], yp[I_Y], yp[I_PSI] = y[K_X], y[K_X + 1], yaw
        yp[I_V_X], yp[I_V_Y], yp[I_OMEGA_Z] = y[K_NU], y[K_NU + 1], y[K_NU + 5]
        yp[I_THETA_L] = y[SPATIAL_STATE_INDEX["theta_L"]]
        yp[I_THETA_R] = y[SPATIAL_STATE_INDEX["theta_R"]]
        return yp

    def instants(self, t0: float, t1: float) -> list[float]:
        times = {k / rate for _, rate in self.sensors for k in sample_indices(rate, t0, t1)}
        return sorted(times)

    def sense(self, t: float, y: np.ndarray) -> None:
        spec = self.spec
        yp = self.planar_state(y)
        for name, rate in self.sensors:
            k = self.next[name]
            if k / rate > t + 1e-9:
                continue
            self.next[name] = math.floor(t * rate + 1e-9) + 1
            ti = k / rate if abs(k / rate - t) <= 1e-9 else t
            if name == "camera":
                m = spec.camera.sample(ti, yp, self.rng[name])
                if m is not None:
                    bisect.insort(self.pending, m, key=lambda r: r.arrival)
            elif name == "gyro":
                self.pending.append(gyro_sample(spec.gyro, self.drift, ti, yp,
                                                self.rng[name]))
            elif name == "encoder":
                self.encoder = spec.encoder.sample(ti, yp).values
            elif name == "pressure":
                self.depth.take(self._origin(spec.pressure.sample(ti, y, self.rng[name])))
            else:
                self.attitude.take(imu_sample(spec.imu, self.imu_drift, ti, y, self.gravity,
                                              self.rng[name]))
        self._deliver(t)

    def _origin(self, m: Measurement) -> Measurement:
        """The pressure reading ``m`` taken from its port to the body origin with the
        attitude estimate at its instant (with ``correct_mount``; ``m`` itself otherwise)."""
        mount = self.spec.pressure.mount
        if not self.spec.vertical.correct_mount or mount == ORIGIN:
            return m
        roll, pitch, _, _ = self.attitude.at(m.t)
        return replace(m, values=(origin_depth(m.values[0], mount, roll, pitch),))

    def _deliver(self, t: float) -> None:
        ready = [m for m in self.pending if m.arrival <= t + 1e-9]
        self.pending = [m for m in self.pending if m.arrival > t + 1e-9]
        for m in sorted(ready, key=lambda r: (r.arrival, r.kind != "camera")):
            self.filter.take(m)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray | None]:
        """The filter's state (x, y, psi, v_x, v_y, omega_z, b) at ``t`` (s) and its
        covariance (None for the complementary filter)."""
        self._deliver(t)
        return self.filter.at(t)

    def vertical(self, t: float) -> tuple[float, float, float, float, float, float]:
        """The six-DOF robot's vertical estimate at ``t`` (s): depth (m), its rate (m/s,
        positive: diving), roll and pitch (rad), roll and pitch rates (rad/s)."""
        depth, rate = self.depth.at(t)
        return (depth, rate, *self.attitude.at(t))

    def estimate(self, truth: Observation) -> Observation:
        x, _ = self.state(truth.t)
        if not self.six_dof:
            return Observation(truth.t, float(x[0]), float(x[1]), float(x[2]), float(x[3]),
                               float(x[4]), float(x[5]))
        depth, rate, roll, pitch, p, q = self.vertical(truth.t)
        u, v = float(x[3]), float(x[4])
        # depth' = u sin(theta) - v cos(theta) sin(phi) - w cos(theta) cos(phi), solved for w
        cp, ct = math.cos(roll), math.cos(pitch)
        w = (u * math.sin(pitch) - v * ct * math.sin(roll) - rate) / (ct * cp)
        # the servos' own positions (the slider, the shafts) stay the truth's: their feedback
        return replace(truth, x=float(x[0]), y=float(x[1]), psi=float(x[2]), v_x=u, v_y=v,
                       omega_z=float(x[5]), depth=depth, roll=roll, pitch=pitch, v_z=w,
                       omega_x=p, omega_y=q)

    def telemetry(self, truth: Observation) -> dict[str, float]:
        """The estimate's heading error (rad, wrapped) and position error (m) against
        ``truth``, their standard deviations (the EKF's sqrt(P_psi psi) rad and
        sqrt(P_xx + P_yy) m; NaN for the complementary filter), the estimated gyro bias
        (rad/s) and the last encoder angles (rad); on the six-DOF robot the depth (m), roll
        and pitch (rad) errors and the pitch gyro's estimated bias (rad/s)."""
        x, P = self.state(truth.t)
        sigma_psi, sigma_p = ((math.nan, math.nan) if P is None else
                              (math.sqrt(P[2, 2]), math.sqrt(P[0, 0] + P[1, 1])))
        columns = {"nav_heading_error_rad": float(wrap_angle(x[2] - truth.psi)),
                   "nav_position_error_m": math.hypot(x[0] - truth.x, x[1] - truth.y),
                   "nav_heading_sigma_rad": sigma_psi, "nav_position_sigma_m": sigma_p,
                   "nav_gyro_bias_rad_s": float(x[6]),
                   "encoder_theta_l_rad": self.encoder[0],
                   "encoder_theta_r_rad": self.encoder[1]}
        if self.six_dof:
            depth, _, roll, pitch, _, _ = self.vertical(truth.t)
            columns.update({"nav_depth_error_m": depth - truth.depth,
                            "nav_roll_error_rad": roll - truth.roll,
                            "nav_pitch_error_rad": pitch - truth.pitch,
                            "nav_pitch_rate_bias_rad_s": self.attitude.bias[1]})
        return columns


_ESTIMATOR = Table({
    "kind": Text(choices=ESTIMATORS), "compensate_latency": Boolean(),
    "velocity_walk": Number(low=0.0, unit="m/s/sqrt(s)"),
    "yaw_rate_walk": Number(low=0.0, unit="rad/s/sqrt(s)"),
    "bias_walk": Number(low=0.0, unit="rad/s/sqrt(s)"),
    "initial_position": Number(low=0.0, unit="m"),
    "initial_heading": Number(low=0.0, unit="rad"),
    "initial_velocity": Number(low=0.0, unit="m/s"),
    "initial_yaw_rate": Number(low=0.0, unit="rad/s"),
    "initial_bias": Number(low=0.0, unit="rad/s"),
    "heading_crossover": Number(low=0.0, low_open=True, unit="rad/s"),
    "position_crossover": Number(low=0.0, low_open=True, unit="rad/s"),
    "depth_crossover": Number(low=0.0, low_open=True, unit="rad/s"),
    "attitude_crossover": Number(low=0.0, low_open=True, unit="rad/s"),
    "correct_mount": Boolean(),
})
_EKF_KEYS = {"velocity_walk", "yaw_rate_walk", "bias_walk", "initial_position",
             "initial_heading", "initial_velocity", "initial_yaw_rate", "initial_bias"}
_COMPLEMENTARY_KEYS = {"heading_crossover", "position_crossover"}
_VERTICAL_KEYS = {"depth_crossover", "attitude_crossover", "correct_mount"}

VERTICAL_SENSORS = ("pressure", "imu")
"""The ``[navigation]`` tables only the six-DOF robot reads."""

NAVIGATION_TABLE = Table({"camera": CAMERA_TABLE, "gyro": GYRO_TABLE,
                          "encoder": ENCODER_TABLE, "pressure": PRESSURE_TABLE,
                          "imu": IMU_TABLE, "estimator": _ESTIMATOR})
"""A COURSE.toml's ``[navigation]``: ``[navigation.camera]``, ``[navigation.gyro]``,
``[navigation.encoder]`` (:mod:`foldfin.control.sensors`), on the six-DOF robot
``[navigation.pressure]`` and ``[navigation.imu]`` (:mod:`foldfin.control.depth_sensors`),
and ``[navigation.estimator]`` (``kind``, ``compensate_latency``, the :class:`EKF`'s or the
:class:`Complementary`'s fields, and either's ``depth_crossover`` and
``attitude_crossover``, :class:`~foldfin.control.depth_estimator.Vertical`)."""


def navigation_from_table(table: dict[str, Any], where: str) -> NavigationSpec:
    """The :class:`NavigationSpec` of a validated ``[navigation]`` table; ``where`` (the
    file's name) starts every message (one-line ValueError naming the field)."""
    est = dict(table.get("estimator", {}))
    kind = est.pop("kind", "ekf")
    wrong = _COMPLEMENTARY_KEYS if kind == "ekf" else _EKF_KEYS if kind == "complementary" \
        else set(est)
    extra = sorted(wrong & set(est))
    if extra:
        raise fail(where, f"navigation.estimator.{extra[0]}", f"not a field of the {kind} "
                   f"estimator")
    try:
        compensate = est.pop("compensate_latency", True)
        return NavigationSpec(
            camera=camera_from_table(table.get("camera", {})),
            gyro=gyro_from_table(table.get("gyro", {})),
            encoder=encoder_from_table(table.get("encoder", {})),
            pressure=pressure_from_table(table.get("pressure", {})),
            imu=imu_from_table(table.get("imu", {})),
            vertical=Vertical(**{k: v for k, v in est.items() if k in _VERTICAL_KEYS}),
            estimator=kind,
            ekf=EKF(compensate_latency=compensate,
                    **{k: v for k, v in est.items() if k in _EKF_KEYS}),
            complementary=Complementary(compensate_latency=compensate,
                                        **{k: v for k, v in est.items()
                                           if k in _COMPLEMENTARY_KEYS}))
    except ValueError as exc:
        raise fail(where, "navigation", str(exc)) from None
