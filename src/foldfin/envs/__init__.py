"""Gymnasium environments of the robot (issue 10; the optional extra ``pip install -e
".[gym]"``). Importing this package registers

* ``foldfin/HeadingHold-v0`` -- hold random target headings (:class:`HeadingHoldEnv`);
* ``foldfin/SwimToTarget-v0`` -- reach a point of a 3 m x 2 m tank (:class:`SwimToTargetEnv`);
* ``foldfin/PathFollow-v0`` -- follow a random waypoint course (:class:`PathFollowEnv`);

each with a native vector environment for ``gymnasium.make_vec`` (:class:`FinVectorEnv`).
Spaces, rewards, termination and truncation: ``docs/control.md``, "Environments".

Layer 11 (beside ``cli``, which never imports it): imports ``control`` and below.
"""

from gymnasium.envs.registration import register, registry

from foldfin.envs.env import CONTROL_PERIOD as CONTROL_PERIOD
from foldfin.envs.env import FinEnv as FinEnv
from foldfin.envs.env import HeadingHoldEnv as HeadingHoldEnv
from foldfin.envs.env import PathFollowEnv as PathFollowEnv
from foldfin.envs.env import SwimToTargetEnv as SwimToTargetEnv
from foldfin.envs.env import amplitudes_of as amplitudes_of
from foldfin.envs.tasks import HeadingHold as HeadingHold
from foldfin.envs.tasks import PathFollow as PathFollow
from foldfin.envs.tasks import SwimToTarget as SwimToTarget
from foldfin.envs.vector import FinVectorEnv as FinVectorEnv

__all__ = ["CONTROL_PERIOD", "ENV_IDS", "FinEnv", "FinVectorEnv", "HeadingHold",
           "HeadingHoldEnv", "PathFollow", "PathFollowEnv", "SwimToTarget", "SwimToTargetEnv",
           "amplitudes_of"]

ENV_IDS = {"foldfin/HeadingHold-v0": ("HeadingHoldEnv", "heading_hold_vector"),
           "foldfin/SwimToTarget-v0": ("SwimToTargetEnv", "swim_to_target_vector"),
           "foldfin/PathFollow-v0": ("PathFollowEnv", "path_follow_vector")}
"""The registered ids, with their single and vector entry points."""

for _id, (_single, _vector) in ENV_IDS.items():
    if _id not in registry:
        register(id=_id, entry_point=f"foldfin.envs.env:{_single}",
                 vector_entry_point=f"foldfin.envs.vector:{_vector}")
