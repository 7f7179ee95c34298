"""Baxter as the rest of the code sees it: joint names and limits, sites, actuators.

:class:`WristHold` is the one piece of kinematics here, for policies: it re-solves the wrist
of a joint target so the hand keeps an orientation.

Every number below comes from the joint table of ``shared/reference/baxter.md`` (Rethink
Robotics' ``baxter_description``) unless a comment says otherwise; ``assets/baxter/baxter.xml``
and ``baxter.urdf`` are built from the same table and ``tests/test_baxter_model.py`` checks
that they agree with each other and with these constants.

Grasp convention (used by the experts):

* the hand frame (site ``<arm>_hand``, the URDF ``<arm>_hand`` link) has its +z axis along
  the approach direction, out of the gripper;
* the two fingers slide along the hand's **y** axis (:data:`FINGER_SLIDE_AXIS`): finger
  ``l`` on the +y side, finger ``r`` on the -y side, both moving outward as the jaw opens;
* an object is held between the finger pads, centred on the site ``<arm>_grip``, which lies
  :data:`GRIP_OFFSET` metres along the hand's +z axis;
* the gripper command is normalised: 0 = fully closed (jaw :data:`GRIPPER_OPEN_RANGE` [0]),
  1 = fully open (jaw :data:`GRIPPER_OPEN_RANGE` [1]), linear in between.

Actuator order in ``baxter.xml``: the 14 arm joints (:data:`ARM_JOINTS`), then
``left_gripper``, ``right_gripper``, then ``head_pan`` (hold it at 0 to keep the ``head``
camera fixed).
"""

from __future__ import annotations

import mujoco
import numpy as np

from baxter_imitate.world import kinematics
from baxter_imitate.world.paths import asset_path

ARMS = ("left", "right")
JOINT_SUFFIXES = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

# The project's joint order: left_s0 .. left_w2, right_s0 .. right_w2.
ARM_JOINTS = tuple(f"{arm}_{j}" for arm in ARMS for j in JOINT_SUFFIXES)

# Joint limits (rad), effort (N m) and velocity (rad/s) limits of one arm, from the baxter.md
# joint table; the right arm has the same limits as the left.
_LIMITS_ONE_ARM = (
    (-1.70168, 1.70168),  # s0
    (-2.14700, 1.04700),  # s1
    (-3.05418, 3.05418),  # e0
    (-0.05000, 2.61800),  # e1
    (-3.05900, 3.05900),  # w0
    (-1.57080, 2.09400),  # w1
    (-3.05900, 3.05900),  # w2
)
_EFFORT_ONE_ARM = (50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0)
_VELOCITY_ONE_ARM = (1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0)

ARM_JOINT_LIMITS = np.array(_LIMITS_ONE_ARM * 2)  # (14, 2) lower, upper: baxter.md table
EFFORT_LIMITS = np.array(_EFFORT_ONE_ARM * 2)  # (14,) N m: baxter.md table
VELOCITY_LIMITS = np.array(_VELOCITY_ONE_ARM * 2)  # (14,) rad/s: baxter.md table (env v1 enforces)
HEAD_PAN_LIMITS = (-1.57080, 1.57080)  # rad: baxter.md table

# Rethink's neutral pose (``move_to_neutral``) of one arm, s0..w2; the ``home`` keyframe.
NEUTRAL_ARM = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
HOME_QPOS = np.concatenate([NEUTRAL_ARM, NEUTRAL_ARM])

# Gripper (our design, see assets/baxter/README.md): fingers in Baxter's wide finger slot
# so that 6-10 cm cups fit. Jaw opening = distance between the inner pad faces.
GRIPPER_OPEN_RANGE = (0.04, 0.11)  # jaw opening (m) at command 0 (closed) and 1 (open)
FINGER_TRAVEL = 0.035  # each finger's slide range (m): 0 closed .. FINGER_TRAVEL open
FINGER_SLIDE_AXIS = np.array([0.0, 1.0, 0.0])  # hand-frame axis the fingers slide along
APPROACH_AXIS = np.array([0.0, 0.0, 1.0])  # hand-frame approach direction
GRIP_OFFSET = 0.085  # grip site (pad centre) along the hand's +z axis (m)
FINGER_LENGTH = 0.08  # m; fingers start 0.025 m beyond the hand frame

HEAD_CAMERA = "head"  # the MJCF camera (tilted down at the table; see the README)
HEAD_PAN = "head_pan"  # joint and actuator name


def _check_arm(arm: str) -> None:
    if arm not in ARMS:
        raise ValueError(f"arm must be one of {ARMS}, got {arm!r}")


