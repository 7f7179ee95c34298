"""``BaxterImitate/Push-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class PushEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Push the object onto the goal mark, imitating a human's third-person video.",
        """        A block (a slab in the novel set) rests on the table, and a flat goal mark
        12-14 cm beyond it, away from the robot. Baxter pushes with its closed fingers.""",
        """        ``info["moved"]`` latches once the object's centre has moved 2 cm;
        ``info["at_goal"]`` once, released and at rest on the table, its centre is
        within 5 cm (horizontally) of the mark's; ``info["is_success"] = at_goal``;
        ``info["closest_m"]`` is the closest its centre has come to the mark's (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings.""",
    )

    task = "push"
    version = 1
