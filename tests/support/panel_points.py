"""The normal velocity of the points of a planar robot's bending panels, in numpy, sharing no
code with foldfin's compiled chain: positions from the geometry of docs/model.md ("Flexible
panels"), their derivatives by complex steps, and the chordwise added mass of each strip from
them (its piecewise-linear normal velocity projected on the Chebyshev modes by closed-form arc
integrals, T = 1/2 sum_{m >= 3} rho pi (d/2)^2 w_m^2 / m).

The generalised velocity is the flexible engine's: (v_x, v_y, omega_z, theta_L', gamma_L1',
gamma_L2', theta_R', gamma_R1', gamma_R2') followed by each panel's bending rates (L1, L2,
R1, R2). Lengths in m, velocities in m/s, accelerations in m/s^2.
"""

from __future__ import annotations

import numpy as np

N_NU = 9
N_STATE = 20


class PanelGeometry:
    """The points of one robot's panels: the shafts at (a1, +-b1, 0) (m) in the body frame,
    hinge bar height ``bar`` and span offset ``root`` (m), segment ``edges`` (m)."""

    def __init__(self, a1, b1, bar, root, edges):
        self.a1, self.b1, self.bar, self.root = a1, b1, bar, root
        self.edges = np.asarray(edges, dtype=float)
        self.nb = self.edges.size - 2

    def position(self, fin, k, q, segment, radius, chord):
        """Body-frame position and the normal of ``segment`` of panel ``k`` of ``fin`` at the
        fin coordinates ``q`` = (theta, gamma, beta_1 ..) (complex allowed)."""
        th, angles = q[0], np.cumsum(q[1:])
        u = -np.array([np.cos(th), np.sin(th), 0.0 * th])
        hinge = np.array([np.sin(th), -np.cos(th), 0.0 * th])
        ez = np.array([0.0, 0.0, 1.0])
        sign = 1.0 if k == 0 else -1.0

        def chord_dir(phi):
            return sign * (-np.sin(phi) * hinge + np.cos(phi) * ez)

        d = radius * u + sign * 0.5 * self.bar * ez
        for m in range(segment):
            d = d + (self.edges[m + 1] - self.edges[m]) * chord_dir(angles[m])
        d = d + chord * chord_dir(angles[segment])
        shaft = np.array([self.a1, self.b1 if fin == 0 else -self.b1, 0.0])
        return shaft + d, np.cross(u, chord_dir(angles[segment]))

    def columns(self, fin, k):
        """The columns of nu that the fin coordinates (theta, gamma, beta ..) move."""
        panel = 2 * fin + k
        return [3 + 3 * fin, 4 + 3 * fin + k] + [N_NU + panel * self.nb + i
                                                 for i in range(self.nb)]

    def coordinates(self, y, fin, k):
        panel = 2 * fin + k
        angles = y[N_STATE + panel * self.nb:N_STATE + (panel + 1) * self.nb]
        return np.concatenate([[y[3 + 3 * fin], y[4 + 3 * fin + k]], angles])

    def rates(self, y, fin, k):
        panel = 2 * fin + k
        first = N_STATE + 4 * self.nb + panel * self.nb
        return np.concatenate([[y[12 + 3 * fin], y[13 + 3 * fin + k]],
                               y[first:first + self.nb]])

    def normal_velocity(self, y, fin, k, segment, radius, chord, step=1e-5):
        """(g, h): the partials of the point's normal velocity in nu, and the velocity-product
        part of its normal acceleration (``step``: the central difference of the second
        derivative, relative error ~step^2)."""
        q, qd = self.coordinates(y, fin, k), self.rates(y, fin, k)
        x, normal = self.position(fin, k, q, segment, radius, chord)
        x, normal = x.real, normal.real
        size = N_NU + 4 * self.nb
        g = np.zeros(size)
        g[0], g[1], g[2] = normal[0], normal[1], normal[0] * -x[1] + normal[1] * x[0]

        def jacobian(qq):
            out = np.zeros((3, q.size))
            for c in range(q.size):
                e = np.zeros(q.size, dtype=complex)
                e[c] = 1e-30j
                out[:, c] = self.position(fin, k, qq + e, segment, radius, chord)[0].imag / 1e-30
            return out

        J = jacobian(q.astype(complex))
        for c, col in enumerate(self.columns(fin, k)):
            g[col] = normal @ J[:, c]
        xdot = J @ qd
        xddot = (jacobian((q + step * qd).astype(complex)) @ qd
                 - jacobian((q - step * qd).astype(complex)) @ qd) / (2 * step)
        w = y[11]
        vb = np.array([y[9], y[10], 0.0])
        ez = np.array([0.0, 0.0, 1.0])
        acc = (w * np.cross(ez, vb) + 2 * w * np.cross(ez, xdot)
               + w * w * np.cross(ez, np.cross(ez, x)) + xddot)
        return g, float(normal @ acc)


