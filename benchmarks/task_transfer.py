"""Table 3 of the paper: task transfer, joint RMSE on tasks a model saw and on tasks it never saw.

The paper trains the inverse model, end-to-end and DAML on 15 of MIME's tasks and scores
their joint RMSE on the test demos of those tasks and of 5 they never saw (inverse model
18.05 seen, 16.90 unseen; end-to-end 23.63 / 24.83; DAML 35.90 / 36.45): its claim is
that the inverse model is task-agnostic. Here, with the protocol's published task split
(:data:`baxter_imitate.evaluation.protocol.TASK_SPLIT`: 8 train tasks, 3 held out):

1. **Data**: every task's clean file (:func:`baxter_imitate.learning.recipes.task_file`,
   230/29/30 demos at 64 px), generated if missing; each file's sha256 is recorded.
2. **Training**: :data:`~baxter_imitate.learning.recipes.TRANSFER_RECIPES` (the inverse
   model, end-to-end, DAML: the same files, the train tasks', each task an even share of
   every epoch, each method the optimisation steps of its pour recipe) for every training
   seed, ``--jobs`` (2) at a time at one torch thread; an interrupted training resumes.
   Each (method, seed) is a unit, recorded with its scores in ``<out>/units/`` when done
   and restored by a later run on any machine (as ``paper_tables.py``'s).
3. **Scores**: each seed's ``best.pt`` (the lowest loss on the train tasks' val demos: no
   test demo chooses anything) on every task's test demos: the joint RMSE of the 14 arm
   joints per demo, pooled over the train tasks (seen) and over the held-out tasks
   (unseen), beside the "repeat the current joints" floor on the same demos (per target
   horizon) and the paper's figures (MIME, real Baxter, as printed).
4. **Tables**: per method, the mean over seeds of the seen and unseen RMSE in degrees,
   each seed's figures, and unseen / seen (the paper's claim: about 1 for the inverse
   model); then every task's RMSE. ``<out>/summary.json`` and ``<out>/table3.md``.

**Beyond the paper, the closed loop on unseen tasks** (``--closed-loop``): the whole
hierarchy trained on the train tasks only
(:data:`~baxter_imitate.learning.recipes.TRANSFER_HIERARCHY`: Table 3's inverse model,
copied from Table 3's run of the seed when ``<out>`` has it rather than trained twice, a
gripper cue and a goal generator, each stage's ``best.pt``), run on each held-out task's
100 test episodes (novel objects, no action help), beside that task's expert and its own
hierarchy (``RECIPES[("hierarchy", task)]``, pick's recipe on the task's files, chosen on
its val episodes as in ``paper_tables.py``: the ceiling of transfer), each seed's rate,
the mean and the pooled Wilson interval (``paper_tables.py``'s Table 4 code); and the
multi-task inverse model and cue given perfect goals on each held-out task's test demos,
which says whether the goals or the low level fail. Every one of them is a unit as well.

    python benchmarks/task_transfer.py                        # hours: see docs/results.md
    python benchmarks/task_transfer.py --seeds 0 --methods inverse-model
    python benchmarks/task_transfer.py --closed-loop --methods --seeds 0   # the loop only
    python benchmarks/task_transfer.py --quick                # minutes: a check it runs
    python benchmarks/task_transfer.py --from-records --closed-loop   # where a run stands

``--quick`` runs the same steps at toy size (4 demos a file at 32 px, one epoch of two steps
at tiny widths, two seeds) into ``results/transfer-quick``: a check, not numbers to compare.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:  # the sibling benchmark scripts hold Table 2's scoring
    sys.path.insert(0, str(_HERE))

import inverse_model  # noqa: E402
import paper_tables  # noqa: E402

from baxter_imitate.evaluation.protocol import split_tasks  # noqa: E402
from baxter_imitate.evaluation.runner import FLAGS, wilson_interval  # noqa: E402
from baxter_imitate.learning import recipes as rc  # noqa: E402
from baxter_imitate.tasks.registry import TASKS  # noqa: E402

METHODS = tuple(rc.TRANSFER_RECIPES)  # inverse-model, end-to-end, daml
# the paper's Table 3 (MIME, 15 train tasks, 5 unseen; joint RMSE as printed): seen, unseen
PAPER = {"inverse-model": (18.05, 16.90), "end-to-end": (23.63, 24.83), "daml": (35.90, 36.45)}
LABELS = {
    "inverse-model": "inverse model (ours)",
    "end-to-end": "end-to-end (MIME's baseline)",
    "daml": "DAML (Yu et al. 2018)",
}
# what table3.md says in place of a table whose units are all still to do (see "Partial")
NO_UNIT_YET = "No unit of this table is recorded yet."
# the full run's folder is paper_tables --transfer's, whose units/ is committed
QUICK_OUT, FULL_OUT = Path("results/transfer-quick"), Path("results/comparison/transfer")


def pooled(rows_by_task: dict[str, dict], tasks) -> dict:
    """Mean and standard error (degrees) over the demos of ``tasks``, pooled."""
    rmse = np.concatenate([rows_by_task[t]["per_demo_rad"] for t in tasks])
    stderr = rmse.std(ddof=1) / np.sqrt(len(rmse)) if len(rmse) > 1 else 0.0
    return {
        "rmse_deg": float(np.rad2deg(rmse.mean())),
        "stderr_deg": float(np.rad2deg(stderr)),
        "demos": len(rmse),
    }


def score(path: str, test_files: dict[str, str]) -> dict[str, dict]:
    """A checkpoint's Table 2 row on each task's test demos, by task."""
    return {t: inverse_model.checkpoint_row(f, "test", path) for t, f in test_files.items()}


def floor_scores(test_files: dict[str, str], k: int) -> dict[str, dict]:
    """The "repeat the current joints" floor at horizon ``k`` on each task's test demos."""
    return {t: inverse_model.floor_rows(f, "test", k)[1] for t, f in test_files.items()}


