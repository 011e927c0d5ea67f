"""Shared pieces of the video tests (tests/video): the synthetic run, the camera's rate and
the truth reader. The swim is not simulated: a :class:`Run` moves the robot along an analytic
arc (0.12 m/s on a 0.5 m radius, the speed and radius of the example tank's turns) with its
fins beating at 1 Hz, so the tests do not depend on the physics and stay short (2.3 s of
video, 70 frames).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from foldfin.config.presets import literal
from foldfin.views.animate import FinGeometry

FPS = 30.0
LEAD_S = 0.3
OCCLUDED = (40, 41)
"""Frames of the swim video where a hand hides the markers."""
CONDITIONS = {"fin": "A", "mode": "turn-left", "frequency_hz": 1.0}


class Run:
    """A stand-in for a Result: time and the pose channels along an arc."""

    def __init__(self, duration: float = 2.0, speed: float = 0.12, radius: float = 0.5) -> None:
        t = np.arange(0.0, duration + 1e-9, 0.005)
        ramp = np.minimum(t / 0.5, 1.0)  # it accelerates over half a second
        s = speed * (t * ramp - np.where(t < 0.5, 0.5 * t * ramp, 0.25))
        phi = s / radius
        self.time = t
        self.channels = {
            "X": radius * np.sin(phi), "Y": radius * (1 - np.cos(phi)), "psi": phi,
            "theta_L": 0.6 * np.sin(2 * math.pi * t), "theta_R": -0.6 * np.sin(2 * math.pi * t),
            "gamma_L1": 0.5 * np.sin(2 * math.pi * t), "gamma_L2": 0.5 * np.sin(2 * math.pi * t),
            "gamma_R1": -0.5 * np.sin(2 * math.pi * t),
            "gamma_R2": -0.5 * np.sin(2 * math.pi * t)}

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]


def geometry() -> FinGeometry:
    return FinGeometry.from_config(literal("T2"))


def read_truth(path: Path) -> dict[str, np.ndarray]:
    import pandas as pd

    frame = pd.read_csv(path)
    return {c: frame[c].to_numpy() for c in frame.columns}
