"""The action-side help every joint-target policy is offered: command lead and wrist hold."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import baxter_imitate
from baxter_imitate.evaluation.action_help import (
    TASK_HELP,
    ActionHelp,
    HelpedPolicy,
    help_for,
    step_share,
    with_help,
)
from baxter_imitate.policy import HoldStill, Policy

gym.register_envs(baxter_imitate)


class FixedOffset(Policy):
    """A plug-in policy: targets a fixed offset from the start joints, ``horizon`` steps ahead."""

    name = "fixed_offset"

    def __init__(self, horizon: float = 4.0) -> None:
        self.target_horizon = horizon
        self.resets = []

    def reset(self, human_demo, observation, **kwargs) -> None:
        self.resets.append(kwargs)
        joints = np.asarray(observation["agent_pos"], np.float32)[:14]
        # up to 0.3 rad from the joints: the hand turns unless the wrist makes up for it
        self.target = np.concatenate([joints + np.linspace(-0.3, 0.3, 14), [0, 1]])
        self.target = self.target.astype(np.float32)

    def act(self, observation) -> np.ndarray:
        return self.target.copy()


@pytest.fixture(scope="module")
def place_start():
    env = gym.make("BaxterImitate/Place-v1", image_size=32)
    obs, info = env.reset(seed=2)
    env.close()
    return obs, info["human_demo"]


def test_the_lead_commands_its_share_of_the_way_to_the_target(place_start):
    obs, demo = place_start
    joints = obs["agent_pos"][:14]
    assert step_share(4.0, 1.0) == 0.25 and step_share(4.0, 2.5) == 0.625
    assert step_share(2.0, 9.0) == 1.0  # at most the whole way
    for lead, share in ((1.0, 0.25), (2.5, 0.625), (6.0, 1.0)):
        policy = with_help(FixedOffset(horizon=4.0), ActionHelp(command_lead=lead))
        policy.reset(demo, obs)
        action = policy.act(obs)
        target = policy.policy.target
        np.testing.assert_allclose(action[:14], joints + share * (target[:14] - joints), atol=1e-6)
        np.testing.assert_array_equal(action[14:], target[14:])  # grippers untouched
    # a policy that does not say how far ahead it aims is taken to aim one step ahead
    assert HelpedPolicy(HoldStill(), ActionHelp(command_lead=0.5)).step_fraction == 0.5


def test_the_wrist_hold_keeps_the_hand_as_the_mode_says(place_start):
    from baxter_imitate.world import kinematics
    from baxter_imitate.world.robot import WristHold

    obs, demo = place_start
    joints = obs["agent_pos"][:14]
    actions = {}
    for mode in ("off", "orientation", "approach"):
        policy = with_help(FixedOffset(), ActionHelp(hold_wrist=mode))
        policy.reset(demo, obs)
        actions[mode] = policy.act(obs)
        target = getattr(policy, "policy", policy).target
        np.testing.assert_array_equal(actions[mode][:4], target[:4])  # no lead: all the way
    arm = np.r_[0:4, 7:11]  # s0..e1 of both arms: the policy's, whatever the mode
    for mode in ("orientation", "approach"):
        np.testing.assert_array_equal(actions[mode][arm], actions["off"][arm])
        np.testing.assert_array_equal(actions[mode][14:], actions["off"][14:])
    kinematic = WristHold()  # read for its forward kinematics only
    held = kinematic.hand_orientations(joints)
    for mode in ("off", "orientation", "approach"):
        for quat, start in zip(kinematic.hand_orientations(actions[mode]), held, strict=True):
            turned = kinematics.quat_angle_between(quat, start)
            approach = kinematics.rotate_vector(quat, [0, 0, 1])
            tilt = np.linalg.norm(approach - kinematics.rotate_vector(start, [0, 0, 1]))
            if mode == "off":  # the policy's own wrist turns the hand
                assert turned > 0.05
            elif mode == "orientation":
                assert turned < 2e-3
            else:
                assert tilt < 2e-3
    assert not np.allclose(actions["approach"][4:7], actions["orientation"][4:7])  # the roll


def test_no_help_is_the_policy_itself_and_the_wrapper_passes_everything_on(place_start):
    obs, demo = place_start
    bare = FixedOffset()
    assert with_help(bare, ActionHelp()) is bare
    helped = with_help(bare, TASK_HELP["place"])
    helped.reset(demo, obs, perfect_goals="goals")
    assert bare.resets == [{"perfect_goals": "goals"}]  # reset's keywords reach the policy
    assert helped.name == "fixed_offset" and helped.target_horizon == 4.0
    assert ActionHelp().label() == "none"
    assert TASK_HELP["pour"].label() == "lead 2.5 + wrist approach"
    assert help_for("task", "place") == TASK_HELP["place"]
    assert help_for("none", "pour").label() == "none"


def test_bad_help_is_refused_with_what_to_do():
    from baxter_imitate.tasks.experts.robot import ScriptedRobotExpert

    with pytest.raises(ValueError, match="hold_wrist must be one of off, orientation, approach"):
        ActionHelp(hold_wrist="yes")
    with pytest.raises(ValueError, match="command_lead must be > 0"):
        ActionHelp(command_lead=0)
    with pytest.raises(ValueError, match="action help must be one of none, task, got 'all'"):
        help_for("all", "pour")
    env = gym.make("BaxterImitate/Pour-v1", image_size=32)
    with pytest.raises(ValueError, match="privileged.*evaluate it without help"):
        HelpedPolicy(ScriptedRobotExpert(env.unwrapped), TASK_HELP["pour"])
    env.close()


def test_the_harness_applies_and_records_the_help(tmp_path, capsys):
    from baxter_imitate.cli import main

    out = tmp_path / "helped"
    args = ["eval", "--policy", "tests.test_action_help:FixedOffset", "--task", "place",
            "--episodes", "1", "--image-size", "32", "--split", "val", "--action-help", "task",
            "--command-lead", "2", "--out", str(out), "--no-progress"]  # fmt: skip
    assert main(args) == 0
    info = json.loads((out / "eval_info.json").read_text())
    assert info["split"] == "val" and info["action_help"] == "lead 2 + wrist orientation"
    assert info["settings"]["hold_wrist"] == "orientation"
    assert info["settings"]["command_lead"] == 2.0
    from baxter_imitate.evaluation.protocol import episode_seeds

    assert info["episodes"][0]["seed"] == episode_seeds("place", "novel", 1, split="val")[0]
    # the same folder with another split or other help is refused, naming the setting
    capsys.readouterr()
    assert main([a if a != "val" else "test" for a in args]) == 2
    assert "other settings (split)" in capsys.readouterr().err
    assert main(args[: args.index("--action-help")] + args[args.index("--out") :]) == 2
    assert "other settings (hold_wrist, command_lead)" in capsys.readouterr().err