def arm_joints(arm: str) -> tuple[str, ...]:
    """Return the 7 joint (and actuator) names of ``arm`` ("left" or "right"), s0..w2."""
    _check_arm(arm)
    return tuple(f"{arm}_{j}" for j in JOINT_SUFFIXES)


def hand_site(arm: str) -> str:
    """Return the name of the site at the URDF ``<arm>_hand`` frame."""
    _check_arm(arm)
    return f"{arm}_hand"


def grip_site(arm: str) -> str:
    """Return the name of the site between the finger pads of ``arm``."""
    _check_arm(arm)
    return f"{arm}_grip"


def gripper_actuator(arm: str) -> str:
    """Return the name of the gripper actuator of ``arm`` (command 0 closed .. 1 open)."""
    _check_arm(arm)
    return f"{arm}_gripper"


def finger_joints(arm: str) -> tuple[str, str]:
    """Return the two finger slide joints of ``arm``: the +y finger, then the -y finger."""
    _check_arm(arm)
    return (f"{arm}_finger_l", f"{arm}_finger_r")


def opening_to_width(opening: float | np.ndarray) -> float | np.ndarray:
    """Convert a normalised gripper opening in [0, 1] to the jaw opening in metres."""
    lo, hi = GRIPPER_OPEN_RANGE
    return lo + np.clip(opening, 0.0, 1.0) * (hi - lo)


def width_to_opening(width: float | np.ndarray) -> float | np.ndarray:
    """Convert a jaw opening in metres to the normalised gripper opening, clipped to [0, 1]."""
    lo, hi = GRIPPER_OPEN_RANGE
    return np.clip((np.asarray(width, dtype=float) - lo) / (hi - lo), 0.0, 1.0)


def canonical_wrist(arm_q: np.ndarray) -> np.ndarray:
    """The same hand pose with the wrist on the branch of the neutral pose (``w1 >= 0``).

    Baxter's wrist (w0 roll, w1 pitch, w2 roll) reaches every orientation twice:
    ``(w0, w1, w2)`` and ``(w0 -+ pi, -w1, w2 -+ pi)`` give the hand the same orientation,
    and nearly the same place (w1 sits 1 cm off the w0 axis, so the hand moves by up to
    2 cm; :func:`baxter_imitate.tasks.grasping.robot_start_state` re-solves the IK from it). The
    two look alike in a camera image, so a learned policy cannot tell which one it is on;
    a person, and Baxter's demonstrators, keep one. This returns the branch with
    ``w1 >= 0`` (the neutral pose has w1 = 1.26), or ``arm_q`` unchanged when it is on it
    already or when the other branch would leave the joint limits.

    Args:
        arm_q: the 7 joint angles of one arm, s0..w2 (radians).

    """
    q = np.array(arm_q, dtype=float)
    if q.shape != (7,):
        raise ValueError(f"expected the 7 joint angles of one arm, got shape {q.shape}")
    if q[5] >= 0.0:
        return q
    lo, hi = ARM_JOINT_LIMITS[:7, 0], ARM_JOINT_LIMITS[:7, 1]
    flipped = q.copy()
    flipped[4] = q[4] - np.pi if q[4] > 0 else q[4] + np.pi
    flipped[5] = -q[5]
    flipped[6] = q[6] - np.pi if q[6] > 0 else q[6] + np.pi
    if np.any(flipped < lo) or np.any(flipped > hi):
        return q
    return flipped


def _require(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, obj, name)
    if index < 0:
        kind = mujoco.mju_type2Str(obj)
        raise KeyError(f"Baxter {kind} {name!r} not found in the model (wrong prefix?)")
    return index