def table3_rows(scores: dict, floors: dict, train: tuple, held_out: tuple) -> list[dict]:
    """Per method (and floor): seen and unseen RMSE per seed, their means and the ratio.

    Args:
        scores: ``{method: {seed: {task: row}}}`` (:func:`score`).
        floors: ``{k: {task: row}}`` (:func:`floor_scores`).
        train: the tasks the models trained on.
        held_out: the tasks they never saw.

    """
    rows = []
    entries = [(m, LABELS[m], by_seed) for m, by_seed in scores.items()]
    entries += [(f"floor-k{k}", f"repeat the current joints (floor, k={k})", {None: by_task})
                for k, by_task in sorted(floors.items())]  # fmt: skip
    for method, label, by_seed in entries:
        seeds = sorted(by_seed, key=lambda s: -1 if s is None else s)
        per_seed = [
            {"seed": s, "seen": pooled(by_seed[s], train), "unseen": pooled(by_seed[s], held_out)}
            for s in seeds
        ]
        seen = float(np.mean([r["seen"]["rmse_deg"] for r in per_seed]))
        unseen = float(np.mean([r["unseen"]["rmse_deg"] for r in per_seed]))
        per_task = {
            t: float(np.mean([np.rad2deg(by_seed[s][t]["rmse_rad"]) for s in seeds]))
            for t in (*train, *held_out)
        }
        rows.append({
            "method": method, "label": label, "seeds": [r["seed"] for r in per_seed],
            "per_seed": per_seed, "seen_deg": seen, "unseen_deg": unseen,
            "unseen_over_seen": unseen / seen if seen > 0 else None,
            "per_task_deg": per_task, "paper": PAPER.get(method),
        })  # fmt: skip
    return rows


