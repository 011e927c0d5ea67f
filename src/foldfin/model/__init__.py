"""The physics: the equations of motion ``M(q) nu' = f(q, nu, t)`` of the robot (Eqs. 1-17).

* :mod:`~foldfin.model.layout` -- the tables of the state, output and discrete-state slots
  (name, unit, meaning) and their index constants;
* :mod:`~foldfin.model.inertia` -- the inertias of the parts (A8 or the geometry);
* :mod:`~foldfin.model.packing` -- a :class:`~foldfin.config.Config` packed into the parameter
  vector ``P`` the engines read, its named slots and option codes;
* :mod:`~foldfin.model.scenario` -- initial state, break times, sample times of a run;
* :mod:`~foldfin.model.command` -- the drive a controller may set (:class:`Actuation`);
* :mod:`~foldfin.model.kernels` -- pure force kernels (Morison strips, body fluid load,
  joints, actuation);
* :mod:`~foldfin.model.engine` -- the compiled assembly of ``M`` and ``f`` and the output
  channels;
* :mod:`~foldfin.model.reference` -- an independent numpy Kane/Newton-Euler reference, and
  :mod:`~foldfin.model.reference_forces`, its force laws and inertias written again from the
  paper (it shares none of the kernels, ``P``, the scenario or the inertias with the engine);
* :mod:`~foldfin.model.spatial` -- the body in six degrees of freedom (Fossen's vector form,
  quaternion attitude, a numpy reference beside it, the tank's limits), without the fins;
* :mod:`~foldfin.model.derivation` -- the sympy derivation that writes ``_generated_eom.py``
  (needs the ``derive`` extra).

Layer 2: imports :mod:`foldfin.config` (and :mod:`foldfin.formats`).
"""
