"""Gymnasium environments of the robot (the optional extra ``pip install -e ".[gym]"``).
Importing this package registers

* ``foldfin/HeadingHold-v0`` -- hold random target headings (:class:`HeadingHold`);
* ``foldfin/SwimToTarget-v0`` -- reach a point of a 3 m x 2 m tank (:class:`SwimToTarget`);
* ``foldfin/PathFollow-v0`` -- follow a random waypoint course (:class:`PathFollow`);
* ``foldfin/DepthHold-v0`` -- hold a random depth on the six-DOF robot (:class:`DepthHold`);

each :class:`FinEnv` with its task as ``kwargs``, and :class:`FinVectorEnv` as the native
vector environment of ``gymnasium.make_vec``. Spaces, rewards, termination and truncation:
``docs/control.md``, "Environments"; domain randomisation (:class:`Randomisation`) and the
sensed observation (``observe = "sensors"``): "Environments for sim-to-real".

Layer 11 (beside ``cli``, which never imports it): imports ``control`` and below.
"""

try:
    from gymnasium.envs.registration import register, registry
except ImportError:
    raise ImportError('foldfin.envs needs Gymnasium: pip install -e ".[gym]" '
                      '(gymnasium >= 1.0)') from None

from foldfin.envs.env import CONTROL_PERIOD as CONTROL_PERIOD
from foldfin.envs.env import FinEnv as FinEnv
from foldfin.envs.env import amplitudes_of as amplitudes_of
from foldfin.envs.randomisation import Randomisation as Randomisation
from foldfin.envs.tasks import DepthHold as DepthHold
from foldfin.envs.tasks import HeadingHold as HeadingHold
from foldfin.envs.tasks import PathFollow as PathFollow
from foldfin.envs.tasks import SwimToTarget as SwimToTarget
from foldfin.envs.tasks import Task as Task
from foldfin.envs.vector import FinVectorEnv as FinVectorEnv

__all__ = ["CONTROL_PERIOD", "ENV_IDS", "DepthHold", "FinEnv", "FinVectorEnv", "HeadingHold",
           "PathFollow", "Randomisation", "SwimToTarget", "Task", "amplitudes_of"]

ENV_IDS: dict[str, Task] = {"foldfin/HeadingHold-v0": HeadingHold(),
                            "foldfin/SwimToTarget-v0": SwimToTarget(),
                            "foldfin/PathFollow-v0": PathFollow(),
                            "foldfin/DepthHold-v0": DepthHold()}
"""The registered ids, with the task (default parameters) each runs."""

for _id, _task in ENV_IDS.items():
    if _id not in registry:
        register(id=_id, entry_point="foldfin.envs.env:FinEnv",
                 vector_entry_point="foldfin.envs.vector:FinVectorEnv",
                 kwargs={"task": _task})
