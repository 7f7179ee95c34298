"""Weights shipped with the package, and the command that makes a shipped set from runs.

A shipped set is a folder under the package's ``assets/weights/<name>/``: one
``<kind>.safetensors`` per model (weights and configuration, no optimizer state; see
:func:`~baxter_imitate.learning.checkpoint.export_safetensors`) and ``manifest.json``, which
records for every file its sha256, size, the exact ``baxter-imitate train`` command that
made it, the training data (path, task, seed, image size) and the package, MuJoCo and torch
versions. Wherever a checkpoint path is taken (``eval``, ``demo``, the benchmark scripts),
``shipped:<name>`` stands for every file of the set, so

    baxter-imitate eval --policy hierarchy --checkpoint shipped:hierarchy-pour-cpu --task pour

evaluates the shipped hierarchy without any training. ``baxter-imitate export-weights``
writes a set from training run folders (``best.pt`` of each) or kept epochs
(``RUN/epoch_003.pt``).

A set holds one model of each kind and every file it stands for. (Until 0.7.0 a set could
*extend* another with more goal generators, an ensemble; ensembles were removed with the
ensemble set, and a manifest that extends another set is refused with a message saying so.)
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from baxter_imitate.learning.checkpoint import (
    CheckpointError,
    export_safetensors,
    file_sha256,
    load_checkpoint,
)

PREFIX = "shipped:"
MANIFEST = "manifest.json"


def weights_root() -> Path:
    """The folder of the shipped sets (inside the installed package's assets)."""
    from importlib import resources

    return Path(str(resources.files("baxter_imitate.assets").joinpath("weights")))


def shipped_sets() -> list[str]:
    """The names of the shipped weight sets."""
    root = weights_root()
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / MANIFEST).is_file())


def reinstall_hint() -> str:
    """What to do about a shipped file that is damaged or changed: reinstall the package."""
    return (
        "the installed package is damaged: reinstall it (`pip install --force-reinstall "
        "baxter-imitate`; in a source checkout, `git checkout -- assets/weights`)"
    )


def _read_manifest(folder: Path) -> dict:
    """A shipped set's manifest, or a :class:`CheckpointError` that says to reinstall."""
    path = folder / MANIFEST
    try:
        manifest = json.loads(path.read_text())
        files = manifest.get("files") if isinstance(manifest, dict) else None
        entries = files if isinstance(files, list) else [None]
        if not all(isinstance(e, dict) and "file" in e for e in entries):
            raise ValueError("no list of files")
    except (OSError, ValueError) as err:  # UnicodeDecodeError is a ValueError
        raise CheckpointError(
            f"{path} is damaged (not the JSON manifest export-weights writes: {err}); "
            + reinstall_hint()
        ) from err
    return manifest


def _verify(folder: Path, entry: dict) -> Path:
    """The file of a manifest entry, checked against the size and sha256 recorded for it.

    safetensors has no checksum of its own: a changed byte would load as wrong weights,
    silently. Hashing a set takes tens of milliseconds.
    """
    path = folder / entry["file"]
    try:
        size = path.stat().st_size
    except OSError as err:
        raise CheckpointError(
            f"{path}, listed in {folder / MANIFEST}, is missing; {reinstall_hint()}"
        ) from err
    if size < entry.get("bytes", 0):
        raise CheckpointError(
            f"{path} is truncated ({size} of its {entry['bytes']} bytes); {reinstall_hint()}"
        )
    found = file_sha256(path)
    if found != entry.get("sha256"):
        raise CheckpointError(
            f"{path} is damaged or was changed (sha256 {found[:12]}..., its manifest "
            f"records {str(entry.get('sha256'))[:12]}...); {reinstall_hint()}"
        )
    return path


def expand_checkpoints(specs) -> list[str]:
    """Checkpoint paths with every ``shipped:<name>`` replaced by the files of that set.

    Every shipped file is checked against its manifest's size and sha256.

    Raises:
        CheckpointError: for a shipped name that does not exist (the message lists them), a
            set that extends another (removed in 0.8.0), or a shipped file or manifest that
            is missing, damaged or changed (the message says to reinstall the package).

    """
    out: list[str] = []
    for spec in specs:
        spec = str(spec)
        if not spec.startswith(PREFIX):
            out.append(spec)
            continue
        name = spec[len(PREFIX) :]
        folder = weights_root() / name
        if not (folder / MANIFEST).is_file():
            raise CheckpointError(
                f"no shipped weights {name!r}; the package ships {shipped_sets() or 'none'}"
            )
        manifest = _read_manifest(folder)
        if manifest.get("extends"):
            raise CheckpointError(
                f"{folder / MANIFEST} extends the set {manifest['extends']!r}: sets that extend "
                "another (an ensemble's extra goal generators) were removed in 0.8.0; export "
                "one set with every file (baxter-imitate export-weights RUN... --out DIR)"
            )
        out.extend(str(_verify(folder, entry)) for entry in manifest["files"])
    return out