def table3_markdown(rows: list[dict]) -> str:
    """Table 3 as Markdown: each row's means, each seed's figures, the paper's beside."""
    lines = ["| method | seen RMSE deg | unseen RMSE deg | unseen / seen | each seed: seen / "
             "unseen (stderr) | paper: seen / unseen |", "|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        seeds = "; ".join(
            ("" if p["seed"] is None else f"{p['seed']}: ")
            + f"{p['seen']['rmse_deg']:.2f} ({p['seen']['stderr_deg']:.2f}) / "
            f"{p['unseen']['rmse_deg']:.2f} ({p['unseen']['stderr_deg']:.2f})"
            for p in r["per_seed"]
        )
        ratio = "-" if r["unseen_over_seen"] is None else f"{r['unseen_over_seen']:.2f}"
        paper = f"{r['paper'][0]:g} / {r['paper'][1]:g}" if r["paper"] else "-"
        lines.append(f"| {r['label']} | {r['seen_deg']:.2f} | {r['unseen_deg']:.2f} | {ratio} "
                     f"| {seeds} | {paper} |")  # fmt: skip
    return "\n".join(lines)


def per_task_markdown(rows: list[dict], train: tuple, held_out: tuple) -> str:
    """Every task's RMSE (degrees, the mean over seeds), held-out tasks marked."""
    tasks = (*train, *held_out)
    names = [t if t in train else f"{t} (held out)" for t in tasks]
    lines = ["| method | " + " | ".join(names) + " |", "|---" * (len(tasks) + 1) + "|"]
    for r in rows:
        cells = " | ".join(f"{r['per_task_deg'][t]:.2f}" for t in tasks)
        lines.append(f"| {r['label']} | {cells} |")
    return "\n".join(lines)


def data_differences(records: dict) -> dict[str, dict[str, list[str]]]:
    """Data files that Table 3's units hold different bytes of: file -> sha256 -> units.

    ``records`` are :func:`transfer_unit`'s by unit name; records made before units kept
    ``data_sha256`` hold none and are left out. Empty: every unit saw the same bytes.
    """
    seen: dict[str, dict[str, list[str]]] = {}
    for name, record in sorted(records.items()):
        for file, sha in (record.get("data_sha256") or {}).items():
            seen.setdefault(file, {}).setdefault(sha, []).append(name)
    return {file: shas for file, shas in seen.items() if len(shas) > 1}


def transfer_unit(recipe, seed: int, files: dict, out: Path, profile, tests: dict) -> dict:
    """One (method, seed): train it, score it and its floor on every task, record it.

    Runs in a worker when units run side by side; the record
    (``<out>/units/<recipe>-seed<k>.json``, :func:`paper_tables.save_unit`) lets a later
    session restore the unit without its checkpoint or any data.
    """
    trained = paper_tables.train_recipe(recipe, seed, files, out, profile)
    best = trained["stages"][recipe.stages[-1].name]["best"]
    k = inverse_model._horizon(best)
    # the bytes it was trained and scored on: units made on other machines may differ
    used = [f.name for f in recipe.files()] + [rc.task_file(t).name for t in tests]
    record = {"training": trained, "scores": score(best, tests), "horizon": k,
              "floors": floor_scores(tests, k),
              "data_sha256": {n: files[n]["sha256"] for n in sorted(set(used))},
              "versions": paper_tables.main_versions()}  # fmt: skip
    name = paper_tables.unit_name(recipe.name, seed)
    paper_tables.save_unit(out, name, dataclasses.asdict(recipe), profile, record)
    return record


