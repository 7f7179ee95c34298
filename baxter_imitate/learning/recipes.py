"""One recipe per learned method: its data, training stages, options, selection and budget.

A comparison is fair only if every method gets the same data, the same training budget and
the same help, and reproducible only if what was run is written down in one place. This
module is that place: :data:`RECIPES` holds, as data, each learned method's recipe per task
(the hierarchy, end-to-end, DAML on the paper's pour and place; the hierarchy alone on pick,
the first of the new tasks, with pouring's recipe), and ``benchmarks/paper_tables.py`` runs
them (data, training for every seed, selection on the protocol's ``val`` episodes, report on
``test``). :data:`TRANSFER_RECIPES` are task transfer's (the paper's Table 3:
``benchmarks/task_transfer.py``), trained on the protocol's train tasks.
The shipped weights' manifests name the recipe and seed that produced them.

What every recipe of a task shares:

* **Data**: :data:`DATA`, the task's clean file (the scripted robot and the person) and its
  off-path files (the robot's actions with joint noise, :func:`~baxter_imitate.data.dataset.
  generate`'s ``action_noise``: what taught the inverse model to come back to the path).
  Every model of every method trains on all of them.
* **Budget**: :data:`BUDGET_S` seconds of wall time per (method, task, seed) on the 2-core
  machine at one torch thread (two such trainings run side by side), stated beside the
  speed benchmark's floor of the same run. Each recipe's epochs were sized to fit it; the
  pipeline records each training's wall time and whether it did.
* **Selection**: the last stage keeps every epoch's checkpoint; each is scored on the
  first :data:`VAL_EPISODES` ``val`` episodes with the task's action help, and the one with
  the most successes (then the most reaches, then the later epoch) is the recipe's model.
  No test episode chooses anything.
* **Action help** (:mod:`baxter_imitate.evaluation.action_help`): offered to every method;
  each is reported with the helps of its ``report_help``.

Reproducibility: a data file is the same bytes for the same seed on one machine (a test
checks it), not across CPUs: ``place64.h5``'s sha256 differed between two 2-core machines.
Two causes are measured, each by forcing on one machine what another CPU would choose:
numpy's OpenBLAS picks its kernels by the CPU (``OPENBLAS_CORETYPE=SkylakeX`` changed the
robot's actions and joints and a person's frames in two demos; ``Haswell`` and ``Zen`` did
not), and numpy's float64 ``sin``/``exp``, through which the person's pace is computed, by
the instruction set (``NPY_DISABLE_CPU_FEATURES`` of AVX-512 changed ``human/time_warp``'s
last bits). A training is the same bytes for the same seed, data and thread count on one
machine (:data:`THREADS` is fixed for that reason: the thread count changes the reduction
order), not across CPUs whose kernels differ. Every record therefore carries the sha256 of
the files it trained on.
"""

from __future__ import annotations

import dataclasses

from baxter_imitate.evaluation.protocol import split_tasks
from baxter_imitate.tasks.registry import TASKS

# seconds of wall time one (method, task, seed) may train on the 2-core machine at 1 thread
# with a second training beside it: the hierarchy's pour recipe is the longest (its inverse
# model's epoch took 849 s so, 2026-12-20, Pour-v1 floor 214 steps/s in the same run)
BUDGET_S = 6000
THREADS = 1  # torch threads per training: two trainings share the 2 cores
VAL_EPISODES = 50  # the protocol's val group: every selection is made on it
TEST_EPISODES = 100  # the protocol's test group: only reported
SEEDS = (0, 1, 2)  # training seeds of every learned method
PAPER_TASKS = ("pour", "place")  # the paper's tasks: every method has a recipe on them


