"""Task plans: timed keyframes of the held object's pose, shared by the robot and the human.

A plan is a list of :class:`Keyframe`: at ``time`` seconds the source object's *grasp
point* (the point between the fingers, or in the human's palm) should be at ``pos`` with
the object's orientation ``quat``, and the hand should hold (``grip="closed"``) or have
released (``"open"``) it. Because both actors hold the object by the same grasp
(:mod:`baxter_imitate.tasks.grasping`), the same plan drives Baxter's grip site through its arm
IK and the person's hand through the human arm IK: they perform the same task, each with
its own kinematics, from its own start pose.

Pour: lift to a carrying height that clears the target cup, move to a point beside the
target (on its outer side: the mouth swings toward the midline, see :func:`pour_tilt_sign`)
from where a tilt about the grasp's approach axis puts the mouth over the target
(:data:`POUR_BACKSET` short of its axis, as the beads leave the lip moving forward), tilt
past :data:`POUR_TILT` while descending, hold while the beads run out, return upright and
lift away. Place: lift, carry over the box centre, lower to just above its rim (the grasp
point at least :data:`PLACE_HAND_CLEARANCE` above it), release, and lift the empty hand away.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from baxter_imitate.tasks.config import TaskConfig
from baxter_imitate.tasks.registry import task_info
from baxter_imitate.world import kinematics, props

POUR_TILT = np.deg2rad(125.0)  # beads leave every cup shape past ~100 degrees
MOUTH_CLEARANCE = 0.015  # m: lowest point of the tilted rim above the target's rim
CARRY_CLEARANCE = 0.06  # m: the carried object's underside above the target's rim
PRE_POUR_RAISE = 0.05  # m: the upright cup waits this much higher before tilting
POUR_BACKSET = 0.02  # m: the tilted mouth stops this far short of the target's axis
PLACE_RELEASE_CLEARANCE = 0.025  # m: the object's underside above the box rim at release
PLACE_HAND_CLEARANCE = 0.055  # m: the grasp point at least this far above the rim at release
RETREAT_LIFT = 0.08  # m: the empty hand lifts this far after releasing
# s: the place plan holds the object at the release pose until this plan time and has let
# go right after it (its "open" segment starts here)
PLACE_RELEASE_TIME = 6.5


@dataclasses.dataclass(frozen=True)
class Keyframe:
    """Where the held object's grasp point should be at a moment of the plan.

    Attributes:
        time: seconds from the start of the plan.
        pos: world position (3,) of the grasp point.
        quat: world orientation (w, x, y, z) of the object.
        grip: ``"closed"`` (holding) or ``"open"`` (released).

    """

    time: float
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    grip: str = "closed"


def _kf(time: float, pos, quat, grip: str = "closed") -> Keyframe:
    return Keyframe(float(time), tuple(float(v) for v in pos), tuple(float(v) for v in quat), grip)


def tilted(quat, angle: float) -> np.ndarray:
    """The orientation ``quat`` turned by ``angle`` about the object's own x (approach) axis."""
    turn = kinematics.quat_from_axis_angle([1.0, 0.0, 0.0], angle)
    return kinematics.quat_mul(np.asarray(quat, float), turn)


def pour_tilt_sign(start_quat, start_pos, target_xy) -> float:
    """The tilt direction (+1 or -1) that swings the mouth toward the table's midline.

    The mouth always swings toward ``y = 0`` (the robot's and the person's midline), the
    side away from the acting arm (which is chosen by the target's side): a right hand pours
    to its left and a left hand to its right, rolling the wrist the natural way. Baxter's
    wrist roll (w2, +-175 deg) has room for the tilt in that direction only from its start
    posture. The held cup waits on the outer side of the target (carried over it if
    needed). ``start_pos`` is unused, kept for the signature.
    """
    rot = kinematics.mat_from_quat(start_quat)
    towards = np.array([0.0, -1.0 if target_xy[1] > 0 else 1.0, 0.0])
    # A positive turn about the object's x axis moves its +z axis toward its -y axis.
    return 1.0 if float(np.dot(-rot[:, 1], towards)) >= 0.0 else -1.0


