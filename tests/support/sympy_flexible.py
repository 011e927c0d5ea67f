"""Test helper: a symbolic Lagrangian of the planar robot's fins with bending panels.

An independent derivation of what :mod:`foldfin.model.flexible.engine` computes with vector
(Kane) formulas: here each part's position and rotation are written with the rotation matrices
of A4 (:func:`foldfin.model.derivation.rotations`), its kinetic energy is formed from them, and
the equations of motion follow by differentiation, as
:func:`foldfin.model.derivation.equations_of_motion` does for the rigid tree (same
conventions), for any number n of segments per panel.

* Coordinates: the planar ``q_f`` (theta_L, gamma_L1, gamma_L2, theta_R, gamma_R1, gamma_R2),
  then the bending angles ``beta_<panel>_<j>`` (panels L1, L2, R1, R2, joints j = 1 .. n-1);
  speeds ``nu``: (v_x, v_y, omega_z), the planar rates, the bending rates (the engine's order).
* The hinge base is the rigid model's (A4-A7, its inertia tensor of
  :func:`foldfin.model.packing.gen_params` in its own frame). Segment j of panel k spans the
  chord band [x_j, x_{j+1}] (:mod:`foldfin.model.flexible.segments`); its absolute fold angle
  is ``Phi_j = gamma_k + beta_1 + ... + beta_j`` and its centroid, at span radius ``L_0 + l_j``
  and chord ``c_j`` from its inner edge, is

      shaft + R_bh (offset_k + sum_{m<j} R_hk(Phi_m) [0, h_m] + R_hk(Phi_j) [L_0 + l_j, c_j])

  with ``h_m`` the segment widths and ``[radius, chord]`` the local point of A6
  (:func:`foldfin.model.derivation.local_point`). Its rotation is ``R_bh R_hk(Phi_j)``, its
  angular velocity ``(omega_z + theta') e_z + Phi_j' R_bh (span axis)`` and its centroidal
  inertia (about span, chord, normal, span-chord product) sits on the local axes along which
  A6's span and chord coordinates run.
* ``T = sum m |v|^2 / 2 + w^T I w / 2`` over the parts, ``v = v_b + omega_z e_z x r + dr/dt``;
  ``M`` is its Hessian in ``nu``; the velocity-product vector ``c`` has the Kirchhoff body rows
  and the Lagrange fin rows of the rigid derivation.
* Generalised forces ``Q = -dV/dq - dR/dq'``: V the bending springs ``k_j beta_j^2 / 2`` and
  each segment's weight less its buoyancy ``w_j z_j`` (z_j its centroid's height), R the
  bending dampers ``b_j beta_j'^2 / 2``.

To keep sympy fast, every parameter is an exact rational (the float64 value of the
configuration's number) before anything is differentiated, and each part is written as a
polynomial over the rationals in its speeds and in the cosines and sines of its angles
(``sympy.ring``): the derivatives are exact polynomial arithmetic, d/dq acting on ``cos a``,
``sin a`` of every angle ``a`` that contains q by the chain rule. The equations are linear in
T, so they are derived part by part, each in the coordinates and speeds it moves with, and
added up. Only the final evaluation at a state is floating point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from foldfin.config.params import Config
from foldfin.model import derivation
from foldfin.model.flexible.segments import segments
from foldfin.model.layout import GEN_PARAM_NAMES, N_NU
from foldfin.model.packing import gen_params

SIDES = ("L", "R")
PANELS = (("L", 1), ("L", 2), ("R", 1), ("R", 2))
"""The panels in the order of the bending coordinates."""


def coordinate_index(n: int, side: str, k: int, j: int) -> int:
    """Index in ``q`` of the fold coordinate of joint ``j`` of panel ``k`` (1 upper, 2 lower)
    of fin ``side``: gamma for j = 0, beta_j for j = 1 .. n-1."""
    if j == 0:
        return (0 if side == "L" else 3) + k
    return 6 + PANELS.index((side, k)) * (n - 1) + j - 1


@dataclass(frozen=True)
class Table:
    """Polynomials evaluated at once: term ``t`` is ``coeffs[t] * prod(x ** exps[t])`` and adds
    to the output entry ``target[t]``."""

    exps: np.ndarray
    coeffs: np.ndarray
    target: np.ndarray


@dataclass(frozen=True)
class Part:
    """One rigid part's share of ``M``, ``c`` and ``Q``: local speed i is ``nu[rows[i]]``;
    local angle a is the sum of ``q`` over ``angles[a]``; ``table`` maps the polynomials in
    (speeds, cos a_0, sin a_0, cos a_1, ...) to the entries of (M.ravel(), c, Q)."""

    rows: tuple[int, ...]
    angles: tuple[tuple[int, ...], ...]
    table: Table


class _Ring:
    """The polynomial ring of one part: its speeds and the cosine and sine of each angle."""

    def __init__(self, n_speeds: int, angles: tuple[tuple[int, ...], ...]):
        self.speed_syms = sp.symbols(f"u0:{n_speeds}")
        self.trig_syms = [(sp.Symbol(f"c{a}"), sp.Symbol(f"s{a}")) for a in range(len(angles))]
        flat = [*self.speed_syms, *(x for pair in self.trig_syms for x in pair)]
        self.ring, *gens = sp.ring(flat, sp.QQ)
        self.zero = self.ring.zero
        self.speeds = gens[:n_speeds]
        self.trig = [(gens[n_speeds + 2 * a], gens[n_speeds + 2 * a + 1])
                     for a in range(len(angles))]
        self.angles = angles

    def convert(self, expr, angle_syms):
        """The ring element of a sympy polynomial in cos and sin of ``angle_syms``."""
        subs = {}
        for sym, (c, s) in zip(angle_syms, self.trig_syms):
            subs[sp.cos(sym)] = c
            subs[sp.sin(sym)] = s
        return self.ring.from_expr(sp.expand(sp.sympify(expr).xreplace(subs)))

    def d(self, poly, coordinate: int):
        """d poly / d q_coordinate: the chain rule through every angle containing it."""
        out = self.zero
        for a, members in enumerate(self.angles):
            if coordinate in members:
                c, s = self.trig[a]
                out += -s * poly.diff(c) + c * poly.diff(s)
        return out


def _exact(value) -> sp.Rational:
    """The float64 ``value`` as the rational number it is."""
    return sp.Rational(float(value))


def _segment_inertia(side: str, k: int, values) -> sp.Matrix:
    """The centroidal tensor of a segment of panel ``k`` in its own (A6) frame from its
    (about span, about chord, about normal, span-chord product), kg m^2."""
    radius, chord = sp.symbols("radius chord")
    point = derivation.local_point(side, k, radius, chord)
    span_axis = list(point.diff(radius)).index(1)
    chord_axis = list(point.diff(chord)).index(1)
    normal_axis = 3 - span_axis - chord_axis
    i_s, i_c, i_n, i_sc = (_exact(v) for v in values)
    tensor = sp.zeros(3, 3)
    tensor[span_axis, span_axis] = i_s
    tensor[chord_axis, chord_axis] = i_c
    tensor[normal_axis, normal_axis] = i_n
    tensor[span_axis, chord_axis] = tensor[chord_axis, span_axis] = i_sc
    return tensor


def _part(size: int, coords: list[int], angles: tuple[tuple[int, ...], ...], angle_syms,
          r, rot, span, spin: list[int], mass, tensor, weight) -> Part:
    """Derive one part. ``coords``: the indices in ``q`` of the coordinates it moves with
    (theta first); ``angles``/``angle_syms``: its angles as sums of coordinates and the sympy
    symbols ``r`` (centroid, body frame), ``rot`` (body-to-part rotation) and ``span`` (the
    hinge's span axis, body frame) use for them; ``spin``: the coordinates whose rates add up
    to its fold rate about the span axis; ``mass`` (kg), ``tensor`` (centroidal, own frame,
    kg m^2) and ``weight`` less buoyancy (N)."""
    rows = (0, 1, 2, *(3 + c for c in coords))
    ring = _Ring(len(rows), angles)
    vx, vy, wz = ring.speeds[:3]
    rate = dict(zip(coords, ring.speeds[3:]))
    r = [ring.convert(x, angle_syms) for x in r]
    rot = [[ring.convert(rot[i, j], angle_syms) for j in range(3)] for i in range(3)]
    rdot = [sum((ring.d(x, c) * rate[c] for c in coords), ring.zero) for x in r]
    v = [vx - wz * r[1] + rdot[0], vy + wz * r[0] + rdot[1], rdot[2]]
    # body frame: (omega_z + theta') e_z + Phi' u
    fold = sum((rate[c] for c in spin), ring.zero)
    span = [ring.convert(x, angle_syms) for x in span]
    omega = [fold * span[0], fold * span[1], wz + rate[coords[0]] + fold * span[2]]
    w_local = [sum((rot[i][a] * omega[i] for i in range(3)), ring.zero) for a in range(3)]
    kinetic = (_exact(mass) * sum((x * x for x in v), ring.zero)
               + sum((w_local[a] * tensor[a, b] * w_local[b] for a in range(3) for b in range(3)),
                     ring.zero)) / 2
    speeds = ring.speeds
    momenta = [kinetic.diff(u) for u in speeds]
    polys = {}
    for i, row in enumerate(rows):
        for j, col in enumerate(rows):
            polys[row * size + col] = momenta[i].diff(speeds[j])
    # time derivative of the momenta at nu' = 0: they depend on q and nu only
    pdot = [sum((ring.d(p, c) * rate[c] for c in coords), ring.zero) for p in momenta]
    px, py = momenta[0], momenta[1]
    base = size * size
    polys[base + 0] = pdot[0] - wz * py
    polys[base + 1] = pdot[1] + wz * px
    polys[base + 2] = pdot[2] + vx * py - vy * px
    for i, c in enumerate(coords):
        polys[base + 3 + c] = pdot[3 + i] - ring.d(kinetic, c)
        # weight less buoyancy along -e_z: V = w z
        polys[base + size + 3 + c] = -_exact(weight) * ring.d(r[2], c)
    exps, coeffs, target = [], [], []
    for entry, poly in polys.items():
        for monom, coeff in poly.terms():
            exps.append(monom)
            coeffs.append(float(coeff))
            target.append(entry)
    table = Table(np.array(exps, dtype=np.int64).reshape(-1, len(ring.ring.gens)),
                  np.array(coeffs), np.array(target, dtype=np.int64))
    return Part(rows, angles, table)


@dataclass(frozen=True)
class FlexibleTree:
    """The symbolic fins of ``n`` segments per panel, ready to evaluate; SI units."""

    n: int
    parts: tuple[Part, ...]
    stiffness: np.ndarray
    damping: np.ndarray

    @property
    def size(self) -> int:
        """Length of nu."""
        return N_NU + 4 * (self.n - 1)

    def evaluate(self, q: np.ndarray, nu: np.ndarray) -> tuple[np.ndarray, ...]:
        """(M, c, Q) of ``M nu' + c = Q`` at the coordinates ``q`` (rad) and speeds ``nu``
        (SI), and (|M|, |c|, |Q|): for each entry the sum of the magnitudes of its terms, the
        scale of its round-off in any order of evaluation."""
        size = self.size
        total = np.zeros(size * size + 2 * size)
        scale = np.zeros_like(total)
        for part in self.parts:
            x = [nu[r] for r in part.rows]
            for members in part.angles:
                a = sum(q[m] for m in members)
                x += [np.cos(a), np.sin(a)]
            t = part.table
            values = t.coeffs * np.prod(np.asarray(x) ** t.exps, axis=1)
            total += np.bincount(t.target, weights=values, minlength=total.size)
            scale += np.bincount(t.target, weights=np.abs(values), minlength=total.size)
        # the bending springs and dampers: -dV/dbeta and -dR/dbeta'
        spring = np.tile(self.stiffness, 4) * np.asarray(q[6:])
        rates = np.asarray(nu[N_NU:]).reshape(4, -1)  # panel by panel
        damper = (rates @ self.damping.T).ravel()  # the dampers' matrix, the same on every panel
        bending = size * size + size + N_NU
        total[bending:] -= spring + damper
        scale[bending:] += np.abs(spring) + np.abs(damper)

        def split(v):
            return (v[:size * size].reshape(size, size), v[size * size:size * size + size],
                    v[size * size + size:])

        return split(total), split(scale)


def flexible_tree(config: Config) -> FlexibleTree:
    """Derive the fins of ``config`` (``panel.segments`` segments per panel)."""
    par = {name: _exact(v) for name, v in zip(GEN_PARAM_NAMES, gen_params(config))}
    seg = segments(config)
    n = seg.n
    size = N_NU + 4 * (n - 1)
    widths = np.diff(seg.edges)
    buoyant = 1.0 - config.fluid.density / config.panel.density
    weight = seg.mass * buoyant * config.fluid.gravity
    theta = sp.Symbol("theta")
    phis = sp.symbols(f"phi0:{n}")
    parts = []
    for side in SIDES:
        i_theta = 0 if side == "L" else 3
        r = derivation.part_position(side, 0, theta, 0, par["cH"], 0, par)
        r_bh = derivation.part_rotation(side, 0, theta, 0)
        name = "HL" if side == "L" else "HR"
        span = r_bh * derivation.span_axis(side)
        parts.append(_part(size, [i_theta], ((i_theta,),), [theta], r, r_bh, span, [],
                           par["mH"], derivation.inertia_matrix(par, name), 0.0))
        sy = par["b1"] if side == "L" else -par["b1"]
        shaft = sp.Matrix([par["a1"], sy, 0])
        for k in (1, 2):
            offset = sp.Matrix([0, 0, par["bH"] / 2 if k == 1 else -par["bH"] / 2])
            inner = offset  # the segment's inner edge, hinge frame
            for j in range(n):
                r_hk = derivation.rotations(side, theta, phis[j], phis[j])[k]
                centre = derivation.local_point(side, k, par["L0"] + _exact(seg.centroid_span[j]),
                                                _exact(seg.centroid_chord[j]))
                r = shaft + r_bh * (inner + r_hk * centre)
                fold = [coordinate_index(n, side, k, m) for m in range(j + 1)]
                angles = ((i_theta,), *(tuple(fold[:m + 1]) for m in range(j + 1)))
                parts.append(_part(size, [i_theta, *fold], angles, [theta, *phis[:j + 1]], r,
                                   r_bh * r_hk, span, fold, seg.mass[j],
                                   _segment_inertia(side, k, seg.inertia[j]), weight[j]))
                inner = inner + r_hk * derivation.local_point(side, k, 0, _exact(widths[j]))
    return FlexibleTree(n, tuple(parts), seg.stiffness.copy(), seg.damping.copy())
