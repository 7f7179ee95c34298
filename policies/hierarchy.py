"""The paper's decoupled hierarchical controller as a policy: goal generator + inverse model.

:class:`HierarchicalPolicy` runs the two levels at every env step, as the paper does, and
plans again from where the robot really is (a receding horizon; the paper's code ran the
controller a fixed 100 steps per goal):

1. **Where it is in the human video.** The video and the robot's episode are not aligned in
   time and run at different rates, so the policy advances its human-video index by
   ``human_rate`` dataset steps per env step (:data:`HUMAN_RATE`, the dataset's pairing
   ratio: 200 dataset steps over the expert's env steps; :data:`PHASE_HUMAN_RATE` for a
   generator whose human frames are paired by phase).
2. **The sub-goal.** Every ``replan_every`` env steps the goal generator imagines the
   robot's view ``k`` dataset steps ahead, ``G(h_t, s_t, h_{t+k})``; or, in our departures,
   from its previous goal (``chain_goals``) or from the first view (a ``from_start``
   generator), which do not wait for a robot that lags the video.
3. **The action.** The inverse model maps ``(s_t, goal)`` (and ``agent_pos`` with
   ``use_state``) to joint targets and gripper commands, sent as they are; they lie
   :attr:`HierarchicalPolicy.target_horizon` env steps ahead. A command lead and a held
   wrist are evaluation options every policy is offered
   (:mod:`baxter_imitate.evaluation.action_help`), so they are not built in here.

The modes are read from the checkpoints: a ``gripper_cue`` checkpoint replaces the inverse
model's gripper commands by a schedule fitted over the whole human video at ``reset``
(at most as many switches per gripper as its training demos made, sent as far ahead as
the person lagged the robot in them: :func:`default_gripper_lead`); ``perfect_goals`` uses a
dataset demo's true frames (the paper's "perfect information" row). Images of another size
than the models' are resized; :attr:`HierarchicalPolicy.subgoal` exposes the goal so rollout
videos show human demo | robot view | imagined goal (the paper's Figure 4). Why each mode
exists and what it measured: the manual's Learning and Results pages (``docs/``).
"""

from __future__ import annotations

import cv2
import numpy as np
import torch

from baxter_imitate.data.loaders import crop_offsets, to_array, to_images
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint
from baxter_imitate.policy import Policy

# Dataset steps per env step: 200 over the scripted expert's control steps (env v1).
HUMAN_RATE = {"pour": 200 / 145, "place": 200 / 115}
# Dataset steps ahead of the policy's human frame at which a gripper cue's schedule is sent:
# the person lets go later in the paired video than the robot; the best of the leads
# measured on placing (0, 20, 30, 40, 50: docs/results.md, "Where it stands"). Other tasks
# take the lag their cue's training data shows (default_gripper_lead).
GRIPPER_LEAD = {"place": 40}
# Dataset steps per env step for a generator trained with human_align="phase" (the person
# pauses at both ends and is slower than the robot): the best of the rates measured with
# one, 2.4 poured 33 of 50 against 30 at 2.0 (docs/results.md, "Human frames paired by phase")
PHASE_HUMAN_RATE = {"pour": 2.4, "place": 200 / 115}


def default_human_rate(task: str, model, table: dict = HUMAN_RATE) -> float:
    """Dataset steps per env step for a task: the measured ``table`` value, or the data's.

    Pour and place keep the values in ``table`` (:data:`HUMAN_RATE`,
    :data:`PHASE_HUMAN_RATE`), so their published figures reproduce; any other task
    follows the video at the pairing rate its training data recorded
    (:func:`~baxter_imitate.data.dataset.pairing_rate`, in the checkpoint's dataset).

    Raises:
        ValueError: for a task in neither, naming what to pass.

    """
    if task in table:
        return float(table[task])
    rate = (getattr(model, "dataset", None) or {}).get("human_rate")
    if rate is None:
        raise ValueError(
            f"no pairing rate for task {task!r}: the model's checkpoint records none (trained "
            f"before 0.5.0?) and the measured ones are for {sorted(table)}; pass human_rate"
        )
    return float(rate)


