"""Read a scene's state into the success predicates: one judge for the robot and the human.

:class:`SuccessJudge` extracts what :mod:`baxter_imitate.tasks.success` needs (the source cup's
mouth and axis, the held object's centre and speed, the target's axis and rim, the beads)
from a MuJoCo state after every control step and keeps the latched flags. Whether the
source has been *released* depends on who holds it (Baxter's fingers, or the weld that
carries it for the person), so the caller passes that test in.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from baxter_imitate.tasks import success
from baxter_imitate.tasks.registry import task_info
from baxter_imitate.world import props, workspace
from baxter_imitate.world.scene import SOURCE, Scene


class SuccessJudge:
    """Latched success flags of one episode of a scene.

    Args:
        scene: the composed scene.
        data: its start state (the target's pose is read once from it: targets are fixed).
        released: ``released(data)`` tells whether the source is out of the acting hand.
        hand_sites: the acting hand's site (or two hands' sites) for ``reach_m``: Baxter's
            grip sites, the person's palm sites.

    """

    def __init__(
        self,
        scene: Scene,
        data: mujoco.MjData,
        released: Callable[[mujoco.MjData], bool],
        hand_sites: Sequence[int] = (),
    ) -> None:
        config = scene.config
        self.scene = scene
        self.hand_sites = np.asarray(hand_sites, dtype=int)
        self.task = config.task
        self.facts = task_info(config.task)  # the registry entry: flags, measures ...
        self.released = released
        has_target = scene.target_body >= 0
        self.target_pos = data.xpos[scene.target_body].copy() if has_target else None
        self.target_quat = data.xquat[scene.target_body].copy() if has_target else None
        if self.task == "pour":
            site = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_SITE, f"{SOURCE}_mouth")
            self._mouth_site = site
            self.rim_z = self.target_pos[2] + props.cup_rim_height(config.target)
        elif self.task == "place":
            self.rim_z = self.target_pos[2] + config.target.height
        elif self.task not in ("press", "close_book"):
            self.start_center = self.source_center(data)
            self.start_rot = data.xmat[scene.source_body].reshape(3, 3).copy()
        self.reset()

    def reset(self) -> None:
        """Clear the flags (a new episode)."""
        if self.task in ("push", "pull", "push_two_hands"):
            self.flags = success.MoveFlags(task=self.task)
        else:
            self.flags = _FLAGS[self.task]()

    def source_center(self, data: mujoco.MjData) -> np.ndarray:
        """World position of a place object's or a crate's centre."""
        scene = self.scene
        rot = data.xmat[scene.source_body].reshape(3, 3)
        offset = props.object_center_offset(scene.config.source)
        return data.xpos[scene.source_body] + rot @ offset

    def _source_speed(self, data: mujoco.MjData) -> float:
        dof = self.scene.model.body_dofadr[self.scene.source_body]
        return float(np.linalg.norm(data.qvel[dof : dof + 3]))

    def reach_point(self, data: mujoco.MjData) -> np.ndarray:
        """The point of the object that ``reach_m`` measures the hand's distance to.

        A place object's centre, a button cap's top, a book cover's centre.
        """
        scene, config = self.scene, self.scene.config
        body = scene.source_body
        rot = data.xmat[body].reshape(3, 3)
        kind = self.facts.source
        if kind == "button":
            return data.xpos[body] + rot @ np.array([0.0, 0.0, props.BUTTON_CAP_HEIGHT])
        if kind == "book":  # the cover's frame is on the hinge, the cover along its +x
            half = np.array([config.source.length / 2, 0.0, props.BOOK_COVER_THICKNESS / 2])
            return data.xpos[body] + rot @ half
        return self.source_center(data)

    def _update_table_task(self, data: mujoco.MjData) -> None:
        """The flags of the tasks that start with the source on the table."""
        self._update_table_flags(data)
        if "reach_m" in self.facts.measures and self.hand_sites.size:
            point = self.reach_point(data)
            distance = np.linalg.norm(data.site_xpos[self.hand_sites] - point, axis=1).min()
            self.flags = success.update_reach(self.flags, distance)

    def _update_table_flags(self, data: mujoco.MjData) -> None:
        """The task's own flags and measures, all but ``reach_m``."""
        scene, config = self.scene, self.scene.config
        if self.task == "press":
            depth = -float(data.qpos[scene.source_qpos_adr])
            self.flags = success.update_press(self.flags, depth)
            return
        if self.task == "close_book":
            dof = scene.model.body_dofadr[scene.source_body]
            self.flags = success.update_close_book(
                self.flags, float(data.qpos[scene.source_qpos_adr]), float(data.qvel[dof])
            )
            return
        center = self.source_center(data)
        underside = float(center[2]) - props.object_height(config.source) / 2
        released = self.released(data)
        table_z = workspace.TABLE_TOP_Z
        if self.task == "pick":
            self.flags = success.update_pick(self.flags, underside, not released, table_z)
        elif self.task == "rotate":
            rot = data.xmat[scene.source_body].reshape(3, 3)
            self.flags = success.update_rotate(
                self.flags,
                success.yaw_change(self.start_rot, rot),
                success.tilt_angle(rot[:, 2]),
                success.horizontal_distance(center, self.start_center),
                underside,
                self._source_speed(data),
                released,
                table_z,
            )
        elif self.task == "drop":
            box = config.target
            self.flags = success.update_drop(
                self.flags,
                center,
                underside,
                self._source_speed(data),
                released,
                props.point_inside_box(center, self.target_pos, self.target_quat, box),
                self.target_pos[:2],
                float(self.target_pos[2]) + box.height,
            )
        elif self.task == "stack":
            rot = data.xmat[scene.target_body].reshape(3, 3)
            top = data.xpos[scene.target_body] + rot @ np.array(
                [0.0, 0.0, props.place_object_height(config.target)]
            )
            self.flags = success.update_stack(
                self.flags,
                center,
                underside,
                self._source_speed(data),
                released,
                top,
                success.tilt_angle(rot[:, 2]),
            )
        else:
            self.flags = success.update_move(
                self.flags,
                center,
                self.start_center,
                underside,
                self._source_speed(data),
                released,
                self.target_pos[:2],
                table_z,
            )

    def update(self, data: mujoco.MjData) -> None:
        """Advance the flags by the state in ``data``."""
        scene, config = self.scene, self.scene.config
        if self.task not in ("pour", "place"):
            self._update_table_task(data)
            return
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
        center = self.source_center(data)
        self.flags = success.update_place(
            self.flags,
            center,
            self._source_speed(data),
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
        if self.task not in ("pour", "place"):
            info = {name: bool(getattr(flags, name)) for name in self.facts.flags}
            info["is_success"] = flags.is_success
            info.update(flags.measures())
            return info
        info = {"reached": flags.reached, "is_success": flags.is_success}
        if self.task == "pour":
            info["poured"] = flags.poured
            info["beads_in_target"] = self.beads_in_target(data)
        else:
            info["dropped"] = flags.dropped
        info.update(flags.measures())
        return info


_FLAGS = {
    "pour": success.PourFlags,
    "place": success.PlaceFlags,
    "pick": success.PickFlags,
    "stack": success.StackFlags,
    "press": success.PressFlags,
    "drop": success.DropFlags,
    "close_book": success.CloseBookFlags,
    "rotate": success.RotateFlags,
}
