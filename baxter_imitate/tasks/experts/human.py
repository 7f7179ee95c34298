"""The scripted human demonstrator: a third-person video of the person doing the task.

The human expert (:func:`record_human_demo`) performs what the robot watches. It composes the
configuration's scene with the person acting (:func:`baxter_imitate.world.scene.compose_scene`
of ``config.with_actor("human")``), starts from the shared grasp convention
(:func:`baxter_imitate.tasks.grasping.human_start_state`: the person, standing across the table,
holds the source object thumb-up just above its place) and plays the *same* task plan the
robot expert plays (:func:`baxter_imitate.tasks.experts.plan.task_plan`, from the person's own
start pose) with the person's arm inverse kinematics:

* **Pour**: lift the cup, carry it beside the target cup, tilt it past 90 degrees so the
  beads run out into the target, hold, return it upright and lift it away. The person
  holds the cup by its axis only (:func:`baxter_imitate.world.human.solve_arm_axis_ik`: the
  hand's roll about a cup's axis changes nothing), so the pour becomes a forearm roll
  toward the body's midline, and of a few tilt axes (the plan's start yaw, which a cup
  does not care about either) plays the one its arm reaches most naturally.
* **Place**: lift the object, carry it over the box, lower it to just above the rim,
  let go (the weld that carries it is switched off at the plan's ``"open"`` moment) and
  lift the empty hand away. The object is held by its (upright) axis too: the hand's
  yaw is the arm's choice.

The person performs at a randomly varied pace (:func:`sample_time_warp`: an overall speed
of 0.8-1.25 times the plan's, a smooth local variation, and a pause before starting and
after finishing), so the human demonstration is paired with the robot's but not aligned
in time. The head follows the hand; the free arm hangs. Physics runs at the scene's 2 ms
step so the beads really pour: every 2 ms the mocap driver welded to the held object
moves along the hand's path, and every :data:`CONTROL_HZ` tick the person's joints are
set (zero velocity) from the IK. The ``third_person`` camera sees the scene at
:data:`CONTROL_HZ` (the raw video, whose length varies with the pace), subsampled to
``n_frames`` (the paper subsamples every demo to 200 steps); only the kept frames are
rendered. The outcome is judged with the robot's success predicates
(:func:`baxter_imitate.tasks.success.update_pour`,
:func:`~baxter_imitate.tasks.success.update_place`).

Everything is drawn from the caller's generator: the same configuration and generator
state give byte-identical videos.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from baxter_imitate.tasks import grasping, success
from baxter_imitate.tasks.config import TaskConfig
from baxter_imitate.tasks.experts import plan as task_plans
from baxter_imitate.tasks.judge import SuccessJudge
from baxter_imitate.tasks.registry import task_info
from baxter_imitate.tasks.sim import DEMO_STEPS
from baxter_imitate.world import human, kinematics, props, workspace
from baxter_imitate.world.rendering import Renderer
from baxter_imitate.world.scene import HUMAN_PREFIX, Scene, compose_scene

CAMERA = "third_person"
CONTROL_HZ = 25  # IK ticks and raw video frames per second of the person's performance
SPEED_RANGE = (0.8, 1.25)  # overall pace, times the plan's (log-uniform)
PACE_VARIATION = 0.25  # amplitude of the smooth local variation of the log pace
PACE_HARMONICS = 3  # the local variation is a sum of this many sines over the plan
START_PAUSE = (0.3, 1.5)  # seconds the person waits before moving (uniform)
END_PAUSE = (0.5, 1.5)  # seconds the person lingers after the plan's end (uniform)
# Pour tilt axes tried (world yaw, radians, for the person's right hand; mirrored for the
# left): about the line from the person to the robot, turned a little toward the hand's side.
TILT_AXES = np.deg2rad((-20.0, 0.0, 20.0, 40.0))
FREE_ARM_SWINGS = (0.6, 0.3, 0.0, -0.3)  # free arm's forward swing, per radian of lean, tried
TABLE_CLEARANCE = 0.02  # m: the free hand stays this far above the table top (or off it)
_TILT_CHECKS = 3  # IK checks along the tilt when choosing a pour's tilt axis
_CARRY_CHECKS = 6  # IK steps along the carry to the pour, before trying the tilt axes


@dataclasses.dataclass(frozen=True)
class TimeWarp:
    """When the person performs which moment of the plan.

    The person waits ``start_pause`` seconds, then plays the plan (``plan_duration``
    seconds long) at ``speed`` times its pace modulated by a smooth positive factor, then
    lingers ``end_pause`` seconds. :meth:`source_time` maps the person's clock to plan
    time; it is continuous and non-decreasing.

    Attributes:
        plan_duration: length of the plan (s).
        speed: overall pace factor (1 = the plan's own pace).
        start_pause: wait before moving (s).
        end_pause: wait after the plan's end (s).
        grid_time: the person's clock (s, from the start of moving) at ``grid_source``.
        grid_source: plan times (s) from 0 to ``plan_duration``.

    """

    plan_duration: float
    speed: float
    start_pause: float
    end_pause: float
    grid_time: np.ndarray
    grid_source: np.ndarray

    @property
    def motion_duration(self) -> float:
        """Seconds the person takes to play the plan."""
        return float(self.grid_time[-1])

    @property
    def total_duration(self) -> float:
        """Seconds of the whole performance, pauses included."""
        return self.start_pause + self.motion_duration + self.end_pause

    def source_time(self, t) -> np.ndarray:
        """Plan time (s) at the person's clock ``t`` (s from the start of the performance)."""
        return np.interp(
            np.asarray(t, dtype=float) - self.start_pause, self.grid_time, self.grid_source
        )


def sample_time_warp(rng: np.random.Generator, plan_duration: float) -> TimeWarp:
    """Draw a person's pace for a plan of ``plan_duration`` seconds (all draws from ``rng``).

    The pace (plan seconds per second) is ``speed * exp(v(s))``: ``speed`` log-uniform in
    :data:`SPEED_RANGE`, ``v`` a sum of :data:`PACE_HARMONICS` sines over the plan of
    random phase and amplitudes up to :data:`PACE_VARIATION` / k; the pauses are uniform in
    :data:`START_PAUSE` and :data:`END_PAUSE`.
    """
    lo, hi = SPEED_RANGE
    speed = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    amps = rng.uniform(-PACE_VARIATION, PACE_VARIATION, PACE_HARMONICS) / np.arange(
        1, PACE_HARMONICS + 1
    )
    phases = rng.uniform(0.0, 2.0 * math.pi, PACE_HARMONICS)
    start_pause = float(rng.uniform(*START_PAUSE))
    end_pause = float(rng.uniform(*END_PAUSE))
    source = np.linspace(0.0, plan_duration, 1001)
    k = np.arange(1, PACE_HARMONICS + 1)[:, None]
    log_pace = (
        amps[:, None] * np.sin(2 * math.pi * k * source / plan_duration + phases[:, None])
    ).sum(0)
    inv_pace = 1.0 / (speed * np.exp(log_pace))  # seconds of the person per plan second
    steps = 0.5 * (inv_pace[1:] + inv_pace[:-1]) * np.diff(source)
    grid_time = np.concatenate([[0.0], np.cumsum(steps)])
    return TimeWarp(plan_duration, speed, start_pause, end_pause, grid_time, source)


@dataclasses.dataclass(frozen=True)
class HumanDemo:
    """A recorded human demonstration.

    Attributes:
        video: ``n_frames x H x W x 3`` uint8, the ``third_person`` camera (top-left origin).
        raw_length: frames of the performance at :data:`CONTROL_HZ` before subsampling.
        time_warp: ``(n_frames,)`` plan time (s) each output frame shows (non-decreasing):
            how the demonstration is misaligned with the plan (and the robot's demo).
        success: the human's flags with the robot's predicates: ``reached``, ``poured``
            (pour) or ``dropped`` (place), and ``is_success``.
        beads_in_target: fraction of beads resting in the target cup at the end (0 for
            place).
        speed: the overall pace factor the person played the plan at.
        max_lean: the deepest forward lean of the person's trunk (rad).
        ik_misses: IK ticks whose hand missed its target (beyond the solver's tolerance).

    """

    video: np.ndarray
    raw_length: int
    time_warp: np.ndarray
    success: dict
    beads_in_target: float
    speed: float
    max_lean: float
    ik_misses: int


# ------------------------------------------------------------------------ the hand's path
def _between(pose0, pose1, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` poses from just past ``pose0`` to ``pose1``: positions linear, rotations nlerp."""
    (p0, q0), (p1, q1) = pose0, pose1
    s = (np.arange(1, n + 1) / n)[:, None]
    if float(np.dot(q0, q1)) < 0.0:
        q1 = -q1
    quats = (1.0 - s) * q0 + s * q1
    return (1.0 - s) * p0 + s * p1, quats / np.linalg.norm(quats, axis=1, keepdims=True)


class _HandPath:
    """The hand's target at each plan time: the grasp point and the held object's axis.

    The plan moves the object's grasp point (on the object's axis) and turns the object;
    the person holds it by the same grasp at a roll about its axis of the arm's choosing
    (the IK leaves it free), so only the grasp point and the axis are prescribed.
    """

    def __init__(self, plan, hand_drop: float = 0.0):
        self.plan = plan
        self.hand_drop = hand_drop  # m: the hand's lowest point below its hand point

    def target(self, time: float) -> tuple[np.ndarray, np.ndarray, str]:
        pos, quat, grip = task_plans.sample(self.plan, time)
        return pos, kinematics.mat_from_quat(quat)[:, 2], grip

    def turn(self, time: float) -> float:
        """The plan's turn of the object about the vertical at ``time``, from the grasp on."""
        _, quat, _ = task_plans.sample(self.plan, time)
        start = kinematics.mat_from_quat(self.plan[1].quat)  # the object as it is grasped
        return success.yaw_change(start, kinematics.mat_from_quat(quat))


def _tilt_keyframe(plan) -> int:
    """Index of the plan's most tilted keyframe (the pour)."""
    tilts = [success.tilt_angle(kinematics.mat_from_quat(k.quat)[:, 2]) for k in plan]
    return int(np.argmax(tilts))


def _track(arm: human.HumanArm, data: mujoco.MjData, path: _HandPath, t0: float, t1: float, n: int):
    """Follow ``path`` from ``t0`` to ``t1`` in ``n`` IK steps; returns a cost (0 if natural)."""
    cost = 0.0
    for t in np.linspace(t0, t1, n + 1)[1:]:
        pos, axis, _ = path.target(t)
        result = arm.solve_axis(data, pos, axis)
        if not result.success:
            cost += 10.0 + 100.0 * result.pos_error + result.rot_error
    return cost + arm.posture_cost()


def _choose_path(scene: Scene, data: mujoco.MjData, arm: human.HumanArm, grasp_pos, obj_quat):
    """The plan the person plays: for a pour, the tilt axis its arm reaches most naturally."""
    config, model = scene.config, scene.model
    target_pos = np.array(model.body_pos[scene.target_body])
    reference = _HandPath(task_plans.task_plan(config, grasp_pos, obj_quat, target_pos))
    if config.task != "pour":
        return reference
    probe = human.HumanArm(model, arm.side, prefix=arm.prefix)
    probe.warm_start(arm.last_qpos)
    k_pour = _tilt_keyframe(reference.plan)
    _track(probe, data, reference, 0.0, reference.plan[k_pour - 1].time, _CARRY_CHECKS)
    carried = probe.last_qpos
    best = None
    mirror = 1.0 if arm.side == "right" else -1.0
    for axis_yaw in mirror * TILT_AXES:
        path = _HandPath(
            task_plans.task_plan(config, grasp_pos, kinematics.quat_from_yaw(axis_yaw), target_pos)
        )
        probe.warm_start(carried)
        t0, t1 = path.plan[k_pour - 1].time, path.plan[k_pour].time
        cost = _track(probe, data, path, t0, t1, _TILT_CHECKS)
        if best is None or cost < best[0]:
            best = (cost, path)
    return best[1]


# m: the edge of the person's thumb-up hand below the palm's centre (the hand site), the
# part that presses a button
HAND_DROP = 0.04
# A two-handed task's second hand moves its arm alone, on the trunk that the first hand's
# IK leaned and turned, which leaves it up to 2 cm short at the ends of the crate's push
# (a pixel of the 64 px video): it tracks its path to within SECOND_HAND_TOLERANCE (m)
# and SECOND_HAND_TURN (rad), and a miss stops at SECOND_HAND_ITERS iterations.
SECOND_HAND_TOLERANCE = 0.01
SECOND_HAND_TURN = 0.07
SECOND_HAND_ITERS = 60


def _table_path(scene: Scene, data: mujoco.MjData, arm: human.HumanArm) -> _HandPath:
    """The plan of a task that starts with the source on the table, from the person's rest.

    The plan's first keyframe is the object the resting hand would hold by the person's
    grasp (:data:`~baxter_imitate.tasks.grasping.PROP_IN_HAND`). Of two hands, each
    works on its own side of the object (:func:`~baxter_imitate.tasks.experts.plan.
    hand_lateral`; the person's right hand is on the robot's left, +y).
    """
    model = scene.model
    mujoco.mj_kinematics(model, data)
    site = HUMAN_PREFIX + human.HAND_SITES[arm.side]
    hand_pos, hand_quat = kinematics.site_pose(model, data, site)
    _, virtual_quat = grasping.object_pose_in_hand(hand_pos, hand_quat, np.zeros(3))
    lateral = task_plans.hand_lateral(scene.config, 1.0 if arm.side == "right" else -1.0)
    start = task_plans.table_start(
        scene, data, hand_pos, virtual_quat, hand_drop=HAND_DROP, lateral=lateral
    )
    return _HandPath(task_plans.table_plan(scene.config, start), HAND_DROP)


def _second_hand(scene: Scene) -> human.HumanArm | None:
    """The person's other hand of a two-handed task (``None`` for one hand).

    Its IK moves the arm alone: the trunk is the leading hand's (see
    :func:`~baxter_imitate.world.human.solve_arm_ik`). Warm-started at the rest pose.
    """
    if len(scene.human_sides) == 1:
        return None
    return grasping.resting_arm(scene.model, scene.human_sides[1], include_waist=False)


def _grab(scene: Scene, data: mujoco.MjData, hand, hand_drop: float):
    """The person's hand takes the source where it is: the weld to its driver goes on.

    Returns the function from a hand pose ``(pos, quat, ...)`` to the source's pose
    that the driver follows from then on: the grasp's rigid carry for an object; for a
    crate, the translation of the two hands' midpoint (which is ``pos`` then); for a
    button's cap, its rest pose pushed down as far as the hand's lowest point
    (``hand_drop`` below the palm) goes below the cap's top, within its travel.
    """
    mujoco.mj_kinematics(scene.model, data)
    body = scene.source_body
    obj_pos, obj_quat = data.xpos[body].copy(), data.xquat[body].copy()
    data.mocap_pos[scene.driver_mocap] = obj_pos
    data.mocap_quat[scene.driver_mocap] = obj_quat
    data.eq_active[scene.source_weld] = 1
    kind = task_info(scene.config.task).source
    if kind == "book":
        base = kinematics.mat_from_quat(
            data.xquat[scene.model.body_parentid[body]]
        )  # the book's frame: x toward the free edge

        def turn(h):
            local = base.T @ (np.asarray(h[0], float) - obj_pos)
            angle = float(np.clip(math.atan2(local[2], local[0]), 0.0, props.BOOK_OPEN_ANGLE))
            cover = base @ kinematics.mat_from_quat(
                kinematics.quat_from_axis_angle([0.0, -1.0, 0.0], angle)
            )
            return obj_pos, kinematics.quat_from_mat(cover)

        return turn
    if kind == "button":
        rest = obj_pos + kinematics.mat_from_quat(obj_quat) @ np.array(
            [0.0, 0.0, -data.qpos[scene.source_qpos_adr]]
        )
        top = float(rest[2]) + props.BUTTON_CAP_HEIGHT

        def press(h):
            depth = float(np.clip(top - (float(h[0][2]) - hand_drop), 0.0, props.BUTTON_TRAVEL))
            return rest - np.array([0.0, 0.0, depth]), obj_quat

        return press
    if kind == "crate":  # pushed by two hands: it follows their midpoint (``hand[0]``)

        def slide(h):
            return obj_pos + (np.asarray(h[0], float) - np.asarray(hand[0], float)), obj_quat

        return slide
    rot = kinematics.mat_from_quat(hand[1])
    rel_pos = rot.T @ (obj_pos - np.asarray(hand[0], float))
    rel_quat = kinematics.quat_mul(kinematics.quat_conj(hand[1]), obj_quat)

    def carry(h):
        pos = np.asarray(h[0], float) + kinematics.mat_from_quat(h[1]) @ rel_pos
        return pos, kinematics.quat_mul(np.asarray(h[1], float), rel_quat)

    return carry


# ------------------------------------------------------------------------ success tracking
# ------------------------------------------------------------------------ the recording
class _Person:
    """Writes the person's pose into the simulation (cached addresses, zero velocities).

    The acting arm (and the trunk) from its IK, the free arm hanging, swung forward with
    the trunk's lean as far as its hand stays clear of the table (the person does not
    lean on the table), and the head turned to look at the held object's hand. In a
    two-handed task the second arm is set from its own IK (:meth:`pose`'s ``second``) and
    nothing hangs.
    """

    def __init__(
        self,
        scene: Scene,
        data: mujoco.MjData,
        arm: human.HumanArm,
        second: human.HumanArm | None = None,
    ):
        model = self.model = scene.model
        self.data = data
        self.arm_qpos = model.jnt_qposadr[[model.joint(n).id for n in arm.joint_names]]
        self.lean_index = arm.joint_names.index(HUMAN_PREFIX + "human_waist")
        self.dofs = human.human_dof_adr(model, HUMAN_PREFIX)
        self.qpos = human.human_qpos_adr(model, HUMAN_PREFIX)
        self.held = data.qpos[self.qpos].copy()
        self.second_qpos = None
        if second is not None:
            self.second_qpos = model.jnt_qposadr[[model.joint(n).id for n in second.joint_names]]
            self.second_site = model.site(HUMAN_PREFIX + human.HAND_SITES[second.side]).id
        free = "l" if arm.side == "right" else "r"
        shoulder = f"human_{free}_shoulder_y"
        self.free_qpos = model.joint(HUMAN_PREFIX + shoulder).qposadr[0]
        self.free_rest = human.REST_POSE[shoulder]
        self.neck_qpos = model.joint(HUMAN_PREFIX + human.NECK_JOINT).qposadr[0]
        self.hand_site = model.site(HUMAN_PREFIX + human.HAND_SITES[arm.side]).id
        self.free_geoms = [
            model.geom(f"{HUMAN_PREFIX}human_{free}_{part}").id
            for part in ("palm", "fingers", "fingertips")
        ]
        self.free_reach = float(np.max(model.geom_rbound[self.free_geoms]))
        self.table_z = workspace.TABLE_TOP_Z + TABLE_CLEARANCE
        cx, _ = workspace.TABLE_CENTER_XY
        self.table_x = cx + workspace.TABLE_HALF_EXTENT_XY[0] + TABLE_CLEARANCE

    def _free_hand_clear(self) -> bool:
        pos = self.data.geom_xpos[self.free_geoms]
        low = pos[:, 2] - self.free_reach > self.table_z
        off = pos[:, 0] - self.free_reach > self.table_x
        return bool(np.all(low | off))

    def pose(self, arm_qpos, second=None) -> tuple[np.ndarray, np.ndarray]:
        """Set the pose for the acting arm's IK solution; return the hand site's pose.

        ``second``: a two-handed task's function that solves the second arm once the
        first (and the trunk) is set, returning its joint values.
        """
        model, data = self.model, self.data
        data.qpos[self.arm_qpos] = arm_qpos
        data.qvel[self.dofs] = 0.0
        if second is not None:
            mujoco.mj_kinematics(model, data)
            data.qpos[self.second_qpos] = second()
            mujoco.mj_kinematics(model, data)
        else:
            lean = max(float(arm_qpos[self.lean_index]), 0.0)
            for swing in FREE_ARM_SWINGS:
                data.qpos[self.free_qpos] = self.free_rest + swing * lean
                mujoco.mj_kinematics(model, data)
                if self._free_hand_clear():
                    break
        hand_pos = data.site_xpos[self.hand_site].copy()
        hand_quat = kinematics.quat_from_mat(data.site_xmat[self.hand_site])
        look = hand_pos if second is None else 0.5 * (hand_pos + data.site_xpos[self.second_site])
        data.qpos[self.neck_qpos] = human.neck_angle_to_look_at(
            model, data, look, prefix=HUMAN_PREFIX
        )
        mujoco.mj_kinematics(model, data)
        self.held = data.qpos[self.qpos].copy()
        return hand_pos, hand_quat

    def hold(self) -> None:
        """Keep the last pose (a pause): its joint values again, zero velocities."""
        self.data.qpos[self.qpos] = self.held
        self.data.qvel[self.dofs] = 0.0


def record_human_demo(
    config: TaskConfig,
    rng: np.random.Generator,
    image_size: int = 128,
    n_frames: int = DEMO_STEPS,
    renderer: Renderer | None = None,
    version: int | None = None,
) -> HumanDemo:
    """Record the person performing the configuration's task (see the module docstring).

    Args:
        config: the episode's world (its ``actor`` is set to ``"human"``).
        rng: the source of every random choice (the pace); same state, same bytes.
        image_size: side of the square frames (pixels).
        n_frames: frames of the returned video (the paper's 200).
        renderer: a :class:`~baxter_imitate.world.rendering.Renderer` of ``image_size`` to reuse
            (its model is switched to this scene's); one is made and closed otherwise.
        version: the environment version whose simulation settings the scene gets
            (:mod:`baxter_imitate.world.dynamics`; default the newest).

    Returns:
        The :class:`HumanDemo`.

    Raises:
        ValueError: for a renderer of another size or fewer than 2 frames.
        RuntimeError: if the person cannot hold the source at its start.

    """
    if n_frames < 2:
        raise ValueError(f"n_frames must be at least 2, got {n_frames}")
    if renderer is not None and (renderer.width, renderer.height) != (image_size, image_size):
        raise ValueError(
            f"the renderer makes {renderer.width}x{renderer.height} images, "
            f"not {image_size}x{image_size}"
        )
    scene = compose_scene(config.with_actor("human"), version)
    model = scene.model
    driver = scene.driver_mocap
    from_table = task_info(config.task).start == "table"
    second, second_path = None, None
    if from_table:
        data, arm = grasping.human_table_start_state(scene)
        offset = None
        path = _table_path(scene, data, arm)
        second = _second_hand(scene)
        if second is not None:
            second_path = _table_path(scene, data, second)
    else:
        data, arm = grasping.human_start_state(scene)
        offset = grasping.grasp_offset(scene.config.source)
        obj_quat = data.mocap_quat[driver].copy()
        grasp_pos = data.mocap_pos[driver] + kinematics.mat_from_quat(obj_quat) @ offset
        path = _choose_path(scene, data, arm, grasp_pos, obj_quat)
    warp = sample_time_warp(rng, task_plans.duration(path.plan))

    steps_per_tick = int(round(1.0 / (CONTROL_HZ * model.opt.timestep)))
    if abs(steps_per_tick * CONTROL_HZ * model.opt.timestep - 1.0) > 1e-9:
        raise ValueError(f"the {model.opt.timestep} s timestep does not divide 1/{CONTROL_HZ} s")
    raw_length = int(math.floor(warp.total_duration * CONTROL_HZ)) + 1
    keep = np.round(np.linspace(0, raw_length - 1, n_frames)).astype(int)
    source_times = warp.source_time(np.arange(raw_length) / CONTROL_HZ)

    person = _Person(scene, data, arm, second)
    stats = {"lean": 0.0, "misses": 0}
    hands = [model.site(HUMAN_PREFIX + human.HAND_SITES[side]).id for side in scene.human_sides]
    judge = SuccessJudge(scene, data, lambda d: not d.eq_active[scene.source_weld], hands)
    own = renderer is None
    if own:
        renderer = Renderer(model, image_size, image_size, quality="fast")
    else:
        renderer.set_model(model)

    turning = {"hand_quat": None}  # rotate: the hand's orientation when it took the object

    def pose_person(time: float) -> tuple[np.ndarray, np.ndarray, str]:
        pos, axis, grip = path.target(time)
        if turning["hand_quat"] is None:
            result = arm.solve_axis(data, pos, axis)
        else:  # the turn about the vertical is a turn of the whole hand, roll included
            turn = kinematics.quat_from_yaw(path.turn(time))
            result = arm.solve(data, pos, kinematics.quat_mul(turn, turning["hand_quat"]))
        stats["misses"] += not result.success
        stats["lean"] = max(stats["lean"], float(result.qpos[person.lean_index]))
        if second is None:
            return (*person.pose(result.qpos), grip)

        def solve_second():
            other = second.solve_axis(
                data, *second_path.target(time)[:2], tol_pos=SECOND_HAND_TOLERANCE,
                tol_rot=SECOND_HAND_TURN, max_iters=SECOND_HAND_ITERS,
            )  # fmt: skip
            stats["misses"] += not other.success
            return other.qpos

        lead_pos, lead_quat = person.pose(result.qpos, solve_second)
        return 0.5 * (lead_pos + data.site_xpos[person.second_site]), lead_quat, grip

    frames = np.empty((n_frames, image_size, image_size, 3), dtype=np.uint8)
    try:
        hand = pose_person(source_times[0])
        held = not from_table
        grab = None  # from the table: the object's pose in the hand, fixed at the grasp
        out = 0
        for tick in range(raw_length):
            judge.update(data)
            while out < n_frames and keep[out] == tick:
                frames[out] = (
                    renderer.render(data, CAMERA)
                    if out == 0 or keep[out - 1] != tick
                    else frames[out - 1]
                )
                out += 1
            if tick == raw_length - 1:
                break
            if source_times[tick + 1] != source_times[tick]:
                nxt = pose_person(source_times[tick + 1])
            else:
                person.hold()
                nxt = hand
            if held and nxt[2] == "open":
                data.eq_active[scene.source_weld] = 0
                held = False
            elif from_table and not held and nxt[2] == "closed":
                grab = _grab(scene, data, hand, path.hand_drop)
                if config.task == "rotate":
                    turning["hand_quat"] = np.asarray(hand[1], float)
                held = True
            if held:  # the driver carries the object along the hand's path, every step
                carried = grab if from_table else (
                    lambda h: grasping.object_pose_in_hand(h[0], h[1], offset))  # fmt: skip
                positions, quats = _between(carried(hand), carried(nxt), steps_per_tick)
            for j in range(steps_per_tick):
                if held:
                    data.mocap_pos[driver] = positions[j]
                    data.mocap_quat[driver] = quats[j]
                mujoco.mj_step(model, data)
            hand = nxt
        outcome = judge.info(data)
        beads = outcome.pop("beads_in_target", 0.0)
    finally:
        if own:
            renderer.close()
    return HumanDemo(
        video=frames,
        raw_length=raw_length,
        time_warp=source_times[keep].astype(np.float64),
        success=outcome,
        beads_in_target=float(beads),
        speed=warp.speed,
        max_lean=float(stats["lean"]),
        ik_misses=int(stats["misses"]),
    )


def seeded_human_demo(
    config: TaskConfig,
    demo_seed: int,
    image_size: int = 128,
    renderer: Renderer | None = None,
    version: int | None = None,
) -> HumanDemo:
    """The human demonstration of an episode identified by its demo seed.

    The environments and the dataset generator both record demos through this one call, so
    a dataset demo's ``config`` and ``demo_seed`` replay its video in the env (of the
    dataset's version) exactly.
    """
    return record_human_demo(
        config.with_actor("human"),
        np.random.default_rng(int(demo_seed)),
        image_size=image_size,
        n_frames=DEMO_STEPS,
        renderer=renderer,
        version=version,
    )
