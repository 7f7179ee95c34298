"""The paper's comparison in one resumable command: data, recipes, seeds, val selection, tables.

One run of this script rebuilds every number of the results page, each beside the paper's
real-robot figures (MIME, as printed):

1. **Data**: every file of :data:`baxter_imitate.learning.recipes.DATA` for the tasks asked,
   generated if missing (:func:`baxter_imitate.data.dataset.generate`: a complete file is
   confirmed, an interrupted one finished); each file's sha256 is recorded.
2. **Training**: every recipe of :data:`baxter_imitate.learning.recipes.RECIPES` (the
   hierarchy, end-to-end and DAML, on each task) for every training seed, at the recipe's
   one torch thread, ``--jobs`` (2) trainings side by side; a finished run is reused, an
   interrupted one resumed from its last epoch.
3. **Selection on val**: each recipe's kept epochs are scored on the protocol's ``val``
   episodes (novel objects, the recipe's ``select_help``); the best is that seed's model.
4. **Test**: each seed's model on the 100 ``test`` episodes of the novel objects, with each
   action help of its recipe (:mod:`baxter_imitate.evaluation.action_help`), on its own
   task and, trained on pour, on placing (the paper's protocol); and on its own task with
   the novel demonstrator (``person_set="novel"``, the help it was chosen with). The
   expert, hold-still and nearest-neighbour rows run in the same run.
5. **Tables and report**: Table 4 per method (each seed's rate, the mean, the pooled Wilson
   95% interval, and rliable's interquartile mean with a stratified-bootstrap 95%
   interval), Table 2 (joint RMSE) and Table 1 (imagined goals) of each seed's model, and
   with ``--transfer`` Table 3 (task transfer: ``benchmarks/task_transfer.py``'s models,
   trained on the protocol's train tasks, in ``<out>/transfer``);
   ``<out>/report.html`` (plots with the per-seed points) and ``<out>/summary.json``, whose
   ``runs`` list holds one record per evaluation (method, task trained on, task scored,
   seed, split, object set, person set, action help, episodes, each flag's rate,
   ``beads_in_target``, the data's sha256, the training's wall time).

Steps 2-4 are cut into **units**: one recipe's seed (trained, selected on val, scored on
test with and without the novel demonstrator, its Table 1 and 2 rows) or one untrained row
(the expert, hold-still or nearest neighbour on a task). ``--jobs`` (2) units run side by
side, each in one worker from its start to its record, ``<out>/units/<recipe>-seed<k>.json``
(or ``<method>-<task>.json``), written the moment it is done; the untrained rows go first,
then every recipe's seed 0, then seed 1, ..., and after each unit the summary and report are
written with ``"partial"`` saying how far the run got. A later run restores a unit from its
record rather than redoing it, on this machine or on a fresh one, so a run longer than a
session goes on where the last session stopped (``results/comparison/units/`` is committed
for that: each session finishes what units it can and commits their records). A record
made with another recipe or profile is redone (the old record set aside in
``<out>/replaced/``); a damaged one is refused, naming it. ``--redo UNIT ...`` sets aside
what ``<out>`` holds of finished units (record, checkpoints, evaluations), so that the next
run makes them anew on this machine: nothing is deleted. A
restored unit's checkpoints stay on the machine that trained it: ``--export-shipped`` ships
each task's hierarchy from the seed best on val among those whose files are here.

The units score the same protocol episodes again and again (every seed of every method),
so the person's video of each is recorded once and kept in ``<out>/demo_cache/`` (the same
bytes: :mod:`baxter_imitate.data.demo_cache`; a ``BAXTER_IMITATE_DEMO_CACHE`` the user set
is used instead). ``--status`` lists which units are recorded and which are still to do;
``--from-records`` writes the summary, tables and report of the units recorded so far,
running nothing (``"partial"`` names the units still to do): where a long run stands.

Every step keeps what it finished (trainings resume, evaluations keep their episodes), and
worker processes end with the run
(:func:`baxter_imitate.parallel.exit_with_parent`), so the same command continues where a
``kill -9`` stopped it. ``--quick`` runs the same pipeline at toy size (4 demos a file at
32 px, one epoch of two steps at tiny widths, two seeds, one episode a group) into
``results/quick``: a check that everything runs, not numbers to compare.

    python benchmarks/paper_tables.py                      # hours: see the README
    python benchmarks/paper_tables.py --quick              # a few minutes
    python benchmarks/paper_tables.py --methods hierarchy --tasks pour --seeds 0
    python benchmarks/paper_tables.py --redo hierarchy-pour-seed1  # retrain it here, next run
    python benchmarks/paper_tables.py --tasks pick --methods expert hold_still hierarchy \
        --seeds 0 --out results/pick                        # a new task: its hierarchy

``--tasks`` takes the paper's two (the default) or a task of
:data:`~baxter_imitate.learning.recipes.DATA` beyond them, where only the hierarchy has a
recipe (pick: pouring's recipe with the gripper cue); the tables' second figure column is
the task's first flag (pick's ``grasped``) where pour and place have ``reached``.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import dataclasses
import functools
import json
import multiprocessing
import os
import shutil
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:  # the sibling benchmark scripts hold the tables' code
    sys.path.insert(0, str(_HERE))

import closed_loop  # noqa: E402
import goal_generator  # noqa: E402
import inverse_model  # noqa: E402
import speed  # noqa: E402

from baxter_imitate.data import dataset as ds  # noqa: E402
from baxter_imitate.data.locking import WriterLock  # noqa: E402
from baxter_imitate.evaluation.runner import (  # noqa: E402
    FLAGS,
    EvalSettings,
    evaluate,
    help_settings,
    wilson_interval,
)
from baxter_imitate.learning import recipes as rc  # noqa: E402
from baxter_imitate.learning.checkpoint import file_sha256  # noqa: E402
from baxter_imitate.parallel import exit_with_parent  # noqa: E402

PAPER_TASKS = rc.PAPER_TASKS  # the paper's tables: the default --tasks
TASKS = tuple(rc.DATA)  # every task with data files (a new task: the hierarchy's recipe only)
TABLE_TITLES = {
    1: "Table 1: imagined goals on the pour test split (novel objects)",
    2: "Table 2: joint RMSE on the test split (novel objects)",
    3: "Table 3: task transfer, joint RMSE on the train tasks and the held-out tasks",
    4: "Table 4: closed loop on the novel objects' test episodes (protocol v0)",
}
LEARNED = ("hierarchy", "end-to-end", "daml")  # the methods with a recipe
UNTRAINED = ("expert", "hold_still", "nearest")  # rows that need no training
TABLE1_ONLY = tuple(r.method for r in rc.ABLATIONS)  # models scored offline: Table 1
METHOD_LABELS = {
    "expert": "scripted expert (privileged: the ceiling)",
    "hold_still": "hold still (the floor)",
    "nearest": "nearest neighbour (train demos)",
    "hierarchy": "hierarchy: goal generator + inverse model (ours)",
    "end-to-end": "end-to-end (MIME's baseline)",
    "daml": "DAML (Yu et al. 2018)",
    "goal-generator-l1": "goal generator, L1 only",
    "goal-generator-l2": "goal generator, L2 only",
    "cycle-gan": "CycleGAN (unpaired)",
}
PAPER_KEYS = {  # Tables 2 and 4's keys into their benchmark's PAPER figures
    "hierarchy": ("ours, single task", "hierarchy"),
    "end-to-end": ("end-to-end, single task", "end-to-end"),
    "daml": ("DAML, single task", "DAML"),
}


@dataclasses.dataclass(frozen=True)
class Profile:
    """How big a run is: data, training caps, seeds and episodes.

    Attributes:
        name: ``"full"`` or ``"quick"``.
        image_size: side of the dataset images (and the models' and episodes').
        seeds: the training seeds.
        val_episodes: val episodes per candidate (the selection).
        test_episodes: test episodes per reported row.
        videos: rollout videos per test evaluation.
        jobs: trainings side by side (each at the recipe's thread count).
        workers: processes for generation and evaluation (1 runs in this process).
        counts: demos per split of every data file (``None``: the recipe's).
        epochs: every stage's epochs (``None``: the recipe's).
        steps_per_epoch: cap on every epoch's steps (``None``: the recipe's).
        val_batches: the trainer's cap on validation batches (``None``: all).
        common: fields set on every model's preset where its configuration has them.
        per_model: fields set on one TRAINABLE name's preset.
        max_samples: Table 1's cap on scored test samples (``None``: all).

    """

    name: str
    image_size: int
    seeds: tuple[int, ...]
    val_episodes: int
    test_episodes: int
    videos: int
    jobs: int = 2
    workers: int = 2
    counts: tuple[int, int, int] | None = None
    epochs: int | None = None
    steps_per_epoch: int | None = None
    val_batches: int | None = None
    common: tuple[tuple[str, object], ...] = ()
    per_model: tuple[tuple[str, tuple[tuple[str, object], ...]], ...] = ()
    max_samples: int | None = None


FULL = Profile("full", 64, rc.SEEDS, rc.VAL_EPISODES, rc.TEST_EPISODES, videos=2)
QUICK = Profile(
    "quick",
    32,
    seeds=(0, 1),
    val_episodes=1,
    test_episodes=1,
    videos=0,
    jobs=1,
    workers=1,
    counts=(2, 1, 1),
    epochs=1,
    steps_per_epoch=2,
    val_batches=1,
    common=(("image_size", 32), ("decay_epochs", 0), ("batch_size", 4), ("num_workers", 0)),
    per_model=(
        ("goal-generator", (("base_filters", 4), ("disc_filters", 4))),
        ("inverse-model", (("width", 4), ("head", (16,)))),
        ("end-to-end", (("width", 4), ("head", (16,)))),
        (
            "daml",
            (
                ("filters", 4),
                ("hidden", (16, 16)),
                ("human_frames", 4),
                ("robot_steps", 4),
                ("meta_batch", 2),
            ),
        ),
        ("gripper-cue", (("width", 4),)),
        ("cycle-gan", (("base_filters", 4), ("disc_filters", 4), ("pool_size", 4))),
    ),
    max_samples=40,
)


def select_methods(names: list[str] | None) -> list[str]:
    """The methods of ``--methods`` (all for ``None``), in table order."""
    known = UNTRAINED + LEARNED + TABLE1_ONLY
    unknown = [n for n in names or () if n not in known]
    if unknown:
        raise SystemExit(f"unknown --methods {unknown}; the methods are {', '.join(known)}")
    return [m for m in known if names is None or m in names]


# ---------------------------------------------------------------------------- data
def data_path(data_dir: Path, f: rc.DataFile, profile: Profile) -> Path:
    """Where a data file lives: ``<data-dir>/<name>.h5``, its size in the name at 64 px."""
    name = f.name if profile.image_size == 64 else f.name.replace("64", str(profile.image_size))
    return data_dir / f"{name}.h5"


def ensure_data(f: rc.DataFile, path: Path, profile: Profile, workers: int, log) -> dict:
    """Generate (or finish, or confirm) one data file; its record with its sha256."""
    n_train, n_val, n_test = profile.counts or f.counts
    started = time.perf_counter()
    summary = ds.generate(
        f.task,
        path,
        n_train,
        n_val,
        n_test,
        image_size=profile.image_size,
        seed=f.seed,
        workers=workers,
        progress=False,
        log=log,
        action_noise=f.action_noise,
    )
    return {
        "name": f.name,
        "task": f.task,
        "path": str(path),
        "status": summary["status"],
        "command": f.command(str(path.parent), profile.image_size),
        "sha256": file_sha256(path),
        "wall_s": time.perf_counter() - started,
    }


# ---------------------------------------------------------------------------- training
def stage_config(stage: rc.Stage, profile: Profile, reads: dict):
    """The stage's model class and configuration: its preset, fields, reads and caps."""
    from baxter_imitate.policies import trainable

    model_class, preset = trainable(stage.trainable)
    fields = {f.name for f in dataclasses.fields(model_class.config_class)}
    overrides = {k: v for k, v in profile.common if k in fields}
    overrides.update(dict(profile.per_model).get(stage.trainable, ()))
    overrides.update(stage.fields)
    overrides.update(reads)
    epochs = profile.epochs or stage.epochs
    if epochs is not None:
        overrides["epochs"] = epochs
    return model_class, preset("cpu", **{k: v for k, v in overrides.items() if k in fields})


