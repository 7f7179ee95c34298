"""``BaxterImitate/Pick-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class PickEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Pick the object up from the table, imitating a human's third-person video.",
        """        A small object (a block or a can; toy shapes and a ball in the novel set)
        rests on the table on one side; Baxter uses the arm on that side.""",
        """        ``info["grasped"]`` latches once the object is in the acting gripper with its
        underside off the table; ``info["lifted"]`` once, in the gripper, its underside has
        been 10 cm above the table top; ``info["is_success"] = lifted``;
        ``info["lift_m"]`` is the highest the underside has been above the table in the
        hand (``None`` until grasped); ``info["reach_m"]`` the least distance from the
        grip site to the object's centre (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings;
          0.6.0 adds ``info["reach_m"]`` (the simulation is unchanged).""",
    )

    task = "pick"
    version = 1