# ---------------------------------------------------------------------------- closed loop
def closed_loop_unit(recipe, seed: int, files: dict, out: Path, profile, workers: int,
                     held_out: tuple) -> dict:  # fmt: skip
    """One seed of the multi-task hierarchy: train it, run it on every held-out task, record it.

    Each held-out task's test episodes (novel objects, no action help), and its inverse
    model and cue given perfect goals on the task's test demos
    (:func:`closed_loop.oracle_goals`), which tells the goals' failures from the low level's.
    Every stage's ``best.pt`` is the model: nothing is chosen on a held-out task.
    """
    import closed_loop

    name = paper_tables.unit_name(recipe.name, seed)
    log = paper_tables._unit_log(out, name)
    trained = paper_tables.train_recipe(recipe, seed, files, out, profile)
    best = {s.trainable: trained["stages"][s.name]["best"] for s in recipe.stages}
    checkpoints = paper_tables.policy_checkpoints(recipe, trained, best["goal-generator"])
    data = [files[f.name]["sha256"] for f in recipe.files()]
    runs, perfect = [], {}
    for task in held_out:
        settings = paper_tables.settings_for(
            recipe.policy, task, checkpoints, profile, "test", recipe.select_help,
            options=recipe.policy_options,
        )  # fmt: skip
        result = paper_tables.evaluation(out, f"{name}-{task}", settings, workers, log)
        runs.append(paper_tables.run_record(recipe.method, rc.TRANSFER, seed, settings, result,
                                            data, trained["train_wall_s"]))  # fmt: skip
        oracle = closed_loop.oracle_goals(files[rc.task_file(task).name]["path"],
                                          best["inverse-model"], profile.test_episodes,
                                          gripper_cue=best.get("gripper-cue"))  # fmt: skip
        agg = oracle["aggregate"]
        perfect[task] = {"episodes": agg["episodes"],
                         "counts": {f: agg[f]["count"] for f in FLAGS[task]}}  # fmt: skip
        log(f"{task}: {result['aggregate']['is_success']['count']} successes; perfect goals "
            f"{perfect[task]['counts']['is_success']} of {agg['episodes']}")  # fmt: skip
    record = {"training": trained, "runs": runs, "perfect_goals": perfect,
              "versions": paper_tables.main_versions()}  # fmt: skip
    paper_tables.save_unit(out, name, dataclasses.asdict(recipe), profile, record)
    return record


def perfect_goals_rows(records: dict, held_out: tuple) -> list[dict]:
    """Per held-out task: the multi-task low level given perfect goals, each seed and pooled.

    ``records`` are :func:`closed_loop_unit`'s, by seed (none recorded: no rows).
    """
    rows = []
    if not records:
        return rows
    for task in held_out:
        seeds = sorted(records)
        counts = [records[s]["perfect_goals"][task] for s in seeds]
        k = sum(c["counts"]["is_success"] for c in counts)
        n = sum(c["episodes"] for c in counts)
        first = FLAGS[task][0]
        rows.append({
            "task": task, "seeds": seeds, "first_flag": first,
            "per_seed": [(c["counts"]["is_success"], c["counts"][first], c["episodes"])
                         for c in counts],
            "mean": k / n if n else 0.0, "pooled_wilson95": list(wilson_interval(k, n)),
        })  # fmt: skip
    return rows


def perfect_goals_markdown(rows: list[dict]) -> str:
    """The perfect-goals rows as Markdown: each seed's successes (and first flag) of n."""
    lines = ["| held-out task | each seed: successes (first flag) / demos | mean [pooled Wilson "
             "95%] |", "|---|---|---|"]  # fmt: skip
    for r in rows:
        seeds = "; ".join(
            f"{s}: {k} ({f} {r['first_flag']}) / {n}"
            for s, (k, f, n) in zip(r["seeds"], r["per_seed"], strict=True)
        )
        lo, hi = r["pooled_wilson95"]
        lines.append(f"| {r['task']} | {seeds} | {r['mean']:.0%} [{lo:.2f}, {hi:.2f}] |")
    return "\n".join(lines)


