"""Checkpoints: weights plus the configuration that built them, loadable without unpickling code.

A checkpoint is one file written with :func:`torch.save` that holds only tensors, numbers,
strings, lists and dicts, so :func:`torch.load` reads it with ``weights_only=True`` (no
pickled classes, nothing executed). Its entries:

``format``, ``format_version``
    ``"baxter-imitate-checkpoint"`` and :data:`FORMAT_VERSION`.
``kind``
    the model's :attr:`~baxter_imitate.learning.model.TrainableModel.kind`.
``config``
    the model's configuration as JSON (every hyperparameter).
``model``, ``optimizers``
    the model's ``state_dict`` and each optimizer's, by name.
``epoch``, ``best``, ``history``
    epochs completed, the best validation metric so far, and the per-epoch log (JSON).
``dataset``, ``versions``
    JSON: the training file's path, task, image size, seed and format version; the
    package, MuJoCo and torch versions that wrote the checkpoint.

Files are written to a temporary name and renamed into place, so a crash leaves the
previous checkpoint whole. :func:`export_safetensors` writes the weights alone as
``.safetensors`` with the same metadata, the format to ship weights in;
:func:`load_checkpoint` reads either (a ``.safetensors`` file has no optimizer state, so it
can be evaluated but not resumed).
"""

from __future__ import annotations

import dataclasses
import json
import os
import pickle
import zipfile
from pathlib import Path
from typing import Any

import torch

FORMAT = "baxter-imitate-checkpoint"
FORMAT_VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint that is missing, corrupt, of another kind, size or format version."""


@dataclasses.dataclass
class Checkpoint:
    """A loaded checkpoint (see the module docstring for the fields)."""

    path: Path
    kind: str
    config: dict
    model: dict
    optimizers: dict
    epoch: int
    best: float
    history: list
    dataset: dict
    versions: dict

    @property
    def image_size(self) -> int:
        """The side of the images the model was trained on."""
        return int(self.config["image_size"])

    def build(self, model_class):
        """The model of this checkpoint, weights loaded, in eval mode."""
        if model_class.kind != self.kind:
            raise CheckpointError(
                f"{self.path} is a {self.kind!r} checkpoint, not a {model_class.kind!r} one"
            )
        model = model_class.from_config_dict(self.config)
        model.load_state_dict(self.model)
        model.dataset = dict(self.dataset)  # what it was trained on (task, pairing rate ...)
        return model.eval()


def file_sha256(path: str | Path) -> str:
    """The sha256 hex digest of a file (what result files and shipped manifests record)."""
    import hashlib

    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def versions() -> dict:
    """The package, MuJoCo and torch versions (recorded in every checkpoint)."""
    import mujoco

    import baxter_imitate

    return {
        "baxter_imitate": baxter_imitate.__version__,
        "mujoco": mujoco.__version__,
        "torch": torch.__version__,
    }


def save_checkpoint(
    path: str | Path,
    model,
    optimizers: dict,
    epoch: int,
    best: float,
    history: list,
    dataset: dict,
) -> Path:
    """Write a checkpoint atomically (temporary file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "kind": model.kind,
        "config": json.dumps(model.config_dict(), sort_keys=True),
        "model": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        "optimizers": {name: opt.state_dict() for name, opt in optimizers.items()},
        "epoch": int(epoch),
        "best": float(best),
        "history": json.dumps(history),
        "dataset": json.dumps(dataset, sort_keys=True),
        "versions": json.dumps(versions(), sort_keys=True),
    }
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    torch.save(payload, tmp)
    os.replace(tmp, path)
    return path


