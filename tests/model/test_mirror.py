"""Left and right: where each fin's shaft is, and which way one fin turns the body.

Mirror tests (a left turn is the mirror image of a right turn) pass just as well when the two
hinge positions are swapped, since the swap is itself a mirror image. These tests pin each fin
to its side of the body: the left shaft at (a_1, +b_1), the right at (a_1, -b_1) (Table II,
A6, Fig. 4; y_B points to the left).

With the paper's coupling (Eq. 12) the body feels each fin's fluid force at that fin's shaft,
so the body's yaw row is exactly ``a_1 F_y - y_K F_x`` of the body's force rows when one fin
alone moves: a fin at the wrong shaft gives ``+b_1`` where ``-b_1`` belongs.
"""

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.model import engine, packing
from foldfin.model.layout import (
    I_THETA_L,
    I_THETA_L_DOT,
    I_THETA_R,
    I_THETA_R_DOT,
    J_OMEGA_Z,
    J_V_X,
    J_V_Y,
)
from foldfin.model.reference import ReferenceModel
from foldfin.simulation import simulate

STILL = {"drive.mean_amplitude": 0.0}  # no drive torque: no motor reaction on the body


def body_rows(config, y):
    M, f = np.zeros((9, 9)), np.zeros(9)
    engine.assemble(0.0, y, packing.pack(config), ReferenceModel(config).D0.copy(), M, f,
                    engine.new_work(), False)
    return f[J_V_X], f[J_V_Y], f[J_OMEGA_Z]


@pytest.mark.parametrize("fin,side", [("left", +1.0), ("right", -1.0)])
@pytest.mark.parametrize("angle", [0.0, 0.5])
@pytest.mark.parametrize("c_a", [0.0, 0.15])
def test_one_fins_force_acts_at_its_own_shaft(fin, side, angle, c_a):
    c = get_config("literal").with_overrides({**STILL, "fin_hydro.inertia_coefficient": c_a})
    y = ReferenceModel(c).y0.copy()
    i, i_dot = (I_THETA_L, I_THETA_L_DOT) if fin == "left" else (I_THETA_R, I_THETA_R_DOT)
    y[i] += angle  # away from the reference too, so the force has both components
    y[i_dot] = 3.0
    fx, fy, mz = body_rows(c, y)
    a1, b1 = c.body.hinge_x, c.body.hinge_y
    assert abs(fx) > 1e-4  # N: a real force to take the moment of
    # moment about the body origin of a force at (a_1, side b_1): a_1 F_y - side b_1 F_x;
    # the same sums either way: round-off only
    assert mz == pytest.approx(a1 * fy - side * b1 * fx, rel=1e-12, abs=1e-18)


def test_left_power_stroke_turns_the_body_right():
    """The left fin beating backwards (theta_L' > 0 at theta_L = -90 deg moves its tip along
    n_H = -x) is pushed forwards by the water, at the body's left side: that yaws the body
    clockwise (negative moment); the right fin's power stroke (theta_R' < 0) the other way."""
    c = get_config("literal").with_overrides(STILL)
    y = ReferenceModel(c).y0.copy()
    y[I_THETA_L_DOT] = 3.0
    fx, _, mz = body_rows(c, y)
    assert fx > 0 and mz < 0
    y = ReferenceModel(c).y0.copy()
    y[I_THETA_R_DOT] = -3.0
    fx, _, mz = body_rows(c, y)
    assert fx > 0 and mz > 0


@pytest.mark.parametrize("coupling", ["paper", "full"])
def test_the_right_fin_alone_turns_the_body_left(coupling):
    """With only the right fin driven (``turn-left``) the body turns counter-clockwise with
    either coupling, and the fin's mean thrust is forward: at the right shaft (y = -b_1) its
    moment -(-b_1) F_x is counter-clockwise too (at the left shaft it would oppose the turn)."""
    over = {"drive.mode": "turn-left", "run.duration": 6.0, "options.coupling": coupling}
    right = simulate(get_config("literal").with_overrides(over))
    assert right.ok, right.message
    assert right["psi"][-1] > 1.0  # rad after 4.5 cycles (measured 2.24 paper, 2.27 full)
    assert np.mean(right["thrust_x"][right.time > 2]) > 0