class Baxter:
    """Resolved indices of Baxter's joints, actuators and sites in a compiled model.

    Args:
        model: a compiled model that contains ``baxter.xml``, loaded on its own, included,
            or attached with ``MjSpec.attach(..., prefix=prefix)``.
        prefix: the name prefix Baxter's elements carry in ``model``.

    Attributes:
        joint_ids, qpos_adr, dof_adr, actuator_ids: (14,) arrays for :data:`ARM_JOINTS`.
        gripper_actuator_ids: (2,) left, right.
        finger_qpos_adr, finger_dof_adr: (2, 2) arrays, [arm, finger].
        hand_site_ids, grip_site_ids: (2,) left, right.
        head_camera_site_id, head_camera_id: the ``head_camera`` site and ``head`` camera.
        head_pan_actuator_id: the ``head_pan`` actuator.

    """

    def __init__(self, model: mujoco.MjModel, prefix: str = "") -> None:
        self.model = model
        self.prefix = prefix
        obj = mujoco.mjtObj

        def find(kind: mujoco.mjtObj, name: str) -> int:
            return _require(model, kind, prefix + name)

        self.joint_ids = np.array([find(obj.mjOBJ_JOINT, n) for n in ARM_JOINTS])
        self.qpos_adr = model.jnt_qposadr[self.joint_ids].copy()
        self.dof_adr = model.jnt_dofadr[self.joint_ids].copy()
        self.actuator_ids = np.array([find(obj.mjOBJ_ACTUATOR, n) for n in ARM_JOINTS])
        self.gripper_actuator_ids = np.array(
            [find(obj.mjOBJ_ACTUATOR, gripper_actuator(a)) for a in ARMS]
        )
        finger_ids = np.array([[find(obj.mjOBJ_JOINT, n) for n in finger_joints(a)] for a in ARMS])
        self.finger_qpos_adr = model.jnt_qposadr[finger_ids].copy()
        self.finger_dof_adr = model.jnt_dofadr[finger_ids].copy()
        self.hand_site_ids = np.array([find(obj.mjOBJ_SITE, hand_site(a)) for a in ARMS])
        self.grip_site_ids = np.array([find(obj.mjOBJ_SITE, grip_site(a)) for a in ARMS])
        self.head_camera_site_id = find(obj.mjOBJ_SITE, "head_camera")
        self.head_camera_id = find(obj.mjOBJ_CAMERA, HEAD_CAMERA)
        self.head_pan_actuator_id = find(obj.mjOBJ_ACTUATOR, HEAD_PAN)

    @staticmethod
    def arm_index(arm: str) -> int:
        """Return 0 for "left", 1 for "right"."""
        _check_arm(arm)
        return ARMS.index(arm)

    def arm_qpos(self, data: mujoco.MjData) -> np.ndarray:
        """Return the 14 arm joint positions (a copy), in :data:`ARM_JOINTS` order."""
        return data.qpos[self.qpos_adr].copy()

    def arm_qvel(self, data: mujoco.MjData) -> np.ndarray:
        """Return the 14 arm joint velocities (a copy), in :data:`ARM_JOINTS` order."""
        return data.qvel[self.dof_adr].copy()

    def set_arm_qpos(self, data: mujoco.MjData, q: np.ndarray) -> None:
        """Set the 14 arm joint positions and zero their velocities (call ``mj_forward`` after)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (14,):
            raise ValueError(f"expected 14 arm joint positions, got shape {q.shape}")
        data.qpos[self.qpos_adr] = q
        data.qvel[self.dof_adr] = 0.0

    def gripper_opening(self, data: mujoco.MjData) -> np.ndarray:
        """Return the normalised jaw opening of (left, right) in [0, 1] from the finger joints."""
        q = data.qpos[self.finger_qpos_adr].mean(axis=1)
        return np.clip(q / FINGER_TRAVEL, 0.0, 1.0)

    def set_gripper_opening(self, data: mujoco.MjData, left: float, right: float) -> None:
        """Place both fingers of each hand at a normalised opening in [0, 1] (velocities zeroed)."""
        for row, opening in enumerate((left, right)):
            data.qpos[self.finger_qpos_adr[row]] = float(np.clip(opening, 0, 1)) * FINGER_TRAVEL
            data.qvel[self.finger_dof_adr[row]] = 0.0

    def set_ctrl(self, data: mujoco.MjData, arm_targets: np.ndarray, grippers: np.ndarray) -> None:
        """Write 14 joint position targets (clipped to the joint limits) and 2 gripper commands.

        Args:
            data: the simulation state.
            arm_targets: (14,) joint targets in :data:`ARM_JOINTS` order (rad).
            grippers: (2,) left and right gripper commands, 0 closed .. 1 open.

        """
        arm_targets = np.asarray(arm_targets, dtype=float)
        grippers = np.asarray(grippers, dtype=float)
        if arm_targets.shape != (14,) or grippers.shape != (2,):
            raise ValueError(
                f"expected (14,) arm targets and (2,) gripper commands, got "
                f"{arm_targets.shape} and {grippers.shape}"
            )
        lo, hi = ARM_JOINT_LIMITS.T
        data.ctrl[self.actuator_ids] = np.clip(arm_targets, lo, hi)
        data.ctrl[self.gripper_actuator_ids] = np.clip(grippers, 0.0, 1.0)

    def site_pose(self, data: mujoco.MjData, site_id: int) -> tuple[np.ndarray, np.ndarray]:
        """Return the world position (3,) and rotation matrix (3, 3) of a site (copies)."""
        return data.site_xpos[site_id].copy(), data.site_xmat[site_id].reshape(3, 3).copy()

    def hand_pose(self, data: mujoco.MjData, arm: str) -> tuple[np.ndarray, np.ndarray]:
        """Return the world pose (position, rotation) of the ``<arm>_hand`` site."""
        return self.site_pose(data, self.hand_site_ids[self.arm_index(arm)])

    def grip_pose(self, data: mujoco.MjData, arm: str) -> tuple[np.ndarray, np.ndarray]:
        """Return the world pose (position, rotation) of the ``<arm>_grip`` site."""
        return self.site_pose(data, self.grip_site_ids[self.arm_index(arm)])


class WristHold:
    """Keeps each hand at one orientation by re-solving the wrist of a joint target.

    Baxter's wrist (w0, w1, w2) turns the hand almost without moving it: the wrist's centre
    is where s0..e1 put it, and w1 sits 1 cm off the w0 axis. :meth:`__call__` keeps the
    shoulder and elbow of a 14-joint target as given and re-solves each arm's three wrist
    joints (orientation-only IK on :func:`grip_site`) so the hand has the orientation it
    had at :meth:`reset`. A policy that reads the arm from camera images sees the wrist
    least: the pitch w1 of a hand holding an object is a few pixels at 64 px, yet 20
    degrees of it move the held object 8-10 cm. Where the task holds the hand's
    orientation fixed (placing: the experts carry the object as grasped), holding it
    removes that error. Where the task turns the hand about its approach axis (pouring
    tilts the cup by rolling w2), ``free_roll`` holds the approach axis alone and keeps the
    target's roll about it.

    The kinematics come from ``assets/baxter/baxter.xml`` compiled on its own, so a policy
    needs nothing from the env but its own joint angles.

    Args:
        free_roll: hold the approach axis (the grip site's z) and leave the roll about it
            to the target, rather than hold the whole orientation.

    """

    def __init__(self, free_roll: bool = False) -> None:
        self.model = mujoco.MjModel.from_xml_path(str(asset_path("baxter", "baxter.xml")))
        self.baxter = Baxter(self.model)
        self._data = mujoco.MjData(self.model)
        self._scratch = mujoco.MjData(self.model)
        self._wrists = [arm_joints(arm)[4:] for arm in ARMS]
        self.orientations: np.ndarray | None = None  # (2, 4) wxyz, left and right hands
        self.free_roll = bool(free_roll)

    def _arm_joints(self, joints) -> np.ndarray:
        q = np.asarray(joints, dtype=float)
        if q.shape[-1] < 14:
            raise ValueError(f"expected the 14 arm joint angles first, got shape {q.shape}")
        return q[:14]

    def hand_orientations(self, joints) -> np.ndarray:
        """The ``(2, 4)`` orientations (wxyz) of the left and right grip sites at ``joints``."""
        self.baxter.set_arm_qpos(self._data, self._arm_joints(joints))
        mujoco.mj_kinematics(self.model, self._data)
        sites = self.baxter.grip_site_ids
        return np.array([kinematics.quat_from_mat(self._data.site_xmat[s]) for s in sites])

    def reset(self, agent_pos) -> None:
        """Hold the hand orientations that the joints ``agent_pos[:14]`` give."""
        self.orientations = self.hand_orientations(agent_pos)

    def __call__(self, joint_targets) -> np.ndarray:
        """``joint_targets`` (14 or more values) with each arm's wrist re-solved; a copy."""
        if self.orientations is None:
            raise RuntimeError("WristHold.reset(agent_pos) must come before the first call")
        out = np.array(joint_targets, dtype=np.float64)
        targets = self.orientations
        if self.free_roll:
            wanted = self.hand_orientations(out)
            targets = np.array([_keep_roll(h, w) for h, w in zip(targets, wanted, strict=True)])
        else:
            self.baxter.set_arm_qpos(self._data, self._arm_joints(out))
        for k in range(len(ARMS)):
            result = kinematics.solve_ik(
                self.model,
                self._data,
                self.baxter.grip_site_ids[k],
                None,
                targets[k],
                joints=self._wrists[k],
                q_init=out[7 * k + 4 : 7 * k + 7],
                max_iters=20,
                tol_rot=1e-3,
                scratch=self._scratch,
            )
            out[7 * k + 4 : 7 * k + 7] = result.qpos
        return out.astype(np.asarray(joint_targets).dtype, copy=False)


def _keep_roll(held: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """``held`` turned by ``wanted``'s roll about the hand's approach axis (z), as wxyz."""
    change = kinematics.quat_mul(kinematics.quat_conj(held), wanted)  # in the held hand's frame
    twist = np.array([change[0], 0.0, 0.0, change[3]])  # its part about the hand's z
    norm = np.linalg.norm(twist)
    if norm < 1e-9:  # a half turn about an axis across the approach: no roll to keep
        return held
    return kinematics.quat_mul(held, twist / norm)
