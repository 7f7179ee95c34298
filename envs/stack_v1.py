"""``BaxterImitate/Stack-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class StackEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Stack the object on the target object, imitating a human's third-person video.",
        """        Two objects stand on the table on one side: the one to move (a block or a can;
        toy shapes in the novel set) and a base (a block; a slab or a disc in the novel
        set).""",
        """        ``info["reached"]`` latches once the object's centre has been within 5 cm
        (horizontally) of the base's centre while above its top; ``info["stacked"]`` once
        the released object rests on the base's top face (its underside within 1 cm)
        within 5 cm of its centre, the base standing; ``info["is_success"] = stacked``;
        ``info["closest_m"]`` and ``info["release_offset_m"]`` measure the approach and
        the release in metres.""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings.""",
    )

    task = "stack"
    version = 1
