"""A failed run's message names the channel of the model it ran: the six-DOF robot with
bending panels has a state of its own length, whose slot 13 is v_x (in the planar state it is
theta_R_dot)."""

import numpy as np

from foldfin.config import get_config
from foldfin.integrators.driver import STATUS_NONFINITE
from foldfin.simulation import failure_message, state_table


def test_a_nonfinite_state_is_named_by_the_models_own_table():
    config = get_config("paper").with_overrides({"body3d.dynamics": "six-dof",
                                                 "panel.segments": 3})
    names = [slot.name for slot in state_table(config)]
    Y = np.ones((3, len(names)))
    Y[2, 13] = np.nan
    text = failure_message(STATUS_NONFINITE, 0.5, 13, Y, None, names)
    assert "in channel 'v_x'" in text and "last finite sample 1" in text
    bending = names.index("beta_L1_1")
    assert "in channel 'beta_L1_1'" in failure_message(STATUS_NONFINITE, 0.5, bending, Y, None,
                                                        names)
