"""One episode of a task in simulation: fixed-rate joint-target control and success tracking.

:class:`TaskSim` is what the Gymnasium environments, the scripted experts and the dataset
generator share: it composes the scene of a :class:`~baxter_imitate.tasks.config.TaskConfig`,
resets to the start state (the acting hand holding the source object, or Baxter at its
neutral pose beside it for the tasks that start with it on the table), applies 16-value
actions at :data:`CONTROL_HZ` and keeps the latched success flags of
:mod:`baxter_imitate.tasks.success` up to date after every control step.

Actions: 14 absolute joint-position targets (radians, the order of
:data:`baxter_imitate.world.robot.ARM_JOINTS`) clipped to the published joint limits, then the
left and right gripper commands in [0, 1] (0 closed, 1 open), clipped to that range.

What the simulation does with them depends on the environment version
(:mod:`baxter_imitate.world.dynamics`): the physics timestep and substeps per 10 Hz control step
(:attr:`TaskSim.substeps`; v0: 50 of 2 ms), the solver, and, from v1 on, Baxter's joint speed
limits: over each control step each servo's set-point moves in a straight line toward the
action's target, at no more than :data:`SPEED_LIMIT_MARGIN` of
:data:`~baxter_imitate.world.robot.VELOCITY_LIMITS`, so a target within reach of one step
arrives at its end and a far one is approached at the published speed, and the joints
move no faster than the limits (within servo transients).
"""

from __future__ import annotations

import mujoco
import numpy as np

from baxter_imitate.tasks.config import TaskConfig
from baxter_imitate.tasks.grasping import initial_state
from baxter_imitate.tasks.judge import SuccessJudge
from baxter_imitate.tasks.registry import acting_arms
from baxter_imitate.world import robot
from baxter_imitate.world.dynamics import CONTROL_HZ, dynamics
from baxter_imitate.world.scene import Scene, compose_scene

__all__ = ["ACTION_DIM", "CONTROL_HZ", "DEMO_STEPS", "EPISODE_STEPS", "TaskSim", "clip_action"]
ACTION_DIM = 16
SPEED_LIMIT_MARGIN = 0.93  # env v1 slews the servo set-points at this fraction of the limits
EPISODE_STEPS = 200  # control steps of an episode: 20 s, like the paper's 200-step demos
DEMO_STEPS = 200  # the paper subsamples every demonstration (human and robot) to 200 steps


