"""Gymnasium vector envs: ``gym.make_vec`` batches the envs, human demos in the batched info.

Each sub-env of a vector env must be the single env of the same seed, byte for byte:
observations, human demo and flags; an autoreset brings the next episode's demo.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import baxter_imitate
from baxter_imitate.tasks.config import TaskConfig

gym.register_envs(baxter_imitate)
SIZE = 32
SEEDS = [11, 12]
STEPS = 3


def _singles(env_id: str):
    """Each seed's single env: reset, then STEPS steps holding its start pose."""
    runs = []
    for seed in SEEDS:
        env = gym.make(env_id, image_size=SIZE)
        obs, info = env.reset(seed=seed)
        frames, infos = [obs], [info]
        for _ in range(STEPS):
            obs, _, _, _, info = env.step(frames[0]["agent_pos"])
            frames.append(obs)
            infos.append(info)
        env.close()
        runs.append((frames, infos))
    return runs


def _assert_same(batched_obs: dict, batched_info: dict, singles, step: int) -> None:
    for i, (frames, infos) in enumerate(singles):
        obs, info = frames[step], infos[step]
        assert batched_obs["pixels"]["head"][i].tobytes() == obs["pixels"]["head"].tobytes()
        assert batched_obs["agent_pos"][i].tobytes() == obs["agent_pos"].tobytes()
        for key in ("reached", "is_success", "step"):
            assert batched_info[key][i] == info[key], (key, i, step)


@pytest.mark.parametrize(
    "env_id, mode", [("BaxterImitate/Pour-v1", "async"), ("BaxterImitate/Place-v0", "sync")]
)
def test_a_vector_env_is_its_single_envs_with_the_same_seeds(env_id, mode):
    singles = _singles(env_id)
    venv = gym.make_vec(env_id, num_envs=len(SEEDS), vectorization_mode=mode, image_size=SIZE,
                        max_episode_steps=STEPS)  # fmt: skip
    try:
        assert type(venv).__name__ == {"async": "AsyncVectorEnv", "sync": "SyncVectorEnv"}[mode]
        obs, info = venv.reset(seed=SEEDS)
        info_at_reset = info
        assert obs["pixels"]["head"].shape == (2, SIZE, SIZE, 3)
        assert obs["pixels"]["head"].dtype == np.uint8 and obs["agent_pos"].shape == (2, 16)
        # the human demos, batched: (num_envs, 200, H, W, 3) uint8, each its env's own
        assert info["human_demo"].shape == (2, 200, SIZE, SIZE, 3)
        assert info["human_demo"].dtype == np.uint8 and info["_human_demo"].all()
        for i, (_, infos) in enumerate(singles):
            assert info["human_demo"][i].tobytes() == infos[0]["human_demo"].tobytes()
            assert isinstance(info["task_config"][i], TaskConfig)
            assert info["task_config"][i] == infos[0]["task_config"]
        assert not np.array_equal(info["human_demo"][0], info["human_demo"][1])
        _assert_same(obs, info, singles, 0)
        start = obs["agent_pos"].copy()
        for step in range(1, STEPS + 1):
            obs, reward, terminated, truncated, info = venv.step(start)
            _assert_same(obs, info, singles, step)
            assert reward.shape == (2,) and not terminated.any()
            assert truncated.all() == (step == STEPS)
            assert "human_demo" not in info  # only a reset brings a demo
        # Gymnasium's default autoreset: the step after the last one resets the envs, and
        # the next episodes' demos come in that step's info
        first = info_at_reset["human_demo"]
        obs, _, _, truncated, info = venv.step(start)
        assert not truncated.any() and (info["step"] == 0).all() and info["_human_demo"].all()
        assert info["human_demo"].shape == first.shape
        assert not np.array_equal(info["human_demo"][0], first[0])  # the next person
        assert all(isinstance(c, TaskConfig) for c in info["task_config"])
    finally:
        venv.close()
