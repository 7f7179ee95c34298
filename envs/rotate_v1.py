"""``BaxterImitate/Rotate-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class RotateEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Turn the object about the vertical where it stands, imitating a third-person video.",
        """        A block (an L-shaped toy or a slab in the novel set) rests on the table on one
        side. It is to be picked up, turned (the demonstrations turn it 60 degrees) and set
        down where it stood.""",
        """        ``info["grasped"]`` latches once the object is in the gripper off the table;
        ``info["turned"]`` once, released and at rest on the table, upright and
        within 5 cm of where it started, it has been turned 45 degrees or more about the
        vertical; ``info["is_success"] = turned``; ``info["turn_deg"]`` is the largest
        turn it has had (degrees); ``info["reach_m"]`` the least distance from the grip
        site to the object's centre (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings;
          0.6.0 adds ``info["reach_m"]`` (the simulation is unchanged).""",
    )

    task = "rotate"
    version = 1