def load_checkpoint(
    path: str | Path, kind: str | None = None, image_size: int | None = None
) -> Checkpoint:
    """Read a checkpoint (``weights_only``) and check what it is.

    Args:
        path: the file.
        kind: the model kind the caller needs (``None``: any).
        image_size: the image side the caller will feed it (``None``: any).

    Raises:
        CheckpointError: for a missing, empty, truncated or damaged file (a ``.pt`` file's
            zip CRC-32s are checked, which torch does not do), a foreign one, another format
            version, another kind or another image size (the message names the file, says
            which and what to do: retrain or re-export, or reinstall for shipped weights).

    """
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"no checkpoint at {path}; train one with `baxter-imitate train ...`")
    if path.suffix == ".safetensors":
        return _check(_load_safetensors(path), kind, image_size)
    try:
        raw: Any = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many kinds for a damaged or foreign file
        what = _zip_damage(path)
        if what is None and isinstance(err, pickle.UnpicklingError):  # whole, but not ours
            what = (
                "holds pickled Python objects, which are not loaded (weights_only, for "
                "safety): it is not a baxter-imitate checkpoint"
            )
        elif what is None:
            what = f"is damaged or of another kind ({type(err).__name__}: {_first_line(err)})"
        raise CheckpointError(
            f"{path} cannot be read as a checkpoint: it {what}; {_remedy(path)}"
        ) from err
    # torch.load does not check the zip's CRC-32s: flipped bytes in a tensor would load
    # as wrong weights, silently
    damage = _zip_damage(path)
    if damage:
        raise CheckpointError(
            f"{path} cannot be read as a checkpoint: it {damage}; {_remedy(path)}"
        )
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        raise CheckpointError(
            f"{path} is not a baxter-imitate checkpoint (a torch file of something else): pass "
            "a checkpoint that `baxter-imitate train` wrote (RUN/best.pt, RUN/last.pt)"
        )
    if raw.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{path} has checkpoint format version {raw.get('format_version')}; this "
            f"baxter-imitate reads version {FORMAT_VERSION}: retrain, or install the version "
            f"that wrote it ({json.loads(raw.get('versions', '{}')).get('baxter_imitate')})"
        )
    try:
        ckpt = Checkpoint(
            path=path,
            kind=str(raw["kind"]),
            config=json.loads(raw["config"]),
            model=raw["model"],
            optimizers=raw["optimizers"],
            epoch=int(raw["epoch"]),
            best=float(raw["best"]),
            history=json.loads(raw["history"]),
            dataset=json.loads(raw["dataset"]),
            versions=json.loads(raw["versions"]),
        )
    except (KeyError, TypeError, ValueError) as err:  # an entry missing or not what we wrote
        raise CheckpointError(f"{path} is damaged: {_bad_entry(err)}; {_remedy(path)}") from err
    return _check(ckpt, kind, image_size)


def _bad_entry(err: Exception) -> str:
    """What a missing (``KeyError``) or unreadable entry of a checkpoint's header says."""
    if isinstance(err, KeyError):
        return f"it has no {err} entry"
    return f"an entry cannot be read ({type(err).__name__}: {_first_line(err)})"


def _first_line(err: BaseException, limit: int = 200) -> str:
    """The first line of an error's message, cut to ``limit`` characters (torch's run long)."""
    lines = str(err).strip().splitlines()
    return lines[0][:limit] if lines else ""


def _zip_damage(path: Path) -> str | None:
    """What is wrong with ``path`` as the zip file :func:`torch.save` writes, or ``None``.

    Reads every entry, so that a CRC-32 mismatch (bytes changed on disk or in a copy) is
    found; entries written without a checksum (CRC 0) are not checked.
    """
    with open(path, "rb") as f:
        head = f.read(4)
    if not head:
        return "is empty (0 bytes)"
    if head != b"PK\x03\x04":
        return (
            "is not a file that torch.save writes (a file of another kind, or one damaged at "
            "its start)"
        )
    try:
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                if info.CRC == 0 and info.file_size:
                    continue
                with z.open(info) as entry:
                    while entry.read(1 << 24):
                        pass
    except zipfile.BadZipFile as err:
        if "CRC" in str(err):
            return f"is damaged (its bytes do not match their checksums: {err})"
        return (
            f"is truncated or damaged: its zip directory cannot be read ({err}; cut off by a "
            "crash, a full disk or an incomplete copy?)"
        )
    except (OSError, EOFError, NotImplementedError, ValueError) as err:
        return f"is damaged ({type(err).__name__}: {err})"
    return None


