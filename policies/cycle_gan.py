"""CycleGAN as a goal generator: Table 1's unpaired ablation of the paper's pix2pix model.

Two generators translate single frames between the domains, ``G: H -> S`` (a human frame
into the robot's view) and ``F: S -> H``, each judged by its own unconditional PatchGAN,
``D_S`` (robot views) and ``D_H`` (human frames). They learn from *unpaired* frames
(:class:`~baxter_imitate.data.loaders.UnpairedImageDataset`: a human frame and a robot frame
of another demo): least-squares GAN terms, cycle consistency ``|F(G(h)) - h| + |G(F(s)) -
s|`` weighted by ``lambda_cycle = 10`` and, optionally, the identity terms ``|G(s) - s|``
and ``|F(h) - h|``, with image pools of earlier fakes for the discriminators. All as in
CycleGAN's code (Zhu et al. 2017, ``models/cycle_gan_model.py``), written here in plain
torch from the building blocks of :mod:`baxter_imitate.policies.goal_generator`.

As a goal generator it imagines ``s_{t+k} = G(h_{t+k})``: the future human frame alone,
translated, without the current views ``h_t`` and ``s_t`` that the paper's generator is
conditioned on. :meth:`CycleGAN.generate` takes the hierarchy's input layout
``cat(h_t, s_t, h_{t+k})`` so it stands in for
:class:`~baxter_imitate.policies.goal_generator.GoalGenerator` in the policy and in Table 1
(``benchmarks/goal_generator.py``); its validation metric is the pix2pix model's, the L1 of
``G(h_{t+k})`` against the true ``s_{t+k}`` on the same paired val samples.

The generator is the pix2pix U-Net (CycleGAN's ``--netG unet_128`` option) rather than
CycleGAN's default ResNet, so this ablation differs from the paper's model only in what it
is trained on (unpaired frames) and how (cycle consistency instead of paired L1), not in the
network; batch norm as in the U-Net (CycleGAN's default is instance norm, which batch norm
at the paper preset's batch of 1 equals in training).
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from baxter_imitate.policies.goal_generator import (
    GANLoss,
    PatchDiscriminator,
    UnetGenerator,
    _EvalMode,
    _set_requires_grad,
    init_weights,
)
from torch import nn

from baxter_imitate.data.loaders import GoalGeneratorDataset, UnpairedImageDataset, to_images
from baxter_imitate.learning.model import (
    LinearDecay,
    TrainableModel,
    check_decay_epochs,
    choose_preset,
)


@dataclasses.dataclass(frozen=True)
class CycleGANConfig:
    """Every hyperparameter of the CycleGAN goal generator; defaults are CycleGAN's code.

    ``# paper:`` comments give the value of CycleGAN's code (the paper names CycleGAN but
    gives none of its settings) or of the paper's own goal generator where the two must
    agree (image size, ``k``). :data:`PRESETS` holds ``paper`` (these defaults) and ``cpu``.

    The ``cpu`` preset trains on the 46,000 human frames of pour64's 230 train demos at
    64 px in under an hour on this project's 2-core machine: ngf 12 and ndf 16 (half the
    pix2pix ``cpu`` widths), batch 16, no identity terms, 3 epochs (8,625 steps, about the
    pix2pix ``cpu`` preset's 8,200) at a constant lr, one loader worker. Measured (torch
    2.13 CPU, one ``train_step`` on pour64 batches, the minimum CPU time of 11 steps, which
    does not depend on other jobs on the cores): batch 16 0.28 s of one core a step, ~57
    samples/s on one thread, so an epoch is <= 13.5 min and 3 epochs <= 41 min before the
    second thread helps (validation, ~5,500 samples forward only, adds ~1 min an epoch);
    batch 8 runs ~43 samples/s (small convolutions are overhead-bound), and the identity
    terms cost ~40 % more a step (41 samples/s at batch 16), which is why they are left
    out here (CycleGAN's own option; they would also ask a translation that changes the
    viewpoint to leave an image of the other domain alone).

    What the ``cpu`` preset trades away against CycleGAN's settings: a quarter of the
    pixels, ~1/40 of each generator's weights (1.0 M vs 41.8 M: ngf 12 vs 64), a quarter
    of the discriminators' width (1/16 of their weights), batch 16 instead of 1 and 3
    epochs instead of 100 + 100: expect blurrier translations than a full CycleGAN's.

    Attributes:
        image_size: side of the (square) images; a power of two >= 16.
        k: steps between the current frame and the goal frame (the human frame ``h_{t+k}``
            translated into ``s_{t+k}``): the validation samples' and the hierarchy's.
        base_filters: filters of each generator's first level (CycleGAN ``ngf``).
        disc_filters: filters of each discriminator's first layer (CycleGAN ``ndf``).
        disc_layers: stride-2 convolutions of the PatchGANs (3: 70x70 patches).
        lambda_cycle: weight of each cycle-consistency L1 term (``lambda_A = lambda_B``).
        lambda_identity: weight of the identity terms relative to ``lambda_cycle``
            (CycleGAN's ``lambda_identity``; 0 leaves them out).
        pool_size: earlier fakes each discriminator may be shown (0: only the latest).
        lr: Adam learning rate of both optimizers.
        beta1: Adam beta1.
        beta2: Adam beta2.
        batch_size: samples per step.
        epochs: training epochs in all (decay included); an epoch is every human frame
            of the train split once.
        decay_epochs: the last epochs over which the learning rate falls linearly
            (CycleGAN's ``n_epochs_decay``; 0: constant).
        dropout: dropout probability in the generators' inner 8ngf decoder blocks.
        init_gain: standard deviation of the N(0, gain) weight initialisation.
        num_workers: DataLoader worker processes the trainer starts.

    """

    image_size: int = 128  # paper (its goal generator): 128
    k: int = 10  # paper (its goal generator): 10 steps of 200
    base_filters: int = 64  # CycleGAN ngf: 64
    disc_filters: int = 64  # CycleGAN ndf: 64
    disc_layers: int = 3  # CycleGAN n_layers_D: 3 (70x70 PatchGAN)
    lambda_cycle: float = 10.0  # CycleGAN lambda_A = lambda_B: 10
    lambda_identity: float = 0.5  # CycleGAN lambda_identity: 0.5
    pool_size: int = 50  # CycleGAN pool_size: 50
    lr: float = 2e-4  # CycleGAN: 2e-4
    beta1: float = 0.5  # CycleGAN: 0.5
    beta2: float = 0.999  # CycleGAN: 0.999
    batch_size: int = 1  # CycleGAN: 1
    epochs: int = 200  # CycleGAN: 100 + 100 decay
    decay_epochs: int = 100  # CycleGAN n_epochs_decay: 100
    dropout: float = 0.0  # CycleGAN: no_dropout (its cycle_gan default)
    init_gain: float = 0.02  # CycleGAN: N(0, 0.02)
    num_workers: int = 4  # CycleGAN --num_threads: 4

    def __post_init__(self) -> None:
        size = self.image_size
        if not isinstance(size, int) or size < 16 or size & (size - 1):
            raise ValueError(
                f"image_size must be a power of two >= 16, got {size!r}: the U-Net halves the "
                "side at each of its log2(image_size) levels down to a 1x1 bottleneck; "
                "generate the dataset at such a size (--image-size)"
            )
        for name in ("k", "base_filters", "disc_filters", "disc_layers", "batch_size", "epochs"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name in ("pool_size", "num_workers"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 0:
                raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
        check_decay_epochs(self)
        if size < 2 ** (self.disc_layers + 2):
            raise ValueError(
                f"a PatchGAN of disc_layers={self.disc_layers} needs image_size >= "
                f"{2 ** (self.disc_layers + 2)} (its patch map would be empty at {size}); "
                "lower disc_layers or raise image_size"
            )
        for name in ("lr", "init_gain"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        for name in ("lambda_cycle", "lambda_identity"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        for name in ("beta1", "beta2"):
            if not 0 <= getattr(self, name) < 1:
                raise ValueError(f"{name} must be in [0, 1), got {getattr(self, name)!r}")
        if not 0 <= self.dropout < 1:
            raise ValueError(f"dropout must be in [0, 1), got {self.dropout!r}")

    @property
    def human_context(self) -> int:
        """Extra human frames around ``h_t`` and ``h_{t+k}`` in the input: none (one frame)."""
        return 0

    @property
    def in_channels(self) -> int:
        """Channels of :meth:`CycleGAN.generate`'s input, ``cat(h_t, s_t, h_{t+k})``."""
        return 9


PRESETS: dict[str, CycleGANConfig] = {
    "paper": CycleGANConfig(),
    "cpu": CycleGANConfig(
        image_size=64,
        base_filters=12,
        disc_filters=16,
        lambda_identity=0.0,
        batch_size=16,
        epochs=3,
        decay_epochs=0,
        num_workers=1,
    ),
}


def preset(name: str, **overrides) -> CycleGANConfig:
    """A preset configuration with some fields replaced.

    Args:
        name: a key of :data:`PRESETS` (``"paper"`` or ``"cpu"``).
        **overrides: fields of :class:`CycleGANConfig` to change.

    Raises:
        ValueError: an unknown preset or field, or an invalid resulting configuration.

    """
    return choose_preset(PRESETS, name, overrides, "CycleGAN")


class ImagePool(nn.Module):
    """CycleGAN's history of generated images, so a discriminator also sees older fakes.

    Until the pool is full every image is stored and returned; then each image is, with
    probability 1/2, returned as is, or swapped with a random stored one (which is
    returned instead). The stored images are buffers, so a checkpoint keeps them and a
    resumed run continues with the same pool; draws come from torch's generator.

    Args:
        size: images kept (0: the pool returns its input).
        image_size: side of the (3-channel) images.

    """

    def __init__(self, size: int, image_size: int) -> None:
        super().__init__()
        self.size = int(size)
        self.register_buffer("images", torch.zeros(self.size, 3, image_size, image_size))
        self.register_buffer("count", torch.zeros((), dtype=torch.long))

    @torch.no_grad()
    def query(self, images: torch.Tensor) -> torch.Tensor:
        """The images to show the discriminator for ``images`` ``(N, 3, S, S)`` (detached)."""
        images = images.detach()
        if self.size == 0:
            return images
        out = []
        for image in images:
            n = int(self.count)
            if n < self.size:
                self.images[n] = image
                self.count += 1
                out.append(image)
            elif float(torch.rand(())) < 0.5:
                i = int(torch.randint(0, self.size, ()))
                out.append(self.images[i].clone())
                self.images[i] = image
            else:
                out.append(image)
        return torch.stack(out)


class CycleGAN(LinearDecay, TrainableModel):
    """CycleGAN between human frames and robot views, used as a goal generator.

    ``gen_hs`` (``G: H -> S``) and ``gen_sh`` (``F: S -> H``): two
    :class:`~baxter_imitate.policies.goal_generator.UnetGenerator` of 3 channels in and out;
    ``disc_s`` and ``disc_h``: two unconditional
    :class:`~baxter_imitate.policies.goal_generator.PatchDiscriminator`, of robot views and
    of human frames; ``pool_s`` and ``pool_h``: the :class:`ImagePool` of their fakes.
    Validation, :meth:`translate` and :meth:`generate` run in ``eval()`` mode (running
    batch-norm statistics): goals are deterministic, as the pix2pix goal generator's.

    Args:
        config: the hyperparameters.

    """

    kind = "cycle_gan"
    config_class = CycleGANConfig
    val_metric = "l1"  # mean |G(h_{t+k}) - s_{t+k}| on the paired val split, as pix2pix's

    def __init__(self, config: CycleGANConfig | None = None) -> None:
        super().__init__(CycleGANConfig() if config is None else config)
        c = self.config

        def generator() -> UnetGenerator:
            return UnetGenerator(3, 3, c.image_size, c.base_filters, c.dropout)

        self.gen_hs, self.gen_sh = generator(), generator()
        self.disc_s = PatchDiscriminator(3, c.disc_filters, c.disc_layers)
        self.disc_h = PatchDiscriminator(3, c.disc_filters, c.disc_layers)
        self.pool_s = ImagePool(c.pool_size, c.image_size)
        self.pool_h = ImagePool(c.pool_size, c.image_size)
        self.gan_loss = GANLoss("lsgan")
        init_weights(self, c.init_gain)

    # ------------------------------------------------------------------------ the contract
    def make_dataset(self, path: str | Path, split: str):
        """Unpaired frames for ``train``; the goal generator's paired samples otherwise.

        Validation must measure the goal generator's task, ``s_{t+k}`` from ``h_{t+k}``
        against the truth, on the very samples the pix2pix model is validated on
        (:class:`~baxter_imitate.data.loaders.GoalGeneratorDataset` at this ``k``); the
        training frames stay unpaired.

        Raises:
            ValueError: the file's images are not ``config.image_size`` on a side.

        """
        if split == "train":
            data = UnpairedImageDataset(path, split)
        else:
            data = GoalGeneratorDataset(path, split, k=self.config.k)
        if data.image_size != self.config.image_size:
            raise ValueError(
                f"{path} has {data.image_size} px images but the CycleGAN is configured for "
                f"{self.config.image_size} px: pass --image-size {data.image_size}"
            )
        return data

    def configure_optimizers(self) -> dict[str, torch.optim.Optimizer]:
        """One Adam for both generators, one for both discriminators (as CycleGAN's code)."""
        c = self.config

        def adam(*modules: nn.Module) -> torch.optim.Optimizer:
            params = itertools.chain(*(m.parameters() for m in modules))
            return torch.optim.Adam(params, lr=c.lr, betas=(c.beta1, c.beta2))

        return {
            "generators": adam(self.gen_hs, self.gen_sh),
            "discriminators": adam(self.disc_s, self.disc_h),
        }

    def _generator_losses(self, h: torch.Tensor, s: torch.Tensor) -> tuple[dict, dict]:
        """The generators' loss terms for human frames ``h`` and robot views ``s``.

        Returns:
            ``(terms, fakes)``: ``terms`` holds ``loss`` (their weighted sum), ``gan_s``,
            ``gan_h``, ``cycle_h``, ``cycle_s`` and, with identity terms, ``idt_s`` and
            ``idt_h`` (tensors); ``fakes`` the translations ``s`` (``G(h)``) and ``h``
            (``F(s)``).

        """
        c = self.config
        fake_s, fake_h = self.gen_hs(h), self.gen_sh(s)
        terms = {
            "gan_s": self.gan_loss(self.disc_s(fake_s), True),
            "gan_h": self.gan_loss(self.disc_h(fake_h), True),
            "cycle_h": F.l1_loss(self.gen_sh(fake_s), h),
            "cycle_s": F.l1_loss(self.gen_hs(fake_h), s),
        }
        loss = (
            terms["gan_s"] + terms["gan_h"] + c.lambda_cycle * (terms["cycle_h"] + terms["cycle_s"])
        )
        if c.lambda_identity > 0:
            terms["idt_s"] = F.l1_loss(self.gen_hs(s), s)
            terms["idt_h"] = F.l1_loss(self.gen_sh(h), h)
            loss = loss + c.lambda_cycle * c.lambda_identity * (terms["idt_s"] + terms["idt_h"])
        return {"loss": loss, **terms}, {"s": fake_s, "h": fake_h}

    def train_step(self, batch: dict, optimizers: dict[str, torch.optim.Optimizer]) -> dict:
        """One step in CycleGAN's order: both generators, then both discriminators.

        Args:
            batch: :class:`~baxter_imitate.data.loaders.UnpairedImageDataset` items
                (``human``, ``robot``).
            optimizers: :meth:`configure_optimizers`'s.

        Returns:
            The generators' ``loss`` and its terms (see :meth:`_generator_losses`), and the
            discriminators' ``d_s`` and ``d_h`` (each ``0.5 * (real + fake)``).

        """
        h, s = batch["human"], batch["robot"]
        opt_g, opt_d = optimizers["generators"], optimizers["discriminators"]
        # generators: fool the frozen discriminators, close both cycles
        for disc in (self.disc_s, self.disc_h):
            _set_requires_grad(disc, False)
        opt_g.zero_grad(set_to_none=True)
        terms, fakes = self._generator_losses(h, s)
        terms["loss"].backward()
        opt_g.step()
        for disc in (self.disc_s, self.disc_h):
            _set_requires_grad(disc, True)
        # discriminators: real vs a fake drawn from the pool of recent ones
        opt_d.zero_grad(set_to_none=True)
        d_s = self._disc_loss(self.disc_s, s, self.pool_s.query(fakes["s"]))
        d_h = self._disc_loss(self.disc_h, h, self.pool_h.query(fakes["h"]))
        (d_s + d_h).backward()
        opt_d.step()
        return {
            **{k: float(v.detach()) for k, v in terms.items()},
            "d_s": float(d_s.detach()),
            "d_h": float(d_h.detach()),
        }

    def _disc_loss(self, disc: nn.Module, real: torch.Tensor, fake: torch.Tensor) -> torch.Tensor:
        return 0.5 * (self.gan_loss(disc(real), True) + self.gan_loss(disc(fake), False))

    def val_step(self, batch: dict) -> dict:
        """``l1`` and ``l2`` of ``G(h_{t+k})`` against ``s_{t+k}``, and the generators' losses.

        Args:
            batch: :class:`~baxter_imitate.data.loaders.GoalGeneratorDataset` items at
                ``config.k`` (``human_tk``, ``target``).

        Returns:
            ``l1`` (the val metric, as the pix2pix model's), ``l2`` (MSE), and ``loss``,
            ``cycle_h`` and ``cycle_s`` of the generators' objective on the pair, evaluated
            like the translation in ``eval()`` mode.

        """
        h, s = batch["human_tk"], batch["target"]
        with _EvalMode(self):
            terms, fakes = self._generator_losses(h, s)
            l1, l2 = F.l1_loss(fakes["s"], s), F.mse_loss(fakes["s"], s)
        keep = ("loss", "cycle_h", "cycle_s")
        return {"l1": float(l1), "l2": float(l2), **{k: float(terms[k]) for k in keep}}

    # ---------------------------------------------------------------------- as a generator
    def translate(self, human: torch.Tensor) -> torch.Tensor:
        """``G(h)``: human frames ``(N, 3, S, S)`` in [-1, 1] as robot views (eval, no grad)."""
        c = self.config
        if human.dim() != 4 or human.shape[1:] != (3, c.image_size, c.image_size):
            raise ValueError(
                f"CycleGAN translates (N, 3, {c.image_size}, {c.image_size}) human frames, "
                f"got {tuple(human.shape)}"
            )
        with _EvalMode(self):
            return self.gen_hs(human)

    def generate(self, inputs: torch.Tensor) -> torch.Tensor:
        """The imagined goal ``s_{t+k} = G(h_{t+k})``, ``(N, 3, S, S)`` in [-1, 1].

        The goal generator's call: ``inputs`` laid out as its dataset's ``input``,
        ``cat(h_t, s_t, h_{t+k})`` ``(N, 9, S, S)`` (one sample may omit N); only the last
        frame, ``h_{t+k}``, is translated.
        """
        c = self.config
        single = inputs.dim() == 3
        x = inputs[None] if single else inputs
        if x.dim() != 4 or x.shape[1:] != (c.in_channels, c.image_size, c.image_size):
            raise ValueError(
                f"goal generator inputs must be (N, {c.in_channels}, {c.image_size}, "
                f"{c.image_size}) = cat(h_t, s_t, h_t+k), got {tuple(inputs.shape)}"
            )
        out = self.translate(x[:, -3:])
        return out[0] if single else out

    def sample_images(self, batch: dict, rows: int = 4) -> np.ndarray:
        """A uint8 grid, one row per sample: h_{t+k} | G(h) | true s_{t+k} | F(s) | F(G(h)).

        Args:
            batch: a batch of :class:`~baxter_imitate.data.loaders.GoalGeneratorDataset`
                items (the validation batch the trainer passes).
            rows: at most this many samples (the first of the batch).

        """
        h, s = batch["human_tk"][:rows], batch["target"][:rows]
        with _EvalMode(self):
            fake_s = self.gen_hs(h)
            panels = [h, fake_s, s, self.gen_sh(s), self.gen_sh(fake_s)]
        grid = [np.concatenate([to_images(p[i])[0] for p in panels], axis=1) for i in range(len(h))]
        return np.concatenate(grid, axis=0)


__all__ = ["PRESETS", "CycleGAN", "CycleGANConfig", "ImagePool", "preset"]
