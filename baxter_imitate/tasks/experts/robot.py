"""The scripted robot expert: the shared task plan tracked by Baxter's arm through IK.

:func:`plan_robot_trajectory` reads an episode's start state from a
:class:`~baxter_imitate.tasks.sim.TaskSim` (the held object's grasp point and orientation, the
target's position), builds the task plan of :mod:`baxter_imitate.tasks.experts.plan`, samples it
at every control step, turns each object pose into the pose of the acting arm's grip site
(the grasp is rigid, so the grip site's target is the grasp point itself, turned by
:func:`baxter_imitate.tasks.grasping.hand_pose_for_object`) and solves damped-least-squares IK
on MuJoCo Jacobians (:func:`baxter_imitate.world.kinematics.solve_ik`, the call
:func:`~baxter_imitate.tasks.grasping.solve_arm` makes, but with the null-space pull toward the
episode's *start* posture rather than the neutral pose, so the arm keeps the elbow and
wrist configuration it started in), warm-started from the previous step's
solution and clipped to the joint limits. The pour is a roll of the wrist (w2) by
:data:`~baxter_imitate.tasks.experts.plan.POUR_TILT`; from the start posture w2 has room for it
only toward the midline, which is the direction the plan tilts. The idle arm and its
(open) gripper keep their start targets; the acting gripper follows the plan's ``grip``.
:func:`planned_clearance` checks the planned arm against the table and the target with
MuJoCo's collision geometry.

The result is a (T, 16) array of absolute joint targets and gripper commands at
:data:`~baxter_imitate.tasks.sim.CONTROL_HZ`, one row per control step: row ``k`` is the
configuration the plan wants at the *end* of step ``k`` (time ``(k + 1) / CONTROL_HZ``),
so the position servos chase targets that move at most ``VELOCITY_LIMITS / CONTROL_HZ``
a step. After the plan ends the last row is held for :data:`SETTLE_TIME` seconds, so the
beads run out and a released object comes to rest; ``T`` is at most
:data:`~baxter_imitate.tasks.sim.EPISODE_STEPS`.

:class:`ScriptedRobotExpert` replays such a trajectory as a :class:`~baxter_imitate.policy.Policy`.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from baxter_imitate.policy import Policy
from baxter_imitate.tasks import grasping
from baxter_imitate.tasks.experts import plan as task_plans
from baxter_imitate.tasks.registry import acting_arms, task_info
from baxter_imitate.tasks.sim import CONTROL_HZ, EPISODE_STEPS, TaskSim
from baxter_imitate.world import kinematics, robot
from baxter_imitate.world.scene import SOURCE

SETTLE_TIME = 2.0  # s: the last row is held this long after the plan ends
VELOCITY_MARGIN = 0.9  # consecutive targets differ by at most this fraction of the limit
NULLSPACE_GAIN = 0.05  # per-iteration pull toward the start posture, in the task's null space
IK_ITERS = 50  # iteration budget per control step (warm-started, a few are used)
GRIP_CLOSED, GRIP_OPEN = 0.0, 1.0
FINGERTIP_DROP = 0.02  # m: Baxter's finger pads reach this far past the grip site
GRIP_CLOSE_STEPS = 5  # control steps over which a grasp from the table closes the gripper


def _start_poses(sim: TaskSim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grasp-point position, object orientation and target position in ``sim.data``."""
    model, data = sim.model, sim.data
    grasp_site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{SOURCE}_grasp")
    return (
        data.site_xpos[grasp_site].copy(),
        data.xquat[sim.scene.source_body].copy(),
        data.xpos[sim.scene.target_body].copy(),
    )


