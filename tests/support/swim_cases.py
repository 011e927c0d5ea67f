"""An analytic swim experiment for the swim problem's tests (no simulator): the robot on a
circle of radius :data:`RADIUS` at yaw rate :data:`YAW_RATE` filmed at 30 Hz for 10 s, a hinge
angle given in closed form recorded at 100 Hz, and a "simulation" of the same at 200 Hz."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from foldfin.identification.evaluate import SimData
from foldfin.identification.record_format import write_record
from foldfin.identification.record_load import load_records
from foldfin.identification.swim import Experiment, group_experiments

RADIUS, YAW_RATE, FREQUENCY = 0.5, 0.4, 1.0  # m, rad/s, Hz
CONDITIONS = {"fin": "A", "mode": "turn-left", "frequency_hz": FREQUENCY}

Hinge = Callable[[np.ndarray], np.ndarray]
"""A hinge angle theta_R(t), rad, of the time, s."""


def track(t: np.ndarray, radius: float = RADIUS) -> tuple[np.ndarray, np.ndarray]:
    """The circle's x and y, m, at the times ``t``, s."""
    return radius * np.cos(YAW_RATE * t), radius * np.sin(YAW_RATE * t)


def experiment(root: Path, hinge: Hinge) -> Experiment:
    """The camera (30 Hz, 10 s) and encoder (100 Hz) records of the circle and ``hinge``,
    written under ``root`` and loaded back as one experiment."""
    t_cam = np.arange(300) / 30.0
    x, y = track(t_cam)
    common = {"experiment": "run", "conditions": CONDITIONS}
    write_record(root, "run_camera", "camera", {"t": t_cam, "X": x, "Y": y},
                 {**common, "sample_rate_hz": 30.0, "columns": {"t": "s", "X": "m", "Y": "m"},
                  "time": {"column": "t", "unit": "s", "align": "none"}})
    t_enc = np.arange(1000) / 100.0
    write_record(root, "run_encoder", "encoder", {"t": t_enc, "theta_R": hinge(t_enc)},
                 {**common, "sample_rate_hz": 100.0, "columns": {"t": "s", "theta_R": "rad"},
                  "time": {"column": "t", "unit": "s", "align": "none"}})
    (exp,) = group_experiments(load_records(root))
    return exp


def simulation(hinge: Hinge, radius: float = RADIUS) -> SimData:
    """A successful simulation at 200 Hz of the circle of ``radius`` and ``hinge``."""
    t = np.arange(2101) / 200.0
    x, y = track(t, radius)
    return SimData(True, "", t, {"X": x, "Y": y, "theta_R": hinge(t)})
