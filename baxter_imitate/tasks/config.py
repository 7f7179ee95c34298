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

from baxter_imitate.world import props, workspace
from baxter_imitate.world.human import HumanAppearance, check_person_set, sample_appearance

TASKS = ("pour", "place")
ARMS = ("left", "right")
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
        task: ``"pour"`` (beads from the held cup into the target cup) or ``"place"``
            (the held object into the target box).
        object_set: the object set the props were drawn from (``"train"`` or ``"novel"``).
        arm: the robot arm that holds the source object and acts (``"left"``/``"right"``).
        source: the held object: a :class:`~baxter_imitate.world.props.CupSpec` (pour) or a
            :class:`~baxter_imitate.world.props.PlaceObjectSpec` (place).
        source_xy: where the source object starts on the table (world x, y in metres).
        target: the target cup (pour) or box (place).
        target_xy: the target's centre on the table (world x, y in metres).
        target_yaw: the target's rotation about the vertical (radians).
        beads: the beads that start in the source cup (pour only, else ``None``).
        human: the demonstrator's appearance.
        actor: who performs the task in the composed scene (``"robot"`` or ``"human"``).
        person_set: the person set ``human`` was drawn from (``"train"`` or ``"novel"``,
            :data:`~baxter_imitate.world.human.PERSON_SETS`).

    """

    task: str
    object_set: str
    arm: str
    source: props.CupSpec | props.PlaceObjectSpec
    source_xy: tuple[float, float]
    target: props.CupSpec | props.BoxSpec
    target_xy: tuple[float, float]
    target_yaw: float
    beads: props.BeadSpec | None
    human: HumanAppearance
    actor: str = "robot"
    person_set: str = "train"

    def __post_init__(self) -> None:
        _check_choice("task", self.task, TASKS)
        _check_choice("arm", self.arm, ARMS)
        _check_choice("actor", self.actor, ACTORS)
        check_person_set(self.person_set)
        object.__setattr__(self, "source_xy", _xy("source_xy", self.source_xy))
        object.__setattr__(self, "target_xy", _xy("target_xy", self.target_xy))
        object.__setattr__(self, "target_yaw", float(self.target_yaw))
        if self.task == "pour":
            if not isinstance(self.source, props.CupSpec):
                raise ValueError(f"pour needs a CupSpec source, got {type(self.source).__name__}")
            if not isinstance(self.target, props.CupSpec):
                raise ValueError(f"pour needs a CupSpec target, got {type(self.target).__name__}")
            if self.beads is None:
                raise ValueError("pour needs beads (a BeadSpec), got None")
        else:
            if not isinstance(self.source, props.PlaceObjectSpec):
                raise ValueError(
                    f"place needs a PlaceObjectSpec source, got {type(self.source).__name__}"
                )
            if not isinstance(self.target, props.BoxSpec):
                raise ValueError(f"place needs a BoxSpec target, got {type(self.target).__name__}")
            if self.beads is not None:
                raise ValueError("place takes no beads; set beads=None")

    def with_actor(self, actor: str) -> TaskConfig:
        """The same world with the robot or the human acting."""
        return dataclasses.replace(self, actor=actor)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; :meth:`from_dict` inverts it exactly.

        ``person_set`` is written only when it is not ``"train"``, so a train
        configuration's JSON is, byte for byte, what versions without person sets wrote
        (demo cache keys, datasets and result files made before stay valid), and a JSON
        without the field is a train configuration.
        """
        d = {
            "format": CONFIG_FORMAT,
            "task": self.task,
            "object_set": self.object_set,
            "arm": self.arm,
            "source": self.source.to_dict(),
            "source_xy": list(self.source_xy),
            "target": self.target.to_dict(),
            "target_xy": list(self.target_xy),
            "target_yaw": self.target_yaw,
            "beads": None if self.beads is None else self.beads.to_dict(),
            "human": self.human.to_dict(),
            "actor": self.actor,
        }
        if self.person_set != "train":
            d["person_set"] = self.person_set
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
            source_cls = props.CupSpec if task == "pour" else props.PlaceObjectSpec
            target_cls = props.CupSpec if task == "pour" else props.BoxSpec
            return cls(
                task=task,
                object_set=d["object_set"],
                arm=d["arm"],
                source=source_cls.from_dict(d["source"]),
                source_xy=tuple(d["source_xy"]),
                target=target_cls.from_dict(d["target"]),
                target_xy=tuple(d["target_xy"]),
                target_yaw=d["target_yaw"],
                beads=None if d["beads"] is None else props.BeadSpec.from_dict(d["beads"]),
                human=HumanAppearance.from_dict(d["human"]),
                actor=d.get("actor", "robot"),
                person_set=d.get("person_set", "train"),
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

    The demonstrator's appearance comes from ``person_set``
    (:func:`~baxter_imitate.world.human.sample_appearance`); both person sets make the same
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