@dataclasses.dataclass(frozen=True)
class DataFile:
    """One paired dataset file: what ``baxter-imitate generate`` is asked to write.

    Attributes:
        name: the file's stem (``<name>.h5`` in the data folder).
        task: the task it demonstrates.
        seed: the dataset's seed.
        counts: demos of the train, val and test splits.
        action_noise: joint noise (degrees) on the robot's actions (0: on the path).

    """

    name: str
    task: str
    seed: int
    counts: tuple[int, int, int]
    action_noise: float = 0.0

    def command(self, folder: str = "data", image_size: int = 64) -> str:
        """The ``baxter-imitate generate`` command that writes it."""
        n_train, n_val, n_test = self.counts
        noise = f" --action-noise {self.action_noise:g}" if self.action_noise else ""
        return (
            f"baxter-imitate generate --task {self.task} --out {folder}/{self.name}.h5 "
            f"--image-size {image_size} --seed {self.seed} --n-train {n_train} "
            f"--n-val {n_val} --n-test {n_test}{noise}"
        )


@dataclasses.dataclass(frozen=True)
class Stage:
    """One model a recipe trains, from its :data:`~baxter_imitate.policies.TRAINABLE` preset.

    Attributes:
        name: the stage's name (its run folder).
        trainable: the model's ``baxter-imitate train`` name.
        fields: configuration fields set over the ``cpu`` preset.
        epochs: epochs to train (``None``: the preset's).
        steps_per_epoch: cap on an epoch's steps (``None``: the whole train split).
        reads: ``(field, stage)`` pairs: the field is set to that earlier stage's
            ``best.pt`` (the goal generator trained to be read by the recipe's inverse model).
        data: names of the data files it trains on (``None``: all the task's :data:`DATA`).
        balance_tasks: give each task of its files an even share of every epoch (the
            trainer's ``balance_tasks``: the multi-task recipes of task transfer).

    """

    name: str
    trainable: str
    fields: tuple[tuple[str, object], ...] = ()
    epochs: int | None = None
    steps_per_epoch: int | None = None
    reads: tuple[tuple[str, str], ...] = ()
    data: tuple[str, ...] | None = None
    balance_tasks: bool = False


@dataclasses.dataclass(frozen=True)
class Recipe:
    """How one learned method is trained on one task and chosen (see the module doc).

    Attributes:
        method: the method's name in the tables (and ``--methods``).
        policy: the harness's policy name (``None``: a model scored offline only, Table 1's
            ablations: no selection on val, its ``best.pt`` is the model).
        task: the task it is trained on.
        stages: the models, in order; the last keeps every epoch for the selection.
        report_help: the action helps it is reported with (``"none"``, ``"task"``).
        policy_options: keyword options of the policy.
        select_help: the help its val episodes run with.
        seeds: its training seeds (``None``: :data:`SEEDS`).
        select_epochs: the last stage's epochs that compete on val (``None``: every one;
            those that did not run are skipped, and with none left the last epoch is
            the model): a model of many short epochs (DAML's 50) would otherwise spend
            more on its selection than on its training.

    """

    method: str
    policy: str | None
    task: str
    stages: tuple[Stage, ...]
    report_help: tuple[str, ...] = ("none", "task")
    policy_options: tuple[tuple[str, object], ...] = ()
    select_help: str = "task"
    seeds: tuple[int, ...] | None = None
    select_epochs: tuple[int, ...] | None = None

    @property
    def name(self) -> str:
        """``<method>-<task>``: the recipe's name in manifests and the summary."""
        return f"{self.method}-{self.task}"

    def files(self) -> tuple[DataFile, ...]:
        """The data files its stages read, in :data:`DATA_FILES`' order."""
        default = [f.name for f in DATA.get(self.task, ())]
        wanted = {n for s in self.stages for n in (s.data or default)}
        return tuple(f for f in DATA_FILES.values() if f.name in wanted)