def run_folder(out: Path, recipe: rc.Recipe, seed: int) -> Path:
    """Where one seed of a recipe trains: ``<out>/runs/<recipe>/seed<k>/``."""
    return out / "runs" / recipe.name / f"seed{seed}"


def stage_files(recipe: rc.Recipe, stage: rc.Stage) -> tuple[str, ...]:
    """The names of the data files a stage trains on (its own, else its task's)."""
    return stage.data or tuple(f.name for f in rc.DATA.get(recipe.task, ()))


def twin_run(out: Path, recipe: rc.Recipe, seed: int, stage: rc.Stage, epochs: int,
             keep_epochs: bool) -> Path | None:  # fmt: skip
    """A finished run of the same model that another recipe trained in ``out`` for ``seed``.

    The same stage (model, fields, epochs, steps, data files, task sampling), reading no
    earlier stage, with the same seed and profile (``out`` holds one): the same training,
    so a copy of it stands for training it again. The multi-task hierarchy's inverse model
    is Table 3's (about 40 min a seed on one core). ``None`` when there is none, it has not
    finished its ``epochs``, or it did not keep the epoch checkpoints this stage keeps.
    """
    from baxter_imitate.learning.checkpoint import load_checkpoint

    if stage.reads:
        return None
    recipes = [*rc.RECIPES.values(), *rc.TRANSFER_RECIPES.values(), rc.TRANSFER_HIERARCHY]
    for other in recipes:
        if other.name == recipe.name:
            continue
        for twin in other.stages:
            if twin != stage or stage_files(other, twin) != stage_files(recipe, stage):
                continue
            run = run_folder(out, other, seed) / twin.name
            if not (run / "last.pt").exists() or load_checkpoint(run / "last.pt").epoch != epochs:
                continue
            if keep_epochs and len(list(run.glob("epoch_*.pt"))) != epochs:
                continue
            return run
    return None


def train_recipe(recipe: rc.Recipe, seed: int, files: dict, out: Path, profile: Profile) -> dict:
    """Train (or resume, or confirm) every stage of one seed of a recipe; what it made.

    A stage that another recipe has trained the same way in ``out`` (:func:`twin_run`) is
    copied from it, not trained again; its record names the run it was copied from. Runs
    in a worker process when trainings run side by side (``--jobs``).
    """
    from baxter_imitate.learning.trainer import TrainOptions, train

    folder, stages, wall = run_folder(out, recipe, seed), {}, 0.0
    with open(folder.parent.parent.parent / "train.log", "a") as logfile:

        def log(message: str) -> None:
            logfile.write(f"{recipe.name} seed {seed}: {message}\n")
            logfile.flush()

        for i, stage in enumerate(recipe.stages):
            reads = {field: stages[name]["best"] for field, name in stage.reads}
            model_class, config = stage_config(stage, profile, reads)
            names = stage_files(recipe, stage)
            last = i == len(recipe.stages) - 1
            run = folder / stage.name
            twin = None
            if not (run / "last.pt").exists():
                twin = twin_run(out, recipe, seed, stage, config.epochs, keep_epochs=last)
            if twin is not None:  # copied whole, then renamed: never a half-copied run
                copying = run.with_name(run.name + ".copying")
                shutil.rmtree(copying, ignore_errors=True)
                skip = None if last else shutil.ignore_patterns("epoch_*.pt")
                shutil.copytree(twin, copying, ignore=skip)
                shutil.rmtree(run, ignore_errors=True)  # begun, no epoch finished
                copying.rename(run)
                log(f"{stage.name}: the same training as {twin}, copied, not trained again")
            options = TrainOptions(
                data=[Path(files[n]["path"]) for n in names],
                out=run,
                seed=seed,
                threads=rc.THREADS,
                steps_per_epoch=profile.steps_per_epoch or stage.steps_per_epoch,
                val_batches=profile.val_batches,
                progress=False,
                log=log,
                keep_epochs=last,
                balance_tasks=stage.balance_tasks,
            )
            summary = train(model_class, config, options)
            seconds = sum(row.get("seconds", 0.0) for row in summary["history"])
            wall += seconds
            kept = sorted(str(p) for p in run.glob("epoch_*.pt")) if last else []
            stages[stage.name] = {
                "out": str(run),
                "best": str(run / "best.pt"),
                "kept": kept,
                "train_wall_s": seconds,
                "copied_from": None if twin is None else str(twin),
                "config": dataclasses.asdict(config),
            }
    return {
        "recipe": recipe.name,
        "seed": seed,
        "stages": stages,
        "train_wall_s": wall,
        "within_budget": wall <= rc.BUDGET_S,
    }


SPEED_FLOORS = "speed_floor.jsonl"  # <out>/speed_floor.jsonl: every invocation's floor


def speed_floors(out: Path) -> list[dict]:
    """The floors ``<out>/speed_floor.jsonl`` lists, oldest first (none if it has none)."""
    journal = out / SPEED_FLOORS
    if not journal.exists():
        return []
    return [json.loads(line) for line in journal.read_text().splitlines() if line.strip()]


def record_speed_floor(out: Path, log) -> list[dict]:
    """Measure this machine's speed floor now; every invocation's, oldest first.

    A long run spans sessions and maybe machines, and the budget is stated as wall time on
    2 cores beside the speed benchmark's floor of the same run: each invocation appends the
    floor of the machine it ran on (``benchmarks/speed.py``'s Pour-v1 env step and its bare
    step + render loop, one second each) to ``<out>/speed_floor.jsonl``, with the load
    average and the process's niceness when it was measured: a floor measured beside other
    work, or at a lower priority, understates the machine, and is logged as such.
    """
    import platform
    import tempfile

    load_1m, nice = os.getloadavg()[0], os.nice(0)
    with tempfile.TemporaryDirectory() as cache:
        rates = speed.env_rates("BaxterImitate/Pour-v1", seconds=1.0, resets=1, cache_dir=cache)
    cpu = platform.processor() or platform.machine()
    entry = {
        "time": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "machine": f"{platform.node()}, {os.cpu_count()} CPUs, {cpu}",
        "pour_v1_env_steps_per_s": rates["env_steps_per_s"],
        "bare_steps_per_s": rates["bare_steps_per_s"],
        "load_1m": load_1m,
        "nice": nice,
    }
    log(
        f"speed floor: Pour-v1 {entry['pour_v1_env_steps_per_s']:.0f} steps/s, bare "
        f"{entry['bare_steps_per_s']:.0f} steps/s ({entry['machine']})"
    )
    if load_1m > 0.5 * (os.cpu_count() or 1) or nice > 0:
        log(
            f"  measured beside other work (load {load_1m:.1f} on {os.cpu_count()} CPUs, "
            f"nice {nice}): it understates this machine; compare budgets with an idle floor"
        )
    with open(out / SPEED_FLOORS, "a") as f:
        f.write(json.dumps(entry) + "\n")
    return speed_floors(out)


