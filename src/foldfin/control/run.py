"""The closed-loop run loop of a course: observe, decide, actuate, integrate, score.

:func:`closed_loop` is the loop itself (dm_control's run loop; the physics is
:class:`~foldfin.control.plant.Plant`, the task the controller and the course): at the
control instants k dt (dt the controller's period, exact multiples, so that no drift
accumulates) the controller gets the plant's observation and returns an actuation, which the
plant applies as the controller declares and integrates to the next instant. The loop calls
only the :class:`~foldfin.control.controllers.Controller` protocol (``reset``, the call,
``telemetry``, ``done``), so any controller runs in it.
:func:`run_course` runs a :class:`~foldfin.control.course.Course` and scores it
(:func:`score_course`, :class:`~foldfin.control.scoring.CourseMetrics`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from foldfin.config.params import Config
from foldfin.control.controllers import TELEMETRY, Controller, PathFollower
from foldfin.control.course import Course
from foldfin.control.depth import DepthController
from foldfin.control.guidance import wrap_angle
from foldfin.control.navigation import Ideal, Navigation
from foldfin.control.plant import Observation, Plant
from foldfin.control.scoring import (
    CourseMetrics,
    HeadingStep,
    depth_scores,
    energy,
    polyline_depth,
    step_response,
)
from foldfin.model.layout import I_PSI, I_X, I_Y, K_QUATERNION, K_X, N_SPATIAL_STATE, N_STATE
from foldfin.model.scenario import STROKE_TOLERANCE, initial_state
from foldfin.model.spatial import robot
from foldfin.result import Result
from foldfin.simulation import spatial, state_table

__all__ = ["OUTCOMES", "CourseRun", "LoopLog", "closed_loop", "run_course", "score_course"]

OUTCOMES = ("finished", "timed-out", "left-tank", "failed")
"""How a course run ends: the task done (every waypoint reached, or the heading schedule
run to the time limit), the time limit reached first, the robot out of the tank, or the
integration failed (the record's message says why)."""


@dataclass
class LoopLog:
    """What the loop did at each control instant: the time (s) and the controller's
    :meth:`~foldfin.control.controllers.Controller.telemetry` after its decision."""

    t: list[float] = field(default_factory=list)
    telemetry: list[dict[str, float]] = field(default_factory=list)

    def add(self, t: float, controller: Controller,
            navigation: dict[str, float] | None = None) -> None:
        self.t.append(t)
        self.telemetry.append({**controller.telemetry(), **(navigation or {})})

    def columns(self) -> dict[str, np.ndarray]:
        """The log as columns with units in their names: ``t_s``, every name of
        :data:`~foldfin.control.controllers.TELEMETRY` (its default where the controller did
        not report it), then any other name a controller reported (NaN where it did not)."""
        names = dict.fromkeys(TELEMETRY)
        for row in self.telemetry:
            names.update(dict.fromkeys(row))
        columns = {"t_s": np.array(self.t)}
        for name in names:
            missing = TELEMETRY.get(name, math.nan)
            columns[name] = np.array([row.get(name, missing) for row in self.telemetry],
                                     dtype=float)
        return columns


def closed_loop(plant: Plant, controller: Controller, time_limit: float, *,
                stop: Callable[[Observation], str | None] | None = None,
                log: LoopLog | None = None, seed: int | None = None,
                navigation: Navigation | None = None,
                depth: DepthController | None = None) -> str:
    """Run ``controller`` on ``plant`` from its current state for ``time_limit`` s: returns
    the outcome (:data:`OUTCOMES`). The controller reads ``navigation``'s estimate (default
    :class:`~foldfin.control.navigation.Ideal`: the truth), whose sensors the plant stops for
    at their instants between control instants. Before every decision and at the end,
    ``stop(truth)`` may end the run with an outcome, then ``controller.done(estimate)`` ends
    it ``"finished"``; ``log`` gets the controller's and the navigation's telemetry at every
    control instant. ``seed`` seeds the controller and the sensors. ``depth`` (the six-DOF
    robot's depth loop, deciding with the controller at its instants) sets the plant's
    directional angles and slider after every decision."""
    navigation = navigation or Ideal()
    controller.reset(seed)
    if depth is not None:
        depth.reset()
    navigation.reset(plant.t, plant.y, seed)
    dt = controller.control_period
    n = max(1, math.ceil(time_limit / dt - STROKE_TOLERANCE))
    for k in range(n):
        t = k * dt
        truth = plant.observe()
        observation = navigation.estimate(truth)
        outcome = _ending(truth, observation, controller, stop)
        if outcome is not None:
            return outcome
        action = controller(t, observation)
        if depth is not None:
            plant.set_depth_commands(*depth(t, observation))
        if log is not None:
            log.add(t, controller, {**navigation.telemetry(truth),
                                    **(depth.telemetry() if depth is not None else {})})
        plant.command(action, controller.apply)
        t_next = min((k + 1) * dt, time_limit)
        for t_sensor in navigation.instants(plant.t, t_next):
            if not plant.advance(t_sensor):
                return "failed"
            navigation.sense(plant.t, plant.y)
        if not plant.advance(t_next):
            return "failed"
    truth = plant.observe()
    outcome = _ending(truth, navigation.estimate(truth), controller, stop)
    return "timed-out" if outcome is None else outcome


def _ending(truth: Observation, observation: Observation, controller: Controller,
            stop: Callable[[Observation], str | None] | None) -> str | None:
    """The outcome that ends a run: ``stop``'s at the ``truth``, else ``"finished"`` if the
    controller is done at its ``observation``, else None (go on)."""
    if stop is not None:
        outcome = stop(truth)
        if outcome is not None:
            return outcome
    return "finished" if controller.done(observation) else None


@dataclass(frozen=True)
class CourseRun:
    """A course run: its record, the loop's log, how it ended and its metrics."""

    course: Course
    result: Result
    log: dict[str, np.ndarray]
    outcome: str
    metrics: CourseMetrics

    @property
    def ok(self) -> bool:
        """Whether the task was done (``outcome == "finished"``)."""
        return self.outcome == "finished"


def start_state(config: Config, start: tuple[float, float, float]) -> np.ndarray:
    """The configuration's initial state moved to the pose ``start`` (x m, y m, heading
    rad); the six-DOF robot's level at ``body3d.start_depth``."""
    if spatial(config):  # bending panels, if any, straight and at rest
        y0 = np.zeros(len(state_table(config)))
        y0[:N_SPATIAL_STATE] = robot.start_state(config)
        y0[K_X], y0[K_X + 1] = start[:2]
        y0[K_QUATERNION:K_QUATERNION + 4] = (math.cos(0.5 * start[2]), 0.0, 0.0,
                                             math.sin(0.5 * start[2]))
        return y0
    y0 = np.zeros(len(state_table(config)))  # bending panels, if any, straight and at rest
    y0[:N_STATE] = initial_state(config)
    y0[I_X], y0[I_Y], y0[I_PSI] = start
    return y0


def run_course(course: Course, seed: int | None = 0) -> CourseRun:
    """Run ``course`` closed loop to its end and score it (docs/control.md, "Metrics")."""
    config = course.config.with_overrides({"run.duration": course.time_limit})
    plant = Plant(config, record=True)
    plant.reset(start_state(config, course.start))
    controller = course.make_controller()
    log = LoopLog()

    def stop(observation: Observation) -> str | None:
        return None if course.inside(observation.x, observation.y) else "left-tank"

    navigation = course.navigation.make(config) if course.navigation is not None else None
    outcome = closed_loop(plant, controller, course.time_limit, stop=stop, log=log,
                          seed=seed, navigation=navigation,
                          depth=course.make_depth_controller(controller.control_period))
    if outcome == "timed-out" and course.kind == "heading":
        outcome = "finished"  # a schedule is done when its time is up
    result = plant.result(meta={"course": course.title, "controller": course.controller,
                                "outcome": outcome})
    metrics = score_course(course, controller, result, outcome, log)
    return CourseRun(course, result, log.columns(), outcome, metrics)


def score_course(course: Course, controller: Controller, result: Result, outcome: str,
                 log: LoopLog) -> CourseMetrics:
    """The metrics of a course run (docs/control.md, "Metrics")."""
    t = result.time
    metrics: dict[str, Any] = {
        "outcome": outcome, "message": result.message, "controller": course.controller,
        "gains": dict(controller.gains), "control_period_s": controller.control_period,
        "apply": controller.apply, "duration_s": float(t[-1]) if t.size else 0.0,
        "energy_j": energy(t, result["power_in"]) if t.size else 0.0,
        "distance_m": float(np.sum(np.hypot(np.diff(result["X"]), np.diff(result["Y"]))))
        if t.size else 0.0,
    }
    if course.kind == "path" and isinstance(controller, PathFollower):
        reached = log.telemetry[-1].get("waypoints_reached", 0) if log.telemetry else 0
        if t.size:  # at the last sample, switching included
            reached = controller.waypoints_reached(float(result["X"][-1]),
                                                   float(result["Y"][-1]))
        finish = float(t[-1]) if outcome == "finished" else math.nan
        d, polyline = controller.cross_track(result["X"], result["Y"]) if t.size \
            else (np.zeros(0), np.zeros(0))
        metrics.update({
            "waypoints": len(course.waypoints), "waypoints_reached": int(reached),
            "time_to_finish_s": finish,
            "cross_track_rms_m": float(np.sqrt(np.mean(d ** 2))) if d.size else math.nan,
            "cross_track_max_m": float(np.max(d)) if d.size else math.nan,
        })
        if controller.planned:
            metrics["cross_track_polyline_rms_m"] = float(np.sqrt(np.mean(polyline ** 2))) \
                if polyline.size else math.nan
    else:
        schedule = list(course.headings or ((0.0, course.start[2]),))
        if schedule[0][0] > 0 or abs(schedule[0][1] - course.start[2]) > 1e-12:
            schedule.insert(0, (0.0, course.start[2]))
        steps = []
        for i in range(1, len(schedule)):
            start, target = schedule[i]
            end = schedule[i + 1][0] if i + 1 < len(schedule) else float(t[-1])
            steps.append(HeadingStep(step_response(t, result["psi"], target, start, end),
                                     math.degrees(wrap_angle(target - schedule[i - 1][1]))))
        metrics["steps"] = tuple(steps)
        ninety = [s.response.settling_time for s in steps if abs(abs(s.nominal_deg) - 90) < 1]
        metrics["settling_time_90deg_s"] = max(ninety) if ninety else math.nan
        settling = [s.response.settling_time for s in steps]
        metrics["settling_s"] = max(settling) if settling and not any(
            math.isnan(v) for v in settling) else math.nan
        metrics["overshoot"] = max(s.response.overshoot_pct for s in steps) / 100.0 \
            if steps else math.nan
    if course.depth is not None and t.size:
        if course.depth.schedule:
            metrics.update(depth_scores(t, result["depth"], result["pitch"],
                                        schedule=course.depth.schedule))
        else:
            points = np.array((course.start[:2], *course.waypoints))
            reference = polyline_depth(result["X"], result["Y"], points,
                                       np.array(course.depth.depths))
            metrics.update(depth_scores(t, result["depth"], result["pitch"],
                                        reference=reference))
    return CourseMetrics(**metrics)
