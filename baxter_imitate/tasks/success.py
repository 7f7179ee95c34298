"""The tasks' success criteria, as pure functions of state: one flags class per task.

All thresholds live here, and the README and the env docstrings quote them from here.
Each task has a frozen flags class whose docstring defines its flags, and an ``update_*``
function that advances it by one observed state (the judge, :mod:`~baxter_imitate.tasks.
judge`, reads the state). Flags *latch*: once true they stay true for the episode.

Pour and place are the paper's criteria, its 5 cm wording kept ("does the pouring action
within 5 cm of the cup"); the tasks added from MIME's list (pick, stack, drop, push,
pull, press, close_book) use the same 5 cm radius wherever a position is judged.

Every task also has continuous measures (:data:`MEASURES`, ``<field>_m`` in metres or
``<field>_deg`` in degrees, ``None`` until measured), so that a near miss is told from a
wild one: the flags only say which side of a threshold an episode fell. ``closest_m`` is
the least horizontal distance from the source's point (a cup's mouth, an object's centre)
to the target's (a cup's axis, a box's or object's centre, a mark) over the episode; for
pour and place only at steps the point was above the target's rim, so that ``reached`` is
exactly ``closest_m <= 0.05``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

REACH_RADIUS = 0.05  # metres, horizontal (the paper's 5 cm)
DROP_RADIUS = 0.05  # metres, horizontal, object centre to box centre
POUR_ANGLE = np.deg2rad(90.0)  # tilt of the held cup's axis from upright
BEAD_REST_SPEED = 0.1  # m/s: slower beads count as resting
OBJECT_REST_SPEED = 0.02  # m/s: a dropped object slower than this has come to rest
LIFT_HEIGHT = 0.10  # m: a picked object's underside above the table top
STACK_TOLERANCE = 0.01  # m: a stacked object's underside to the target's top face
UPRIGHT_TILT = np.deg2rad(15.0)  # a target tilted more than this has been knocked over
MOVED_DISTANCE = 0.02  # m: an object this far from its start has been moved
ON_TABLE_TOLERANCE = 0.01  # m: an object's underside this near the table top rests on it
GOAL_RADIUS = 0.05  # m, horizontal: the object's centre to the goal mark's centre
DROP_HEIGHT = 0.05  # m: a dropped object's underside above the box's rim when let go
TURN_ANGLE = np.deg2rad(45.0)  # a rotated object is turned this far about the vertical
CLOSED_ANGLE = np.deg2rad(10.0)  # a book's cover this near its pages is closed
COVER_REST_SPEED = 0.5  # rad/s: a slower cover has come to rest
PRESS_DEPTH = 0.008  # m: a button's cap pushed this far down (of 12 mm) has been pressed


def horizontal_distance(a, b) -> float:
    """Distance between two points projected on the table plane (metres)."""
    d = np.asarray(a, float)[:2] - np.asarray(b, float)[:2]
    return float(np.hypot(d[0], d[1]))


def tilt_angle(axis) -> float:
    """Angle (radians) between an object's axis (a world vector) and the world's up."""
    axis = np.asarray(axis, float)
    return float(np.arccos(np.clip(axis[2] / np.linalg.norm(axis), -1.0, 1.0)))


def mouth_over_target(mouth_pos, target_axis_xy, target_rim_z: float) -> bool:
    """Whether a cup mouth is within 5 cm (horizontally) of the target axis, above its rim."""
    return (
        horizontal_distance(mouth_pos, target_axis_xy) <= REACH_RADIUS
        and float(mouth_pos[2]) > target_rim_z
    )


def object_over_box(object_pos, box_center_xy, box_rim_z: float) -> bool:
    """Whether an object's centre is within 5 cm (horizontally) of the box centre, above it."""
    return (
        horizontal_distance(object_pos, box_center_xy) <= REACH_RADIUS
        and float(object_pos[2]) > box_rim_z
    )


