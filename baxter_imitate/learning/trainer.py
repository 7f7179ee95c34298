"""The one training loop: every model of the package trains through :func:`train`.

A model (:class:`~baxter_imitate.learning.model.TrainableModel`) says how to compute its
losses; this loop owns the rest:

* **Checks before any work**: the dataset file exists, is complete and readable, has
  samples in the train and val splits, and its image size is the model's; a resumed run's
  checkpoint is of the same kind, configuration, task and image size, and the run resumes
  with the seed and epoch size (``steps_per_epoch``, ``val_batches``) its ``run.json``
  records.
* **Several files** (``data`` a list; ``--data`` repeated): each split is the
  concatenation of the files' splits (the paper's "all tasks" models); the files must
  have one image size, and the run's task is their tasks joined by ``+`` (``pour+place``).
  Each file's task is recorded in the checkpoint's ``dataset["files"]``. Tasks differ in
  length, so a plain shuffle gives a long task more steps; ``balance_tasks``
  (``--balance-tasks``) draws every epoch's samples so each task gets an even share
  (with replacement, from the same seeded generator; files of one task share its share).
* **Seeding**: the weights are initialised from ``seed``; every epoch's shuffling,
  augmentation and dropout are drawn from generators seeded by ``(seed, epoch)``, so a
  run resumed from its ``last`` checkpoint ends exactly where an uninterrupted run would
  (same seed, same data, one thread: the same weights).
* **Extending**: a run resumed with another ``epochs`` (``--epochs``), all else the same,
  trains on to the new count and ends where an uninterrupted run of that length would; a
  count below the epochs already trained, or one that changes the learning rate of an
  epoch already trained (``decay_epochs``), is refused.
* **Fine-tuning**: ``init`` (``--init CKPT``) starts a new run from another checkpoint's
  weights of the same kind and architecture (its path and sha256 go into ``run.json``).
* **Outputs** in ``out/``: ``run.json`` (the resolved configuration, data and versions),
  ``metrics.csv`` (one row per epoch: train and val losses, seconds), TensorBoard event
  files in ``tb/`` when ``tensorboard`` is installed, ``curves.png`` (matplotlib, when
  installed), ``samples/epoch_<n>.png`` when the model draws samples, and the checkpoints
  ``last.pt`` (every epoch) and ``best.pt`` (lowest validation metric), written
  atomically, and with ``keep_epochs`` (``--keep-epochs``) every epoch's ``epoch_<n>.pt``.
* **Progress**: a bar per epoch with the running losses.
* **Devices**: ``"auto"`` takes CUDA when torch finds it, else the CPU; ``threads`` sets
  torch's CPU threads (default: the cores this process may use).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import DataLoader

from baxter_imitate import arguments
from baxter_imitate.data import dataset as ds
from baxter_imitate.learning.checkpoint import (
    CheckpointError,
    file_sha256,
    load_checkpoint,
    save_checkpoint,
    versions,
)
from baxter_imitate.learning.model import decay_factor

RUN_FILE = "run.json"


@dataclasses.dataclass
class TrainOptions:
    """How to run a training (what to train is the model's configuration).

    Attributes:
        data: the paired dataset file, or a list of them (their splits are concatenated).
        out: the run folder (created; a folder with a ``last.pt`` is resumed).
        seed: seeds the weights and every epoch's draws.
        device: ``"auto"``, ``"cpu"``, ``"cuda"`` or ``"cuda:N"``.
        threads: torch CPU threads (``None``: the cores this process may use).
        steps_per_epoch: cap on the optimisation steps of an epoch (``None``: the whole
            train split; a quick run or a test sets it).
        val_batches: cap on the validation batches (``None``: the whole val split).
        progress: show a progress bar.
        log: where one-line messages go (``None``: silent).
        init: a checkpoint of the same kind and architecture whose weights a *new* run
            starts from (fine-tuning; its optimizer state and epochs are not taken). A run
            folder that holds a ``last.pt`` resumes from that instead.
        keep_epochs: also keep every epoch's checkpoint as ``epoch_<n>.pt`` (the validation
            metric need not rank checkpoints the way closed-loop success does: evaluate
            each epoch's).
        balance_tasks: with files of several tasks, sample each task evenly in every epoch
            rather than in proportion to its samples (recorded as the run's
            ``task_sampling``; a resumed run must keep it).

    """

    data: Path | list[Path]
    out: Path
    seed: int = 0
    device: str = "auto"
    threads: int | None = None
    steps_per_epoch: int | None = None
    val_batches: int | None = None
    progress: bool = True
    log: Callable[[str], None] | None = print
    init: Path | None = None
    keep_epochs: bool = False
    balance_tasks: bool = False


def resolve_device(name: str) -> torch.device:
    """``"auto"`` is CUDA when available, else the CPU; other names are checked."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    device = torch.device(name)
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"--device {name}: torch finds no CUDA device here; use cpu or auto")
    return device


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def _epoch_seed(seed: int, epoch: int) -> int:
    return int(np.random.SeedSequence([int(seed), int(epoch)]).generate_state(1)[0])


