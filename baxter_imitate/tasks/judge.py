"""Read a scene's state into the success predicates: one judge for the robot and the human.

:class:`SuccessJudge` extracts what :mod:`baxter_imitate.tasks.success` needs (the source cup's
mouth and axis, the held object's centre and speed, the target's axis and rim, the beads)
from a MuJoCo state after every control step and keeps the latched flags. Whether the
source has been *released* depends on who holds it (Baxter's fingers, or the weld that
carries it for the person), so the caller passes that test in.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from baxter_imitate.tasks import success
from baxter_imitate.world import props
from baxter_imitate.world.scene import SOURCE, Scene


class SuccessJudge:
    """Latched success flags of one episode of a scene.

    Args:
        scene: the composed scene.
        data: its start state (the target's pose is read once from it: targets are fixed).
        released: ``released(data)`` tells whether the source is out of the acting hand.

    """

    def __init__(
        self, scene: Scene, data: mujoco.MjData, released: Callable[[mujoco.MjData], bool]
    ) -> None:
        config = scene.config
        self.scene = scene
        self.task = config.task
        self.released = released
        self.target_pos = data.xpos[scene.target_body].copy()
        self.target_quat = data.xquat[scene.target_body].copy()
        if self.task == "pour":
            site = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_SITE, f"{SOURCE}_mouth")
            self._mouth_site = site
            self.rim_z = self.target_pos[2] + props.cup_rim_height(config.target)
        else:
            self.rim_z = self.target_pos[2] + config.target.height
        self.reset()

    def reset(self) -> None:
        """Clear the flags (a new episode)."""
        self.flags = success.PourFlags() if self.task == "pour" else success.PlaceFlags()

    def update(self, data: mujoco.MjData) -> None:
        """Advance the flags by the state in ``data``."""
        scene, config = self.scene, self.scene.config
        rot = data.xmat[scene.source_body].reshape(3, 3)
        if self.task == "pour":
            self.flags = success.update_pour(
                self.flags,
                data.site_xpos[self._mouth_site],
                rot[:, 2],
                self.target_pos[:2],
                self.rim_z,
            )
            return
        dof = scene.model.body_dofadr[scene.source_body]
        center = data.xpos[scene.source_body] + rot @ props.place_object_grasp_offset(config.source)
        self.flags = success.update_place(
            self.flags,
            center,
            float(np.linalg.norm(data.qvel[dof : dof + 3])),
            self.released(data),
            props.point_inside_box(center, self.target_pos, self.target_quat, config.target),
            self.target_pos[:2],
            self.rim_z,
        )

    def beads_in_target(self, data: mujoco.MjData) -> float:
        """Fraction of beads resting inside the target cup (pour; 0.0 for place)."""
        if self.task != "pour":
            return 0.0
        scene = self.scene
        dof = scene.model.body_dofadr[scene.bead_bodies]
        speeds = np.linalg.norm(data.qvel[dof[:, None] + np.arange(3)], axis=1)
        cup = scene.config.target
        return success.bead_fraction_inside(
            data.xpos[scene.bead_bodies],
            speeds,
            lambda p: props.point_inside_cup(p, self.target_pos, self.target_quat, cup),
        )

    def info(self, data: mujoco.MjData) -> dict:
        """The flags and measures as an ``info`` dict.

        reached, poured/dropped, is_success (+ beads), and the continuous measures
        (``closest_m``, ``tilt_offset_m`` / ``release_offset_m``).
        """
        flags = self.flags
        info = {"reached": flags.reached, "is_success": flags.is_success}
        if self.task == "pour":
            info["poured"] = flags.poured
            info["beads_in_target"] = self.beads_in_target(data)
        else:
            info["dropped"] = flags.dropped
        info.update(flags.measures())
        return info