def side_by_side(calls: list[tuple], jobs: int, done, out: Path, names: list[str],
                 floor: dict | None = None) -> None:  # fmt: skip
    """Make units: ``(function, *args)`` calls, ``jobs`` at a time, ``done(index, result)``.

    Each call makes the unit of the same index in ``names`` and holds its lock
    (``<out>/units/<name>.json.lock``) while it runs, so that two runs on one ``out`` never
    train or score the same unit at once: a run that finds any of its units being made by
    another is refused before it starts anything. With ``jobs`` > 1 each call runs in a
    spawned worker that ends with this process
    (:func:`~baxter_imitate.parallel.exit_with_parent`); with 1, here, in order. ``floor``
    is the speed floor this invocation measured, which the units' records carry
    (:func:`save_unit`).
    """
    for name in names:
        holder = unit_holder(out, name)
        if holder is not None:
            raise SystemExit(
                f"unit {name} is being made by another run: {holder}. Leave it to that run, "
                "or give this one other --methods, --tasks or --seeds"
            )
    calls = [(made_alone, out, name, floor, *call) for name, call in zip(names, calls, strict=True)]
    if jobs <= 1:
        for i, (function, *args) in enumerate(calls):
            done(i, function(*args))
        return
    context = multiprocessing.get_context("spawn")  # torch and fork do not mix
    pool = concurrent.futures.ProcessPoolExecutor(
        jobs, mp_context=context, initializer=exit_with_parent
    )
    with pool:
        futures = {pool.submit(function, *args): i for i, (function, *args) in enumerate(calls)}
        for future in concurrent.futures.as_completed(futures):
            done(futures[future], future.result())


def unit_lock(out: Path, name: str) -> WriterLock:
    """The lock a run holds while it makes the unit ``name`` (beside its record's path)."""
    record = unit_path(out, name)
    record.parent.mkdir(parents=True, exist_ok=True)
    return WriterLock(record)


def unit_holder(out: Path, name: str) -> str | None:
    """Who is making the unit ``name`` now (the live holder of its lock), or None.

    Only asks: the lock is neither taken nor created.
    """
    return WriterLock(unit_path(out, name)).holder()


# the speed floor of the invocation whose unit this process is making (made_alone sets it):
# two invocations on one out (other --methods) each append a floor to its journal, whose
# last line is then not always the floor of the run that made a unit
_UNIT_FLOOR: dict | None = None


def made_alone(out: Path, name: str, floor: dict | None, function, *args):
    """``function(*args)``, which makes the unit ``name``, holding that unit's lock.

    Its record carries ``floor``, the speed floor of the invocation that made it.
    """
    global _UNIT_FLOOR
    before, _UNIT_FLOOR = _UNIT_FLOOR, floor
    try:
        with unit_lock(out, name):
            return function(*args)
    finally:
        _UNIT_FLOOR = before


# ---------------------------------------------------------------------------- units
UNITS = "units"  # <out>/units/<recipe>-seed<k>.json: one finished (recipe, seed)
# profile fields that do not change a unit's result (how many seeds, processes, videos)
_UNIT_NEUTRAL = ("name", "seeds", "jobs", "workers", "videos")


def _plain(value):
    """``value`` as JSON reads it back (tuples become lists): what a record compares."""
    return json.loads(json.dumps(value, default=str))


def _unit_key(what: dict, profile: Profile) -> dict:
    profile_fields = {
        k: v for k, v in dataclasses.asdict(profile).items() if k not in _UNIT_NEUTRAL
    }
    return _plain({"recipe": what, "profile": profile_fields})


def unit_name(recipe_name: str, seed: int) -> str:
    """A learned unit's name, ``<recipe>-seed<k>``: its record's file stem and its label."""
    return f"{recipe_name}-seed{seed}"


def beside_name(method: str, task: str) -> str:
    """An untrained row's unit name, ``<method>-<task>`` (``expert-pour``): as :func:`unit_name`."""
    return f"{method}-{task}"


def unit_path(out: Path, name: str) -> Path:
    """Where a finished unit is recorded: ``<out>/units/<name>.json``.

    A learned unit is named ``<recipe>-seed<k>``, an untrained row's ``<method>-<task>``.
    """
    return out / UNITS / f"{name}.json"


def save_unit(out: Path, name: str, what: dict, profile: Profile, record: dict) -> Path:
    """Write one finished unit's record atomically, what made it (``what``, the profile) beside.

    The record carries the speed floor its invocation measured (:func:`made_alone`'s;
    outside it, the last line of ``<out>/speed_floor.jsonl``), so that its wall times travel
    with their machine's speed.
    A record already there (one made with another recipe or profile) is moved to
    ``<out>/replaced/`` first, not overwritten.
    """
    path = unit_path(out, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        set_aside(out, [path])
    floors = speed_floors(out)
    floor = _UNIT_FLOOR or (floors[-1] if floors else None)
    if floor is not None:
        record = {**record, "speed_floor": floor}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({**_unit_key(what, profile), **_plain(record)}, indent=1))
    tmp.replace(path)
    return path


def load_unit(out: Path, name: str, what: dict, profile: Profile, log, keys=("runs",)):
    """A finished unit's record, or ``None`` when there is none or it was made otherwise.

    ``what`` (a recipe's fields, or an untrained row's method and task) and the profile's
    result-changing fields must be those the record was made with; else it is redone.

    Raises:
        SystemExit: for a damaged record, or one without ``keys`` (it names the file and
            what to do).

    """
    path = unit_path(out, name)
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text())
        stored = {k: record[k] for k in ("recipe", "profile")}
        for key in keys:
            record[key]  # noqa: B018
    except (ValueError, KeyError, TypeError) as err:
        raise SystemExit(
            f"{path} is damaged ({type(err).__name__}: {err}): restore it from git, or set "
            f"it aside to redo {name} (paper_tables.py --redo {name})"
        ) from err
    if stored != _unit_key(what, profile):
        log(f"{path} was made with another recipe or profile: {name} is redone")
        return None
    return record


REPLACED = "replaced"  # <out>/replaced/<time>/: what --redo set aside, paths kept


def set_aside(out: Path, paths) -> Path:
    """Move ``paths`` (inside ``out``) to ``<out>/replaced/<time>/``, each at its own place."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    folder, n = out / REPLACED / stamp, 1
    while any((folder / Path(p).relative_to(out)).exists() for p in paths):  # never overwrite
        n += 1
        folder = out / REPLACED / f"{stamp}-{n}"
    for path in paths:
        target = folder / Path(path).relative_to(out)
        target.parent.mkdir(parents=True, exist_ok=True)
        Path(path).rename(target)
    return folder


def unit_paths(out: Path, name: str, profile: Profile, methods, tasks) -> list[Path]:
    """What ``out`` holds of the unit ``name``: its record, run folder and evaluations.

    Raises:
        SystemExit: if ``name`` is not one of this run's units (``--status`` lists them).

    """
    learned = {unit_name(r.name, s): (r, s) for r, s in plan_units(profile, methods, tasks,
                                                                  lambda _m: None)[1]}  # fmt: skip
    untrained = {beside_name(m, t): (m, t) for t in tasks for m in UNTRAINED if m in methods}
    if name in learned:
        recipe, seed = learned[name]
        found = [run_folder(out, recipe, seed)]
        found += (out / "evals" / "test").glob(f"*/{row_label(name, '*')}")
        found += (out / "evals" / "val" / recipe.task).glob(candidate_label(recipe, seed, "*"))
    elif name in untrained:
        method, task = untrained[name]
        found = [out / "evals" / "test" / task / beside_label(method, person_set)
                 for person_set in TABLE_PERSON_SETS]  # fmt: skip
    else:
        raise SystemExit(
            f"--redo {name}: not a unit of this run; its units are "
            f"{', '.join([*untrained, *learned])} (--methods, --tasks and --seeds choose them, "
            "--status lists them)"
        )
    return [p for p in [unit_path(out, name), *found] if p.exists()]


def redo_units(out: Path, names, profile: Profile, methods, tasks, log) -> None:
    """Set aside what ``out`` holds of each named unit, so that the next run makes it here.

    Its record, its run folder (checkpoints) and its val and test evaluations go to
    ``<out>/replaced/<time>/``: nothing is deleted, and the next run (the same command
    without ``--redo``, resumable as ever) trains, selects and scores the unit anew. The
    way to retrain on this machine a unit recorded on another one. A unit without a record
    is left as it is (an interrupted one resumes; a running one is not disturbed).
    """
    found = {name: unit_paths(out, name, profile, methods, tasks) for name in names}
    # unfinished (no record): a run may be making it now, or resume it
    finished = {name: paths for name, paths in found.items() if unit_path(out, name) in paths}
    folder = set_aside(out, [p for paths in finished.values() for p in paths])
    for name, paths in found.items():
        if name in finished:
            log(f"{name}: set aside {len(paths)} path(s) in {folder}; the next run makes it anew")
        else:
            log(f"{name}: not finished in {out} (no record in {UNITS}/), so nothing is set "
                "aside: the next run resumes it")  # fmt: skip


def records_speed_floor(records, out: Path) -> list[dict]:
    """The speed floors that unit records carry and ``out`` lists, each once, oldest first.

    ``out``'s :func:`speed_floors` hold the floors of records made before records carried
    theirs.
    """
    found = [r["speed_floor"] for r in records if r is not None and r.get("speed_floor")]
    floors = {json.dumps(f, sort_keys=True): f for f in found + speed_floors(out)}
    return sorted(floors.values(), key=lambda f: f["time"])


def load_units(out: Path, units, profile: Profile, log) -> dict:
    """The finished ``units`` (``(recipe, seed)`` pairs) recorded in ``<out>/units/``.

    Keyed by (recipe name, seed); see :func:`load_unit`.
    """
    restored = {}
    for recipe, seed in units:
        record = load_unit(out, unit_name(recipe.name, seed), dataclasses.asdict(recipe),
                           profile, log, ("training", "selection", "runs", "tables"))  # fmt: skip
        if record is not None:
            restored[(recipe.name, seed)] = record
    if restored:
        log(f"restored {len(restored)} finished unit(s) from {out / UNITS}")
    return restored


def untrained_what(method: str, task: str) -> dict:
    """What an untrained row's unit depends on: method, task, and the file nearest replays."""
    what = {"method": method, "task": task}
    if method == "nearest":
        what["data"] = dataclasses.asdict(rc.DATA[task][0])
    return what


