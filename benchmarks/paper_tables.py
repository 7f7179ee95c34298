"""The paper's tables in one command: data, training, evaluation, Tables 1, 2 and 4, a report.

One run of this script rebuilds every table the package can reproduce, each with the
paper's real-robot figures (MIME, as printed) in a column beside ours:

1. **Datasets**: the paired pour and place files, generated if missing
   (:func:`baxter_imitate.data.dataset.generate`; a complete file found in ``--data-dir``
   is used as it is, an interrupted one is finished).
2. **Training**: every model of every method of :data:`METHODS` from its ``cpu`` preset
   (:func:`baxter_imitate.learning.trainer.train`, the one training loop), on each task its
   tables need; a finished run is reused, an interrupted one resumed.
3. **Evaluation**: every method with a policy on the same protocol-v0 episodes of each
   task's novel objects (:func:`baxter_imitate.evaluation.runner.evaluate`, the harness
   behind ``baxter-imitate eval``; finished episodes are kept). A model trained on pouring
   is also evaluated on placing, the paper's protocol.
4. **Tables**, from the benchmark scripts' own functions: Table 1 (imagined-goal image
   metrics, ``goal_generator.py``), Table 2 (joint RMSE, ``inverse_model.py``), Table 4
   (closed-loop reach and pour / drop rates, ``closed_loop.py``), all on the pour test
   split's novel objects or the protocol's novel-object episodes.
5. ``<out>/report.html`` (:mod:`baxter_imitate.evaluation.report`: the tables, success
   rates with Wilson intervals, training curves, the rollout videos) and
   ``<out>/summary.json`` (every number, the package, MuJoCo and torch versions).

A method whose model (:data:`baxter_imitate.policies.TRAINABLE`) or policy
(:data:`baxter_imitate.evaluation.registry.BUILTIN`) is not registered is listed as
missing, never filled in. ``--quick`` runs the same pipeline at toy size (6 demos a task
at 32 px, one epoch of a few steps at tiny widths, 2 episodes) into ``results/quick``:
a check that everything runs, not numbers to compare.

    python benchmarks/paper_tables.py                      # hours: see the README
    python benchmarks/paper_tables.py --quick              # a few minutes
    python benchmarks/paper_tables.py --data-dir data --methods expert hierarchy
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:  # the sibling benchmark scripts hold the tables' code
    sys.path.insert(0, str(_HERE))

import closed_loop  # noqa: E402
import goal_generator  # noqa: E402
import inverse_model  # noqa: E402

from baxter_imitate.data import dataset as ds  # noqa: E402
from baxter_imitate.evaluation.runner import EvalSettings, evaluate  # noqa: E402

TASKS = ("pour", "place")  # Table 4's tasks; Tables 1 and 2 are on the pour test split
TABLE_TITLES = {
    1: "Table 1: imagined goals on the pour test split (novel objects)",
    2: "Table 2: joint RMSE on the pour test split (novel objects)",
    4: "Table 4: closed loop on the novel objects (protocol v0)",
}


@dataclasses.dataclass(frozen=True)
class Model:
    """One model a method trains: a TRAINABLE name and fields set over its ``cpu`` preset."""

    trainable: str
    overrides: tuple[tuple[str, object], ...] = ()


@dataclasses.dataclass(frozen=True)
class Method:
    """A row of the tables: what to train, what to evaluate, where it appears.

    Attributes:
        name: what ``--methods`` takes.
        label: the row's name in the tables.
        models: the models to train (their best checkpoints are the policy's checkpoints).
        policy: the harness's policy name (``None``: no closed-loop row).
        tables: the tables it has rows in (1, 2, 4).
        paper: Tables 2 and 4's keys into their benchmark's ``PAPER`` figures (Table 1's
            follow the checkpoint: its loss, or CycleGAN).
        dataset_checkpoint: the policy's checkpoint is the task's dataset file (a
            nearest-neighbour policy that needs no training).

    """

    name: str
    label: str
    models: tuple[Model, ...] = ()
    policy: str | None = None
    tables: tuple[int, ...] = (4,)
    paper: tuple[tuple[int, object], ...] = ()
    dataset_checkpoint: bool = False

    def paper_key(self, table: int):
        """The key into a table's paper figures (``None``: no paper figure)."""
        return dict(self.paper).get(table)


METHODS: tuple[Method, ...] = (
    Method("expert", "scripted expert (privileged: the ceiling)", policy="expert"),
    Method("hold_still", "hold still (the floor)", policy="hold_still"),
    Method(
        "hierarchy",
        "hierarchy: goal generator + inverse model (ours)",
        models=(
            Model("goal-generator"),
            # The README's recipe: the inverse model with the current joints and a 10-step
            # target (1.6 deg test RMSE against 6.2 deg with the paper's inputs, k = 1).
            Model("inverse-model", (("k", 10), ("use_state", True), ("predict_delta", True))),
        ),
        policy="hierarchy",
        tables=(1, 2, 4),
        paper=((2, "ours, single task"), (4, "hierarchy")),
    ),
    Method(
        "goal-generator-l1",
        "goal generator, L1 only",
        models=(Model("goal-generator", (("loss", "l1"),)),),
        tables=(1,),
    ),
    Method(
        "goal-generator-l2",
        "goal generator, L2 only",
        models=(Model("goal-generator", (("loss", "l2"),)),),
        tables=(1,),
    ),
    Method(
        "cycle-gan",
        "CycleGAN (unpaired)",
        models=(Model("cycle-gan"),),
        tables=(1,),
    ),
    Method(
        "end-to-end",
        "end-to-end (MIME's baseline)",
        models=(Model("end-to-end"),),
        policy="end_to_end",
        tables=(2, 4),
        paper=((2, "end-to-end, single task"), (4, "end-to-end")),
    ),
    Method(
        "daml",
        "DAML (Yu et al. 2018)",
        models=(Model("daml"),),
        policy="daml",
        tables=(2, 4),
        paper=((2, "DAML, single task"), (4, "DAML")),
    ),
    Method("nearest", "nearest neighbour (train demos)", policy="nearest", dataset_checkpoint=True),
)


@dataclasses.dataclass(frozen=True)
class Profile:
    """How big a run is: data, training caps and episodes.

    Attributes:
        name: ``"full"`` or ``"quick"``.
        image_size: side of the dataset images (and the models' and episodes').
        counts: demos per split of each generated dataset.
        episodes: protocol episodes per evaluation.
        videos: rollout videos per evaluation.
        workers: default processes for generation and evaluation (1 runs in this process:
            quicker than starting workers for a handful of demos and episodes).
        common: fields set on every model's preset where its configuration has them.
        per_model: fields set on one TRAINABLE name's preset.
        steps_per_epoch: the trainer's cap on an epoch's steps (``None``: all).
        val_batches: the trainer's cap on validation batches (``None``: all).
        max_samples: Table 1's cap on scored test samples (``None``: all).

    """

    name: str
    image_size: int
    counts: tuple[tuple[str, int], ...]
    episodes: int
    videos: int
    workers: int = 2
    common: tuple[tuple[str, object], ...] = ()
    per_model: tuple[tuple[str, tuple[tuple[str, object], ...]], ...] = ()
    steps_per_epoch: int | None = None
    val_batches: int | None = None
    max_samples: int | None = None


FULL = Profile("full", 64, tuple(ds.DEFAULT_COUNTS.items()), episodes=50, videos=2)
QUICK = Profile(
    "quick",
    32,
    (("train", 2), ("val", 1), ("test", 1)),
    episodes=2,
    videos=1,
    workers=1,
    common=(
        ("image_size", 32),
        ("epochs", 1),
        ("decay_epochs", 0),
        ("batch_size", 4),
        ("num_workers", 0),
    ),
    per_model=(
        ("goal-generator", (("base_filters", 4), ("disc_filters", 4))),
        ("cycle-gan", (("base_filters", 4), ("disc_filters", 4), ("pool_size", 4))),
        ("inverse-model", (("width", 4), ("head", (16,)))),
        ("end-to-end", (("width", 4), ("head", (16,)))),
        ("daml", (("filters", 4), ("hidden", (16, 16)))),
    ),
    steps_per_epoch=2,
    val_batches=1,
    max_samples=40,
)


# ---------------------------------------------------------------------------- registries
def _missing_reason(method: Method) -> str | None:
    """Why a method cannot run today (its model or policy is not registered), or ``None``."""
    from baxter_imitate.policies import TRAINABLE

    from baxter_imitate.evaluation.registry import BUILTIN

    lacking = [
        f"model {m.trainable!r} is not in TRAINABLE (policies/__init__.py)"
        for m in method.models
        if m.trainable not in TRAINABLE
    ]
    if method.policy is not None and method.policy not in BUILTIN:
        lacking.append(f"policy {method.policy!r} is not in BUILTIN (evaluation/registry.py)")
    return "; ".join(lacking) or None


def select_methods(names: list[str] | None) -> list[Method]:
    """The methods of ``--methods`` (all of :data:`METHODS` for ``None``), in table order."""
    known = {m.name: m for m in METHODS}
    unknown = [n for n in names or () if n not in known]
    if unknown:
        raise SystemExit(f"unknown --methods {unknown}; the methods are {', '.join(known)}")
    return [m for m in METHODS if names is None or m.name in names]


# ---------------------------------------------------------------------------- pipeline
def dataset_path(data_dir: Path, task: str, profile: Profile) -> Path:
    """Where a task's dataset lives: ``<data-dir>/<task><size>.h5`` (e.g. ``pour64.h5``)."""
    return data_dir / f"{task}{profile.image_size}.h5"


def ensure_dataset(path: Path, task: str, profile: Profile, workers: int, log) -> dict:
    """Use a complete dataset file as it is; generate (or finish) a missing one.

    A complete file is only read (so a shared data folder is never written to); its
    settings are recorded in the summary.
    """
    try:
        with ds.open_dataset(path) as f:
            settings = json.loads(f.attrs.get("settings", "{}"))
            found_task, size = str(f.attrs["task"]), int(f.attrs["image_size"])
    except FileNotFoundError:
        found_task = None
    except ds.DatasetError:  # an incomplete file: generate() refuses or finishes it
        found_task = None
    if found_task is not None:
        if found_task != task or size != profile.image_size:
            raise SystemExit(
                f"{path} is a {found_task} dataset of {size} px; this run needs {task} at "
                f"{profile.image_size} px: choose another --data-dir"
            )
        log(f"dataset {path}: complete, used as it is")
        return {"path": str(path), "status": "exists", "settings": settings}
    counts = dict(profile.counts)
    summary = ds.generate(
        task,
        path,
        counts["train"],
        counts["val"],
        counts["test"],
        image_size=profile.image_size,
        seed=0,
        workers=workers,
        log=log,
    )
    with ds.open_dataset(path) as f:
        settings = json.loads(f.attrs.get("settings", "{}"))
    return {"path": str(path), "status": summary["status"], "settings": settings}


def model_config(model: Model, profile: Profile):
    """The model's class and its ``cpu`` preset with the method's and profile's fields."""
    from baxter_imitate.policies import trainable

    model_class, preset = trainable(model.trainable)
    fields = {f.name for f in dataclasses.fields(model_class.config_class)}
    overrides = {k: v for k, v in profile.common if k in fields}
    overrides.update(dict(profile.per_model).get(model.trainable, ()))
    overrides.update(model.overrides)
    return model_class, preset("cpu", **overrides)


def train_model(
    model: Model,
    method: Method,
    task: str,
    data: Path,
    out: Path,
    profile: Profile,
    threads: int | None,
    log,
) -> dict:
    """Train (or resume, or confirm) one model; its run folder and best checkpoint."""
    from baxter_imitate.learning.trainer import TrainOptions, train

    run = out / "runs" / task / f"{method.name}-{model.trainable}"
    model_class, config = model_config(model, profile)
    options = TrainOptions(
        data=data,
        out=run,
        seed=0,
        threads=threads,
        log=log,
        steps_per_epoch=profile.steps_per_epoch,
        val_batches=profile.val_batches,
    )
    summary = train(model_class, config, options)
    return {
        "method": method.name,
        "model": model.trainable,
        "task": task,
        "out": str(run),
        "checkpoint": str(run / "best.pt"),
        "epochs": summary["epochs"],
        "best": summary["best"],
        "val_metric": model_class.val_metric,
        "config": dataclasses.asdict(config),
    }


def run_eval(
    method: Method,
    task: str,
    checkpoints: list[str],
    trained_on: str,
    out: Path,
    profile: Profile,
    workers: int,
    log,
) -> dict:
    """One closed-loop evaluation through the harness (resumed if it was interrupted)."""
    name = method.name + ("" if trained_on in (task, "-") else f"-trained-on-{trained_on}")
    # the episode count names the folder: the harness refuses other settings in one folder
    folder = out / "evals" / f"{profile.episodes}-episodes" / task / name
    settings = EvalSettings(
        policy=method.policy,
        task=task,
        object_set="novel",
        episodes=profile.episodes,
        checkpoints=tuple(checkpoints),
        image_size=profile.image_size,
    )
    info = evaluate(settings, folder, workers=workers, videos=profile.videos, log=log)
    label = method.label
    if trained_on not in (task, "-"):
        label += f", trained on {trained_on} (paper protocol)"
    elif method.models:
        label += f", trained on {task}"
    key = method.paper_key(4)
    return {
        "task": task,
        "method": label,
        "name": method.name,
        "out": str(folder),
        "trained_on": trained_on,
        "aggregate": info["aggregate"],
        "paper": closed_loop.PAPER.get((key, task)) if key else None,
    }


def _try_row(rows: list, notes: list, what: str, build) -> None:
    """Append ``build()`` to ``rows``; a model the table cannot score yet becomes a note."""
    try:
        rows.append(build())
    except (ValueError, TypeError, KeyError) as err:  # CheckpointError is a ValueError
        notes.append(f"{what}: not scored ({type(err).__name__}: {err})")


def build_tables(
    ready, checkpoints: dict, evals: list[dict], datasets: dict, profile: Profile
) -> dict:
    """Tables 1, 2 and 4 from the benchmark scripts' functions: rows, Markdown, notes.

    A trained model a table cannot score (a checkpoint kind its benchmark does not read)
    gets a note saying so instead of a row.
    """
    tables, notes = {}, {1: [], 2: [], 4: []}
    pour = datasets.get("pour", {}).get("path")
    t1 = [
        (m, c)
        for m in ready
        if 1 in m.tables
        for c in checkpoints.get((m.name, "pour"), [])
        if _kind(c) in ("goal_generator", "cycle_gan")
    ]
    if pour and t1:
        rows = goal_generator.table1_rows(pour, [], "test", profile.max_samples)
        for method, ckpt in t1:
            _try_row(
                rows,
                notes[1],
                method.label,
                lambda c=ckpt: goal_generator.checkpoint_row(pour, "test", c, profile.max_samples),
            )
        tables[1] = {"rows": rows, "markdown": goal_generator.table1_markdown(rows)}
    t2 = [
        (m, c)
        for m in ready
        if 2 in m.tables
        for c in checkpoints.get((m.name, "pour"), [])
        if _kind(c) != "goal_generator"
    ]
    if pour and t2:
        rows = []
        for method, ckpt in t2:
            paper = inverse_model.PAPER.get(method.paper_key(2))
            _try_row(
                rows,
                notes[2],
                method.label,
                lambda c=ckpt, p=paper: inverse_model.checkpoint_row(pour, "test", c, p),
            )
        scored = [r["checkpoint"] for r in rows]
        rows = inverse_model.horizon_floor_rows(pour, "test", scored) + rows
        tables[2] = {"rows": rows, "markdown": inverse_model.table2_markdown(rows)}
    if evals:
        rows = sorted(evals, key=lambda e: TASKS.index(e["task"]))  # by task, methods in order
        tables[4] = {"rows": rows, "markdown": closed_loop.table4_markdown(rows)}
    for number, table in tables.items():
        table["title"] = TABLE_TITLES[number]
        table["notes"] = notes[number]

    return tables


def run_pipeline(
    profile: Profile,
    out: Path,
    methods: list[Method],
    tasks: list[str],
    data_dir: Path,
    workers: int | None = None,
    threads: int | None = None,
    log=print,
) -> dict:
    """Datasets, training, evaluation, tables and report; returns the summary (also written).

    Args:
        profile: :data:`FULL` or :data:`QUICK` (or a smaller one, as the tests use).
        out: the work and results folder.
        methods: which :data:`METHODS` rows to run.
        tasks: Table 4's tasks (a subset of :data:`TASKS`).
        data_dir: where the datasets are found or generated.
        workers: processes for dataset generation and evaluation (``None``: the
            profile's).
        threads: torch CPU threads for training (``None``: the trainer's default).
        log: where progress lines go.

    """
    import mujoco
    import torch

    import baxter_imitate
    from baxter_imitate.doctor import versions
    from baxter_imitate.evaluation import report

    started = time.perf_counter()
    workers = profile.workers if workers is None else workers
    say = log or (lambda _m: None)
    out.mkdir(parents=True, exist_ok=True)
    _check_profile(out, profile)
    missing, ready = {}, []
    for method in methods:
        reason = _missing_reason(method)
        if reason:
            missing[method.name] = reason
        else:
            ready.append(method)

    # Which tasks each method trains on: Table 4 methods on every task they are evaluated
    # on; Tables 1 and 2 are scored on the pour test split.
    def train_tasks(method: Method) -> list[str]:
        need = set(tasks) if (4 in method.tables and method.policy) else set()
        if {1, 2} & set(method.tables):
            need.add("pour")
        return [t for t in TASKS if t in need]

    needed = {t for m in ready for t in (train_tasks(m) if m.models else ())}
    needed |= set(tasks) if any(m.dataset_checkpoint for m in ready) else set()
    needed |= {"pour"} if any({1, 2} & set(m.tables) for m in ready) else set()
    datasets = {
        t: ensure_dataset(dataset_path(data_dir, t, profile), t, profile, workers, say)
        for t in TASKS
        if t in needed
    }

    runs, checkpoints = [], {}
    for method in ready:
        for task in train_tasks(method) if method.models else ():
            for model in method.models:
                say(f"training {method.name}: {model.trainable} on {task}")
                run = train_model(
                    model, method, task, Path(datasets[task]["path"]), out, profile, threads, log
                )
                runs.append(run)
                checkpoints.setdefault((method.name, task), []).append(run["checkpoint"])

    evals = []
    for method in ready:
        if method.policy is None or 4 not in method.tables:
            continue
        for task in tasks:
            plan = [(task, checkpoints.get((method.name, task), []))]
            if method.models and task == "place" and "pour" in tasks:
                plan.append(("pour", checkpoints[(method.name, "pour")]))
            if method.dataset_checkpoint:
                plan = [(task, [datasets[task]["path"]])]
            elif not method.models:
                plan = [("-", [])]
            for trained_on, ckpts in plan:
                evals.append(run_eval(method, task, ckpts, trained_on, out, profile, workers, log))

    tables = build_tables(ready, checkpoints, evals, datasets, profile)

    summary = {
        "profile": dataclasses.asdict(profile),
        "command": " ".join(sys.argv),
        "versions": {
            "baxter_imitate": baxter_imitate.__version__,
            "mujoco": mujoco.__version__,
            "torch": torch.__version__,
        },
        "all_versions": versions(),
        "tasks": list(tasks),
        "datasets": datasets,
        "methods": {
            m.name: {
                "label": m.label,
                "status": "missing" if m.name in missing else "ran",
                "reason": missing.get(m.name),
            }
            for m in methods
        },
        "runs": runs,
        "tables": {str(k): v for k, v in sorted(tables.items())},
        "wall_s": time.perf_counter() - started,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    report.write_report(
        out,
        title=f"baxter-imitate: the paper's tables ({profile.name} run)",
        tables=[(t["title"], t["markdown"], t["notes"]) for _, t in sorted(tables.items())],
        evals=[report.EvalEntry(e["method"], e["task"], Path(e["out"])) for e in evals],
        runs=[
            report.RunEntry(f"{r['method']}: {r['model']} on {r['task']}", Path(r["out"]))
            for r in runs
        ],
        missing=[f"{m}: {why}" for m, why in missing.items()],
        meta={
            "profile": profile.name,
            **summary["versions"],
            "summary": "summary.json",
            "wall time": f"{summary['wall_s']:.0f} s",
        },
    )
    return summary


def _kind(path: str) -> str:
    from baxter_imitate.learning.checkpoint import load_checkpoint

    return load_checkpoint(path).kind


def _check_profile(out: Path, profile: Profile) -> None:
    """Refuse to mix a quick and a full run in one folder (their runs would clash)."""
    marker = out / "profile.json"
    if marker.exists():
        stored = json.loads(marker.read_text())
        if stored.get("name") != profile.name:
            raise SystemExit(
                f"{out} holds a {stored.get('name')} run; this is a {profile.name} run: "
                "choose another --out"
            )
    marker.write_text(json.dumps(dataclasses.asdict(profile), indent=1))


def print_summary(summary: dict) -> None:
    """The tables as Markdown, then the methods that are missing."""
    for table in summary["tables"].values():
        print(f"\n### {table['title']}\n")
        print(table["markdown"])
        for note in table["notes"]:
            print(f"\n- {note}")
    missing = {k: v for k, v in summary["methods"].items() if v["status"] == "missing"}
    if missing:
        print("\nMissing methods (not registered yet, so no numbers):")
        for name, m in missing.items():
            print(f"- {name} ({m['label']}): {m['reason']}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="toy sizes: a check in minutes")
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="work and results folder (default results, results/quick)",
    )
    parser.add_argument(
        "--data-dir",
        type=Path,
        default=None,
        help="where datasets are found or generated (default OUT/data)",
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        default=None,
        help=f"a subset of: {', '.join(m.name for m in METHODS)}",
    )
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument("--episodes", type=int, default=None, help="override the profile's")
    parser.add_argument(
        "--workers", type=int, default=None, help="generation/eval processes (2; quick: 1)"
    )
    parser.add_argument("--threads", type=int, default=None, help="torch threads (training)")
    parser.add_argument("--json", type=Path, help="also write the summary here")
    args = parser.parse_args(argv)

    profile = QUICK if args.quick else FULL
    if args.episodes is not None:
        profile = dataclasses.replace(profile, episodes=args.episodes)
    out = args.out or Path("results/quick" if args.quick else "results")
    data_dir = args.data_dir or out / "data"
    summary = run_pipeline(
        profile,
        out,
        select_methods(args.methods),
        args.tasks,
        data_dir,
        workers=args.workers,
        threads=args.threads,
    )
    print_summary(summary)
    print(f"\nwrote {out / 'report.html'} and {out / 'summary.json'} in {summary['wall_s']:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(summary, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