def default_gripper_lead(task: str, cue, table: dict = GRIPPER_LEAD) -> int:
    """Dataset steps ahead a gripper cue's schedule is sent: ``table``'s, or the data's lag.

    Placing keeps its measured :data:`GRIPPER_LEAD`, so its published figures reproduce;
    any other task sends the schedule as far ahead as the person's switches lag the
    robot's in the cue's training data (:func:`~baxter_imitate.data.dataset.gripper_lag`,
    in the checkpoint's dataset), and 0 where its demos never switch.

    Raises:
        ValueError: for a cue whose checkpoint records no lag (trained before 0.5.1).

    """
    if task in table:
        return int(table[task])
    info = getattr(cue, "dataset", None) or {}
    if "gripper_lag" not in info:
        raise ValueError(
            f"no gripper lead for task {task!r}: the gripper cue's checkpoint records no "
            f"gripper_lag (trained before 0.5.1?) and the measured ones are for "
            f"{sorted(table)}; pass gripper_lead"
        )
    return int(round(info["gripper_lag"] or 0.0))


def gripper_switches(cue) -> int:
    """The most switches per gripper a cue's schedule may make: its training data's.

    :func:`~baxter_imitate.data.dataset.gripper_changes`, in the checkpoint's dataset; 1 for
    a cue trained before it was recorded (placing's: one release).
    """
    return int((getattr(cue, "dataset", None) or {}).get("gripper_changes", 1))


def _resize(frames: np.ndarray, size: int) -> np.ndarray:
    if frames.shape[-3:-1] == (size, size):
        return frames
    flat = frames.reshape(-1, *frames.shape[-3:])
    out = np.stack([cv2.resize(f, (size, size), interpolation=cv2.INTER_AREA) for f in flat])
    return out.reshape(*frames.shape[:-3], size, size, 3)


def load_goal_generator(path):
    """The goal generator of a checkpoint, in eval mode: the paper's or a CycleGAN's.

    A ``goal_generator`` checkpoint is the paper's pix2pix model; a ``cycle_gan`` one is
    Table 1's unpaired ablation, which imagines ``s_{t+k}`` from ``h_{t+k}`` alone through
    the same :meth:`generate` call.

    Raises:
        CheckpointError: a missing or unreadable file, or a checkpoint of another kind.

    """
    return goal_generator_of(load_checkpoint(path))


def goal_generator_of(ckpt):
    """:func:`load_goal_generator` of a checkpoint already read (its dataset is at hand).

    Raises:
        CheckpointError: a checkpoint of another kind.

    """
    from baxter_imitate.policies.cycle_gan import CycleGAN
    from baxter_imitate.policies.goal_generator import GoalGenerator

    path = ckpt.path
    for model_class in (GoalGenerator, CycleGAN):
        if ckpt.kind == model_class.kind:
            return ckpt.build(model_class)
    raise CheckpointError(
        f"{path} is a {ckpt.kind!r} checkpoint where a goal generator is needed (a "
        f"{GoalGenerator.kind!r} or {CycleGAN.kind!r} checkpoint)"
    )


# an ensemble of goal generators (the mean of the inverse model's targets for their goals)
# was removed: no recipe used it, and on pouring it was within noise of its better member
# (docs/results.md, "Two goal generators")
NO_ENSEMBLE = (
    "the hierarchy takes one goal generator; ensembles of several were removed in 0.8.0 (no "
    'recipe used them and they did not beat their better member: docs/results.md, "Two goal '
    'generators"). Pass one goal-generator checkpoint'
)


