"""The published evaluation protocol: fixed episode seeds per task and object set.

Two users' numbers are comparable only on the same episodes. Protocol version 0 fixes 100
seeds per task and object set, drawn once by a formula written here (so the list is the
same on every machine, and a later version can add or replace episodes without changing
v0's): ``numpy.random.SeedSequence([2019, 0, TASK_KEY[task], SET_KEY[object_set]])``'s
first 100 32-bit words. ``--episodes N`` takes the first N. An episode is
``env.reset(seed=s)`` of the task's env: the seed fixes the objects, their places, the
person's appearance and pace (every draw goes through the env's seeded generator).

The first seeds of each group (a test checks them, so the formula cannot drift):

=====  ==========  ==========================================
task   object set  first seeds
=====  ==========  ==========================================
pour   train       4221558276, 4213985835, 3083410258, ...
pour   novel       1625948742, 241500631, 3839871192, ...
place  train       3599141380, 2243820091, 3186297706, ...
place  novel       1166260805, 279593848, 969891100, ...
=====  ==========  ==========================================

``python -m baxter_imitate.evaluation.protocol`` prints more.
"""

from __future__ import annotations

import numpy as np

PROTOCOL_VERSION = 0
EPISODES_PER_GROUP = 100
TASK_KEY = {"pour": 0, "place": 1}
SET_KEY = {"train": 0, "novel": 1}


def episode_seeds(
    task: str, object_set: str = "novel", episodes: int | None = None, version: int = 0
) -> list[int]:
    """The protocol's episode seeds of a task and object set (the first ``episodes``).

    Raises:
        ValueError: for an unknown task, object set or protocol version, or more episodes
            than the protocol has.

    """
    if version != PROTOCOL_VERSION:
        raise ValueError(f"no evaluation protocol version {version}; the version is 0")
    if task not in TASK_KEY:
        raise ValueError(f"task must be one of {sorted(TASK_KEY)}, got {task!r}")
    if object_set not in SET_KEY:
        raise ValueError(f"object_set must be one of {sorted(SET_KEY)}, got {object_set!r}")
    n = EPISODES_PER_GROUP if episodes is None else int(episodes)
    if not 1 <= n <= EPISODES_PER_GROUP:
        raise ValueError(
            f"protocol v{version} has {EPISODES_PER_GROUP} episodes per task and object set; "
            f"asked for {n}"
        )
    words = np.random.SeedSequence([2019, version, TASK_KEY[task], SET_KEY[object_set]])
    return [int(s) for s in words.generate_state(EPISODES_PER_GROUP, np.uint32)[:n]]


if __name__ == "__main__":  # print the published table
    for task in TASK_KEY:
        for object_set in SET_KEY:
            print(task, object_set, episode_seeds(task, object_set)[:8])
