"""The hierarchical policy in the envs: full episodes, sub-goals, sizes, checkpoints, video."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from baxter_imitate.policies.goal_generator import GoalGenerator, GoalGeneratorConfig
from baxter_imitate.policies.hierarchy import HierarchicalPolicy
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig

import baxter_imitate
from baxter_imitate.data.loaders import to_array
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.evaluation.rollout import run_episode
from baxter_imitate.learning.checkpoint import save_checkpoint

gym.register_envs(baxter_imitate)
SIZE = 32


def _models(use_state=True):
    torch.manual_seed(0)
    gg_config = GoalGeneratorConfig(
        image_size=SIZE, base_filters=4, disc_filters=4, loss="l1", epochs=1, decay_epochs=0
    )
    inv_config = InverseModelConfig(
        image_size=SIZE, width=4, head=(16,), epochs=1, use_state=use_state,
        predict_delta=use_state,
    )  # fmt: skip
    gg, inv = GoalGenerator(gg_config), InverseModel(inv_config)
    return gg, inv


@pytest.mark.parametrize("task", ["pour", "place"])
def test_the_policy_runs_a_full_episode_and_exposes_its_subgoal(task):
    env = gym.make(f"BaxterImitate/{task.capitalize()}-v1", image_size=SIZE)
    policy = HierarchicalPolicy(*_models(), task=task)
    rollout = run_episode(env, policy, seed=1, record=True, frame_size=64)
    env.close()
    assert rollout.steps == 200 and "is_success" in rollout.final
    assert policy.subgoal.shape == (SIZE, SIZE, 3) and policy.subgoal.dtype == np.uint8
    assert policy.human_index == 199  # it has walked through the whole human video
    # three panels: human demo | robot view | imagined sub-goal
    assert {f.shape for f in rollout.frames} == {(64 + 22, 3 * 64 + 2 * 4, 3)}


def test_actions_are_valid_and_the_video_is_followed_at_the_human_rate():
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    policy = HierarchicalPolicy(*_models(use_state=False), task="place", replan_every=3)
    obs, info = env.reset(seed=2)
    policy.reset(info["human_demo"], obs)
    for step in range(6):
        action = policy.act(obs)
        assert action.shape == (16,) and action.dtype == np.float32
        assert np.all(action[14:] >= 0) and np.all(action[14:] <= 1)
        assert policy.human_index == round(step * 200 / 115)
        obs, *_ = env.step(action)
    env.close()


def test_the_targets_are_sent_as_they_are_and_their_horizon_is_the_inverse_models():
    gg, inv = _models()
    target = np.linspace(-0.5, 0.5, 16, dtype=np.float32)
    inv.predict = lambda *_args, **_options: torch.from_numpy(target)[None]
    env = gym.make("BaxterImitate/Pour-v1", image_size=SIZE)
    policy = HierarchicalPolicy(gg, inv, task="pour", human_rate=2.0)
    # k dataset steps ahead, 2 of them an env step: the command lead is measured against it
    assert policy.target_horizon == pytest.approx(inv.config.k / 2.0)
    obs, info = env.reset(seed=2)
    policy.reset(info["human_demo"], obs)
    np.testing.assert_array_equal(policy.act(obs)[:14], target[:14])
    env.close()


def test_the_inverse_models_actions_can_be_averaged_over_crop_positions():
    gg, inv = _models()
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    obs, info = env.reset(seed=4)
    centre, averaged = (HierarchicalPolicy(gg, inv, task="place", inverse_crops=n) for n in (1, 5))
    seen = []
    predict = inv.predict
    inv.predict = lambda *args, **options: seen.append(options) or predict(*args, **options)
    for policy in (centre, averaged):
        policy.reset(info["human_demo"], obs)
    first, second = centre.act(obs), averaged.act(obs)
    env.close()
    assert seen == [{"crops": 1}, {"crops": 5}]
    assert not np.allclose(first[:14], second[:14])  # other crops read the goal otherwise
    with pytest.raises(ValueError, match="crops must be 1, 5 or 9"):
        HierarchicalPolicy(gg, inv, inverse_crops=3)


def test_an_env_of_another_image_size_is_resized_to_the_models():
    env = gym.make("BaxterImitate/Place-v1", image_size=48)
    policy = HierarchicalPolicy(*_models(), task="place")
    obs, info = env.reset(seed=3)
    policy.reset(info["human_demo"], obs)
    assert policy.human.shape[1:] == (SIZE, SIZE, 3)
    env.step(policy.act(obs))
    env.close()
    gg, inv = _models()
    other = GoalGenerator(GoalGeneratorConfig(image_size=64, base_filters=4, disc_filters=4,
                                              loss="l1", epochs=1, decay_epochs=0))  # fmt: skip
    with pytest.raises(ValueError, match="64 px images and the inverse model on 32 px"):
        HierarchicalPolicy(other, inv)


def test_built_by_name_from_checkpoints_in_any_order(tmp_path):
    gg, inv = _models()
    data = {"task": "place", "image_size": SIZE}
    save_checkpoint(tmp_path / "gg.pt", gg, {}, 1, 0.0, [], data)
    save_checkpoint(tmp_path / "inv.pt", inv, {}, 1, 0.0, [], data)
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    policy = make_policy("hierarchy", env, [tmp_path / "inv.pt", tmp_path / "gg.pt"])
    assert isinstance(policy, HierarchicalPolicy)
    obs, info = env.reset(seed=4)
    policy.reset(info["human_demo"], obs)
    expected = HierarchicalPolicy(gg.eval(), inv.eval(), task="place")
    expected.reset(info["human_demo"], obs)
    np.testing.assert_array_equal(policy.act(obs), expected.act(obs))
    with pytest.raises(ValueError, match="needs a goal_generator and an inverse_model"):
        make_policy("hierarchy", env, [tmp_path / "inv.pt"])
    # one model of each kind: several goal generators (an ensemble, removed) are refused
    with pytest.raises(ValueError, match="takes one goal_generator checkpoint; got 2"):
        make_policy("hierarchy", env, [tmp_path / "gg.pt", tmp_path / "inv.pt",
                                       tmp_path / "gg.pt"])  # fmt: skip
    with pytest.raises(ValueError, match="takes one inverse_model checkpoint.*got 2"):
        make_policy("hierarchy", env, [tmp_path / "gg.pt", tmp_path / "inv.pt",
                                       tmp_path / "inv.pt"])  # fmt: skip
    env.close()


def test_demo_writes_the_three_panel_video_of_a_checkpointed_policy(tmp_path, capsys):
    import cv2

    from baxter_imitate.cli import main

    gg, inv = _models()
    data = {"task": "place", "image_size": SIZE}
    save_checkpoint(tmp_path / "gg.pt", gg, {}, 1, 0.0, [], data)
    save_checkpoint(tmp_path / "inv.pt", inv, {}, 1, 0.0, [], data)
    out = tmp_path / "rollout.mp4"
    args = ["demo", "--task", "place", "--policy", "hierarchy", "--size", "64", "--out", str(out)]
    args += ["--image-size", str(SIZE), "--max-steps", "12"]
    args += ["--checkpoint", str(tmp_path / "gg.pt"), "--checkpoint", str(tmp_path / "inv.pt")]
    assert main([*args, "--policy-arg", "replan_every=2"]) == 0
    assert "is_success=" in capsys.readouterr().out
    video = cv2.VideoCapture(str(out))
    ok, frame = video.read()
    assert ok and frame.shape[1] == 3 * 64 + 2 * 4  # human | robot | imagined sub-goal
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == 13  # the first frame and 12 steps
    video.release()
    assert main([*args, "--policy-arg", "replan_every=0"]) == 2
    assert "replan_every must be at least 1" in capsys.readouterr().err


def _record_generate(gg):
    """Wrap ``gg.generate`` to record every input: (the list of inputs, the unwrapped one)."""
    calls, generate = [], gg.generate

    def spy(inputs):
        calls.append(inputs.clone())
        return generate(inputs)

    gg.generate = spy
    return calls, generate


def test_chained_goals_are_imagined_from_the_last_goal_once_every_k_frames():
    env = gym.make("BaxterImitate/Pour-v1", image_size=SIZE)
    gg, inv = _models()
    calls, generate = _record_generate(gg)
    policy = HierarchicalPolicy(gg, inv, task="pour", chain_goals=True)
    obs, info = env.reset(seed=4)
    policy.reset(info["human_demo"], obs)
    goals = []
    for _ in range(30):
        obs, *_ = env.step(policy.act(obs))
        goals.append(policy._goal_tensor)
    env.close()
    k = gg.config.k  # 10 dataset steps a goal; 30 env steps walk 41 of them: 5 goals
    assert len(calls) == 1 + int(round(29 * 200 / 145)) // k
    for before, after in zip(calls[:-1], calls[1:], strict=True):  # robot input: goal before
        assert torch.equal(after[:, 3:6], generate(before))
    with pytest.raises(ValueError, match="chain_goals needs a goal generator"):
        HierarchicalPolicy(None, inv, chain_goals=True)


def test_a_from_start_generator_imagines_every_goal_from_the_first_view():
    env = gym.make("BaxterImitate/Pour-v1", image_size=SIZE)
    gg, inv = _models()
    gg = GoalGenerator(GoalGeneratorConfig(**{**gg.config.__dict__, "from_start": True}))
    calls, _ = _record_generate(gg)
    policy = HierarchicalPolicy(gg, inv, task="pour")
    obs, info = env.reset(seed=4)
    first = torch.from_numpy(to_array(np.asarray(obs["pixels"]["head"])[None]))
    policy.reset(info["human_demo"], obs)
    for _ in range(30):
        obs, *_ = env.step(policy.act(obs))
    env.close()
    k = gg.config.k  # on the chained schedule: one goal every k dataset steps
    assert len(calls) == 1 + int(round(29 * 200 / 145)) // k
    human_0 = torch.from_numpy(to_array(policy.human[[0]]))
    for n, inputs in enumerate(calls):
        assert torch.equal(inputs[0, :3], human_0)  # h_0
        assert torch.equal(inputs[0, 3:6], first)  # s_0: the first head image, every time
        ahead = torch.from_numpy(to_array(policy.human[[min(199, (n + 1) * k)]]))
        assert torch.equal(inputs[0, 6:9], ahead)  # h_{nk}
    with pytest.raises(ValueError, match="trained with from_start.*leave chain_goals off"):
        HierarchicalPolicy(gg, inv, chain_goals=True)


def test_a_generator_paired_by_phase_walks_the_video_at_the_phase_rate():
    from baxter_imitate.policies.hierarchy import HUMAN_RATE, PHASE_HUMAN_RATE

    gg, inv = _models()
    by_phase = GoalGenerator(GoalGeneratorConfig(**{**gg.config.__dict__, "from_start": True,
                                                    "human_align": "phase"}))  # fmt: skip
    for task in ("pour", "place"):
        assert HierarchicalPolicy(gg, inv, task=task).human_rate == HUMAN_RATE[task]
        policy = HierarchicalPolicy(by_phase, inv, task=task)
        assert policy.human_rate == PHASE_HUMAN_RATE[task]
        assert policy.target_horizon == inv.config.k / PHASE_HUMAN_RATE[task]
        assert HierarchicalPolicy(by_phase, inv, task=task, human_rate=1.5).human_rate == 1.5
    assert PHASE_HUMAN_RATE["pour"] > HUMAN_RATE["pour"]  # faster than the pairing ratio
    env = gym.make("BaxterImitate/Pour-v1", image_size=SIZE)
    policy = HierarchicalPolicy(by_phase, inv, task="pour")
    obs, info = env.reset(seed=3)
    policy.reset(info["human_demo"], obs)
    for step in range(4):
        obs, *_ = env.step(policy.act(obs))
        assert policy.human_index == min(199, round(step * PHASE_HUMAN_RATE["pour"]))
    env.close()


def test_gripper_commands_are_sent_as_the_datasets_zero_or_one():
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    gg, inv = _models()
    obs, info = env.reset(seed=5)
    sent = {}
    for threshold in (0.5, None):
        policy = HierarchicalPolicy(gg, inv, task="place", gripper_threshold=threshold)
        policy.reset(info["human_demo"], obs)
        sent[threshold] = policy.act(obs)
    env.close()
    probability = sent[None][14:]
    assert np.all((probability > 0) & (probability < 1))  # an untrained model: in between
    np.testing.assert_array_equal(sent[0.5][14:], (probability > 0.5).astype(np.float32))
    np.testing.assert_array_equal(sent[0.5][:14], sent[None][:14])
    with pytest.raises(ValueError, match="gripper_threshold must be in \\(0, 1\\) or None"):
        HierarchicalPolicy(gg, inv, gripper_threshold=1.0)


def test_several_goal_generators_are_refused_with_what_to_do(tmp_path):
    """Ensembles were removed in 0.8.0: a list of generators says so, and which to pass."""
    gg, inv = _models()
    for generators in ([gg], [gg, gg]):
        with pytest.raises(ValueError, match="takes one goal generator; ensembles of several"):
            HierarchicalPolicy(generators, inv)
    with pytest.raises(ValueError, match="Pass one goal-generator checkpoint"):
        HierarchicalPolicy.from_checkpoints([tmp_path / "a.pt", tmp_path / "b.pt"], "inv.pt")
