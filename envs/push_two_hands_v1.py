"""``BaxterImitate/PushTwoHands-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv, table_task_doc


class PushTwoHandsEnvV1(BaxterImitateEnv):  # noqa: D101 (the docstring is built below)
    __doc__ = table_task_doc(
        "Push a wide crate onto the goal mark with both hands, imitating a human's video.",
        """        A crate 36-44 cm wide (a closed carton; an open tote in the novel set), too
        wide for one hand to push straight, rests on the table across the midline, and a
        flat goal mark 12-14 cm beyond it, away from the robot. Baxter pushes its back
        face with both arms' closed fingers, side by side; the person does the same with
        both hands. The task's configurations have ``arm="both"``.""",
        """        ``info["moved"]`` latches once the crate's centre has moved 2 cm;
        ``info["at_goal"]`` once, released and at rest on the table, its centre is
        within 5 cm (horizontally) of the mark's; ``info["is_success"] = at_goal``;
        ``info["closest_m"]`` is the closest its centre has come to the mark's (m).""",
        """        * v1: initial release (baxter-imitate 0.6.0), Pour-v1's simulation settings.""",
    )

    task = "push_two_hands"
    version = 1
