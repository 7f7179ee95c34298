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

    python benchmarks/task_transfer.py                        # hours: see docs/results.md
    python benchmarks/task_transfer.py --seeds 0 --methods inverse-model
    python benchmarks/task_transfer.py --quick                # minutes: a check it runs

``--quick`` runs the same steps at toy size (4 demos a file at 32 px, one epoch of two steps
at tiny widths, two seeds) into ``results/transfer-quick``: a check, not numbers to compare.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # the speed floor's bare loop, as paper_tables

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


def transfer_unit(recipe, seed: int, files: dict, out: Path, profile, tests: dict) -> dict:
    """One (method, seed): train it, score it and its floor on every task, record it.

    Runs in a worker when units run side by side; the record
    (``<out>/units/<recipe>-seed<k>.json``, :func:`paper_tables.save_unit`) lets a later
    session restore the unit without its checkpoint or any data.
    """
    trained = paper_tables.train_recipe(recipe, seed, files, out, profile)
    best = trained["stages"][recipe.stages[-1].name]["best"]
    k = inverse_model._horizon(best)
    record = {"training": trained, "scores": score(best, tests), "horizon": k,
              "floors": floor_scores(tests, k),
              "versions": paper_tables.main_versions()}  # fmt: skip
    paper_tables.save_unit(out, f"{recipe.name}-seed{seed}", dataclasses.asdict(recipe),
                           profile, record)  # fmt: skip
    return record


def run(profile, out: Path, methods, data_dir: Path, workers: int | None = None, log=print):
    """Data, training, scores and tables of task transfer; the summary (see the module doc).

    Each (method, seed) is a unit recorded when done and restored by a later run, as in
    ``paper_tables.py``; data is made only for units not yet recorded.
    """
    started = time.perf_counter()
    workers = profile.workers if workers is None else workers
    train, held_out = split_tasks("train"), split_tasks("held_out")
    out.mkdir(parents=True, exist_ok=True)
    paper_tables._check_profile(out, profile)
    speed_floor = paper_tables.record_speed_floor(out, log)
    recipes = [rc.TRANSFER_RECIPES[m] for m in methods]
    units = [(r, s) for s in profile.seeds for r in recipes]
    records = {
        (r.name, s): paper_tables.load_unit(out, f"{r.name}-seed{s}", dataclasses.asdict(r),
                                            profile, log, ("training", "scores", "floors"))
        for r, s in units
    }  # fmt: skip
    fresh = [(r, s) for r, s in units if records[(r.name, s)] is None]

    tick = time.perf_counter()
    files = {}
    for task in TASKS if fresh else ():  # every task's clean file: train and held out
        f = rc.task_file(task)
        path = paper_tables.data_path(data_dir, f, profile)
        files[f.name] = paper_tables.ensure_data(f, path, profile, workers, log)
    tests = {t: files[rc.task_file(t).name]["path"] for t in (*train, *held_out)} if fresh else {}
    wall = {"data": time.perf_counter() - tick}

    tick = time.perf_counter()

    def done(index: int, record: dict) -> None:
        recipe, seed = fresh[index]
        records[(recipe.name, seed)] = record
        log(f"finished {recipe.name} seed {seed}")

    calls = [(transfer_unit, r, s, files, out, profile, tests) for r, s in fresh]
    paper_tables.side_by_side(calls, profile.jobs, done)
    wall["units"] = time.perf_counter() - tick
    scores: dict = {}
    floors: dict = {}
    for r, seed in units:
        record = records[(r.name, seed)]
        scores.setdefault(r.method, {})[seed] = record["scores"]
        floors.setdefault(record["horizon"], record["floors"])
    rows = table3_rows(scores, floors, train, held_out)

    markdown = table3_markdown(rows)
    per_task = per_task_markdown(rows, train, held_out)
    (out / "table3.md").write_text(
        f"# Table 3: task transfer ({profile.name} run)\n\nTrained on {', '.join(train)}; "
        f"held out: {', '.join(held_out)}. Joint RMSE per demo, degrees.\n\n{markdown}\n\n"
        f"## Per task\n\n{per_task}\n"
    )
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
        "restored_units": [f"{r.name}-seed{s}" for r, s in units if (r, s) not in fresh],
        "scores": scores,
        "rows": rows,
        "markdown": markdown,
        "per_task_markdown": per_task,
        "stage_wall_s": wall,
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
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--seeds", nargs="+", type=int, default=None, help="training seeds")
    parser.add_argument("--workers", type=int, default=None, help="generation processes")
    parser.add_argument("--jobs", type=int, default=None, help="trainings side by side (2)")
    args = parser.parse_args(argv)
    profile = paper_tables.QUICK if args.quick else paper_tables.FULL
    if args.seeds is not None:
        profile = dataclasses.replace(profile, seeds=tuple(args.seeds))
    if args.jobs is not None:
        profile = dataclasses.replace(profile, jobs=args.jobs)
    out = args.out or (QUICK_OUT if args.quick else FULL_OUT)
    summary = run(profile, out, args.methods, args.data_dir or out / "data", args.workers)
    print(summary["markdown"])
    print(f"\n{summary['per_task_markdown']}")
    print(f"\nwrote {out / 'table3.md'} and {out / 'summary.json'} in {summary['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
