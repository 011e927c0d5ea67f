"""Pure scalar force kernels (numba), one force model per module, each citing its equation.

* :mod:`~foldfin.model.kernels.morison` -- Morison strip coefficients and drag (Eqs. 1-2);
* :mod:`~foldfin.model.kernels.body_hydro` -- the body's drag, lift and moment (Eqs. 12, 14);
* :mod:`~foldfin.model.kernels.joints` -- folding-joint and weight-buoyancy torques (Eq. 7);
* :mod:`~foldfin.model.kernels.actuation` -- stroke waveform, modulation, servo, hinge stops
  (Eqs. 16-17);
* :mod:`~foldfin.model.kernels.current` -- the water current's velocity at a point (Fossen
  2021, Sec. 10.3; docs/model.md, "Currents").

A kernel takes scalars and returns values; it never writes into a shared array.
"""
