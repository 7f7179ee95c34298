"""The tasks, as data: what each one's props are, how it starts and which flag is success.

Every layer that must know a task (the configuration sampler, the scene builder, the start
states, the plans, the success judge, the envs, the protocol and the CLI) looks its facts
up here, so a task is added by one entry and the functions its kind needs, not by a new
``if task == ...`` in every module. The entries follow MIME's task names (the paper's
dataset); :data:`TASKS` is their order, which is also the protocol's task keys.

Two ways to start (:attr:`TaskInfo.start`):

* ``"held"``: the acting hand holds the source just above its place (pour, place), as in
  the paper's pouring and placing demos, which begin with the object in hand.
* ``"table"``: the source rests on the table and the arm starts at Baxter's neutral pose
  with the gripper open (pick, stack, push, pull, rotate, drop, press, close_book,
  push_two_hands): the robot must reach for it.

Most tasks are done with one hand, the arm on the source's side; a task with
``hands=2`` (push_two_hands) is done with both (its configurations' ``arm`` is
``"both"``).
"""

from __future__ import annotations

import dataclasses

SOURCE_KINDS = ("cup", "place_object", "button", "book", "crate")
TARGET_KINDS = ("cup", "box", "place_object", "marker", None)
STARTS = ("held", "table")


@dataclasses.dataclass(frozen=True)
class TaskInfo:
    """The facts of one task.

    Attributes:
        name: the task's name (``env`` ids use :attr:`env_name`).
        env_name: the Gymnasium id's task part, ``BaxterImitate/<env_name>-v1``.
        source: the prop the acting hand moves: ``"cup"``, ``"place_object"``,
            ``"button"`` (its cap), ``"book"`` (its front cover) or ``"crate"`` (a box
            too wide for one hand).
        target: the prop or mark it is moved to (``None``: none, e.g. pick).
        beads: whether the source cup holds beads.
        start: ``"held"`` or ``"table"`` (see the module docstring).
        success_flag: the ``info`` flag that is ``is_success``.
        flags: the latched ``info`` flags, ``is_success`` excluded.
        measures: the continuous ``info`` measures, in metres (``None`` until measured).
        summary: one line for tables: what success means.
        fist: Baxter keeps its gripper closed throughout and moves the object with the
            closed fingers (push), rather than grasping it.
        hands: how many of Baxter's arms (and the person's hands) do the task: 1 (the
            arm on the source's side) or 2 (both, side by side).

    """

    name: str
    env_name: str
    source: str
    target: str | None
    beads: bool
    start: str
    success_flag: str
    flags: tuple[str, ...]
    measures: tuple[str, ...]
    summary: str
    fist: bool = False
    hands: int = 1

    def __post_init__(self) -> None:
        if self.hands not in (1, 2):
            raise ValueError(f"{self.name}: hands must be 1 or 2, got {self.hands}")
        if self.source not in SOURCE_KINDS:
            raise ValueError(f"{self.name}: source must be one of {SOURCE_KINDS}")
        if self.target not in TARGET_KINDS:
            raise ValueError(f"{self.name}: target must be one of {TARGET_KINDS}")
        if self.start not in STARTS:
            raise ValueError(f"{self.name}: start must be one of {STARTS}")
        if self.success_flag not in self.flags:
            raise ValueError(f"{self.name}: the success flag must be one of its flags")


_INFOS = (
    TaskInfo(
        "pour", "Pour", "cup", "cup", True, "held", "poured", ("reached", "poured"),
        ("closest_m", "tilt_offset_m"),
        "the held cup tilted past 90 deg with its mouth within 5 cm of the target cup's axis",
    ),
    TaskInfo(
        "place", "Place", "place_object", "box", False, "held", "dropped", ("reached", "dropped"),
        ("closest_m", "release_offset_m"),
        "the object released and at rest in the box, within 5 cm of its centre",
    ),
    TaskInfo(
        "pick", "Pick", "place_object", None, False, "table", "lifted", ("grasped", "lifted"),
        ("reach_m", "lift_m"),
        "the object held off the table, its underside 10 cm above the table top",
    ),
    TaskInfo(
        "stack", "Stack", "place_object", "place_object", False, "table", "stacked",
        ("reached", "stacked"), ("closest_m", "release_offset_m"),
        "the object released and at rest on top of the target object, which stands upright",
    ),
    TaskInfo(
        "push", "Push", "place_object", "marker", False, "table", "at_goal",
        ("moved", "at_goal"), ("closest_m",),
        "the object pushed over the table until its centre rests within 5 cm of the mark",
        fist=True,
    ),
    TaskInfo(
        "pull", "Pull", "place_object", "marker", False, "table", "at_goal",
        ("moved", "at_goal"), ("closest_m",),
        "the object dragged toward the robot, released at rest within 5 cm of the mark",
    ),
    TaskInfo(
        "rotate", "Rotate", "place_object", None, False, "table", "turned", ("grasped", "turned"),
        ("reach_m", "turn_deg"),
        "the object turned 45 deg or more about the vertical, set down where it stood",
    ),
    TaskInfo(
        "drop", "Drop", "place_object", "box", False, "table", "dropped", ("reached", "dropped"),
        ("closest_m", "release_height_m"),
        "the object let go 5 cm or more above the box's rim, at rest inside the box",
    ),
    TaskInfo(
        "press", "Press", "button", None, False, "table", "pressed", ("pressed",),
        ("reach_m", "depth_m"),
        "the button's cap pressed 8 mm down (of its 12 mm travel)",
        fist=True,
    ),
    TaskInfo(
        "close_book", "CloseBook", "book", None, False, "table", "closed", ("turned", "closed"),
        ("reach_m", "angle_deg"),
        "the book's open cover turned over and at rest within 10 deg of closed",
        fist=True,
    ),
    TaskInfo(
        "push_two_hands", "PushTwoHands", "crate", "marker", False, "table", "at_goal",
        ("moved", "at_goal"), ("closest_m",),
        "a crate too wide for one hand pushed with both until its centre rests within "
        "5 cm of the mark",
        fist=True, hands=2,
    ),
)  # fmt: skip

TASK_INFO = {info.name: info for info in _INFOS}
TASKS = tuple(TASK_INFO)


def task_info(task: str) -> TaskInfo:
    """The facts of ``task``.

    Raises:
        ValueError: for an unknown task, listing the known ones.

    """
    try:
        return TASK_INFO[task]
    except KeyError:
        raise ValueError(f"task must be one of {TASKS}, got {task!r}") from None


def acting_arms(task: str, arm: str) -> tuple[str, ...]:
    """The robot arms that do ``task`` in a configuration whose ``arm`` is ``arm``.

    One arm for a one-handed task; both, left first, for a two-handed one (``arm`` is
    ``"both"``).
    """
    return ("left", "right") if task_info(task).hands == 2 else (arm,)


def latest_env_id(task: str) -> str:
    """The Gymnasium id of the newest version of ``task``'s environment."""
    return f"BaxterImitate/{task_info(task).env_name}-v{LATEST_ENV_VERSION}"


LATEST_ENV_VERSION = 1  # every task's newest env version (Pour and Place also have v0)