class HierarchicalPolicy(Policy):
    """Goal generator + inverse model (see the module docstring).

    Args:
        goal_generator: a trained :class:`~baxter_imitate.policies.goal_generator.GoalGenerator`
            or :class:`~baxter_imitate.policies.cycle_gan.CycleGAN`, or ``None`` with
            ``perfect_goals`` given at every reset.
        inverse_model: a trained :class:`~baxter_imitate.policies.inverse_model.InverseModel`.
        task: ``"pour"`` or ``"place"``: sets the default ``human_rate``.
        human_rate: dataset steps of the human video per env step (default: the task's
            :data:`HUMAN_RATE`, or :data:`PHASE_HUMAN_RATE` for a generator trained with
            ``human_align="phase"``).
        replan_every: env steps between sub-goals (1: every step).
        chain_goals: imagine each goal from the previous goal rather than the head image,
            one every ``k`` dataset steps (see the module docstring); ``replan_every`` is
            then unused, as it is for a generator trained with ``from_start`` (whose goals
            are all imagined from the first view on that schedule; not with chaining).
        gripper_cue: a trained :class:`~baxter_imitate.policies.gripper_cue.GripperCue`
            whose gripper commands, read from the human video, replace the inverse model's
            (see the module docstring); ``None``: the inverse model's (the paper's).
        gripper_lead: dataset steps ahead of the policy's human frame at which the cue's
            commands are read (default: :func:`default_gripper_lead`); unused without a cue.
        gripper_fit: fit a schedule to the cue over the whole video at ``reset``, with at
            most the switches per gripper of the cue's training demos
            (:func:`gripper_switches`), rather than threshold it at every step.
        gripper_threshold: send each gripper command as 0 (close) or 1 (open), open when
            the inverse model's (or the cue's) probability of "open" is above it, as the dataset's
            commands are (the env's gripper servo takes a value in between as a partial
            opening, which loosens a held object); ``None`` sends the probability itself
            (the behaviour before this option, and the figures measured before it).
        inverse_crops: crop positions the inverse model's actions are averaged over (1,
            5 or 9; see :func:`~baxter_imitate.data.loaders.crop_offsets`); 1 is
            the centre crop alone, as in validation.
        device: where the networks run.

    Attributes:
        subgoal: the sub-goal being pursued, ``(S, S, 3)`` uint8 (``None`` before the first).
        goal_generator: the goal generator (``None`` for perfect goals).
        human_index: the human frame the policy is at.
        target_horizon: env steps ahead the joint targets lie, ``k_inv / human_rate`` (what
            a command lead is measured against, :mod:`baxter_imitate.evaluation.action_help`).
        gripper_schedule: with a gripper cue and ``gripper_fit``, the ``(T, 2)`` 0/1
            commands fitted to the cue over the episode's human video at ``reset``.

    """

    name = "hierarchy"

    def __init__(
        self,
        goal_generator,
        inverse_model,
        task: str = "pour",
        human_rate: float | None = None,
        replan_every: int = 1,
        chain_goals: bool = False,
        gripper_cue=None,
        gripper_lead: int | None = None,
        gripper_fit: bool = True,
        gripper_threshold: float | None = 0.5,
        inverse_crops: int = 1,
        device: str = "cpu",
    ) -> None:
        if replan_every < 1:
            raise ValueError(f"replan_every must be at least 1, got {replan_every}")
        if gripper_threshold is not None and not 0.0 < float(gripper_threshold) < 1.0:
            raise ValueError(
                f"gripper_threshold must be in (0, 1) or None (send the probability), got "
                f"{gripper_threshold}"
            )
        self.gripper_threshold = None if gripper_threshold is None else float(gripper_threshold)
        crop_offsets(0, int(inverse_crops))  # refuses a number of crops it does not take
        self.inverse_crops = int(inverse_crops)
        self.device = torch.device(device)
        if isinstance(goal_generator, list | tuple):
            raise ValueError(NO_ENSEMBLE)
        if goal_generator is not None:
            goal_generator = goal_generator.eval().to(self.device)
        self.goal_generator = goal_generator
        self.inverse_model = inverse_model.eval().to(self.device)
        config = getattr(goal_generator, "config", None)  # a CycleGAN's has no from_start
        by_phase = getattr(config, "human_align", "index") == "phase"
        if human_rate is None:
            table = PHASE_HUMAN_RATE if by_phase else HUMAN_RATE
            human_rate = default_human_rate(task, inverse_model, table)
        self.human_rate = float(human_rate)
        self.replan_every = int(replan_every)
        self.image_size = inverse_model.config.image_size
        for label, model in (("goal generator", goal_generator), ("gripper cue", gripper_cue)):
            if model is not None and model.config.image_size != self.image_size:
                raise ValueError(
                    f"the {label} works on {model.config.image_size} px images and the "
                    f"inverse model on {self.image_size} px: train both at one size"
                )
        # the inverse model's targets lie k dataset steps ahead, human_rate of them a step
        self.target_horizon = inverse_model.config.k / self.human_rate
        self.chain_goals = bool(chain_goals)
        if self.chain_goals and goal_generator is None:
            raise ValueError("chain_goals needs a goal generator (perfect goals need no chain)")
        self.from_start = bool(getattr(config, "from_start", False))
        if self.chain_goals and self.from_start:
            raise ValueError(
                "this goal generator was trained with from_start: it imagines every goal from "
                "the first view, on the chained schedule already; leave chain_goals off"
            )
        if gripper_lead is None:
            gripper_lead = 0 if gripper_cue is None else default_gripper_lead(task, gripper_cue)
        self.gripper_lead = int(gripper_lead)
        self.gripper_fit = bool(gripper_fit)
        self.gripper_cue = None if gripper_cue is None else gripper_cue.eval().to(self.device)
        self.subgoal: np.ndarray | None = None
        self.human_index = 0
        self._perfect: np.ndarray | None = None

    @classmethod
    def from_checkpoints(
        cls, goal_generator, inverse_model: str, gripper_cue: str | None = None, **kwargs
    ):
        """Build the policy from checkpoint files (see :func:`load_goal_generator`).

        ``goal_generator`` is a file (``None``: perfect goals at every reset); ``gripper_cue``
        is an optional ``gripper_cue`` checkpoint.
        """
        from baxter_imitate.policies.gripper_cue import GripperCue
        from baxter_imitate.policies.inverse_model import InverseModel

        # no goal generator: the oracle ablation, whose goals come with each reset
        if isinstance(goal_generator, list | tuple):
            raise ValueError(NO_ENSEMBLE)
        gg = None if goal_generator is None else load_goal_generator(goal_generator)
        inv = load_checkpoint(inverse_model, kind=InverseModel.kind).build(InverseModel)
        cue = None
        if gripper_cue is not None:
            cue = load_checkpoint(gripper_cue, kind=GripperCue.kind).build(GripperCue)
        return cls(gg, inv, gripper_cue=cue, **kwargs)

    def reset(self, human_demo: np.ndarray, observation: dict, perfect_goals=None) -> None:
        """Take the video to imitate (resized to the models' size) and start at its frame 0.

        Args:
            human_demo: ``(T, H, W, 3)`` uint8, the person's video.
            observation: the first observation.
            perfect_goals: optional ``(T, H, W, 3)`` uint8 robot video of the same demo:
                its frames replace the goal generator's (the oracle-goal ablation).

        """
        video = np.asarray(human_demo)
        if video.ndim != 4 or video.shape[-1] != 3 or len(video) < 2:
            raise ValueError(f"human_demo must be a (T, H, W, 3) video, got shape {video.shape}")
        self.human = _resize(video, self.image_size)
        self._perfect = None if perfect_goals is None else _resize(perfect_goals, self.image_size)
        if self.goal_generator is None and self._perfect is None:
            raise ValueError("a policy without a goal generator needs perfect_goals at reset")
        self.steps = 0
        self.human_index = 0
        self.subgoal = None
        self._goal_tensor = None
        self._goal_index = 0  # the human frame the chained goal stands for
        self._start_view = None  # the first head image (the from_start generator's s_0)
        self.gripper_schedule = None
        if self.gripper_cue is not None and self.gripper_fit:
            from baxter_imitate.policies.gripper_cue import fit_schedule

            probabilities = self._cue_probabilities(np.arange(len(video)))
            self.gripper_schedule = fit_schedule(probabilities, gripper_switches(self.gripper_cue))

    @torch.no_grad()
    def _cue_probabilities(self, steps: np.ndarray) -> np.ndarray:
        """The gripper cue's ``(len(steps), 2)`` probabilities of "open" at human ``steps``."""
        offsets = np.asarray(self.gripper_cue.config.offsets)
        idx = np.clip(np.asarray(steps)[:, None] + offsets, 0, len(self.human) - 1)
        frames = torch.from_numpy(np.stack([to_array(self.human[i]) for i in idx]))
        return self.gripper_cue.predict(frames.to(self.device)).cpu().numpy()

    def _human_frames(self, centre: int, context: int) -> np.ndarray:
        idx = np.clip(np.arange(centre - context, centre + context + 1), 0, len(self.human) - 1)
        return self.human[idx]

    def _tensor(self, frames: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(to_array(frames))[None].to(self.device)

    def _imagine(self, now: int, robot: torch.Tensor, ahead: int) -> torch.Tensor:
        """``G(h_now, robot, h_ahead)``: the robot's view imagined at human frame ``ahead``.

        ``robot`` is the head view (or, chained, the previous goal), ``(1, 3, S, S)``; so is
        the result.
        """
        context = self.goal_generator.config.human_context
        now_frames = self._tensor(self._human_frames(now, context))
        ahead_frames = self._tensor(self._human_frames(ahead, context))
        return self.goal_generator.generate(torch.cat([now_frames, robot, ahead_frames], dim=1))

    @torch.no_grad()
    def act(self, observation: dict) -> np.ndarray:
        """The joint targets and gripper commands toward the current sub-goal."""
        last = len(self.human) - 1
        self.human_index = min(last, int(round(self.steps * self.human_rate)))
        head = _resize(np.asarray(observation["pixels"]["head"])[None], self.image_size)
        robot_t = self._tensor(head)
        if (self.chain_goals or self.from_start) and self._perfect is None:
            due = self.human_index >= self._goal_index and self._goal_index < last
            if self._goal_tensor is None or due:
                if self.from_start:
                    if self._start_view is None:
                        self._start_view = robot_t
                    now, view = 0, self._start_view
                else:
                    now = self._goal_index
                    view = robot_t if self._goal_tensor is None else self._goal_tensor
                self._goal_index = min(last, self._goal_index + self.goal_generator.config.k)
                self._goal_tensor = self._imagine(now, view, self._goal_index)
                self.subgoal = to_images(self._goal_tensor[0])[0]
        elif self._goal_tensor is None or self.steps % self.replan_every == 0:
            if self._perfect is not None:
                k = self.goal_generator.config.k if self.goal_generator is not None else 10
                goal = self._tensor(self._perfect[min(last, self.human_index + k)][None])
            else:
                ahead = min(last, self.human_index + self.goal_generator.config.k)
                goal = self._imagine(self.human_index, robot_t, ahead)
            self._goal_tensor = goal
            self.subgoal = to_images(goal[0])[0]
        state = torch.from_numpy(np.asarray(observation["agent_pos"], np.float32))[None]
        targets = self.inverse_model.predict(
            robot_t, self._goal_tensor, state.to(self.device), crops=self.inverse_crops
        )
        action = targets[0].cpu().numpy().astype(np.float32)
        if self.gripper_cue is not None:
            at = min(last, max(0, self.human_index + self.gripper_lead))
            if self.gripper_schedule is not None:
                action[14:] = self.gripper_schedule[at]
            else:
                action[14:] = self._cue_probabilities(np.array([at]))[0]
        if self.gripper_threshold is not None:
            action[14:] = (action[14:] > self.gripper_threshold).astype(np.float32)
        self.steps += 1
        return action
