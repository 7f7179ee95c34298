"""The contract between a model and the training loop.

A model says how to compute its losses; :func:`~baxter_imitate.learning.trainer.train`
does everything else (devices, seeding, data loading, epochs, progress, logs, checkpoints,
resume). The pattern is pix2pix's ``optimize_parameters``: one model may own several
optimizers (a GAN's generator and discriminator), so :meth:`TrainableModel.train_step`
runs its own backward passes and optimizer steps.
"""

from __future__ import annotations

import abc
import dataclasses
from typing import Any, ClassVar

import torch
from torch import nn


class TrainableModel(nn.Module, abc.ABC):
    """A network the training loop can train, checkpoint and resume.

    Subclasses set :attr:`kind` (the name checkpoints are checked against) and
    :attr:`config_class` (a frozen dataclass holding every hyperparameter, JSON-ready
    fields only), build their layers in ``__init__(config)`` and implement the abstract
    methods. The trainer reads three fields of every config: ``image_size`` (the side of
    the dataset images the model expects), ``epochs`` and ``batch_size``.

    Attributes:
        kind: checkpoint kind, e.g. ``"goal_generator"``.
        config_class: the dataclass type of :attr:`config`.
        config: the configuration the model was built from.
        val_metric: the key of :meth:`val_step`'s output that picks the ``best`` checkpoint
            (lower is better).

    """

    kind: ClassVar[str] = ""
    config_class: ClassVar[type] = object
    val_metric: ClassVar[str] = "loss"

    def __init__(self, config: Any) -> None:
        super().__init__()
        if not isinstance(config, self.config_class):
            raise TypeError(
                f"{type(self).__name__} needs a {self.config_class.__name__}, "
                f"got {type(config).__name__}"
            )
        self.config = config

    @abc.abstractmethod
    def make_dataset(self, path, split: str) -> torch.utils.data.Dataset:
        """The dataset of this model's samples from a paired dataset file's split."""

    def make_datasets(self, paths, split: str) -> torch.utils.data.Dataset:
        """The split over several files: :meth:`make_dataset` of each, concatenated.

        A model that fits something on the train split (a normaliser) overrides this to fit
        it on every file; one file gives :meth:`make_dataset`'s dataset itself.
        """
        parts = [self.make_dataset(path, split) for path in paths]
        return parts[0] if len(parts) == 1 else torch.utils.data.ConcatDataset(parts)

    @abc.abstractmethod
    def configure_optimizers(self) -> dict[str, torch.optim.Optimizer]:
        """The optimizers, by name (their state is checkpointed under these names)."""

    @abc.abstractmethod
    def train_step(self, batch: dict, optimizers: dict[str, torch.optim.Optimizer]) -> dict:
        """One optimisation step on a batch (already on the device); returns float losses."""

    @abc.abstractmethod
    def val_step(self, batch: dict) -> dict:
        """Float losses/metrics of a batch under ``torch.no_grad`` and ``eval()``."""

    def end_epoch(self, epoch: int, optimizers: dict) -> None:
        """Hook at the end of each training epoch (e.g. a learning-rate schedule)."""

    def sample_images(self, batch: dict):
        """An ``(H, W, 3)`` uint8 image to save after each epoch, or ``None``."""
        return None

    def config_dict(self) -> dict:
        """The configuration as plain JSON-ready data."""
        return dataclasses.asdict(self.config)

    @classmethod
    def from_config_dict(cls, data: dict) -> TrainableModel:
        """Build the model from :meth:`config_dict` output (unknown keys are refused)."""
        fields = {f.name for f in dataclasses.fields(cls.config_class)}
        unknown = set(data) - fields
        if unknown:
            raise ValueError(
                f"{cls.kind} config has unknown fields {sorted(unknown)}: the checkpoint was "
                "written by another version of the model"
            )
        return cls(cls.config_class(**data))


