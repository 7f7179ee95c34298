"""The paper's success criteria (5 cm reach / pour / drop), as pure functions of state.

All thresholds live here, and the README and the env docstrings quote them from here.

Pour (the held cup is the *source*, the cup on the table the *target*):

* ``reached``: latched once the source cup's mouth centre has been within
  :data:`REACH_RADIUS` (5 cm), measured horizontally, of the target cup's axis while above
  the target's rim.
* ``poured``: latched once the source cup has been tilted past :data:`POUR_ANGLE`
  (90 degrees from upright) *at a moment when* its mouth is within 5 cm of the target's axis
  above the rim (the paper: "does the pouring action within 5 cm of the cup").
* ``is_success = poured``.
* ``beads_in_target``: the fraction of beads resting (slower than :data:`BEAD_REST_SPEED`)
  inside the target cup's inner volume: a measure the paper could not take.

Place (the held *source* object, the target *box*):

* ``reached``: latched once the held object's centre has been within 5 cm, horizontally, of
  the box's centre while above the box's rim.
* ``dropped``: latched once the object, released (touching neither finger of the acting
  gripper), has come to rest (slower than :data:`OBJECT_REST_SPEED`) inside the box with
  its centre within :data:`DROP_RADIUS` (5 cm), horizontally, of the box centre.
* ``is_success = dropped``.

Two continuous measures go with the flags, so that a near miss is told from a wild one
(the flags only say which side of 5 cm an episode fell):

* ``closest_m``, both tasks: the least horizontal distance, in metres, from the source's
  point (the cup's mouth; the object's centre) to the target (the target cup's axis; the
  box's centre) at any step the point was above the target's rim; ``None`` if it never was.
  ``reached`` is exactly ``closest_m <= 0.05``.
* ``tilt_offset_m``, pour: that horizontal distance at the first step the cup's tilt
  reached :data:`POUR_ANGLE`, wherever the mouth was; ``None`` if it never tilted that far.
* ``release_offset_m``, place: the object centre's horizontal distance from the box's
  centre at the first step it was out of the hand after having been held; ``None`` if it
  never was.

Pick (the *source* object rests on the table; the arm starts at its neutral pose):

* ``grasped``: latched once the object has been in the hand (touching the acting gripper's
  fingers, or in the person's grip) with its underside off the table.
* ``lifted``: latched once, in the hand, its underside has been :data:`LIFT_HEIGHT` (10 cm)
  above the table top. ``is_success = lifted``. ``lift_m``: the highest the underside
  has been above the table top while in the hand (``None`` until grasped).

Stack (the source onto the *target* object, both on the table):

* ``reached``: latched once the source's centre has been within 5 cm, horizontally, of
  the target's centre while the source's underside was above the target's top.
* ``stacked``: latched once the source, released, has come to rest with its underside
  within :data:`STACK_TOLERANCE` of the target's top face and its centre within 5 cm of
  the target's, horizontally, while the target stands (tilted less than
  :data:`UPRIGHT_TILT`). ``is_success = stacked``. ``closest_m`` and ``release_offset_m``
  as for place, to the target's centre.

Drop (the source from the table into the target *box*, let go from above):

* ``reached``: as for place.
* ``dropped``: latched once the object, let go with its underside at least
  :data:`DROP_HEIGHT` (5 cm) above the box's rim (at the last step in the hand), has
  come to rest inside the box.
  ``is_success = dropped``. ``closest_m`` as for place; ``release_height_m``: its
  underside's height above the rim at the last step it was in the hand.

Press (a push button's cap, on a spring, in a base on the table):

* ``pressed``: latched once the cap has been :data:`PRESS_DEPTH` (8 mm of its 12 mm
  travel) below its rest. ``is_success = pressed``. ``depth_m``: the deepest it has been.

Push and pull (the source over the table onto a goal *mark*):

* ``moved``: latched once the object's centre has moved :data:`MOVED_DISTANCE` from its
  start, horizontally.
* ``at_goal``: latched once the object, released and at rest on the table (its underside
  within :data:`ON_TABLE_TOLERANCE` of the table top), has its centre within 5 cm,
  horizontally, of the mark's centre. ``is_success = at_goal``. ``closest_m``: the least
  horizontal distance from the object's centre to the mark's at any step.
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


# each task's continuous measures, as ``info`` names them: ``<field>_m`` is its flags' field
MEASURES = {
    "pour": ("closest_m", "tilt_offset_m"),
    "place": ("closest_m", "release_offset_m"),
    "pick": ("lift_m",),
    "stack": ("closest_m", "release_offset_m"),
    "push": ("closest_m",),
    "pull": ("closest_m",),
    "press": ("depth_m",),
    "drop": ("closest_m", "release_height_m"),
}


def _measures(flags, task: str) -> dict:
    """A flags object's measures for ``info``, in metres (``None``: never measured)."""
    out = {}
    for name in MEASURES[task]:
        value = getattr(flags, name.removesuffix("_m"))
        out[name] = None if value is None or math.isinf(value) else float(value)
    return out


@dataclasses.dataclass(frozen=True)
class PourFlags:
    """Latched pouring progress, and the continuous measures (see the module docstring)."""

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
    """Latched placing progress, and the continuous measures (see the module docstring)."""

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
    """Latched picking progress, and the lift measure (see the module docstring)."""

    grasped: bool = False
    lifted: bool = False
    lift: float | None = None  # metres: the highest underside above the table, in hand

    @property
    def is_success(self) -> bool:
        """The object was lifted 10 cm off the table in the hand."""
        return self.lifted

    def measures(self) -> dict:
        """``lift_m`` (``None`` until grasped)."""
        return _measures(self, "pick")


@dataclasses.dataclass(frozen=True)
class StackFlags:
    """Latched stacking progress, and the continuous measures (see the module docstring)."""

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
    """Latched push or pull progress, and the closest approach (see the module docstring)."""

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
    """Latched button pressing, and the deepest press (see the module docstring)."""

    pressed: bool = False
    depth: float = 0.0  # metres below the cap's rest

    @property
    def is_success(self) -> bool:
        """The cap went down 8 mm."""
        return self.pressed

    def measures(self) -> dict:
        """``depth_m``."""
        return _measures(self, "press")


@dataclasses.dataclass(frozen=True)
class DropFlags:
    """Latched dropping progress, and the continuous measures (see the module docstring)."""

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
    """Advance the dropping flags by one observed state (arguments as :func:`update_place`,
    plus the object's underside height)."""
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


def update_press(flags: PressFlags, depth: float) -> PressFlags:
    """Advance the pressing flags by the cap's depth below its rest (m)."""
    return PressFlags(
        pressed=bool(flags.pressed or depth >= PRESS_DEPTH), depth=max(flags.depth, float(depth))
    )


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
    return PickFlags(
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