def load_beside(out: Path, profile: Profile, methods, tasks, log) -> dict:
    """The untrained rows of ``methods`` on ``tasks``: ``(method, task)`` -> record or None."""
    return {
        (m, t): load_unit(out, beside_name(m, t), untrained_what(m, t), profile, log)
        for t in tasks
        for m in UNTRAINED
        if m in methods
    }


def _unit_log(out: Path, name: str):
    """A unit's progress lines, appended to ``<out>/train.log`` (its worker has no console)."""

    def log(message: str) -> None:
        with open(out / "train.log", "a") as f:
            f.write(f"{name}: {message}\n")

    return log


# Each evaluation's folder is <out>/evals/<split>/<task scored>/<label>: the labels below,
# which --redo also finds a unit's evaluations by.
TABLE_PERSON_SETS = ("train", "novel")  # the demonstrators each table row is scored with


def row_label(unit: str, row: str) -> str:
    """A learned unit's test evaluation of one row (``help-<name>``, ``novel-person``)."""
    return f"{unit}-{row}"


def candidate_label(recipe: rc.Recipe, seed: int, candidate: str) -> str:
    """A seed's val evaluation of one candidate checkpoint (``epoch_<n>.pt``, or a pattern)."""
    return f"{recipe.method}-seed{seed}-{Path(candidate).stem}"


def beside_label(method: str, person_set: str) -> str:
    """An untrained row's test evaluation with one demonstrator set."""
    return method + ("" if person_set == "train" else f"-{person_set}-person")


def run_unit(recipe: rc.Recipe, seed: int, files: dict, out: Path, profile: Profile,
             workers: int, videos: int) -> dict:  # fmt: skip
    """One learned unit from start to record: train, select on val, test, Tables 1 and 2.

    Runs in a worker process when units run side by side (``--jobs``), so that each unit
    is recorded (:func:`save_unit`) as soon as it is done, whatever the others are doing.
    What it runs depends on its recipe and the profile only (a recipe trained on pour is
    also scored on place, the paper's protocol, whatever ``--tasks`` says), so its record
    serves every later run.
    """
    name = unit_name(recipe.name, seed)
    log = _unit_log(out, name)
    trained = train_recipe(recipe, seed, files, out, profile)
    choice = select_on_val(recipe, seed, trained, out, profile, workers, log)
    (run_folder(out, recipe, seed) / "selection.json").write_text(json.dumps(choice, indent=1))
    data = [files[f.name]["sha256"] for f in recipe.files() if f.name in files]
    wall, mine, rows = trained["train_wall_s"], [], []
    if recipe.policy is not None:
        scored_on = [recipe.task] + (["place"] if recipe.task == "pour" else [])
        rows = [(t, h, "train", f"help-{h}") for t in scored_on for h in recipe.report_help]
        # the novel demonstrator, own task, with the help it was chosen with
        rows.append((recipe.task, recipe.select_help, "novel", "novel-person"))
    for scored, help_name, person_set, suffix in rows:
        settings = settings_for(recipe.policy, scored, choice["checkpoints"], profile, "test",
                                help_name, person_set, recipe.policy_options)  # fmt: skip
        result = evaluation(out, row_label(name, suffix), settings, workers, log,
                            videos if person_set == "train" else 0)  # fmt: skip
        mine.append(run_record(recipe.method, recipe.task, seed, settings, result, data, wall))
    model = {"method": recipe.method, "task": recipe.task, "seed": seed,
             "checkpoints": choice["checkpoints"]}  # fmt: skip
    pour_test = files.get(rc.DATA["pour"][0].name, {}).get("path")
    record = {"training": trained, "selection": choice, "runs": mine,
              "tables": model_table_rows(model, pour_test, profile),
              "versions": main_versions()}  # fmt: skip
    path = save_unit(out, name, dataclasses.asdict(recipe), profile, record)
    log(f"finished: {path}")
    return record


def run_beside(method: str, task: str, files: dict, out: Path, profile: Profile,
               workers: int) -> dict:  # fmt: skip
    """One untrained row's unit (the expert, hold-still, nearest neighbour on a task)."""
    nearest, mine = method == "nearest", []
    clean = rc.DATA[task][0]
    checkpoints = [files[clean.name]["path"]] if nearest else []
    data = [files[clean.name]["sha256"]] if nearest else []
    log = _unit_log(out, beside_name(method, task))
    for person_set in TABLE_PERSON_SETS:
        settings = settings_for(method, task, checkpoints, profile, "test", person_set=person_set)
        result = evaluation(out, beside_label(method, person_set), settings, workers, log)
        mine.append(run_record(method, task if nearest else "-", None, settings, result, data,
                               None))  # fmt: skip
    record = {"runs": mine, "versions": main_versions()}
    save_unit(out, beside_name(method, task), untrained_what(method, task), profile, record)
    return record


def policy_checkpoints(recipe: rc.Recipe, trained: dict, candidate: str) -> list[str]:
    """The policy's checkpoints: each earlier stage's best and ``candidate`` for the last."""
    return [trained["stages"][s.name]["best"] for s in recipe.stages[:-1]] + [candidate]


# ---------------------------------------------------------------------------- evaluation
def evaluation(
    out: Path, label: str, settings: EvalSettings, workers: int, log, videos: int = 0
) -> dict:
    """One harness evaluation (resumed if interrupted) in ``<out>/evals/<split>/<task>/``."""
    folder = out / "evals" / settings.split / settings.task / label
    info = evaluate(settings, folder, workers=workers, videos=videos, progress=False, log=log)
    return {"out": str(folder), "aggregate": info["aggregate"]}


def settings_for(
    policy: str,
    task: str,
    checkpoints,
    profile: Profile,
    split: str,
    help_name: str = "none",
    person_set: str = "train",
    options=(),
) -> EvalSettings:
    """The harness settings of one row: novel objects, the profile's episodes and size."""
    return EvalSettings(
        policy=policy,
        task=task,
        object_set="novel",
        episodes=profile.val_episodes if split == "val" else profile.test_episodes,
        checkpoints=tuple(str(c) for c in checkpoints),
        options=tuple(options),
        image_size=profile.image_size,
        split=split,
        person_set=person_set,
        **help_settings(task, help_name, None, None),
    )


def select_on_val(
    recipe: rc.Recipe, seed: int, trained: dict, out: Path, profile: Profile, workers: int, log
) -> dict:
    """Score each kept epoch on the val episodes; the best is the seed's model.

    Ranked by successes, then the task's first flag (reached; pick's grasped), then the later
    epoch; a recipe's ``select_epochs`` limits which epochs compete. No test episode is run. A
    recipe without a policy (Table 1's ablations) is not run in closed loop: its ``best.pt``
    (the lowest loss on the dataset's val split) is its model.
    """
    last = recipe.stages[-1].name
    if recipe.policy is None:
        best = trained["stages"][last]["best"]
        return {"chosen": best, "checkpoints": [best], "candidates": []}
    candidates = trained["stages"][last]["kept"] or [trained["stages"][last]["best"]]
    if recipe.select_epochs is not None and trained["stages"][last]["kept"]:
        # epoch_<n>.pt: only the recipe's epochs compete (the last one if none of them ran)
        chosen = [c for c in candidates if int(Path(c).stem.split("_")[1]) in recipe.select_epochs]
        candidates = chosen or candidates[-1:]
    scored = []
    for candidate in candidates:
        checkpoints = policy_checkpoints(recipe, trained, candidate)
        settings = settings_for(
            recipe.policy,
            recipe.task,
            checkpoints,
            profile,
            "val",
            recipe.select_help,
            options=recipe.policy_options,
        )
        result = evaluation(out, candidate_label(recipe, seed, candidate), settings, workers, log)
        agg = result["aggregate"]
        key = (agg["is_success"]["count"], agg[FLAGS[recipe.task][0]]["count"], len(scored))
        scored.append({"checkpoint": candidate, "key": key, "val": agg, "out": result["out"]})
    best = max(scored, key=lambda c: c["key"])
    checkpoints = policy_checkpoints(recipe, trained, best["checkpoint"])
    return {
        "chosen": best["checkpoint"],
        "checkpoints": checkpoints,
        # what --export-shipped checks: the files at these paths are the ones scored here
        "sha256": {c: file_sha256(c) for c in checkpoints},
        "candidates": [
            {k: c[k] for k in ("checkpoint", "out")}
            | {"val_success": c["key"][0], "val_reached": c["key"][1]}
            for c in scored
        ],
    }


