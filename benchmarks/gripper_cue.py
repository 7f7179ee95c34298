"""When the gripper opens, read from the human video: the gripper cue on the test split.

For every ``gripper_cue`` checkpoint (and every inverse model, whose gripper commands are
read from the true goal frames ``s_{t+k}``, for comparison), the probability of "open" of
each step of every test demo (novel objects), and per demo and gripper:

* the **release step**: the first step where the thresholded command goes from closed to
  open, against the demo's own (the dataset's command changes once a placing demo);
* early / late / missed releases and the mean absolute timing error (dataset steps, of the
  releases that happen), and false releases in a demo that never lets go (pouring);
* the per-step accuracy of the thresholded commands.

A cue gets a second row: the schedule with at most its training demos' switches per gripper
fitted to its probabilities over each whole video
(:func:`~baxter_imitate.policies.gripper_cue.fit_schedule`, what the policy sends by
default). A cue trained with ``label="person"`` is timed against the person's release (the
robot's command at the moment the frame shows), one trained on ``"robot"`` against the
robot's commands.

It is the open-loop half of the question; ``benchmarks/closed_loop.py`` scores the policy.

    python benchmarks/gripper_cue.py --data data/place64.h5 --checkpoint runs/place_cue/best.pt
        --checkpoint runs/place_inv/best.pt   (one line)
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from baxter_imitate.policies.gripper_cue import GripperCue, fit_schedule, release_step
from baxter_imitate.policies.hierarchy import gripper_switches
from baxter_imitate.policies.inverse_model import InverseModel
from torch.utils.data import DataLoader

from baxter_imitate.data.loaders import InverseModelDataset
from baxter_imitate.doctor import versions
from baxter_imitate.learning.checkpoint import load_checkpoint


def _by_demo(dataset, predict) -> tuple[dict, dict]:
    """Per demo: the ``(T, 2)`` probabilities of "open" and the ``(T, 2)`` true commands."""
    probs: dict[int, list] = {}
    truth: dict[int, list] = {}
    for batch in DataLoader(dataset, batch_size=256):
        with torch.no_grad():
            p, target = predict(batch)
        for d, pi, ti in zip(batch["demo"].tolist(), p.numpy(), target.numpy(), strict=True):
            probs.setdefault(d, []).append(pi)
            truth.setdefault(d, []).append(ti)
    return {d: np.array(v) for d, v in probs.items()}, {d: np.array(v) for d, v in truth.items()}


def timing(probs: dict, truth: dict, threshold: float = 0.5, tolerance: int = 3) -> dict:
    """Release timing of thresholded probabilities against the true commands (see the doc).

    A release within ``tolerance`` steps of the true one is on time; one more than that
    before it is early, after it late; a true release with none predicted is missed; a
    predicted release where the demo has none is false.
    """
    errors, early, late, missed, false, on_time, releases = [], 0, 0, 0, 0, 0, 0
    correct = total = 0
    for d in sorted(probs):
        for g in range(probs[d].shape[1]):
            p, true = probs[d][:, g], truth[d][:, g]
            correct += int(((p > threshold) == (true > 0.5)).sum())
            total += len(p)
            want, got = release_step(true, 0.5), release_step(p, threshold)
            if want is None:
                false += got is not None
                continue
            releases += 1
            if got is None:
                missed += 1
                continue
            errors.append(got - want)
            on_time += abs(got - want) <= tolerance
            early += got - want < -tolerance
            late += got - want > tolerance
    err = np.array(errors, dtype=float)
    return {
        "releases": releases,
        "on_time": on_time,
        "early": early,
        "late": late,
        "missed": missed,
        "false_releases": false,
        "mean_abs_error_steps": float(np.abs(err).mean()) if len(err) else None,
        "median_error_steps": float(np.median(err)) if len(err) else None,
        "accuracy": correct / max(1, total),
    }


def checkpoint_rows(data: str, split: str, path: str, threshold: float = 0.5) -> list[dict]:
    """The timing rows of a ``gripper_cue`` (per step, and fitted) or ``inverse_model`` file."""
    ckpt = load_checkpoint(path)
    if ckpt.kind == GripperCue.kind:
        model = ckpt.build(GripperCue).eval()
        dataset = model.make_dataset(data, split)

        def predict(b):
            return model.predict(b["human"]), b["target"]

        source = "human frames " + ", ".join(f"t{o:+d}" for o in model.config.offsets)
    elif ckpt.kind == InverseModel.kind:
        model = ckpt.build(InverseModel).eval()
        k = model.config.k
        dataset = InverseModelDataset(data, split, k=k, crop=model.config.crop)

        def predict(b):  # its commands are a_{t+k}: compare them at t+k
            return model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"])[:, 14:], b[
                "target"
            ][:, 14:]

        source = f"true goal frames s_t+{k} (inverse model)"
    else:
        raise ValueError(
            f"{path} is a {ckpt.kind!r} checkpoint: this table takes gripper_cue or "
            "inverse_model checkpoints"
        )
    probs, truth = _by_demo(dataset, predict)
    rows = [{"checkpoint": str(path), "reads": source, **timing(probs, truth, threshold)}]
    if ckpt.kind == GripperCue.kind:  # what the policy sends by default (gripper_fit)
        switches = gripper_switches(model)
        fitted = {d: fit_schedule(p, switches) for d, p in probs.items()}
        reads = source + f", at most {switches} switch(es) fitted per video"
        rows.append({"checkpoint": str(path), "reads": reads, **timing(fitted, truth)})
    return rows


def table_markdown(rows: list[dict]) -> str:
    """The rows as a markdown table."""
    lines = [
        "| checkpoint | reads | releases | on time (±3) | early | late | missed | false | "
        "mean abs error (steps) | accuracy |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        err = "-" if r["mean_abs_error_steps"] is None else f"{r['mean_abs_error_steps']:.1f}"
        lines.append(
            f"| {r['checkpoint']} | {r['reads']} | {r['releases']} | {r['on_time']} | "
            f"{r['early']} | {r['late']} | {r['missed']} | {r['false_releases']} | {err} | "
            f"{r['accuracy']:.3f} |"
        )
    return "\n".join(lines)


def main() -> None:
    """Print the table (and write ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="a paired dataset file")
    parser.add_argument("--split", default="test")
    parser.add_argument("--checkpoint", action="append", required=True)
    parser.add_argument("--threshold", type=float, default=0.5)
    parser.add_argument("--json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = [
        r
        for c in args.checkpoint
        for r in checkpoint_rows(args.data, args.split, c, args.threshold)
    ]
    print(table_markdown(rows))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"versions": versions(), "data": args.data, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
