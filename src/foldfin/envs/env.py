"""The Gymnasium environment: a task (:mod:`foldfin.envs.tasks`) on the plant, stepped one
control period per action.

Action: ``Box(-1, 1, (n,), float32)``, the task's ``action_names``; the planar tasks' is
``[turn, throttle]``: ``throttle`` sets the amplitude of the stronger fin, b = (1 + throttle) / 2
in [0, 1]; ``turn`` = u in [-1, 1] weakens one fin (:func:`foldfin.control.differential_amplitudes`:
u > 0 turns left). An action outside the Box is clipped to it (a non-finite one is refused with
ValueError). The task turns it into commands (:class:`~foldfin.envs.tasks.Commands`: the
amplitudes, and on the six-DOF robot the shafts' directional angles and the slider), which
take effect at once; the stroke (frequency, eps_T, eps_P) is the configuration's.

Observation: the task's ``OBS_NAMES`` as a float32 vector, in a Box bounded where the task's
``OBS_BOUNDS`` says (:func:`observation_space`). ``info["reward_terms"]``: the reward's named
terms (their sum is the reward).

On the six-DOF robot (``body3d.dynamics = "six-dof"``) the task sees a
:class:`~foldfin.envs.tasks.RobotObservation` (the plant's observation with the shafts'
angles and the hull's clearances from the tank's surface and floor).

``observe = "sensors"``: the observation is built from the navigation's estimate
(:class:`foldfin.control.navigation.Sensed`: the camera and the gyro sampled at their own
instants, where the plant stops, and an EKF by default; on the six-DOF robot the pressure
sensor and the IMU too, with the depth and attitude filters), the reward and termination from
the truth, as ``foldfin run-course`` runs a course with ``[navigation]``. ``randomise``: a
:class:`~foldfin.envs.randomisation.Randomisation` drawn at every reset after the task's
episode; the drawn values are ``info["randomisation"]`` at reset.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from foldfin.config.params import Config
from foldfin.control.navigation import Ideal, Navigation, NavigationSpec, Sensed
from foldfin.control.plant import Observation, Plant
from foldfin.control.run import start_state
from foldfin.envs.randomisation import Randomisation
from foldfin.envs.tasks import RobotObservation, Task, fin_amplitudes, total
from foldfin.model.layout import K_BETA_L, K_BETA_R, K_QUATERNION, K_X
from foldfin.model.scenario import STROKE_TOLERANCE
from foldfin.model.spatial import robot
from foldfin.model.spatial.tank import half_height
from foldfin.simulation import spatial

__all__ = ["CONTROL_PERIOD", "MAX_CONTROL_PERIOD", "OBSERVE", "FinEnv", "amplitudes_of",
           "check_control_period", "clip_action", "observation_space", "pose_state",
           "robot_observation"]

OBSERVE = ("truth", "sensors")
"""What the agent may observe: the plant's true state or the navigation's estimate."""

SEED_BOUND = 2**63
"""The sensors' seed of an episode is drawn from [0, SEED_BOUND) by ``np_random``."""

CONTROL_PERIOD = 0.1
"""The environments' control period, s (an action every 0.1 s, 13 per stroke at 0.75 Hz)."""

MAX_CONTROL_PERIOD = 60.0
"""The longest control period an environment takes, s: the robot crosses the 3 m tank in
about 20 s, so a decision a minute is already no control, and one step integrates it whole."""


def amplitudes_of(action) -> tuple[float, float]:
    """(a_L, a_R) of an action ``[turn, throttle]``, clipped to the Box; ValueError for a
    non-finite one."""
    return fin_amplitudes(*clip_action(action))


def clip_action(action, names: tuple[str, ...] = ("turn", "throttle")) -> tuple[float, ...]:
    """The entries ``names`` of an action, each clipped to [-1, 1]; ValueError for anything
    but ``len(names)`` finite numbers."""
    try:
        values = tuple(float(v) for v in np.asarray(action).reshape(-1))
    except (TypeError, ValueError):
        values = ()
    if len(values) != len(names) or not all(math.isfinite(v) for v in values):
        raise ValueError(f"action: expected {len(names)} finite numbers [{', '.join(names)}], "
                         f"got {action!r}")
    return tuple(min(1.0, max(-1.0, v)) for v in values)


def pose_state(config: Config, pose: tuple[float, float, float]) -> np.ndarray:
    """The configuration's initial state moved to ``pose`` (x m, y m, heading rad): the
    planar state (:func:`foldfin.control.run.start_state`), or the six-DOF robot's, level at
    ``body3d.start_depth`` with the heading in its quaternion."""
    if not spatial(config):
        return start_state(config, pose)
    y0 = robot.start_state(config)
    y0[K_X], y0[K_X + 1] = pose[0], pose[1]
    half = 0.5 * pose[2]  # the heading about z, as robot.start_state turns the planar one
    y0[K_QUATERNION] = math.cos(half)
    y0[K_QUATERNION + 3] = math.sin(half)
    return y0


