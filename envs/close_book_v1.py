"""``BaxterImitate/CloseBook-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class CloseBookEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Close the open book, imitating a human's third-person video.",
        """        A book lies on the table on one side, its spine toward the robot and its front
        cover standing open at 110 degrees, leaning back against its stop. Baxter sweeps
        the cover over with its closed fingers; past upright, it falls shut.""",
        """        ``info["turned"]`` latches once the cover has been past upright;
        ``info["closed"]`` once it rests within 10 degrees of closed;
        ``info["is_success"] = closed``; ``info["angle_deg"]`` is the least the cover has
        been open (degrees); ``info["reach_m"]`` the least distance from the grip site to
        the cover's centre (m).""",
        """        * v1: initial release (baxter-imitate 0.5.0), Pour-v1's simulation settings;
          0.6.0 adds ``info["reach_m"]`` (the simulation is unchanged).""",
    )

    task = "close_book"
    version = 1