def pour_plan(config: TaskConfig, start_pos, start_quat, target_pos) -> list[Keyframe]:
    """Keyframes of pouring the held cup into the target cup.

    Args:
        config: the task configuration (source and target cups).
        start_pos: the grasp point's world position at the start.
        start_quat: the source cup's world orientation at the start (upright).
        target_pos: the target cup's frame origin in the world (centre of its underside).

    """
    src, dst = config.source, config.target
    start_pos = np.asarray(start_pos, float)
    grasp = props.cup_grasp_offset(src)
    mouth_from_grasp = np.array([0.0, 0.0, props.cup_rim_height(src)]) - grasp
    target_rim_z = float(target_pos[2]) + props.cup_rim_height(dst)

    sign = pour_tilt_sign(start_quat, start_pos, target_pos[:2])
    pour_quat = tilted(start_quat, sign * POUR_TILT)
    mouth_offset = kinematics.mat_from_quat(pour_quat) @ mouth_from_grasp
    mouth_z = target_rim_z + src.radius * abs(np.sin(POUR_TILT)) + MOUTH_CLEARANCE
    # Beads leave the lip moving forward: stop the mouth short of the axis.
    swing = kinematics.mat_from_quat(pour_quat)[:2, 2]  # the tilted axis, horizontally
    swing = swing / np.linalg.norm(swing)
    mouth_xy = np.asarray(target_pos[:2], float) - POUR_BACKSET * swing
    mouth = np.array([mouth_xy[0], mouth_xy[1], mouth_z])
    pour_pos = mouth - mouth_offset
    carry_z = max(
        target_rim_z + CARRY_CLEARANCE + grasp[2], start_pos[2], pour_pos[2] + PRE_POUR_RAISE
    )

    lifted = np.array([start_pos[0], start_pos[1], carry_z])
    pre_pour = np.array([pour_pos[0], pour_pos[1], carry_z])
    q0 = np.asarray(start_quat, float)
    return [
        _kf(0.0, start_pos, q0),
        _kf(1.5, lifted, q0),
        _kf(4.5, pre_pour, q0),
        _kf(7.0, pour_pos, pour_quat),
        _kf(9.5, pour_pos, pour_quat),  # hold while the beads run out
        _kf(11.5, pre_pour, q0),
        _kf(12.5, pre_pour, q0),
    ]


def place_plan(config: TaskConfig, start_pos, start_quat, target_pos) -> list[Keyframe]:
    """Keyframes of placing the held object into the target box.

    Args:
        config: the task configuration (source object and target box).
        start_pos: the grasp point's world position at the start.
        start_quat: the object's world orientation at the start.
        target_pos: the box's frame origin in the world (centre of its underside).

    """
    obj, box = config.source, config.target
    start_pos = np.asarray(start_pos, float)
    grasp = props.place_object_grasp_offset(obj)
    rim_z = float(target_pos[2]) + box.height
    # Flat objects are released higher: Baxter's gripper base and wrist, behind the grasp
    # point over the box's near wall, reach 4 cm below the grasp axis.
    release_z = rim_z + max(PLACE_RELEASE_CLEARANCE + grasp[2], PLACE_HAND_CLEARANCE)
    carry_z = max(release_z + CARRY_CLEARANCE, start_pos[2])
    q0 = np.asarray(start_quat, float)
    lifted = np.array([start_pos[0], start_pos[1], carry_z])
    over = np.array([target_pos[0], target_pos[1], carry_z])
    release = np.array([target_pos[0], target_pos[1], release_z])
    retreat = release + np.array([0.0, 0.0, RETREAT_LIFT])
    return [
        _kf(0.0, start_pos, q0),
        _kf(1.5, lifted, q0),
        _kf(4.5, over, q0),
        _kf(PLACE_RELEASE_TIME - 0.5, release, q0),
        _kf(PLACE_RELEASE_TIME, release, q0),
        _kf(PLACE_RELEASE_TIME + 0.5, release, q0, grip="open"),
        _kf(PLACE_RELEASE_TIME + 2.0, retreat, q0, grip="open"),
        _kf(PLACE_RELEASE_TIME + 3.0, retreat, q0, grip="open"),
    ]


