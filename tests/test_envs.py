import dataclasses
import hashlib
import json
import re

import gymnasium as gym
import numpy as np
import pytest
from baxter_imitate.envs import ENVS
from gymnasium.utils.env_checker import check_env

import baxter_imitate
from baxter_imitate.tasks import success
from baxter_imitate.tasks.config import TaskConfig
from baxter_imitate.world import human

gym.register_envs(baxter_imitate)
ENV_IDS = sorted(env_id for env_id in gym.registry if env_id.startswith("BaxterImitate/"))
SMALL = {"image_size": 64}


def _make(env_id, **kwargs):
    return gym.make(env_id, **{**SMALL, **kwargs})


def _assert_same(a, b, path="obs"):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for key in a:
            _assert_same(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), path
    else:
        assert a == b, path


def test_every_env_is_registered_with_a_step_limit():
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == 200
    assert set(ENV_IDS) == set(ENVS)
    old = {f"BaxterImitate/{t}-v0" for t in ("Pour", "Place")}
    new = (
        "Pour",
        "Place",
        "Pick",
        "Stack",
        "Push",
        "Pull",
        "Rotate",
        "Drop",
        "Press",
        "CloseBook",
        "PushTwoHands",
    )
    assert set(ENVS) == old | {f"BaxterImitate/{t}-v1" for t in new}


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env(env_id):
    env = _make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_actions_same_observations_and_infos(env_id):
    runs = []
    for _ in range(2):
        env = _make(env_id)
        obs, info = env.reset(seed=7)
        env.action_space.seed(3)
        trace = [(obs, {k: v for k, v in info.items() if k != "task_config"})]
        for _ in range(3):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            trace.append((obs, info, reward, terminated, truncated))
        runs.append((trace, env.unwrapped.task_config))
        env.close()
    assert runs[0][1] == runs[1][1]
    for a, b in zip(runs[0][0], runs[1][0], strict=True):
        for x, y in zip(a, b, strict=True):
            _assert_same(x, y)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observations_lie_in_their_spaces_and_share_no_memory(env_id):
    env = _make(env_id, cameras=("head", "third_person"))
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert set(obs["pixels"]) == {"head", "third_person"}
    demo = info["human_demo"]
    assert demo.shape == (200, 64, 64, 3) and demo.dtype == np.uint8
    assert isinstance(info["task_config"], TaskConfig)
    assert info["is_success"] is False
    obs2, *_ = env.step(obs["agent_pos"])
    assert env.observation_space.contains(obs2)
    assert not np.shares_memory(obs["pixels"]["head"], obs2["pixels"]["head"])
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_bad_actions_raise_value_error(env_id):
    env = _make(env_id)
    obs, _ = env.reset(seed=0)
    action = obs["agent_pos"].copy()
    with pytest.raises(ValueError, match="shape"):
        env.step(action[:14])
    action[3] = np.nan
    with pytest.raises(ValueError, match="left_e1=nan"):
        env.step(action)
    action[3] = np.inf
    with pytest.raises(ValueError, match="non-finite"):
        env.step(action)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_out_of_limit_targets_are_clipped(env_id):
    env = _make(env_id)
    obs, _ = env.reset(seed=0)
    action = np.full(16, 100.0, dtype=np.float32)
    obs, *_ = env.step(action)
    assert env.observation_space["agent_pos"].contains(obs["agent_pos"])
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_to_a_saved_configuration_reproduces_the_episode(env_id):
    env = _make(env_id)
    obs, info = env.reset(seed=11)
    saved = info["task_config"].to_json()
    env.reset(seed=5)  # something else in between
    for given in (saved, TaskConfig.from_json(saved), TaskConfig.from_json(saved).to_dict()):
        obs2, info2 = env.reset(seed=11, options={"task_config": given})
        _assert_same(obs, obs2)
        assert np.array_equal(info["human_demo"], info2["human_demo"])
        assert info2["task_config"] == info["task_config"]
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"config": saved})
    env.close()


def test_wrong_task_config_and_kwargs_are_rejected():
    env = _make("BaxterImitate/Pour-v0")
    _, info = _make("BaxterImitate/Place-v0").reset(seed=0)
    with pytest.raises(ValueError, match="runs the 'pour' task"):
        env.reset(options={"task_config": info["task_config"]})
    with pytest.raises(ValueError, match="cameras"):
        gym.make("BaxterImitate/Pour-v0", cameras=("wrist",))
    with pytest.raises(ValueError, match="object_set"):
        gym.make("BaxterImitate/Pour-v0", object_set="test")