def retime(qs: np.ndarray, grips: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Slow a joint path down where it would exceed the velocity limits.

    ``qs`` (N + 1, 7 k) holds the start configuration of ``k`` arms (7 joints each) and
    then one configuration per control step. Each step that would move a joint faster
    than ``VELOCITY_MARGIN`` times its limit is stretched in time by the factor needed,
    and the path is resampled at :data:`CONTROL_HZ` on that warped time axis (linear in
    joint space between the original rows; the gripper commands, ``(N + 1,)`` or
    ``(N + 1, k)``, are the ones of the original row at or before).

    Returns:
        The retimed rows after the start (M, 7 k) and their gripper commands (M, ...); the
        input rows unchanged if no step was too fast.

    """
    dt = 1.0 / CONTROL_HZ
    limit = np.tile(robot.VELOCITY_LIMITS[:7], qs.shape[1] // 7) * VELOCITY_MARGIN * dt
    ratio = (np.abs(np.diff(qs, axis=0)) / limit).max(axis=1)  # >1 where a step is too fast
    if ratio.size == 0 or ratio.max() <= 1.0:
        return qs[1:], grips[1:]
    stretch = np.maximum(ratio, 1.0)
    warped = np.concatenate([[0.0], np.cumsum(stretch)])  # in control steps
    n = int(math.ceil(warped[-1] - 1e-9))
    new_t = np.minimum(np.arange(1, n + 1, dtype=float), warped[-1])
    q_out = np.stack([np.interp(new_t, warped, qs[:, j]) for j in range(qs.shape[1])], axis=1)
    idx = np.searchsorted(warped, new_t + 1e-9, side="right") - 1
    return q_out, grips[np.clip(idx, 0, len(grips) - 1)]


def _top_grasp(sim: TaskSim, arm: str, start: task_plans.TableStart) -> np.ndarray:
    """Of the two hand turns that grasp the object from above, the one nearer the start.

    Each is solved, for ``arm``, at the grasp (moved :attr:`~baxter_imitate.tasks.experts.
    plan.TableStart.lateral` along y) from the start posture; the one the IK reaches, with
    the least joint travel from the start posture (wrist roll included), is kept.
    """
    i = robot.ARMS.index(arm)
    q_start = sim.scene.robot.arm_qpos(sim.data)[7 * i : 7 * i + 7]
    grasp = start.grasp_pos + np.array([0.0, start.lateral, 0.0])
    best = None
    for in_hand in (grasping.TOP_GRASP_IN_HAND, grasping.TOP_GRASP_TURNED):
        pos, quat = grasping.hand_pose_for_object(grasp, start.object_quat, np.zeros(3), in_hand)
        result = kinematics.solve_ik(
            sim.model, sim.data, robot.grip_site(arm), pos, quat, joints=robot.arm_joints(arm),
            q_init=q_start, max_iters=400, nullspace_target=q_start,
            nullspace_gain=NULLSPACE_GAIN,
        )  # fmt: skip
        key = (not result.success, float(np.abs(result.qpos - q_start).sum()))
        if best is None or key < best[0]:
            best = (key, in_hand)
    return best[1]


def _arm_plan(sim: TaskSim, arm: str) -> tuple[list[task_plans.Keyframe], np.ndarray]:
    """The keyframes one acting arm follows, and the grasp rotation it holds them by."""
    config, model, data = sim.config, sim.model, sim.data
    if task_info(config.task).start != "table":
        start_pos, start_quat, target_pos = _start_poses(sim)
        plan = task_plans.task_plan(config, start_pos, start_quat, target_pos)
        return plan, grasping.PROP_IN_HAND
    hand_pos, hand_quat = kinematics.site_pose(model, data, robot.grip_site(arm))
    lateral = task_plans.hand_lateral(config, 1.0 if arm == "left" else -1.0)
    start = task_plans.table_start(
        sim.scene, data, hand_pos, hand_quat, hand_drop=FINGERTIP_DROP, lateral=lateral
    )
    in_hand = _top_grasp(sim, arm, start)
    # the plan moves the object the hand would hold by that grasp from its start pose
    _, virtual_quat = grasping.object_pose_in_hand(hand_pos, hand_quat, np.zeros(3), in_hand)
    start = dataclasses.replace(start, hand_quat=virtual_quat)
    return task_plans.table_plan(config, start), in_hand


def plan_robot_trajectory(sim: TaskSim) -> np.ndarray:
    """The joint-target trajectory that performs the episode's task from its start state.

    Call it right after ``sim.reset()``: the start poses are read from ``sim.data``. The
    computation is deterministic (same configuration, same bytes). A two-handed task
    moves both arms, each along its own plan (:func:`_arm_plan`), on one time axis.

    Args:
        sim: the episode's simulator, at its start state.

    Returns:
        float32 array (T, 16): per control step the 14 joint targets (radians,
        :data:`baxter_imitate.world.robot.ARM_JOINTS` order) and the left and right gripper
        commands (0 closed, 1 open), ``T <= EPISODE_STEPS``.

    Raises:
        RuntimeError: if the IK cannot follow the plan (a pose out of reach).

    """
    config, model, data, baxter = sim.config, sim.model, sim.data, sim.scene.robot
    info = task_info(config.task)
    arms = acting_arms(config.task, config.arm)
    plans = [_arm_plan(sim, arm) for arm in arms]
    # Rows start from the commanded pose: the idle arm and its gripper keep their targets.
    hold = np.concatenate([data.ctrl[baxter.actuator_ids], data.ctrl[baxter.gripper_actuator_ids]])
    scratch = mujoco.MjData(model)
    dt = 1.0 / CONTROL_HZ
    n_plan = int(math.ceil(max(task_plans.duration(k) for k, _ in plans) / dt - 1e-9))
    times = np.arange(1, n_plan + 1) * dt
    columns, grip_columns = [], []
    for arm, (keyframes, in_hand) in zip(arms, plans, strict=True):
        i = robot.ARMS.index(arm)
        q_arm = baxter.arm_qpos(data)[7 * i : 7 * i + 7]
        posture = q_arm.copy()
        qs, grips = [q_arm.copy()], [hold[14 + i]]
        for t in times:
            pos, quat, grip = task_plans.sample(keyframes, t)
            hand_pos, hand_quat = grasping.hand_pose_for_object(pos, quat, np.zeros(3), in_hand)
            result = kinematics.solve_ik(
                model,
                data,
                robot.grip_site(arm),
                hand_pos,
                hand_quat,
                joints=robot.arm_joints(arm),
                q_init=q_arm,
                max_iters=IK_ITERS,
                nullspace_target=posture,
                nullspace_gain=NULLSPACE_GAIN,
                scratch=scratch,
            )
            if result.pos_error > 0.01 or result.rot_error > 0.05:
                raise RuntimeError(
                    f"the {arm} arm cannot follow the {config.task} plan at t={t:.1f} s (IK "
                    f"error {result.pos_error * 100:.1f} cm, {np.rad2deg(result.rot_error):.1f}"
                    " deg)"
                )
            q_arm = result.qpos
            qs.append(q_arm.copy())
            grips.append(GRIP_CLOSED if grip == "closed" or info.fist else GRIP_OPEN)
        columns.append(np.array(qs))
        grip_columns.append(np.array(grips))

    warped_q, warped_grip = retime(np.hstack(columns), np.stack(grip_columns, axis=1))
    settle = int(round(SETTLE_TIME * CONTROL_HZ))
    rows = min(len(warped_q) + settle, EPISODE_STEPS)
    n_path = min(len(warped_q), rows)
    out = np.tile(hold, (rows, 1))
    for k, arm in enumerate(arms):
        i = robot.ARMS.index(arm)
        arm_slice, grip_col = slice(7 * i, 7 * i + 7), 14 + i
        q = warped_q[:, 7 * k : 7 * k + 7]
        out[:n_path, arm_slice] = q[:n_path]
        out[n_path:, arm_slice] = q[n_path - 1]
        out[:n_path, grip_col] = warped_grip[:n_path, k]
        out[n_path:, grip_col] = warped_grip[n_path - 1, k]
        if info.start == "table" and not info.fist:
            out[:, grip_col] = _ramp_closing(out[:, grip_col])
    return out.astype(np.float32)


def _ramp_closing(grip: np.ndarray) -> np.ndarray:
    """The gripper column with each close spread over :data:`GRIP_CLOSE_STEPS` steps.

    A gripper commanded shut in one step slams its fingers into a light object on the
    table at about half a metre a second and can knock it out of the grasp; closing it
    over half a second puts them on the object gently. The plan holds the hand still
    longer than that after each close.
    """
    out = grip.copy()
    for k in np.flatnonzero((grip[1:] == GRIP_CLOSED) & (grip[:-1] == GRIP_OPEN)) + 1:
        ramp = np.linspace(GRIP_OPEN, GRIP_CLOSED, GRIP_CLOSE_STEPS + 1)[1:]
        n = min(GRIP_CLOSE_STEPS, len(out) - k)
        out[k : k + n] = ramp[:n]
    return out


def _subtree_bodies(model: mujoco.MjModel, root: int) -> list[int]:
    out = []
    for body in range(model.nbody):
        b = body
        while b not in (0, root):
            b = int(model.body_parentid[b])
        if b == root:
            out.append(body)
    return out


def planned_clearance(sim: TaskSim, trajectory: np.ndarray, distmax: float = 0.1) -> float:
    """Smallest distance (m) from the acting arm(s) to the table and the target along a plan.

    A kinematic check of the planned rows (not of the simulated motion): every collision
    geom of the acting arm or arms (upper shoulder to fingertips) against the table top and the
    target's geoms, by :func:`mujoco.mj_geomDistance`, with the arm at each row's joint
    targets and the fingers where they are in ``sim.data``. Distances beyond ``distmax``
    are reported as ``distmax``; a negative value is a penetration.

    Args:
        sim: the episode's simulator (its ``data`` is not modified).
        trajectory: (T, 16) rows from :func:`plan_robot_trajectory`.
        distmax: the largest distance worth resolving.

    """
    model, baxter, config = sim.model, sim.scene.robot, sim.config
    bodies = set()
    for arm in acting_arms(config.task, config.arm):
        root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{arm}_upper_shoulder")
        bodies |= set(_subtree_bodies(model, root))
    arm_geoms = [
        g
        for g in range(model.ngeom)
        if model.geom_bodyid[g] in bodies and (model.geom_contype[g] or model.geom_conaffinity[g])
    ]
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
    obstacles = [table, *np.flatnonzero(model.geom_bodyid == sim.scene.target_body).tolist()]
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = sim.data.qpos
    fromto = np.zeros(6)
    best = distmax
    for row in np.asarray(trajectory, dtype=float):
        scratch.qpos[baxter.qpos_adr] = row[:14]
        mujoco.mj_kinematics(model, scratch)
        for g1 in arm_geoms:
            for g2 in obstacles:
                best = min(best, mujoco.mj_geomDistance(model, scratch, g1, g2, distmax, fromto))
    return float(best)


class ScriptedRobotExpert(Policy):
    """The privileged scripted oracle: replays :func:`plan_robot_trajectory`.

    It is *privileged*: it ignores the human video and the camera images and reads the
    simulator's state (where the held object, the grasp and the target really are, the
    task and the props' sizes) to plan the motion, which a real robot imitating a video
    would not know. It is the upper bound of the benchmark tables and the source of the
    robot demonstrations.

    Args:
        sim: the episode's :class:`~baxter_imitate.tasks.sim.TaskSim`, or an object exposing one
            as ``.sim`` (e.g. the Gymnasium environment's ``env.unwrapped``).

    """

    name = "scripted_expert"
    privileged = True

    def __init__(self, sim) -> None:
        self._source = sim
        self.trajectory: np.ndarray | None = None
        self._step = 0

    @property
    def sim(self) -> TaskSim:
        """The simulator the expert plans in."""
        source = self._source
        return source if isinstance(source, TaskSim) else source.sim

    def reset(self, human_demo: np.ndarray, observation: dict) -> None:
        """Plan the episode from the simulator's current (start) state; the video is unused."""
        self.trajectory = plan_robot_trajectory(self.sim)
        self._step = 0

    def act(self, observation: dict) -> np.ndarray:
        """The next row of the planned trajectory (the last row once the plan has ended)."""
        if self.trajectory is None:
            raise RuntimeError("call reset() before act()")
        row = self.trajectory[min(self._step, len(self.trajectory) - 1)]
        self._step += 1
        return row.copy()
