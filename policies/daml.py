"""DAML as a baseline: a policy that adapts to one human video with a learned loss.

Yu et al. 2018, *One-Shot Imitation from Observing Humans via Domain-Adaptive
Meta-Learning*, the paper's comparison row (Table 2: 11.84 degrees joint RMSE on pouring;
Table 4: 25 % reaches, 15 % pours). DAML meta-learns two things together:

* a **policy** ``pi_theta(s_t, r_t) -> a_{t+k}`` (the published architecture, see
  ``shared/reference/paper.md``): 4 conv layers (16 filters, 5x5, stride 2, layer norm) with
  a learned *image bias*, a spatial soft-argmax (32 features), the robot state and a learned
  20-d *bias* vector, then 3 fully connected layers of 200 to the 16-value action;
* a **temporal adaptation loss** ``L_phi``: temporal convolutions over the policy's last
  hidden activations on the human video, whose mean square is the loss. It needs no action
  labels, which a human video does not have.

**Meta-training** is second order, in plain PyTorch: per demo, the inner step
``theta' = theta - alpha * clip(grad_theta L_phi(theta; human video), -10, 10)``
(:func:`torch.func.functional_call`, ``torch.autograd.grad(..., create_graph=True)``), then
behaviour cloning of the paired robot demo under ``theta'``; one Adam step updates ``theta``
and ``phi``, which gets its gradient only through the inner step's graph (a first-order
approximation would leave the learned loss untrained). **At test time** :class:`DAMLPolicy`
runs the inner step in ``reset`` on the episode's human video.

Where we differ, each a field of :class:`DAMLConfig`: the **action** is the env's (joints
standardised and optionally predicted as a change, like the inverse model's; gripper logits
with binary cross-entropy); the **human video has no robot state**, so its frames get the
train split's mean state; the inner loss sees **subsampled** video frames and the outer loss
a random batch of the demo's steps (``human_frames``, ``robot_steps``), so a CPU step stays
cheap. Presets: ``paper`` (128 px, whole videos) and ``cpu`` (64 px, subsampled; its measured
rates in :class:`DAMLConfig`).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from baxter_imitate.policies.hierarchy import _resize, default_human_rate
from torch import nn
from torch.func import functional_call

from baxter_imitate.data import dataset as ds
from baxter_imitate.data.loaders import _frames, _PairedDataset, to_array
from baxter_imitate.learning.checkpoint import load_checkpoint
from baxter_imitate.learning.model import AdamModel, choose_preset
from baxter_imitate.policy import Policy

N_JOINTS = 14  # arm joints (radians), then the two gripper entries
N_ACTION = 16
STD_FLOOR = 1e-3  # radians: a joint that never moves is not blown up by its tiny std


@dataclasses.dataclass(frozen=True)
class DAMLConfig:
    """Every hyperparameter of DAML (ours, then DAML's in the ``# paper`` comment).

    **The meta-learning settings used**: ``inner_steps`` = 1 inner gradient step (paper 1; 5
    in some of its settings), ``inner_lr`` = 0.01 (paper 0.01) with each gradient entry
    clipped to +-10 (paper 10), and a meta-batch (``batch_size``) of 8 demos per Adam step
    in the ``cpu`` preset (paper: a meta-batch of tasks, its size not stated in
    ``paper.md``; our ``paper`` preset uses 16). Each demo of a meta-batch is one task:
    ``human_frames`` of its human video for the inner step, ``robot_steps`` of its robot
    demo for the outer loss.

    The ``cpu`` preset (64 px, 40 human frames, 20 robot steps, meta-batch 8, 50 epochs of
    the 230 train demos: 28 meta-steps an epoch, 1,400 in all) was sized on this project's
    2-core machine (torch 2.13 CPU, ``OMP_WAIT_POLICY=PASSIVE``): a meta-step (8 inner
    steps with their double backward, 8 x 60 images) costs **1.25 CPU-seconds on one
    thread** (0.7-1.1 s with 20 human frames), and the second order makes it about 6 times
    a plain behaviour-cloning step. 1,400 steps are ~29 minutes of one quiet core, plus ~3 s
    of validation an epoch (29 demos, first-order adaptation): about 32 minutes, or less on
    two threads. The machine was never quiet (load 5-12 from other jobs): there a trainer
    run took 5-6 s a meta-step of wall time, so on a loaded machine expect two hours or
    more; the budget assumes the machine to itself, as the other presets do.

    Attributes:
        image_size: side of the dataset images the model is trained on.
        filters: channels of every conv layer.
        kernel: conv kernel side.
        strides: stride of each conv layer (their number is the number of layers).
        image_bias_channels: learned constant image channels concatenated to the input.
        bias_dim: size of the learned bias vector concatenated with the features and state.
        hidden: sizes of the fully connected layers (ReLU after each) before the output.
        adapt_filters: channels of the adaptation loss's temporal convolutions.
        adapt_kernel: kernel length (frames) of its two temporal convolutions.
        inner_steps: gradient steps of the adaptation on the human video.
        inner_lr: step size ``alpha`` of the inner steps.
        inner_clip: each inner gradient entry is clipped to ``[-inner_clip, inner_clip]``.
        human_frames: evenly spaced human frames the adaptation loss sees.
        robot_steps: robot demo steps of the outer (behaviour cloning) loss per task.
        k: the action label ``a_{t+k}`` is the target from step ``t``.
        predict_delta: predict the joint change ``a_{t+k} - r_t`` (grippers stay absolute).
        normalize_targets: standardise the joint targets and the state per value with
            train-split statistics stored as buffers.
        gripper_weight: weight of the gripper commands' BCE relative to the joint MSE.
        lr: Adam learning rate (theta and phi).
        weight_decay: Adam weight decay.
        batch_size: the meta-batch: demos (tasks) per step (the trainer reads it).
        epochs: passes over the train split's demos (the trainer reads it).
        num_workers: DataLoader worker processes (the trainer reads it).

    """

    image_size: int = 64  # paper: 128, as every model of the paper
    filters: int = 16  # paper 16
    kernel: int = 5  # paper 5
    strides: tuple[int, ...] = (2, 2, 2, 2)  # paper: 4 layers of stride 2
    image_bias_channels: int = 3  # paper: a learned image bias (channel count not stated)
    bias_dim: int = 20  # paper 20
    hidden: tuple[int, ...] = (200, 200, 200)  # paper: 3 FC layers of 200
    adapt_filters: int = 32  # paper 32
    adapt_kernel: int = 10  # paper 10
    inner_steps: int = 1  # paper 1 (5 in some settings)
    inner_lr: float = 0.01  # paper 0.01
    inner_clip: float = 10.0  # paper 10
    human_frames: int = 40  # paper: the whole video (200 steps)
    robot_steps: int = 20  # paper: the whole robot demo
    k: int = 10  # paper 1 (the action at t+1, as the end-to-end baseline)
    predict_delta: bool = True  # paper False (absolute actions)
    normalize_targets: bool = True  # paper False
    gripper_weight: float = 1.0  # paper: no gripper output
    lr: float = 1e-3  # paper 1e-3 (Adam)
    weight_decay: float = 0.0  # paper 0
    batch_size: int = 8  # paper: a meta-batch of tasks, size not stated
    epochs: int = 50  # paper: not given
    num_workers: int = 1  # not a paper setting

    def __post_init__(self) -> None:
        # JSON round trips turn tuples into lists; keep the dataclass hashable and equal.
        object.__setattr__(self, "strides", tuple(self.strides))
        object.__setattr__(self, "hidden", tuple(self.hidden))
        positive = (
            "image_size", "filters", "kernel", "adapt_filters", "adapt_kernel", "human_frames",
            "robot_steps", "k", "batch_size", "epochs",
        )  # fmt: skip
        for name in positive:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name in ("image_bias_channels", "bias_dim", "inner_steps", "num_workers"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        for name, values in (("strides", self.strides), ("hidden", self.hidden)):
            if not values or any(isinstance(v, bool) or not isinstance(v, int) or v < 1
                                 for v in values):  # fmt: skip
                raise ValueError(f"{name} must be one or more positive integers, got {values!r}")
        for name in ("inner_lr", "inner_clip", "lr"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("gripper_weight", "weight_decay"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.kernel % 2 == 0:
            raise ValueError(f"kernel must be odd (centred padding), got {self.kernel}")
        if self.feature_side < 2:
            raise ValueError(
                f"image_size {self.image_size} with strides {self.strides} leaves 1x1 feature "
                "maps, where the soft-argmax has no position to find: use larger images or "
                "fewer stride-2 layers"
            )

    @property
    def feature_side(self) -> int:
        """Side of the last conv layer's feature maps (odd kernel, padding ``kernel // 2``)."""
        side = self.image_size
        for s in self.strides:
            side = (side + s - 1) // s
        return side


PRESETS: dict[str, DAMLConfig] = {
    # DAML's network and inner loop at the paper's 128 px: whole video and demo per task.
    "paper": DAMLConfig(
        image_size=128,
        human_frames=200,
        robot_steps=199,
        k=1,
        predict_delta=False,
        batch_size=16,
        epochs=200,
    ),
    # Sized for this 2-core machine: 64 px, 40 human frames and 20 robot steps per task.
    "cpu": DAMLConfig(),
}


def preset(name: str, **overrides: Any) -> DAMLConfig:
    """The configuration of preset ``name`` with some fields replaced.

    Raises:
        ValueError: for an unknown preset or field name (the message lists the valid ones),
            or an invalid value.

    """
    return choose_preset(PRESETS, name, overrides, "daml")


# ---------------------------------------------------------------------------- data
def spaced_indices(length: int, n: int, phase: float = 0.5) -> np.ndarray:
    """``n`` evenly spaced steps of ``[0, length)``: ``floor((i + phase) * length / n)``.

    ``phase`` in ``[0, 1)`` shifts every index within its ``length / n`` stride (0.5: the
    middle, used outside training and by the policy).
    """
    return np.minimum(((np.arange(n) + phase) * length / n).astype(np.int64), length - 1)


class DAMLDataset(_PairedDataset):
    """One meta-sample per demo: part of its human video and a batch of its robot steps.

    Items (``N = human_frames``, ``M = robot_steps``, ``S`` the image side):
    ``human`` ``(N, 3, S, S)``: evenly spaced human frames in time order (their indices in
    ``human_t``); ``robot`` ``(M, 3, S, S)``: the robot's images ``s_t`` at steps ``t``
    (sorted), ``agent_pos`` ``(M, 16)`` = ``r_t`` and ``target`` ``(M, 16)`` = the action
    label ``a_{t+k}``; ``demo``. Images in [-1, 1] as every loader's.

    In training (``augment``) the human frames take a random phase within their stride and
    the robot steps are a random subset; otherwise both are evenly spaced, centred, so
    validation is the same every epoch.

    Args:
        path: the dataset file.
        split: ``"train"``, ``"val"`` or ``"test"``.
        human_frames: human frames per item (at most the demo's steps).
        robot_steps: robot steps per item (at most ``n_steps - k``).
        k: step offset of the action label.
        augment: random phase and steps; default on for ``train`` only.

    """

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        human_frames: int = 40,
        robot_steps: int = 20,
        k: int = 1,
        augment: bool | None = None,
    ) -> None:
        self.horizon = int(k)
        super().__init__(path, split, augment)
        if not 1 <= human_frames <= self.n_steps:
            raise ValueError(
                f"human_frames must be in [1, {self.n_steps}] (the demo's steps), "
                f"got {human_frames}"
            )
        if not 1 <= robot_steps <= self.n_steps - self.horizon:
            raise ValueError(
                f"robot_steps must be in [1, {self.n_steps - self.horizon}] (steps with a "
                f"target k = {self.horizon} ahead), got {robot_steps}"
            )
        self.human_frames, self.robot_steps = int(human_frames), int(robot_steps)
        # one item per demo: the base class's (demo, t) index with t unused
        self.index = np.stack(
            [np.arange(len(self.demo_names)), np.zeros(len(self.demo_names), np.int64)], -1
        )

    def _sample(self, d, demo: int, t: int) -> dict:
        size, steps = self.image_size, self.n_steps - self.horizon
        if self.augment:
            phase = float(torch.rand(()).item())
            robot_t = np.sort(torch.randperm(steps)[: self.robot_steps].numpy())
        else:
            phase, robot_t = 0.5, spaced_indices(steps, self.robot_steps)
        human_t = spaced_indices(self.n_steps, self.human_frames, phase)
        human = to_array(_frames(d.human, human_t)).reshape(-1, 3, size, size)
        robot = to_array(_frames(d.robot, robot_t)).reshape(-1, 3, size, size)
        return {
            "human": torch.from_numpy(human),
            "robot": torch.from_numpy(robot),
            "agent_pos": torch.from_numpy(d.agent_pos[robot_t]),
            "target": torch.from_numpy(d.actions[robot_t + self.horizon]),
            "human_t": torch.from_numpy(human_t),
            "robot_t": torch.from_numpy(robot_t),
            "demo": torch.tensor(demo),
        }


