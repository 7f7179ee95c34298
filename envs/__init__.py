"""Gymnasium environments of baxter-imitate, registered as ``BaxterImitate/<Task>-v<N>``.

``import baxter_imitate`` registers them, and so does Gymnasium itself through the
``gymnasium.envs`` entry point; ``gym.register_envs(baxter_imitate)`` works as it does for
Gymnasium-Robotics.
"""

from __future__ import annotations

import gymnasium as gym
from baxter_imitate.envs.base import BaxterImitateEnv
from baxter_imitate.envs.close_book_v1 import CloseBookEnvV1
from baxter_imitate.envs.drop_v1 import DropEnvV1
from baxter_imitate.envs.pick_v1 import PickEnvV1
from baxter_imitate.envs.place_v0 import PlaceEnv
from baxter_imitate.envs.place_v1 import PlaceEnvV1
from baxter_imitate.envs.pour_v0 import PourEnv
from baxter_imitate.envs.pour_v1 import PourEnvV1
from baxter_imitate.envs.press_v1 import PressEnvV1
from baxter_imitate.envs.pull_v1 import PullEnvV1
from baxter_imitate.envs.push_two_hands_v1 import PushTwoHandsEnvV1
from baxter_imitate.envs.push_v1 import PushEnvV1
from baxter_imitate.envs.rotate_v1 import RotateEnvV1
from baxter_imitate.envs.stack_v1 import StackEnvV1

from baxter_imitate.tasks.registry import TASKS, latest_env_id
from baxter_imitate.tasks.sim import EPISODE_STEPS as MAX_EPISODE_STEPS  # 20 s at 10 Hz

ENVS = {
    "BaxterImitate/Pour-v0": "baxter_imitate.envs.pour_v0:PourEnv",
    "BaxterImitate/Place-v0": "baxter_imitate.envs.place_v0:PlaceEnv",
    "BaxterImitate/Pour-v1": "baxter_imitate.envs.pour_v1:PourEnvV1",
    "BaxterImitate/Place-v1": "baxter_imitate.envs.place_v1:PlaceEnvV1",
    "BaxterImitate/Pick-v1": "baxter_imitate.envs.pick_v1:PickEnvV1",
    "BaxterImitate/Stack-v1": "baxter_imitate.envs.stack_v1:StackEnvV1",
    "BaxterImitate/Push-v1": "baxter_imitate.envs.push_v1:PushEnvV1",
    "BaxterImitate/Pull-v1": "baxter_imitate.envs.pull_v1:PullEnvV1",
    "BaxterImitate/Rotate-v1": "baxter_imitate.envs.rotate_v1:RotateEnvV1",
    "BaxterImitate/Drop-v1": "baxter_imitate.envs.drop_v1:DropEnvV1",
    "BaxterImitate/Press-v1": "baxter_imitate.envs.press_v1:PressEnvV1",
    "BaxterImitate/CloseBook-v1": "baxter_imitate.envs.close_book_v1:CloseBookEnvV1",
    "BaxterImitate/PushTwoHands-v1": "baxter_imitate.envs.push_two_hands_v1:PushTwoHandsEnvV1",
}
# the newest version of every task's env, in the registry's task order
LATEST_IDS = {task: latest_env_id(task) for task in TASKS}

__all__ = [
    "ENVS",
    "LATEST_IDS",
    "MAX_EPISODE_STEPS",
    "BaxterImitateEnv",
    "CloseBookEnvV1",
    "DropEnvV1",
    "PlaceEnv",
    "PickEnvV1",
    "PlaceEnvV1",
    "PourEnv",
    "PourEnvV1",
    "PressEnvV1",
    "PullEnvV1",
    "PushEnvV1",
    "PushTwoHandsEnvV1",
    "RotateEnvV1",
    "StackEnvV1",
    "register_envs",
]


def register_envs() -> None:
    """Register every environment id with Gymnasium (idempotent)."""
    for env_id, entry_point in ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, max_episode_steps=MAX_EPISODE_STEPS)