# The tasks that start with the source on the table (the hand starts away from it).
REACH_TIME = 2.5  # s: from the actor's start pose to above the object
APPROACH_RAISE = 0.10  # m: the hand comes down onto the object from this high above
GRASP_CLOSE_TIME = 0.7  # s: the hand waits at the grasp while the fingers close
PICK_LIFT = 0.15  # m: a picked object is raised this far (the success line is 10 cm)
ROTATE_ANGLE = np.deg2rad(60.0)  # the plan's turn (the success line is 45 degrees)
ROTATE_LIFT = 0.03  # m: the object is lifted this far to turn it
DROP_RELEASE_HEIGHT = 0.08  # m: a dropped object's underside above the rim when let go
STACK_RELEASE_CLEARANCE = 0.005  # m: the stacked object's underside above the target top
MOVE_HOVER = 0.01  # m: a pulled object is carried this far above the table
PUSH_CONTACT_GAP = 0.03  # m: the pushing fingers start this far behind the object
BOOK_PUSH_AT = 0.6  # the cover is pushed at this fraction of its length from the spine
BOOK_PUSH_TO = np.deg2rad(60.0)  # the sweep ends with the cover this far open
PRESS_OVERTRAVEL = 0.004  # m: the press aims this far past the cap's stop
PUSH_HEIGHT = 0.022  # m: the pushing grip site above the object's underside
# m: the same for a crate, pushed by two hands: higher, which the person reaches with less
# of a stoop, at or below the centre of the lowest crate, and low enough that the top
# edge of the highest (8 cm) stays below Baxter's gripper base, 5 cm over the grip site
CRATE_PUSH_HEIGHT = 0.03
PUSH_OVERSHOOT = 0.005  # m: the push ends this much past the mark (the object lags)
# m: Baxter's finger pads reach this far ahead of the grip site along the push
PUSH_FINGER_DEPTH = 0.011
# the two hands of a two-handed push meet the crate's back face this fraction of its width
# either side of its centre
HAND_SPREAD = 0.3


def hand_lateral(config: TaskConfig, y_sign: float) -> float:
    """How far along world y from the source's centre a hand works (m).

    0 for a one-handed task; for a two-handed one, :data:`HAND_SPREAD` of the crate's
    width toward ``y_sign`` (+1: the hand on the +y side, Baxter's left arm or the
    person's right hand).
    """
    if task_info(config.task).hands == 1:
        return 0.0
    return float(np.sign(y_sign)) * HAND_SPREAD * config.source.width


@dataclasses.dataclass(frozen=True)
class TableStart:
    """Where things are at the start of a task that begins with the source on the table.

    Attributes:
        hand_pos: the actor's hand point (Baxter's grip site, the person's palm) at the start.
        hand_quat: the orientation of the object the hand would hold there (through the
            actor's own grasp), so that the plan's first segment moves the hand from it.
        grasp_pos: the object's grasp point (:func:`~baxter_imitate.tasks.grasping.
            table_grasp_offset`) in the world.
        object_quat: the object's world orientation.
        target_pos: the target's frame origin in the world (``None`` without a target).
        target_top: the world height of the target's top face (stack; else ``None``).
        back_extent: how far the object reaches from its centre along the push (push) or
            against the pull (pull), horizontally (m).
        hand_drop: how far the actor's hand reaches below its hand point (Baxter's
            fingertips below the grip site, the edge of the person's hand below the palm),
            so that a press puts that lowest point on the button (m).
        lateral: where along world y this hand works, from the object's centre
            (:func:`hand_lateral`; 0 for one hand).

    """

    hand_pos: np.ndarray
    hand_quat: np.ndarray
    grasp_pos: np.ndarray
    object_quat: np.ndarray
    target_pos: np.ndarray | None
    target_top: float | None
    back_extent: float
    hand_drop: float = 0.0
    lateral: float = 0.0


def support(model: mujoco.MjModel, data: mujoco.MjData, body: int, direction) -> float:
    """How far a body's geoms reach from its frame's origin along a world direction (m).

    Exact for the boxes, cylinders and spheres the props are built of.
    """
    d = np.asarray(direction, float)
    origin = data.xpos[body]
    best = -np.inf
    for g in np.flatnonzero(model.geom_bodyid == body):
        rot = data.geom_xmat[g].reshape(3, 3)
        size = model.geom_size[g]
        local = rot.T @ d
        kind = model.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            reach = float(np.abs(local) @ size)
        elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            side = math.sqrt(max(0.0, 1.0 - local[2] ** 2))
            reach = size[0] * side + size[1] * abs(local[2])
        else:
            reach = float(model.geom_rbound[g])
        best = max(best, float(d @ (data.geom_xpos[g] - origin)) + reach)
    return best