# each task's continuous measures, as ``info`` names them: ``<field>_m`` is its flags' field.
# ``reach_m`` (the tasks whose other measures stay put until the object is touched) is
# the least distance from the acting hand to the object (:func:`update_reach`).
MEASURES = {
    "pour": ("closest_m", "tilt_offset_m"),
    "place": ("closest_m", "release_offset_m"),
    "pick": ("reach_m", "lift_m"),
    "stack": ("closest_m", "release_offset_m"),
    "push": ("closest_m",),
    "pull": ("closest_m",),
    "press": ("reach_m", "depth_m"),
    "drop": ("closest_m", "release_height_m"),
    "close_book": ("reach_m", "angle_deg"),
    "rotate": ("reach_m", "turn_deg"),
    "push_two_hands": ("closest_m",),
}


def _measures(flags, task: str) -> dict:
    """A flags object's measures for ``info`` (``None``: never measured).

    ``<field>_<unit>`` is the flags' ``field``, in metres (``_m``) or degrees (``_deg``).
    """
    out = {}
    for name in MEASURES[task]:
        value = getattr(flags, name.rsplit("_", 1)[0])
        out[name] = None if value is None or math.isinf(value) else float(value)
    return out


@dataclasses.dataclass(frozen=True)
class PourFlags:
    """Latched pouring progress, and the continuous measures.

    The held cup is the *source*, the cup on the table the *target*.

    * ``reached``: the source's mouth centre has been within :data:`REACH_RADIUS` (5 cm),
      horizontally, of the target's axis while above the target's rim.
    * ``poured``: the source has been tilted past :data:`POUR_ANGLE` (90 degrees from
      upright) at a moment when its mouth was within 5 cm of the target's axis above the
      rim. ``is_success = poured``.
    * ``beads_in_target`` (from the judge): the fraction of beads resting (slower than
      :data:`BEAD_REST_SPEED`) inside the target cup: a measure the paper could not take.
    * ``tilt_offset_m``: the mouth's horizontal distance from the target's axis at the
      first step the tilt reached :data:`POUR_ANGLE`, wherever the mouth was.
    """

    reached: bool = False
    poured: bool = False
    closest: float = math.inf  # metres; inf until the mouth is above the target's rim
    tilt_offset: float | None = None  # metres, at the first step tilted past POUR_ANGLE

    @property
    def is_success(self) -> bool:
        """The paper's pouring success: the pour happened over the target."""
        return self.poured

    def measures(self) -> dict:
        """``closest_m`` and ``tilt_offset_m`` (``None`` where not yet measured)."""
        return _measures(self, "pour")


@dataclasses.dataclass(frozen=True)
class PlaceFlags:
    """Latched placing progress, and the continuous measures.

    * ``reached``: the held object's centre has been within 5 cm, horizontally, of the
      box's centre while above the box's rim.
    * ``dropped``: the object, released (touching neither finger of the acting gripper),
      has come to rest (slower than :data:`OBJECT_REST_SPEED`) inside the box with its
      centre within :data:`DROP_RADIUS` (5 cm), horizontally, of the box's centre.
      ``is_success = dropped``.
    * ``release_offset_m``: the object centre's horizontal distance from the box's centre
      at the first step it was out of the hand after having been held.
    """

    reached: bool = False
    dropped: bool = False
    closest: float = math.inf  # metres; inf until the object is above the box's rim
    held: bool = False  # the object has been in the hand
    release_offset: float | None = None  # metres, at the first step out of the hand after

    @property
    def is_success(self) -> bool:
        """The paper's placing success: the object was dropped into the box near its centre."""
        return self.dropped

    def measures(self) -> dict:
        """``closest_m`` and ``release_offset_m`` (``None`` where not yet measured)."""
        return _measures(self, "place")


@dataclasses.dataclass(frozen=True)
class PickFlags:
    """Latched picking progress, and the lift measure.

    The object rests on the table; the arm starts at its neutral pose.

    * ``grasped``: the object has been in the hand (touching the acting gripper's fingers,
      or in the person's grip) with its underside off the table.
    * ``lifted``: in the hand, its underside has been :data:`LIFT_HEIGHT` (10 cm) above the
      table top. ``is_success = lifted``.
    * ``lift_m``: the highest its underside has been above the table top in the hand.
    * ``reach_m``: the least distance from the acting hand to the object (:func:`update_reach`).
    """

    grasped: bool = False
    lifted: bool = False
    lift: float | None = None  # metres: the highest underside above the table, in hand
    reach: float = math.inf  # metres: the least distance from the hand to the object

    @property
    def is_success(self) -> bool:
        """The object was lifted 10 cm off the table in the hand."""
        return self.lifted

    def measures(self) -> dict:
        """``reach_m`` and ``lift_m`` (``None`` until grasped)."""
        return _measures(self, "pick")


