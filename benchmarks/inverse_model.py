"""Table 2 of the paper on our test split: how well the inverse model reaches a goal image.

For every inverse-model checkpoint, predict the action label ``a_{t+k}`` from
``(s_t, s_{t+k})`` (and ``agent_pos_t`` for a model trained with ``use_state``) on every
sample of the test split (novel objects), and report the joint RMSE over the 14 arm
joints: per demo, then the mean and standard error over demos, in degrees and radians,
with the gripper commands' mean absolute error. Two floors from the same samples:
"predict the train split's mean joint vector" and "repeat the current joints" (which a
model given the current state must beat). The paper's figures (MIME, real Baxter, degrees
presumably; as printed) stand beside ours.

An ``end_to_end`` checkpoint (MIME's baseline, :mod:`baxter_imitate.policies.end_to_end`)
gets its row the same way from the human frames around ``h_t`` and ``s_t`` (its target is
``a_{t+1}``): trained on the pour file alone it is the paper's "single task" row, on pour and
place (``train end-to-end --data pour.h5 --data place.h5``) its "all" row. A ``daml``
checkpoint is adapted on each test demo's human video (its inner step, as the policy does in
``reset``), then predicts ``a_{t+k}`` from ``s_t`` and ``agent_pos_t``. Checkpoints say
what they are; the floors are computed for each target horizon ``k`` among them.

    python benchmarks/inverse_model.py --data data/pour.h5 --checkpoint runs/inv/best.pt
        --checkpoint runs/e2e/best.pt --checkpoint runs/e2e_all/best.pt   (one line)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from baxter_imitate.policies.daml import DAML, DAMLDataset
from baxter_imitate.policies.end_to_end import EndToEnd
from baxter_imitate.policies.inverse_model import InverseModel
from torch.utils.data import DataLoader

from baxter_imitate.data.loaders import EndToEndDataset, InverseModelDataset
from baxter_imitate.doctor import versions
from baxter_imitate.learning.checkpoint import load_checkpoint

PAPER = {"ours, single task": (8.1, 1.6), "end-to-end, single task": (8.9, 1.7),
         "DAML, single task": (11.84, 2.1), "ours, all tasks": (14.4, 2.2),
         "end-to-end, all tasks": (14.7, 2.3)}  # fmt: skip


def per_demo_rmse(dataset, predict) -> tuple[np.ndarray, float]:
    """Joint RMSE (rad) of every demo of a split, and the gripper commands' MAE."""
    sq: dict[int, list] = {}
    grip = []
    for batch in DataLoader(dataset, batch_size=256):
        with torch.no_grad():
            pred = predict(batch)
        err = (pred[:, :14] - batch["target"][:, :14]).numpy() ** 2
        grip.append(np.abs((pred[:, 14:] - batch["target"][:, 14:]).numpy()).ravel())
        for demo, e in zip(batch["demo"].tolist(), err, strict=True):
            sq.setdefault(demo, []).append(e)
    rmse = np.array([np.sqrt(np.mean(sq[d])) for d in sorted(sq)])
    return rmse, float(np.concatenate(grip).mean())


def row(name: str, rmse: np.ndarray, grip: float, extra=None) -> dict:
    """A table row: mean and standard error over demos, in degrees and radians, and each demo's."""
    stderr = rmse.std(ddof=1) / np.sqrt(len(rmse)) if len(rmse) > 1 else 0.0
    return {"method": name, "rmse_rad": float(rmse.mean()), "stderr_rad": float(stderr),
            "rmse_deg": float(np.rad2deg(rmse.mean())), "stderr_deg": float(np.rad2deg(stderr)),
            "gripper_mae": grip, "demos": len(rmse),
            "per_demo_rad": [float(x) for x in rmse], **(extra or {})}  # fmt: skip


def floor_rows(data, split: str = "test", k: int = 1) -> list[dict]:
    """The two floors on a split's samples: the train split's mean joints, the current joints."""
    test = InverseModelDataset(data, split, k=k, crop=1.0, augment=False)
    train = InverseModelDataset(data, "train", k=k, crop=1.0, augment=False)
    mean = np.mean([d.actions for d in (train._demo(i) for i in range(len(train.demo_names)))],
                   axis=(0, 1))  # fmt: skip
    mean_t = torch.from_numpy(mean.astype(np.float32))

    def repeat(b):
        return torch.cat([b["agent_pos_t"][:, :14], torch.zeros(len(b["target"]), 2)], 1)

    return [
        row("mean joint vector (floor)",
            *per_demo_rmse(test, lambda b: mean_t.expand(len(b["target"]), 16))),
        row("repeat the current joints (floor)", *per_demo_rmse(test, repeat)),
    ]  # fmt: skip


