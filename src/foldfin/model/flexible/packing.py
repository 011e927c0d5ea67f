"""The flexible robot's vectors: its parameter block after ``P``, and its state.

The parameter vector of a run with bending panels is the planar ``P``
(:func:`foldfin.model.packing.pack`, length ``N_P``) followed by the block below (fixed
offsets ``F_*``, sized for :data:`~foldfin.config.params.MAX_SEGMENTS`, so numba folds them):

* ``F_N``: the segments per panel n; ``F_N_STRIPS``: rows of the strip table used;
* ``F_EDGES`` (n + 1): chord stations x_0 .. x_n of the segments' edges, m;
* per segment ``F_MASS`` (kg), ``F_SPAN_C`` (the centroid's span coordinate l, m),
  ``F_CHORD_C`` (the centroid's chord coordinate from the segment's inner edge, m),
  ``F_INERTIA`` (4 each: about span, chord, normal, span-chord product; kg m^2),
  ``F_WEIGHT`` (the segment's weight less its buoyancy, N);
* per bending joint (at x_1 .. x_{n-1}) ``F_K`` (N m/rad); ``F_B`` the (n-1) x (n-1) matrix of
  the loss factor's dampers on the bending rates, row by row (N m s/rad);
* ``F_HINGE_I``: the hinge bar's centroidal inertias (about span, z, normal; kg m^2);
* ``F_STRIPS``: the Morison strips of one panel, rows of (span station, segment, l (m),
  dl (m), chord portion (m)), :func:`foldfin.model.flexible.segments.strip_rows`;
* ``F_MODE_COUNT`` (per span station): the rows of its strip's chordwise added mass (0 under
  ``panel.added_mass = "strip"``); ``F_MODES``: per station ``MAX_MODE_ROWS`` rows of
  ``2 MAX_SEGMENTS``, row r the factor S_r of :func:`foldfin.model.flexible.segments.chord_modes`
  (dimensionless): its first MAX_SEGMENTS entries act on the points' normal velocities, the
  next on their half-chord times slope;
* ``F_KEEP``: the bending modes each panel keeps (``panel.modes``; 0 every one);
  ``F_PHI``: their shapes, the mass-normalised clamped modes of the straight panel in air
  (:func:`foldfin.model.flexible.segments.panel_modes`, rad per unit modal coordinate),
  ``(MAX_SEGMENTS - 1)`` x ``(MAX_SEGMENTS - 1)`` row by row, row a the joint, column i the
  mode (:mod:`foldfin.model.flexible.modes`).

The state is the planar state (``layout.STATE_TABLE``, every slot where it is) followed by
the bending angles ``beta_<K><k>_<j>`` (rad; joint j of panel k of fin K, panels in the
order L1, L2, R1, R2) and then their rates (rad/s); ``beta`` is the angle of segment j
relative to segment j - 1, so the root segment's angle is the planar ``gamma_Kk``. The
generalised velocity is the planar ``nu`` followed by the bending rates.
"""

from __future__ import annotations

import numpy as np

from foldfin.config.params import MAX_SEGMENTS, Config
from foldfin.model.flexible.segments import chord_modes, panel_modes, segments
from foldfin.model.inertia import part_inertias
from foldfin.model.layout import N_NU, N_STATE, STATE_TABLE, Slot
from foldfin.model.packing import MAX_GAUSS, N_P, pack

PANELS = ("L1", "L2", "R1", "R2")
"""The panels in the order of the bending slots: (fin, panel k) = (0, 1), (0, 2), (1, 1),
(1, 2)."""

MAX_STRIP_ROWS = MAX_SEGMENTS * MAX_GAUSS
"""Rows of the strip table: a row per segment at each span station."""

F_N = N_P
F_N_STRIPS = F_N + 1
F_EDGES = F_N_STRIPS + 1
F_MASS = F_EDGES + MAX_SEGMENTS + 1
F_SPAN_C = F_MASS + MAX_SEGMENTS
F_CHORD_C = F_SPAN_C + MAX_SEGMENTS
F_INERTIA = F_CHORD_C + MAX_SEGMENTS
F_WEIGHT = F_INERTIA + 4 * MAX_SEGMENTS
F_K = F_WEIGHT + MAX_SEGMENTS
F_B = F_K + MAX_SEGMENTS
F_HINGE_I = F_B + MAX_SEGMENTS * MAX_SEGMENTS
F_STRIPS = F_HINGE_I + 3
F_MODE_COUNT = F_STRIPS + 5 * MAX_STRIP_ROWS
F_MODES = F_MODE_COUNT + MAX_GAUSS
MAX_MODE_ROWS = 2 * MAX_SEGMENTS - 2
"""Rows of a strip's chordwise added mass: the rank of its quadratic form in the 2 n point
values and slopes, less the two of a linear normal velocity."""
F_KEEP = F_MODES + MAX_GAUSS * MAX_MODE_ROWS * 2 * MAX_SEGMENTS
F_PHI = F_KEEP + 1
N_P_FLEX = F_PHI + (MAX_SEGMENTS - 1) ** 2