def _dataset_info(path: Path) -> dict:
    with ds.open_dataset(path) as f:
        a = f.attrs
        return {
            "path": str(path),
            "task": str(a["task"]),
            "image_size": int(a["image_size"]),
            "seed": int(a["seed"]),
            "format_version": int(a["format_version"]),
            "env_id": str(a.get("env_id", "")),
            "human_rate": ds.pairing_rate(f),
            "gripper_changes": ds.gripper_changes(f),
            "gripper_lag": ds.gripper_lag(f),
        }


def data_paths(data) -> list[Path]:
    """:attr:`TrainOptions.data` as a list of paths (one file or several)."""
    paths = [Path(p) for p in (data if isinstance(data, list | tuple) else [data])]
    if not paths:
        raise ValueError("no dataset file given: pass --data FILE (repeatable)")
    return paths


def _datasets_info(paths: list[Path]) -> dict:
    """One file's :func:`_dataset_info`; for several, their common image size and joined tasks.

    Raises:
        ValueError: for a file given twice or files of different image sizes.

    """
    infos = [_dataset_info(p) for p in paths]  # each file is checked before any work
    if len(infos) == 1:
        return infos[0]
    resolved = [p.resolve() for p in paths]
    twice = sorted({str(p) for p in paths if resolved.count(p.resolve()) > 1})
    if twice:
        raise ValueError(f"--data {', '.join(twice)} is given twice: give each file once")
    sizes = {i["image_size"] for i in infos}
    if len(sizes) > 1:
        listed = ", ".join(f"{i['path']} ({i['image_size']} px)" for i in infos)
        raise ValueError(
            f"the dataset files have different image sizes: {listed}; train on files of one "
            "size (generate them with the same --image-size)"
        )
    return {
        "path": [i["path"] for i in infos],
        "task": tasks_label([i["task"] for i in infos]),
        "image_size": infos[0]["image_size"],
        "files": infos,
        "human_rate": float(np.mean([i["human_rate"] for i in infos])),
        "gripper_changes": max(i["gripper_changes"] for i in infos),
        "gripper_lag": _mean_known([i["gripper_lag"] for i in infos]),
    }


def tasks_label(tasks) -> str:
    """The tasks of a run's files, each once in the order first given, ``+``-joined.

    A task's clean and off-path files are one task: ``["pour", "pour"]`` is ``"pour"``.
    """
    return "+".join(dict.fromkeys(str(t) for t in tasks))


def _task_sampling(dataset: dict, balance: bool) -> str:
    """``"even"`` when asked for and the files hold several tasks, else ``"proportional"``."""
    tasks = {i["task"] for i in dataset.get("files", [dataset])}
    return "even" if balance and len(tasks) > 1 else "proportional"