def table_start(
    scene,
    data: mujoco.MjData,
    hand_pos,
    hand_quat,
    hand_drop: float = 0.0,
    lateral: float = 0.0,
) -> TableStart:
    """The :class:`TableStart` of a scene's state, for an actor's hand at ``hand_pos``.

    The grasp point of a button is its cap's top. For a crate, ``back_extent`` is its
    back face's distance behind its centre at the hand's ``lateral`` offset (the crate
    may stand a little turned).
    """
    from baxter_imitate.tasks.grasping import table_grasp_offset

    config, body = scene.config, scene.source_body
    rot = data.xmat[body].reshape(3, 3)
    kind = task_info(config.task).source
    if kind == "button":
        grasp_pos = data.xpos[body] + rot @ np.array([0.0, 0.0, props.BUTTON_CAP_HEIGHT])
    elif kind == "book":  # the hinge, and the book's (not the turned cover's) orientation
        grasp_pos = data.xpos[body].copy()
        rot = data.xmat[scene.model.body_parentid[body]].reshape(3, 3)
    else:
        grasp_pos = data.xpos[body] + rot @ table_grasp_offset(config.source)
    target_pos = target_top = None
    if scene.target_body >= 0:
        target_pos = data.xpos[scene.target_body].copy()
        if config.task == "stack":
            target_top = float(target_pos[2]) + props.place_object_height(config.target)
    push = np.array([-1.0 if config.task == "pull" else 1.0, 0.0, 0.0])
    if kind == "crate":  # the back face (local x = -length/2) where it crosses the hand's y
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        back = config.source.length / 2 / math.cos(yaw) + lateral * math.tan(yaw)
    else:
        back = support(scene.model, data, body, -push)
    return TableStart(
        hand_pos=np.asarray(hand_pos, float),
        hand_quat=np.asarray(hand_quat, float),
        grasp_pos=grasp_pos,
        object_quat=kinematics.quat_from_mat(rot),
        target_pos=target_pos,
        target_top=target_top,
        back_extent=float(back),
        hand_drop=float(hand_drop),
        lateral=float(lateral),
    )


def table_plan(config: TaskConfig, start: TableStart) -> list[Keyframe]:
    """Keyframes of a task that starts with the source on the table.

    Every plan reaches from the actor's start pose to :data:`APPROACH_RAISE` above the
    object in :data:`REACH_TIME`, then: **pick** comes down to the grasp, closes, lifts
    the object by :data:`PICK_LIFT` and holds it there; **stack** picks it, carries it over
    the target, lowers it to :data:`STACK_RELEASE_CLEARANCE` above the target's top,
    releases and lifts away; **rotate** picks it, lifts it :data:`ROTATE_LIFT`, turns it by
    :data:`ROTATE_ANGLE` about the vertical (counter-clockwise for the right arm), sets it
    down and lets go; **drop** picks it, carries it :data:`DROP_RELEASE_HEIGHT`
    above the box's rim over its centre and lets go; **pull** picks it, drags it
    :data:`MOVE_HOVER` above the table until its centre is over the mark, puts it down,
    releases and lifts away; **push** comes down :data:`PUSH_CONTACT_GAP` behind the
    object, :data:`PUSH_HEIGHT` above its underside,
    pushes its back face along x until the centre is over the mark, and lifts away
    (**push_two_hands**: each hand's plan is that push, :attr:`TableStart.lateral` to its
    side of the crate's centre). The
    grip is ``"closed"`` while the hand moves the object. **press** comes down onto the cap
    and pushes it through its travel and :data:`PRESS_OVERTRAVEL` beyond, holds, lifts;
    **close_book** sweeps the open cover over (:func:`_close_book`).
    """
    q0 = np.asarray(start.object_quat, float)
    grasp = np.asarray(start.grasp_pos, float)
    up = np.array([0.0, 0.0, APPROACH_RAISE])
    reach = [_kf(0.0, start.hand_pos, start.hand_quat, "open")]
    if config.task in ("push", "push_two_hands"):
        return reach + _push(config, start, grasp)
    if config.task == "press":
        return reach + _press(start, grasp)
    if config.task == "close_book":
        return reach + _close_book(config, start, grasp)
    t = REACH_TIME
    frames = [
        _kf(t, grasp + up, q0, "open"),
        _kf(t + 1.0, grasp, q0, "open"),
        _kf(t + 1.0 + GRASP_CLOSE_TIME, grasp, q0),
    ]
    t += 1.0 + GRASP_CLOSE_TIME
    lift_to = grasp + np.array([0.0, 0.0, PICK_LIFT])
    if config.task == "pick":
        return reach + frames + [_kf(t + 1.5, lift_to, q0), _kf(t + 3.0, lift_to, q0)]
    if config.task == "stack":
        height = props.place_object_height(config.source)
        release_z = start.target_top + STACK_RELEASE_CLEARANCE + (grasp[2] - _underside(
            config, grasp))  # fmt: skip
        carry_z = max(release_z, grasp[2]) + CARRY_CLEARANCE + 0.5 * height
        target_xy = np.asarray(start.target_pos[:2], float)
        over = np.array([target_xy[0], target_xy[1], carry_z])
        release = np.array([target_xy[0], target_xy[1], release_z])
        path = [
            _kf(t + 1.0, [grasp[0], grasp[1], carry_z], q0),
            _kf(t + 3.0, over, q0),
            _kf(t + 4.0, release, q0),
            _kf(t + 4.5, release, q0),
        ]
        t += 4.5
    elif config.task == "rotate":
        sign = 1.0 if config.arm == "right" else -1.0
        turned = kinematics.quat_mul(kinematics.quat_from_yaw(sign * ROTATE_ANGLE), q0)
        lifted = grasp + np.array([0.0, 0.0, ROTATE_LIFT])
        path = [
            _kf(t + 0.8, lifted, q0),
            _kf(t + 3.3, lifted, turned),
            _kf(t + 4.1, grasp + np.array([0.0, 0.0, 0.002]), turned),
            _kf(t + 4.4, grasp + np.array([0.0, 0.0, 0.002]), turned),
        ]
        t += 4.4
        release, q0 = np.asarray(path[-1].pos), turned
    elif config.task == "drop":
        offset = grasp[2] - _underside(config, grasp)
        rim_z = float(start.target_pos[2]) + config.target.height
        release_z = rim_z + DROP_RELEASE_HEIGHT + offset
        target_xy = np.asarray(start.target_pos[:2], float)
        release = np.array([target_xy[0], target_xy[1], release_z])
        path = [
            _kf(t + 1.2, [grasp[0], grasp[1], release_z], q0),
            _kf(t + 3.2, release, q0),
            _kf(t + 3.7, release, q0),
        ]
        t += 3.7
    else:  # pull
        goal = np.array([start.target_pos[0], start.target_pos[1], grasp[2]])
        hover = np.array([0.0, 0.0, MOVE_HOVER])
        path = [
            _kf(t + 0.7, grasp + hover, q0),
            _kf(t + 3.2, goal + hover, q0),
            _kf(t + 3.9, goal, q0),
            _kf(t + 4.2, goal, q0),
        ]
        t += 4.2
        release = goal
    retreat = release + np.array([0.0, 0.0, RETREAT_LIFT])
    return (
        reach
        + frames
        + path
        + [
            _kf(t + 0.5, release, q0, "open"),
            _kf(t + 2.0, retreat, q0, "open"),
            _kf(t + 2.5, retreat, q0, "open"),
        ]
    )