def train_command(run_config: dict) -> str:
    """The ``baxter-imitate train`` command line that reproduces a run (from its run.json).

    Fields that differ from the run's preset become ``--set key=value``; the preset is the
    one (``cpu`` or ``paper``) the configuration differs least from. A run started from
    another checkpoint gets its ``--init`` (the path it had; the manifest entry records
    that checkpoint's sha256 beside it).
    """
    from baxter_imitate.policies import TRAINABLE, trainable

    kind = run_config["kind"]
    for cli_name in TRAINABLE:
        model_class, preset = trainable(cli_name)
        if model_class.kind == kind:
            break
    else:
        raise ValueError(f"no trainable model of kind {kind!r}")
    config = run_config["config"]

    def differences(preset_name: str) -> dict:
        base = json.loads(json.dumps(dataclasses.asdict(preset(preset_name))))
        return {k: v for k, v in config.items() if base.get(k) != v}

    chosen = min(("cpu", "paper"), key=lambda name: len(differences(name)))
    data = run_config["dataset"]
    paths = data["path"] if isinstance(data["path"], list) else [data["path"]]
    words = ["baxter-imitate", "train", cli_name]
    for path in paths:
        words += ["--data", str(path)]
    words += ["--out", "RUN", "--preset", chosen, "--seed", str(run_config.get("seed", 0))]
    if run_config.get("threads"):  # one thread: the same weights, bit for bit
        words += ["--threads", str(run_config["threads"])]
    if run_config.get("steps_per_epoch"):
        words += ["--steps-per-epoch", str(run_config["steps_per_epoch"])]
    if run_config.get("init"):
        words += ["--init", str(run_config["init"]["path"])]
    for key, value in sorted(differences(chosen).items()):
        text = json.dumps(value) if isinstance(value, list | bool) else str(value)
        words += ["--set", f"{key}={text.replace(' ', '')}"]
    return " ".join(words)


def export_set(
    runs, out: str | Path, max_megabytes: float = 25.0, provenance: dict | None = None
) -> dict:
    """Write a shipped set from training runs into ``out``.

    Each of ``runs`` is a run folder (its ``best.pt`` is shipped) or a checkpoint file in
    one (``RUN/epoch_003.pt`` from ``--keep-epochs``: the epoch chosen in closed loop); the
    run folder's ``run.json`` gives the training command. ``provenance`` (JSON-ready: the
    recipe, seed, selection and figures of the pipeline that made the set) is stored in the
    manifest as it is.

    Raises:
        CheckpointError: if a run has no ``best.pt`` (or the file does not exist), two runs
            are of one kind, or the set would exceed ``max_megabytes`` (git keeps every copy:
            ship small).

    """
    out = Path(out)
    sources = []  # (run folder, checkpoint, file name): every run checked before writing
    for source in map(Path, runs):
        checkpoint_file = source.suffix == ".pt" or source.is_file()
        run, path = (source.parent, source) if checkpoint_file else (source, source / "best.pt")
        ckpt = load_checkpoint(path)
        clash = next((r for r, c, _ in sources if c.kind == ckpt.kind), None)
        if clash is not None:
            raise CheckpointError(
                f"two runs are of kind {ckpt.kind!r} ({clash} and {source}): a set holds one "
                "model of each kind"
            )
        sources.append((run, ckpt, ckpt.kind))
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for run, ckpt, name in sources:
        run_config = json.loads((run / "run.json").read_text())
        target = export_safetensors(ckpt, out / f"{name}.safetensors")
        files.append({
            "file": target.name,
            "kind": ckpt.kind,
            "sha256": file_sha256(target),
            "bytes": target.stat().st_size,
            "epochs": ckpt.epoch,
            "best_val": ckpt.best,
            "train_command": train_command(run_config),
            "dataset": ckpt.dataset,
            "versions": ckpt.versions,
        })  # fmt: skip
        if run_config.get("init"):  # the checkpoint it started from (not shipped)
            files[-1]["init"] = run_config["init"]
    total = sum(f["bytes"] for f in files)
    if total > max_megabytes * 1e6:
        for f in files:
            (out / f["file"]).unlink()
        raise CheckpointError(
            f"the set would be {total / 1e6:.1f} MB, over the {max_megabytes:g} MB limit: "
            "train smaller models or ship fewer"
        )
    manifest = {"files": files, "megabytes": round(total / 1e6, 2)}
    if provenance is not None:
        manifest["provenance"] = provenance
    (out / MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return manifest


def _cmd_export(args) -> int:
    manifest = export_set(args.runs, args.out, args.max_megabytes)
    for f in manifest["files"]:
        print(f"{args.out}/{f['file']}: {f['kind']}, {f['bytes'] / 1e6:.1f} MB, {f['sha256'][:12]}")
    print(f"wrote {args.out}/{MANIFEST} ({manifest['megabytes']} MB in all)")
    return 0


def add_cli(subparsers) -> None:
    """Register ``export-weights`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "export-weights", help="write a shipped weight set (safetensors + manifest) from runs"
    )
    p.add_argument(
        "runs",
        nargs="+",
        type=Path,
        help="training run folders (their best.pt) or checkpoint files in them (RUN/epoch_003.pt)",
    )
    p.add_argument("--out", type=Path, required=True, help="the set's folder")
    p.add_argument("--max-megabytes", type=float, default=25.0)
    p.set_defaults(func=_cmd_export)
