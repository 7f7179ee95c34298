"""The inverse model (the paper's low-level controller): ``(s_t, s_{t+k}) -> a_{t+k}``.

A ResNet-18-style trunk, written in plain torch (no torchvision), embeds the robot's current
image ``s_t`` and the goal image ``s_{t+k}``; the trunk is **shared** (one set of weights,
both images go through it in one forward, stacked on the batch axis); the two features are
concatenated and a fully connected head outputs the action ``a_{t+k}``: the 14 arm joint
angles in radians (a raw linear output, optionally in units normalised per joint by
statistics of the train split that travel in the checkpoint as buffers) and the two gripper
commands (a sigmoid, in [0, 1]).

Paper and code (see ``shared/reference/paper.md``): ImageNet-initialised ResNet-18 shared
between ``s_t`` and ``s_{t+1}``, fully connected layers (code: 512-256-128-64-32-14) to the
14 absolute joint angles, MSE, Adam lr 1e-3 and weight decay 1e-5, random crop of 85 % of
the 128 px image. Where we differ, and why:

* **From scratch**: nothing can be downloaded here, so there are no ImageNet weights.
* **Grippers**: 16 outputs, the two gripper commands trained with binary cross-entropy
  (they are 0/1 labels) weighted by ``gripper_weight``; the joints keep the paper's MSE.
* **Target normalisation** (``normalize_targets``, on): the MSE of per-joint standardised
  targets, so the joints that move little are not drowned; metrics stay in radians.
* **Optional departures**, off in both presets like the paper: ``use_state`` (the current
  ``agent_pos_t`` into the head), ``predict_delta`` (predict ``a_{t+k} - r_t``),
  ``pool="spatial_softmax"`` (learned keypoints' image coordinates, :class:`SpatialSoftmax`).
* **Small images**: the ``cpu`` preset's 54 px crops get a 3x3 stride-2 stem and no
  max-pool (ResNet's stem would shrink them to 2 px by the last stage); ``paper`` keeps it.
* **Shared batch norm**: both images pass the trunk as one batch, so its statistics are
  those of ``s_t`` and ``s_{t+k}`` together.

The ``cpu`` preset (width 16, 4 epochs) was sized on this project's 2-core machine: about
5.5 minutes an epoch of the 64 px pour file; ``python -m baxter_imitate.policies.inverse_model
--bench`` measures the train step (the rates per width: the manual's Results page).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from torch import nn

from baxter_imitate.data import dataset as ds
from baxter_imitate.data.loaders import (
    GoalGeneratorDataset,
    InverseModelDataset,
    crop_offsets,
    crop_side,
)
from baxter_imitate.learning.model import AdamModel, LinearDecay, check_decay_epochs, choose_preset

N_JOINTS = 14  # arm joints (radians), then the two gripper entries
# gripper openings above this are open: a fully open hand reads 1.0, a hand closed on a
# cup 0.1-0.7 (measured over the pour and place datasets), an empty closed hand 0
GRIPPER_OPEN = 0.9
N_ACTION = 16
STEMS = ("small", "resnet")
POOLS = ("avg", "spatial_softmax")
STD_FLOOR = 1e-3  # radians: a joint that never moves is not blown up by its tiny std


def check_trunk_config(config, positive: tuple[str, ...] = ()) -> None:
    """Check (and normalise) the fields every config of a :class:`ResNetTrunk` model has.

    Those are ``image_size``, ``crop`` (and its ``crop_size``), ``width``, ``blocks``,
    ``stem``, ``head``, ``lr``, ``weight_decay``, ``batch_size``, ``epochs`` and
    ``num_workers``; ``positive`` names more fields that must be positive integers. Turns
    ``blocks`` and ``head`` into tuples (JSON round trips give lists), so the frozen
    dataclass stays hashable and equal to itself.

    Raises:
        ValueError: naming the first invalid field and its value.

    """
    object.__setattr__(config, "blocks", tuple(config.blocks))
    object.__setattr__(config, "head", tuple(config.head))
    for name in ("image_size", *positive, "width", "batch_size", "epochs"):
        value = getattr(config, name)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    workers = config.num_workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"num_workers must be an integer >= 0, got {workers!r}")
    if not 0 < config.crop <= 1:
        raise ValueError(f"crop must be a fraction in (0, 1], got {config.crop!r}")
    if len(config.blocks) != 4 or any(
        isinstance(b, bool) or not isinstance(b, int) or b < 1 for b in config.blocks
    ):
        raise ValueError(
            f"blocks must be 4 positive integers (BasicBlocks per stage), got {config.blocks!r}"
        )
    if any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in config.head):
        raise ValueError(f"head must be positive layer sizes, got {config.head!r}")
    if config.stem not in STEMS:
        raise ValueError(f"stem must be one of {STEMS}, got {config.stem!r}")
    if not config.lr > 0:
        raise ValueError(f"lr must be > 0, got {config.lr!r}")
    if not config.weight_decay >= 0:
        raise ValueError(f"weight_decay must be >= 0, got {config.weight_decay!r}")
    if config.crop_size < 8:
        raise ValueError(
            f"image_size {config.image_size} with crop {config.crop} gives "
            f"{config.crop_size} px crops; the trunk needs at least 8 px"
        )


@dataclasses.dataclass(frozen=True)
class InverseModelConfig:
    """Every hyperparameter of the inverse model (ours, then the paper's in the comment).

    Attributes:
        image_size: side of the dataset images the model is trained on.
        crop: side fraction of the training crop (random in training, centred otherwise).
        k: step offset from ``s_t`` to the goal image ``s_{t+k}``, in dataset steps.
        width: channels of the trunk's first stage (stages: w, 2w, 4w, 8w).
        blocks: BasicBlocks per stage (four stages).
        pool: how the trunk turns its last feature map into a vector: ``"avg"`` (global
            average pool, ResNet's and the paper's) or ``"spatial_softmax"`` (the expected
            image coordinates of learned keypoints, :class:`SpatialSoftmax`; our departure,
            for where things are rather than what they are).
        stem: ``"small"`` (3x3 stride-2 conv, no max-pool, for small crops) or
            ``"resnet"`` (7x7 stride-2 conv and 3x3 stride-2 max-pool).
        head: hidden sizes of the fully connected head (ReLU between layers).
        use_state: also feed the observation ``agent_pos_t`` (16 values) into the head.
        predict_delta: predict the joint change ``a_{t+k} - r_t`` (gripper stays absolute).
        normalize_targets: standardise joint targets (and the state input) per value with
            train-split statistics stored as buffers.
        gripper_weight: weight of the gripper commands' BCE relative to the joint MSE.
        gripper_change_weight: BCE weight of the samples whose command changes the
            gripper's state (a command to open while ``agent_pos_t`` shows it closed, or
            the reverse; open is an opening above :data:`GRIPPER_OPEN`), relative to the
            others (our departure: a placing demo has one release, about 10 of its 190
            samples, and at weight 1 the model mostly learns "keep the gripper as it is").
            Measured on placing (docs/results.md, "Where it stands"): weights 4 and 20 made it open
            early, not drop more; the measured models keep 1.
        goal_generator: a goal-generator checkpoint (same ``k`` and image size), frozen
            during training: the goal image of every sample is the one *it* imagines from
            the sample's human frames (its own inputs and pairing: ``from_start``,
            ``human_align``), not the recorded ``s_{t+k}`` (our departure: the low level
            learns to read the goals the hierarchy will give it, blur and colour noise
            included, rather than perfect ones). Read only for training; the checkpoint
            keeps the inverse model alone. Empty: the recorded frames (the paper's).
        lr: Adam learning rate.
        weight_decay: Adam weight decay.
        batch_size: samples per batch (the trainer reads it).
        epochs: training epochs (the trainer reads it).
        decay_epochs: the last epochs over which the learning rate falls linearly to
            ``lr / (decay_epochs + 1)`` (:class:`~baxter_imitate.learning.model.LinearDecay`,
            the goal generator's rule; 0: constant, the paper's).
        num_workers: DataLoader worker processes (the trainer reads it).

    """

    image_size: int = 64  # paper 128
    crop: float = 0.85  # paper 0.85
    k: int = 1  # paper 1 (s_t, s_{t+1}) -> r_{t+1}
    width: int = 16  # paper 64 (ResNet-18)
    blocks: tuple[int, ...] = (2, 2, 2, 2)  # paper (2, 2, 2, 2) (ResNet-18)
    stem: str = "small"  # paper "resnet" (7x7/2 conv + max-pool)
    pool: str = "avg"  # paper "avg" (ResNet-18's global average pool)
    head: tuple[int, ...] = (256, 128)  # paper code 512-256-128-64-32
    use_state: bool = False  # paper False
    predict_delta: bool = False  # paper False (absolute joint angles)
    normalize_targets: bool = True  # paper False
    gripper_weight: float = 1.0  # paper: no gripper output
    gripper_change_weight: float = 1.0  # paper: none; > 1 weighs the release (ours)
    goal_generator: str = ""  # paper: recorded goals; a frozen generator's goals (ours)
    lr: float = 1e-3  # paper 1e-3
    weight_decay: float = 1e-5  # paper 1e-5
    batch_size: int = 64  # paper: not given (pix2pix code uses 1 for the generator)
    epochs: int = 4  # paper: not given
    decay_epochs: int = 0  # paper: none (constant lr)
    num_workers: int = 1  # not a paper setting

    def __post_init__(self) -> None:
        check_trunk_config(self, positive=("k",))
        check_decay_epochs(self)
        if self.pool not in POOLS:
            raise ValueError(f"pool must be one of {POOLS}, got {self.pool!r}")
        if not self.gripper_weight >= 0:
            raise ValueError(f"gripper_weight must be >= 0, got {self.gripper_weight!r}")
        if not self.gripper_change_weight > 0:
            raise ValueError(
                f"gripper_change_weight must be > 0, got {self.gripper_change_weight!r}"
            )

    @property
    def crop_size(self) -> int:
        """Side of the crops the model sees (the dataset's ``crop_size``)."""
        return crop_side(self.image_size, self.crop)


PRESETS: dict[str, InverseModelConfig] = {
    # The paper's network from scratch: 128 px images, 109 px crops, ResNet-18 at full width.
    "paper": InverseModelConfig(
        image_size=128, width=64, stem="resnet", head=(512, 256, 128, 64, 32), epochs=30
    ),
    # Sized for this 2-core machine: 64 px images (54 px crops), width 16, 4 epochs in about
    # 20 minutes (see the module docstring for the measured rates).
    "cpu": InverseModelConfig(image_size=64, width=16, stem="small", head=(256, 128), epochs=4),
}


def preset(name: str, **overrides: Any) -> InverseModelConfig:
    """The configuration of preset ``name`` with some fields replaced.

    Raises:
        ValueError: for an unknown preset or field name (the message lists the valid ones),
            or an invalid value.

    """
    return choose_preset(PRESETS, name, overrides, "inverse-model")


# ---------------------------------------------------------------------------- network
def _bn(channels: int) -> nn.BatchNorm2d:
    return nn.BatchNorm2d(channels)


class BasicBlock(nn.Module):
    """ResNet's basic block: two 3x3 convs with batch norm, ReLU, identity or projection skip.

    Args:
        cin: input channels.
        cout: output channels.
        stride: stride of the first conv (and of the projection).

    """

    def __init__(self, cin: int, cout: int, stride: int = 1) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = _bn(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = _bn(cout)
        self.shortcut: nn.Module = nn.Identity()
        if stride != 1 or cin != cout:
            self.shortcut = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), _bn(cout))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``relu(bn(conv(relu(bn(conv(x))))) + shortcut(x))``."""
        y = F.relu(self.bn1(self.conv1(x)), inplace=True)
        y = self.bn2(self.conv2(y))
        return F.relu(y + self.shortcut(x), inplace=True)


class SpatialSoftmax(nn.Module):
    """Learned keypoints of a feature map: ``(N, C, H, W) -> (N, 2 keypoints)``.

    A 1x1 convolution makes ``keypoints`` maps; a softmax over each map's positions (with a
    learned temperature) weighs a grid of image coordinates in [-1, 1], and the output is
    each keypoint's expected ``(x, y)`` (Levine et al. 2016's spatial soft-argmax, as in
    robomimic and LeRobot's visual encoders). Unlike an average pool it keeps *where* a
    feature is, to a fraction of a cell.

    Args:
        channels: channels of the input map.
        keypoints: number of keypoints.

    """

    def __init__(self, channels: int, keypoints: int) -> None:
        super().__init__()
        self.keypoints = nn.Conv2d(channels, keypoints, 1)
        self.log_temperature = nn.Parameter(torch.zeros(()))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(N, C, H, W)`` features -> ``(N, 2 keypoints)`` coordinates, ``x`` then ``y``."""
        maps = self.keypoints(x)
        n, k, h, w = maps.shape
        attention = torch.softmax(maps.flatten(2) / self.log_temperature.exp(), dim=-1)
        ys, xs = torch.meshgrid(
            torch.linspace(-1, 1, h, device=x.device, dtype=x.dtype),
            torch.linspace(-1, 1, w, device=x.device, dtype=x.dtype),
            indexing="ij",
        )
        grid = torch.stack([xs.flatten(), ys.flatten()], dim=-1)  # (H W, 2)
        return (attention @ grid).reshape(n, 2 * k)


