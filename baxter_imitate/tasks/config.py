"""Task configurations: the small, frozen, JSON-exact description of one episode's world.

A :class:`TaskConfig` says which task, which objects (shape, size, colour) stand where,
which robot arm acts, how the human demonstrator looks, and whether the robot or the human
performs the task in the composed scene. :func:`sample_task_config` draws one from an object
set and a person set through a caller's generator;
:func:`baxter_imitate.world.scene.compose_scene` turns one into a MuJoCo model. Saving a
configuration and loading it back gives an equal object, so benchmark episode lists can be
fixed as JSON files.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np

from baxter_imitate.tasks.registry import TASKS, task_info
from baxter_imitate.world import props, workspace
from baxter_imitate.world.human import HumanAppearance, check_person_set, sample_appearance

ARMS = ("left", "right", "both")  # "both": the two-handed tasks
ACTORS = ("robot", "human")
CONFIG_FORMAT = 1


def _check_choice(field: str, value: str, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{field} must be one of {choices}, got {value!r}")


def _xy(field: str, value) -> tuple[float, float]:
    xy = tuple(float(v) for v in value)
    if len(xy) != 2 or not all(math.isfinite(v) for v in xy):
        raise ValueError(f"{field} must be two finite numbers (x, y) in metres, got {value!r}")
    return xy


@dataclasses.dataclass(frozen=True)
class TaskConfig:
    """One episode's world.

    Attributes:
        task: one of :data:`~baxter_imitate.tasks.registry.TASKS`, e.g. ``"pour"`` (beads
            from the held cup into the target cup) or ``"place"`` (the held object into the
            target box).
        object_set: the object set the props were drawn from (``"train"`` or ``"novel"``).
        arm: the robot arm that holds the source object and acts (``"left"``/``"right"``),
            or ``"both"`` for a two-handed task (``hands=2`` in the task registry).
        source: the object the hand moves, of the task's source kind: a
            :class:`~baxter_imitate.world.props.CupSpec` (pour) or a
            :class:`~baxter_imitate.world.props.PlaceObjectSpec` (the others).
        source_xy: where the source object starts on the table (world x, y in metres).
        target: the target of the task's target kind (a cup, a box, an object to stack
            on, a goal mark), or ``None`` for a task without one (pick).
        target_xy: the target's centre on the table (world x, y in metres); ``None``
            without a target.
        target_yaw: the target's rotation about the vertical (radians).
        beads: the beads that start in the source cup (pour only, else ``None``).
        human: the demonstrator's appearance.
        actor: who performs the task in the composed scene (``"robot"`` or ``"human"``).
        person_set: the person set ``human`` was drawn from (``"train"``, ``"novel"`` or
            one of its factors, :data:`~baxter_imitate.world.human.PERSON_SETS`).
        source_yaw: the source's rotation about the vertical where it rests on the table
            (radians; tasks that start with it on the table, 0 for those that start holding
            it upright).

    """

    task: str
    object_set: str
    arm: str
    source: props.CupSpec | props.PlaceObjectSpec
    source_xy: tuple[float, float]
    target: props.CupSpec | props.BoxSpec | props.PlaceObjectSpec | props.MarkerSpec | None
    target_xy: tuple[float, float] | None
    target_yaw: float
    beads: props.BeadSpec | None
    human: HumanAppearance
    actor: str = "robot"
    person_set: str = "train"
    source_yaw: float = 0.0

    def __post_init__(self) -> None:
        _check_choice("task", self.task, TASKS)
        _check_choice("arm", self.arm, ARMS)
        _check_choice("actor", self.actor, ACTORS)
        check_person_set(self.person_set)
        info = task_info(self.task)
        if (self.arm == "both") != (info.hands == 2):
            want = '"both"' if info.hands == 2 else '"left" or "right"'
            raise ValueError(
                f"{self.task} is done with {info.hands} hand(s): arm must be {want}, "
                f"got {self.arm!r}"
            )
        object.__setattr__(self, "source_xy", _xy("source_xy", self.source_xy))
        object.__setattr__(self, "target_yaw", float(self.target_yaw))
        object.__setattr__(self, "source_yaw", float(self.source_yaw))
        if info.start == "held" and self.source_yaw != 0.0:
            raise ValueError(f"{self.task} starts with the source held upright; source_yaw is 0")
        _check_kind(self.task, "source", self.source, info.source)
        _check_kind(self.task, "target", self.target, info.target)
        if info.target is None:
            if self.target_xy is not None:
                raise ValueError(f"{self.task} has no target; set target_xy=None")
        else:
            object.__setattr__(self, "target_xy", _xy("target_xy", self.target_xy))
        if info.beads and self.beads is None:
            raise ValueError(f"{self.task} needs beads (a BeadSpec), got None")
        if not info.beads and self.beads is not None:
            raise ValueError(f"{self.task} takes no beads; set beads=None")

    def with_actor(self, actor: str) -> TaskConfig:
        """The same world with the robot or the human acting."""
        return dataclasses.replace(self, actor=actor)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; :meth:`from_dict` inverts it exactly.

        ``person_set`` is written only when it is not ``"train"``, and ``source_yaw`` only
        for the tasks that start with the source on the table, so a pour or place train
        configuration's JSON is, byte for byte, what versions without them wrote (demo
        cache keys, datasets and result files made before stay valid).
        """
        d = {
            "format": CONFIG_FORMAT,
            "task": self.task,
            "object_set": self.object_set,
            "arm": self.arm,
            "source": self.source.to_dict(),
            "source_xy": list(self.source_xy),
            "target": None if self.target is None else self.target.to_dict(),
            "target_xy": None if self.target_xy is None else list(self.target_xy),
            "target_yaw": self.target_yaw,
            "beads": None if self.beads is None else self.beads.to_dict(),
            "human": self.human.to_dict(),
            "actor": self.actor,
        }
        if self.person_set != "train":
            d["person_set"] = self.person_set
        if task_info(self.task).start == "table":
            d["source_yaw"] = self.source_yaw
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TaskConfig:
        """Rebuild a configuration saved with :meth:`to_dict`.

        Raises:
            ValueError: on a missing field or a format this version cannot read.

        """
        if not isinstance(d, dict):
            raise ValueError(f"a task configuration is a JSON object, got {type(d).__name__}")
        fmt = d.get("format")
        if fmt != CONFIG_FORMAT:
            raise ValueError(
                f"task configuration format {fmt!r} is not supported (this version reads "
                f"format {CONFIG_FORMAT}); regenerate it with this version of baxter-imitate"
            )
        try:
            task = d["task"]
            _check_choice("task", task, TASKS)
            info = task_info(task)
            target_cls = SPEC_CLASSES.get(info.target)
            return cls(
                task=task,
                object_set=d["object_set"],
                arm=d["arm"],
                source=SPEC_CLASSES[info.source].from_dict(d["source"]),
                source_xy=tuple(d["source_xy"]),
                target=None if d["target"] is None else target_cls.from_dict(d["target"]),
                target_xy=None if d["target_xy"] is None else tuple(d["target_xy"]),
                target_yaw=d["target_yaw"],
                beads=None if d["beads"] is None else props.BeadSpec.from_dict(d["beads"]),
                human=HumanAppearance.from_dict(d["human"]),
                actor=d.get("actor", "robot"),
                person_set=d.get("person_set", "train"),
                source_yaw=d.get("source_yaw", 0.0),
            )
        except KeyError as err:
            raise ValueError(f"task configuration is missing the field {err.args[0]!r}") from err

    def to_json(self) -> str:
        """Serialise to a JSON string (floats written exactly)."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> TaskConfig:
        """Parse a string written by :meth:`to_json`."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise ValueError(f"task configuration is not valid JSON: {err}") from err
        return cls.from_dict(data)


