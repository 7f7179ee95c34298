"""The end-to-end baseline (MIME's): human frames around ``h_t`` and ``s_t`` -> ``a_{t+1}``.

One network does what the hierarchy splits in two, inferring the task from the person and
controlling the robot: the human frames ``h_{t-c} .. h_{t+c}`` (a context of ``c`` frames on
each side, clipped at the video's ends) and the robot's current head image ``s_t`` each go
through one **shared** ResNet-18-style trunk (the inverse model's,
:class:`~baxter_imitate.policies.inverse_model.ResNetTrunk`, in one pass with the images
stacked on the batch axis), their ``2c + 2`` features are concatenated and a fully connected
head outputs the next step's action ``a_{t+1}``: 14 arm joint angles and 2 gripper commands.

So that Table 2 compares structure, not capacity or training, the model *is* the inverse
model with other inputs (:class:`EndToEnd` subclasses
:class:`~baxter_imitate.policies.inverse_model.InverseModel`): the same trunk, head, losses,
optimiser, metrics and options under the same names (``use_state``, ``predict_delta``,
``normalize_targets``, ``crop``, ``width``, ``k``...). Only the inputs differ. MIME's target
is the next step's action (``k = 1``, the default); ``k`` steps ahead is the inverse model's
horizon, which a fair comparison offers both
(:class:`~baxter_imitate.data.loaders.EndToEndDataset`).

Paper (see ``shared/reference/paper.md``): "consecutive human frames around t plus the robot
image at t -> the action at t (joint angles at t+1)"; neither paper gives the number of
frames or the network, so ours is the inverse model's trunk and head and ``c = 2`` (five
human frames, the goal generator's context variant in the paper's code).

The ``cpu`` preset is the inverse model's for 3 epochs instead of 4, because a sample is 6
images through the trunk instead of 2 (about 53 minutes of one core on the 64 px pour file;
the measured rates: the manual's Results page). :class:`EndToEndPolicy` walks through the
human video at :data:`~baxter_imitate.policies.hierarchy.HUMAN_RATE` dataset steps per env
step, like the hierarchy, and sends the predicted action.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import torch
from baxter_imitate.policies.hierarchy import _resize, default_human_rate
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig

from baxter_imitate.data.loaders import EndToEndDataset, to_array
from baxter_imitate.learning.checkpoint import load_checkpoint
from baxter_imitate.learning.model import choose_preset
from baxter_imitate.policy import Policy


@dataclasses.dataclass(frozen=True)
class EndToEndConfig(InverseModelConfig):
    """Every hyperparameter of the end-to-end baseline.

    The fields of :class:`~baxter_imitate.policies.inverse_model.InverseModelConfig`, with
    the same meaning, plus:

    Attributes:
        human_context: human frames on each side of ``h_t`` (2: ``h_{t-2} .. h_{t+2}``).
        k: dataset steps ahead of ``t`` the target lies (MIME's: 1, the next step's action).

    """

    human_context: int = 2  # paper: "consecutive human frames around t", number not given
    epochs: int = 3  # paper: not given (the inverse model's cpu preset has 4: see the module doc)
    k: int = 1  # MIME: "the action at t (joint angles at t+1)"

    def __post_init__(self) -> None:
        super().__post_init__()
        value = self.human_context
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ValueError(f"human_context must be an integer >= 0, got {value!r}")

    @property
    def images(self) -> int:
        """Images of a sample through the trunk: ``2 c + 1`` human frames and ``s_t``."""
        return 2 * self.human_context + 2


PRESETS: dict[str, EndToEndConfig] = {
    # The inverse model's paper preset (ResNet-18 at full width, 128 px) with five human frames.
    "paper": EndToEndConfig(
        image_size=128, width=64, stem="resnet", head=(512, 256, 128, 64, 32), epochs=30
    ),
    # The inverse model's cpu preset, 3 epochs (about 53 CPU-minutes on the 64 px pour file).
    "cpu": EndToEndConfig(image_size=64, width=16, stem="small", head=(256, 128), epochs=3),
}


def preset(name: str, **overrides: Any) -> EndToEndConfig:
    """The configuration of preset ``name`` with some fields replaced.

    Raises:
        ValueError: for an unknown preset or field name (the message lists the valid ones),
            or an invalid value.

    """
    return choose_preset(PRESETS, name, overrides, "end-to-end")


class EndToEnd(InverseModel):
    """The end-to-end baseline: ``(h_{t-c..t+c}, s_t[, r_t]) -> a_{t+1}`` (see the module doc).

    :meth:`forward` returns raw outputs (normalised joints, gripper logits); :meth:`predict`
    returns actions. The normalisation buffers and their fitting on the train split (of
    every file, when trained on several) are the inverse model's.
    """

    kind = "end_to_end"
    config_class = EndToEndConfig
    val_metric = "joint_rmse"

    def __init__(self, config: EndToEndConfig) -> None:
        super().__init__(config, images=config.images)

    @property
    def _label(self) -> str:
        return "end-to-end model"  # in the inverse model's messages

    def _dataset(self, path, split: str) -> EndToEndDataset:
        """One file's :class:`EndToEndDataset` (``human_context`` and ``crop`` of the config)."""
        return EndToEndDataset(
            path,
            split,
            human_context=self.config.human_context,
            crop=self.config.crop,
            k=self.config.k,
        )

    def _split_frames(self, human: torch.Tensor, robot_t: torch.Tensor) -> list[torch.Tensor]:
        """The human frames (stacked on the channel axis) and ``s_t`` as a list of images."""
        channels = 3 * (2 * self.config.human_context + 1)
        if human.dim() == 3 and robot_t.dim() == 3:  # one sample
            human, robot_t = human[None], robot_t[None]
        if human.dim() != 4 or human.shape[1] != channels:
            raise ValueError(
                f"human must be (N, {channels}, H, W): {channels // 3} frames (human_context "
                f"{self.config.human_context}) stacked on the channel axis, got "
                f"{tuple(human.shape)}"
            )
        frames = [*human.split(3, dim=1), robot_t]
        if robot_t.shape != frames[0].shape:
            raise ValueError(
                f"robot_t must be (N, 3, H, W) like each human frame {tuple(frames[0].shape)}, "
                f"got {tuple(robot_t.shape)}"
            )
        return frames

    def forward(
        self, human: torch.Tensor, robot_t: torch.Tensor, agent_pos: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Raw outputs ``(N, 16)``: normalised joints (or joint changes), gripper logits.

        Args:
            human: ``(N, 3 (2c + 1), C, C)`` human frames in [-1, 1] at the crop size,
                frame-major on the channel axis (the dataset's ``human``).
            robot_t: ``(N, 3, C, C)`` current head images.
            agent_pos: ``(N, 16)`` observations ``r_t`` (needed with ``use_state``).

        """
        return self._head_on(self._split_frames(human, robot_t), agent_pos)

    def _raw(self, batch: dict, agent_pos: torch.Tensor) -> torch.Tensor:
        return self(batch["human"], batch["robot_t"], agent_pos)

    def predict(
        self, human: torch.Tensor, robot_t: torch.Tensor, agent_pos: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Actions ``(N, 16)``: 14 joint targets in radians, 2 gripper commands in [0, 1].

        Args:
            human: human frames ``(N, 3 (2c + 1), H, W)`` (or one ``(3 (2c + 1), H, W)``) in
                [-1, 1], at ``image_size`` (centre-cropped like the dataset's evaluation crop)
                or already at the crop size.
            robot_t: current images ``(N, 3, H, W)``, the same way.
            agent_pos: observations ``r_t`` ``(N, 16)``; needed with ``use_state`` or
                ``predict_delta``.

        Raises:
            ValueError: for images of another size or frame count, or a missing ``agent_pos``.

        """
        frames = self._split_frames(human, robot_t)
        names = [f"human frame {i}" for i in range(len(frames) - 1)] + ["robot_t"]
        return self._act(
            [self._to_crop(x, name) for x, name in zip(frames, names, strict=True)], agent_pos
        )


# ---------------------------------------------------------------------------- policy
class EndToEndPolicy(Policy):
    """A trained :class:`EndToEnd` model in the env.

    At env step ``n`` the policy is at human frame ``t_h = min(T - 1, round(n human_rate))``
    (as :class:`~baxter_imitate.policies.hierarchy.HierarchicalPolicy`: the dataset pairs
    200 human steps with the expert's ``T`` control steps) and sends the model's action
    from the frames ``t_h - c .. t_h + c``, the head image and ``agent_pos``. The target lies
    ``k`` dataset steps ahead, :attr:`target_horizon` ``= k / human_rate`` env steps, and is
    sent as it is (a command lead is the evaluation's option,
    :mod:`baxter_imitate.evaluation.action_help`). Images of another size than the model's
    are resized.

    Args:
        model: a trained :class:`EndToEnd`.
        task: ``"pour"`` or ``"place"``: sets the default ``human_rate``.
        human_rate: dataset steps of the human video per env step.
        device: where the network runs.

    Attributes:
        human_index: the human frame the policy is at.
        target_horizon: env steps ahead the joint targets lie.

    """

    name = "end_to_end"

    def __init__(
        self, model: EndToEnd, task: str = "pour", human_rate: float | None = None, device="cpu"
    ) -> None:
        if human_rate is None:
            human_rate = default_human_rate(task, model)
        self.device = torch.device(device)
        self.model = model.eval().to(self.device)
        self.human_rate = float(human_rate)
        if not self.human_rate > 0:
            raise ValueError(f"human_rate must be > 0, got {human_rate}")
        self.image_size = model.config.image_size
        self.context = model.config.human_context
        self.target_horizon = model.config.k / self.human_rate
        self.human_index = 0

    @classmethod
    def from_checkpoint(cls, path, **kwargs) -> EndToEndPolicy:
        """Build the policy from an ``end_to_end`` checkpoint file (another kind is refused)."""
        model = load_checkpoint(path, kind=EndToEnd.kind).build(EndToEnd)
        return cls(model, **kwargs)

    def reset(self, human_demo: np.ndarray, observation: dict) -> None:
        """Take the video to imitate (resized to the model's size) and start at its frame 0."""
        video = np.asarray(human_demo)
        if video.ndim != 4 or video.shape[-1] != 3 or len(video) < 2:
            raise ValueError(f"human_demo must be a (T, H, W, 3) video, got shape {video.shape}")
        self.human = _resize(video, self.image_size)
        self.steps = 0
        self.human_index = 0

    @torch.no_grad()
    def act(self, observation: dict) -> np.ndarray:
        """The model's joint targets and gripper commands for this step."""
        last = len(self.human) - 1
        self.human_index = min(last, int(round(self.steps * self.human_rate)))
        window = np.clip(np.arange(-self.context, self.context + 1) + self.human_index, 0, last)
        head = _resize(np.asarray(observation["pixels"]["head"])[None], self.image_size)
        human = torch.from_numpy(to_array(self.human[window]))[None]
        robot_t = torch.from_numpy(to_array(head))[None]
        state = torch.from_numpy(np.asarray(observation["agent_pos"], np.float32))[None]
        action = self.model.predict(human, robot_t, state)
        self.steps += 1
        return action[0].cpu().numpy().astype(np.float32)


def policy_factory(env, checkpoints, options) -> EndToEndPolicy:
    """The registry's ``end_to_end`` factory: one checkpoint; options ``human_rate``, ``device``.

    Raises:
        ValueError: unless exactly one checkpoint is given.

    """
    from baxter_imitate.evaluation.registry import one_checkpoint

    path, options = one_checkpoint("end_to_end", env, checkpoints, options, "end_to_end checkpoint")
    return EndToEndPolicy.from_checkpoint(path, **options)