def checkpoint_row(data, split: str, path, paper=None) -> dict:
    """Table 2's row of an inverse-model or end-to-end checkpoint, ``paper`` figures beside it.

    An end-to-end row without ``paper`` gets the paper's end-to-end figures of its training
    data (single task or all).

    Raises:
        CheckpointError: for a checkpoint of another kind.

    """
    ckpt = load_checkpoint(path)
    if ckpt.kind == EndToEnd.kind:
        return _end_to_end_row(data, split, ckpt, paper)
    if ckpt.kind == DAML.kind:
        return _daml_row(data, split, ckpt, paper)
    model = load_checkpoint(path, kind=InverseModel.kind).build(InverseModel)
    cfg = model.config
    samples = InverseModelDataset(data, split, k=cfg.k, crop=cfg.crop, augment=False)
    rmse, grip = per_demo_rmse(
        samples, lambda b: model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"])
    )
    name = f"inverse model (k={cfg.k}, state={cfg.use_state}, delta={cfg.predict_delta}"
    trained_on = ckpt.dataset.get("path")
    if isinstance(trained_on, list):  # several files, e.g. with off-path (--action-noise) data
        name += ", data: " + " + ".join(Path(f).stem for f in trained_on)
    name += ")"
    return row(name, rmse, grip, {"checkpoint": str(path), "paper": paper})


def _end_to_end_row(data, split: str, ckpt, paper=None) -> dict:
    model = ckpt.build(EndToEnd)
    cfg = model.config
    samples = EndToEndDataset(  # its targets k steps ahead, as it was trained
        data, split, human_context=cfg.human_context, crop=cfg.crop, k=cfg.k, augment=False
    )
    rmse, grip = per_demo_rmse(
        samples, lambda b: model.predict(b["human"], b["robot_t"], b["agent_pos_t"])
    )
    task = str(ckpt.dataset.get("task"))
    trained = f"all: {task}" if "+" in task else f"single task: {task}"
    if paper is None:
        paper = PAPER["end-to-end, all tasks" if "+" in task else "end-to-end, single task"]
    name = f"end-to-end ({trained}, k={cfg.k}, state={cfg.use_state}, delta={cfg.predict_delta})"
    return row(name, rmse, grip, {"checkpoint": str(ckpt.path), "paper": paper})


def _daml_row(data, split: str, ckpt, paper=None) -> dict:
    """DAML's row: per demo, adapt on its human video, then predict every robot step."""
    model = ckpt.build(DAML)
    cfg = model.config
    n_steps = DAMLDataset(data, split, k=cfg.k).n_steps
    demos = DAMLDataset(
        data, split, cfg.human_frames, n_steps - cfg.k, cfg.k, augment=False
    )  # every step with a target, the human frames as the policy takes them
    rmse, grip = [], []
    for i in range(len(demos)):
        item = demos[i]
        params, _ = model.adapt(item["human"], create_graph=False)
        with torch.no_grad():
            raw, _ = model.run_policy(params, item["robot"], item["agent_pos"])
            pred = model.decode(raw, item["agent_pos"])
        target = item["target"]
        rmse.append(float(torch.sqrt(torch.mean((pred[:, :14] - target[:, :14]) ** 2))))
        grip.append((pred[:, 14:] - target[:, 14:]).abs().mean().item())
    name = f"DAML (k={cfg.k}, adapted on the demo's human video)"
    paper = PAPER["DAML, single task"] if paper is None else paper
    return row(name, np.array(rmse), float(np.mean(grip)),
               {"checkpoint": str(ckpt.path), "paper": paper})  # fmt: skip


def _horizon(path) -> int:
    """The target horizon ``k`` of a checkpoint's samples (every model's config holds one)."""
    return int(load_checkpoint(path).config.get("k", 1))


def horizon_floor_rows(data, split: str, checkpoints) -> list[dict]:
    """The floors for every target horizon ``k`` of the checkpoints (``k = 1`` without any).

    A floor is of the targets ``k`` steps ahead, so each horizon gets its own pair, named
    with its ``k`` when there are several.
    """
    horizons = sorted({_horizon(path) for path in checkpoints}) or [1]
    rows = []
    for k in horizons:
        floors = floor_rows(data, split, k)
        if len(horizons) > 1:
            for r in floors:
                r["method"] = r["method"].replace("(floor)", f"(floor, k={k})")
        rows += floors
    return rows


def table2_markdown(rows: list[dict]) -> str:
    """Table 2 as Markdown, a row's ``paper`` figures (mean, stderr) in the last column."""
    lines = ["| method | joint RMSE deg (stderr) | rad (stderr) | gripper MAE | demos | "
             "paper RMSE (stderr) |", "|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        deg = f"{r['rmse_deg']:.2f} ({r['stderr_deg']:.2f})"
        rad = f"{r['rmse_rad']:.4f} ({r['stderr_rad']:.4f})"
        paper = f"{r['paper'][0]:g} ({r['paper'][1]:g})" if r.get("paper") else "-"
        lines.append(f"| {r['method']} | {deg} | {rad} | {r['gripper_mae']:.3f} | "
                     f"{r['demos']} | {paper} |")  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--checkpoint", action="append", default=[], help="repeatable")
    parser.add_argument("--split", default="test")
    parser.add_argument("--json")
    args = parser.parse_args()
    torch.set_num_threads(2)

    rows = horizon_floor_rows(args.data, args.split, args.checkpoint)
    rows += [checkpoint_row(args.data, args.split, path) for path in args.checkpoint]
    print(table2_markdown(rows))
    paper = "; ".join(f"{k} {v[0]}, {v[1]}" for k, v in PAPER.items())
    print(f"\npaper (MIME pouring test, real Baxter; RMSE mean, stderr): {paper}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {"versions": versions(), "data": args.data, "rows": rows, "paper": PAPER},
                f,
                indent=1,
            )


if __name__ == "__main__":
    main()