def arc_moments(m, t0, t1):
    """(int sin(m t) sin t dt, int cos t sin(m t) sin t dt) over [t0, t1], in closed form
    (m >= 3)."""
    def first(t):
        return 0.5 * (np.sin((m - 1) * t) / (m - 1) - np.sin((m + 1) * t) / (m + 1))

    def second(t):
        return 0.25 * (np.sin((m - 2) * t) / (m - 2) - np.sin((m + 2) * t) / (m + 2))

    return first(t1) - first(t0), second(t1) - second(t0)


def chordwise_added_mass(geometry, strips, chord_of, y, rho, modes):
    """(M_a, f_a): the added mass in nu of the Chebyshev modes m = 3 .. ``modes`` of each
    strip's piecewise-linear normal velocity, and its velocity-product force, summed over
    every strip of every panel. ``strips``: rows (station, segment, l, dl, portion) of one
    panel; ``chord_of(l)`` the chord d(l) (m). Each portion's value and slope come from its
    two ends' normal velocities (a rigid segment's is linear along its chord)."""
    size = N_NU + 4 * geometry.nb
    M, f = np.zeros((size, size)), np.zeros(size)
    m = np.arange(3, modes + 1)
    for fin in range(2):
        for k in range(2):
            for station in np.unique(strips[:, 0]):
                rows = strips[strips[:, 0] == station]
                ell, dl = rows[0, 2], rows[0, 3]
                d = chord_of(ell)
                a = d / 2
                wm, hm = np.zeros((m.size, size)), np.zeros(m.size)
                for r in rows:
                    lo = geometry.edges[int(r[1])]
                    g0, h0 = geometry.normal_velocity(y, fin, k, int(r[1]), geometry.root + ell,
                                                      0.0)
                    g1, h1 = geometry.normal_velocity(y, fin, k, int(r[1]), geometry.root + ell,
                                                      r[4])
                    # w = g0 + (g1 - g0) (x - lo) / p on the portion, x = a (1 + cos t)
                    s0 = lo / a - 1
                    slope = a / r[4]
                    t_hi = np.arccos(np.clip(s0, -1, 1))
                    t_lo = np.arccos(np.clip((lo + r[4]) / a - 1, -1, 1))
                    one, cos = arc_moments(m, t_lo, t_hi)
                    # w_m = (2/pi) int w U_{m-1} sqrt(1 - s^2) ds, w = g0 + slope (s - s0) (g1 - g0)
                    level, tilt = 2 / np.pi * one, 2 / np.pi * slope * (cos - s0 * one)
                    wm += np.outer(level, g0) + np.outer(tilt, g1 - g0)
                    hm += level * h0 + tilt * (h1 - h0)
                weight = rho * np.pi * a**2 * dl / m
                M += np.einsum("m,mi,mj->ij", weight, wm, wm)
                f -= np.einsum("m,mi,m->i", weight, wm, hm)
    return M, f
