"""The physics: the equations of motion ``M(q) nu' = f(q, nu, t)`` of the robot (Eqs. 1-17).

* :mod:`~foldfin.model.layout` -- the state vector's slots and names;
* :mod:`~foldfin.model.packing` -- a :class:`~foldfin.config.Config` packed into the parameter
  vector ``P`` the engines read, and the inertias of the parts (A8 or the geometry);
* :mod:`~foldfin.model.kernels` -- pure force kernels (Morison strips, body fluid load,
  joints, actuation);
* :mod:`~foldfin.model.engine` -- the compiled assembly of ``M`` and ``f`` and the output
  channels;
* :mod:`~foldfin.model.reference` -- an independent numpy Kane/Newton-Euler reference;
* :mod:`~foldfin.model.derivation` -- the sympy derivation that writes ``_generated_eom.py``
  (needs the ``derive`` extra).

Layer 2: imports :mod:`foldfin.config` (and :mod:`foldfin.formats`).
"""
