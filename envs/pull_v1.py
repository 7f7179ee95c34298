"""``BaxterImitate/Pull-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class PullEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Pull the object toward the robot onto the goal mark, imitating a third-person video.",
        """        An object (a block or a can; toy shapes and a ball in the novel set) rests on the
        far part of the table, and a flat goal mark 12-14 cm nearer the robot. Baxter
        grasps it from above and drags it just above the table.""",
        """        ``info["moved"]`` latches once the object's centre has moved 2 cm;
        ``info["at_goal"]`` once, released and at rest on the table, its centre is
        within 5 cm (horizontally) of the mark's; ``info["is_success"] = at_goal``;
        ``info["closest_m"]`` is the closest its centre has come to the mark's (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings.""",
    )

    task = "pull"
    version = 1