def robot_observation(plant: Plant) -> RobotObservation:
    """The six-DOF ``plant``'s observation with its shafts' angles and the hull's clearances
    from the surface and the floor of the tank (as :func:`foldfin.model.spatial.tank.
    tank_limits` measures them)."""
    o, y, config = plant.observe(), plant.y, plant.config
    h = float(half_height(y[K_QUATERNION:K_QUATERNION + 4], config.body.semi_axis_a,
                          config.body.semi_axis_b)[0])
    return RobotObservation(**{f.name: getattr(o, f.name) for f in dataclasses.fields(o)},
                            tilt_left=float(y[K_BETA_L]), tilt_right=float(y[K_BETA_R]),
                            surface_clearance=o.depth - h,
                            floor_clearance=config.body3d.tank_depth - o.depth - h)


def check_control_period(period: Any, config: Config, episode_time: float) -> float:
    """``period`` (s), refused in one line unless it is a real number from the integrator's
    step ``config.solver.dt`` to the episode's time limit ``episode_time`` (a longer one
    would integrate past the episode in a single step). TypeError for a non-number."""
    if isinstance(period, bool) or not isinstance(period, (int, float, np.integer,
                                                           np.floating)):
        raise TypeError(f"control_period: expected a number of seconds, got {period!r}")
    if not period >= config.solver.dt:
        raise ValueError(f"control_period: {period!r} s is shorter than the integrator's "
                         f"step solver.dt = {config.solver.dt:g} s")
    if not period <= min(episode_time, MAX_CONTROL_PERIOD):
        limit = (f"the episode's episode_time = {episode_time:g} s"
                 if episode_time < MAX_CONTROL_PERIOD else f"{MAX_CONTROL_PERIOD:g} s")
        raise ValueError(f"control_period: {period!r} s is longer than {limit}")
    return period


def observation_space(task: Task) -> gym.spaces.Box:
    """The Box of ``task``'s observations: one entry per ``OBS_NAMES``, bounded as
    ``OBS_BOUNDS`` says, unbounded otherwise."""
    low, high = zip(*(task.OBS_BOUNDS.get(name, (-math.inf, math.inf))
                      for name in task.OBS_NAMES))
    return gym.spaces.Box(np.array(low, dtype=np.float32), np.array(high, dtype=np.float32),
                          dtype=np.float32)


def check_observe(observe: Any) -> str:
    """``observe``, refused in one line unless it is one of :data:`OBSERVE`."""
    if not isinstance(observe, str):
        raise TypeError(f"observe: expected one of {', '.join(OBSERVE)}, got {observe!r}")
    if observe not in OBSERVE:
        raise ValueError(f"observe: expected one of {', '.join(OBSERVE)}, got {observe!r}")
    return observe


