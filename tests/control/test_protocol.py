"""The controller protocol: the run loop calls only it (a controller of none of the shipped
classes runs and is logged), and the shipped controllers' telemetry, done and gains."""

import math
from dataclasses import dataclass

import numpy as np

from foldfin.config.presets import get_config
from foldfin.control import ALOS, Controller, HeadingPID, Observation, Plant, closed_loop
from foldfin.control.controllers import TELEMETRY, make_controller
from foldfin.control.run import LoopLog
from foldfin.model.command import Actuation

CONFIG = get_config("paper", "T2")


@dataclass(frozen=True)
class ZigzagState:
    decisions: int = 0


class Zigzag(Controller):
    """A toy: weakens the left and the right fin in turn, done after ``decisions`` calls."""

    name = "zigzag"
    GAINS = {"weak": 0.5}

    def __init__(self, config, decisions):
        self.gains = dict(self.GAINS)
        self.base = Actuation.of(config)
        self.decisions = decisions
        self.control_period = 0.2
        self.reset()

    def initial_state(self):
        return ZigzagState()

    def __call__(self, t, observation):
        k = self.state.decisions
        self.state = ZigzagState(k + 1)
        weak = self.gains["weak"]
        if k % 2:
            return self.base.replace(amplitude_r=weak)
        return self.base.replace(amplitude_l=weak)

    def telemetry(self):
        k = self.state.decisions
        return {"turn_command": 0.5 if k % 2 else -0.5, "decision": float(k)}

    def done(self, observation):
        return self.state.decisions >= self.decisions


def test_a_controller_of_no_shipped_class_runs_and_its_telemetry_reaches_the_log():
    config = CONFIG.with_overrides({"run.duration": 3.0, "run.sample_rate": 50.0})
    plant = Plant(config, record=True)
    log = LoopLog()
    toy = Zigzag(config, decisions=4)
    assert not isinstance(toy, (ALOS, HeadingPID))
    assert closed_loop(plant, toy, 3.0, log=log) == "finished"  # done before the time limit
    columns = log.columns()
    assert list(columns) == ["t_s", *TELEMETRY, "decision"]
    assert np.array_equal(columns["t_s"], [k * 0.2 for k in range(4)])  # exact multiples
    assert np.array_equal(columns["decision"], [1.0, 2.0, 3.0, 4.0])
    assert np.array_equal(columns["turn_command"], [0.5, -0.5, 0.5, -0.5])
    assert np.all(np.isnan(columns["psi_ref_rad"])) and np.all(np.isnan(columns["cross_track_m"]))
    assert np.array_equal(columns["waypoints_reached"], np.zeros(4))
    result = plant.result()
    assert result.time[-1] == 4 * 0.2  # the run ended at the check after the 4th decision
    # the plant got the toy's actuations: the left fin weakened first, then the right
    early, late = result.time < 0.2, (result.time > 0.2) & (result.time < 0.4)
    left, right = result["amplitude_L"], result["amplitude_R"]
    assert np.all(left[early] == 0.5) and np.all(right[early] == 1.0)
    assert np.all(right[late] == 0.5) and np.all(left[late] == 1.0)


def test_telemetry_reports_the_last_decision():
    pid = HeadingPID(CONFIG, schedule=[(0.0, 0.3), (1.0, -0.2)])
    pid(1.0, Observation(1.0, 0.0, 0.0, 0.1, 0.1, 0.0, 0.0))
    assert pid.telemetry() == {"turn_command": pid.state.command, "psi_ref_rad": -0.2}
    assert pid.state.command < 0.0  # the reference right of the heading: a right turn
    alos = ALOS(CONFIG, waypoints=[(2.0, 0.0), (2.0, 2.0)])
    alos(0.0, Observation(0.0, 1.8, 0.1, 0.0, 0.1, 0.0, 0.0))  # inside the first circle
    report = alos.telemetry()
    assert list(report) == list(TELEMETRY)
    assert report["waypoints_reached"] == 1 and report["cross_track_m"] == alos.state.cross_track
    assert abs(report["cross_track_m"] - 0.2) < 1e-12  # 0.2 m left of x = 2, up to cos(pi/2)
    assert report["psi_ref_rad"] == alos.state.heading_ref
    assert report["turn_command"] == alos.state.heading.command != 0.0


def test_alos_is_done_when_the_last_waypoint_is_passed_and_the_others_never():
    alos = ALOS(CONFIG, waypoints=[(2.0, 0.0), (2.0, 2.0)])
    at = [Observation(0.0, x, y, 0.0, 0.1, 0.0, 0.0) for x, y in
          [(1.0, 0.0), (1.9, 0.1), (2.0, 1.9), (2.0, 2.05)]]
    assert [alos.done(o) for o in at] == [False, False, False, True]
    for name in ("open-loop", "heading-pid"):
        controller = make_controller(name, CONFIG)
        assert not any(controller.done(o) for o in at), name


def test_every_controller_keeps_the_gains_it_runs_with():
    assert make_controller("open-loop", CONFIG).gains == {}
    pid = make_controller("heading-pid", CONFIG, {"kd": 0.5})
    assert pid.gains == {**HeadingPID.GAINS, "kd": 0.5} and pid.kd == 0.5
    alos = make_controller("alos", CONFIG, {"kp": 1.5, "acceptance": 0.3},
                           waypoints=[(1.0, 0.0), (1.0, 1.0)])
    assert list(alos.gains) == list(ALOS.GAINS)  # the order metrics.json writes them in
    assert alos.gains == {**ALOS.GAINS, "kp": 1.5, "acceptance": 0.3}
    assert alos.acceptance == 0.3 and alos.heading.kp == 1.5
    assert alos.heading.gains == {k: alos.gains[k] for k in HeadingPID.GAINS}
    assert math.isnan(TELEMETRY["psi_ref_rad"])