@dataclasses.dataclass(frozen=True)
class StackFlags:
    """Latched stacking progress, and the continuous measures.

    The source onto the *target* object, both on the table.

    * ``reached``: the source's centre has been within 5 cm, horizontally, of the target's
      centre while the source's underside was above the target's top.
    * ``stacked``: the source, released, has come to rest with its underside within
      :data:`STACK_TOLERANCE` of the target's top face and its centre within 5 cm of the
      target's, horizontally, while the target stands (tilted less than
      :data:`UPRIGHT_TILT`). ``is_success = stacked``.
    * ``release_offset_m``: as for place, to the target's centre.
    """

    reached: bool = False
    stacked: bool = False
    closest: float = math.inf
    held: bool = False
    release_offset: float | None = None

    @property
    def is_success(self) -> bool:
        """The object was left at rest on top of the standing target."""
        return self.stacked

    def measures(self) -> dict:
        """``closest_m`` and ``release_offset_m`` (``None`` where not yet measured)."""
        return _measures(self, "stack")


@dataclasses.dataclass(frozen=True)
class MoveFlags:
    """Latched push or pull progress, and the closest approach.

    The source over the table onto a goal *mark* (push, and push_two_hands with both
    hands: away from the robot; pull: toward).

    * ``moved``: the object's centre has moved :data:`MOVED_DISTANCE` from its start.
    * ``at_goal``: the object, released and at rest on the table (its underside within
      :data:`ON_TABLE_TOLERANCE` of the table top), has its centre within
      :data:`GOAL_RADIUS` (5 cm), horizontally, of the mark's. ``is_success = at_goal``.
    """

    task: str = "push"
    moved: bool = False
    at_goal: bool = False
    closest: float = math.inf

    @property
    def is_success(self) -> bool:
        """The object rests on the table within 5 cm of the mark."""
        return self.at_goal

    def measures(self) -> dict:
        """``closest_m``."""
        return _measures(self, self.task)


def update_pour(
    flags: PourFlags, mouth_pos, source_axis, target_axis_xy, target_rim_z: float
) -> PourFlags:
    """Advance the pouring flags by one observed state.

    Args:
        flags: the flags so far.
        mouth_pos: world position of the held cup's mouth centre.
        source_axis: world direction of the held cup's axis (bottom to mouth).
        target_axis_xy: (x, y) of the target cup's (vertical) axis.
        target_rim_z: world height of the target cup's rim.

    """
    near = mouth_over_target(mouth_pos, target_axis_xy, target_rim_z)
    tilted = tilt_angle(source_axis) >= POUR_ANGLE
    distance = horizontal_distance(mouth_pos, target_axis_xy)
    above = float(mouth_pos[2]) > target_rim_z
    first_tilt = distance if tilted and flags.tilt_offset is None else flags.tilt_offset
    return PourFlags(
        reached=bool(flags.reached or near),
        poured=bool(flags.poured or (near and tilted)),
        closest=min(flags.closest, distance) if above else flags.closest,
        tilt_offset=first_tilt,
    )


def update_place(
    flags: PlaceFlags,
    object_pos,
    object_speed: float,
    released: bool,
    inside_box: bool,
    box_center_xy,
    box_rim_z: float,
) -> PlaceFlags:
    """Advance the placing flags by one observed state.

    Args:
        flags: the flags so far.
        object_pos: world position of the held object's centre.
        object_speed: its linear speed (m/s).
        released: whether it touches neither finger of the acting gripper.
        inside_box: whether its centre lies in the box's inner volume.
        box_center_xy: (x, y) of the box's centre.
        box_rim_z: world height of the box's rim.

    """
    over = object_over_box(object_pos, box_center_xy, box_rim_z)
    distance = horizontal_distance(object_pos, box_center_xy)
    resting_in_box = (
        released and inside_box and object_speed < OBJECT_REST_SPEED and distance <= DROP_RADIUS
    )
    let_go = released and flags.held and flags.release_offset is None
    return PlaceFlags(
        reached=bool(flags.reached or over),
        dropped=bool(flags.dropped or resting_in_box),
        closest=min(flags.closest, distance) if float(object_pos[2]) > box_rim_z else flags.closest,
        held=bool(flags.held or not released),
        release_offset=distance if let_go else flags.release_offset,
    )


