"""The scripted robot expert: it succeeds, respects Baxter's limits and is deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_imitate.tasks.config import sample_task_config
from baxter_imitate.tasks.experts.robot import (
    ScriptedRobotExpert,
    plan_robot_trajectory,
    planned_clearance,
    retime,
)
from baxter_imitate.tasks.sim import CONTROL_HZ, EPISODE_STEPS, TaskSim
from baxter_imitate.world import robot

# (task, object set, seed): every cup and place-object shape, both arms.
EPISODES = [
    ("pour", "train", 0),  # mug, left arm
    ("pour", "train", 1),  # tapered, left
    ("pour", "train", 2),  # mug, right
    ("pour", "novel", 1),  # square, left
    ("pour", "novel", 2),  # hex, right
    ("place", "train", 0),  # can, right
    ("place", "train", 1),  # block, left
    ("place", "train", 2),  # can, right
    ("place", "novel", 0),  # ball, right
    ("place", "novel", 1),  # toy_l, left
]


def _sim(task: str, object_set: str, seed: int) -> TaskSim:
    return TaskSim(sample_task_config(task, np.random.default_rng(seed), object_set))


@pytest.fixture(scope="module")
def planned():
    """Each episode's simulator (at its start state) and planned trajectory."""
    out = {}
    for key in EPISODES:
        sim = _sim(*key)
        out[key] = (sim, plan_robot_trajectory(sim))
    return out


@pytest.mark.parametrize("key", EPISODES, ids=lambda k: "-".join(map(str, k)))
def test_expert_succeeds(planned, key):
    sim, trajectory = planned[key]
    sim.reset()
    expert = ScriptedRobotExpert(sim)
    expert.reset(np.zeros((1, 8, 8, 3), np.uint8), {})
    for _ in range(len(trajectory)):
        sim.step(expert.act({}))
    info = sim.success_info()
    assert info["reached"] and info["is_success"], info
    # the measures: the expert tilts the cup with its mouth 1.1-1.3 cm from the target's
    # axis (the tilt swings it in), and carries the object to the box centre and lets go there
    if key[0] == "pour":
        assert info["beads_in_target"] >= 0.8, info
        assert info["closest_m"] < 0.02 and info["tilt_offset_m"] < 0.02, info
    else:
        assert info["closest_m"] < 0.002 and info["release_offset_m"] < 0.002, info


def test_trajectory_shape_and_limits(planned):
    lo, hi = robot.ARM_JOINT_LIMITS.T
    max_step = robot.VELOCITY_LIMITS / CONTROL_HZ
    for key, (sim, traj) in planned.items():
        assert traj.dtype == np.float32 and traj.ndim == 2 and traj.shape[1] == 16, key
        assert 0 < len(traj) <= EPISODE_STEPS, key
        assert np.all(np.isfinite(traj)), key
        assert np.all(traj[:, :14] >= lo - 1e-6) and np.all(traj[:, :14] <= hi + 1e-6), key
        assert np.all((traj[:, 14:] >= 0.0) & (traj[:, 14:] <= 1.0)), key
        # Consecutive targets, and the first one from the start pose, within velocity limits.
        sim.reset()
        start = sim.scene.robot.arm_qpos(sim.data)
        steps = np.abs(np.diff(np.vstack([start, traj[:, :14]]), axis=0))
        assert np.all(steps <= max_step + 1e-5), (key, (steps / max_step).max())


def test_idle_arm_holds_and_gripper_follows_plan(planned):
    for (task, _, _), (sim, traj) in planned.items():
        acting = robot.ARMS.index(sim.config.arm)
        idle = 1 - acting
        idle_cols = slice(7 * idle, 7 * idle + 7)
        assert np.all(traj[:, idle_cols] == traj[0, idle_cols])
        assert np.all(traj[:, 14 + idle] == 1.0)  # the idle gripper stays open
        grip = traj[:, 14 + acting]
        assert grip[0] == 0.0  # holding at the start
        if task == "pour":
            assert np.all(grip == 0.0)  # the cup is never let go
        else:
            assert grip[-1] == 1.0 and np.all(np.diff(grip) >= 0)  # released once


def test_the_hand_keeps_what_the_tasks_wrist_hold_assumes(planned):
    # the tasks' action help (TASK_HELP) rests on it: placing carries the object as
    # grasped; pouring turns the hand only about its approach axis (the grip site's z)
    from baxter_imitate.evaluation.action_help import TASK_HELP
    from baxter_imitate.world.kinematics import quat_angle_between, rotate_vector

    hold = robot.WristHold()
    for (task, _, _), (sim, trajectory) in planned.items():
        arm = robot.ARMS.index(sim.config.arm)
        quats = np.array([hold.hand_orientations(row[:14])[arm] for row in trajectory])
        axes = np.array([rotate_vector(q, [0, 0, 1]) for q in quats])
        turned = max(quat_angle_between(q, quats[0]) for q in quats)
        assert np.degrees(np.arccos(np.clip(axes @ axes[0], -1, 1))).max() < 0.5
        if TASK_HELP[task].hold_wrist == "orientation":
            assert np.degrees(turned) < 0.5
        else:
            assert np.degrees(turned) > 90  # the pour's roll, which the policy leaves free


def test_arm_clears_table_and_target(planned):
    for key, (sim, traj) in planned.items():
        # Row 0 can be near the target when the start pose reaches over it.
        sim.reset()
        assert planned_clearance(sim, traj[1:]) > 0.0, key


def test_planning_is_deterministic():
    for key in [("pour", "train", 3), ("place", "novel", 2)]:
        a = plan_robot_trajectory(_sim(*key))
        sim = _sim(*key)
        b = plan_robot_trajectory(sim)
        sim.step(b[0])
        sim.reset()
        c = plan_robot_trajectory(sim)
        assert a.tobytes() == b.tobytes() == c.tobytes(), key


def test_retime_slows_fast_segments():
    qs = np.zeros((4, 7))
    qs[2, 0] = 0.6  # 6 rad/s for one step: four times the shoulder's limit
    qs[3, 0] = 0.6
    grips = np.array([0.0, 0.0, 1.0, 1.0])
    out_q, out_grip = retime(qs, grips)
    steps = np.abs(np.diff(np.vstack([qs[:1], out_q]), axis=0))
    assert np.all(steps <= robot.VELOCITY_LIMITS[:7] / CONTROL_HZ + 1e-9)
    assert np.allclose(out_q[-1], qs[-1]) and out_grip[-1] == 1.0
    slow = np.linspace(0, 0.1, 5)[:, None] * np.ones(7)
    same_q, _ = retime(slow, np.zeros(5))
    assert np.array_equal(same_q, slow[1:])


def test_expert_policy_interface():
    sim = _sim("place", "train", 4)

    class Wrapper:  # like env.unwrapped: exposes the TaskSim as .sim
        pass

    wrapper = Wrapper()
    wrapper.sim = sim
    expert = ScriptedRobotExpert(wrapper)
    assert expert.privileged and expert.name == "scripted_expert"
    with pytest.raises(RuntimeError):
        expert.act({})
    expert.reset(np.zeros((1, 8, 8, 3), np.uint8), {})
    traj = expert.trajectory
    rows = [expert.act({}) for _ in range(len(traj) + 3)]
    assert all(r.dtype == np.float32 and r.shape == (16,) for r in rows)
    assert np.array_equal(rows[0], traj[0]) and np.array_equal(rows[-1], traj[-1])
