"""``BaxterImitate/Drop-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class DropEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Drop the object into the box from above, imitating a human's third-person video.",
        """        A small object (a block or a can; toy shapes and a ball in the novel set) and
        an open box stand on the table on one side. The object is to be picked up, carried
        over the box and let go from above its rim, not set down.""",
        """        ``info["reached"]`` latches once the object's centre has been within 5 cm
        (horizontally) of the box's centre while above its rim; ``info["dropped"]`` once
        the object, let go 5 cm or more above the rim, rests inside the box;
        ``info["is_success"] = dropped``; ``info["closest_m"]`` and
        ``info["release_height_m"]`` measure the approach and the height it was let go
        from (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings.""",
    )

    task = "drop"
    version = 1