def _underside(config: TaskConfig, grasp) -> float:
    """World height of the object's underside when its grasp point is at ``grasp``."""
    from baxter_imitate.tasks.grasping import table_grasp_offset

    return float(grasp[2]) - float(table_grasp_offset(config.source)[2])


def _push(config: TaskConfig, start: TableStart, grasp) -> list[Keyframe]:
    """The push after the reach: down behind the object, along x to the mark, up.

    The hand works :attr:`TableStart.lateral` along y from the object's centre.
    """
    direction = np.array([1.0, 0.0, 0.0])  # push: away from the robot
    side = np.array([0.0, start.lateral, 0.0])
    # low on the object, so that the push does not tip it over (friction at the table
    # is as strong as at the fingers)
    height = CRATE_PUSH_HEIGHT if task_info(config.task).source == "crate" else PUSH_HEIGHT
    center = np.array([grasp[0], grasp[1], _underside(config, grasp) + height]) + side
    offset = start.back_extent + PUSH_FINGER_DEPTH
    contact = center - direction * offset
    behind = contact - direction * PUSH_CONTACT_GAP
    goal = np.array([start.target_pos[0], start.target_pos[1], center[2]]) + side
    end = goal - direction * (offset - PUSH_OVERSHOOT)
    up = np.array([0.0, 0.0, APPROACH_RAISE])
    q = kinematics.quat_from_yaw(0.0)  # the pushing face square to the push
    t = REACH_TIME
    return [
        _kf(t, behind + up, q, "open"),
        _kf(t + 1.0, behind, q, "open"),
        _kf(t + 1.5, contact, q, "open"),
        _kf(t + 4.5, end, q),
        _kf(t + 5.0, end, q, "open"),
        _kf(t + 6.0, end + up, q, "open"),
        _kf(t + 6.5, end + up, q, "open"),
    ]


