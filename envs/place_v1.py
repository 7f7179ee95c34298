"""``BaxterImitate/Place-v1``."""

from __future__ import annotations

from baxter_imitate.envs.base import BaxterImitateEnv


class PlaceEnvV1(BaxterImitateEnv):
    """Place the held object into the open box, imitating a human's third-person video.

    Description:
        Baxter stands at a table holding a small object (a block or a can; toy shapes and a
        ball in the novel set) in the hand on the objects' side; an open box stands on the
        table. At every reset a human across the table demonstrates the same task with the
        same objects: the video, recorded from the ``third_person`` camera (the robot's head
        looking at the person), is ``info["human_demo"]`` (200 frames, the paper's
        subsampling), performed at the person's own, randomly varied pace (paired with the
        robot's episode, not aligned in time). Objects, their places and the person's
        appearance are drawn from the env's seeded generator; ``object_set="novel"`` draws
        shapes and colours that the ``"train"`` set never uses, and ``person_set="novel"``
        a person whose skin, clothes, hair and stature the ``"train"`` person set never draws.

    Observation Space:
        ``{"pixels": {camera: uint8[H, W, 3]}, "agent_pos": float32[16]}``: the robot's
        first-person ``head`` image (``image_size`` square, 128 by default; top-left
        origin), and the 14 arm joint angles (left_s0..left_w2, right_s0..right_w2, rad)
        followed by the left and right gripper openings in [0, 1] (0 closed).

    Action Space:
        ``float32[16]``: absolute joint-position targets for the 14 arm joints (radians)
        and the left/right gripper commands in [0, 1] (0 closes, 1 opens). Targets outside
        the published joint limits (the space's bounds) are clipped to them; NaN/inf or a
        wrong shape raise ``ValueError``. Control runs at 10 Hz: each step holds the action
        for 0.1 s of physics (20 substeps of 5 ms). Baxter's published joint speed limits
        (1.5 rad/s for s0-e1, 4 rad/s for w0-w2) are enforced: over each step, each servo's
        set-point moves in a straight line toward the action's target at no more than
        0.93 of the limit, and the servo is led by the set-point's velocity so the joint
        follows it closely. A target within reach of one step arrives at its end; a far
        one is approached at the published speed over several steps, as Baxter's joint
        position mode does. 200 steps (``max_episode_steps``) are 20 s.

    Success:
        ``info["reached"]`` latches once the held object's centre has been within 5 cm
        (horizontally) of the box centre while above the box's rim; ``info["dropped"]``
        latches once the released object (touching neither finger) has come to rest inside
        the box with its centre within 5 cm (horizontally) of the box centre;
        ``info["is_success"] = dropped``; ``info["closest_m"]`` and
        ``info["release_offset_m"]`` measure, in metres, how near the object came to the
        box centre and how far from it it was let go (``None`` until measured). Thresholds:
        :mod:`baxter_imitate.tasks.success`. Reward: ``float(is_success)``; no termination.

    Version History:
        * v1: Baxter's joint speed limits enforced (above); the acting arm starts with
          its wrist on the neutral pose's branch (w1 >= 0) in every episode; cheaper
          physics (a 5 ms step, constraint islands and midphase off: 2.9x the
          physics steps/s) (baxter-imitate 0.2.0).
        * v0: initial release (baxter-imitate 0.1.0, MuJoCo 4.0.x).
    """

    task = "place"
    version = 1
