"""``BaxterImitate/Press-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class PressEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Press the push button, imitating a human's third-person video.",
        """        A push button stands on the table on one side: a cap (round; square in the
        novel set) on a spring, 12 mm of travel, in a square base. Baxter presses it with
        its closed fingers.""",
        """        ``info["pressed"]`` latches once the cap has been 8 mm below its rest;
        ``info["is_success"] = pressed``; ``info["depth_m"]`` is the deepest the cap has
        been (m); ``info["reach_m"]`` the least distance from the grip site (between the
        finger pads, 2 cm above the fingertips) to the cap's top (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings;
          0.6.0 adds ``info["reach_m"]`` (the simulation is unchanged).""",
    )

    task = "press"
    version = 1