def task_weights(dataset, tasks: list[str]) -> torch.Tensor:
    """Per-sample weights that give each task the same share of an epoch's draws.

    Args:
        dataset: one file's dataset, or the :class:`~torch.utils.data.ConcatDataset` of
            several (a model's :meth:`make_datasets`), in the order of ``tasks``.
        tasks: the task of each file.

    """
    ends = getattr(dataset, "cumulative_sizes", [len(dataset)])
    sizes = np.diff([0, *ends])
    if len(sizes) != len(tasks):
        raise ValueError(f"{len(sizes)} dataset parts for {len(tasks)} files' tasks")
    per_task = {t: sum(int(n) for n, u in zip(sizes, tasks, strict=True) if u == t) for t in tasks}
    share = 1.0 / len(per_task)
    return torch.cat(
        [torch.full((int(n),), share / per_task[t], dtype=torch.float64)
         for n, t in zip(sizes, tasks, strict=True)]
    )  # fmt: skip


def _mean_known(values: list) -> float | None:
    known = [v for v in values if v is not None]
    return float(np.mean(known)) if known else None


def _to_device(batch: dict, device: torch.device) -> dict:
    return {
        k: v.to(device, non_blocking=True) if torch.is_tensor(v) else v for k, v in batch.items()
    }


def _mean_rows(rows: list[tuple[dict, int]]) -> dict:
    total = sum(n for _, n in rows)
    keys = rows[0][0].keys() if rows else ()
    return {k: sum(float(r[k]) * n for r, n in rows) / total for k in keys}


class _Logs:
    """metrics.csv, TensorBoard and curves.png of a run."""

    def __init__(self, out: Path, resume_epoch: int) -> None:
        self.out = out
        self.tb = None
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:  # tensorboard is optional
            SummaryWriter = None
        if SummaryWriter is not None:
            self.tb = SummaryWriter(str(out / "tb"), purge_step=resume_epoch + 1)

    def write(self, history: list[dict]) -> None:
        keys: list[str] = []
        for row in history:
            keys += [k for k in row if k not in keys]
        tmp = self.out / "metrics.csv.tmp"
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=keys)
            writer.writeheader()
            writer.writerows(history)
        os.replace(tmp, self.out / "metrics.csv")
        row = history[-1]
        if self.tb is not None:
            for k, v in row.items():
                if k != "epoch" and isinstance(v, int | float):
                    self.tb.add_scalar(k.replace("_", "/", 1), v, row["epoch"])
            self.tb.flush()
        _plot_curves(history, self.out / "curves.png")

    def close(self) -> None:
        if self.tb is not None:
            self.tb.close()


def _plot_curves(history: list[dict], path: Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # matplotlib is optional
        return
    names = sorted({k.split("_", 1)[1] for r in history for k in r if k.startswith("val_")})
    if not names:
        return
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 3), squeeze=False)
    epochs = [r["epoch"] for r in history]
    for ax, name in zip(axes[0], names, strict=True):
        for split in ("train", "val"):
            key = f"{split}_{name}"
            if any(key in r for r in history):
                ax.plot(epochs, [r.get(key, math.nan) for r in history], marker=".", label=split)
        ax.set_title(name)
        ax.set_xlabel("epoch")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _check_resume(ckpt, model, dataset: dict) -> None:
    if ckpt.kind != model.kind:
        raise CheckpointError(
            f"{ckpt.path} is a {ckpt.kind!r} run; this command trains a {model.kind!r}: "
            "choose another --out"
        )
    # compared as the checkpoint stores it: JSON turns the config's tuples into lists
    asked = json.loads(json.dumps(model.config_dict()))
    diff = {k: (ckpt.config.get(k), v) for k, v in asked.items() if ckpt.config.get(k) != v}
    if set(diff) == {"epochs"}:
        _check_extension(ckpt, asked)
    elif diff:
        raise CheckpointError(
            f"{ckpt.path} was trained with another configuration ("
            + ", ".join(f"{k}: run {a!r}, asked {b!r}" for k, (a, b) in diff.items())
            + "); rerun with the same options to resume, or choose another --out"
        )
    # runs from before task_sampling was recorded drew in proportion to the samples, and
    # runs from before tasks_label named a task once per file ("pour+pour")
    recorded = dict(ckpt.dataset)
    if recorded.get("task") is not None:
        recorded["task"] = tasks_label(str(recorded["task"]).split("+"))
    for key, before in (("task", None), ("image_size", None), ("task_sampling", "proportional")):
        if recorded.get(key, before) != dataset[key]:
            raise CheckpointError(
                f"{ckpt.path} was trained on a {key} {ckpt.dataset.get(key)!r} dataset, "
                f"{dataset['path']} has {key} {dataset[key]!r}: resume on the same data, "
                "or choose another --out"
            )


