"""The engine's power channels: equal to the reference's, and closing the energy balance.

* ``test_output_channels_equal_reference``: every derived channel of
  :func:`foldfin.model.engine.evaluate` (torques, thrusts of Eq. 13, the powers of A9-A11, the
  parts' drag powers, the body's fluid-load power) against the same quantities computed from
  the numpy reference's own strips and accelerations, at random states, for every option set.
* ``test_energy_balance_full_coupling_without_added_mass``: with C_a = 0 (no fin added mass,
  whose energy the model does not store) and the fully coupled multibody, the work of the
  motors (the integral of ``power_in``) equals the change of the stored energy (kinetic of
  body, body added mass and fins, joint springs, the panels' weight-buoyancy) plus every
  dissipation: the Morison drag of the six fin parts, the body's drag and yaw moment, the
  joint dampers b_f and the actuator damper b_M. A sign error in any power channel, or a force
  whose power channel is wrong, breaks it by about the size of that term.
* ``test_mechanical_power_is_minus_the_fins_drag_power``: with C_a = 0 the power the fins put
  into the water (A11) is exactly minus the sum of the six drag powers (each strip's force is
  its drag), and it is positive on average (the fins push the water).
"""

import numpy as np
import pytest
from scipy.integrate import trapezoid

from foldfin.config.presets import get_config
from foldfin.model import engine, packing
from foldfin.model.layout import N_OUT, OUTPUT_NAMES, STATE_NAMES
from foldfin.model.reference import ReferenceModel
from foldfin.simulation import simulate

PARTS = ("HL", "L1", "L2", "HR", "R1", "R2")

OPTION_SETS = [
    {},
    {"options.coupling": "full"},
    {"drive.eps_t": 0.4, "drive.eps_p": 2.0, "options.body_drag": "printed"},
    {"options.passive_fin": "locked", "drive.mode": "turn-left"},
    {"options.passive_fin": "servo", "drive.mode": "turn-right",
     "options.hinge_stops": "spring-damper"},
    {"options.modulation_error": "cycle-average", "options.soft_side": "power-trailing",
     "joint.rest_angle": 0.1},
]


def random_state(rng):
    y = rng.normal(size=20) * 0.7
    y[3] -= np.pi / 2
    y[6] += np.pi / 2
    return y


@pytest.mark.parametrize("overrides", OPTION_SETS, ids=lambda o: ",".join(o) or "literal")
def test_output_channels_equal_reference(overrides, rng):
    config = get_config("literal").with_overrides(overrides)
    ref = ReferenceModel(config)
    P = packing.pack(config)
    W = engine.new_work()
    for _ in range(6):
        y = random_state(rng)
        D = np.array([rng.normal() * 0.1, rng.normal() * 0.1, config.drive.period])
        t = rng.uniform(0, 5)
        nudot, out = np.zeros(9), np.zeros(N_OUT)
        engine.evaluate(t, y, P, D, W, nudot, out)
        want = ref.channels(t, y, D)
        for i, name in enumerate(OUTPUT_NAMES):
            # channels built on the solved accelerations carry the 9x9 solve's round-off
            # (condition up to ~1e5, as in test_generated): 1e-9 of the channel's scale
            # (the largest of the torques, forces or powers of its kind at this state)
            kind = [n for n in OUTPUT_NAMES if n.split("_")[0] == name.split("_")[0]]
            scale = max(abs(want[n]) for n in kind) + 1e-300
            assert abs(out[i] - want[name]) <= 1e-9 * scale, (name, out[i], want[name])


def state_matrix(result):
    """The recorded states as rows of the full state vector (modulation integrals 0: the
    energy does not depend on them)."""
    names = [n for n in STATE_NAMES if n in result.names]
    return np.column_stack([result[n] for n in names] + [np.zeros(result.time.size)] * 2)


@pytest.fixture(scope="module")
def balance_run():
    """Full coupling, no fin added mass, everything else as in the literal preset (drag, body
    fluid load, joints, weight-buoyancy, both dampers, the drive), 2 Hz for 4 cycles, sampled
    at 1 kHz with a tight solver so that the integrator's error is far below the balance's
    tolerance."""
    over = {"fin_hydro.inertia_coefficient": 0.0, "options.coupling": "full",
            "drive.frequency": 2.0, "run.duration": 2.0, "run.sample_rate": 1000.0,
            "solver.rtol": 1e-10, "solver.atol": 1e-12, "run.initial_surge": 0.05}
    config = get_config("literal").with_overrides(over)
    result = simulate(config)
    assert result.ok, result.message
    return config, result


def test_energy_balance_full_coupling_without_added_mass(balance_run):
    config, r = balance_run
    ref = ReferenceModel(config)
    states = state_matrix(r)
    checked = np.arange(0, r.time.size, 100)  # every 0.1 s: the reference's energy is slow
    assert checked[-1] == r.time.size - 1
    energy = np.array([sum(ref.energy(states[i])) for i in checked])
    t = r.time
    joint = -config.joint.damping * sum(r[f"gamma_{k}_dot"] ** 2
                                        for k in ("L1", "L2", "R1", "R2"))
    motor = -config.actuator.damping * (r["theta_L_dot"] ** 2 + r["theta_R_dot"] ** 2)
    fin_drag = sum(r[f"drag_power_{p}"] for p in PARTS)
    terms = {"input": trapezoid(r["power_in"], t), "fin drag": trapezoid(fin_drag, t),
             "body": trapezoid(r["drag_power_body"], t), "joint dampers": trapezoid(joint, t),
             "actuator damper": trapezoid(motor, t)}
    stored = energy[-1] - energy[0]
    residual = terms["input"] + terms["fin drag"] + terms["body"] + terms["joint dampers"] \
        + terms["actuator damper"] - stored
    # Tolerance: the states are exact to the solver's rtol 1e-10; the work integrals are the
    # trapezoid rule at 1 kHz, whose error h^2/12 T max|P''| is ~1e-6 of the input work for
    # powers varying at the panels' fold rates (<= 40 rad/s); measured 1e-6. 1e-4 of the input
    # work leaves a factor 100, and is still 1e-3 of the smallest term checked (below).
    tol = 1e-4 * terms["input"]
    assert abs(residual) <= tol, (residual, terms, stored)
    # every term is far above the tolerance, so a sign error in any of them shows
    assert terms["input"] > 0 and stored > 0
    for name in ("fin drag", "body", "joint dampers", "actuator damper"):
        assert terms[name] < -10 * tol, (name, terms[name])
    # and through the run, not just at its end (cumulative work vs stored energy)
    cum = np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (
        (r["power_in"] + fin_drag + r["drag_power_body"] + joint + motor)[1:]
        + (r["power_in"] + fin_drag + r["drag_power_body"] + joint + motor)[:-1]))])
    assert np.max(np.abs(cum[checked] - (energy - energy[0]))) <= 20 * tol  # measured 1e-5


def test_mechanical_power_is_minus_the_fins_drag_power(balance_run):
    _, r = balance_run
    fin_drag = sum(r[f"drag_power_{p}"] for p in PARTS)
    # same products summed in a different order: round-off, 1e-12 of the largest power
    scale = np.max(np.abs(r["power_mech"]))
    np.testing.assert_allclose(r["power_mech"], -fin_drag, rtol=0, atol=1e-12 * scale)
    assert np.all(r["power_mech"] >= -1e-15)  # each -dF_drag v_n = delta |v_n|^3 >= 0
    # the useful power F_Tx v_x cannot exceed the power given to the water on average
    assert trapezoid(r["power_out"], r.time) < trapezoid(r["power_mech"], r.time)