def run_record(
    method: str, trained_on: str, seed, settings: EvalSettings, result: dict, data_sha: list, wall
) -> dict:
    """One ``runs`` record of the summary (the rest from the evaluation's settings).

    Readable with no code of ours: the group of episodes, the help, each flag's rate.
    """
    agg, scored = result["aggregate"], settings.task
    return {
        "method": method,
        "trained_on": trained_on,
        "scored_on": scored,
        "seed": seed,
        "split": settings.split,
        "object_set": settings.object_set,
        "person_set": settings.person_set,
        "action_help": settings.action_help.label(),
        "episodes": agg["episodes"],
        "rates": {flag: agg[flag]["rate"] for flag in FLAGS[scored]},
        "counts": {flag: agg[flag]["count"] for flag in FLAGS[scored]},
        "beads_in_target": agg["mean_beads_in_target"],
        "data_sha256": data_sha,
        "train_wall_s": wall,
        "out": result["out"],
    }


# ---------------------------------------------------------------------------- aggregation
def rliable_estimates(rates_by_row: dict[str, list[list[float]]], seed: int = 0) -> dict:
    """Rliable's IQM and mean with stratified-bootstrap 95% intervals per row.

    ``rates_by_row`` maps a row to its ``(seeds, tasks)`` success rates. Each row's bootstrap
    is seeded with ``seed`` on its own, so a row's intervals depend on its rates alone: the
    same on every run, whatever rows come before it.
    """
    import numpy as np
    from rliable import library as rly
    from rliable import metrics

    scores = {k: np.asarray(v, dtype=float) for k, v in rates_by_row.items()}

    def aggregate_func(x):
        return np.array([metrics.aggregate_iqm(x), metrics.aggregate_mean(x)])

    points, intervals = {}, {}
    caller_state = np.random.get_state()
    try:
        for key, rates in scores.items():
            # rliable 1.2's StratifiedBootstrap draws its resamples from numpy's global
            # generator (np.random.choice) and ignores a random_state: unseeded, one
            # interval changed between two runs on the same records
            np.random.seed(seed)
            point, interval = rly.get_interval_estimates({key: rates}, aggregate_func, reps=2000)
            points[key], intervals[key] = point[key], interval[key]
    finally:
        np.random.set_state(caller_state)  # the caller's global draws are left as they were
    return {
        k: {
            "iqm": float(points[k][0]),
            "iqm_ci95": [float(x) for x in intervals[k][:, 0]],
            "mean": float(points[k][1]),
            "mean_ci95": [float(x) for x in intervals[k][:, 1]],
        }
        for k in scores
    }


def table4_rows(runs: list[dict]) -> list[dict]:
    """Table 4's rows from the test records: one per method, tasks, help and person set."""
    groups: dict[tuple, list[dict]] = {}
    for r in runs:
        if r["split"] != "test":
            continue
        key = (r["scored_on"], r["method"], r["trained_on"], r["action_help"], r["person_set"])
        groups.setdefault(key, []).append(r)
    rows = []
    for (scored, method, trained_on, help_label, person_set), records in groups.items():
        records = sorted(records, key=lambda r: (r["seed"] is None, r["seed"]))
        flag = FLAGS[scored][1]
        k = sum(r["counts"][flag] for r in records)
        n = sum(r["episodes"] for r in records)
        first = FLAGS[scored][0]  # reached (pick, rotate: grasped; press: pressed ...)
        reached = sum(r["counts"][first] for r in records)
        beads = [r["beads_in_target"] for r in records if r["beads_in_target"] is not None]
        rows.append(
            {
                "task": scored,
                "method": method,
                "trained_on": trained_on,
                "action_help": help_label,
                "person_set": person_set,
                "seeds": [r["seed"] for r in records],
                "flag": flag,  # poured, dropped (pick: lifted; stack: stacked ...)
                "rates": [r["rates"][flag] for r in records],
                "first_flag": first,
                "reached_rates": [r["rates"][first] for r in records],
                "mean": k / n if n else 0.0,
                "reached_mean": reached / n if n else 0.0,
                "pooled_wilson95": list(wilson_interval(k, n)),
                "episodes": n,
                "beads_in_target": sum(beads) / len(beads) if beads else None,
            }
        )
    estimates = (
        rliable_estimates(
            {
                f"{i}": [[v] for v in row["rates"]]
                for i, row in enumerate(rows)
                if len(row["rates"]) > 1
            }
        )
        if any(len(r["rates"]) > 1 for r in rows)
        else {}
    )
    for i, row in enumerate(rows):
        row["rliable"] = estimates.get(f"{i}")
        paper_key = PAPER_KEYS.get(row["method"], (None, None))[1]
        own = row["trained_on"] in ("-", row["task"])
        row["paper"] = closed_loop.PAPER.get((paper_key, row["task"])) if paper_key else None
        row["paper"] = row["paper"] if own or row["trained_on"] == "pour" else None
    order = {m: i for i, m in enumerate(UNTRAINED + LEARNED)}
    rows.sort(
        key=lambda r: (
            TASKS.index(r["task"]),
            r["person_set"] != "train",
            order[r["method"]],
            r["trained_on"] != r["task"],
            r["action_help"],
        )
    )
    return rows