# the options that decide what a resumed epoch trains and validates on (seed: its draws)
_RESUME_OPTIONS = ("seed", "steps_per_epoch", "val_batches")


def _check_resume_options(run_file: Path, options: TrainOptions, say) -> None:
    """Refuse to resume a run with another seed or epoch size than its ``run.json`` records.

    Its remaining epochs would draw other samples, or other counts of them, than the run's
    first ones did: the result would be neither run. Another thread count is allowed (the
    weights then differ from an uninterrupted run's in the last bits) and said. A run
    folder from before ``run.json`` recorded an option is not checked for it.
    """
    if not run_file.exists():
        return
    try:
        before = json.loads(run_file.read_text())
    except (OSError, ValueError) as err:
        raise CheckpointError(
            f"{run_file} is unreadable ({err}): it records how the run in {run_file.parent} "
            "was started; restore it, or choose another --out"
        ) from None
    asked = {"seed": int(options.seed), "steps_per_epoch": options.steps_per_epoch,
             "val_batches": options.val_batches}  # fmt: skip
    diff = {
        k: (before[k], asked[k]) for k in _RESUME_OPTIONS if k in before and before[k] != asked[k]
    }
    if diff:
        flags = {"seed": "--seed", "steps_per_epoch": "--steps-per-epoch",
                 "val_batches": "--val-batches"}  # fmt: skip
        raise CheckpointError(
            f"{run_file.parent} was started with "
            + ", ".join(f"{flags[k]} {a}" for k, (a, _) in diff.items())
            + "; this command asks for "
            + ", ".join(f"{flags[k]} {b}" for k, (_, b) in diff.items())
            + ": resume with the run's options, or choose another --out"
        )
    if before.get("threads") not in (None, torch.get_num_threads()):
        say(f"resuming with {torch.get_num_threads()} threads where the run trained with "
            f"{before['threads']}: its weights will differ from an uninterrupted run's "
            "in the last bits")  # fmt: skip


def _check_extension(ckpt, asked: dict) -> None:
    """Allow a run to be resumed for another number of epochs when its past is unchanged.

    The trained epochs, their data order (seeded by epoch) and the learning rate they and
    the next epoch ran at must be what a run of the asked length would have had, so that the
    extended run ends where an uninterrupted run of that length would.
    """
    planned, wanted = int(ckpt.config["epochs"]), int(asked["epochs"])
    if wanted < ckpt.epoch:
        raise CheckpointError(
            f"{ckpt.path} has already trained {ckpt.epoch} epochs; --epochs {wanted} asks for "
            f"fewer: pass --epochs {ckpt.epoch} or more, or use its epoch_<n>.pt (--keep-epochs)"
        )
    decay = asked.get("decay_epochs")
    if decay:
        changed = [
            e + 1
            for e in range(ckpt.epoch + 1)
            if decay_factor(planned, decay, e) != decay_factor(wanted, decay, e)
        ]
        if changed:
            raise CheckpointError(
                f"{ckpt.path} was trained for {planned} epochs with decay_epochs={decay}: "
                f"{wanted} epochs would change the learning rate of epoch {changed[0]}, "
                f"which it has trained or set: rerun with --epochs {planned}, or start a "
                f"new run from its weights with --init {ckpt.path}"
            )


