"""The integrator tests' right-hand sides: every test problem is one function, :func:`zoo`,
chosen by ``P[0]``, with one break function, :func:`record_break`, so that one compiled
specialisation of the driver serves every problem (numba specialises it per right-hand side)
and a cached caller defined elsewhere (the caching test's model) can share them."""

from __future__ import annotations

import numpy as np
from numba import njit

OSC, RICCATI, VDP, NAN_AFTER, BLOWUP, PIECEWISE = 0.0, 1.0, 2.0, 3.0, 4.0, 5.0


@njit(cache=True)
def zoo(t, y, P, D, W, out):
    if W.size:      # scratch memory: count the calls
        W[0] += 1.0
    k = int(P[0])
    if k == 0:      # harmonic oscillator, angular frequency P[1]: y0 = cos(w t)
        out[0] = y[1]
        out[1] = -P[1] * P[1] * y[0]
    elif k == 1:    # y' = -2 t y^2, y(0) = 1  ->  y = 1 / (1 + t^2)
        out[0] = -2.0 * t * y[0] * y[0]
        out[1] = 0.0
    elif k == 2:    # Van der Pol, mu = P[1]
        out[0] = y[1]
        out[1] = P[1] * (1.0 - y[0] * y[0]) * y[1] - y[0]
    elif k == 3:    # oscillator whose component int(P[2]) turns NaN for t > P[1]
        out[0] = y[1]
        out[1] = -y[0]
        if t > P[1]:
            out[int(P[2])] = np.nan
    elif k == 4:    # blow-up: y' = y^2, y(0) = 1  ->  y = 1 / (1 - t)
        out[0] = y[0] * y[0]
        out[1] = 0.0
    else:           # piecewise: y0' = y1 + D[0] + cos t, y1' = 0; breaks P[2:2+P[1]]
        out[0] = y[1] + D[0] + np.cos(t)
        out[1] = 0.0
        count = int(D[0])
        if count < int(P[1]) and t > P[2 + count]:
            # evaluated beyond a break that has not been applied yet: poison the step
            out[0] = np.nan


@njit(cache=True)
def record_break(t, y, P, D):
    """With a discrete state: count the call in D[0], record its exact time in D[count] and
    kick y[1] by 1. With none (D empty), nothing, as ``no_break``."""
    if D.size == 0:
        return
    D[0] += 1.0
    D[int(D[0])] = t
    y[1] += 1.0
