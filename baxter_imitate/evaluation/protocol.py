"""The published evaluation protocol: fixed episode seeds per task, object set, split and person.

Two users' numbers are comparable only on the same episodes, and a choice (an epoch, an
option, an ensemble member) is only honest if it was made on other episodes than the ones
reported. Protocol version 0 therefore fixes two disjoint groups of seeds per task and
object set:

* ``test``: 100 seeds, ``numpy.random.SeedSequence([2019, 0, TASK_KEY[task],
  SET_KEY[object_set]])``'s first 100 32-bit words (the only group before the ``val`` split
  existed, unchanged, so published v0 figures stay comparable). Only ever reported.
* ``val``: 50 seeds, the same formula with two more words,
  ``[..., SPLIT_KEY["val"], PERSON_KEY[person_set]]``. Every choice is made here.

A demonstrator outside the sampled appearances (``person_set="novel"``, see
:mod:`baxter_imitate.world.human`) has its own ``test`` and ``val`` groups, keyed the same
way (``[..., SPLIT_KEY[split], PERSON_KEY["novel"]]``), and so have its two factors alone
(``"novel_colours"``, ``"novel_stature"``). A test checks that every group is disjoint
from every other. ``--episodes N`` takes a group's first N. An episode is
``env.reset(seed=s)`` of the task's env built with that object and person set: the seed
fixes the objects, their places, the person's appearance and pace (every draw goes through
the env's seeded generator).

The first seeds of the test groups (a test checks them, so the formula cannot drift):

=====  ==========  ==========================================
task   object set  first seeds
=====  ==========  ==========================================
pour   train       4221558276, 4213985835, 3083410258, ...
pour   novel       1625948742, 241500631, 3839871192, ...
place  train       3599141380, 2243820091, 3186297706, ...
place  novel       1166260805, 279593848, 969891100, ...
=====  ==========  ==========================================

The **task split** of task transfer (:data:`TASK_SPLIT`: train on eight tasks, score on
stack, close_book and push_two_hands unseen) is published here too, so every user holds out
the same tasks; a test checks it covers every registered task once.

``python -m baxter_imitate.evaluation.protocol`` prints more.
"""

from __future__ import annotations

import numpy as np

from baxter_imitate.tasks.registry import TASKS

PROTOCOL_VERSION = 0
TASK_KEY = {task: key for key, task in enumerate(TASKS)}  # pour 0, place 1, pick 2, ...
SET_KEY = {"train": 0, "novel": 1}
SPLIT_KEY = {"test": 0, "val": 1}
PERSON_KEY = {"train": 0, "novel": 1, "novel_colours": 2, "novel_stature": 3}
SPLITS = tuple(SPLIT_KEY)
# episodes per group: the test groups are v0's 100; validation needs fewer to rank choices
SPLIT_EPISODES = {"test": 100, "val": 50}
EPISODES_PER_GROUP = SPLIT_EPISODES["test"]
# task transfer: the tasks a multi-task model trains on, and the ones it is scored on unseen.
# The held-out tasks differ in kind, and each needs what the train tasks only partly show:
# stack a grasp then a placing onto a block, close_book a hinged cover (press's button is
# the train tasks' only articulated object), push_two_hands both arms (every train task
# uses one)
TASK_SPLIT = {
    "train": ("pour", "place", "pick", "push", "pull", "rotate", "drop", "press"),
    "held_out": ("stack", "close_book", "push_two_hands"),
}


def _check(name: str, value: str, allowed: dict) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")


def episode_seeds(
    task: str,
    object_set: str = "novel",
    episodes: int | None = None,
    version: int = 0,
    split: str = "test",
    person_set: str = "train",
) -> list[int]:
    """The protocol's episode seeds of one group (its first ``episodes``; all for ``None``).

    Args:
        task: one of :data:`~baxter_imitate.tasks.registry.TASKS`.
        object_set: ``"train"`` or ``"novel"`` objects.
        episodes: how many of the group's seeds, from its first.
        version: the protocol version (0).
        split: ``"test"`` (reported) or ``"val"`` (where choices are made).
        person_set: the demonstrator's appearance set, one of :data:`PERSON_KEY`.

    Raises:
        ValueError: for an unknown task, object set, split, person set or protocol version,
            or more episodes than the group has.

    """
    if version != PROTOCOL_VERSION:
        raise ValueError(f"no evaluation protocol version {version}; the version is 0")
    _check("task", task, TASK_KEY)
    _check("object_set", object_set, SET_KEY)
    _check("split", split, SPLIT_KEY)
    _check("person_set", person_set, PERSON_KEY)
    size = SPLIT_EPISODES[split]
    n = size if episodes is None else int(episodes)
    if not 1 <= n <= size:
        raise ValueError(
            f"protocol v{version} has {size} {split} episodes per task, object set and person "
            f"set; asked for {n}"
        )
    entropy = [2019, version, TASK_KEY[task], SET_KEY[object_set]]
    if (split, person_set) != ("test", "train"):  # v0's original groups keep their formula
        entropy += [SPLIT_KEY[split], PERSON_KEY[person_set]]
    words = np.random.SeedSequence(entropy).generate_state(size, np.uint32)
    return [int(s) for s in words[:n]]


def split_tasks(group: str) -> tuple[str, ...]:
    """The tasks of one group of :data:`TASK_SPLIT` (``"train"`` or ``"held_out"``).

    Raises:
        ValueError: for another group name.

    """
    _check("task group", group, TASK_SPLIT)
    return TASK_SPLIT[group]


def groups() -> list[dict]:
    """Every group of the protocol: task, object set, split, person set and its size."""
    return [
        {"task": t, "object_set": o, "split": s, "person_set": p, "episodes": SPLIT_EPISODES[s]}
        for t in TASK_KEY
        for o in SET_KEY
        for p in PERSON_KEY
        for s in SPLIT_KEY
    ]


if __name__ == "__main__":  # print the published table
    for name, tasks in TASK_SPLIT.items():
        print(f"{name} tasks:", ", ".join(tasks))
    for group in groups():
        seeds = episode_seeds(group["task"], group["object_set"], 6, split=group["split"],
                              person_set=group["person_set"])  # fmt: skip
        print(group["task"], group["object_set"], group["split"], group["person_set"], seeds)