@dataclasses.dataclass(frozen=True)
class PressFlags:
    """Latched button pressing, and the deepest press.

    * ``pressed``: the cap has been :data:`PRESS_DEPTH` (8 mm of its 12 mm travel) below
      its rest. ``is_success = pressed``.
    * ``depth_m``: the deepest it has been.
    * ``reach_m``: the least distance from the acting hand to the cap's top.
    """

    pressed: bool = False
    depth: float = 0.0  # metres below the cap's rest
    reach: float = math.inf  # metres: the least distance from the hand to the cap's top

    @property
    def is_success(self) -> bool:
        """The cap went down 8 mm."""
        return self.pressed

    def measures(self) -> dict:
        """``reach_m`` and ``depth_m``."""
        return _measures(self, "press")


@dataclasses.dataclass(frozen=True)
class DropFlags:
    """Latched dropping progress, and the continuous measures.

    The source from the table into the target *box*, let go from above.

    * ``reached``: as for place.
    * ``dropped``: the object, let go with its underside at least :data:`DROP_HEIGHT` (5 cm)
      above the box's rim (at the last step it was in the hand), has come to rest inside
      the box. ``is_success = dropped``.
    * ``release_height_m``: its underside's height above the rim at that last step.
    """

    reached: bool = False
    dropped: bool = False
    closest: float = math.inf
    held: bool = False
    release_height: float | None = None  # m: underside above the rim when let go
    last_held_height: float | None = None  # m: underside above the rim, last step in hand

    @property
    def is_success(self) -> bool:
        """The object was let go from 5 cm above the rim and rests in the box."""
        return self.dropped

    def measures(self) -> dict:
        """``closest_m`` and ``release_height_m``."""
        return _measures(self, "drop")


def update_drop(
    flags: DropFlags,
    object_pos,
    underside_z: float,
    object_speed: float,
    released: bool,
    inside_box: bool,
    box_center_xy,
    box_rim_z: float,
) -> DropFlags:
    """Advance the dropping flags by one observed state.

    The arguments are :func:`update_place`'s, plus the height of the object's underside.
    """
    distance = horizontal_distance(object_pos, box_center_xy)
    height = float(underside_z) - box_rim_z
    let_go = released and flags.held and flags.release_height is None
    # the last step in the hand: by the end of the step the fingers open, an object
    # falls 5 cm, so its height when first seen released is not where it was let go
    release_height = flags.last_held_height if let_go else flags.release_height
    high = release_height is not None and release_height >= DROP_HEIGHT
    at_rest = released and inside_box and object_speed < OBJECT_REST_SPEED
    return DropFlags(
        reached=bool(flags.reached or object_over_box(object_pos, box_center_xy, box_rim_z)),
        dropped=bool(flags.dropped or (high and at_rest)),
        closest=min(flags.closest, distance) if float(object_pos[2]) > box_rim_z else flags.closest,
        held=bool(flags.held or not released),
        release_height=release_height,
        last_held_height=flags.last_held_height if released else height,
    )


@dataclasses.dataclass(frozen=True)
class CloseBookFlags:
    """Latched book closing, and the least opening.

    A book on the table, its front cover standing open at 110 degrees.

    * ``turned``: the cover has been past upright (under 90 degrees open).
    * ``closed``: the cover has come to rest (slower than :data:`COVER_REST_SPEED`)
      within :data:`CLOSED_ANGLE` (10 degrees) of closed. ``is_success = closed``.
    * ``angle_deg``: the least the cover has been open, in degrees.
    * ``reach_m``: the least distance from the acting hand to the cover's centre.
    """

    turned: bool = False
    closed: bool = False
    angle: float | None = None  # degrees: the least the cover has been open
    reach: float = math.inf  # metres: the least distance from the hand to the cover's centre

    @property
    def is_success(self) -> bool:
        """The cover rests closed."""
        return self.closed

    def measures(self) -> dict:
        """``reach_m`` and ``angle_deg``."""
        return _measures(self, "close_book")