DATA: dict[str, tuple[DataFile, ...]] = {
    "pour": (
        DataFile("pour64", "pour", 0, (230, 29, 30)),
        DataFile("pour64_noise6", "pour", 1, (230, 29, 0), action_noise=6.0),
    ),
    "place": (
        DataFile("place64", "place", 0, (230, 29, 30)),
        DataFile("place64_noise6", "place", 1, (150, 15, 0), action_noise=6.0),
        DataFile("place64_noise6b", "place", 2, (230, 15, 0), action_noise=6.0),
    ),
}
# the first new task and the held-out tasks (whose single-task hierarchies are the ceiling
# of closed-loop transfer): the pour recipe's files, the same sizes and seeds
for _task in ("pick", *split_tasks("held_out")):
    DATA[_task] = (
        DataFile(f"{_task}64", _task, 0, (230, 29, 30)),
        DataFile(f"{_task}64_noise6", _task, 1, (230, 29, 0), action_noise=6.0),
    )


def task_file(task: str) -> DataFile:
    """A task's clean file: its recipe's first (``pour64`` ...), else one of the same kind.

    The same sizes (230/29/30 demos) and seed (0) as pouring's, named ``<task>64``.
    """
    return DATA[task][0] if task in DATA else DataFile(f"{task}64", task, 0, (230, 29, 30))


# every file a recipe or task transfer reads, by name: the recipes' files, then each other
# task's clean file
DATA_FILES: dict[str, DataFile] = {f.name: f for files in DATA.values() for f in files}
DATA_FILES.update({task_file(t).name: task_file(t) for t in TASKS if t not in DATA})

# the inverse model both tasks' hierarchies read: the current joints in, a 10-step target
# (1.6 deg test RMSE against 6.2 deg with the paper's k = 1 and no state)
_INVERSE = (("k", 10), ("use_state", True), ("predict_delta", True))
# the goal generator trained to be read by it, every goal imagined from the first view
_GENERATOR = (("residual", True), ("loss", "l1"), ("inverse_weight", 5), ("from_start", True))


def _hierarchy(
    task: str, inverse_steps: int | None, phase: bool, cue: bool, help_name: str = "task"
) -> Recipe:
    generator = _GENERATOR + ((("human_align", "phase"),) if phase else ())
    stages = [
        Stage("inverse-model", "inverse-model", _INVERSE, epochs=2, steps_per_epoch=inverse_steps),
        Stage(
            "goal-generator",
            "goal-generator",
            generator,
            epochs=3,
            steps_per_epoch=2731,
            reads=(("inverse_model", "inverse-model"),),
        ),
    ]
    if cue:  # read from the clean and the first off-path file (the release is the person's)
        data = tuple(f.name for f in DATA[task][:2])
        stages.insert(1, Stage("gripper-cue", "gripper-cue", data=data))
    return Recipe(
        "hierarchy",
        "hierarchy",
        task,
        tuple(stages),
        report_help=(help_name,),
        select_help=help_name,
    )


def _baseline(
    method: str, policy: str, trainable: str, task: str, fields=(), epochs=None, select=None
) -> Recipe:
    stage = Stage(method, trainable, fields, epochs=epochs)
    return Recipe(method, policy, task, (stage,), select_epochs=select)


# Table 1's ablations of the goal generator (the paper's inputs, one loss term; CycleGAN's
# unpaired translation): scored offline on the pour test split, one seed
ABLATIONS = (
    Recipe("goal-generator-l1", None, "pour",
           (Stage("goal-generator-l1", "goal-generator", (("loss", "l1"),)),), seeds=(0,)),
    Recipe("goal-generator-l2", None, "pour",
           (Stage("goal-generator-l2", "goal-generator", (("loss", "l2"),)),), seeds=(0,)),
    Recipe("cycle-gan", None, "pour", (Stage("cycle-gan", "cycle-gan"),), seeds=(0,)),
)  # fmt: skip

RECIPES: dict[tuple[str, str], Recipe] = {(r.method, r.task): r for r in ABLATIONS}
# a new task's hierarchy: pouring's recipe (all of its inverse model's data, goals paired by
# phase), with the gripper cue its closing gripper needs and pouring's does not, and no
# action help (none is tuned for it: a held wrist would keep the hand from turning down to
# its top grasp)
for _task in ("pick", *split_tasks("held_out")):
    RECIPES[("hierarchy", _task)] = _hierarchy(_task, None, True, True, help_name="none")
