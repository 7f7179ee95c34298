"""The gripper cue (our departure): when to open or close the gripper, read from the human video.

The paper's inverse model reads the gripper command from the imagined goal image. For
placing, the goal images carry the release too faintly at 64 px (a few pixels of a small
object falling into a box), and the inverse model mostly keeps the gripper as it is. The
person in the video shows when to let go: their hand comes down over the box, rests, lets go
and rises (and, in the tasks that start on the table, when to close: their hand comes
down onto the object and stops). This model reads that from the human frames
``h_{t + o}`` for each offset ``o`` in ``offsets`` (default ``t - 10 .. t + 20`` in steps
of 10, about 0.6 s apart) and outputs the probability that each gripper is open at step
``t``;
:class:`~baxter_imitate.policies.hierarchy.HierarchicalPolicy`, given a cue, sends a
schedule fitted to it over the whole video (at most as many switches per gripper as the
training demos made: :func:`fit_schedule`) in place of the inverse model's commands.

Design, each chosen by a measurement on placing (the manual's Results page):

* **The label is the person's hand** (``label="person"``): the robot's commands at the
  moment of the plan each frame shows (:func:`~baxter_imitate.data.dataset.robot_steps_shown`,
  via ``human/time_warp``). The robot's commands (``"robot"``) release at one dataset step in
  every demo whatever the person does, which the person's frames cannot show.
* **Early fusion** (``fusion="early"``): the frames are stacked on the channel axis, so the
  first convolution sees the motion between them; late fusion (the inverse model's way)
  fired on the hand's approach to the box.
* **Colour augmentation** (``color_augment``): the novel set's boxes are saturated reds and
  blues where the train set's are light.

The network is the inverse model's ResNet-18-style trunk
(:class:`~baxter_imitate.policies.inverse_model.ResNetTrunk`), one block a stage, and a
fully connected head to two logits (binary cross-entropy). The ``cpu`` preset (width 16,
3 epochs) is small because the task is: one label that changes at most once a demo.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from baxter_imitate.policies.inverse_model import ResNetTrunk, check_trunk_config
from torch import nn

from baxter_imitate.data.loaders import CUE_LABELS, GripperCueDataset, crop_side
from baxter_imitate.learning.model import AdamModel, choose_preset

N_GRIPPERS = 2  # left, right: the action's last two values
FUSIONS = ("early", "late")


@dataclasses.dataclass(frozen=True)
class GripperCueConfig:
    """Every hyperparameter of the gripper cue (a departure: the paper has no such model).

    Attributes:
        image_size: side of the dataset images the model is trained on.
        crop: side fraction of the training crop (random in training, centred otherwise).
        offsets: the human frames read for step ``t``, as offsets from ``t`` (clipped to the
            video); ``(-10, 0, 10, 20)``: about 0.6 s before ``h_t`` to 1.2 s after.
        label: what the cue learns: ``"person"``, the person's hand in the frame ``h_t``
            (open from their release on), or ``"robot"``, the robot's commands at step
            ``t`` (see :class:`~baxter_imitate.data.loaders.GripperCueDataset`).
        color_augment: in training, permute the colour channels and scale each (the
            dataset's ``color_augment``): the novel objects' colours are not the train set's.
        fusion: ``"early"``: the frames enter the trunk stacked on the channel axis (its
            first convolution sees the motion between them, a few pixels at 64 px);
            ``"late"``: each frame goes through the trunk alone and the head sees their
            pooled features side by side (the inverse model's way).
        width: channels of the trunk's first stage (stages: w, 2w, 4w, 8w).
        blocks: BasicBlocks per stage (four stages).
        stem: ``"small"`` or ``"resnet"`` (the inverse model's).
        head: hidden sizes of the fully connected head (ReLU between layers).
        lr: Adam learning rate.
        weight_decay: Adam weight decay.
        batch_size: samples per batch (the trainer reads it).
        epochs: training epochs (the trainer reads it).
        num_workers: DataLoader worker processes (the trainer reads it).

    """

    image_size: int = 64
    crop: float = 0.85  # the inverse model's (the paper's) crop
    offsets: tuple[int, ...] = (-10, 0, 10, 20)
    label: str = "person"
    color_augment: bool = True
    fusion: str = "early"
    width: int = 16
    blocks: tuple[int, ...] = (1, 1, 1, 1)
    stem: str = "small"
    head: tuple[int, ...] = (64,)
    lr: float = 1e-3
    weight_decay: float = 1e-5
    batch_size: int = 64
    epochs: int = 3
    num_workers: int = 1

    def __post_init__(self) -> None:
        object.__setattr__(self, "offsets", tuple(self.offsets))
        check_trunk_config(self)
        if not self.offsets or any(
            isinstance(o, bool) or not isinstance(o, int) for o in self.offsets
        ):
            raise ValueError(f"offsets must be one or more integers, got {self.offsets!r}")
        if self.fusion not in FUSIONS:
            raise ValueError(f"fusion must be one of {FUSIONS}, got {self.fusion!r}")
        if self.label not in CUE_LABELS:
            raise ValueError(f"label must be one of {CUE_LABELS}, got {self.label!r}")

    @property
    def crop_size(self) -> int:
        """Side of the crops the model sees (the dataset's ``crop_size``)."""
        return crop_side(self.image_size, self.crop)


PRESETS: dict[str, GripperCueConfig] = {
    # The paper's image size and ResNet stem (for a GPU); the paper has no gripper cue.
    "paper": GripperCueConfig(image_size=128, width=32, stem="resnet", epochs=10),
    # Sized for this 2-core machine: 64 px images (54 px crops), width 16, 3 epochs (about
    # 12 minutes on two placing files, one thread: see the module docstring).
    "cpu": GripperCueConfig(image_size=64, width=16, stem="small", epochs=3),
}


def preset(name: str, **overrides: Any) -> GripperCueConfig:
    """The configuration of preset ``name`` with some fields replaced.

    Raises:
        ValueError: for an unknown preset or field name (the message lists the valid ones),
            or an invalid value.

    """
    return choose_preset(PRESETS, name, overrides, "gripper-cue")


class GripperCue(AdamModel):
    """``(h_{t + o} for o in offsets) -> P(gripper open)`` at step ``t`` (see the module doc).

    :meth:`forward` returns the two logits; :meth:`predict` the two probabilities of "open"
    (the dataset's command 1) from full-size or cropped frames.
    """

    kind = "gripper_cue"
    config_class = GripperCueConfig
    val_metric = "loss"

    def __init__(self, config: GripperCueConfig) -> None:
        super().__init__(config)
        frames = len(config.offsets)
        early = config.fusion == "early"
        self.trunk = ResNetTrunk(
            config.width, config.blocks, config.stem, in_channels=3 * frames if early else 3
        )
        n_in = (1 if early else frames) * self.trunk.out_features
        layers: list[nn.Module] = []
        for n in config.head:
            layers += [nn.Linear(n_in, n), nn.ReLU(inplace=True)]
            n_in = n
        layers.append(nn.Linear(n_in, N_GRIPPERS))
        self.head = nn.Sequential(*layers)

    # ------------------------------------------------------------------ data
    def make_dataset(self, path, split: str) -> GripperCueDataset:
        """The split's :class:`~baxter_imitate.data.loaders.GripperCueDataset`.

        Raises:
            ValueError: if the file's image size is not ``config.image_size``.

        """
        config = self.config
        data = GripperCueDataset(
            path,
            split,
            offsets=config.offsets,
            crop=config.crop,
            label=config.label,
            color_augment=config.color_augment,
        )
        if data.image_size != self.config.image_size:
            raise ValueError(
                f"{path} has {data.image_size} px images but this gripper cue is configured "
                f"for image_size {self.config.image_size}: use a dataset of "
                f"{self.config.image_size} px images or set image_size={data.image_size}"
            )
        return data

    # ------------------------------------------------------------------ network
    def _frames(self, human: torch.Tensor) -> list[torch.Tensor]:
        """The frames of ``(N, 3 F, H, W)`` (or one ``(3 F, H, W)``) as ``F`` images."""
        frames = len(self.config.offsets)
        if human.dim() == 3:
            human = human[None]
        if human.dim() != 4 or human.shape[1] != 3 * frames:
            raise ValueError(
                f"human must be (N, {3 * frames}, H, W): {frames} frames (offsets "
                f"{list(self.config.offsets)}) stacked on the channel axis, got "
                f"{tuple(human.shape)}"
            )
        return list(human.split(3, dim=1))

    def forward(self, human: torch.Tensor) -> torch.Tensor:
        """Logits ``(N, 2)`` of "open" from ``(N, 3 F, C, C)`` frames at the crop size."""
        frames = self._frames(human)
        if self.config.fusion == "early":
            return self.head(self.trunk(torch.cat(frames, 1)))
        features = self.trunk(torch.cat(frames, 0))  # one shared pass for all of them
        return self.head(torch.cat(features.split(frames[0].shape[0]), 1))

    def losses(self, batch: dict, train: bool = True) -> tuple[torch.Tensor, dict]:
        """Gripper BCE of a batch; metrics ``loss``, ``gripper_mae`` and ``accuracy``."""
        logits = self(batch["human"].float())
        target = batch["target"].float().clamp(0, 1)
        loss = F.binary_cross_entropy_with_logits(logits, target)
        with torch.no_grad():
            prob = torch.sigmoid(logits.detach())
            mae = (prob - target).abs().mean()
            accuracy = ((prob > 0.5) == (target > 0.5)).float().mean()
        return loss, {
            "loss": float(loss.detach()),
            "gripper_mae": float(mae),
            "accuracy": float(accuracy),
        }

    # ------------------------------------------------------------------ inference
    def predict(self, human: torch.Tensor) -> torch.Tensor:
        """Probabilities ``(N, 2)`` that each gripper's command is "open" (1).

        Args:
            human: ``(N, 3 F, H, W)`` (or one ``(3 F, H, W)``) human frames in [-1, 1], the
                frames ``h_{t + o}`` of :attr:`GripperCueConfig.offsets` stacked on the
                channel axis, at ``image_size`` (centre-cropped like the dataset's
                evaluation crop) or already at the crop size.

        Raises:
            ValueError: for another frame count or image size (the message names those taken).

        """
        size, side = self.config.image_size, self.config.crop_size
        if human.dim() == 3:
            human = human[None]
        self._frames(human)  # checks the frame count
        h, w = human.shape[-2:]
        if h == w == size and side != size:
            o = (size - side) // 2  # the dataset's evaluation (centre) crop
            human = human[:, :, o : o + side, o : o + side]
        elif not h == w == side:
            raise ValueError(
                f"human frames are {h}x{w} px: this gripper cue takes {size}x{size} frames "
                f"(centre-cropped to {side}x{side}) or {side}x{side} crops"
            )
        device = next(self.parameters()).device
        was_training = self.training
        self.eval()
        try:
            with torch.no_grad():
                return torch.sigmoid(self(human.to(device, torch.float32)))
        finally:
            self.train(was_training)


def fit_schedule(probabilities, changes: int = 1) -> np.ndarray:
    """The 0/1 command schedule, at most ``changes`` changes per gripper, closest to the cue.

    A demo's gripper changes a few times at most (placing lets go once, picking closes
    once, stacking closes and lets go; pouring never changes), so rather than thresholding
    every step, which switches on every blip of the cue, the schedule of each gripper is
    the best fit, in summed absolute difference, among the 0/1 sequences with at most
    ``changes`` switches (a dynamic programme over steps and switches used). On a tie the
    fewer switches, then the later switch, win.

    Args:
        probabilities: ``(T, G)`` probabilities of "open" (the cue's over a whole video).
        changes: the most switches per gripper (the hierarchy passes the most its training
            data's demos made: the checkpoint's ``gripper_changes``).

    Returns:
        ``(T, G)`` float32 commands, 0 or 1.

    Raises:
        ValueError: for probabilities not ``(T, G)`` or a negative ``changes``.

    """
    p = np.asarray(probabilities, dtype=np.float64)
    if p.ndim != 2 or len(p) < 1:
        raise ValueError(f"probabilities must be (T, G), got shape {p.shape}")
    if isinstance(changes, bool) or int(changes) != changes or changes < 0:
        raise ValueError(f"changes must be a whole number >= 0, got {changes!r}")
    n, k_max = len(p), int(changes)
    out = np.empty(p.shape, np.float32)
    for g in range(p.shape[1]):
        cost = np.stack([p[:, g], 1.0 - p[:, g]], axis=1)  # (T, value): commanding 0 or 1
        # best[k, v]: the least cost of steps 0..t ending at value v after k switches
        best = np.full((k_max + 1, 2), np.inf)
        best[0] = cost[0]
        switched = np.zeros((n, k_max + 1, 2), bool)  # step t's value came by a switch
        for t in range(1, n):
            stay = best.copy()
            switch = np.full_like(best, np.inf)
            switch[1:] = best[:-1, ::-1]
            # staying wins ties: a switch moves as late as the cost allows
            switched[t] = switch < stay
            best = np.minimum(stay, switch) + cost[t]
        total = best.min(axis=1)
        k = int(np.flatnonzero(total <= total.min())[0])  # the fewest switches of the best
        v = int(np.argmin(best[k]))
        for t in range(n - 1, -1, -1):
            out[t, g] = v
            if switched[t, k, v]:
                k, v = k - 1, 1 - v
    return out


def release_step(probabilities, threshold: float = 0.5) -> int | None:
    """The first step where a gripper's "open" probability rises above ``threshold`` (a release).

    Only a rise after the gripper was closed (at or below ``threshold``) counts; ``None`` if
    there is none.
    """
    closed = False
    for t, p in enumerate(probabilities):
        if p <= threshold:
            closed = True
        elif closed:
            return t
    return None


__all__ = ["GripperCue", "GripperCueConfig", "PRESETS", "fit_schedule", "preset", "release_step"]