def update_close_book(flags: CloseBookFlags, angle: float, speed: float) -> CloseBookFlags:
    """Advance the book-closing flags by the cover's opening and angular speed (rad, rad/s)."""
    degrees = float(np.rad2deg(angle))
    return dataclasses.replace(
        flags,
        turned=bool(flags.turned or angle < np.pi / 2),
        closed=bool(flags.closed or (angle <= CLOSED_ANGLE and abs(speed) < COVER_REST_SPEED)),
        angle=degrees if flags.angle is None else min(flags.angle, degrees),
    )


@dataclasses.dataclass(frozen=True)
class RotateFlags:
    """Latched rotating progress, and the largest turn.

    The object rests on the table; it is to be picked up, turned about the vertical and
    set down where it stood.

    * ``grasped``: as for pick.
    * ``turned``: the object, released and at rest on the table (its underside within
      :data:`ON_TABLE_TOLERANCE` of the table top), upright (tilted less than
      :data:`UPRIGHT_TILT`) and its centre within :data:`GOAL_RADIUS` (5 cm) of where it
      started, has been turned :data:`TURN_ANGLE` (45 degrees) or more about the vertical
      from its start. ``is_success = turned``.
    * ``turn_deg``: the largest turn about the vertical it has had, in degrees.
    * ``reach_m``: the least distance from the acting hand to the object (:func:`update_reach`).
    """

    grasped: bool = False
    turned: bool = False
    turn: float = 0.0  # degrees
    reach: float = math.inf  # metres: the least distance from the hand to the object

    @property
    def is_success(self) -> bool:
        """The object was set down turned by 45 degrees or more."""
        return self.turned

    def measures(self) -> dict:
        """``reach_m`` and ``turn_deg``."""
        return _measures(self, "rotate")


def yaw_change(start_rot, rot) -> float:
    """The turn about the vertical (radians, signed) from orientation ``start_rot`` to ``rot``."""
    rel = np.asarray(start_rot, float).T @ np.asarray(rot, float)
    return float(np.arctan2(rel[1, 0], rel[0, 0]))


def update_rotate(
    flags: RotateFlags,
    turn: float,
    tilt: float,
    shift: float,
    underside_z: float,
    object_speed: float,
    released: bool,
    table_z: float,
) -> RotateFlags:
    """Advance the rotating flags by one observed state.

    Args:
        flags: the flags so far.
        turn: the object's turn about the vertical from its start (radians, signed).
        tilt: its tilt from upright (radians).
        shift: its centre's horizontal distance from where it started (m).
        underside_z: world height of its underside.
        object_speed: its linear speed (m/s).
        released: whether it is out of the acting hand.
        table_z: world height of the table top.

    """
    height = float(underside_z) - table_z
    down = (
        released
        and object_speed < OBJECT_REST_SPEED
        and abs(height) <= ON_TABLE_TOLERANCE
        and tilt < UPRIGHT_TILT
        and shift <= GOAL_RADIUS
    )
    return dataclasses.replace(
        flags,
        grasped=bool(flags.grasped or (not released and height > ON_TABLE_TOLERANCE)),
        turned=bool(flags.turned or (down and abs(turn) >= TURN_ANGLE)),
        turn=max(flags.turn, float(np.rad2deg(abs(turn)))),
    )


def update_press(flags: PressFlags, depth: float) -> PressFlags:
    """Advance the pressing flags by the cap's depth below its rest (m)."""
    return dataclasses.replace(
        flags,
        pressed=bool(flags.pressed or depth >= PRESS_DEPTH),
        depth=max(flags.depth, float(depth)),
    )