class LinearDecay:
    """pix2pix's learning-rate schedule, for a model whose config has ``decay_epochs``.

    The rate is ``config.lr`` for the first ``epochs - decay_epochs`` epochs, then falls
    linearly: ``(epochs - epoch) / (decay_epochs + 1)`` of it in 0-based ``epoch`` (100/101
    .. 1/101 over the paper's last 100 epochs; 0 decay epochs: constant). Mix it in before
    :class:`TrainableModel`; the trainer calls :meth:`end_epoch` after every epoch.
    """

    def lr_factor(self, epoch: int) -> float:
        """The learning rate's multiplier during 0-based ``epoch``."""
        return decay_factor(self.config.epochs, self.config.decay_epochs, epoch)

    def end_epoch(self, epoch: int, optimizers: dict) -> None:
        """Set every optimizer's lr for the next epoch (``epoch``: the 0-based one just ended).

        The rate is a function of the epoch alone (not a running product), so a resumed run
        gets the same schedule.
        """
        lr = self.config.lr * self.lr_factor(epoch + 1)
        for optimizer in optimizers.values():
            for group in optimizer.param_groups:
                group["lr"] = lr


def decay_factor(epochs: int, decay_epochs: int, epoch: int) -> float:
    """:class:`LinearDecay`'s multiplier during 0-based ``epoch`` of an ``epochs`` run."""
    return min(1.0, max(1, epochs - epoch) / (decay_epochs + 1))


def check_decay_epochs(config) -> None:
    """Check a config's ``decay_epochs`` against its ``epochs`` (see :class:`LinearDecay`).

    Raises:
        ValueError: for a negative or non-integer value, or more decay epochs than epochs.

    """
    value = config.decay_epochs
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"decay_epochs must be a non-negative integer, got {value!r}")
    if value > config.epochs:
        raise ValueError(f"decay_epochs ({value}) cannot exceed epochs ({config.epochs})")


class AdamModel(TrainableModel):
    """A model trained by one Adam optimizer on one loss: most of this package's models.

    Subclasses implement :meth:`losses`; the optimizer (named ``"model"``) takes the
    config's ``lr`` and ``weight_decay``, :meth:`train_step` backs the loss through one step
    and :meth:`val_step` returns the metrics of a batch under ``torch.no_grad``.
    """

    @abc.abstractmethod
    def losses(self, batch: dict, train: bool) -> tuple[torch.Tensor, dict]:
        """The loss to minimise and the float metrics of a batch (``train``: for a step)."""

    def configure_optimizers(self) -> dict[str, torch.optim.Optimizer]:
        """One Adam over every parameter (``config.lr``, ``config.weight_decay``)."""
        return {
            "model": torch.optim.Adam(
                self.parameters(), lr=self.config.lr, weight_decay=self.config.weight_decay
            )
        }

    def train_step(self, batch: dict, optimizers: dict[str, torch.optim.Optimizer]) -> dict:
        """:meth:`losses` of the batch, one Adam step; returns its metrics."""
        opt = optimizers["model"]
        loss, out = self.losses(batch, train=True)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        return out

    def val_step(self, batch: dict) -> dict:
        """:meth:`losses`' metrics of the batch, without a step."""
        with torch.no_grad():
            _, out = self.losses(batch, train=False)
        return out


def choose_preset(presets: dict, name: str, overrides: dict, what: str):
    """``presets[name]`` with ``overrides`` replaced: every model module's ``preset``.

    Raises:
        ValueError: for an unknown preset or field name (the message lists the valid ones,
            naming the model as ``what``), or an invalid value (the config's own check).

    """
    if name not in presets:
        raise ValueError(f"unknown {what} preset {name!r}; presets: {sorted(presets)}")
    base = presets[name]
    fields = [f.name for f in dataclasses.fields(base)]
    unknown = sorted(set(overrides) - set(fields))
    if unknown:
        raise ValueError(f"unknown {what} config fields {unknown}; fields: {sorted(fields)}")
    return dataclasses.replace(base, **overrides)
