"""``BaxterImitate/Pour-v0``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv


class PourEnv(BaxterImitateEnv):
    """Pour beads from the held cup into the target cup, imitating a human's third-person video.

    Description:
        Baxter stands at a table holding a cup with 12-20 beads in the hand on the objects'
        side; a second cup stands on the table. At every reset a human across the table
        demonstrates the same task with the same objects: the video, recorded from the
        ``third_person`` camera (the robot's head looking at the person), is
        ``info["human_demo"]`` (200 frames, the paper's subsampling), performed at the
        person's own, randomly varied pace (paired with the robot's episode, not aligned
        in time). Objects (shape, size, colour), their places and the person's appearance
        are drawn from the env's seeded generator; ``object_set="novel"`` draws shapes and
        colours that the ``"train"`` set never uses, and ``person_set="novel"`` a person
        whose skin, clothes, hair and stature the ``"train"`` person set never draws.

    Observation Space:
        ``{"pixels": {camera: uint8[H, W, 3]}, "agent_pos": float32[16]}``: the robot's
        first-person ``head`` image (``image_size`` square, 128 by default; top-left
        origin), and the 14 arm joint angles (left_s0..left_w2, right_s0..right_w2, rad)
        followed by the left and right gripper openings in [0, 1] (0 closed).

    Action Space:
        ``float32[16]``: absolute joint-position targets for the 14 arm joints (radians)
        and the left/right gripper commands in [0, 1] (0 closes, 1 opens). Targets outside
        the published joint limits (the space's bounds) are clipped to them; NaN/inf or a
        wrong shape raise ``ValueError``. Control runs at 10 Hz: each step holds the targets
        for 50 physics substeps of 2 ms; 200 steps (``max_episode_steps``) are 20 s.

    Success:
        ``info["reached"]`` latches once the held cup's mouth centre has been within 5 cm
        (horizontally) of the target cup's axis while above its rim; ``info["poured"]``
        latches once the held cup is tilted past 90 degrees from upright while its mouth is
        within those 5 cm; ``info["is_success"] = poured``; ``info["beads_in_target"]`` is
        the fraction of beads resting inside the target cup. Thresholds:
        :mod:`baxter_imitate.tasks.success`. Reward: ``float(is_success)``; no termination.

    Version History:
        * v0: initial release (baxter-imitate 0.1.0, MuJoCo 4.0.x).
    """

    task = "pour"
    version = 0
