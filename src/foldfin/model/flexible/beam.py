"""The clamped bending panel in air, linearised: what a bench measures of a panel.

With the panel's root held (the hinge clamped and the rubber joint not moving) and no water,
small bending angles ``beta`` (rad, joints 1 .. n-1 of :mod:`foldfin.model.flexible.segments`)
obey ``M beta'' + B beta' + K beta = Q``. At the straight panel, the centroid of segment j
moves along the panel's normal by ``sum_{a <= j} beta_a r_ja`` with ``r_ja`` its chord
distance from joint a, and turns by ``sum_{a <= j} beta_a``, so

    M_ab = sum_{j >= max(a, b)} (m_j r_ja r_jb + I_j),    K = diag(k),

``I_j`` the segment's centroidal inertia about the span axis, and B the loss factor's modal
dampers (:func:`foldfin.model.flexible.segments.modal_damping`). M is exactly the bending block
of the flexible engine's mass matrix at rest without fluid (tested). A uniform pressure ``q``
(Pa) on one face gives ``Q_a = q sum_strips p dl (x_j + p / 2 - x_a)`` over the strips of
segments j >= a (each strip's chord portion ``p`` at its centre).

Every quantity is SI; frequencies are in rad/s unless a name says Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foldfin.config.params import Config
from foldfin.model.flexible.segments import Segments, bending_mass, clamped_modes, segments


@dataclass(frozen=True)
class ClampedPanel:
    """The linearised clamped panel: ``mass``, ``stiffness``, ``damping`` ((n-1) x (n-1), kg
    m^2, N m/rad, N m s/rad) in the bending angles, the joints' chord stations ``stations``
    (m) and the segments' edges ``edges`` (m)."""

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    stations: np.ndarray
    edges: np.ndarray

    def modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Undamped natural frequencies (rad/s, ascending) and mass-normalised mode shapes
        (columns)."""
        return clamped_modes(self.mass, np.diag(self.stiffness))

    def tip_deflection(self, beta: np.ndarray) -> np.ndarray:
        """The tip's normal deflection (m) at small bending angles ``beta`` (rad; the last axis
        the joints): ``sum_a beta_a (D - x_a)``."""
        return np.asarray(beta) @ (self.edges[-1] - self.stations)

    def point_deflection(self, beta: np.ndarray, chord: float) -> np.ndarray:
        """The normal deflection (m) of the point at chord station ``chord`` (m)."""
        return np.asarray(beta) @ np.maximum(chord - self.stations, 0.0)


def clamped_panel(seg: Segments) -> ClampedPanel:
    """The :class:`ClampedPanel` of the segments ``seg`` (at least 2)."""
    if seg.n < 2:
        raise ValueError("panel.segments: a clamped rigid panel has no bending (needs >= 2), "
                         f"got {seg.n}")
    return ClampedPanel(mass=bending_mass(seg.edges, seg.mass, seg.centroid_chord,
                                          seg.inertia),
                        stiffness=np.diag(seg.stiffness), damping=seg.damping,
                        stations=seg.edges[1:-1], edges=seg.edges)


def first_frequency(config: Config) -> float:
    """omega_1: the first bending frequency of the clamped panel in air, rad/s (inf for a
    rigid panel)."""
    if config.panel.segments < 2:
        return math.inf
    return float(clamped_panel(segments(config)).modes()[0][0])


def pressure_load(seg: Segments, pressure: float) -> np.ndarray:
    """The generalised forces (N m) on the bending angles of a uniform ``pressure`` (Pa) on the
    face of the panel of segments ``seg``, at the straight panel."""
    x = seg.edges[1:-1]
    load = np.zeros(seg.n - 1)
    for _, j, _, dl, p in seg.strips:
        j = int(j)
        centre = seg.edges[j] + p / 2
        load[:j] += pressure * p * dl * (centre - x[:j])
    return load


def static_tip_deflection(seg: Segments, pressure: float) -> float:
    """The tip deflection (m) of the clamped panel of segments ``seg`` under a uniform
    ``pressure`` (Pa), linear theory: ``(D - x) . K^-1 Q``."""
    panel = clamped_panel(seg)
    beta = np.linalg.solve(panel.stiffness, pressure_load(seg, pressure))
    return float(panel.tip_deflection(beta))


def free_decay(seg: Segments, t: np.ndarray, tip: float) -> np.ndarray:
    """Bending angles (rad, rows the times ``t`` in s) of the clamped panel of segments ``seg``
    released at rest from its static shape under a uniform pressure scaled to a tip
    deflection ``tip`` (m) (modal superposition: the loss factor's dampers are modal, every
    mode rings at the damping ratio eta / 2)."""
    panel = clamped_panel(seg)
    shape = np.linalg.solve(panel.stiffness, pressure_load(seg, 1.0))
    beta0 = shape * (tip / panel.tip_deflection(shape))
    omega, vec = panel.modes()
    q0 = vec.T @ panel.mass @ beta0  # modal coordinates (mass-normalised modes)
    zeta = np.array([v @ panel.damping @ v for v in vec.T]) / (2 * omega)
    t = np.asarray(t, dtype=float)[:, None]
    # each mode released at rest: q = q0 (l2 e^(l1 t) - l1 e^(l2 t)) / (l2 - l1), with
    # l = omega (-zeta +- sqrt(zeta^2 - 1)): ringing (complex roots) below zeta = 1, creeping
    # (real roots) above it, a loss factor above 2
    root = np.sqrt((zeta**2 - 1).astype(complex))
    critical = np.abs(root) < 1e-9
    root = np.where(critical, 1e-9, root)
    l1, l2 = omega * (-zeta + root), omega * (-zeta - root)
    q = (q0 * (l2 * np.exp(l1 * t) - l1 * np.exp(l2 * t)) / (l2 - l1)).real
    return q @ vec.T


__all__ = ["ClampedPanel", "clamped_panel", "first_frequency", "free_decay", "pressure_load",
           "static_tip_deflection"]
