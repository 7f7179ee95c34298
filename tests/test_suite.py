"""The dm_env interface (baxter_imitate.suite) against the Gymnasium envs it wraps.

Cost: a reset records a human demo (1-2 s), except that the env keeps recent demos in a
process cache; every env here is seeded, so the episodes repeat across tests and most resets
are cache hits.
"""

import unittest
import warnings

import dm_env
import gymnasium as gym
import numpy as np
import pytest
from dm_env import specs, test_utils

from baxter_imitate import suite
from baxter_imitate.world import robot

SIZE = 32


class TestPourSuite(test_utils.EnvironmentTestMixin, unittest.TestCase):
    """dm_env's own contract tests, on seeded episodes shortened to 3 steps so that the
    longer action sequence crosses LAST -> FIRST (3 distinct episodes in all)."""

    def make_object_under_test(self):
        return suite.load("pour", image_size=SIZE, seed=0, max_episode_steps=3)

    def make_action_sequence(self):
        spec = self.environment.action_spec()
        rng = np.random.default_rng(0)
        for _ in range(4):  # MID, MID, LAST, FIRST
            yield rng.uniform(spec.minimum, spec.maximum).astype(spec.dtype)


def _gym_obs_bytes(obs):
    return obs["pixels"]["head"].tobytes(), obs["agent_pos"].tobytes()


def _dm_obs_bytes(observation):
    return observation["pixels/head"].tobytes(), observation["agent_pos"].tobytes()


def test_newest_version_and_errors():
    versions = suite.registered_versions("pour")
    assert 0 in versions
    assert suite.env_id("pour") == f"BaxterImitate/Pour-v{max(versions)}"
    assert suite.env_id("place", 0) == "BaxterImitate/Place-v0"
    with warnings.catch_warnings():  # Gymnasium warns that v0 is not the newest version
        warnings.simplefilter("ignore")
        old = suite.load("place", version=0, image_size=SIZE)
    assert old.gym_env.spec.id == "BaxterImitate/Place-v0"
    old.close()
    with pytest.raises(ValueError, match="registered versions"):
        suite.env_id("pour", 99)
    with pytest.raises(ValueError, match="task must be"):
        suite.load("stir")


def test_specs_match_gym_spaces():
    env = suite.load("pour", image_size=SIZE, cameras=("head", "third_person"))
    try:
        action = env.action_spec()
        space = env.gym_env.action_space
        assert isinstance(action, specs.BoundedArray)
        assert action.shape == (16,) and action.dtype == np.float32
        np.testing.assert_array_equal(action.minimum, space.low)
        np.testing.assert_array_equal(action.maximum, space.high)
        obs_spec = env.observation_spec()
        assert list(obs_spec) == [
            "pixels/head",
            "pixels/third_person",
            "agent_pos",
            "reached",
            "poured",
            "is_success",
            "beads_in_target",
        ]
        assert all(spec.name == name for name, spec in obs_spec.items())
        assert obs_spec["pixels/head"].shape == (SIZE, SIZE, 3)
        assert obs_spec["pixels/head"].dtype == np.uint8
        agent = env.gym_env.observation_space["agent_pos"]
        assert obs_spec["agent_pos"].dtype == np.float32
        np.testing.assert_array_equal(obs_spec["agent_pos"].minimum, agent.low)
        np.testing.assert_array_equal(obs_spec["agent_pos"].maximum, agent.high)
        assert obs_spec["is_success"].shape == () and obs_spec["is_success"].dtype == bool
    finally:
        env.close()
    place = suite.load("place", image_size=SIZE)
    assert list(place.observation_spec())[-3:] == ["reached", "dropped", "is_success"]
    place.close()


