"""Domain randomisation of the environments: what an episode's world is drawn from at reset.

Tobin et al., "Domain randomization for transferring deep neural networks from simulation to
the real world", IROS 2017; Peng et al., "Sim-to-real transfer of robotic control with
dynamics randomization", ICRA 2018: a policy trained over a family of plants, each episode's
drawn from ranges about the nominal one, meets the real plant as one more member of it.

A :class:`Randomisation` holds, per quantity, the closed range [low, high] its value is drawn
from uniformly, once per episode, by the environment's ``np_random`` (so from the reset's
seed), in the order of :data:`FIELDS`; a field left None is not drawn and keeps the
configuration's value. ``draw(rng)`` gives the drawn values by field name (a range with
low == high gives low without a draw); :meth:`Randomisation.config`,
:meth:`Randomisation.navigation` and :meth:`Randomisation.pose` apply them.

* ``C_M``, ``C_d``, ``C_D``, ``C_L``, ``C_a`` -- factors (dimensionless, > 0) on the yaw
  moment, Morison drag, body drag, body lift and Morison inertia coefficients
  (:data:`COEFFICIENTS`);
* ``current`` -- the kind of water current (``uniform``, ``shear`` or ``jet``,
  :class:`foldfin.config.params.Current`; its other parameters the configuration's), with
  ``current_speed`` (m/s) and ``current_direction`` (rad, from the inertial x axis);
* ``camera_position_noise`` (m), ``camera_heading_noise`` (rad), ``gyro_noise`` (rad/s, one
  sample's standard deviation), ``dropout`` (the probability that a camera frame is lost),
  ``latency`` (s, the camera's) -- the sensors of :mod:`foldfin.control.sensors`;
* ``start_x``, ``start_y`` (m), ``start_heading`` (rad) -- offsets added to the task's start
  pose;
* ``depth_noise`` (m of water, one reading's standard deviation), ``depth_bias`` (m),
  ``accel_noise`` (m/s^2, one sample's standard deviation) -- the six-DOF robot's pressure
  sensor and IMU accelerometer (:mod:`foldfin.control.depth_sensors`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.control.navigation import NavigationSpec

__all__ = ["COEFFICIENTS", "CURRENT_KINDS", "FIELDS", "MAX_LATENCY", "SENSOR_FIELDS",
           "VERTICAL_FIELDS", "Randomisation"]

COEFFICIENTS = {"C_M": "body_hydro.moment_coefficient", "C_d": "fin_hydro.drag_coefficient",
                "C_D": "body_hydro.drag_coefficient", "C_L": "body_hydro.lift_coefficient",
                "C_a": "fin_hydro.inertia_coefficient"}
"""Each coefficient's factor field and the configuration field it multiplies."""

CURRENT_KINDS = ("uniform", "shear", "jet")
"""The currents a randomisation may set: those with a speed and a direction."""

VERTICAL_FIELDS = ("depth_noise", "depth_bias", "accel_noise")
"""The fields that draw the six-DOF robot's pressure sensor and accelerometer."""

SENSOR_FIELDS = ("camera_position_noise", "camera_heading_noise", "gyro_noise", "dropout",
                 "latency", *VERTICAL_FIELDS)
"""The fields that draw the sensors (they need ``observe = "sensors"``)."""

MAX_LATENCY = 1.0
"""The longest camera latency drawn, s (ten control periods: a tracker later than that is
no longer in the loop)."""

_BOUNDS: dict[str, tuple[float, float, bool, str]] = {
    **{name: (0.0, math.inf, True, "a factor") for name in COEFFICIENTS},
    "current_speed": (0.0, math.inf, False, "m/s"),
    "current_direction": (-2.0 * math.pi, 2.0 * math.pi, False, "rad"),
    "camera_position_noise": (0.0, math.inf, False, "m"),
    "camera_heading_noise": (0.0, math.pi, False, "rad"),
    "gyro_noise": (0.0, math.inf, False, "rad/s"),
    "dropout": (0.0, 0.99, False, "a probability"),
    "latency": (0.0, MAX_LATENCY, False, "s"),
    "start_x": (-math.inf, math.inf, False, "m"),
    "start_y": (-math.inf, math.inf, False, "m"),
    "start_heading": (-math.pi, math.pi, False, "rad"),
    "depth_noise": (0.0, math.inf, False, "m"),
    "depth_bias": (-math.inf, math.inf, False, "m"),
    "accel_noise": (0.0, math.inf, False, "m/s^2"),
}
"""(least, most, least excluded, unit) of each range field's values."""

FIELDS = tuple(_BOUNDS)
"""The range fields, in the order they are drawn."""


def _range(name: str, value: Any) -> tuple[float, float] | None:
    """``value`` as the range (low, high) of the field ``name``: None, a number (low = high)
    or a pair of numbers within the field's bounds, low <= high; one-line TypeError or
    ValueError naming the field otherwise."""
    if value is None:
        return None
    least, most, open_low, unit = _BOUNDS[name]
    lo = "(" if open_low else "["
    expected = (f"randomise.{name}: expected a number or a pair (low, high), low <= high, "
                f"in {lo}{least:g}, {most:g}] ({unit})")

    def number(v: Any) -> bool:
        return not isinstance(v, bool) and isinstance(v, (int, float, np.integer,
                                                          np.floating))

    if number(value):
        pair = (float(value), float(value))
    elif isinstance(value, (tuple, list)) and len(value) == 2 and all(map(number, value)):
        pair = (float(value[0]), float(value[1]))
    else:
        raise TypeError(f"{expected}, got {value!r}")
    low, high = pair
    if not (math.isfinite(low) and math.isfinite(high) and low <= high
            and (low > least if open_low else low >= least) and high <= most):
        raise ValueError(f"{expected}, got {value!r}")
    return pair