def _remedy(path: Path) -> str:
    """What to do about an unreadable checkpoint: reinstall shipped weights, else remake it."""
    from baxter_imitate.learning.shipped import reinstall_hint, weights_root

    if path.resolve().is_relative_to(weights_root().resolve()):
        return reinstall_hint()
    if path.suffix == ".safetensors":
        return (
            "export it again from its training run (`baxter-imitate export-weights RUN --out "
            "DIR`), or retrain"
        )
    return (
        "retrain it with `baxter-imitate train ...` (for a run's damaged last.pt: delete it and "
        "rerun that command to start the run over), or copy it again from an intact copy"
    )


def _load_safetensors(path: Path) -> Checkpoint:
    """A checkpoint of the weights and header :func:`export_safetensors` wrote."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file, safe_open

    try:
        with safe_open(str(path), framework="pt") as f:
            meta = f.metadata() or {}
        tensors = load_file(str(path))
    except (SafetensorError, OSError, ValueError) as err:
        what = "is empty (0 bytes)" if path.stat().st_size == 0 else "is truncated or damaged"
        raise CheckpointError(
            f"{path} cannot be read as safetensors: it {what} ({_first_line(err)}); "
            + _remedy(path)
        ) from err
    if meta.get("format") != FORMAT:
        raise CheckpointError(
            f"{path} holds no baxter-imitate metadata: not one of our exports (write one with "
            "`baxter-imitate export-weights`)"
        )
    try:
        return Checkpoint(
            path=path,
            kind=meta["kind"],
            config=json.loads(meta["config"]),
            model=tensors,
            optimizers={},
            epoch=int(meta.get("epoch", 0)),
            best=float("nan"),
            history=[],
            dataset=json.loads(meta.get("dataset", "{}")),
            versions=json.loads(meta.get("versions", "{}")),
        )
    except (KeyError, ValueError) as err:
        raise CheckpointError(f"{path} is damaged: {_bad_entry(err)}; {_remedy(path)}") from err


def _check(ckpt: Checkpoint, kind: str | None, image_size: int | None) -> Checkpoint:
    """``ckpt`` if it is of ``kind`` and ``image_size`` (when given); else a clear error."""
    path = ckpt.path
    if kind is not None and ckpt.kind != kind:
        raise CheckpointError(
            f"{path} is a {ckpt.kind!r} checkpoint where a {kind!r} one is needed"
        )
    if image_size is not None and ckpt.image_size != int(image_size):
        raise CheckpointError(
            f"{path} was trained on {ckpt.image_size}x{ckpt.image_size} images, not "
            f"{image_size}x{image_size}: use data (or an env) of its size, or retrain"
        )
    return ckpt


def export_safetensors(ckpt: Checkpoint, out: str | Path) -> Path:
    """Write a checkpoint's weights as ``.safetensors``, its metadata in the header."""
    from safetensors.torch import save_file

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    metadata = {
        "format": FORMAT,
        "kind": ckpt.kind,
        "config": json.dumps(ckpt.config, sort_keys=True),
        "dataset": json.dumps(ckpt.dataset, sort_keys=True),
        "versions": json.dumps(ckpt.versions, sort_keys=True),
        "epoch": str(ckpt.epoch),
    }
    tensors = {k: v.contiguous() for k, v in ckpt.model.items()}
    tmp = out.with_name(f"{out.name}.tmp{os.getpid()}")
    save_file(tensors, str(tmp), metadata=metadata)
    os.replace(tmp, out)
    return out