def _load_init(model, path) -> None:
    """Load a checkpoint's weights into a new run's model (``TrainOptions.init``).

    Raises:
        CheckpointError: a missing file, another kind, or weights of another architecture.

    """
    ckpt = load_checkpoint(path, kind=model.kind)
    own = model.state_dict()
    misfits = sorted(set(own) ^ set(ckpt.model)) + sorted(
        f"{k} {tuple(ckpt.model[k].shape)} vs {tuple(v.shape)}"
        for k, v in own.items()
        if k in ckpt.model and ckpt.model[k].shape != v.shape
    )
    if misfits:
        shown = "; ".join(misfits[:3]) + (
            f"; and {len(misfits) - 3} more" if len(misfits) > 3 else ""
        )
        raise CheckpointError(
            f"--init {path}: its weights do not fit this {model.kind} ({shown}); start from a "
            "checkpoint trained with the same architecture options (filters, depth, "
            "image size, context)"
        )
    model.load_state_dict(ckpt.model)


def train(model_class, config, options: TrainOptions) -> dict:
    """Train (or resume) a model; returns a summary of the run.

    Args:
        model_class: a :class:`~baxter_imitate.learning.model.TrainableModel` subclass.
        config: its configuration (``model_class.config_class``).
        options: data, output folder, seed, device and caps.

    Returns:
        ``{"out", "epochs", "resumed_from", "best", "seconds", "history"}``.

    Raises:
        FileNotFoundError, DatasetError: for a missing, incomplete or unusable dataset.
        CheckpointError: for a run folder that holds another kind of run.
        ValueError: for a split without samples or a dataset of another image size.

    """
    say = options.log or (lambda _m: None)
    paths, out = data_paths(options.data), Path(options.out)
    dataset = _datasets_info(paths)  # raises before any work on a bad file
    dataset["task_sampling"] = _task_sampling(dataset, options.balance_tasks)
    data = " + ".join(str(p) for p in paths)  # for messages
    if options.balance_tasks and dataset["task_sampling"] != "even":
        say(f"balance_tasks: {data} holds one task ({dataset['task']}): a plain shuffle")
    if dataset["image_size"] != config.image_size:
        raise ValueError(
            f"{data} holds {dataset['image_size']}x{dataset['image_size']} images but the "
            f"model is configured for {config.image_size}x{config.image_size}: pass "
            f"--image-size {dataset['image_size']}, or generate data of that size"
        )
    device = resolve_device(options.device)
    torch.set_num_threads(int(options.threads or _cores()))
    torch.manual_seed(int(options.seed))
    model = model_class(config)
    loaders = {}
    for split in ("train", "val"):
        part = model.make_datasets(paths, split)
        if len(part) == 0:
            raise ValueError(
                f"the {split} split of {data} has no samples: generate it with --n-{split} > 0"
            )
        loaders[split] = part
    weights = None
    if dataset["task_sampling"] == "even":
        weights = task_weights(loaders["train"], [i["task"] for i in dataset["files"]])
    model.to(device)
    optimizers = model.configure_optimizers()

    out.mkdir(parents=True, exist_ok=True)
    last, best_path = out / "last.pt", out / "best.pt"
    start_epoch, best, history = 0, math.inf, []
    if last.exists():
        ckpt = load_checkpoint(last)
        _check_resume(ckpt, model, dataset)
        _check_resume_options(out / RUN_FILE, options, say)
        model.load_state_dict(ckpt.model)
        for name, opt in optimizers.items():
            opt.load_state_dict(ckpt.optimizers[name])
        start_epoch, best, history = ckpt.epoch, ckpt.best, ckpt.history
        planned = ckpt.config["epochs"]
        extended = f" (extended from {planned})" if planned != config.epochs else ""
        say(f"resuming {out} after epoch {start_epoch} of {config.epochs}{extended}")
    elif options.init is not None:
        _load_init(model, options.init)
        say(f"starting from the weights of {options.init}")
    run = {
        "kind": model.kind,
        "config": model.config_dict(),
        "dataset": dataset,
        "seed": int(options.seed),
        "device": str(device),
        "threads": torch.get_num_threads(),
        "steps_per_epoch": options.steps_per_epoch,
        "versions": versions(),
    }
    if options.init is not None:
        run["init"] = {"path": str(options.init), "sha256": file_sha256(options.init)}
    (out / RUN_FILE).write_text(json.dumps(run, indent=1, sort_keys=True))

    logs = _Logs(out, start_epoch)
    started = time.perf_counter()
    workers = int(getattr(config, "num_workers", 0))
    try:
        for epoch in range(start_epoch, int(config.epochs)):
            epoch_seed = _epoch_seed(options.seed, epoch)
            torch.manual_seed(epoch_seed)
            shuffle = torch.Generator().manual_seed(epoch_seed)
            tick = time.perf_counter()
            train_rows = _run_epoch(
                model, loaders["train"], optimizers, device, config, options, epoch, shuffle,
                workers, weights,
            )  # fmt: skip
            model.end_epoch(epoch, optimizers)
            val_rows, sample = _validate(model, loaders["val"], device, config, options, workers)
            row = {"epoch": epoch + 1, "seconds": time.perf_counter() - tick}
            row.update({f"train_{k}": v for k, v in _mean_rows(train_rows).items()})
            row.update({f"val_{k}": v for k, v in _mean_rows(val_rows).items()})
            history.append(row)
            metric = row[f"val_{model.val_metric}"]
            improved = metric < best
            best = min(best, metric)
            save_checkpoint(last, model, optimizers, epoch + 1, best, history, dataset)
            if improved:
                save_checkpoint(best_path, model, optimizers, epoch + 1, best, history, dataset)
            if options.keep_epochs:
                kept = out / f"epoch_{epoch + 1:03d}.pt"
                save_checkpoint(kept, model, optimizers, epoch + 1, best, history, dataset)
            logs.write(history)
            if sample is not None:
                from baxter_imitate import sheet

                (out / "samples").mkdir(exist_ok=True)
                sheet.write_png(out / "samples" / f"epoch_{epoch + 1:03d}.png", sample)
            say(
                f"epoch {epoch + 1}/{config.epochs}: "
                + ", ".join(f"{k} {v:.4g}" for k, v in row.items() if k != "epoch")
            )
    except ds.DatasetError as err:  # a damaged file met mid-epoch, maybe in a worker
        clean = ds.without_worker_traceback(err)
        if clean is err:
            raise
        raise clean from err
    finally:
        logs.close()
    return {
        "out": str(out),
        "epochs": len(history),
        "resumed_from": start_epoch,
        "best": best,
        "seconds": time.perf_counter() - started,
        "history": history,
    }