@paper_tables.keeps_demos
def run(profile, out: Path, methods, data_dir: Path, workers: int | None = None, log=print,
        closed: bool = False, from_records: bool = False):  # fmt: skip
    """Data, training, scores and tables of task transfer; the summary (see the module doc).

    Each (method, seed) is a unit recorded when done and restored by a later run, as in
    ``paper_tables.py``; data is made only for units not yet recorded. With ``closed``, the
    closed loop on the held-out tasks too: the multi-task hierarchy's units, and on each
    held-out task the expert's and the single-task hierarchy's (the ceiling). With
    ``from_records``, nothing runs: the tables and summary of the units ``<out>/units/``
    records (``"partial"`` names the rest; ``data`` is empty, each record keeps its files'
    sha256), as ``paper_tables.py --from-records`` does for Table 4.
    """
    started = time.perf_counter()
    workers = profile.workers if workers is None else workers
    train, held_out = split_tasks("train"), split_tasks("held_out")
    out.mkdir(parents=True, exist_ok=True)
    paper_tables._check_profile(out, profile)
    recipes = [rc.TRANSFER_RECIPES[m] for m in methods]
    units = [(r, s) for s in profile.seeds for r in recipes]
    records = {
        (r.name, s): paper_tables.load_unit(
            out, paper_tables.unit_name(r.name, s), dataclasses.asdict(r), profile, log,
            ("training", "scores", "floors"),
        )
        for r, s in units
    }  # fmt: skip
    fresh = [(r, s) for r, s in units if records[(r.name, s)] is None]
    # the closed loop's units: the hierarchy on the train tasks, each held-out task's expert
    # and own hierarchy (the ceiling)
    looped = held_out if closed else ()
    multi = [(rc.TRANSFER_HIERARCHY, s) for s in profile.seeds if closed]
    ceilings = [(rc.RECIPES[("hierarchy", t)], s) for s in profile.seeds for t in looped]
    experts = paper_tables.load_beside(out, profile, ["expert"], looped, log)
    loop_records = {
        (r.name, s): paper_tables.load_unit(
            out, paper_tables.unit_name(r.name, s), dataclasses.asdict(r), profile, log,
            ("training", "runs") + (("perfect_goals",) if r is rc.TRANSFER_HIERARCHY else ()),
        )
        for r, s in multi + ceilings
    }  # fmt: skip
    loop_fresh = [(r, s) for r, s in multi + ceilings if loop_records[(r.name, s)] is None]
    to_do = []  # with from_records, the units not recorded yet
    if not from_records:
        speed_floor = paper_tables.record_speed_floor(out, log)
    else:
        found = [*records.values(), *loop_records.values(), *experts.values()]
        speed_floor = paper_tables.records_speed_floor(found, out)
        to_do = [paper_tables.unit_name(r.name, s) for r, s in fresh + loop_fresh]
        to_do += [paper_tables.beside_name("expert", t)
                  for (_, t), record in experts.items() if record is None]  # fmt: skip
        units = [(r, s) for r, s in units if (r, s) not in fresh]
        multi = [(r, s) for r, s in multi if (r, s) not in loop_fresh]
        ceilings = [(r, s) for r, s in ceilings if (r, s) not in loop_fresh]
        experts = {key: record for key, record in experts.items() if record is not None}
        loop_records = {key: record for key, record in loop_records.items() if record is not None}
        fresh, loop_fresh = [], []

    tick = time.perf_counter()
    # every task's clean file, then the off-path files of the ceilings to train
    wanted = {rc.task_file(t).name: rc.task_file(t) for t in TASKS} if fresh or loop_fresh else {}
    wanted.update({f.name: f for r, _ in loop_fresh for f in r.files()})
    files = {}
    for f in wanted.values():
        path = paper_tables.data_path(data_dir, f, profile)
        files[f.name] = paper_tables.ensure_data(f, path, profile, workers, log)
    tests = {t: files[rc.task_file(t).name]["path"] for t in (*train, *held_out)} if fresh else {}
    wall = {"data": time.perf_counter() - tick}

    tick = time.perf_counter()
    jobs = [("table3", r, s) for r, s in fresh]
    jobs += [("loop", r, s) for r, s in loop_fresh if r is rc.TRANSFER_HIERARCHY]
    jobs += [("expert", t, None) for (_, t), record in experts.items() if record is None]
    jobs += [("loop", r, s) for r, s in loop_fresh if r is not rc.TRANSFER_HIERARCHY]
    inner = workers if profile.jobs <= 1 else 1  # evaluation processes within a unit

    def call(job) -> tuple:
        kind, what, seed = job
        if kind == "table3":
            return (transfer_unit, what, seed, files, out, profile, tests)
        if kind == "expert":
            return (paper_tables.run_beside, "expert", what, files, out, profile, inner)
        if what is rc.TRANSFER_HIERARCHY:
            return (closed_loop_unit, what, seed, files, out, profile, inner, held_out)
        return (paper_tables.run_unit, what, seed, files, out, profile, inner, 0)

    def done(index: int, record: dict) -> None:
        kind, what, seed = jobs[index]
        if kind == "expert":
            experts[("expert", what)] = record
            log(f"finished the expert on {what}")
            return
        (records if kind == "table3" else loop_records)[(what.name, seed)] = record
        log(f"finished {what.name} seed {seed}")

    names = [paper_tables.beside_name("expert", what) if kind == "expert"
             else paper_tables.unit_name(what.name, seed)
             for kind, what, seed in jobs]  # fmt: skip
    measured = speed_floor[-1] if speed_floor and not from_records else None  # this run's
    paper_tables.side_by_side([call(job) for job in jobs], profile.jobs, done, out, names, measured)
    wall["units"] = time.perf_counter() - tick
    scores: dict = {}
    floors: dict = {}
    for r, seed in units:
        record = records[(r.name, seed)]
        scores.setdefault(r.method, {})[seed] = record["scores"]
        floors.setdefault(record["horizon"], record["floors"])
    rows = table3_rows(scores, floors, train, held_out)
    by_name = {paper_tables.unit_name(r.name, s): records[(r.name, s)] for r, s in units}
    differs = data_differences(by_name)

    markdown = table3_markdown(rows)
    per_task = per_task_markdown(rows, train, held_out)
    loop = None
    if closed:
        by_seed = {s: loop_records[(r.name, s)] for r, s in multi}
        loop_runs = [r for rec in [*loop_records.values(), *experts.values()] for r in rec["runs"]]
        loop_rows = paper_tables.table4_rows(loop_runs)
        perfect = perfect_goals_rows(by_seed, held_out)
        loop = {
            "recipes": {r.name: dataclasses.asdict(r) for r, _ in multi + ceilings},
            "trainings": [rec["training"] for rec in loop_records.values()],
            "runs": loop_runs,
            "rows": loop_rows,
            "markdown": paper_tables.table4_markdown(loop_rows),
            "perfect_goals": perfect,
            "perfect_goals_markdown": perfect_goals_markdown(perfect),
        }  # fmt: skip
    recorded = len(units) + len(multi) + len(ceilings) + len(experts)
    partial = (f"{recorded} of {recorded + len(to_do)} units recorded; to do: "
               f"{', '.join(to_do)}" if to_do else None)  # fmt: skip
    (out / "table3.md").write_text(
        f"# Table 3: task transfer ({profile.name} run)\n\nTrained on {', '.join(train)}; "
        f"held out: {', '.join(held_out)}. Joint RMSE per demo, degrees."
        + (f" Partial: {partial}." if partial else "")
        + (" Units trained on different bytes of " + ", ".join(
            f"{file} ({' / '.join('; '.join(u) for u in shas.values())})"
            for file, shas in differs.items()) + "." if differs else "")
        + f"\n\n{markdown}\n\n"
        f"## Per task\n\n{per_task}\n"
        + ("" if loop is None else
           "\n## Closed loop on the held-out tasks\n\nTest episodes, novel objects: the "
           "hierarchy trained on the train tasks (trained on `transfer`), each task's own "
           "hierarchy (the ceiling) and the expert.\n\n"
           f"{loop['markdown'] if loop['rows'] else NO_UNIT_YET}\n\nThe multi-task inverse "
           "model and cue given perfect goals (each held-out task's test demos):\n\n"
           f"{loop['perfect_goals_markdown'] if loop['perfect_goals'] else NO_UNIT_YET}\n")
    )  # fmt: skip
    summary = {
        **paper_tables.run_header(profile),
        "task_split": {"train": list(train), "held_out": list(held_out)},
        "budget": {
            "train_wall_s_per_method_seed": rc.BUDGET_S,
            "threads": rc.THREADS,
            "trainings_side_by_side": profile.jobs,
            "speed_floor": speed_floor,
        },
        "data": files,
        "recipes": {r.name: dataclasses.asdict(r) for r in recipes},
        "trainings": [records[(r.name, s)]["training"] for r, s in units],
        "restored_units": [
            paper_tables.unit_name(r.name, s) for r, s in units if (r, s) not in fresh
        ]
        + [
            paper_tables.unit_name(r.name, s)
            for r, s in multi + ceilings
            if (r, s) not in loop_fresh
        ]
        + [
            paper_tables.beside_name("expert", t)
            for (_, t), _ in experts.items()
            if ("expert", t, None) not in jobs
        ],
        "scores": scores,
        # each unit's data files (sha256) and the files some units hold other bytes of
        "data_sha256_by_unit": {n: rec.get("data_sha256") for n, rec in by_name.items()},
        "data_differences": differs,
        "rows": rows,
        "markdown": markdown,
        "per_task_markdown": per_task,
        "closed_loop": loop,
        "stage_wall_s": wall,
        "partial": partial,
        "from_records": from_records,
        # written from records: how many units they hold and which are still to do
        **({"units": {"recorded": recorded, "to_do": to_do}} if from_records else {}),
        "wall_s": time.perf_counter() - started,
    }
    tmp = out / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=1, default=str))
    tmp.replace(out / "summary.json")
    return summary


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="toy sizes: a check in minutes")
    parser.add_argument(
        "--out", type=Path, help=f"work and results folder (default {FULL_OUT}, {QUICK_OUT})"
    )
    parser.add_argument(
        "--data-dir", type=Path, help="where data files are found or generated (default OUT/data)"
    )
    parser.add_argument(
        "--methods",
        nargs="*",
        default=list(METHODS),
        choices=METHODS,
        help="Table 3's models (default all; none: with --closed-loop, the closed loop only)",
    )
    parser.add_argument(
        "--closed-loop",
        action="store_true",
        help="also the hierarchy trained on the train tasks, in closed loop on the held-out "
        "tasks, beside each one's own hierarchy and the expert",
    )
    parser.add_argument("--seeds", nargs="+", type=int, default=None, help="training seeds")
    parser.add_argument(
        "--from-records",
        action="store_true",
        help="run nothing: the tables and summary of the units recorded so far, the rest "
        "named as still to do (where a long run stands)",
    )
    parser.add_argument("--workers", type=int, default=None, help="generation processes")
    parser.add_argument("--jobs", type=int, default=None, help="trainings side by side (2)")
    args = parser.parse_args(argv)
    profile = paper_tables.QUICK if args.quick else paper_tables.FULL
    if args.seeds is not None:
        profile = dataclasses.replace(profile, seeds=tuple(args.seeds))
    if args.jobs is not None:
        profile = dataclasses.replace(profile, jobs=args.jobs)
    out = args.out or (QUICK_OUT if args.quick else FULL_OUT)
    summary = run(profile, out, args.methods, args.data_dir or out / "data", args.workers,
                  closed=args.closed_loop, from_records=args.from_records)  # fmt: skip
    print(summary["markdown"])
    print(f"\n{summary['per_task_markdown']}")
    if summary["closed_loop"] is not None:
        loop = summary["closed_loop"]
        print(f"\n{loop['markdown']}\n\n{loop['perfect_goals_markdown']}")
    if summary["partial"]:
        print(f"\npartial: {summary['partial']}")
    print(f"\nwrote {out / 'table3.md'} and {out / 'summary.json'} in {summary['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