def pack_flexible(config: Config) -> np.ndarray:
    """The parameter vector (float64, ``N_P_FLEX``, SI units) of a run with bending panels:
    the planar ``P`` and the block of this module."""
    P = np.zeros(N_P_FLEX)
    P[:N_P] = pack(config)
    seg = segments(config)
    n = seg.n
    P[F_N] = n
    P[F_N_STRIPS] = seg.strips.shape[0]
    P[F_EDGES:F_EDGES + n + 1] = seg.edges
    P[F_MASS:F_MASS + n] = seg.mass
    P[F_SPAN_C:F_SPAN_C + n] = seg.centroid_span
    P[F_CHORD_C:F_CHORD_C + n] = seg.centroid_chord
    P[F_INERTIA:F_INERTIA + 4 * n] = seg.inertia.ravel()
    buoyant = 1.0 - config.fluid.density / config.panel.density
    P[F_WEIGHT:F_WEIGHT + n] = seg.mass * buoyant * config.fluid.gravity
    P[F_K:F_K + n - 1] = seg.stiffness
    P[F_B:F_B + (n - 1) ** 2] = seg.damping.ravel()
    P[F_HINGE_I:F_HINGE_I + 3] = part_inertias(config)["hinge"]
    P[F_STRIPS:F_STRIPS + seg.strips.size] = seg.strips.ravel()
    if config.panel.added_mass == "potential" and n > 1:
        for i, rows in enumerate(chord_modes(seg.strips, seg.edges)):
            P[F_MODE_COUNT + i] = rows.shape[0]
            points = rows.shape[1] // 2
            for r, row in enumerate(rows):
                base = F_MODES + (i * MAX_MODE_ROWS + r) * 2 * MAX_SEGMENTS
                P[base:base + points] = row[:points]
                P[base + MAX_SEGMENTS:base + MAX_SEGMENTS + points] = row[points:]
    keep = config.panel.modes if n > 1 else 0
    P[F_KEEP] = keep
    if keep > 0:
        phi = panel_modes(seg)[1]
        for a in range(n - 1):
            P[F_PHI + a * (MAX_SEGMENTS - 1):F_PHI + a * (MAX_SEGMENTS - 1) + n - 1] = phi[a]
    return P


def n_bending(config: Config) -> int:
    """Bending joints per panel, n - 1."""
    return config.panel.segments - 1


def bending_slots(config: Config) -> tuple[Slot, ...]:
    """The bending angles ``beta_<panel>_<j>`` (rad) and then their rates (rad/s): the slots
    a run with bending panels adds after its rigid robot's state."""
    nb = n_bending(config)
    angles = tuple(Slot(f"beta_{p}_{j}", "rad", f"bending angle of joint {j} of panel {p} "
                        "(segment j relative to segment j - 1)")
                   for p in PANELS for j in range(1, nb + 1))
    rates = tuple(Slot(f"{s.name}_dot", "rad/s", f"rate of {s.name}") for s in angles)
    return angles + rates


def flexible_state_table(config: Config) -> tuple[Slot, ...]:
    """The state table of a run with bending panels (SI units)."""
    return STATE_TABLE + bending_slots(config)


def n_state(config: Config) -> int:
    """Length of the state of a run with bending panels."""
    return N_STATE + 8 * n_bending(config)


def n_nu(config: Config) -> int:
    """Length of its generalised velocity."""
    return N_NU + 4 * n_bending(config)


__all__ = ["F_B", "F_CHORD_C", "F_EDGES", "F_HINGE_I", "F_INERTIA", "F_K", "F_KEEP", "F_MASS",
           "F_MODES", "F_MODE_COUNT", "F_N", "F_N_STRIPS", "F_PHI", "F_SPAN_C", "F_STRIPS",
           "F_WEIGHT", "MAX_MODE_ROWS", "MAX_STRIP_ROWS", "N_P_FLEX", "PANELS", "bending_slots",
           "flexible_state_table", "n_bending", "n_nu", "n_state", "pack_flexible"]
