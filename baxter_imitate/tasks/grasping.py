"""Grasps and episode start states: the held object in Baxter's gripper or the human's hand.

One grasp convention serves the robot and the human (see ``assets/objects/README.md``,
``assets/baxter/README.md`` and :mod:`baxter_imitate.world.human`): a prop is approached along its
own +x axis, squeezed along its y axis at its grasp point (site ``<prop>_grasp``), and its
axis (+z) points along the hand frame's +x. The hand frames: Baxter's ``<arm>_grip`` site
(z = approach, fingers along y) and the human's ``human_<side>_hand`` site (z out of the
palm, x toward the thumb). :data:`PROP_IN_HAND` is that fixed rotation.

At the start of a pour or place episode the source object is in the acting hand just
above its place on the table: :func:`initial_state` poses the acting arm (robot) or the
person (human) by inverse kinematics, moves the source object and its beads rigidly into
the grasp, closes the gripper (or switches on the human's weld) and lets the physics
settle. The tasks that start with the source on the table (pick, stack, push, pull) start
from Baxter's neutral pose with both grippers open, and the person at rest, arms hanging.

Baxter grasps an object on the table from above (:data:`TOP_GRASP_IN_HAND`: approach
straight down, the jaws across the object's y axis), since a side grasp at table height
would put the gripper's base, 4 cm below its approach axis, into the table; the person
keeps the thumb-up side grasp. Both hold the object at :func:`table_grasp_offset`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from baxter_imitate.tasks.registry import task_info
from baxter_imitate.world import human, kinematics, props, robot
from baxter_imitate.world.scene import HUMAN_PREFIX, Scene

# Columns: the prop's x, y, z axes in the hand frame (approach z; prop axis along hand x).
PROP_IN_HAND = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
# Columns: the prop's x, y, z axes in Baxter's hand frame for a grasp from above: the
# approach (hand z) points down the prop's -z, the jaws (hand y) close along the prop's y.
TOP_GRASP_IN_HAND = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
# the same grasp with the hand turned half a turn about its approach (the jaws are symmetric)
TOP_GRASP_TURNED = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
# m: the lowest grasp point above an object's underside, so that the finger pads (2 cm
# below the grip site) stay clear of the table top
TOP_GRASP_MIN_HEIGHT = 0.025
SETTLE_TIME = 0.3  # seconds of physics after placing the grasp, so contacts and beads settle
ROBOT_APPROACH_YAW = 0.0  # the robot's hand points straight ahead (+x) at the start
GRIP_SQUEEZE = 0.004  # m: fingers start this much inside the object's width


def grasp_offset(spec) -> np.ndarray:
    """The grasp point of a source prop in its own frame."""
    if isinstance(spec, props.CupSpec):
        return props.cup_grasp_offset(spec)
    return props.place_object_grasp_offset(spec)


def table_grasp_offset(spec: props.PlaceObjectSpec | props.CrateSpec) -> np.ndarray:
    """The grasp point of an object picked from the table, in its own frame.

    The centre of the object, raised to :data:`TOP_GRASP_MIN_HEIGHT` for flat ones.
    """
    half = props.object_height(spec) / 2
    return np.array([0.0, 0.0, max(half, TOP_GRASP_MIN_HEIGHT)])


def grasp_width(spec) -> float:
    """The object's width across the jaw at its grasp point (metres)."""
    if isinstance(spec, props.CupSpec):
        return props.cup_grasp_width(spec)
    return props.place_object_grasp_width(spec)


def hand_pose_for_object(
    obj_pos, obj_quat, offset, in_hand: np.ndarray = PROP_IN_HAND
) -> tuple[np.ndarray, np.ndarray]:
    """World pose of the hand frame that holds an object at ``obj_pos, obj_quat``.

    ``in_hand`` is the grasp's rotation (:data:`PROP_IN_HAND`, or
    :data:`TOP_GRASP_IN_HAND` for Baxter's grasp from above).
    """
    r_obj = kinematics.mat_from_quat(obj_quat)
    hand_pos = np.asarray(obj_pos, float) + r_obj @ offset
    return hand_pos, kinematics.quat_from_mat(r_obj @ in_hand.T)


def object_pose_in_hand(
    hand_pos, hand_quat, offset, in_hand: np.ndarray = PROP_IN_HAND
) -> tuple[np.ndarray, np.ndarray]:
    """World pose of an object held by a hand frame at ``hand_pos, hand_quat``."""
    r_obj = kinematics.mat_from_quat(hand_quat) @ in_hand
    return np.asarray(hand_pos, float) - r_obj @ offset, kinematics.quat_from_mat(r_obj)