def validate_action(action) -> np.ndarray:
    """Check an action's shape and values; return it as float64 (not yet clipped).

    Raises:
        ValueError: for a wrong shape or a NaN/inf entry, naming the problem.

    """
    try:
        arr = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"action must be 16 numbers, got {action!r}") from err
    if arr.shape != (ACTION_DIM,):
        raise ValueError(
            f"action must have shape ({ACTION_DIM},) (14 joint targets in radians, then left "
            f"and right gripper commands in [0, 1]), got shape {arr.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        names = [*robot.ARM_JOINTS, "left_gripper", "right_gripper"]
        raise ValueError(
            "action has non-finite values at " + ", ".join(f"{names[i]}={arr[i]}" for i in bad)
        )
    return arr


def clip_action(action: np.ndarray) -> np.ndarray:
    """Clip joint targets to the published limits and gripper commands to [0, 1]."""
    out = np.empty(ACTION_DIM)
    out[:14] = np.clip(action[:14], robot.ARM_JOINT_LIMITS[:, 0], robot.ARM_JOINT_LIMITS[:, 1])
    out[14:] = np.clip(action[14:], 0.0, 1.0)
    return out


class TaskSim:
    """Simulates one task configuration with the robot acting.

    Args:
        config: the episode's world (its ``actor`` is forced to ``"robot"``).
        version: the environment version whose simulation settings apply
            (:mod:`baxter_imitate.world.dynamics`; default the newest).

    Attributes:
        dynamics: those settings.
        substeps: physics steps per control step.
        scene: the composed scene (model and ids).
        data: the simulation state.
        judge: the :class:`~baxter_imitate.tasks.judge.SuccessJudge` that keeps the flags.
        steps: control steps taken since the reset.

    """

    def __init__(self, config: TaskConfig, version: int | None = None) -> None:
        self.config = config.with_actor("robot")
        self.dynamics = dynamics(version)
        self.substeps = self.dynamics.substeps
        self.scene: Scene = compose_scene(self.config, self.dynamics)
        self.model = self.scene.model
        self._start = initial_state(self.scene)
        self.data = mujoco.MjData(self.model)
        self._resolve_fingers()
        ids = self.scene.robot.actuator_ids
        # position servo: force = kp (ctrl - q) - kv qdot, so kv / kp is the lead time
        self._lead = -self.model.actuator_biasprm[ids, 2] / self.model.actuator_gainprm[ids, 0]
        self._max_speed = robot.VELOCITY_LIMITS * SPEED_LIMIT_MARGIN
        hands = [
            self.scene.robot.grip_site_ids[robot.ARMS.index(arm)]
            for arm in acting_arms(self.config.task, self.config.arm)
        ]
        self.judge = SuccessJudge(self.scene, self._start, self.source_released, hands)
        self.reset()

    def _resolve_fingers(self) -> None:
        model, config = self.model, self.config
        finger_bodies = {
            model.jnt_bodyid[model.dof_jntid[adr]]
            for arm in acting_arms(config.task, config.arm)
            for adr in self.scene.robot.finger_dof_adr[robot.ARMS.index(arm)]
        }
        self._finger_geoms = np.array(
            [g for g in range(model.ngeom) if model.geom_bodyid[g] in finger_bodies]
        )
        self._source_geoms = np.flatnonzero(model.geom_bodyid == self.scene.source_body)

    def reset(self) -> None:
        """Return to the start state (bit-identical every time) and clear the flags."""
        mujoco.mj_copyData(self.data, self.model, self._start)
        self._setpoint = self.data.ctrl[self.scene.robot.actuator_ids].copy()
        self.judge.reset()
        self.steps = 0
        self.judge.update(self.data)

    def step(self, action, observer=None, observe_every: int | None = None) -> None:
        """Apply one 16-value action for one control period (see the module docstring).

        Args:
            action: the 14 joint targets and 2 gripper commands.
            observer: called (without arguments) after every ``observe_every`` physics
                substeps, e.g. to record frames faster than the control rate.
            observe_every: substeps between observer calls (default :attr:`substeps`, once
                a control step); must divide :attr:`substeps`.

        """
        every = self.substeps if observe_every is None else int(observe_every)
        if every < 1 or self.substeps % every:
            raise ValueError(f"observe_every must divide {self.substeps}, got {observe_every}")
        act = clip_action(validate_action(action))
        baxter, data = self.scene.robot, self.data
        limited = self.dynamics.speed_limited
        baxter.set_ctrl(data, self._setpoint if limited else act[:14], act[14:])
        dt = self.model.opt.timestep
        if limited:
            start, velocity = self._setpoint, self._slew_velocity(act[:14])
        for substep in range(1, self.substeps + 1):
            if limited:
                self._slew(velocity, dt)
            mujoco.mj_step(self.model, data)
            if observer is not None and substep % every == 0:
                observer()
        if limited:  # exactly where the straight line ends, free of rounding
            self._setpoint = start + velocity * (self.substeps * dt)
        self.steps += 1
        self.judge.update(data)

    def _slew_velocity(self, target: np.ndarray) -> np.ndarray:
        """The set-points' velocity for this control step: toward ``target``, within limits.

        Each set-point moves in a straight line over the step, reaching the target at its
        end when the published speed allows it, else moving at that speed.
        """
        period = self.substeps * self.model.opt.timestep
        reach = self._max_speed * period
        return np.clip(target - self._setpoint, -reach, reach) / period

    def _slew(self, velocity: np.ndarray, dt: float) -> None:
        """Advance the set-points one substep and command the servos.

        The servo is sent the set-point plus a velocity lead of ``kv / kp`` times its
        rate, so that its damping pulls toward the set-point's velocity rather than toward
        rest: the joint follows the moving set-point without the servo's lag.
        """
        self._setpoint = self._setpoint + velocity * dt
        lo, hi = robot.ARM_JOINT_LIMITS.T
        ctrl = np.clip(self._setpoint + self._lead * velocity, lo, hi)
        self.data.ctrl[self.scene.robot.actuator_ids] = ctrl

    def agent_pos(self) -> np.ndarray:
        """The proprioceptive state: 14 joint angles, then left/right opening in [0, 1].

        Joint angles are clipped to the published limits: MuJoCo's soft joint limits let a
        joint pressed against its stop overshoot by a few microradians.
        """
        baxter = self.scene.robot
        joints = np.clip(
            baxter.arm_qpos(self.data), robot.ARM_JOINT_LIMITS[:, 0], robot.ARM_JOINT_LIMITS[:, 1]
        )
        return np.concatenate([joints, baxter.gripper_opening(self.data)]).astype(np.float32)

    # ------------------------------------------------------------------ success
    def source_released(self, data: mujoco.MjData | None = None) -> bool:
        """Whether the source touches no finger of the acting gripper (or grippers)."""
        data = self.data if data is None else data
        for i in range(data.ncon):
            g1, g2 = data.contact.geom1[i], data.contact.geom2[i]
            if (g1 in self._source_geoms and g2 in self._finger_geoms) or (
                g2 in self._source_geoms and g1 in self._finger_geoms
            ):
                return False
        return True

    def success_info(self) -> dict:
        """The flags as an ``info`` dict: reached, poured/dropped, is_success (+ beads)."""
        return self.judge.info(self.data)