def update_reach(flags, distance: float):
    """The flags with ``reach`` lowered to ``distance`` (m) if that is nearer.

    The tasks' own update functions keep ``reach`` as it is; the judge calls this after.

    ``distance`` is the acting hand's point (Baxter's grip site between the finger pads,
    the person's palm; the nearer of two hands) to the object's point: a place object's
    centre, a button cap's top, a book cover's centre. It tells a hand that stopped 2 cm
    short of the object from one that never went near it.
    """
    return dataclasses.replace(flags, reach=min(flags.reach, float(distance)))


def update_pick(flags: PickFlags, underside_z: float, held: bool, table_z: float) -> PickFlags:
    """Advance the picking flags by one observed state.

    Args:
        flags: the flags so far.
        underside_z: world height of the object's underside.
        held: whether it is in the acting hand.
        table_z: world height of the table top.

    """
    height = float(underside_z) - table_z
    grasped = held and height > ON_TABLE_TOLERANCE
    lift = flags.lift
    if held and (flags.grasped or grasped):
        lift = height if lift is None else max(lift, height)
    return dataclasses.replace(
        flags,
        grasped=bool(flags.grasped or grasped),
        lifted=bool(flags.lifted or (held and height >= LIFT_HEIGHT)),
        lift=lift,
    )


def update_stack(
    flags: StackFlags,
    object_pos,
    underside_z: float,
    object_speed: float,
    released: bool,
    target_top,
    target_tilt: float,
) -> StackFlags:
    """Advance the stacking flags by one observed state.

    Args:
        flags: the flags so far.
        object_pos: world position of the source's centre.
        underside_z: world height of its underside.
        object_speed: its linear speed (m/s).
        released: whether it is out of the acting hand.
        target_top: world position of the centre of the target's top face.
        target_tilt: the target's tilt from upright (radians).

    """
    distance = horizontal_distance(object_pos, target_top)
    above = float(underside_z) > float(target_top[2])
    on_top = (
        released
        and object_speed < OBJECT_REST_SPEED
        and abs(float(underside_z) - float(target_top[2])) <= STACK_TOLERANCE
        and distance <= REACH_RADIUS
        and target_tilt < UPRIGHT_TILT
    )
    let_go = released and flags.held and flags.release_offset is None
    return StackFlags(
        reached=bool(flags.reached or (above and distance <= REACH_RADIUS)),
        stacked=bool(flags.stacked or on_top),
        closest=min(flags.closest, distance) if above else flags.closest,
        held=bool(flags.held or not released),
        release_offset=distance if let_go else flags.release_offset,
    )


def update_move(
    flags: MoveFlags,
    object_pos,
    start_pos,
    underside_z: float,
    object_speed: float,
    released: bool,
    goal_xy,
    table_z: float,
) -> MoveFlags:
    """Advance the push or pull flags by one observed state.

    Args:
        flags: the flags so far.
        object_pos: world position of the object's centre.
        start_pos: its centre at the start of the episode.
        underside_z: world height of its underside.
        object_speed: its linear speed (m/s).
        released: whether it is out of the acting hand.
        goal_xy: (x, y) of the goal mark's centre.
        table_z: world height of the table top.

    """
    distance = horizontal_distance(object_pos, goal_xy)
    resting = (
        released
        and object_speed < OBJECT_REST_SPEED
        and abs(float(underside_z) - table_z) <= ON_TABLE_TOLERANCE
    )
    return MoveFlags(
        task=flags.task,
        moved=bool(flags.moved or horizontal_distance(object_pos, start_pos) >= MOVED_DISTANCE),
        at_goal=bool(flags.at_goal or (resting and distance <= GOAL_RADIUS)),
        closest=min(flags.closest, distance),
    )


def bead_fraction_inside(bead_positions, bead_speeds, inside_fn) -> float:
    """Fraction of beads resting (slower than BEAD_REST_SPEED) where ``inside_fn`` holds."""
    positions = np.atleast_2d(bead_positions)
    if len(positions) == 0:
        return 0.0
    count = sum(
        1
        for p, v in zip(positions, np.asarray(bead_speeds), strict=True)
        if v < BEAD_REST_SPEED and inside_fn(p)
    )
    return count / len(positions)
