"""The body in six degrees of freedom (docs/model.md, "Six degrees of freedom: the body").

Fossen's vector form M nu' + C(nu) nu + D(nu) nu + g(eta) = tau (Fossen 2021, chs. 2-8) of the
paper's spheroidal hull, with its attitude as a unit quaternion:

* :mod:`~foldfin.model.spatial.kinematics` -- quaternion, rotation, rate, Euler angles;
* :mod:`~foldfin.model.spatial.rigid_body` -- M_RB and C_RB(nu) with the centre of gravity off
  the origin;
* :mod:`~foldfin.model.spatial.added_mass` -- Lamb's coefficients, M_A and C_A(nu);
* :mod:`~foldfin.model.spatial.damping` -- the hull's drag, lift and moments, D(nu) nu;
* :mod:`~foldfin.model.spatial.restoring` -- weight and buoyancy, g(eta);
* :mod:`~foldfin.model.spatial.kinetics` -- the compiled right-hand side;
* :mod:`~foldfin.model.spatial.slider` -- the centre-variation mechanism (a sliding mass);
* :mod:`~foldfin.model.spatial.reference` -- a plain numpy reference sharing no kernel with it;
* :mod:`~foldfin.model.spatial.tank` -- the tank's surface and floor as limits.
"""

from foldfin.model.spatial.kinetics import SpatialBody as SpatialBody
from foldfin.model.spatial.kinetics import body_rhs as body_rhs
from foldfin.model.spatial.kinetics import pack as pack
from foldfin.model.spatial.kinetics import state as state
from foldfin.model.spatial.reference import ReferenceBody as ReferenceBody
from foldfin.model.spatial.reference import ReferenceSliderBody as ReferenceSliderBody
from foldfin.model.spatial.slider import SliderBody as SliderBody
from foldfin.model.spatial.slider import slider_state as slider_state
from foldfin.model.spatial.tank import TankLimits as TankLimits
from foldfin.model.spatial.tank import tank_limits as tank_limits

__all__ = ["ReferenceBody", "ReferenceSliderBody", "SliderBody", "SpatialBody", "TankLimits",
           "body_rhs", "pack", "slider_state", "state", "tank_limits"]