def _run_epoch(
    model, dataset, optimizers, device, config, options, epoch, shuffle, workers, weights=None
):
    from tqdm import tqdm

    sampler = None
    if weights is not None:  # each task an even share: draws with replacement
        sampler = torch.utils.data.WeightedRandomSampler(
            weights, len(dataset), replacement=True, generator=shuffle
        )
    loader = DataLoader(
        dataset,
        batch_size=int(config.batch_size),
        shuffle=sampler is None,
        sampler=sampler,
        generator=shuffle,
        num_workers=workers,
        drop_last=len(dataset) >= int(config.batch_size),
        persistent_workers=False,
    )
    steps = len(loader)
    if options.steps_per_epoch is not None:
        steps = min(steps, int(options.steps_per_epoch))
    model.train()
    rows = []
    bar = tqdm(total=steps, desc=f"epoch {epoch + 1}/{config.epochs}", disable=not options.progress)
    try:
        for i, batch in enumerate(loader):
            if i >= steps:
                break
            losses = model.train_step(_to_device(batch, device), optimizers)
            rows.append((losses, len(next(iter(batch.values())))))
            bar.set_postfix({k: f"{v:.4f}" for k, v in losses.items()}, refresh=False)
            bar.update()
    finally:
        bar.close()
    return rows


