"""Controllers: determinism, the heading loop's sign, LOS guidance and waypoint switching."""

import math

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.control import ALOS, HeadingPID, Observation, Plant, closed_loop
from foldfin.control.controllers import differential_amplitudes, make_controller

CONFIG = get_config("paper", "T2")


def obs(t=0.0, x=0.0, y=0.0, psi=0.0, omega=0.0):
    return Observation(t, x, y, psi, 0.1, 0.0, omega)


def test_differential_amplitudes_grade_between_straight_and_one_fin():
    assert differential_amplitudes(0.0) == (1.0, 1.0)
    assert differential_amplitudes(1.0) == (0.0, 1.0)  # the paper's turn-left, free fin
    assert differential_amplitudes(-0.5, 0.8) == (0.8, 0.4)
    assert differential_amplitudes(3.0) == (0.0, 1.0)  # saturated


def test_a_left_heading_error_weakens_the_left_fin():
    pid = HeadingPID(CONFIG, {"kp": 0.7}, schedule=[(0.0, math.radians(30))])
    act = pid(0.0, obs())
    assert act.amplitude_l < act.amplitude_r == 1.0
    assert pid.state.error == pytest.approx(math.radians(30))
    act = pid(0.1, obs(psi=math.radians(60)))  # past the target: the right fin weakens
    assert act.amplitude_r < act.amplitude_l == 1.0


@pytest.mark.parametrize("target_deg", [30.0, -30.0])
def test_the_heading_loop_turns_the_robot_towards_the_target(target_deg):
    # closed loop on the engine: the heading moves towards the target, with the sign of the
    # error; 8 s is ~2.5 s of the robot's one-fin turn at its 0.43 rad/s (more than 30 deg)
    plant = Plant(CONFIG)
    pid = HeadingPID(CONFIG, schedule=[(0.0, math.radians(target_deg))])
    closed_loop(plant, pid, 8.0)
    psi = math.degrees(plant.observe().psi)
    assert math.copysign(1.0, psi) == math.copysign(1.0, target_deg)
    assert abs(psi - target_deg) < 10.0  # the 5-deg band needs longer; 10 deg is well inside


def test_controllers_are_deterministic_and_reset_restores_their_state():
    rng = np.random.default_rng(0)
    observations = [obs(0.1 * k, *rng.normal(size=2), rng.normal(), rng.normal() * 0.1)
                    for k in range(50)]
    for name in ("heading-pid", "alos"):
        c = make_controller(name, CONFIG, {"ki": 0.1}, waypoints=[(1.0, 0.0), (1.0, 1.0)],
                            schedule=[(0.0, 1.0)])
        c.reset(7)
        first = [c(o.t, o) for o in observations]
        end_state = c.state
        c.reset(7)
        assert c.state == c.initial_state()
        again = [c(o.t, o) for o in observations]
        assert first == again and c.state == end_state


def test_los_cross_track_sign_and_heading():
    alos = ALOS(CONFIG, {"lookahead": 0.5}, waypoints=[(2.0, 0.0), (2.0, 2.0)])
    k, pi_p, e, along = alos.guidance(0.5, 0.2)
    assert (k, pi_p, along) == (0, 0.0, 0.5) and e == pytest.approx(0.2)  # left: e > 0
    alos(0.0, obs(x=0.5, y=0.2))
    # left of the path the desired heading turns right: psi_d = -atan(0.2 / 0.5)
    assert alos.heading.state.error == pytest.approx(-math.atan(0.2 / 0.5))


def test_los_switches_in_the_circle_of_acceptance_and_by_passing_the_last_waypoint():
    alos = ALOS(CONFIG, {"acceptance": 0.3}, waypoints=[(2.0, 0.0), (2.0, 2.0)])
    assert alos.guidance(1.6, 0.0)[0] == 0           # 0.4 m from waypoint 1: outside R
    assert alos.guidance(1.75, 0.1)[0] == 1          # 0.27 m: inside R, next segment
    assert alos.guidance(2.5, -1.0)[0] == 1          # along-track past waypoint 1
    alos(0.0, obs(x=1.75, y=0.1))
    assert alos.reached == 1 and not alos.finished
    assert alos.guidance(2.0, 1.8)[0] == 1           # the last waypoint has no circle
    assert alos.guidance(2.1, 2.01)[0] == 2          # passed it
    alos(0.1, obs(x=2.1, y=2.01))
    assert alos.finished and alos.reached == 2