def _press(start: TableStart, top) -> list[Keyframe]:
    """The press after the reach: down onto the cap, through its travel, hold, up."""
    q = np.asarray(start.object_quat, float)
    touch = np.asarray(top, float) + np.array([0.0, 0.0, start.hand_drop])
    pressed = touch - np.array([0.0, 0.0, props.BUTTON_TRAVEL + PRESS_OVERTRAVEL])
    up = touch + np.array([0.0, 0.0, APPROACH_RAISE])
    t = REACH_TIME
    return [
        _kf(t, up, q, "open"),
        _kf(t + 1.0, touch, q, "open"),
        _kf(t + 2.0, pressed, q),
        _kf(t + 2.7, pressed, q),
        _kf(t + 3.5, touch, q, "open"),
        _kf(t + 4.5, up, q, "open"),
        _kf(t + 5.0, up, q, "open"),
    ]


def book_point(start: TableStart, x: float, z: float) -> np.ndarray:
    """A point given in the book's hinge frame (x toward the free edge, z up) in the world."""
    rot = kinematics.mat_from_quat(start.object_quat)
    return np.asarray(start.grasp_pos, float) + rot @ np.array([x, 0.0, z])


def _close_book(config: TaskConfig, start: TableStart, hinge) -> list[Keyframe]:
    """The close after the reach: a straight sweep that tips the open cover over, then up.

    The hand comes down beside the open cover on its outer side, at the height of
    :data:`BOOK_PUSH_AT` of the cover's length from the spine, and moves along the book's x
    at that height until the cover is :data:`BOOK_PUSH_TO` open: past upright, gravity
    closes it. The grip is ``"closed"`` along the sweep.
    """
    q = np.asarray(start.object_quat, float)
    height = BOOK_PUSH_AT * config.source.length * math.sin(props.BOOK_OPEN_ANGLE)
    contact = height / math.tan(props.BOOK_OPEN_ANGLE)  # x of the open cover at that height
    gap = PUSH_CONTACT_GAP + PUSH_FINGER_DEPTH + props.BOOK_COVER_THICKNESS
    behind = book_point(start, contact - gap, height)
    end = book_point(start, height / math.tan(BOOK_PUSH_TO), height)
    up = np.array([0.0, 0.0, APPROACH_RAISE])
    t = REACH_TIME
    return [
        _kf(t, behind + up, q, "open"),
        _kf(t + 1.0, behind, q, "open"),
        _kf(t + 1.5, book_point(start, contact - PUSH_FINGER_DEPTH, height), q, "open"),
        _kf(t + 3.5, end, q),
        _kf(t + 4.0, end + up, q, "open"),
        _kf(t + 5.5, end + up, q, "open"),
    ]


def task_plan(config: TaskConfig, start_pos, start_quat, target_pos) -> list[Keyframe]:
    """The plan of the configuration's task (see :func:`pour_plan`, :func:`place_plan`)."""
    make = pour_plan if config.task == "pour" else place_plan
    return make(config, start_pos, start_quat, target_pos)


def _smooth(s: float) -> float:
    return s * s * (3.0 - 2.0 * s)  # zero velocity at both ends of a segment


def _slerp(q0, q1, s: float) -> np.ndarray:
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = np.arccos(dot)
    return (np.sin((1 - s) * theta) * q0 + np.sin(s * theta) * q1) / np.sin(theta)


def duration(plan: list[Keyframe]) -> float:
    """Length of a plan in seconds."""
    return plan[-1].time


def sample(plan: list[Keyframe], time: float) -> tuple[np.ndarray, np.ndarray, str]:
    """The grasp-point position, object orientation and grip at ``time`` (clamped to the plan).

    Positions move and orientations turn (slerp) along each segment with a smooth-step
    profile, so every keyframe is passed at rest; the grip is the grip of the segment's end.
    """
    if time <= plan[0].time:
        k = plan[0]
        return np.array(k.pos), np.array(k.quat), k.grip
    for a, b in zip(plan[:-1], plan[1:], strict=True):
        if time <= b.time:
            s = _smooth((time - a.time) / (b.time - a.time)) if b.time > a.time else 1.0
            pos = (1 - s) * np.array(a.pos) + s * np.array(b.pos)
            return pos, _slerp(a.quat, b.quat, s), b.grip
    k = plan[-1]
    return np.array(k.pos), np.array(k.quat), k.grip