# ---------------------------------------------------------------------------- networks
def spatial_soft_argmax(features: torch.Tensor) -> torch.Tensor:
    """``(N, C, H, W)`` -> ``(N, 2C)``: each map's expected ``(x, y)`` under its softmax.

    Coordinates run from -1 (left, top) to 1 (right, bottom); the output is
    ``[x_0, y_0, x_1, y_1, ...]``.
    """
    n, c, h, w = features.shape
    weights = torch.softmax(features.reshape(n, c, h * w), dim=-1).reshape(n, c, h, w)
    ys = torch.linspace(-1, 1, h, device=features.device, dtype=features.dtype)
    xs = torch.linspace(-1, 1, w, device=features.device, dtype=features.dtype)
    x = (weights.sum(2) * xs).sum(-1)
    y = (weights.sum(3) * ys).sum(-1)
    return torch.stack([x, y], -1).reshape(n, 2 * c)


class DAMLNet(nn.Module):
    """DAML's policy network ``(image, standardised state) -> (raw action, hidden)``.

    Layer norm over each conv layer's ``(C, H, W)`` with a per-channel scale and shift (as
    TensorFlow's ``layer_norm`` on NHWC maps) is :class:`torch.nn.GroupNorm` with one group.
    """

    def __init__(self, config: DAMLConfig) -> None:
        super().__init__()
        c = config
        self.image_bias = nn.Parameter(torch.zeros(c.image_bias_channels, c.image_size,
                                                   c.image_size))  # fmt: skip
        layers: list[nn.Module] = []
        cin = 3 + c.image_bias_channels
        for stride in c.strides:
            layers += [
                nn.Conv2d(cin, c.filters, c.kernel, stride, c.kernel // 2),
                nn.GroupNorm(1, c.filters),
                nn.ReLU(),
            ]
            cin = c.filters
        self.convs = nn.Sequential(*layers)
        self.bias = nn.Parameter(torch.zeros(c.bias_dim))
        fc: list[nn.Module] = []
        n_in = 2 * c.filters + N_ACTION + c.bias_dim
        for n in c.hidden:
            fc += [nn.Linear(n_in, n), nn.ReLU()]
            n_in = n
        self.fc = nn.Sequential(*fc)
        self.out = nn.Linear(n_in, N_ACTION)
        self.hidden_features = n_in

    def forward(self, images: torch.Tensor, state: torch.Tensor):
        """``(N, 3, S, S)`` images, ``(N, 16)`` standardised states -> ``(N, 16)``, ``(N, H)``.

        Returns the raw output (standardised joints or joint changes, gripper logits) and
        the last hidden activations (what the adaptation loss reads).
        """
        n = images.shape[0]
        bias_image = self.image_bias.expand(n, *self.image_bias.shape)
        points = spatial_soft_argmax(self.convs(torch.cat([images, bias_image], 1)))
        x = torch.cat([points, state.to(points.dtype), self.bias.expand(n, -1)], 1)
        hidden = self.fc(x)
        return self.out(hidden), hidden


class TemporalAdaptationLoss(nn.Module):
    """DAML's learned loss: temporal convolutions over a video's activations, mean square.

    ``(T, H)`` activations (time-ordered frames) -> conv1d (``adapt_kernel``,
    ``adapt_filters``), layer norm, ReLU -> the same again -> conv1d (1, 16) -> the mean of
    the squared output, a scalar. Zero ``same`` padding keeps ``T`` steps.
    """

    def __init__(self, features: int, config: DAMLConfig) -> None:
        super().__init__()
        f, k = config.adapt_filters, config.adapt_kernel
        same = ((k - 1) // 2, k // 2)  # TensorFlow's "same" padding of an even kernel
        self.net = nn.Sequential(
            nn.ConstantPad1d(same, 0.0), nn.Conv1d(features, f, k), nn.GroupNorm(1, f), nn.ReLU(),
            nn.ConstantPad1d(same, 0.0), nn.Conv1d(f, f, k), nn.GroupNorm(1, f), nn.ReLU(),
            nn.Conv1d(f, N_ACTION, 1),
        )  # fmt: skip

    def forward(self, hidden: torch.Tensor) -> torch.Tensor:
        """The loss of one video's ``(T, H)`` activations."""
        return self.net(hidden.t()[None]).pow(2).mean()


# ---------------------------------------------------------------------------- model
class DAML(AdamModel):
    """DAML meta-learner: the policy ``theta`` and the adaptation loss ``phi`` (module doc).

    Buffers (checkpointed): ``target_mean``/``target_std`` (14: of ``a_{t+k}`` or, with
    ``predict_delta``, of ``a_{t+k} - r_t``), ``state_mean``/``state_std`` (16, of
    ``r_t``) and ``normalizer_fitted``, fitted on the train split by :meth:`make_dataset`.
    """

    kind = "daml"
    config_class = DAMLConfig
    val_metric = "joint_rmse"

    def __init__(self, config: DAMLConfig) -> None:
        super().__init__(config)
        self.policy = DAMLNet(config)
        self.adapt_loss = TemporalAdaptationLoss(self.policy.hidden_features, config)
        self.register_buffer("target_mean", torch.zeros(N_JOINTS))
        self.register_buffer("target_std", torch.ones(N_JOINTS))
        self.register_buffer("state_mean", torch.zeros(N_ACTION))
        self.register_buffer("state_std", torch.ones(N_ACTION))
        self.register_buffer("normalizer_fitted", torch.tensor(False))

    # ------------------------------------------------------------------ data
    def make_dataset(self, path, split: str) -> DAMLDataset:
        """The split's :class:`DAMLDataset`; for ``train``, fits the normaliser once.

        Raises:
            ValueError: if the file's image size is not ``config.image_size``.

        """
        c = self.config
        data = DAMLDataset(path, split, c.human_frames, c.robot_steps, c.k)
        if data.image_size != c.image_size:
            raise ValueError(
                f"{path} has {data.image_size} px images but this DAML model is configured "
                f"for image_size {c.image_size}: use a dataset of {c.image_size} px images "
                f"or set image_size={data.image_size}"
            )
        if split == "train" and not self.normalizer_fitted:
            self.fit_normalizer(data)
        return data

    def fit_normalizer(self, dataset: DAMLDataset) -> None:
        """Set the normalisation buffers from every step's labels of ``dataset``'s split.

        A no-op apart from the ``normalizer_fitted`` flag when ``normalize_targets`` is off.
        """
        if self.config.normalize_targets:
            k, targets, states = dataset.horizon, [], []
            with h5py.File(Path(dataset.path), "r") as f:
                group = ds.split_group(f, dataset.split)
                for name in dataset.demo_names:
                    targets.append(group[name]["robot/actions"][k:, :N_JOINTS])
                    states.append(group[name]["robot/agent_pos"][:-k])
            state = np.concatenate(states).astype(np.float64)
            joints = np.concatenate(targets).astype(np.float64)
            if self.config.predict_delta:
                joints = joints - state[:, :N_JOINTS]
            for buffer, values in (
                (self.target_mean, joints.mean(0)),
                (self.target_std, np.maximum(joints.std(0), STD_FLOOR)),
                (self.state_mean, state.mean(0)),
                (self.state_std, np.maximum(state.std(0), STD_FLOOR)),
            ):
                buffer.copy_(torch.as_tensor(values, dtype=buffer.dtype))
        self.normalizer_fitted.fill_(True)

    # ------------------------------------------------------------------ the inner loop
    def policy_params(self) -> dict[str, torch.Tensor]:
        """``theta``: the policy network's parameters by name (what the inner step adapts)."""
        return dict(self.policy.named_parameters())

    def run_policy(self, params: dict, images: torch.Tensor, agent_pos: torch.Tensor | None):
        """The policy under ``params`` on images and raw observations (``None``: no state).

        Returns the raw output and the hidden activations (see :meth:`DAMLNet.forward`).
        A video without robot state gets zeros: the mean state in standardised units.
        """
        if agent_pos is None:
            state = images.new_zeros(images.shape[0], N_ACTION)
        else:
            state = (agent_pos.to(images.dtype) - self.state_mean) / self.state_std
        return functional_call(self.policy, params, (images, state))

    def adapt(self, human: torch.Tensor, create_graph: bool = True) -> tuple[dict, float]:
        """``theta'`` after the inner steps on one human video ``(T, 3, S, S)``.

        ``theta' = theta - inner_lr * clip(grad_theta L_phi, -inner_clip, inner_clip)``,
        ``inner_steps`` times. With ``create_graph`` (meta-training) ``theta'`` is a
        differentiable function of ``theta`` and of ``phi`` through the gradient (second
        order); without it the gradient is a constant, so ``theta'`` depends on ``theta``
        alone (first order: ``phi`` would get no gradient) and costs no double backward
        (validation, and the policy, which detaches it).

        Returns:
            ``(theta', L_phi(theta))``: the adapted parameters by name and the learned
            loss before the first step (a float; NaN without inner steps).

        """
        c = self.config
        params, before = self.policy_params(), math.nan
        with torch.enable_grad():  # the trainer validates under no_grad; adapting needs it
            for step in range(c.inner_steps):
                _, hidden = self.run_policy(params, human, None)
                loss = self.adapt_loss(hidden)
                if step == 0:
                    before = float(loss.detach())
                # the output layer does not feed the hidden activations the loss reads:
                # its gradient is None (allow_unused) and the step leaves it as it is
                grads = torch.autograd.grad(
                    loss, list(params.values()), create_graph=create_graph, allow_unused=True
                )
                params = {
                    name: p if g is None else p - c.inner_lr * g.clamp(-c.inner_clip, c.inner_clip)
                    for (name, p), g in zip(params.items(), grads, strict=True)
                }
        return params, before

    # ------------------------------------------------------------------ losses
    def encode_joints(self, target: torch.Tensor, agent_pos: torch.Tensor) -> torch.Tensor:
        """Joint targets (radians) in the units of the raw output."""
        joints = target[:, :N_JOINTS]
        if self.config.predict_delta:
            joints = joints - agent_pos[:, :N_JOINTS]
        return (joints - self.target_mean) / self.target_std

    def decode(self, raw: torch.Tensor, agent_pos: torch.Tensor) -> torch.Tensor:
        """Actions ``(N, 16)`` (joints in radians, gripper commands in [0, 1]) from raw output."""
        joints = raw[:, :N_JOINTS] * self.target_std + self.target_mean
        if self.config.predict_delta:
            joints = joints + agent_pos[:, :N_JOINTS].to(joints.dtype)
        return torch.cat([joints, torch.sigmoid(raw[:, N_JOINTS:])], 1)

    def bc_loss(self, params: dict, robot, agent_pos, target) -> tuple[torch.Tensor, dict]:
        """Behaviour cloning of one robot demo's steps under ``params``.

        Joint MSE in standardised units + ``gripper_weight`` x gripper BCE; also returns the
        float ``joint_sq`` (mean squared joint error, radians squared) and ``gripper_ae``.
        """
        agent_pos, target = agent_pos.float(), target.float()
        raw, _ = self.run_policy(params, robot, agent_pos)
        joint_loss = F.mse_loss(raw[:, :N_JOINTS], self.encode_joints(target, agent_pos))
        grip = target[:, N_JOINTS:].clamp(0, 1)
        grip_loss = F.binary_cross_entropy_with_logits(raw[:, N_JOINTS:], grip)
        with torch.no_grad():
            action = self.decode(raw.detach(), agent_pos)
            stats = {
                "joint_sq": float(F.mse_loss(action[:, :N_JOINTS], target[:, :N_JOINTS])),
                "gripper_ae": float((action[:, N_JOINTS:] - grip).abs().mean()),
            }
        return joint_loss + self.config.gripper_weight * grip_loss, stats

    def _meta_batch(self, batch: dict, create_graph: bool, unadapted: bool = False):
        """Outer loss (mean over the meta-batch's demos) and its float metrics."""
        losses, rows, before = [], [], []
        for i in range(batch["human"].shape[0]):
            task = (batch["robot"][i], batch["agent_pos"][i], batch["target"][i])
            params, inner = self.adapt(batch["human"][i], create_graph=create_graph)
            loss, stats = self.bc_loss(params, *task)
            losses.append(loss)
            rows.append({**stats, "inner": inner})
            if unadapted:
                with torch.no_grad():
                    before.append(self.bc_loss(self.policy_params(), *task)[1]["joint_sq"])
        loss = torch.stack(losses).mean()
        out = {
            "loss": float(loss.detach()),
            "joint_rmse": math.sqrt(float(np.mean([r["joint_sq"] for r in rows]))),
            "gripper_mae": float(np.mean([r["gripper_ae"] for r in rows])),
            "adapt_loss": float(np.mean([r["inner"] for r in rows])),
        }
        if unadapted:
            out["joint_rmse_unadapted"] = math.sqrt(float(np.mean(before)))
        return loss, out

    # ------------------------------------------------------------------ contract
    def losses(self, batch: dict, train: bool = True) -> tuple[torch.Tensor, dict]:
        """A meta-batch: inner step(s) per demo, then the outer behaviour-cloning loss.

        One Adam over ``theta`` and ``phi`` (DAML's lr 1e-3) minimises it through the
        second-order backward. Metrics: ``loss`` (the outer loss), ``joint_rmse`` (radians,
        after adaptation), ``gripper_mae`` and ``adapt_loss`` (the learned loss before the
        inner step). Outside training the adaptation is first order, as the policy does it,
        and ``joint_rmse_unadapted`` gives the same steps under the unadapted ``theta`` (what
        the inner step buys).
        """
        return self._meta_batch(batch, create_graph=train, unadapted=not train)

    def val_step(self, batch: dict) -> dict:
        """:meth:`losses`' metrics after a test-time adaptation, and ``joint_rmse_deg``."""
        out = super().val_step(batch)
        out["joint_rmse_deg"] = math.degrees(out["joint_rmse"])
        return out


# ---------------------------------------------------------------------------- policy
class DAMLPolicy(Policy):
    """A trained DAML model as a policy: adapt on the human video in ``reset``, then act.

    ``reset`` takes ``human_frames`` evenly spaced frames of the episode's video (centred
    in their strides, as in validation), resized to the model's image size, and runs the
    inner step(s) on a copy of the parameters. ``act`` maps the head image and
    ``agent_pos`` to the adapted policy's action. Its joint targets lie ``k`` dataset steps
    ahead and one env step covers ``human_rate`` of them, so they lie
    :attr:`target_horizon` ``= k / human_rate`` env steps ahead; they are sent as they are
    (a command lead is the evaluation's option, :mod:`baxter_imitate.evaluation.action_help`;
    ``--command-lead 1`` commands one step's share, as DAML's figures before it were measured).

    Args:
        model: a trained :class:`DAML`.
        task: ``"pour"`` or ``"place"``: sets the default ``human_rate``.
        human_rate: dataset steps per env step.
        device: where the network runs.

    Attributes:
        params: the adapted parameters of the current episode (``None`` before a reset).
        target_horizon: env steps ahead the joint targets lie.

    """

    name = "daml"

    def __init__(
        self, model: DAML, task: str = "pour", human_rate: float | None = None, device="cpu"
    ) -> None:
        if human_rate is None:
            human_rate = default_human_rate(task, model)
        self.device = torch.device(device)
        self.model = model.eval().to(self.device)
        self.image_size = model.config.image_size
        self.human_rate = float(human_rate)
        self.target_horizon = model.config.k / self.human_rate
        self.params: dict | None = None

    @classmethod
    def from_checkpoint(cls, checkpoint: str | Path, **kwargs) -> DAMLPolicy:
        """Build the policy from a ``daml`` checkpoint (another kind is refused)."""
        return cls(load_checkpoint(checkpoint, kind=DAML.kind).build(DAML), **kwargs)

    def _tensor(self, frames: np.ndarray) -> torch.Tensor:
        size = self.image_size
        array = to_array(_resize(frames, size)).reshape(-1, 3, size, size)
        return torch.from_numpy(array).to(self.device)

    def reset(self, human_demo: np.ndarray, observation: dict) -> None:
        """Adapt a copy of the parameters on ``human_demo`` ``(T, H, W, 3)`` uint8."""
        video = np.asarray(human_demo)
        if video.ndim != 4 or video.shape[-1] != 3 or len(video) < 1:
            raise ValueError(f"human_demo must be a (T, H, W, 3) video, got shape {video.shape}")
        frames = video[spaced_indices(len(video), self.model.config.human_frames)]
        params, _ = self.model.adapt(self._tensor(frames), create_graph=False)
        self.params = {name: p.detach() for name, p in params.items()}

    @torch.no_grad()
    def act(self, observation: dict) -> np.ndarray:
        """The adapted policy's joint targets and gripper commands."""
        if self.params is None:
            raise RuntimeError("DAMLPolicy.act before reset: reset adapts it to a human video")
        head = self._tensor(np.asarray(observation["pixels"]["head"])[None])
        state = torch.as_tensor(np.asarray(observation["agent_pos"], np.float32))[None]
        state = state.to(self.device)
        raw, _ = self.model.run_policy(self.params, head, state)
        return self.model.decode(raw, state)[0].cpu().numpy().astype(np.float32)


def make_policy(env, checkpoints, options) -> DAMLPolicy:
    """DAML (Yu et al. 2018): adapts to the human video with its learned loss, then acts.

    The registry's factory for ``--policy daml`` (one ``daml`` checkpoint); options
    ``human_rate`` and ``device``; ``task`` defaults to the env's.
    """
    from baxter_imitate.evaluation.registry import one_checkpoint

    what = "daml checkpoint (a `baxter-imitate train daml` run's best.pt)"
    path, options = one_checkpoint("daml", env, checkpoints, options, what)
    return DAMLPolicy.from_checkpoint(path, **options)