class FinEnv(gym.Env):
    """A :class:`~foldfin.envs.tasks.Task` on the robot of ``config`` (default: the task's
    ``default_config()``, the paper preset, T2, for the planar tasks; ``task.check`` refuses
    one the task cannot run on). ``task_fields`` replace fields of ``task`` (how
    ``gym.make(id, w_turn=...)`` sets a registered task's weights). ``reset(seed=...)``
    draws the episode from ``self.np_random``: the task's episode, then the ``randomise``
    values, then (with ``observe = "sensors"``) the sensors' seed; the physics is
    deterministic, so one seed gives bitwise one episode for one action sequence.
    ``navigation``: the sensors' rates and the estimator with ``observe = "sensors"``
    (default: ``NavigationSpec()``, the camera at 25 Hz, the gyro at 100 Hz, an EKF), the
    noise the randomisation draws; on the six-DOF robot the pressure sensor and the IMU too
    (``navigation.pressure``, ``navigation.imu``, their mounts refused outside the hull:
    docs/control.md, "Depth sensing")."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, task: Task, config: Config | None = None,
                 control_period: float = CONTROL_PERIOD, *,
                 randomise: Randomisation | None = None, observe: str = "truth",
                 navigation: NavigationSpec | None = None, **task_fields: Any):
        if not isinstance(task, Task):
            raise TypeError(f"task: expected a foldfin.envs.Task (HeadingHold(), ...), got "
                            f"{task!r}")
        if config is not None and not isinstance(config, Config):
            raise TypeError(f"config: expected a foldfin Config (foldfin.get_config(...)), "
                            f"got {config!r}")
        if randomise is not None and not isinstance(randomise, Randomisation):
            raise TypeError(f"randomise: expected a foldfin.envs.Randomisation, got "
                            f"{randomise!r}")
        self.observe = check_observe(observe)
        if navigation is not None and not isinstance(navigation, NavigationSpec):
            raise TypeError(f"navigation: expected a foldfin.control.navigation."
                            f"NavigationSpec, got {navigation!r}")
        if navigation is not None and (observe != "sensors" or navigation.estimator == "ideal"):
            raise ValueError(f"navigation: needs observe='sensors' and an estimator other "
                             f"than ideal, got observe={observe!r}, estimator="
                             f"{navigation.estimator!r}")
        known = {f.name for f in dataclasses.fields(task)}
        for name in task_fields:
            if name not in known:
                raise ValueError(f"{name}: not a field of {type(task).__name__}; known: "
                                 f"{', '.join(sorted(known))}")
        self.task = dataclasses.replace(task, **task_fields) if task_fields else task
        self.config = self.task.default_config() if config is None else config
        self.task.check(self.config)
        if randomise is not None:
            randomise.check(self.config, observe)
        self.randomise = randomise
        self.navigation_spec = NavigationSpec() if navigation is None else navigation
        if observe == "sensors" and spatial(self.config):
            self.navigation_spec.check_mounts(self.config)
        self.navigation: Navigation = Ideal()
        """The episode's navigation (:class:`Ideal` when the agent observes the truth)."""
        self.control_period = check_control_period(control_period, self.config,
                                                   self.task.episode_time)
        self.max_steps = math.ceil(self.task.episode_time / control_period - STROKE_TOLERANCE)
        self.plant = Plant(self.config)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(len(self.task.action_names),),
                                           dtype=np.float32)
        self.observation_space = observation_space(self.task)
        self.state: Any = None
        """The task's episode state (replaced at every step)."""
        self.steps = 0

    def _truth(self) -> Observation:
        """The plant's observation, the six-DOF robot's with :func:`robot_observation`."""
        return robot_observation(self.plant) if self.plant.spatial else self.plant.observe()

    def _observe(self, o: Observation) -> np.ndarray:
        named = self.task.observation(self.state, self.navigation.estimate(o))
        return np.array([named[name] for name in self.task.OBS_NAMES], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.state, pose = self.task.initial(self.np_random)
        info: dict[str, Any] = {"t": 0.0}
        config = self.config
        if self.randomise is not None:
            drawn = self.randomise.draw(self.np_random)
            info["randomisation"] = drawn
            config = self.randomise.config(self.config, drawn)
            pose = self.randomise.pose(pose, drawn)
            if config is not self.plant.config:
                self.plant = Plant(config)
        self.plant.reset(pose_state(config, pose))
        if self.observe == "sensors":
            spec = self.navigation_spec if self.randomise is None else \
                self.randomise.navigation(self.navigation_spec, drawn)
            info["sensor_seed"] = int(self.np_random.integers(SEED_BOUND))
            self.navigation = Sensed(spec, config)
            self.navigation.reset(self.plant.t, self.plant.y, info["sensor_seed"])
        self.steps = 0
        return self._observe(self._truth()), info

    def _advance(self, t_next: float) -> bool:
        """Integrate to ``t_next`` (s), stopping at the sensors' instants to sample them."""
        plant, navigation = self.plant, self.navigation
        for t_sensor in navigation.instants(plant.t, t_next):
            if not plant.advance(t_sensor):
                return False
            navigation.sense(plant.t, plant.y)
        return plant.advance(t_next)

    def step(self, action):
        if self.state is None:
            raise ResetNeeded("step: call reset() before the first step")
        action = clip_action(action, self.task.action_names)
        commands = self.task.commands(action, self.plant.config)
        self.plant.set_amplitudes(commands.amplitude_l, commands.amplitude_r)
        if commands.depth is not None:
            self.plant.set_depth_commands(*commands.depth)
        self.steps += 1
        ok = self._advance(self.steps * self.control_period)
        o = self._truth()
        prev = self.state
        terms = self.task.reward(prev, o, action)
        self.state = self.task.transition(prev, o)
        outcome = self.task.terminal(self.state, o)
        info: dict[str, Any] = {**self.task.info(prev, o), "reward_terms": terms, "t": o.t}
        if outcome is not None:
            info["outcome"] = outcome
        terminated = outcome is not None
        if not ok:  # a failed integration ends the episode (never with the presets)
            terminated = True
            info["outcome"] = "failed"
            info["message"] = self.plant.message
        truncated = not terminated and self.steps >= self.max_steps
        return self._observe(o), total(terms), terminated, truncated, info