for _task in PAPER_TASKS:
    for _recipe in (
        _hierarchy(_task, None if _task == "pour" else 1200, _task == "pour", _task == "place"),
        # the inverse model's horizon and inputs, which the comparison offers every method
        # the inverse model's 2 epochs over the same files: the same optimisation steps
        _baseline("end-to-end", "end_to_end", "end-to-end", _task, _INVERSE, epochs=2),
        # DAML's 50 short epochs: every tenth competes (50 x 50 val episodes would cost more
        # than its training)
        _baseline("daml", "daml", "daml", _task, select=(10, 20, 30, 40, 50)),
    ):
        RECIPES[(_recipe.method, _task)] = _recipe


# ---------------------------------------------------------------------------- task transfer
# The paper's Table 3: a model trained on the protocol's train tasks (protocol.TASK_SPLIT),
# scored offline (joint RMSE) on their test demos and on the held-out tasks' it never saw.
# Every method trains on the same files, the train tasks' clean files, each task an even
# share of every epoch, and is given the optimisation steps of its pour recipe: an epoch of
# the inverse model and end-to-end is the 2 pour files' 460 train demos x 190 samples (the
# 10-step target) in batches of 64, of DAML their 460 demos in meta-batches of 8; the
# gripper cue's is pick's 460 demos x 199 samples.
TRANSFER = "transfer"  # the multi-task recipes' task name in manifests and summaries
TRANSFER_STEPS = {"inverse-model": 1365, "end-to-end": 1365, "daml": 57, "gripper-cue": 1430}
_TRAIN_TASK_FILES = tuple(task_file(t).name for t in split_tasks("train"))
# each method's pour stage (its fields and epochs), capped, on the train tasks' files
_POUR_STAGES = {
    "inverse-model": RECIPES[("hierarchy", "pour")].stages[0],
    "end-to-end": RECIPES[("end-to-end", "pour")].stages[0],
    "daml": RECIPES[("daml", "pour")].stages[0],
}
TRANSFER_RECIPES = {
    method: Recipe(
        method,
        None,  # scored offline: its best.pt (the lowest val loss over the train tasks)
        TRANSFER,
        (
            dataclasses.replace(
                stage,
                steps_per_epoch=TRANSFER_STEPS[method],
                data=_TRAIN_TASK_FILES,
                balance_tasks=True,
            ),
        ),
    )
    for method, stage in _POUR_STAGES.items()
}
# Beyond the paper: the whole hierarchy on tasks it never saw. Pick's recipe (inverse model,
# gripper cue, goal generator from the first view paired by phase) on the train tasks'
# files, each task an even share: its inverse model is Table 3's, its cue and generator
# pick's stages at pick's optimisation steps. Scored in closed loop on the held-out tasks, with each
# stage's best.pt (the lowest loss on the train tasks' val demos): no held-out task's
# episode or demo chooses anything.
_PICK_STAGES = {s.name: s for s in RECIPES[("hierarchy", "pick")].stages}
TRANSFER_HIERARCHY = Recipe(
    "hierarchy",
    "hierarchy",
    TRANSFER,
    (
        TRANSFER_RECIPES["inverse-model"].stages[0],
        dataclasses.replace(_PICK_STAGES["gripper-cue"], data=_TRAIN_TASK_FILES,
                            steps_per_epoch=TRANSFER_STEPS["gripper-cue"], balance_tasks=True),
        dataclasses.replace(_PICK_STAGES["goal-generator"], data=_TRAIN_TASK_FILES,
                            balance_tasks=True),
    ),
    report_help=("none",),
    select_help="none",
)  # fmt: skip


def recipe(method: str, task: str) -> Recipe:
    """The recipe of a method on a task.

    Raises:
        ValueError: for a method or task without one (the message lists those there are).

    """
    if (method, task) not in RECIPES:
        known = ", ".join(sorted({f"{m} on {t}" for m, t in RECIPES}))
        raise ValueError(f"no recipe for {method!r} on {task!r}; the recipes: {known}")
    return RECIPES[(method, task)]
