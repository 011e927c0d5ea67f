"""Every constructor argument of the environments, given a bad value, is refused in one line
naming it (TypeError for a wrong type, ValueError for a bad value), before any plant is built;
stepping before reset and a bad batch of actions are refused before anything is stepped."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from hypothesis import given, settings
from hypothesis import strategies as st

from foldfin.config.presets import get_config
from foldfin.control.guidance import Tank
from foldfin.control.navigation import NavigationSpec
from foldfin.envs import FinEnv, FinVectorEnv, HeadingHold, PathFollow, Randomisation, SwimToTarget
from foldfin.envs.env import MAX_CONTROL_PERIOD
from foldfin.envs.randomisation import FIELDS
from foldfin.envs.tasks import MAX_WAYPOINTS, SPACING_COVER, TASKS
from foldfin.envs.vector import MAX_ENVS

BAD = {
    "float": [math.nan, math.inf, -math.inf, -1.0, -1, "1.0", None, True, [1.0]],
    "int": [0, -1, MAX_WAYPOINTS + 1, 10**30, 1.5, 2.0, "3", None, True],
    "Tank": ["tank", ((0.0, 3.0), (0.0, 2.0)), None, 3.0],
    "bool": [1, 0, 1.0, "True", None],
    "str": [1, None, True, ("tilt",), b"tilt", "rudder", "Tilt"],
}
"""Values each kind of task field must refuse (an int field refuses a float, even 2.0)."""

CASES = [(task, f.name, value) for task in TASKS for f in dataclasses.fields(task)
         for value in BAD[f.type]]


def _one_line(info, name: str) -> None:
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{name}: "), text


@pytest.mark.parametrize(("task", "name", "value"), CASES,
                         ids=[f"{t.__name__}.{n}={v!r}" for t, n, v in CASES])
def test_every_task_field_refuses_a_bad_value_by_name(task, name, value):
    with pytest.raises((TypeError, ValueError)) as info:
        task(**{name: value})
    _one_line(info, name)
    with pytest.raises((TypeError, ValueError)) as info:  # gym.make(id, name=value)'s path
        FinEnv(task(), **{name: value})
    _one_line(info, name)


def test_every_field_of_every_task_is_covered():
    kinds = {f.type for task in TASKS for f in dataclasses.fields(task)}
    assert kinds <= set(BAD), kinds  # a field of a new kind needs its bad values here


@pytest.mark.parametrize("task", TASKS, ids=lambda t: t.__name__)
def test_an_episode_time_of_zero_is_refused(task):
    with pytest.raises(ValueError) as info:
        task(episode_time=0.0)
    _one_line(info, "episode_time")


@pytest.mark.parametrize("task", [SwimToTarget, PathFollow], ids=lambda t: t.__name__)
@pytest.mark.parametrize("margin", [1.0, 1.5, 10.0])  # the tank is 2 m wide: half is 1 m
def test_a_margin_that_leaves_no_room_in_the_tank_is_refused(task, margin):
    with pytest.raises(ValueError) as info:
        task(margin=margin)
    _one_line(info, "margin")
    assert "leaves no room" in str(info.value)


@pytest.mark.parametrize("spacing", [0.82, 2.0, 5.0])  # the bound is 0.813 m by default
def test_a_spacing_the_tank_cannot_fit_is_refused(spacing):
    with pytest.raises(ValueError) as info:
        PathFollow(spacing=spacing)
    _one_line(info, "spacing")


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(width=st.floats(0.3, 10.0), height=st.floats(0.3, 10.0),
       margin_share=st.floats(0.0, 0.45), spacing_share=st.floats(0.5, 1.0),
       seed=st.integers(0, 2**32 - 1))
def test_every_accepted_path_task_draws_its_course(width, height, margin_share,
                                                    spacing_share, seed):
    # the spacing bound is sound: at up to the bound itself, a course is always drawn
    # (within MAX_DRAWS per waypoint, else RuntimeError), every waypoint spacing m from the
    # one before
    margin = margin_share * min(width, height)
    inner = (width - 2 * margin) * (height - 2 * margin)
    spacing = spacing_share * math.sqrt(SPACING_COVER * inner / math.pi)
    task = PathFollow(tank=Tank((0.0, width), (0.0, height)), margin=margin, spacing=spacing,
                      n_waypoints=5)
    state, _ = task.initial(np.random.default_rng(seed))
    points = state.route.points
    assert len(points) == 6
    assert all(math.dist(a, b) >= spacing for a, b in zip(points, points[1:]))


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"task": "HeadingHold"}, "task"),
    ({"task": HeadingHold, "config": None}, "task"),  # the class, not an instance
    ({"config": "paper"}, "config"),
    ({"config": {"preset": "paper"}}, "config"),
    ({"control_period": math.nan}, "control_period"),
    ({"control_period": math.inf}, "control_period"),
    ({"control_period": 0.0}, "control_period"),
    ({"control_period": -0.1}, "control_period"),
    ({"control_period": 1e-9}, "control_period"),   # below the solver's step
    ({"control_period": 1e9}, "control_period"),
    ({"control_period": MAX_CONTROL_PERIOD * 1.01, "episode_time": 1e6}, "control_period"),
    ({"control_period": 31.0}, "control_period"),   # beyond HeadingHold's 30 s episode
    ({"control_period": "0.1"}, "control_period"),
    ({"control_period": None}, "control_period"),
    ({"control_period": True}, "control_period"),
    ({"randomise": {"C_d": (0.7, 1.3)}}, "randomise"),  # a dict, not a Randomisation
    ({"randomise": "C_d"}, "randomise"),
    ({"observe": "camera"}, "observe"),
    ({"observe": None}, "observe"),
    ({"observe": 1}, "observe"),
    ({"navigation": "ekf", "observe": "sensors"}, "navigation"),
    ({"navigation": NavigationSpec()}, "navigation"),  # the truth needs no sensors
    ({"navigation": NavigationSpec(estimator="ideal"), "observe": "sensors"}, "navigation"),
    ({"randomise": Randomisation(current_speed=(0.0, 0.05))}, "randomise.current_speed"),
    ({"randomise": Randomisation(current_direction=0.5)}, "randomise.current_direction"),
    ({"randomise": Randomisation(gyro_noise=0.05)}, "randomise.gyro_noise"),  # with truth
    ({"randomise": Randomisation(latency=0.05)}, "randomise.latency"),
])
def test_every_env_argument_refuses_a_bad_value_by_name(kwargs, name):
    kwargs = {"task": HeadingHold(), **kwargs}
    with pytest.raises((TypeError, ValueError)) as info:
        FinEnv(**kwargs)
    _one_line(info, name)


RANGE_BAD = [math.nan, math.inf, (0.0, math.inf), (1.3, 0.7), "1.0", True, [1.0],
             (1.0, 2.0, 3.0), ("0.7", 1.3), (1.0, None)]
"""Values every range field of a Randomisation refuses (a reversed pair among them)."""

RANGE_OUT = {"C_M": (0.0, 1.0), "C_d": (-0.1, 1.0), "C_D": 0.0, "C_L": (1.0, -1.0),
             "C_a": -1.0, "current_speed": (-0.01, 0.05), "current_direction": (0.0, 7.0),
             "camera_position_noise": -0.01, "camera_heading_noise": (0.0, 4.0),
             "gyro_noise": -1e-9, "dropout": (0.0, 1.0), "latency": (0.0, 2.0),
             "start_heading": (-4.0, 0.0), "depth_noise": -0.001, "accel_noise": -1e-9}
"""One value outside each field's bounds (a factor must be > 0, a probability below 1, an
angle within +-pi or +-2 pi, a latency at most MAX_LATENCY, a noise at least 0; the start
offsets and the pressure bias have none)."""

RANGE_CASES = [(name, value) for name in FIELDS for value in RANGE_BAD] + \
    list(RANGE_OUT.items())


@pytest.mark.parametrize(("name", "value"), RANGE_CASES,
                         ids=[f"{n}={v!r}" for n, v in RANGE_CASES])
def test_every_randomisation_range_refuses_a_bad_value_by_name(name, value):
    with pytest.raises((TypeError, ValueError)) as info:
        Randomisation(**{name: value})
    _one_line(info, f"randomise.{name}")


@pytest.mark.parametrize("kind", ["vortex", "none", "Uniform", 1])
def test_a_randomised_current_must_have_a_speed_and_a_direction(kind):
    with pytest.raises(ValueError) as info:
        Randomisation(current=kind)
    _one_line(info, "randomise.current")


def test_a_range_is_a_number_or_a_pair_and_kept_as_a_pair():
    r = Randomisation(C_d=[0.7, 1.3], gyro_noise=0.05, start_x=-1)
    assert (r.C_d, r.gyro_noise, r.start_x) == ((0.7, 1.3), (0.05, 0.05), (-1.0, -1.0))
    assert set(RANGE_OUT) | {"start_x", "start_y", "depth_bias"} == set(FIELDS)  # every field tried


def test_the_longest_control_period_is_taken():
    env = FinEnv(HeadingHold(episode_time=120.0), control_period=MAX_CONTROL_PERIOD)
    assert env.max_steps == 2


@pytest.mark.parametrize("name", ["num_envs", "workers"])
@pytest.mark.parametrize("value", [0, -1, MAX_ENVS + 1, 10**30, 1.5, 2.0, "2", True])
def test_the_vector_env_refuses_a_bad_count_by_name(name, value):
    kwargs = {"num_envs": 2, "workers": 1, "task": HeadingHold(), name: value}
    with pytest.raises((TypeError, ValueError)) as info:
        FinVectorEnv(**kwargs)
    _one_line(info, name)


def test_stepping_before_reset_is_refused():
    env = FinEnv(HeadingHold())
    with pytest.raises(ResetNeeded, match="call reset"):
        env.step(np.zeros(2, dtype=np.float32))
    vec = FinVectorEnv(2, workers=1, task=HeadingHold())
    with pytest.raises(ResetNeeded, match="call reset"):
        vec.step(np.zeros((2, 2), dtype=np.float32))
    vec.close()


@pytest.mark.parametrize(("actions", "needle"), [
    (np.zeros(2), "actions: expected shape (3, 2)"),
    (np.zeros(6), "actions: expected shape (3, 2)"),
    (np.zeros((3, 3)), "actions: expected shape (3, 2)"),
    (np.zeros((2, 2)), "actions: expected shape (3, 2)"),
    (np.zeros((4, 2)), "actions: expected shape (3, 2)"),
    ([[0, 1], [0, 1], ["a", 1]], "actions: expected an array of shape (3, 2)"),
    ([[0, 1], [0, 1], [0, math.nan]], "actions[2]: expected 2 finite numbers"),
    ([[0, 1], [math.inf, 1], [0, 1]], "actions[1]: expected 2 finite numbers"),
])
def test_a_bad_batch_of_actions_is_refused_before_any_env_steps(actions, needle):
    vec = FinVectorEnv(3, workers=1, task=HeadingHold())
    vec.reset(seed=0)
    before = [(env.steps, env.plant.t, env.state) for env in vec.envs]
    with pytest.raises(ValueError) as info:
        vec.step(actions)
    assert "\n" not in str(info.value) and needle in str(info.value), str(info.value)
    assert [(env.steps, env.plant.t, env.state) for env in vec.envs] == before
    obs, *_ = vec.step(np.zeros((3, 2)))  # and it steps on afterwards
    assert obs.shape == (3, 5) and all(env.steps == 1 for env in vec.envs)
    vec.close()


def test_a_config_is_taken_as_given():
    config = get_config("paper", "T2")
    assert FinEnv(HeadingHold(), config=config).config is config


def test_without_gymnasium_the_import_names_the_extra():
    import subprocess
    import sys
    code = ("import sys; sys.modules['gymnasium'] = None\n"
            "try:\n    import foldfin.envs\nexcept ImportError as exc:\n    print(exc)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert 'pip install -e ".[gym]"' in out, out