# sha256 of the Pour-v1 task_config JSON after reset(seed=3), from before person sets
# existed: the default (train) person set must sample exactly what it did.
POUR_V1_SEED_3_CONFIG_SHA256 = "2ee312b510f7bead74ff7a61a8e9d5e7c20d9c4c08c3019e05900d6a138ffa2b"


def test_person_set_train_is_the_default_and_unchanged():
    runs = {}
    for kwargs in ({}, {"person_set": "train"}):
        env = _make("BaxterImitate/Pour-v1", **kwargs)
        obs, info = env.reset(seed=3)
        runs[len(kwargs)] = (obs, info)
        assert env.unwrapped.person_set == "train"
        env.close()
    (obs, info), (obs2, info2) = runs[0], runs[1]
    _assert_same(obs, obs2)
    assert info["human_demo"].tobytes() == info2["human_demo"].tobytes()
    text = info["task_config"].to_json()
    assert hashlib.sha256(text.encode()).hexdigest() == POUR_V1_SEED_3_CONFIG_SHA256
    assert info2["task_config"].to_json() == text


def test_person_set_novel_draws_another_person_and_replays_from_its_config():
    train = _make("BaxterImitate/Place-v1")
    env = _make("BaxterImitate/Place-v1", person_set="novel")
    _, info_train = train.reset(seed=4)
    obs, info = env.reset(seed=4)
    config = info["task_config"]
    assert config.person_set == "novel" and "person_set" in json.loads(config.to_json())
    lo, hi = human.SAMPLED_STATURE_RANGE
    assert not lo <= config.human.height <= hi
    # The same objects and places as the train person's episode; only the person differs.
    assert (
        dataclasses.replace(config, human=info_train["task_config"].human, person_set="train")
        == info_train["task_config"]
    )
    assert info["human_demo"].tobytes() != info_train["human_demo"].tobytes()
    # A train env given the novel configuration replays the novel episode.
    obs2, info2 = train.reset(seed=4, options={"task_config": config.to_json()})
    _assert_same(obs, obs2)
    assert info2["task_config"] == config
    assert info2["human_demo"].tobytes() == info["human_demo"].tobytes()
    env.close()
    train.close()
    with pytest.raises(ValueError, match=r"person_set must be one of \('train', 'novel', "):
        gym.make("BaxterImitate/Pour-v1", person_set="test")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_render_gives_a_larger_pretty_view(env_id):
    env = _make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_docstring_sections_and_thresholds(env_id):
    doc = gym.spec(env_id).entry_point
    module, name = doc.split(":")
    cls = getattr(__import__(module, fromlist=[name]), name)
    for section in (
        "Description:",
        "Observation Space:",
        "Action Space:",
        "Success:",
        "Version History:",
    ):
        assert section in cls.__doc__, section
    cm = {int(m) for m in re.findall(r"within (\d+) cm", cls.__doc__)}
    thresholds = {success.REACH_RADIUS, success.DROP_RADIUS, success.GOAL_RADIUS}
    assert thresholds == {0.05}
    if "Pick" in env_id:
        assert cm == set() and f"{round(success.LIFT_HEIGHT * 100)} cm above" in cls.__doc__
    elif "Rotate" in env_id:
        assert cm == {5} and f"{round(np.rad2deg(success.TURN_ANGLE))} degrees or more" in (
            " ".join(cls.__doc__.split())
        )
    elif "CloseBook" in env_id:
        assert cm == set() and f"within {round(np.rad2deg(success.CLOSED_ANGLE))} degrees" in (
            " ".join(cls.__doc__.split())
        )
    elif "Press" in env_id:
        assert cm == set() and f"{round(success.PRESS_DEPTH * 1000)} mm below" in cls.__doc__
    elif "Stack" in env_id:
        assert cm == {5, round(success.STACK_TOLERANCE * 100)}
    else:
        assert cm == {5}
    if "Pour" in env_id:
        assert f"{round(np.rad2deg(success.POUR_ANGLE))} degrees" in cls.__doc__