def source_pose(scene: Scene, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Current world position and orientation of the source object's free joint."""
    adr = scene.source_qpos_adr
    return data.qpos[adr : adr + 3].copy(), data.qpos[adr + 3 : adr + 7].copy()


def move_source(scene: Scene, data: mujoco.MjData, pos, quat) -> None:
    """Move the source object, and rigidly with it its beads, to a new pose (velocities 0)."""
    old_pos, old_quat = source_pose(scene, data)
    r_old = kinematics.mat_from_quat(old_quat)
    r_new = kinematics.mat_from_quat(quat)
    delta = r_new @ r_old.T
    adr = scene.source_qpos_adr
    data.qpos[adr : adr + 3] = pos
    data.qpos[adr + 3 : adr + 7] = quat
    for bead_adr in scene.bead_qpos_adr:
        data.qpos[bead_adr : bead_adr + 3] = pos + delta @ (
            data.qpos[bead_adr : bead_adr + 3] - old_pos
        )
        data.qpos[bead_adr + 3 : bead_adr + 7] = kinematics.quat_mul(
            kinematics.quat_from_mat(delta), data.qpos[bead_adr + 3 : bead_adr + 7]
        )
    for body in [scene.source_body, *scene.bead_bodies]:
        dof = scene.model.body_dofadr[body]
        data.qvel[dof : dof + 6] = 0.0


def robot_start_grip_pose(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Target pose of the acting arm's grip site: the source held upright at its start."""
    config = scene.config
    start_pos = np.array(scene.model.body_pos[scene.source_body])
    yaw = kinematics.quat_from_yaw(ROBOT_APPROACH_YAW)
    return hand_pose_for_object(start_pos, yaw, grasp_offset(config.source))


def solve_arm(
    scene: Scene,
    data: mujoco.MjData,
    arm: str,
    target_pos,
    target_quat,
    q_init=None,
    **kwargs,
) -> kinematics.IKResult:
    """Inverse kinematics of one Baxter arm's grip site (7 joints, neutral-pose bias)."""
    return kinematics.solve_ik(
        scene.model,
        data,
        robot.grip_site(arm),
        target_pos,
        target_quat,
        joints=robot.arm_joints(arm),
        q_init=robot.NEUTRAL_ARM if q_init is None else q_init,
        nullspace_target=robot.NEUTRAL_ARM,
        **kwargs,
    )


def _settle(scene: Scene, data: mujoco.MjData) -> None:
    for _ in range(int(round(SETTLE_TIME / scene.model.opt.timestep))):
        mujoco.mj_step(scene.model, data)


def _on_canonical_wrist(scene, data, result, grip_pos, grip_quat) -> kinematics.IKResult:
    """The start IK solution moved to the neutral wrist branch, re-solved to the exact pose.

    The wrist flip of :func:`baxter_imitate.world.robot.canonical_wrist` is exact for an ideal
    spherical wrist; Baxter's w1 sits 1 cm off the w0 axis, so the flipped posture puts
    the hand up to 2 cm off the grasp, and a few IK iterations from it, pulled toward it,
    put it back. The original solution is kept if that fails or leaves the branch.
    """
    flipped = robot.canonical_wrist(result.qpos)
    if np.array_equal(flipped, result.qpos):
        return result
    arm = scene.config.arm
    again = kinematics.solve_ik(
        scene.model,
        data,
        robot.grip_site(arm),
        grip_pos,
        grip_quat,
        joints=robot.arm_joints(arm),
        q_init=flipped,
        nullspace_target=flipped,
        max_iters=400,
    )
    return again if again.success and again.qpos[5] >= 0.0 else result


def robot_start_state(scene: Scene) -> mujoco.MjData:
    """The robot-acting start: the acting hand holds the source just above the table.

    From env version 1 on (``scene.dynamics.canonical_wrist``) the arm's wrist is put on
    the branch of the neutral pose (:func:`baxter_imitate.world.robot.canonical_wrist`), so that
    every episode starts in the same kind of posture.
    """
    model, config, baxter = scene.model, scene.config, scene.robot
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    grip_pos, grip_quat = robot_start_grip_pose(scene)
    result = solve_arm(scene, data, config.arm, grip_pos, grip_quat, max_iters=400)
    if not result.success:
        raise RuntimeError(
            f"no start pose for the {config.arm} arm holding the source at "
            f"{config.source_xy} (IK error {result.pos_error * 100:.1f} cm, "
            f"{np.rad2deg(result.rot_error):.1f} deg); the configuration is out of reach"
        )
    if scene.dynamics.canonical_wrist:  # one wrist branch for every episode (env v1)
        result = _on_canonical_wrist(scene, data, result, grip_pos, grip_quat)
    result.apply(model, data)
    mujoco.mj_kinematics(model, data)
    hand_pos, hand_quat = kinematics.site_pose(model, data, robot.grip_site(config.arm))
    move_source(scene, data, *object_pose_in_hand(hand_pos, hand_quat, grasp_offset(config.source)))

    width = grasp_width(config.source) - GRIP_SQUEEZE
    openings = {arm: 1.0 for arm in robot.ARMS}
    openings[config.arm] = float(robot.width_to_opening(width))
    baxter.set_gripper_opening(data, openings["left"], openings["right"])
    grippers = np.array([1.0, 1.0])
    grippers[robot.ARMS.index(config.arm)] = 0.0
    baxter.set_ctrl(data, baxter.arm_qpos(data), grippers)
    mujoco.mj_forward(model, data)
    _settle(scene, data)
    return data


def human_start_state(scene: Scene) -> tuple[mujoco.MjData, human.HumanArm]:
    """The human-acting start: the person holds the source just above the table.

    Returns the state and the :class:`~baxter_imitate.world.human.HumanArm` that solved it (warm
    for tracking the demonstration's hand path).
    """
    model, config = scene.model, scene.config
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    scene.robot.set_gripper_opening(data, 1.0, 1.0)
    scene.robot.set_ctrl(data, robot.HOME_QPOS, np.ones(2))
    human.set_human_qpos(model, data, human.REST_POSE, prefix=HUMAN_PREFIX)
    side = scene.human_side
    arm = human.HumanArm(model, side, prefix=HUMAN_PREFIX)
    start_pos = np.array(model.body_pos[scene.source_body])
    offset = grasp_offset(config.source)
    # The grasp point is on the upright object's axis, so the hand's place does not depend
    # on its yaw; the most natural thumb-up grasp (of a few approach turns) fixes the yaw.
    hand_pos = start_pos + offset
    solution, _ = arm.solve_side_grasp(data, hand_pos)
    if not solution.success:
        raise RuntimeError(
            f"the human cannot reach the source at {config.source_xy} "
            f"(IK error {solution.pos_error * 100:.1f} cm)"
        )
    human.set_human_qpos(model, data, arm.pose(), prefix=HUMAN_PREFIX)
    mujoco.mj_kinematics(model, data)
    site = HUMAN_PREFIX + human.HAND_SITES[side]
    actual_pos, actual_quat = kinematics.site_pose(model, data, site)
    obj_pos, obj_quat = object_pose_in_hand(actual_pos, actual_quat, offset)
    move_source(scene, data, obj_pos, obj_quat)
    data.mocap_pos[scene.driver_mocap] = obj_pos
    data.mocap_quat[scene.driver_mocap] = obj_quat
    mujoco.mj_forward(model, data)
    _settle(scene, data)
    return data, arm


def _set_articulation(scene: Scene, data: mujoco.MjData) -> None:
    """Put the source's joint where the task starts it: a book's cover open."""
    if task_info(scene.config.task).source == "book":
        data.qpos[scene.source_qpos_adr] = props.BOOK_OPEN_ANGLE


def robot_table_start_state(scene: Scene) -> mujoco.MjData:
    """The start of a task with the source on the table: Baxter neutral, grippers open."""
    model, baxter = scene.model, scene.robot
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    _set_articulation(scene, data)
    baxter.set_gripper_opening(data, 1.0, 1.0)
    baxter.set_ctrl(data, robot.HOME_QPOS, np.ones(2))
    mujoco.mj_forward(model, data)
    _settle(scene, data)
    return data


def resting_arm(model: mujoco.MjModel, side: str, include_waist: bool = True) -> human.HumanArm:
    """The person's ``side`` arm IK, warm-started at the rest pose (arms hanging)."""
    arm = human.HumanArm(model, side, prefix=HUMAN_PREFIX, include_waist=include_waist)
    rest = human.pose_dict(human.REST_POSE)
    arm.warm_start([rest[name[len(HUMAN_PREFIX) :]] for name in arm.joint_names])
    return arm


def human_table_start_state(scene: Scene) -> tuple[mujoco.MjData, human.HumanArm]:
    """The person at rest beside a source on the table (the weld to its driver off).

    Returns the state and the :class:`~baxter_imitate.world.human.HumanArm` of the hand
    on the objects' side, warm-started at the rest pose.
    """
    model = scene.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    _set_articulation(scene, data)
    scene.robot.set_gripper_opening(data, 1.0, 1.0)
    scene.robot.set_ctrl(data, robot.HOME_QPOS, np.ones(2))
    human.set_human_qpos(model, data, human.REST_POSE, prefix=HUMAN_PREFIX)
    arm = resting_arm(model, scene.human_side)
    mujoco.mj_kinematics(model, data)
    data.mocap_pos[scene.driver_mocap] = data.xpos[scene.source_body]
    data.mocap_quat[scene.driver_mocap] = data.xquat[scene.source_body]
    mujoco.mj_forward(model, data)
    _settle(scene, data)
    return data, arm


def initial_state(scene: Scene) -> mujoco.MjData:
    """The start state of a scene, for the robot or the human (per its config)."""
    table = task_info(scene.config.task).start == "table"
    if scene.config.actor == "human":
        return (human_table_start_state if table else human_start_state)(scene)[0]
    return robot_table_start_state(scene) if table else robot_start_state(scene)