# the spec class of each prop kind of :mod:`baxter_imitate.tasks.registry`
SPEC_CLASSES = {
    "cup": props.CupSpec,
    "box": props.BoxSpec,
    "place_object": props.PlaceObjectSpec,
    "marker": props.MarkerSpec,
    "button": props.ButtonSpec,
    "book": props.BookSpec,
    "crate": props.CrateSpec,
}


def _check_kind(task: str, role: str, spec, kind: str | None) -> None:
    if kind is None:
        if spec is not None:
            raise ValueError(f"{task} has no {role}; set {role}=None")
        return
    want = SPEC_CLASSES[kind]
    if not isinstance(spec, want):
        raise ValueError(f"{task} needs a {want.__name__} {role}, got {type(spec).__name__}")


def _distance_to_segment(point, a, b) -> float:
    point, a, b = (np.asarray(v, float) for v in (point, a, b))
    ab = b - a
    s = np.clip(np.dot(point - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(point - (a + s * ab)))


def sample_task_config(
    task: str,
    rng: np.random.Generator,
    object_set: str = "train",
    max_tries: int = 1000,
    person_set: str = "train",
) -> TaskConfig:
    """Draw a task configuration: props from ``object_set``, poses within the workspace.

    Pour and place (the tasks that start held) are drawn as below; the tasks that start
    with the source on the table by :func:`_sample_table_config`.

    The demonstrator's appearance comes from ``person_set``
    (:func:`~baxter_imitate.world.human.sample_appearance`); every person set makes the same
    draws, so for one generator state the props and poses do not depend on it.

    The target's centre is placed first anywhere in
    :data:`~baxter_imitate.world.workspace.OBJECT_REGION`; the acting arm is the one on the
    target's side; the source's centre starts in that arm's half of the region, with its
    footprint clear of the target's by :data:`~baxter_imitate.world.workspace.OBJECT_CLEARANCE`,
    and the target clear of the acting arm's reach from its shoulder to the source
    (:data:`~baxter_imitate.world.workspace.ARM_PATH_CLEARANCE`).
    All draws come from ``rng``.

    Raises:
        ValueError: for an unknown task, object set or person set.
        RuntimeError: if no non-overlapping placement is found in ``max_tries`` draws.

    """
    _check_choice("task", task, TASKS)
    check_person_set(person_set)  # before any draw
    objects = props.load_object_set(object_set)
    if task_info(task).start == "table":
        return _sample_table_config(task, rng, objects, max_tries, person_set)
    if task == "pour":
        source = objects.sample_cup(rng)
        target = objects.sample_cup(rng)
        beads = objects.sample_beads(rng)
    else:
        source = objects.sample_place_object(rng)
        target = objects.sample_box(rng)
        beads = None
    human = sample_appearance(rng, person_set)
    r_source, r_target = props.footprint_radius(source), props.footprint_radius(target)
    for _ in range(max_tries):
        target_xy = workspace.OBJECT_REGION.sample(rng)
        arm = "left" if target_xy[1] > 0 else "right"
        target_yaw = (
            float(rng.uniform(-np.pi, np.pi)) if task == "pour" else float(rng.uniform(-0.5, 0.5))
        )
        region = workspace.ARM_REGIONS[arm]
        source_xy = region.sample(rng)
        gap = np.linalg.norm(source_xy - target_xy) - r_source - r_target
        arm_gap = _distance_to_segment(target_xy, workspace.SHOULDER_XY[arm], source_xy)
        if gap >= workspace.OBJECT_CLEARANCE and arm_gap >= r_target + workspace.ARM_PATH_CLEARANCE:
            return TaskConfig(
                task=task,
                object_set=object_set,
                arm=arm,
                source=source,
                source_xy=tuple(float(v) for v in source_xy),
                target=target,
                target_xy=tuple(float(v) for v in target_xy),
                target_yaw=target_yaw,
                beads=beads,
                human=human,
                person_set=person_set,
            )
    raise RuntimeError(
        f"could not place a {task} scene without overlaps in {max_tries} draws; "
        "the workspace regions are too small for the object sizes"
    )


TABLE_YAW = 0.5  # rad: objects on the table stand at most this far from square to the robot
SIDE_BAND = 0.02  # m: objects' centres keep out of |y| < this, so the acting arm is clear
# push and pull move the object along x (away from / toward the robot) by this much (m)
MOVE_DISTANCE = (0.12, 0.14)
MOVE_SOURCE_X = {"push": (0.58, 0.66), "pull": (0.72, 0.80), "push_two_hands": (0.58, 0.62)}
# push_two_hands: the crate's centre within this of the midline (m), and its yaw within
# CRATE_YAW (rad), so that both hands meet its back face
CRATE_CENTER_Y = 0.04
CRATE_YAW = 0.1
# where objects stand in the tasks that start with them on the table: the near part of
# OBJECT_REGION, which Baxter reaches with a gripper pointing down
TABLE_REGION = workspace.Region(x_min=0.58, x_max=0.80, y_min=-0.34, y_max=0.34)


def _sample_table_config(
    task: str, rng: np.random.Generator, objects: props.ObjectSet, max_tries: int, person_set: str
) -> TaskConfig:
    """Draw a configuration of a task that starts with the source on the table.

    The draws, in order: the source object (of the task's shapes,
    :meth:`~baxter_imitate.world.props.ObjectSet.shapes_for`; a button, a book, a
    crate), the target (an object to stack on, a box, a goal mark), the person, then
    placements until one fits. The source's centre lies in :data:`TABLE_REGION`, outside
    the :data:`SIDE_BAND` about the midline,
    and the acting arm is the one on its side. Stack and drop: the target (an object, a
    box) on the same side, its footprint clear of the source's by
    :data:`~baxter_imitate.world.workspace.OBJECT_CLEARANCE`. Push and pull: the source in
    the near (push) or far (pull) band of :data:`MOVE_SOURCE_X`, the mark
    :data:`MOVE_DISTANCE` further from (push) or nearer to (pull) the robot, straight
    along x. Yaws are uniform within :data:`TABLE_YAW`. Push with two hands: a crate
    whose centre is within :data:`CRATE_CENTER_Y` of the midline, its yaw within
    :data:`CRATE_YAW`, pushed like push (``arm="both"``).
    """
    info = task_info(task)
    if info.source == "button":
        source = objects.sample_button(rng)
    elif info.source == "book":
        source = objects.sample_book(rng)
    elif info.source == "crate":
        source = objects.sample_crate(rng)
    else:
        source = objects.sample_place_object(rng, objects.shapes_for(task, "source"))
    target = None
    if info.target == "place_object":
        target = objects.sample_place_object(rng, objects.shapes_for(task, "target"))
    elif info.target == "box":
        target = objects.sample_box(rng)
    elif info.target == "marker":
        target = objects.sample_marker(rng)
    human = sample_appearance(rng, person_set)
    region = TABLE_REGION
    two_hands = info.hands == 2
    max_yaw = CRATE_YAW if two_hands else TABLE_YAW
    for _ in range(max_tries):
        source_yaw = float(rng.uniform(-max_yaw, max_yaw))
        target_yaw = float(rng.uniform(-TABLE_YAW, TABLE_YAW)) if target is not None else 0.0
        if task in MOVE_SOURCE_X:
            x = rng.uniform(*MOVE_SOURCE_X[task])
            if two_hands:
                y = rng.uniform(-CRATE_CENTER_Y, CRATE_CENTER_Y)
            else:
                y = rng.uniform(region.y_min, region.y_max)
            shift = float(rng.uniform(*MOVE_DISTANCE)) * (-1.0 if task == "pull" else 1.0)
            source_xy, target_xy = np.array([x, y]), np.array([x + shift, y])
        else:
            source_xy = region.sample(rng)
            target_xy = None
        if two_hands:
            arm = "both"
        elif abs(source_xy[1]) < SIDE_BAND:
            continue
        else:
            arm = "left" if source_xy[1] > 0 else "right"
        if info.target in ("place_object", "box"):
            target_xy = region.sample(rng)
            if (target_xy[1] > 0) != (arm == "left") or abs(target_xy[1]) < SIDE_BAND:
                continue
            gap = (
                np.linalg.norm(source_xy - target_xy)
                - props.footprint_radius(source)
                - props.footprint_radius(target)
            )
            if gap < workspace.OBJECT_CLEARANCE:
                continue
        if target_xy is not None and not region.contains(target_xy):
            continue
        return TaskConfig(
            task=task,
            object_set=objects.name,
            arm=arm,
            source=source,
            source_xy=tuple(float(v) for v in source_xy),
            target=target,
            target_xy=None if target_xy is None else tuple(float(v) for v in target_xy),
            target_yaw=target_yaw,
            beads=None,
            human=human,
            person_set=person_set,
            source_yaw=source_yaw,
        )
    raise RuntimeError(
        f"could not place a {task} scene in {max_tries} draws; "
        "the workspace regions are too small for the object sizes"
    )
