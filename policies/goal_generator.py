"""The goal generator (high level): a pix2pix conditional GAN that imagines the robot's goal.

From the current human frame ``h_t``, the robot's current view ``s_t`` and a future human
frame ``h_{t+k}`` (``k = 10``), a U-Net imagines the robot's view ``s_{t+k}``; a
conditional PatchGAN judges (input, output) pairs. Paper (Sharma, Pathak, Gupta, NeurIPS
2019) and its pix2pix-based code: U-Net "128" with skip connections, 70x70 PatchGAN,
vanilla GAN loss + 100 * L1, Adam 2e-4 with betas (0.5, 0.999), batch 1, 100 + 100 epochs
(linear decay), weights N(0, 0.02). Table 1's ablations (L1 only, L2 only) are the
``loss`` option; those train the generator alone.

The layers follow the pattern of pix2pix's ``models/networks.py`` (one recursive skip
block, an N-layer PatchGAN, a GAN loss that makes its targets, one weight initialiser),
written here in plain torch. :class:`GoalGenerator` implements
:class:`~baxter_imitate.learning.model.TrainableModel`, so the shared trainer trains,
checkpoints and resumes it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from torch import nn

from baxter_imitate.data.loaders import HUMAN_ALIGNS, GoalGeneratorDataset, to_images
from baxter_imitate.learning.model import (
    LinearDecay,
    TrainableModel,
    check_decay_epochs,
    choose_preset,
)

LOSSES = ("gan+l1", "l1", "l2")  # Table 1: Goal-Gen (ours), L1 only, L2 only
# where the inverse_weight term's inverse model reads the goals: its evaluation crop, or a
# random crop per sample as in its own training
READER_CROPS = ("centre", "random")


@dataclasses.dataclass(frozen=True)
class GoalGeneratorConfig:
    """Every hyperparameter of the goal generator; defaults are the paper's.

    ``# paper:`` comments give the value of the paper or its pix2pix code. :data:`PRESETS`
    holds ``paper`` (these defaults) and ``cpu``.

    The ``cpu`` preset trains on 230 train demos x 190 samples (43,700 an epoch) of **64x64**
    images (generate the dataset with ``--image-size 64``) in about 30 min on this project's
    2-core machine: ngf 24, ndf 32, batch 16, 3 epochs at a constant lr 2e-4, one loader
    worker, GAN + 100 * L1, the rest as in the paper. Measured (torch 2.13 CPU,
    ``torch.set_num_threads(2)``, one ``gan+l1`` ``train_step`` at batch 16, 64 px, ndf 32;
    best of 8-40 steps, which agrees with the minimum CPU time per step over two threads):
    ngf 16 ~135-140 samples/s, ngf 24 ~85-110, ngf 32 ~80-90. At ngf 24 an epoch is 7-9 min
    of compute (the loader adds ~0.3 ms a sample, ~15 s an epoch), so 3 epochs take
    ~22-27 min: ``floor(30 min * ~90 samples/s / 43,700) = 3``. The discriminator at ndf 32
    costs more than the generator, so ngf matters less than ndf. Other jobs on the cores cut
    this by 5-10x (medians of 5-13 samples/s were measured beside a dataset generation):
    the budget assumes the machine to itself.

    What the ``cpu`` preset trades away against the paper: a quarter of the pixels (64 vs
    128 px: a 6-level U-Net with one dropout block instead of 7 levels with two), ~1/10 of
    the generator's weights (4.1 M vs 41.8 M: ngf 24 vs 64) and half the discriminator's
    width, batch 16 instead of 1 (batch rather than per-image normalisation statistics) and
    3 epochs instead of 100 + 100 with no decay (~8,200 steps instead of ~8.7 M): expect
    blurrier, less detailed goals than the paper's.

    Attributes:
        image_size: side of the (square) images; a power of two >= 16, the U-Net has
            ``log2(image_size)`` levels down to a 1x1 bottleneck.
        k: steps between the current frame and the goal frame.
        human_context: extra human frames on each side of ``h_t`` and ``h_{t+k}``
            (0: the paper's 9-channel input; 2: its wider-context variant, 33 channels).
        base_filters: generator filters of the first level (pix2pix ``ngf``).
        disc_filters: discriminator filters of the first layer (pix2pix ``ndf``).
        disc_layers: stride-2 convolutions of the PatchGAN (3: 70x70 receptive field).
        loss: ``"gan+l1"`` (the paper's), ``"l1"`` or ``"l2"`` (Table 1's ablations).
        lambda_l1: weight of the L1 term next to the GAN term.
        lr: Adam learning rate of both networks.
        beta1: Adam beta1.
        beta2: Adam beta2.
        batch_size: samples per step.
        epochs: training epochs in all (decay included).
        decay_epochs: the last epochs over which the learning rate falls linearly to
            ``lr / (decay_epochs + 1)`` (pix2pix's rule; 0: constant).
        dropout: dropout probability in the inner 8ngf decoder blocks (0 disables it).
        init_gain: standard deviation of the N(0, gain) weight initialisation.
        num_workers: DataLoader worker processes the trainer starts.
        residual: the U-Net outputs a change added to ``s_t`` (our departure).
        inverse_model: an inverse-model checkpoint (same ``k`` and image size), frozen
            during training: how well *it* reads the actions ``a_{t+k}`` from
            ``(s_t, imagined s_{t+k})`` is added to the generator's loss (our departure:
            pixel losses weigh the few pixels of the moving arm no more than the static
            table, so a goal can score well on L1 and still show no motion; this term
            asks the goal to carry what the low level needs). Read only for training.
        inverse_weight: the weight of that term (0: the paper's losses alone).
        reader_crop: where that term's inverse model reads its two images: ``"centre"``
            (its evaluation crop, the one the hierarchy acts on) or ``"random"`` (our
            departure: a random crop per sample, the same in both images, as the inverse
            model was trained; a generator trained through the one centre crop can paint
            colour noise that reads as the right action there and only there, and the
            random crop asks for goals that read the same wherever they are cropped).
        unroll: goals in each training chain (1: the paper's one goal per sample; ``u``:
            each sample also imagines ``u - 1`` further goals ``k`` steps apart, each from
            the generator's own previous goal instead of the recorded ``s``, and the losses
            are averaged over the chain; our departure, for the hierarchy's
            ``chain_goals``, where a generator that has only seen recorded frames as input
            turns its own goals into colour noise within a few links). Each step of the
            chain costs one more generator pass (and reader pass), so a step costs about
            ``u`` times as much.
        from_start: imagine ``s_{t+k}`` from ``(h_0, s_0, h_{t+k})``, the demo's first
            human and robot frames, instead of ``(h_t, s_t, h_{t+k})`` (our departure: the
            paper's goals are relative to the current view, so a robot that lags is never
            asked to catch up, and chained goals accumulate the generator's errors; a goal
            imagined from the first view does neither, at the price of a larger change to
            imagine). The hierarchy then imagines one goal every ``k`` dataset steps from
            the first head image. Not with ``unroll > 1``.
        human_align: how training pairs a robot step with a human frame: ``"index"`` (the
            paper's: the same dataset step) or ``"phase"`` (our departure: the human frame
            that shows the same moment of the task, from the dataset's recorded time warp;
            see :class:`~baxter_imitate.data.loaders.GoalGeneratorDataset`). The person and
            the robot keep different paces, so by index a human frame stands beside robot
            views several steps apart; by phase the generator imagines the robot where the
            person is, and the hierarchy follows the person's pace.

    """

    image_size: int = 128  # paper: 128 (resize 140, random crop 128)
    k: int = 10  # paper: 10 steps of 200 (about 2 s)
    human_context: int = 0  # paper: 0 (9 channels); its wider-context variant: 2
    base_filters: int = 64  # pix2pix ngf: 64
    disc_filters: int = 64  # pix2pix ndf: 64
    disc_layers: int = 3  # pix2pix n_layers_D: 3 (70x70 PatchGAN)
    loss: str = "gan+l1"  # paper: vanilla GAN (BCE) + lambda * L1
    lambda_l1: float = 100.0  # pix2pix lambda_L1: 100
    lr: float = 2e-4  # paper: 2e-4
    beta1: float = 0.5  # paper: 0.5
    beta2: float = 0.999  # paper: 0.999
    batch_size: int = 1  # paper code: 1
    epochs: int = 200  # paper code: 100 + 100 decay
    decay_epochs: int = 100  # paper code: 100 (linear to ~0)
    dropout: float = 0.5  # pix2pix: 0.5 in the inner decoder blocks
    init_gain: float = 0.02  # pix2pix: N(0, 0.02)
    num_workers: int = 4  # pix2pix --num_threads: 4 loader workers
    residual: bool = False  # paper False; True: predict the change from s_t (our departure)
    inverse_model: str = ""  # paper: none; a frozen inverse model that reads goals (ours)
    inverse_weight: float = 0.0  # paper: 0; weight of that model's loss on the imagined goal
    reader_crop: str = "centre"  # paper: none; "random": that loss over random crops (ours)
    unroll: int = 1  # paper: 1; u > 1: train on chains of u goals, each from the last (ours)
    from_start: bool = False  # paper: False (h_t, s_t); True: goals from h_0, s_0 (ours)
    human_align: str = "index"  # paper: "index" (same dataset step); "phase" (ours)

    def __post_init__(self) -> None:
        size = self.image_size
        if not isinstance(size, int) or size < 16 or size & (size - 1):
            raise ValueError(
                f"image_size must be a power of two >= 16, got {size!r}: the U-Net halves the "
                "side at each of its log2(image_size) levels down to a 1x1 bottleneck "
                "(128 -> 7 levels); generate the dataset at such a size (--image-size)"
            )
        if self.loss not in LOSSES:
            raise ValueError(
                f"loss must be one of {', '.join(LOSSES)} (Table 1: the paper's GAN + L1, "
                f"L1 only, L2 only), got {self.loss!r}"
            )
        positive_ints = ("k", "base_filters", "disc_filters", "disc_layers", "batch_size")
        positive_ints += ("unroll",)
        for name in (*positive_ints, "epochs"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name in ("human_context", "num_workers"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 0:
                raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
        check_decay_epochs(self)
        if self.loss == "gan+l1" and size < 2 ** (self.disc_layers + 2):
            raise ValueError(
                f"a PatchGAN of disc_layers={self.disc_layers} needs image_size >= "
                f"{2 ** (self.disc_layers + 2)} (its patch map would be empty at {size}); "
                "lower disc_layers or raise image_size"
            )
        for name in ("lr", "init_gain"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if not self.lambda_l1 >= 0:
            raise ValueError(f"lambda_l1 must be >= 0, got {self.lambda_l1!r}")
        for name in ("beta1", "beta2"):
            if not 0 <= getattr(self, name) < 1:
                raise ValueError(f"{name} must be in [0, 1), got {getattr(self, name)!r}")
        if not 0 <= self.dropout < 1:
            raise ValueError(f"dropout must be in [0, 1), got {self.dropout!r}")
        if not self.inverse_weight >= 0:
            raise ValueError(f"inverse_weight must be >= 0, got {self.inverse_weight!r}")
        if self.reader_crop not in READER_CROPS:
            raise ValueError(
                f"reader_crop must be one of {', '.join(READER_CROPS)} (where the inverse model "
                f"reads the goals of the inverse_weight term), got {self.reader_crop!r}"
            )
        if self.human_align not in HUMAN_ALIGNS:
            raise ValueError(
                f"human_align must be one of {', '.join(HUMAN_ALIGNS)} (the paper's pairing "
                f"by dataset step, or by the task's phase), got {self.human_align!r}"
            )
        if self.from_start and self.unroll > 1:
            raise ValueError(
                f"from_start goals are each imagined from the first view, not chained: set "
                f"unroll=1 with from_start, got unroll={self.unroll}"
            )
        if (self.inverse_weight > 0) != bool(self.inverse_model):
            raise ValueError(
                "inverse_weight > 0 and inverse_model go together: set both (--set "
                "inverse_model=runs/inv/best.pt --set inverse_weight=10) or neither, got "
                f"inverse_model={self.inverse_model!r}, inverse_weight={self.inverse_weight!r}"
            )

    @property
    def in_channels(self) -> int:
        """Channels of the generator input: ``h_t`` frames, ``s_t``, ``h_{t+k}`` frames."""
        return 3 * (2 * (2 * self.human_context + 1) + 1)

    @property
    def depth(self) -> int:
        """U-Net levels (stride-2 convolutions), ``log2(image_size)``."""
        return self.image_size.bit_length() - 1


PRESETS: dict[str, GoalGeneratorConfig] = {
    "paper": GoalGeneratorConfig(
        image_size=128,
        base_filters=64,
        disc_filters=64,
        disc_layers=3,
        loss="gan+l1",
        lambda_l1=100.0,
        lr=2e-4,
        batch_size=1,
        epochs=200,
        decay_epochs=100,
    ),
    "cpu": GoalGeneratorConfig(
        image_size=64,
        base_filters=24,
        disc_filters=32,
        disc_layers=3,
        loss="gan+l1",
        lambda_l1=100.0,
        lr=2e-4,
        batch_size=16,
        epochs=3,
        decay_epochs=0,
        num_workers=1,
    ),
}


def preset(name: str, **overrides) -> GoalGeneratorConfig:
    """A preset configuration with some fields replaced.

    Args:
        name: a key of :data:`PRESETS` (``"paper"`` or ``"cpu"``).
        **overrides: fields of :class:`GoalGeneratorConfig` to change.

    Raises:
        ValueError: an unknown preset or field, or an invalid resulting configuration.

    """
    return choose_preset(PRESETS, name, overrides, "goal generator")


# ------------------------------------------------------------------------------------ layers
class UnetSkipBlock(nn.Module):
    """One U-Net level: down-convolution, the inner levels, up-convolution, skip concat.

    Pix2pix's recursive block: ``x -> [down -> submodule -> up] -> cat(x, up)``; the
    outermost level returns its up-convolution's output alone (tanh), the innermost has no
    submodule (the bottleneck).

    Args:
        outer_nc: channels this level returns (the input's channels, except outermost).
        inner_nc: channels of the down-convolution's output.
        submodule: the next level in, or ``None`` for the innermost.
        outermost: the first level (no norm, tanh output, no skip).
        innermost: the bottleneck (no norm on its down path).
        use_dropout: dropout after the up-convolution (the inner 8ngf blocks).
        in_nc: input channels when they differ from ``outer_nc`` (outermost).
        dropout: the dropout probability.

    """

    def __init__(
        self,
        outer_nc: int,
        inner_nc: int,
        submodule: nn.Module | None = None,
        outermost: bool = False,
        innermost: bool = False,
        use_dropout: bool = False,
        in_nc: int | None = None,
        dropout: float = 0.5,
    ) -> None:
        super().__init__()
        if innermost == (submodule is not None):
            raise ValueError("exactly the innermost block has no submodule")
        self.outermost = outermost
        in_nc = outer_nc if in_nc is None else in_nc
        # as in pix2pix (batch norm): only the output convolution has a bias
        down_conv = nn.Conv2d(in_nc, inner_nc, 4, stride=2, padding=1, bias=False)
        up_in = inner_nc if innermost else 2 * inner_nc  # the inner level's skip concat
        up_conv = nn.ConvTranspose2d(up_in, outer_nc, 4, stride=2, padding=1, bias=outermost)
        if outermost:
            down = [down_conv]
            up = [nn.ReLU(), up_conv, nn.Tanh()]
        elif innermost:
            down = [nn.LeakyReLU(0.2), down_conv]
            up = [nn.ReLU(), up_conv, nn.BatchNorm2d(outer_nc)]
        else:
            down = [nn.LeakyReLU(0.2), down_conv, nn.BatchNorm2d(inner_nc)]
            up = [nn.ReLU(), up_conv, nn.BatchNorm2d(outer_nc)]
            if use_dropout and dropout > 0:
                up.append(nn.Dropout(dropout))
        inner = [] if submodule is None else [submodule]
        self.model = nn.Sequential(*down, *inner, *up)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The level's output (with the skip concatenated, except outermost)."""
        y = self.model(x)
        return y if self.outermost else torch.cat([x, y], 1)


class UnetGenerator(nn.Module):
    """Pix2pix's U-Net: ``log2(image_size)`` levels from ``image_size`` down to 1x1.

    Level ``i`` (0 outermost) has ``min(2**i, 8) * ngf`` filters: 64-128-256-512-512-512-512
    for 128 px and ngf 64. Dropout sits in the non-innermost levels of ``8 * ngf`` both in
    and out, as in pix2pix (two at 128 px, one at 64, none at 32 or less).

    Args:
        in_channels: input channels (9 for the paper's input).
        out_channels: output channels (3: an RGB image in [-1, 1]).
        image_size: the input side, a power of two >= 16.
        ngf: filters of the first level.
        dropout: dropout probability of the inner decoder blocks.

    """

    def __init__(
        self, in_channels: int, out_channels: int, image_size: int, ngf: int, dropout: float
    ) -> None:
        super().__init__()
        depth = image_size.bit_length() - 1
        if image_size < 16 or 2**depth != image_size:
            raise ValueError(f"image_size must be a power of two >= 16, got {image_size}")
        channels = [min(2**i, 8) * ngf for i in range(depth)]
        block = UnetSkipBlock(channels[-2], channels[-1], innermost=True)
        for i in range(depth - 2, 0, -1):
            wide = channels[i - 1] == channels[i] == 8 * ngf
            block = UnetSkipBlock(
                channels[i - 1], channels[i], block, use_dropout=wide, dropout=dropout
            )
        self.model = UnetSkipBlock(
            out_channels, channels[0], block, outermost=True, in_nc=in_channels
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The generated image, ``(N, out_channels, S, S)`` in [-1, 1]."""
        return self.model(x)


class PatchDiscriminator(nn.Module):
    """Pix2pix's N-layer PatchGAN: a map of real/fake logits, one per overlapping patch.

    ``ndf`` (stride 2), then ``min(2**n, 8) * ndf`` with batch norm for ``n = 1 ..
    n_layers - 1`` (stride 2), one more at stride 1, and a 1-channel stride-1 conv; 4x4
    kernels and LeakyReLU(0.2). With ``n_layers = 3`` each logit sees a 70x70 patch and the
    map is ``S / 8 - 2`` on a side (14 for 128 px).

    Args:
        in_channels: input channels (the generator's input plus the 3 of an image).
        ndf: filters of the first layer.
        n_layers: stride-2 convolutions.

    """

    def __init__(self, in_channels: int, ndf: int, n_layers: int) -> None:
        super().__init__()
        layers: list[nn.Module] = [
            nn.Conv2d(in_channels, ndf, 4, stride=2, padding=1),
            nn.LeakyReLU(0.2),
        ]
        mult = 1
        for n in range(1, n_layers + 1):
            prev, mult = mult, min(2**n, 8)
            stride = 2 if n < n_layers else 1
            layers += [
                nn.Conv2d(ndf * prev, ndf * mult, 4, stride=stride, padding=1, bias=False),
                nn.BatchNorm2d(ndf * mult),
                nn.LeakyReLU(0.2),
            ]
        layers.append(nn.Conv2d(ndf * mult, 1, 4, stride=1, padding=1))
        self.model = nn.Sequential(*layers)

    @staticmethod
    def patch_side(image_size: int, n_layers: int) -> int:
        """Side of the logit map for an ``image_size`` input."""
        return image_size // 2**n_layers - 2

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Logits ``(N, 1, P, P)``; positive means "real"."""
        return self.model(x)


class GANLoss(nn.Module):
    """A GAN loss against all-real or all-fake targets, as pix2pix's ``GANLoss(gan_mode)``.

    ``"vanilla"`` (pix2pix): binary cross-entropy on logits. ``"lsgan"`` (CycleGAN): the
    least-squares loss, mean squared error of the raw output against 1 or 0. The target
    tensors are made on the fly, shaped like the prediction, on its device (no buffers,
    so nothing of this module is checkpointed).

    Args:
        mode: ``"vanilla"`` or ``"lsgan"``.

    """

    def __init__(self, mode: str = "vanilla") -> None:
        super().__init__()
        if mode not in ("vanilla", "lsgan"):
            raise ValueError(f"GAN loss mode must be 'vanilla' or 'lsgan', got {mode!r}")
        self.mode = mode

    def forward(self, prediction: torch.Tensor, target_is_real: bool) -> torch.Tensor:
        """The mean loss of ``prediction`` (the discriminator's map) against 1 or 0."""
        fill = torch.ones_like if target_is_real else torch.zeros_like
        if self.mode == "lsgan":
            return F.mse_loss(prediction, fill(prediction))
        return F.binary_cross_entropy_with_logits(prediction, fill(prediction))


def init_weights(module: nn.Module, gain: float = 0.02) -> None:
    """Pix2pix's "normal" init: conv weights N(0, gain), batch-norm weights N(1, gain), biases 0.

    Args:
        module: the network to initialise in place.
        gain: the standard deviation.

    """
    for m in module.modules():
        if isinstance(m, nn.Conv2d | nn.ConvTranspose2d | nn.Linear):
            nn.init.normal_(m.weight, 0.0, gain)
            if m.bias is not None:
                nn.init.zeros_(m.bias)
        elif isinstance(m, nn.BatchNorm2d):
            nn.init.normal_(m.weight, 1.0, gain)
            nn.init.zeros_(m.bias)


def _item(value: torch.Tensor) -> float:
    return value.detach().item()


def _set_requires_grad(module: nn.Module, flag: bool) -> None:
    for p in module.parameters():
        p.requires_grad_(flag)


class _EvalMode:
    """Run a block in ``eval()`` and ``no_grad``, then restore the previous mode."""

    def __init__(self, module: nn.Module) -> None:
        self.module = module

    def __enter__(self) -> None:
        self.was_training = self.module.training
        self.no_grad = torch.no_grad()
        self.no_grad.__enter__()
        self.module.eval()

    def __exit__(self, *exc) -> None:
        self.module.train(self.was_training)
        self.no_grad.__exit__(*exc)


def load_goal_reader(path, k: int, image_size: int):
    """An inverse model that reads goals ``k`` steps ahead at ``image_size`` px, in eval mode.

    The goal generator's ``inverse_weight`` term trains against it and Table 1's
    ``--inverse-model`` column scores goals with it; eval mode (running batch-norm
    statistics) is the reader as the policy runs it.

    Raises:
        CheckpointError: a missing file or a checkpoint of another kind.
        ValueError: an inverse model of another ``k`` or image size.

    """
    from baxter_imitate.policies.inverse_model import InverseModel

    from baxter_imitate.learning.checkpoint import load_checkpoint

    reader = load_checkpoint(path, kind=InverseModel.kind).build(InverseModel)
    rc = reader.config
    if (rc.k, rc.image_size) != (k, image_size):
        raise ValueError(
            f"inverse model {path} reads goals k={rc.k} steps ahead at {rc.image_size} px; "
            f"the goal generator imagines them k={k} ahead at {image_size} px: use an "
            f"inverse model trained with k={k} at {image_size} px"
        )
    return reader.eval()


# ------------------------------------------------------------------------------------- model
class GoalGenerator(LinearDecay, TrainableModel):
    """The paper's goal generator: ``(h_t, s_t, h_{t+k}) -> s_{t+k}``, pix2pix style.

    ``generator`` is a :class:`UnetGenerator`; ``discriminator`` a conditional
    :class:`PatchDiscriminator` over ``cat(input, image)``, built only for the ``gan+l1``
    loss (``None`` otherwise). Validation and :meth:`generate` run in ``eval()`` mode
    (running batch-norm statistics, no dropout): goals are deterministic, which the policy
    needs. Pix2pix's default test instead keeps train mode (batch statistics, dropout as
    noise); with batch 1 training (the paper preset) the running statistics can differ
    from per-image ones, so compare presets with that in mind.

    Args:
        config: the hyperparameters.

    """

    kind = "goal_generator"
    config_class = GoalGeneratorConfig
    val_metric = "l1"  # mean |generated - true| of s_{t+k}, in [-1, 1] units

    def __init__(self, config: GoalGeneratorConfig | None = None) -> None:
        super().__init__(GoalGeneratorConfig() if config is None else config)
        c = self.config
        self.generator = UnetGenerator(c.in_channels, 3, c.image_size, c.base_filters, c.dropout)
        self.discriminator = (
            PatchDiscriminator(c.in_channels + 3, c.disc_filters, c.disc_layers)
            if c.loss == "gan+l1"
            else None
        )
        self.gan_loss = GANLoss()
        init_weights(self, c.init_gain)
        # the frozen goal reader of the inverse_weight term: kept out of the module tree so
        # it is neither trained, moved with .to() nor saved in this model's checkpoints
        self.__dict__["_goal_reader"] = None

    def goal_reader(self):
        """The frozen inverse model of ``config.inverse_model`` (loaded once), or ``None``.

        Raises:
            CheckpointError: a missing file or a checkpoint of another kind.
            ValueError: an inverse model of another ``k`` or image size.

        """
        c = self.config
        if c.inverse_weight == 0:
            return None
        reader = self.__dict__["_goal_reader"]
        if reader is None:
            reader = load_goal_reader(c.inverse_model, c.k, c.image_size)
            reader.requires_grad_(False)
            self.__dict__["_goal_reader"] = reader
        device = next(self.generator.parameters()).device
        return reader.to(device)

    def _chain(self, batch: dict) -> list[dict]:
        """The training chain's steps: each one's ``input``, ``fake``, ``target``, reader data.

        Step 0 is the sample's own ``(h_t, s_t, h_{t+k})``; step ``j`` of an ``unroll``
        chain imagines from step ``j - 1``'s goal (gradients flow back through it) with the
        human frames ``k`` steps further on, as the hierarchy's ``chain_goals`` does. The
        goal reader reads each goal from the *recorded* current view and joints, as the
        policy's inverse model acts from the real head image.
        """
        x = batch["input"]
        fake = self(x)
        steps = [
            {
                "input": x,
                "fake": fake,
                "target": batch["target"],
                # the goal reader's inputs (a batch of input and target alone trains without)
                "robot": batch.get("robot_t"),
                "agent_pos": batch.get("agent_pos_t"),
                "action": batch.get("action_tk"),
            }
        ]
        for j in range(1, self.config.unroll):
            human, robot = batch["chain_human"], batch["chain_robot"]
            x = torch.cat([human[:, j], fake, human[:, j + 1]], 1)
            fake = self(x)
            steps.append(
                {
                    "input": x,
                    "fake": fake,
                    "target": robot[:, j + 1],
                    "robot": robot[:, j],
                    "agent_pos": batch["chain_agent_pos"][:, j],
                    "action": batch["chain_action"][:, j + 1],
                }
            )
        return steps

    def _terms(self, step: dict) -> dict[str, torch.Tensor]:
        """One chain step's ``l1``, ``l2``, ``gan_g`` (``gan+l1``), ``inverse`` and ``loss``.

        ``loss`` is the generator's objective: ``gan_g + lambda_l1 * l1``, ``l1`` or ``l2``
        by ``config.loss``, plus ``inverse_weight * inverse`` with a goal reader.
        """
        c = self.config
        fake, target = step["fake"], step["target"]
        out = {"l1": F.l1_loss(fake, target), "l2": F.mse_loss(fake, target)}
        if c.loss == "gan+l1":
            judged = self.discriminator(torch.cat([step["input"], fake], 1))
            out["gan_g"] = self.gan_loss(judged, True)
            loss = out["gan_g"] + c.lambda_l1 * out["l1"]
        else:
            loss = out["l1"] if c.loss == "l1" else out["l2"]
        reader = self.goal_reader()
        if reader is not None:
            out["inverse"] = reader.action_loss(
                step["robot"],
                fake,
                step["agent_pos"],
                step["action"],
                random_crop=c.reader_crop == "random" and self.training,
            )
            loss = loss + c.inverse_weight * out["inverse"]
        out["loss"] = loss
        return out

    @staticmethod
    def _summary(terms: list[dict]) -> dict[str, torch.Tensor]:
        """The first step's terms, the chain's mean ``loss``, and the last step's as ``chain_*``."""
        out = {"loss": torch.stack([t["loss"] for t in terms]).mean()}
        out.update((k, v) for k, v in terms[0].items() if k != "loss")
        if len(terms) > 1:
            out["chain_l1"] = terms[-1]["l1"]
            if "inverse" in terms[-1]:
                out["chain_inverse"] = terms[-1]["inverse"]
        return out

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        """The imagined goal for ``inputs`` ``(N, in_channels, S, S)``.

        With ``config.residual`` the U-Net's output is a change added to ``s_t`` (clipped
        to [-1, 1]), so an untrained generator starts at the "copy s_t" floor.
        """
        out = self.generator(inputs)
        if self.config.residual:
            n = 3 * (2 * self.config.human_context + 1)
            out = (inputs[:, n : n + 3] + out).clamp(-1.0, 1.0)
        return out

    # ------------------------------------------------------------------------ the contract
    def make_dataset(self, path: str | Path, split: str) -> GoalGeneratorDataset:
        """The goal generator's samples of a split, at this config's ``k`` and context.

        Raises:
            ValueError: the file's images are not ``config.image_size`` on a side.

        """
        c = self.config
        data = GoalGeneratorDataset(
            path,
            split,
            k=c.k,
            human_context=c.human_context,
            unroll=c.unroll,
            from_start=c.from_start,
            human_align=c.human_align,
        )
        if data.image_size != self.config.image_size:
            raise ValueError(
                f"{path} has {data.image_size}x{data.image_size} images but the goal generator "
                f"is configured for {self.config.image_size}x{self.config.image_size}: pass "
                f"--image-size {data.image_size} or regenerate the dataset with --image-size "
                f"{self.config.image_size}"
            )
        return data

    def configure_optimizers(self) -> dict[str, torch.optim.Optimizer]:
        """Adam for the generator and, for ``gan+l1``, for the discriminator.

        Also loads the ``inverse_model`` goal reader, so a bad one fails before any step.
        """
        c = self.config
        self.goal_reader()

        def adam(module: nn.Module) -> torch.optim.Optimizer:
            return torch.optim.Adam(module.parameters(), lr=c.lr, betas=(c.beta1, c.beta2))

        optimizers = {"generator": adam(self.generator)}
        if self.discriminator is not None:
            optimizers["discriminator"] = adam(self.discriminator)
        return optimizers

    def train_step(self, batch: dict, optimizers: dict[str, torch.optim.Optimizer]) -> dict:
        """One step; for ``gan+l1`` pix2pix's order: the discriminator, then the generator.

        With ``unroll > 1`` both see every goal of the chain (:meth:`_chain`) and their
        losses are the chain's means.

        Returns:
            ``loss`` (the generator's total), ``l1``, and ``gan_g`` and ``d_loss`` for
            ``gan+l1`` or ``l2`` for ``l2``; ``inverse`` (the goal reader's loss) with an
            ``inverse_weight``; with ``unroll > 1``, ``chain_l1`` (and ``chain_inverse``)
            of the chain's last goal. ``l1``, ``l2``, ``gan_g`` and ``inverse`` are the
            first goal's (comparable across ``unroll``).

        """
        steps = self._chain(batch)
        disc = self.discriminator
        d_loss = None
        if disc is not None:
            # discriminator: 0.5 * (BCE(D(x, fake), 0) + BCE(D(x, real), 1)), over the chain
            opt_d = optimizers["discriminator"]
            _set_requires_grad(disc, True)
            opt_d.zero_grad(set_to_none=True)
            halves = []
            for step in steps:
                x = step["input"].detach()
                d_fake = self.gan_loss(disc(torch.cat([x, step["fake"].detach()], 1)), False)
                d_real = self.gan_loss(disc(torch.cat([x, step["target"]], 1)), True)
                halves.append(0.5 * (d_fake + d_real))
            d_loss = torch.stack(halves).mean()
            d_loss.backward()
            opt_d.step()
            # generator: fool the (just updated, frozen) discriminator, stay near the target
            _set_requires_grad(disc, False)
        opt_g = optimizers["generator"]
        opt_g.zero_grad(set_to_none=True)
        out = self._summary([self._terms(step) for step in steps])
        out["loss"].backward()
        opt_g.step()
        if disc is not None:
            _set_requires_grad(disc, True)
            out["d_loss"] = d_loss
        if self.config.loss != "l2":
            del out["l2"]
        return {k: _item(v) for k, v in out.items()}

    def val_step(self, batch: dict) -> dict:
        """``l1`` (mean absolute error), ``l2`` (MSE) and ``loss`` (the training objective).

        For ``gan+l1`` the ``loss`` includes the discriminator's GAN term, evaluated like
        the generator in ``eval()`` mode; with an ``inverse_weight`` it includes the goal
        reader's loss, also reported as ``inverse``. With ``unroll > 1`` the ``loss`` is the
        chain's mean, ``chain_l1`` (and ``chain_inverse``) its last goal's, and ``l1``,
        ``l2`` and ``inverse`` the first goal's.
        """
        with _EvalMode(self):
            out = self._summary([self._terms(step) for step in self._chain(batch)])
        out.pop("gan_g", None)
        return {k: float(v) for k, v in out.items()}

    def generate(self, inputs: torch.Tensor) -> torch.Tensor:
        """The imagined goal ``s_{t+k}``, ``(N, 3, S, S)`` in [-1, 1] (eval mode, no grad).

        Args:
            inputs: ``(N, in_channels, S, S)`` in [-1, 1], laid out as the dataset's
                ``input`` (``cat(h_t frames, s_t, h_{t+k} frames)``); one sample may omit N.

        """
        c = self.config
        single = inputs.dim() == 3
        x = inputs[None] if single else inputs
        if x.dim() != 4 or x.shape[1:] != (c.in_channels, c.image_size, c.image_size):
            raise ValueError(
                f"goal generator inputs must be (N, {c.in_channels}, {c.image_size}, "
                f"{c.image_size}), got {tuple(inputs.shape)}"
            )
        with _EvalMode(self):
            out = self(x)
        return out[0] if single else out

    def sample_images(self, batch: dict, rows: int = 4) -> np.ndarray:
        """A uint8 grid, one row per sample: h_t | s_t | imagined s_{t+k} | true s_{t+k} | h_{t+k}.

        Args:
            batch: a batch of :class:`GoalGeneratorDataset` items.
            rows: at most this many samples (the first of the batch).

        """
        x = batch["input"][:rows]
        target = batch["target"][:rows]
        fake = self.generate(x)
        c = self.config.human_context
        n = 3 * (2 * c + 1)  # channels of each human window; its centre frame is frame c
        grid = []
        for i in range(x.shape[0]):
            panels = [
                x[i, 3 * c : 3 * c + 3],
                x[i, n : n + 3],
                fake[i],
                target[i],
                x[i, n + 3 + 3 * c : n + 6 + 3 * c],
            ]
            grid.append(np.concatenate([to_images(p)[0] for p in panels], axis=1))
        return np.concatenate(grid, axis=0)


__all__ = [
    "GANLoss",
    "GoalGenerator",
    "GoalGeneratorConfig",
    "LOSSES",
    "PRESETS",
    "PatchDiscriminator",
    "UnetGenerator",
    "UnetSkipBlock",
    "init_weights",
    "load_goal_reader",
    "preset",
]