def test_same_seed_same_episodes_as_gym():
    """Two episodes (seeded first reset, then an unseeded one) are byte-identical."""
    env = suite.load("pour", image_size=SIZE, seed=0)
    ref = gym.make(suite.env_id("pour"), image_size=SIZE)  # the newest version, as load picks
    try:
        for episode in range(2):
            ts = env.reset()
            obs, info = ref.reset(seed=0 if episode == 0 else None)
            assert ts.first() and ts.reward is None and ts.discount is None
            assert _dm_obs_bytes(ts.observation) == _gym_obs_bytes(obs)
            assert env.human_demo.tobytes() == info["human_demo"].tobytes()
            assert env.task_config == info["task_config"]
            hold = obs["agent_pos"]
            assert env.physics is not None  # building the view must not perturb the episode
            for _ in range(3):
                ts = env.step(hold)
                obs, reward, _, _, info = ref.step(hold)
                assert ts.mid() and ts.discount == 1.0 and ts.reward == reward
                assert _dm_obs_bytes(ts.observation) == _gym_obs_bytes(obs)
                for flag in ("reached", "poured", "is_success", "beads_in_target"):
                    assert ts.observation[flag] == info[flag]
            sim, ref_sim = env.gym_env.unwrapped.sim, ref.unwrapped.sim
            assert sim.data.qpos.tobytes() == ref_sim.data.qpos.tobytes()
    finally:
        env.close()
        ref.close()


def test_reset_to_replays_a_configuration():
    env = suite.load("pour", image_size=SIZE, seed=0)
    try:
        first = env.reset()
        config, demo = env.task_config, env.human_demo
        again = env.reset_to(config, seed=0)
        assert again.first()
        assert env.task_config == config
        assert env.human_demo.tobytes() == demo.tobytes()
        assert _dm_obs_bytes(again.observation) == _dm_obs_bytes(first.observation)
        replay = env.reset_to(config.to_json(), demo_seed=5)
        assert replay.first() and env.task_config == config
    finally:
        env.close()


def test_person_set_passes_through_to_the_env():
    env = suite.load("place", image_size=SIZE, seed=0, person_set="novel")
    try:
        env.reset()
        assert env.task_config.person_set == "novel"
    finally:
        env.close()
    with pytest.raises(ValueError, match="person_set must be one of"):
        suite.load("place", image_size=SIZE, person_set="test")


def test_physics_shares_live_data_and_named_indexing():
    env = suite.load("pour", image_size=SIZE, seed=0)
    try:
        with pytest.raises(RuntimeError, match="reset"):
            _ = env.physics
        ts = env.reset()
        sim = env.gym_env.unwrapped.sim
        physics = env.physics
        assert physics.data.ptr is sim.data
        assert physics.model.ptr is sim.model
        assert env.physics is physics  # one view per episode
        agent_pos = ts.observation["agent_pos"]
        np.testing.assert_allclose(physics.named.data.qpos["left_s0"], agent_pos[0], atol=1e-6)
        for i, name in enumerate(robot.ARM_JOINTS):  # no prefix on Baxter's joint names
            np.testing.assert_allclose(physics.named.data.qpos[name], agent_pos[i], atol=1e-6)
        ts = env.step(agent_pos)
        np.testing.assert_allclose(
            physics.named.data.qpos["right_s0"], ts.observation["agent_pos"][7], atol=1e-6
        )
        # a write through dm_control is seen by the gym env's data, and the other way round
        physics.named.data.qvel["left_s0"] = 0.125
        assert sim.data.qvel[sim.model.joint("left_s0").dofadr[0]] == 0.125
        sim.data.qvel[sim.model.joint("left_s0").dofadr[0]] = -0.5
        assert physics.named.data.qvel["left_s0"][0] == -0.5
        env.reset()  # a new episode composes a new model: a new Physics
        assert env.physics is not physics
        assert env.physics.data.ptr is env.gym_env.unwrapped.sim.data
    finally:
        env.close()


def test_last_at_max_episode_steps_then_first():
    env = suite.load("place", image_size=SIZE, seed=0)
    try:
        ts = env.reset()
        hold = ts.observation["agent_pos"]
        types = [env.step(hold).step_type for _ in range(200)]
        assert types[:-1] == [dm_env.StepType.MID] * 199
        assert types[-1] == dm_env.StepType.LAST
        last = env.step(hold)  # the step after LAST starts the next episode
        assert last.first() and last.reward is None
        assert env.step(hold).mid()
    finally:
        env.close()


def test_truncation_discount():
    env = suite.load("place", image_size=SIZE, seed=0, max_episode_steps=2)
    try:
        hold = env.reset().observation["agent_pos"]
        assert env.step(hold).mid()
        ts = env.step(hold)
        assert ts.last() and ts.discount == 1.0 and ts.reward in (0.0, 1.0)
    finally:
        env.close()