def table4_markdown(rows: list[dict]) -> str:
    """Table 4 as Markdown: per-seed rates, mean, pooled Wilson interval, IQM, the paper's."""
    lines = [
        "| task | method | trained on | person | action help | seeds: poured / dropped / ... "
        "| mean [pooled Wilson 95%] | IQM [bootstrap 95%] | reached (mean) | beads | paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lead = "" if r["flag"] in ("poured", "dropped") else f"{r['flag']}: "
        seeds = lead + ", ".join(f"{v:.0%}" for v in r["rates"])
        lo, hi = r["pooled_wilson95"]
        iqm = "-"
        if r["rliable"]:
            a, b = r["rliable"]["iqm_ci95"]
            iqm = f"{r['rliable']['iqm']:.0%} [{a:.0%}, {b:.0%}]"
        beads = "-" if r["beads_in_target"] is None else f"{r['beads_in_target']:.2f}"
        first = "" if r["first_flag"] == "reached" else f"{r['first_flag']}: "
        paper = "-" if not r["paper"] else f"{r['paper'][0]:.0%} / {r['paper'][1]:.0%}"
        lines.append(
            f"| {r['task']} | {METHOD_LABELS[r['method']]} | {r['trained_on']} | "
            f"{r['person_set']} | {r['action_help']} | {seeds} | {r['mean']:.0%} "
            f"[{lo:.2f}, {hi:.2f}] | {iqm} | {first}{r['reached_mean']:.0%} | {beads} | {paper} |"
        )
    return "\n".join(lines)


def model_table_rows(model: dict, pour_test, profile: Profile) -> dict:
    """Tables 1 and 2's rows of one selected model trained on pour, with their floors.

    ``model`` is ``{"method", "task", "seed", "checkpoints"}``; its goal generators are
    scored for Table 1, its low levels for Table 2, on the pour file's test split, each
    table's floors beside them (named by horizon). A checkpoint a table cannot score gets a
    note instead. A unit's record keeps these, so a restored unit needs no checkpoint.
    """
    out = {"rows": {"1": [], "2": []}, "floors": {"1": [], "2": []}, "notes": {"1": [], "2": []}}
    if model["task"] != "pour" or not pour_test:
        return out
    what = f"{model['method']} seed {model['seed']}"
    out["floors"]["1"] = goal_generator.table1_rows(pour_test, [], "test", profile.max_samples)
    horizons = set()
    for ckpt in model["checkpoints"]:
        kind = _kind(ckpt)
        if kind in ("goal_generator", "cycle_gan"):
            _try_row(out["rows"]["1"], out["notes"]["1"], what,
                     lambda c=ckpt: goal_generator.checkpoint_row(
                         pour_test, "test", c, profile.max_samples))  # fmt: skip
        elif kind in ("inverse_model", "end_to_end", "daml"):
            paper = inverse_model.PAPER.get(PAPER_KEYS[model["method"]][0])
            before = len(out["rows"]["2"])
            _try_row(out["rows"]["2"], out["notes"]["2"], what,
                     lambda c=ckpt, p=paper: inverse_model.checkpoint_row(
                         pour_test, "test", c, p))  # fmt: skip
            if len(out["rows"]["2"]) > before:
                horizons.add(inverse_model._horizon(ckpt))
    for k in sorted(horizons):
        for r in inverse_model.floor_rows(pour_test, "test", k):
            out["floors"]["2"].append({**r, "method": r["method"].replace(
                "(floor)", f"(floor, k={k})")})  # fmt: skip
    return out


def build_tables(model_rows: list[dict], evals_rows: list[dict]) -> dict:
    """Tables 1, 2 and 4: rows, Markdown, notes.

    ``model_rows`` are :func:`model_table_rows` of every selected model (restored units'
    from their records), each with its ``seed``: Tables 1 and 2 are their floors (once each)
    and rows, each row's method naming its training seed.
    """
    tables, notes = {}, {1: [], 2: [], 4: []}
    for number, markdown in ((1, goal_generator.table1_markdown),
                             (2, inverse_model.table2_markdown)):  # fmt: skip
        key, floors, rows = str(number), {}, []
        for m in model_rows:
            for r in m["floors"][key]:
                floors.setdefault(r["method"], r)
            rows += [{**r, "method": f"{r['method']}, seed {m['seed']}"} for r in m["rows"][key]]
            notes[number] += m["notes"][key]
        if floors:
            rows = list(floors.values()) + rows
            tables[number] = {"rows": rows, "markdown": markdown(rows)}
        if number == 2 and any(_next_step_scored(r["method"]) for r in rows):
            notes[2].append(NEXT_STEP_SCORED)
    if evals_rows:
        tables[4] = {"rows": evals_rows, "markdown": table4_markdown(evals_rows)}
    for number, table in tables.items():
        table["title"] = TABLE_TITLES[number]
        table["notes"] = notes[number]
    return tables


# Records made before 50fdb86 (12-25) scored end-to-end checkpoints against the next step's
# targets although the recipes' model predicts k = 10 steps ahead; those rows' names carry
# no "k=", the rows scored since do.
NEXT_STEP_SCORED = (
    "end-to-end rows without k= in their name come from older records: they were scored "
    "against the next step's targets although the model predicts k steps ahead, so their "
    "RMSE is not comparable with the other rows (rescoring them needs their checkpoints)"
)


def _next_step_scored(method: str) -> bool:
    """Whether a Table 2 row is an end-to-end one scored on the next step's targets."""
    return method.startswith("end-to-end (") and ", k=" not in method


def _try_row(rows: list, notes: list, what: str, build) -> None:
    """Append ``build()`` to ``rows``; a model the table cannot score becomes a note."""
    try:
        rows.append(build())
    except (ValueError, TypeError, KeyError) as err:  # CheckpointError is a ValueError
        notes.append(f"{what}: not scored ({type(err).__name__}: {err})")


def plan_units(profile: Profile, methods: list[str], tasks: list[str], log) -> tuple:
    """The recipes a run trains and its learned units, ``(recipe, seed)``, seed by seed."""
    learned = []
    for m, t in ((m, t) for m in methods if m in LEARNED for t in tasks):
        if (m, t) in rc.RECIPES:
            learned.append(rc.RECIPES[(m, t)])
        else:
            log(f"{m} has no recipe on {t}: its rows are left out")
    learned += [rc.recipe(m, "pour") for m in methods if m in TABLE1_ONLY and "pour" in tasks]
    units = [(r, s) for s in profile.seeds for r in learned if s in (r.seeds or profile.seeds)]
    return learned, units


def unit_status(out: Path, profile: Profile, methods: list[str], tasks: list[str]) -> list[dict]:
    """Every unit of a run, in order: whether ``<out>/units/`` records it, who makes it now.

    ``making`` is the holder of the unit's lock (another run's pid, host, start, command),
    or ``None``. What ``--status`` prints: a long run's progress across sessions, and the data files
    the units still to run will read. Nothing is run or written.
    """
    quiet = lambda _m: None  # noqa: E731
    rows = []
    for (m, t), record in load_beside(out, profile, methods, tasks, quiet).items():
        files = [rc.DATA[t][0].name] if m == "nearest" else []
        rows.append({"unit": beside_name(m, t), "done": record is not None, "train_wall_s": None,
                     "files": files})  # fmt: skip
    _, units = plan_units(profile, methods, tasks, quiet)
    restored = load_units(out, units, profile, quiet)
    for r, seed in units:
        record = restored.get((r.name, seed))
        rows.append({
            "unit": unit_name(r.name, seed), "done": record is not None,
            "train_wall_s": record["training"]["train_wall_s"] if record else None,
            "files": [f.name for f in r.files()],
        })  # fmt: skip
    for row in rows:
        row["making"] = None if row["done"] else unit_holder(out, row["unit"])
    return rows


DEMO_CACHE = "demo_cache"  # <out>/demo_cache/: the person's videos of the protocol episodes


@contextlib.contextmanager
def demo_cache_in(folder: Path):
    """Within it, every env this process and its workers make keep the person's videos there.

    Every unit scores the same protocol episodes (each seed of each method the same 100
    test and 50 val episodes), and recording the person's video is most of a reset's cost;
    a cached video is the same bytes (:mod:`baxter_imitate.data.demo_cache`). A cache the
    user named (``BAXTER_IMITATE_DEMO_CACHE``) is kept; yields the folder in use.
    """
    from baxter_imitate.data.demo_cache import ENV_VAR

    if os.environ.get(ENV_VAR):
        yield os.environ[ENV_VAR]
        return
    os.environ[ENV_VAR] = str(folder.resolve())
    try:
        yield os.environ[ENV_VAR]
    finally:
        os.environ.pop(ENV_VAR, None)


def keeps_demos(run):
    """``run(profile, out, ...)`` with the person's videos kept in ``<out>/demo_cache``."""

    @functools.wraps(run)
    def wrapped(profile, out: Path, *args, **kwargs):
        with demo_cache_in(out / DEMO_CACHE):
            return run(profile, out, *args, **kwargs)

    return wrapped


@keeps_demos
def run_pipeline(
    profile: Profile,
    out: Path,
    methods: list[str],
    tasks: list[str],
    data_dir: Path,
    workers: int | None = None,
    log=print,
    transfer: bool = False,
    from_records: bool = False,
) -> dict:
    """Data, training, val selection, test evaluation, tables and report; the summary.

    Args:
        profile: :data:`FULL` or :data:`QUICK` (or a smaller one, as the tests use).
        out: the work and results folder.
        methods: which rows to run (:func:`select_methods`).
        tasks: the tasks (a subset of :data:`TASKS`).
        data_dir: where the data files are found or generated.
        workers: processes for generation and evaluation (``None``: the profile's).
        log: where progress lines go.
        transfer: also run Table 3 (``benchmarks/task_transfer.py``'s multi-task models,
            in ``<out>/transfer``, with the same profile and data folder).
        from_records: run nothing: the summary, tables and report of the units that
            ``<out>/units/`` records, ``"partial"`` naming the rest; the speed floors are
            those the records carry and ``<out>/speed_floor.jsonl`` lists, and ``data`` is
            empty (each run keeps its ``data_sha256``).

    """
    from baxter_imitate.evaluation import report

    started = time.perf_counter()
    workers = profile.workers if workers is None else workers
    say = log or (lambda _m: None)
    out.mkdir(parents=True, exist_ok=True)
    _check_profile(out, profile)
    stage_wall: dict[str, float] = {}
    learned, units = plan_units(profile, methods, tasks, say)
    restored = load_units(out, units, profile, say)
    fresh = [(r, s) for r, s in units if (r.name, s) not in restored]
    beside = load_beside(out, profile, methods, tasks, say)
    if not from_records:
        speed_floor = record_speed_floor(out, say)
    else:
        speed_floor = records_speed_floor([*restored.values(), *beside.values()], out)
        to_do = [beside_name(m, t) for (m, t), record in beside.items() if record is None]
        to_do += [unit_name(r.name, s) for r, s in fresh]
        fresh, beside = [], {key: r for key, r in beside.items() if r is not None}

    # 1. data: every file an unfinished unit reads (and the file nearest-neighbour replays)
    tick = time.perf_counter()
    wanted = [
        f
        for t in tasks
        for f in rc.DATA[t]
        if any(f in r.files() for r, _ in fresh)
        or f is rc.DATA[t][0]
        and ("nearest", t) in beside
        and beside[("nearest", t)] is None
    ]
    files = {
        f.name: ensure_data(f, data_path(data_dir, f, profile), profile, workers, say)
        for f in wanted
    }
    stage_wall["data"] = time.perf_counter() - tick

    runs, evals, trained, selected, unit_rows = [], [], {}, {}, {}
    table3 = None  # task transfer's table, when run

    def timed(stage: str, since: float) -> None:
        stage_wall[stage] = stage_wall.get(stage, 0.0) + time.perf_counter() - since

    def take(record: dict, key=None) -> None:  # a finished unit's record into the tables
        runs.extend(record["runs"])
        if key is not None:
            trained[key], selected[key] = record["training"], record["selection"]
            unit_rows[key] = record["tables"]

    def show(record: dict) -> None:  # a unit's evaluation pages, where its folders are here
        for r in record["runs"]:
            if not (Path(r["out"]) / "eval_info.json").exists():
                continue  # restored from a record made on another machine
            label = f"{r['method']} ({Path(r['out']).name})"  # e.g. hierarchy-pour-seed0-help-task
            evals.append(report.EvalEntry(label, r["scored_on"], Path(r["out"])))

    # 5. tables, plots and report (after every unit: a partial summary says so)
    def write_outputs(partial: str | None, standing: dict | None = None) -> dict:
        tick = time.perf_counter()
        rows = table4_rows(runs)
        tables = build_tables([{**unit_rows[(r.name, s)], "seed": s} for r, s in units
                               if (r.name, s) in unit_rows], rows)  # fmt: skip
        if table3 is not None:
            tables[3] = table3
        figures = []  # a run of Table 1's ablations alone has no closed-loop rate to draw
        if rows:
            seed_rates = [
                {
                    "label": f"{r['method']} ({r['action_help']}, {r['trained_on']}, "
                    f"{r['person_set']})",
                    "task": r["task"],
                    "rates": r["rates"],
                }
                for r in rows
            ]
            figures.append((
                "Success per training seed (test episodes)",
                report.plot_seed_rates(seed_rates, out / "report_files" / "seeds.png"),
            ))  # fmt: skip
        timed("tables", tick)

        summary = {
            **run_header(profile),
            "budget": {
                "train_wall_s_per_method_task_seed": rc.BUDGET_S,
                "threads": rc.THREADS,
                "trainings_side_by_side": profile.jobs,
                "speed_floor": speed_floor,
            },
            "tasks": list(tasks),
            "methods": {m: METHOD_LABELS[m] for m in methods},
            "data": files,
            "recipes": {r.name: dataclasses.asdict(r) for r in learned},
            "trainings": [
                {**trained[(r.name, s)], "selection": selected[(r.name, s)]}
                for r, s in units
                if (r.name, s) in selected
            ],
            "restored_units": sorted(unit_name(name, s) for name, s in restored),
            "runs": runs,
            "tables": {str(k): v for k, v in sorted(tables.items())},
            "stage_wall_s": dict(stage_wall),
            "partial": partial,
            "from_records": from_records,
            # written from records: how many units they hold and which are still to do
            **({"units": standing} if standing is not None else {}),
            "wall_s": time.perf_counter() - started,
        }
        tmp = out / "summary.json.tmp"
        tmp.write_text(json.dumps(summary, indent=1, default=str))
        tmp.replace(out / "summary.json")
        report.write_report(
            out,
            title=f"baxter-imitate: the paper's comparison ({profile.name} run)",
            tables=[(t["title"], t["markdown"], t["notes"]) for _, t in sorted(tables.items())],
            evals=evals,
            runs=[  # a restored unit's run folders are on the machine that trained it
                report.RunEntry(f"{r.name} seed {s}: {st}", Path(v["out"]))
                for r, s in fresh
                if (r.name, s) in trained
                for st, v in trained[(r.name, s)]["stages"].items()
            ],
            meta={
                "profile": profile.name,
                **summary["versions"],
                "summary": "summary.json",
                "wall time": f"{summary['wall_s']:.0f} s",
                **({"partial run": partial} if partial else {}),
            },
            figures=figures,
        )
        return summary

    # 2-4: every unit not yet recorded, ``profile.jobs`` side by side, each from training to
    # its record in one worker (so a session that ends keeps every unit it finished): the
    # untrained rows first, then the learned units a seed at a time (every method's first
    # seed long before its last); a summary after each
    for key in restored:
        take(restored[key], key)
        show(restored[key])
    for record in beside.values():
        if record is not None:
            take(record)
            show(record)
    jobs = [("beside", m, t) for (m, t), record in beside.items() if record is None]
    jobs += [("unit", r, s) for r, s in fresh]
    inner = workers if profile.jobs <= 1 else 1  # evaluation processes within a unit
    first = profile.seeds[0] if profile.seeds else None
    tick = time.perf_counter()

    def call(job) -> tuple:
        kind, a, b = job
        if kind == "beside":
            return (run_beside, a, b, files, out, profile, inner)
        videos = profile.videos if b == first else 0
        return (run_unit, a, b, files, out, profile, inner, videos)

    finished_count = 0

    def finished(index: int, record: dict) -> None:
        nonlocal finished_count
        finished_count += 1
        kind, a, b = jobs[index]
        take(record, None if kind == "beside" else (a.name, b))
        show(record)
        if kind == "unit":
            say(f"finished {a.name} seed {b} ({record['training']['train_wall_s']:.0f} s of "
                "training)")  # fmt: skip
        if finished_count < len(jobs):
            write_outputs(partial=f"{finished_count} of {len(jobs)} units done this run")

    names = [beside_name(a, b) if kind == "beside" else unit_name(a.name, b) for kind, a, b in jobs]
    measured = speed_floor[-1] if speed_floor and not from_records else None  # this run's
    side_by_side([call(job) for job in jobs], profile.jobs, finished, out, names, measured)
    timed("units", tick)

    if transfer:  # Table 3, in its own folder: its summary stays readable alone
        import task_transfer

        tick = time.perf_counter()
        moved = task_transfer.run(
            profile, out / "transfer", task_transfer.METHODS, data_dir, workers, say
        )
        table3 = {"rows": moved["rows"], "markdown": moved["markdown"], "title": TABLE_TITLES[3],
                  "notes": [f"summary: {out / 'transfer' / 'summary.json'}"]}  # fmt: skip
        timed("transfer", tick)
    if from_records:
        recorded = len(restored) + len(beside)
        partial = (f"{recorded} of {recorded + len(to_do)} units recorded; to do: "
                   f"{', '.join(to_do)}" if to_do else None)  # fmt: skip
        return write_outputs(partial, {"recorded": recorded, "to_do": to_do})
    return write_outputs(partial=None)


def main_versions() -> dict:
    """The package, MuJoCo and torch versions every result file records."""
    import mujoco
    import torch

    import baxter_imitate

    return {
        "baxter_imitate": baxter_imitate.__version__,
        "mujoco": mujoco.__version__,
        "torch": torch.__version__,
    }


def run_header(profile: Profile) -> dict:
    """What every summary starts with: the profile, the command and the versions."""
    from baxter_imitate.doctor import versions

    return {
        "profile": dataclasses.asdict(profile),
        "command": " ".join(sys.argv),
        "versions": main_versions(),
        "all_versions": versions(),
    }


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


def export_shipped(summary: dict, folder: Path, log=print) -> list[Path]:
    """Ship each task's hierarchy: the seed best on val, its card beside the recipe's mean.

    The set ``<folder>/hierarchy-<task>-cpu`` holds that seed's selected checkpoints; its
    manifest's ``provenance`` names the recipe, the seed, the selection and the pipeline's
    command, and gives the seed's own test figure beside the mean over seeds; its
    ``README.md`` (the card) says the same in words. The seed is chosen on val episodes,
    among the seeds whose selected checkpoints are on this machine (a unit restored from a
    record made elsewhere left its files there; where a record holds the files' sha256, the
    files here must match it): the provenance and the card name the seeds that could not
    compete.
    """
    from baxter_imitate.learning.shipped import export_set

    def here(training) -> bool:  # the training's selected files, the very ones it scored
        selection = training["selection"]
        paths = selection["checkpoints"]
        if not all(Path(c).exists() for c in paths):
            return False
        recorded = selection.get("sha256")  # records before 0.8.0 hold none
        return recorded is None or all(file_sha256(c) == recorded[c] for c in paths)

    def val_key(t):
        chosen = next(
            c for c in t["selection"]["candidates"] if c["checkpoint"] == t["selection"]["chosen"]
        )
        return (chosen["val_success"], chosen["val_reached"], -t["seed"])

    written = []
    by_recipe: dict[str, list[dict]] = {}
    for training in summary["trainings"]:
        by_recipe.setdefault(training["recipe"], []).append(training)
    for name, trainings in by_recipe.items():
        if not name.startswith("hierarchy-"):
            continue
        task = name.split("-", 1)[1]
        present = [t for t in trainings if here(t)]
        absent = sorted(t["seed"] for t in trainings if t not in present)
        if not present:
            log(
                f"not shipping hierarchy-{task}-cpu: no seed's checkpoints are here (seeds "
                f"{absent} were trained elsewhere); rerun a unit here (paper_tables.py "
                f"--redo hierarchy-{task}-seed<k>, then the run)"
            )
            continue
        best = max(present, key=val_key)
        competed = sorted(t["seed"] for t in present)
        if absent:
            log(
                f"hierarchy-{task}-cpu: seeds {absent} were trained elsewhere (their files are "
                f"not here), so seed {best['seed']} is the best on val of seeds {competed} only"
            )
        flag = FLAGS[task][1]
        own = [
            r
            for r in summary["runs"]
            if (r["method"], r["trained_on"], r["scored_on"], r["split"], r["person_set"])
            == ("hierarchy", task, task, "test", "train")
        ]
        mine = next(r for r in own if r["seed"] == best["seed"])
        mean = sum(r["rates"][flag] for r in own) / len(own)
        provenance = {
            "recipe": name,
            "seed": best["seed"],
            "command": "python benchmarks/paper_tables.py",
            "selection": best["selection"],
            "chosen_by": "the seed with the most val successes (then reaches, then the lower "
            "seed) of those whose files were here",
            "competed": competed,
            "trained_elsewhere": absent,
            "action_help": mine["action_help"],
            "test": {"episodes": mine["episodes"], "rates": mine["rates"]},
            "recipe_mean_test_rate": {flag: mean, "seeds": [r["seed"] for r in own]},
            "exported_with": summary["versions"],  # each file's entry has its training's
            "data_sha256": mine["data_sha256"],
        }
        out = folder / f"hierarchy-{task}-cpu"
        manifest = export_set(best["selection"]["checkpoints"], out, provenance=provenance)
        novel = next(
            (r for r in summary["runs"]
             if (r["method"], r["trained_on"], r["scored_on"], r["split"], r["person_set"],
                 r["seed"]) == ("hierarchy", task, task, "test", "novel", best["seed"])),
            None,
        )  # fmt: skip
        trained_with = manifest["files"][0]["versions"]
        card = shipped_card(name, task, provenance, own, novel, trained_with)
        (out / "README.md").write_text(card)
        log(f"shipped {out} (seed {best['seed']})")
        written.append(out)
    return written


def shipped_card(name: str, task: str, provenance: dict, own: list, novel, versions: dict) -> str:
    """A shipped set's ``README.md``: what it is, how to use it, how it was made, its figures.

    ``provenance`` is the set's manifest entry of that name (seed, selection, test figures,
    the recipe's mean, the seeds that could not compete), ``own`` every seed's normal test
    row, ``novel`` the shipped seed's row with the novel demonstrator (or ``None``),
    ``versions`` the package, MuJoCo and torch versions it was trained with.
    """
    reached, flag = FLAGS[task][:2]
    seed, selection, test = provenance["seed"], provenance["selection"], provenance["test"]
    elsewhere = provenance["trained_elsewhere"]
    seeds = ", ".join(
        f"{r['seed']}: {r['rates'][flag]:.0%}" for r in sorted(own, key=lambda r: r["seed"])
    )
    mean = provenance["recipe_mean_test_rate"][flag]
    kinds = {"inverse-model": "inverse model", "gripper-cue": "gripper cue",
             "goal-generator": "goal generator"}  # fmt: skip
    stages = [Path(c).parent.name for c in selection["checkpoints"]]  # a stage's run folder
    files = "\n".join(
        f"| {kinds.get(stage, stage)} | `{stage}/{Path(c).name}` of the run |"
        for stage, c in zip(stages, selection["checkpoints"], strict=True)
    )
    candidates = ", ".join(
        f"{Path(c['checkpoint']).stem} {c['val_success']}" for c in selection["candidates"]
    )
    novel_line = (
        f"- with the novel demonstrator (`person_set=\"novel\"`): {flag} "
        f"{novel['rates'][flag]:.0%}, {reached} {novel['rates'][reached]:.0%};\n"
        if novel is not None else ""
    )  # fmt: skip
    return (
        f"# `{name}-cpu`: the hierarchy's {task} recipe, training seed {seed}\n\n"
        f"The paper's method (goal generator + inverse model"
        f"{' + gripper cue' if 'gripper-cue' in stages else ''}) trained on {task} by "
        f"`python benchmarks/paper_tables.py` with the recipe `{name}` "
        "(`baxter_imitate.learning.recipes.RECIPES`), so that it runs with no training. "
        "Use it wherever a checkpoint is taken:\n\n"
        f"    baxter-imitate eval --policy hierarchy --checkpoint shipped:{name}-cpu \\\n"
        f"        --task {task} --object-set novel --image-size 64 --action-help task \\\n"
        f"        --episodes 5 --out results/shipped-{task}\n\n"
        "| model | checkpoint |\n|---|---|\n"
        f"{files}\n\n"
        "## How it was chosen\n\n"
        f"Each of the recipe's training seeds kept every goal-generator epoch; each epoch was "
        f"scored on the protocol's {rc.VAL_EPISODES} val episodes and the one with the most "
        f"successes is that seed's model (seed {seed}, episodes {flag} of "
        f"{rc.VAL_EPISODES}: {candidates}). The set ships the seed whose model had the most val "
        "successes"
        + (
            f" of those trained on the exporting machine (seeds {elsewhere} were trained "
            "on another, whose files could not be shipped)"
            if elsewhere
            else ""
        )
        + ": no test episode chose anything, so its test figure below is an honest one, and "
        "the recipe's mean over seeds is what a retraining should expect.\n\n"
        "## Figures\n\n"
        f"On the protocol's {test['episodes']} test episodes of the novel objects, with the "
        f"action help `{provenance['action_help']}` (`--action-help task`):\n\n"
        f"- this set: {flag} {test['rates'][flag]:.0%}, {reached} "
        f"{test['rates'][reached]:.0%};\n"
        f"{novel_line}"
        f"- the recipe's mean over seeds ({seeds}): {mean:.0%}.\n\n"
        "`manifest.json` holds every figure, each file's sha256, the data files' sha256, the "
        "`baxter-imitate train` command of each model and the versions it was trained with "
        "(baxter-imitate "
        f"{versions['baxter_imitate']}, MuJoCo {versions['mujoco']}, torch {versions['torch']}). "
        "The same seed retrained on another CPU gives other bytes "
        "(the Recipes page of the manual says why).\n"
    )


README_START = "<!-- comparison:start (written by benchmarks/paper_tables.py --readme) -->"
README_END = "<!-- comparison:end -->"


def readme_block(summary: dict | None) -> str:
    """The README's results block: Table 4 from a summary, or what stands when there is none."""
    if summary is None:
        body = (
            "The comparison's real run (`python benchmarks/paper_tables.py`) has not finished "
            "yet, so no table stands here; until it has, the figures are the measured history "
            "of the manual's Results page (`docs/results.md`), which chose its options on the "
            "test episodes."
        )
    else:
        versions = summary["versions"]
        partial = ""
        if summary.get("units", {}).get("to_do"):  # from records: their count, not the list
            units = summary["units"]
            done = (
                f"{units['recorded']} of {units['recorded'] + len(units['to_do'])} units recorded"
            )
            partial = f" Partial: {done} (`paper_tables.py --status` lists the rest)."
        elif summary.get("partial"):
            partial = f" Partial: {summary['partial']}."
        if summary.get("from_records"):  # written from records: their trainings' wall time
            trained = sum(t["train_wall_s"] for t in summary["trainings"]) / 3600
            wall = f"the recorded units' trainings {trained:.1f} h of wall time"
        else:
            wall = f"{summary['wall_s'] / 3600:.1f} h of wall time"
        body = (
            f"From `results/comparison/summary.json` (baxter-imitate "
            f"{versions['baxter_imitate']}, MuJoCo {versions['mujoco']}, torch "
            f"{versions['torch']}; {wall}).{partial} "
            "Every choice was made on the val episodes; these are the test episodes.\n\n"
            + summary["tables"]["4"]["markdown"]
        )
    return f"{README_START}\n{body}\n{README_END}"


def write_readme(readme: Path, summary: dict | None) -> None:
    """Replace the README's results block (between its markers) with :func:`readme_block`.

    Raises:
        SystemExit: if the README lacks the markers.

    """
    text = readme.read_text()
    if README_START not in text or README_END not in text:
        raise SystemExit(f"{readme} has no results block ({README_START} ... {README_END})")
    head, rest = text.split(README_START, 1)
    tail = rest.split(README_END, 1)[1]
    readme.write_text(head + readme_block(summary) + tail)


def print_summary(summary: dict) -> None:
    """The tables as Markdown, then each stage's wall time."""
    for table in summary["tables"].values():
        print(f"\n### {table['title']}\n")
        print(table["markdown"])
        for note in table["notes"]:
            print(f"\n- {note}")
    print(
        "\nwall time per stage: "
        + ", ".join(f"{k} {v:.0f} s" for k, v in summary["stage_wall_s"].items())
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="toy sizes: a check in minutes")
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="work and results folder (default results/comparison, results/quick)",
    )
    parser.add_argument(
        "--data-dir",
        type=Path,
        default=None,
        help="where data files are found or generated (default OUT/data)",
    )
    parser.add_argument(
        "--methods", nargs="+", default=None, help=f"a subset of: {', '.join(UNTRAINED + LEARNED)}"
    )
    parser.add_argument(
        "--tasks",
        nargs="+",
        default=list(PAPER_TASKS),
        choices=TASKS,
        help="the paper's two (default), or a new task with a recipe (its hierarchy only)",
    )
    parser.add_argument("--seeds", nargs="+", type=int, default=None, help="training seeds")
    parser.add_argument(
        "--workers", type=int, default=None, help="generation/eval processes (2; quick: 1)"
    )
    parser.add_argument("--jobs", type=int, default=None, help="trainings side by side (2)")
    parser.add_argument(
        "--transfer",
        action="store_true",
        help="also run Table 3, task transfer (benchmarks/task_transfer.py) into OUT/transfer",
    )
    parser.add_argument("--json", type=Path, help="also write the summary here")
    parser.add_argument(
        "--status",
        action="store_true",
        help="only list the run's units, which OUT/units/ records and which are to do, and stop",
    )
    parser.add_argument(
        "--from-records",
        action="store_true",
        help="run nothing: write OUT's summary, tables and report from the units OUT/units/ "
        "records so far (the rest named as to do)",
    )
    parser.add_argument(
        "--export-shipped",
        type=Path,
        metavar="DIR",
        help="also write each task's hierarchy (the seed best on val) as a shipped set in DIR "
        "(assets/weights to replace the package's)",
    )
    parser.add_argument(
        "--redo",
        nargs="+",
        metavar="UNIT",
        help="only set aside what OUT holds of these units (as --status names them: record, "
        "checkpoints, evaluations; to OUT/replaced/<time>/), so that the next run makes them "
        "anew on this machine, and stop",
    )
    parser.add_argument(
        "--readme",
        type=Path,
        metavar="README",
        help="only rewrite README's results block from OUT/summary.json, and stop",
    )
    args = parser.parse_args(argv)

    if args.readme:
        out = args.out or Path("results/comparison")
        found = out / "summary.json"
        write_readme(args.readme, json.loads(found.read_text()) if found.exists() else None)
        source = found if found.exists() else "no summary"
        print(f"wrote the results block of {args.readme} from {source}")
        return 0
    profile = QUICK if args.quick else FULL
    if args.seeds is not None:
        profile = dataclasses.replace(profile, seeds=tuple(args.seeds))
    if args.jobs is not None:
        profile = dataclasses.replace(profile, jobs=args.jobs)
    out = args.out or Path("results/quick" if args.quick else "results/comparison")
    if args.redo:
        redo_units(out, args.redo, profile, select_methods(args.methods), args.tasks, print)
        return 0
    if args.status:
        rows = unit_status(out, profile, select_methods(args.methods), args.tasks)
        for r in rows:
            wall = "" if r["train_wall_s"] is None else f" ({r['train_wall_s']:.0f} s training)"
            state = "done " if r["done"] else "to do" if r["making"] is None else "being made"
            made_by = f" (by {r['making']})" if r["making"] else ""
            print(f"{state}  {r['unit']}{wall}{made_by}")
        todo = [r for r in rows if not r["done"]]
        files = sorted({f for r in todo for f in r["files"]})
        print(f"{len(rows) - len(todo)} of {len(rows)} units recorded in {out / UNITS}; "
              f"the rest read {', '.join(files) or 'no data file'}")  # fmt: skip
        return 0
    data_dir = args.data_dir or out / "data"
    summary = run_pipeline(
        profile,
        out,
        select_methods(args.methods),
        args.tasks,
        data_dir,
        workers=args.workers,
        transfer=args.transfer and not args.from_records,
        from_records=args.from_records,
    )
    print_summary(summary)
    print(f"\nwrote {out / 'report.html'} and {out / 'summary.json'} in {summary['wall_s']:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(summary, indent=1, default=str))
    if args.export_shipped:
        export_shipped(summary, args.export_shipped)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