def _validate(model, dataset, device, config, options, workers):
    loader = DataLoader(dataset, batch_size=int(config.batch_size), num_workers=workers)
    model.eval()
    rows, sample = [], None
    with torch.no_grad():
        for i, batch in enumerate(loader):
            if options.val_batches is not None and i >= int(options.val_batches):
                break
            batch = _to_device(batch, device)
            rows.append((model.val_step(batch), len(next(iter(batch.values())))))
            if i == 0:
                sample = model.sample_images(batch)
    model.train()
    return rows, sample


# ---------------------------------------------------------------------------- CLI
def _cmd_train(args) -> int:
    from baxter_imitate.policies import trainable

    model_class, preset = trainable(args.model)
    overrides = dict(args.overrides or [])
    for key in ("epochs", "image_size", "batch_size"):
        value = getattr(args, key)
        if value is not None:
            overrides[key] = value
    config = preset(args.preset, **overrides)
    options = TrainOptions(
        data=args.data if len(args.data) > 1 else args.data[0],
        out=args.out,
        seed=args.seed,
        device=args.device,
        threads=args.threads,
        steps_per_epoch=args.steps_per_epoch,
        val_batches=args.val_batches,
        progress=not args.no_progress,
        init=args.init,
        keep_epochs=args.keep_epochs,
        balance_tasks=args.balance_tasks,
    )
    summary = train(model_class, config, options)
    print(
        f"trained {args.model} in {args.out}: {summary['epochs']} epochs (resumed after "
        f"{summary['resumed_from']}), best val {model_class.val_metric} {summary['best']:.4g}, "
        f"{summary['seconds']:.0f} s"
    )
    return 0


def add_cli(subparsers) -> None:
    """Register ``train <model>`` on the CLI's subparsers."""
    from baxter_imitate.policies import TRAINABLE

    p = subparsers.add_parser("train", help="train a model on a paired dataset file")
    p.add_argument("model", choices=sorted(TRAINABLE), help="what to train")
    p.add_argument(
        "--data",
        type=Path,
        required=True,
        action="append",
        help="the paired dataset (HDF5); repeat it to train on several files (e.g. pour and "
        "place) of one image size",
    )
    p.add_argument("--out", type=Path, required=True, help="the run folder (resumed if present)")
    p.add_argument("--preset", default="cpu", help="hyperparameter preset: cpu (default), paper")
    p.add_argument("--epochs", type=int, default=None)
    p.add_argument("--image-size", type=int, default=None, dest="image_size")
    p.add_argument("--batch-size", type=int, default=None, dest="batch_size")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--device", default="auto", help="auto (CUDA if found), cpu, cuda, cuda:N")
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    p.add_argument("--steps-per-epoch", type=int, default=None, help="cap (quick runs)")
    p.add_argument("--val-batches", type=int, default=None, help="cap on validation batches")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        type=arguments.parse_key_value,
        metavar="KEY=VALUE",
        help="override any configuration field (repeatable), e.g. --set k=2",
    )
    p.add_argument(
        "--init",
        type=Path,
        default=None,
        metavar="CKPT",
        help="start a new run from this checkpoint's weights (same model and architecture; "
        "fine-tuning, e.g. with another loss or more data); ignored when --out resumes",
    )
    p.add_argument(
        "--keep-epochs",
        action="store_true",
        help="also keep each epoch's checkpoint as epoch_<n>.pt beside last.pt and best.pt",
    )
    p.add_argument(
        "--balance-tasks",
        action="store_true",
        help="with --data files of several tasks, give each task an even share of every "
        "epoch's samples (default: in proportion to their samples)",
    )
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_train)
