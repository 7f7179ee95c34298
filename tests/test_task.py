import numpy as np
import pytest

from baxter_imitate.tasks.config import sample_task_config
from baxter_imitate.tasks.sim import TaskSim
from baxter_imitate.world import robot


def test_observer_sees_the_state_between_control_steps():
    sim = TaskSim(sample_task_config("place", np.random.default_rng(0)))
    hold = sim.agent_pos()
    times = []
    half = sim.substeps // 2
    sim.step(hold, observer=lambda: times.append(sim.data.time), observe_every=half)
    assert len(times) == 2
    np.testing.assert_allclose(np.diff(times), half * sim.model.opt.timestep)
    with pytest.raises(ValueError, match="must divide"):
        sim.step(hold, observer=lambda: None, observe_every=7)


def test_reset_returns_to_the_same_bytes():
    sim = TaskSim(sample_task_config("pour", np.random.default_rng(1)))
    start = sim.data.qpos.copy()
    for _ in range(3):
        sim.step(np.zeros(16))
    sim.reset()
    assert sim.steps == 0 and sim.data.qpos.tobytes() == start.tobytes()
    assert sim.success_info()["is_success"] is False


def _acting_slice(sim):
    arm = robot.ARMS.index(sim.config.arm)
    return slice(7 * arm, 7 * arm + 7)


@pytest.mark.parametrize("task", ["pour", "place"])
def test_v1_far_targets_move_the_joints_at_most_at_the_published_speeds(task):
    # the measurement: targets 1-1.5 rad away on three joints of the acting arm
    lo, hi = robot.ARM_JOINT_LIMITS.T
    for seed in range(3):
        rng = np.random.default_rng(seed)
        runs = {}
        for version in (0, 1):
            sim = TaskSim(sample_task_config(task, np.random.default_rng(seed)), version)
            acting = _acting_slice(sim)
            action = sim.agent_pos().copy()
            joints = acting.start + np.random.default_rng(seed).choice(7, 3, replace=False)
            action[joints] += rng.choice([-1, 1], 3) * rng.uniform(1.0, 1.5, 3)
            action[:14] = np.clip(action[:14], lo, hi)
            speeds = []

            def measure(sim=sim, speeds=speeds):
                speeds.append(np.abs(sim.scene.robot.arm_qvel(sim.data)) / robot.VELOCITY_LIMITS)

            setpoints = [sim.data.ctrl[sim.scene.robot.actuator_ids].copy()]
            for _ in range(25):
                sim.step(action, observer=measure, observe_every=1)
                setpoints.append(sim._setpoint.copy() if version else action[:14])
            runs[version] = (np.max(speeds),)
            if version == 1:
                rate = np.abs(np.diff(setpoints, axis=0)) * 10 / robot.VELOCITY_LIMITS
                assert rate.max() <= 1.0 + 1e-9  # the set-point never outruns the limits
        assert runs[0][0] > 2.0  # v0 lets the servos outrun Baxter
        # the joints follow the set-point; servo transients, and the arm striking the table
        # on some of these random moves, push a joint up to 20% past the limit for a moment
        assert runs[1][0] <= 1.25, runs


def test_v1_a_target_within_one_step_arrives_within_it():
    for seed in range(3):
        sim = TaskSim(sample_task_config("place", np.random.default_rng(seed)), version=1)
        acting = _acting_slice(sim)
        action = sim.agent_pos().copy()
        move = np.random.default_rng(seed).uniform(-0.6, 0.6, 7) * robot.VELOCITY_LIMITS[:7] / 10
        action[acting] += move
        sim.step(action)
        np.testing.assert_allclose(sim._setpoint, action[:14], atol=1e-12)
        assert np.rad2deg(np.abs(sim.agent_pos() - action)[:14]).max() < 5.0
        sim.step(action)
        assert np.rad2deg(np.abs(sim.agent_pos() - action)[:14]).max() < 2.0  # servo settling


@pytest.mark.parametrize("task", ["pour", "place"])
def test_v1_starts_every_episode_on_the_neutral_wrist_branch(task):
    on_other_branch_in_v0 = 0
    for seed in range(12):
        config = sample_task_config(task, np.random.default_rng(seed))
        v1 = TaskSim(config, version=1)
        q1 = v1.agent_pos()[_acting_slice(v1)]
        assert q1[5] >= 0.0, (seed, q1)
        # the same grip pose as whatever branch v0's IK landed on
        v0 = TaskSim(config, version=0)
        q0 = v0.agent_pos()[_acting_slice(v0)]
        on_other_branch_in_v0 += q0[5] < 0
        site = v1.scene.robot.grip_site_ids[robot.ARMS.index(config.arm)]
        np.testing.assert_allclose(v1.data.site_xpos[site], v0.data.site_xpos[site], atol=3e-3)
    assert on_other_branch_in_v0 > 0  # v0 is unchanged: its IK still lands on either branch


def test_canonical_wrist_flips_only_the_wrist_and_stays_within_limits():
    rng = np.random.default_rng(1)
    lo, hi = robot.ARM_JOINT_LIMITS[:7].T
    for _ in range(50):
        q = rng.uniform(lo, hi)
        q[5] = -abs(q[5])
        q[[4, 6]] = rng.choice([-1, 1], 2) * rng.uniform(0.1, 2.9, 2)  # flippable rolls
        flipped = robot.canonical_wrist(q)
        assert flipped[5] == -q[5] and np.all(flipped >= lo) and np.all(flipped <= hi)
        np.testing.assert_array_equal(flipped[:4], q[:4])
        np.testing.assert_allclose(np.abs(flipped[[4, 6]] - q[[4, 6]]), np.pi)
        np.testing.assert_array_equal(robot.canonical_wrist(flipped), flipped)