@dataclass(frozen=True)
class Randomisation:
    """The ranges an episode's world is drawn from (see the module's docstring); every
    field None (the default) draws nothing."""

    C_M: tuple[float, float] | None = None
    C_d: tuple[float, float] | None = None
    C_D: tuple[float, float] | None = None
    C_L: tuple[float, float] | None = None
    C_a: tuple[float, float] | None = None
    current: str | None = None
    """One of :data:`CURRENT_KINDS`, or None: the configuration's current."""
    current_speed: tuple[float, float] | None = None
    current_direction: tuple[float, float] | None = None
    camera_position_noise: tuple[float, float] | None = None
    camera_heading_noise: tuple[float, float] | None = None
    gyro_noise: tuple[float, float] | None = None
    dropout: tuple[float, float] | None = None
    latency: tuple[float, float] | None = None
    start_x: tuple[float, float] | None = None
    start_y: tuple[float, float] | None = None
    start_heading: tuple[float, float] | None = None
    depth_noise: tuple[float, float] | None = None
    depth_bias: tuple[float, float] | None = None
    accel_noise: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.current is not None and self.current not in CURRENT_KINDS:
            raise ValueError(f"randomise.current: expected one of {', '.join(CURRENT_KINDS)} "
                             f"or None, got {self.current!r}")
        for name in FIELDS:
            object.__setattr__(self, name, _range(name, getattr(self, name)))

    @property
    def senses(self) -> bool:
        """Whether any sensor field is set."""
        return any(getattr(self, name) is not None for name in SENSOR_FIELDS)

    def check(self, config: Config, observe: str) -> None:
        """Refuse, in one line naming the field, a randomisation the environment cannot
        apply: a current speed or direction without a current that has them, sensor noise
        when the agent observes the truth, the pressure sensor or the accelerometer of a
        planar robot."""
        kind = self.current or config.current.kind
        for name in ("current_speed", "current_direction"):
            if getattr(self, name) is not None and kind not in CURRENT_KINDS:
                raise ValueError(f"randomise.{name}: the current {kind!r} has no speed and "
                                 f"direction; set randomise.current to one of "
                                 f"{', '.join(CURRENT_KINDS)}")
        if self.senses and observe != "sensors":
            name = next(n for n in SENSOR_FIELDS if getattr(self, n) is not None)
            raise ValueError(f"randomise.{name}: sensor noise needs observe='sensors', got "
                             f"observe={observe!r}")
        for name in VERTICAL_FIELDS:
            if getattr(self, name) is not None and config.body3d.dynamics != "six-dof":
                raise ValueError(f"randomise.{name}: a sensor of the six-DOF robot, but the "
                                 f"task runs body3d.dynamics = {config.body3d.dynamics!r}")

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """The episode's values by field name, the set fields in the order of
        :data:`FIELDS`, each uniform in its range."""
        drawn: dict[str, float] = {}
        for name in FIELDS:
            bounds = getattr(self, name)
            if bounds is not None:
                low, high = bounds
                drawn[name] = low if low == high else float(rng.uniform(low, high))
        return drawn

    def config(self, base: Config, drawn: dict[str, float]) -> Config:
        """``base`` with the drawn coefficient factors and current applied (``base`` itself
        when they change nothing)."""
        overrides: dict[str, Any] = {}
        for name, key in COEFFICIENTS.items():
            if name in drawn:
                section, field = key.split(".")
                overrides[key] = drawn[name] * getattr(getattr(base, section), field)
        if self.current is not None:
            overrides["current.kind"] = self.current
        for name, field in (("current_speed", "speed"), ("current_direction", "direction")):
            if name in drawn:
                overrides[f"current.{field}"] = drawn[name]
        return base.with_overrides(overrides) if overrides else base

    def navigation(self, base: NavigationSpec, drawn: dict[str, float]) -> NavigationSpec:
        """``base`` with the drawn sensor noise, dropout, latency and pressure bias (the
        gyro's noise density = gyro_noise / sqrt(rate), rad/s/sqrt(Hz), the accelerometer's
        accel_noise / sqrt(rate), m/s^2/sqrt(Hz))."""
        camera = {field: drawn[name] for name, field in (
            ("camera_position_noise", "position_noise"),
            ("camera_heading_noise", "heading_noise"), ("dropout", "dropout"),
            ("latency", "latency")) if name in drawn}
        spec = base
        if camera:
            spec = dataclasses.replace(spec, camera=dataclasses.replace(spec.camera, **camera))
        if "gyro_noise" in drawn:
            gyro = dataclasses.replace(spec.gyro, noise_density=drawn["gyro_noise"]
                                       / math.sqrt(spec.gyro.rate))
            spec = dataclasses.replace(spec, gyro=gyro)
        pressure = {field: drawn[name] for name, field in (
            ("depth_noise", "noise"), ("depth_bias", "bias")) if name in drawn}
        if pressure:
            spec = dataclasses.replace(spec, pressure=dataclasses.replace(spec.pressure,
                                                                          **pressure))
        if "accel_noise" in drawn:
            imu = dataclasses.replace(spec.imu, accel_noise_density=drawn["accel_noise"]
                                      / math.sqrt(spec.imu.rate))
            spec = dataclasses.replace(spec, imu=imu)
        return spec

    def pose(self, pose: tuple[float, float, float], drawn: dict[str, float]
             ) -> tuple[float, float, float]:
        """The start pose (x m, y m, heading rad) with the drawn offsets added."""
        x, y, psi = pose
        return (x + drawn.get("start_x", 0.0), y + drawn.get("start_y", 0.0),
                psi + drawn.get("start_heading", 0.0))