class ResNetTrunk(nn.Module):
    """A ResNet-18-style image encoder: stem, four stages, a pool.

    Stages have ``width, 2 width, 4 width, 8 width`` channels, stride 2 from the second;
    the output is an ``8 width`` feature per image: the global average of the last stage
    (``pool="avg"``) or the ``(x, y)`` of ``4 width`` learned keypoints
    (``"spatial_softmax"``, :class:`SpatialSoftmax`).

    Args:
        width: channels of the first stage.
        blocks: BasicBlocks per stage.
        stem: ``"small"`` or ``"resnet"`` (see :class:`InverseModelConfig`).
        in_channels: channels of the input images (3; more for frames stacked on the
            channel axis).
        pool: ``"avg"`` or ``"spatial_softmax"``.

    """

    def __init__(
        self,
        width: int,
        blocks: tuple[int, ...],
        stem: str = "small",
        in_channels: int = 3,
        pool: str = "avg",
    ) -> None:
        super().__init__()
        if stem == "resnet":
            self.stem = nn.Sequential(
                nn.Conv2d(in_channels, width, 7, 2, 3, bias=False),
                _bn(width),
                nn.ReLU(inplace=True),
                nn.MaxPool2d(3, 2, 1),
            )
        else:
            self.stem = nn.Sequential(
                nn.Conv2d(in_channels, width, 3, 2, 1, bias=False),
                _bn(width),
                nn.ReLU(inplace=True),
            )
        stages, cin = [], width
        for i, n in enumerate(blocks):
            cout = width * 2**i
            layers = [BasicBlock(cin, cout, 1 if i == 0 else 2)]
            layers += [BasicBlock(cout, cout) for _ in range(n - 1)]
            stages.append(nn.Sequential(*layers))
            cin = cout
        self.stages = nn.Sequential(*stages)
        self.out_features = cin
        self.pool = SpatialSoftmax(cin, cin // 2) if pool == "spatial_softmax" else None
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")
        for m in self.modules():  # zero-init the last BN of each block (residuals start at 0)
            if isinstance(m, BasicBlock):
                nn.init.zeros_(m.bn2.weight)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(N, in_channels, H, W)`` images -> ``(N, 8 width)`` features."""
        maps = self.stages(self.stem(x))
        return maps.mean(dim=(2, 3)) if self.pool is None else self.pool(maps)


# ---------------------------------------------------------------------------- model
class InverseModel(LinearDecay, AdamModel):
    """The paper's inverse model: ``(s_t, s_{t+k}[, r_t]) -> a_{t+k}`` (see the module doc).

    :meth:`forward` returns raw outputs (joints in the normalised units of the loss,
    gripper logits); :meth:`predict` returns actions (joints in radians, gripper commands in
    [0, 1]) from full-size or cropped images.

    Buffers (in the ``state_dict``, so checkpoints carry them): ``target_mean`` and
    ``target_std`` (14 values, of the absolute joint targets or of their change from ``r_t``
    with ``predict_delta``), ``state_mean`` and ``state_std`` (16 values of ``agent_pos_t``)
    and ``normalizer_fitted``. :meth:`make_dataset` fits them on the train split the first
    time (when ``normalize_targets``); :meth:`fit_normalizer` does it explicitly.
    """

    kind = "inverse_model"
    config_class = InverseModelConfig
    val_metric = "joint_rmse"

    def __init__(self, config: InverseModelConfig, images: int = 2) -> None:
        # images: how many images of a sample share the trunk (2: s_t and s_{t+k}); the
        # end-to-end baseline reuses this model with its human frames and s_t
        super().__init__(config)
        self.trunk = ResNetTrunk(config.width, config.blocks, config.stem, pool=config.pool)
        n_in = images * self.trunk.out_features + (N_ACTION if config.use_state else 0)
        layers: list[nn.Module] = []
        for n in config.head:
            layers += [nn.Linear(n_in, n), nn.ReLU(inplace=True)]
            n_in = n
        layers.append(nn.Linear(n_in, N_ACTION))
        self.head = nn.Sequential(*layers)
        self.register_buffer("target_mean", torch.zeros(N_JOINTS))
        self.register_buffer("target_std", torch.ones(N_JOINTS))
        self.register_buffer("state_mean", torch.zeros(N_ACTION))
        self.register_buffer("state_std", torch.ones(N_ACTION))
        self.register_buffer("normalizer_fitted", torch.tensor(False))
        # the frozen goal generator of config.goal_generator: kept out of the module tree
        # so it is neither trained, moved with .to() nor saved in this model's checkpoints
        self.__dict__["_goal_source"] = None

    def goal_source(self):
        """The frozen goal generator of ``config.goal_generator`` (loaded once), or ``None``.

        Raises:
            CheckpointError: a missing file or a checkpoint of another kind.
            ValueError: a generator of another ``k`` or image size, or a CycleGAN.

        """
        path = getattr(self.config, "goal_generator", "")  # the end-to-end config has none
        if not path:
            return None
        source = self.__dict__["_goal_source"]
        if source is None:
            from baxter_imitate.policies.goal_generator import GoalGenerator
            from baxter_imitate.policies.hierarchy import load_goal_generator

            source = load_goal_generator(path)
            if not isinstance(source, GoalGenerator):
                raise ValueError(
                    f"goal_generator {path} is a {source.kind!r} checkpoint: the inverse model "
                    f"trains on the goals of a {GoalGenerator.kind!r} one"
                )
            gc, c = source.config, self.config
            if (gc.k, gc.image_size) != (c.k, c.image_size):
                raise ValueError(
                    f"goal generator {path} imagines goals k={gc.k} steps ahead at "
                    f"{gc.image_size} px; this {self._label} reads them k={c.k} ahead at "
                    f"{c.image_size} px: set k={gc.k} and image_size={gc.image_size}, or use "
                    "a generator trained that way"
                )
            source.requires_grad_(False)
            self.__dict__["_goal_source"] = source.eval()
        return source.to(self.target_mean.device)

    # ------------------------------------------------------------------ data
    def make_dataset(self, path, split: str) -> InverseModelDataset:
        """The split's :class:`InverseModelDataset` (``k`` and ``crop`` of the config).

        For ``split == "train"``, fits the normaliser if it is not fitted yet.

        Raises:
            ValueError: if the file's image size is not ``config.image_size``.

        """
        return self.make_datasets([path], split)

    def make_datasets(self, paths, split: str) -> torch.utils.data.Dataset:
        """:meth:`make_dataset` over several files, concatenated; the normaliser sees them all."""
        parts = []
        for path in paths:
            data = self._dataset(path, split)
            if data.image_size != self.config.image_size:
                raise ValueError(
                    f"{path} has {data.image_size} px images but this {self._label} is "
                    f"configured for image_size {self.config.image_size}: use a dataset of "
                    f"{self.config.image_size} px images or set image_size={data.image_size}"
                )
            parts.append(data)
        if split == "train" and self.config.normalize_targets and not self.normalizer_fitted:
            self.fit_normalizer(parts)
        return parts[0] if len(parts) == 1 else torch.utils.data.ConcatDataset(parts)

    def _dataset(self, path, split: str):
        """One file's dataset of this model's samples (a subclass with other inputs overrides).

        With ``goal_generator``: :class:`GeneratedGoalSamples` of that generator's inputs.
        """
        source = self.goal_source()
        if source is None:
            return InverseModelDataset(path, split, k=self.config.k, crop=self.config.crop)
        g = source.config
        return GeneratedGoalSamples(
            GoalGeneratorDataset(
                path,
                split,
                k=g.k,
                human_context=g.human_context,
                augment=False,
                from_start=g.from_start,
                human_align=g.human_align,
            )
        )

    def fit_normalizer(self, dataset) -> None:
        """Set the normalisation buffers from every sample's labels (no images are read).

        ``dataset`` is one dataset or a list of them (several files); uses their split, demos
        and ``horizon`` (``k``); a no-op apart from the ``normalizer_fitted`` flag when
        ``normalize_targets`` is off.
        """
        if not self.config.normalize_targets:
            self.normalizer_fitted.fill_(True)
            return
        datasets = dataset if isinstance(dataset, list | tuple) else [dataset]
        targets, states = [], []
        for dataset in datasets:
            with h5py.File(Path(dataset.path), "r") as f:
                group = ds.split_group(f, dataset.split)
                for d, name in enumerate(dataset.demo_names):
                    t = dataset.index[dataset.index[:, 0] == d, 1]
                    if len(t) == 0:
                        continue
                    actions = group[name]["robot/actions"][()]
                    agent_pos = group[name]["robot/agent_pos"][()]
                    targets.append(actions[t + dataset.horizon])
                    states.append(agent_pos[t])
        if not targets:
            names = ", ".join(str(d.path) for d in datasets)
            raise ValueError(f"{names} split {datasets[0].split!r} has no samples")
        target = np.concatenate(targets).astype(np.float64)
        state = np.concatenate(states).astype(np.float64)
        joints = target[:, :N_JOINTS]
        if self.config.predict_delta:
            joints = joints - state[:, :N_JOINTS]

        def put(buffer: torch.Tensor, values: np.ndarray) -> None:
            buffer.copy_(torch.as_tensor(values, dtype=buffer.dtype))

        put(self.target_mean, joints.mean(0))
        put(self.target_std, np.maximum(joints.std(0), STD_FLOOR))
        put(self.state_mean, state.mean(0))
        put(self.state_std, np.maximum(state.std(0), STD_FLOOR))
        self.normalizer_fitted.fill_(True)

    # ------------------------------------------------------------------ network
    def forward(
        self, robot_t: torch.Tensor, goal: torch.Tensor, agent_pos: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Raw outputs ``(N, 16)``: normalised joints (or joint changes), gripper logits.

        Args:
            robot_t: ``(N, 3, C, C)`` current images in [-1, 1] at the crop size.
            goal: ``(N, 3, C, C)`` goal images, the same shape.
            agent_pos: ``(N, 16)`` observations ``r_t`` (needed with ``use_state``).

        """
        if robot_t.shape != goal.shape:
            raise ValueError(
                f"robot_t and goal images differ in shape: {tuple(robot_t.shape)} vs "
                f"{tuple(goal.shape)}"
            )
        return self._head_on([robot_t, goal], agent_pos)

    def _head_on(self, images: list[torch.Tensor], agent_pos: torch.Tensor | None):
        """Raw outputs from same-shape images that share the trunk, features concatenated."""
        n = images[0].shape[0]
        features = self.trunk(torch.cat(images, 0))  # one shared pass for all of them
        x = torch.cat(features.split(n), 1)
        if self.config.use_state:
            if agent_pos is None:
                raise ValueError(f"this {self._label} has use_state: it needs agent_pos")
            x = torch.cat([x, (agent_pos.to(x.dtype) - self.state_mean) / self.state_std], 1)
        return self.head(x)

    def _raw(self, batch: dict, agent_pos: torch.Tensor) -> torch.Tensor:
        """The raw outputs of a training batch (a subclass with other inputs overrides).

        A batch of :class:`GeneratedGoalSamples` has its goals imagined here by the frozen
        generator from the full frames, then both images cropped as the recorded ones are
        (random in training, centred otherwise).
        """
        if "generator_input" not in batch:
            return self(batch["robot_t"], batch["robot_tk"], agent_pos)
        with torch.no_grad():
            goal = self.goal_source().generate(batch["generator_input"])
        robot_t = batch["robot_t"].to(goal)
        if not self.training:
            robot_t, goal = self._to_crop(robot_t, "robot_t"), self._to_crop(goal, "goal")
            return self(robot_t, goal, agent_pos)
        return self(*self._random_crops(robot_t, goal), agent_pos)

    def _random_crops(self, robot_t: torch.Tensor, goal: torch.Tensor):
        """One random crop per sample, the same in both full-size images (torch's generator)."""
        size, side = self.config.image_size, self.config.crop_size
        robot_t = self._full_size(robot_t, "robot_t", "a random crop")
        goal = self._full_size(goal, "goal", "a random crop")
        offsets = torch.randint(0, size - side + 1, (len(goal), 2)).tolist()
        pairs = [
            (r[:, y : y + side, x : x + side], g[:, y : y + side, x : x + side])
            for r, g, (y, x) in zip(robot_t, goal, offsets, strict=True)
        ]
        return tuple(torch.stack(images) for images in zip(*pairs, strict=True))

    @property
    def _label(self) -> str:
        return self.kind.replace("_", " ")  # "inverse model", in messages

    def _needs_pos(self) -> bool:
        return self.config.use_state or self.config.predict_delta

    def _decode_joints(self, raw: torch.Tensor, agent_pos: torch.Tensor | None) -> torch.Tensor:
        """Joint angles in radians from the raw joint outputs."""
        joints = raw[:, :N_JOINTS] * self.target_std + self.target_mean
        if self.config.predict_delta:
            joints = joints + agent_pos[:, :N_JOINTS].to(joints.dtype)
        return joints

    def _encode_joints(self, target: torch.Tensor, agent_pos: torch.Tensor) -> torch.Tensor:
        """The joint targets in the units of the raw output."""
        joints = target[:, :N_JOINTS]
        if self.config.predict_delta:
            joints = joints - agent_pos[:, :N_JOINTS]
        return (joints - self.target_mean) / self.target_std

    def losses(self, batch: dict, train: bool = True) -> tuple[torch.Tensor, dict]:
        """Joint MSE + ``gripper_weight`` x gripper BCE of a batch (see :meth:`_loss_of`).

        The metrics: ``loss``, ``joint_rmse`` (radians, over the batch's 14 joints) and
        ``gripper_mae`` (mean absolute error of the gripper commands). One Adam (the paper's
        lr 1e-3 and weight decay 1e-5) minimises it.
        """
        agent_pos = batch["agent_pos_t"].float()
        return self._loss_of(self._raw(batch, agent_pos), batch["target"].float(), agent_pos)

    def action_loss(
        self,
        robot_t: torch.Tensor,
        goal: torch.Tensor,
        agent_pos: torch.Tensor,
        target,
        random_crop: bool = False,
    ) -> torch.Tensor:
        """The training loss of the actions this model reads from ``(robot_t, goal)``.

        Differentiable in the images (the goal generator's ``inverse_weight`` term backs
        through a frozen inverse model with it); images are taken as :meth:`predict`
        takes them, in whatever train/eval mode the model is in.

        Args:
            robot_t: ``(N, 3, H, W)`` current images in [-1, 1].
            goal: ``(N, 3, H, W)`` goal images.
            agent_pos: ``(N, 16)`` observations ``r_t``.
            target: ``(N, 16)`` action labels ``a_{t+k}``.
            random_crop: read each sample at a random crop (the same in both images, drawn
                from torch's generator, as in this model's training) instead of the centre
                crop; needs full-size images.

        """
        if random_crop:
            robot_t, goal = self._random_crops(robot_t, goal)
        robot_t, goal = self._to_crop(robot_t, "robot_t"), self._to_crop(goal, "goal")
        agent_pos = agent_pos.float()
        return self._loss_of(self(robot_t, goal, agent_pos), target.float(), agent_pos)[0]

    def _loss_of(self, raw, target, agent_pos) -> tuple[torch.Tensor, dict]:
        """Joint MSE (normalised units) + ``gripper_weight`` x gripper BCE, and the metrics."""
        joint_loss = F.mse_loss(raw[:, :N_JOINTS], self._encode_joints(target, agent_pos))
        logits = raw[:, N_JOINTS:]
        grip_target = target[:, N_JOINTS:].clamp(0, 1)
        weight = None
        if self.config.gripper_change_weight != 1:
            change = (grip_target > 0.5) != (agent_pos[:, N_JOINTS:] > GRIPPER_OPEN)
            weight = 1 + (self.config.gripper_change_weight - 1) * change.to(grip_target.dtype)
        grip_loss = F.binary_cross_entropy_with_logits(logits, grip_target, weight=weight)
        loss = joint_loss + self.config.gripper_weight * grip_loss
        with torch.no_grad():
            joints = self._decode_joints(raw.detach(), agent_pos)
            mse = F.mse_loss(joints, target[:, :N_JOINTS])
            mae = (torch.sigmoid(logits.detach()) - grip_target).abs().mean()
        return loss, {
            "loss": float(loss.detach()),
            "joint_rmse": math.sqrt(float(mse)),
            "gripper_mae": float(mae),
        }

    # ------------------------------------------------------------------ contract
    def val_step(self, batch: dict) -> dict:
        """:meth:`losses`' metrics and ``joint_rmse_deg``, the joint RMSE in degrees."""
        out = super().val_step(batch)
        out["joint_rmse_deg"] = math.degrees(out["joint_rmse"])
        return out

    # ------------------------------------------------------------------ inference
    @staticmethod
    def _batch(images: torch.Tensor, name: str) -> torch.Tensor:
        """``images`` as ``(N, 3, H, W)`` (one ``(3, H, W)`` image becomes a batch of one)."""
        if images.dim() == 3:
            images = images[None]
        if images.dim() != 4 or images.shape[1] != 3:
            raise ValueError(
                f"{name} must be (N, 3, H, W) images in [-1, 1], got {tuple(images.shape)}"
            )
        return images

    def _full_size(self, images: torch.Tensor, name: str, purpose: str) -> torch.Tensor:
        """:meth:`_batch`, refused unless the images are full size (``purpose`` crops them)."""
        images, size = self._batch(images, name), self.config.image_size
        if tuple(images.shape[-2:]) != (size, size):
            raise ValueError(
                f"{name} is {tuple(images.shape[-2:])} px: {purpose} takes the full "
                f"{size}x{size} images"
            )
        return images

    def _to_crop(self, images: torch.Tensor, name: str) -> torch.Tensor:
        size, side = self.config.image_size, self.config.crop_size
        images = self._batch(images, name)
        h, w = images.shape[-2:]
        if h == w == side:
            return images
        if h == w == size:
            top, left = crop_offsets(size - side, 1)[0]  # the datasets' evaluation crop
            return images[:, :, top : top + side, left : left + side]
        raise ValueError(
            f"{name} is {h}x{w} px: this {self._label} takes {size}x{size} images (centre-"
            f"cropped to {side}x{side}) or {side}x{side} crops"
        )

    def predict(
        self,
        robot_t: torch.Tensor,
        goal: torch.Tensor,
        agent_pos: torch.Tensor | None = None,
        crops: int = 1,
    ) -> torch.Tensor:
        """Actions ``(N, 16)``: 14 joint targets in radians, 2 gripper commands in [0, 1].

        Args:
            robot_t: current images ``(N, 3, H, W)`` (or one ``(3, H, W)``) in [-1, 1],
                either at ``image_size`` (centre-cropped like the dataset's evaluation crop)
                or already at the crop size.
            goal: goal images ``s_{t+k}``, the same way.
            agent_pos: observations ``r_t`` ``(N, 16)``; needed with ``use_state`` or
                ``predict_delta``.
            crops: how many crop positions (:func:`crop_offsets`) the actions are averaged
                over, the same position in both images as in training (test-time
                augmentation); 1 is the centre crop alone. Needs full-size images.

        Raises:
            ValueError: for images of another size (the message names the sizes taken), a
                missing ``agent_pos`` or a ``crops`` that :func:`crop_offsets` does not take.

        """
        if crops == 1:
            robot_t, goal = self._to_crop(robot_t, "robot_t"), self._to_crop(goal, "goal")
            return self._act([robot_t, goal], agent_pos)
        size, side = self.config.image_size, self.config.crop_size
        offsets = crop_offsets(size - side, crops)
        purpose = f"averaging over {crops} crops"
        full = [
            self._full_size(robot_t, "robot_t", purpose),
            self._full_size(goal, "goal", purpose),
        ]
        n = len(full[0])
        cut = [
            torch.cat([x[:, :, top : top + side, left : left + side] for top, left in offsets])
            for x in full
        ]
        if agent_pos is not None:
            pos = torch.as_tensor(agent_pos, dtype=torch.float32).reshape(-1, N_ACTION)
            agent_pos = pos.repeat(len(offsets), 1)
        actions = self._act(cut, agent_pos)
        return actions.reshape(len(offsets), n, N_ACTION).mean(0)

    def _act(self, images: list[torch.Tensor], agent_pos) -> torch.Tensor:
        """:meth:`predict` on cropped images that share the trunk (see :meth:`_head_on`)."""
        if agent_pos is None and self._needs_pos():
            raise ValueError(
                f"this {self._label} has use_state or predict_delta: predict needs agent_pos"
            )
        device = self.target_mean.device
        images = [x.to(device, torch.float32) for x in images]
        if agent_pos is not None:
            agent_pos = torch.as_tensor(agent_pos, dtype=torch.float32, device=device)
            agent_pos = agent_pos.reshape(-1, N_ACTION)
        was_training = self.training
        self.eval()
        try:
            with torch.no_grad():
                raw = self._head_on(images, agent_pos)
                joints = self._decode_joints(raw, agent_pos)
                return torch.cat([joints, torch.sigmoid(raw[:, N_JOINTS:])], 1)
        finally:
            self.train(was_training)


class GeneratedGoalSamples(torch.utils.data.Dataset):
    """A goal generator's samples, laid out for an inverse model that reads imagined goals.

    Items: ``robot_t`` (the full frame, cropped with its goal once the goal is imagined),
    ``generator_input`` (the generator's ``input``), ``agent_pos_t``, ``target`` (the action
    label ``a_{t+k}``), ``demo``, ``t``. The index, split and ``horizon`` are the wrapped
    :class:`~baxter_imitate.data.loaders.GoalGeneratorDataset`'s (the normaliser reads them).
    """

    def __init__(self, samples: GoalGeneratorDataset) -> None:
        self.samples = samples
        for name in ("path", "split", "demo_names", "index", "horizon", "image_size", "task"):
            setattr(self, name, getattr(samples, name))

    def __len__(self) -> int:
        return len(self.samples)

    def __getitem__(self, i: int) -> dict:
        item = self.samples[i]
        return {
            "robot_t": item["robot_t"],
            "generator_input": item["input"],
            "agent_pos_t": item["agent_pos_t"],
            "target": item["action_tk"],
            "demo": item["demo"],
            "t": item["t"],
        }


# ---------------------------------------------------------------------------- benchmark
def bench(widths=(16, 24, 32), crop: int = 54, batch: int = 64, steps: int = 6) -> list[dict]:
    """Train-step samples/s on random batches of ``crop`` px crops for each trunk width.

    Runs on the current torch thread count. ``samples_per_cpu_s`` (samples per second of
    this process's CPU time) is the rate a quiet core would give; with one thread it does not
    depend on what else the machine runs, unlike the wall-clock rates.
    """
    rows = []
    for width in widths:
        torch.manual_seed(0)
        model = InverseModel(InverseModelConfig(image_size=crop, crop=1.0, width=width))
        opts = model.configure_optimizers()
        b = {
            "robot_t": torch.rand(batch, 3, crop, crop) * 2 - 1,
            "robot_tk": torch.rand(batch, 3, crop, crop) * 2 - 1,
            "agent_pos_t": torch.rand(batch, 16),
            "target": torch.rand(batch, 16),
        }
        model.train()
        model.train_step(b, opts)  # warm-up
        times, cpu = [], []
        for _ in range(steps):
            start, start_cpu = time.perf_counter(), time.process_time()
            model.train_step(b, opts)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        best, median = min(times), float(np.median(times))
        rows.append(
            {
                "width": width,
                "params": sum(p.numel() for p in model.parameters()),
                "samples_per_s_median": batch / median,
                "samples_per_s_best": batch / best,
                "samples_per_cpu_s": batch / float(np.median(cpu)),
            }
        )
    return rows


def _main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description="inverse-model train-step benchmark")
    parser.add_argument("--bench", action="store_true", help="measure train-step samples/s")
    parser.add_argument("--widths", type=int, nargs="+", default=[16, 24, 32])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=6)
    args = parser.parse_args(argv)
    if not args.bench:
        parser.print_help()
        return 0
    torch.set_num_threads(args.threads)
    for row in bench(tuple(args.widths), steps=args.steps):
        print(
            f"width {row['width']:3d}  params {row['params'] / 1e6:5.2f} M  "
            f"{row['samples_per_s_median']:7.1f} samples/s median, "
            f"{row['samples_per_s_best']:7.1f} best, {row['samples_per_cpu_s']:7.1f} per CPU-s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
