"""Table 1 of the paper on our test split: how close imagined goals are to the true ones.

For every goal-generator checkpoint given (its configuration names the loss: ``gan+l1``,
``l1`` or ``l2``; a ``cycle_gan`` checkpoint is Table 1's CycleGAN row, which translates
``h_{t+k}`` alone), imagine ``s_{t+k}`` from ``(h_t, s_t, h_{t+k})`` for every sample of the
test split (novel objects) and compare with the true ``s_{t+k}``: L1 (mean absolute error)
and L2 (root mean squared error) on the 0-255 scale, PSNR (dB) and SSIM, both from
scikit-image. The "copy s_t" row predicts that nothing changes: in this scene most pixels
do not move over k steps, so it is a strong floor, and a generator has to beat it to be
useful. The paper's real-robot figures (MIME, 128 px, units as printed) stand beside ours.

    python benchmarks/goal_generator.py --data data/pour.h5 --checkpoint runs/gg/best.pt

(``--checkpoint`` again for each further row, e.g. ``runs/cyclegan/best.pt``).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from baxter_imitate.policies.cycle_gan import CycleGAN
from baxter_imitate.policies.goal_generator import GoalGenerator
from skimage.metrics import peak_signal_noise_ratio, structural_similarity
from torch.utils.data import DataLoader

from baxter_imitate.data.loaders import GoalGeneratorDataset, to_images
from baxter_imitate.doctor import versions
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint

PAPER = {  # Table 1, pouring test: L2, L1, PSNR, SSIM (as printed)
    "l1": (60.24, 72.57, 2.92, 0.15),
    "l2": (76.44, 75.94, 3.02, 0.14),
    "cyclegan": (99.15, 118.67, 2.37, 0.11),
    "gan+l1": (39.98, 52.37, 3.95, 0.18),
}


def _psnr(true: np.ndarray, pred: np.ndarray) -> float:
    with np.errstate(divide="ignore"):  # an exact copy has infinite PSNR (left out of means)
        return peak_signal_noise_ratio(true, pred, data_range=255)


def image_metrics(pred: np.ndarray, true: np.ndarray) -> dict:
    """L1, L2 (RMSE), PSNR and SSIM of two ``(H, W, 3)`` uint8 images."""
    p, t = pred.astype(np.float64), true.astype(np.float64)
    return {
        "l1": float(np.abs(p - t).mean()),
        "l2": float(np.sqrt(((p - t) ** 2).mean())),
        "psnr": float(_psnr(true, pred)),
        "ssim": float(structural_similarity(true, pred, channel_axis=-1, data_range=255)),
    }


def score(data, split: str, predict, k: int, context: int, limit: int | None) -> dict:
    """Mean metrics of ``predict(batch) -> (N, 3, S, S)`` over a split's samples."""
    dataset = GoalGeneratorDataset(data, split, k=k, human_context=context, augment=False)
    rows, seen = [], 0
    for batch in DataLoader(dataset, batch_size=64):
        with torch.no_grad():
            imagined = predict(batch)
        for pred, true in zip(imagined, batch["target"], strict=True):
            rows.append(image_metrics(to_images(pred)[0], to_images(true)[0]))
            seen += 1
            if limit is not None and seen >= limit:
                break
        if limit is not None and seen >= limit:
            break
    out = {}
    for key in rows[0]:
        values = np.array([r[key] for r in rows])
        values = values[np.isfinite(values)]  # PSNR of an exact copy is infinite
        out[key] = float(values.mean()) if values.size else float("inf")
    out["samples"] = len(rows)
    return out


def checkpoint_row(data, split: str, path, limit: int | None = None) -> dict:
    """Table 1's row of one goal-generator checkpoint (its configuration names the loss)."""
    model = load_checkpoint(path, kind=GoalGenerator.kind).build(GoalGenerator)
    cfg = model.config
    row = score(data, split, lambda b: model.generate(b["input"]), cfg.k, cfg.human_context, limit)
    method = f"goal generator, {cfg.loss}" + (", residual" if cfg.residual else "")
    return {"method": method, "checkpoint": str(path), "paper": PAPER.get(cfg.loss), **row}


def table1_rows(data, checkpoints, split: str = "test", limit: int | None = None) -> list[dict]:
    """The "copy s_t" floor, then one row per goal-generator checkpoint.

    The floor is scored with the first checkpoint's ``k`` and human context (10 and 0
    without one), so it covers the same samples as the models.
    """
    k, context = 10, 0
    if checkpoints:
        cfg = load_checkpoint(checkpoints[0], kind=GoalGenerator.kind).config
        k, context = cfg["k"], cfg["human_context"]
    floor = score(data, split, lambda b: b["robot_t"], k, context, limit)
    rows = [{"method": "copy s_t (floor)", "paper": None, **floor}]
    return rows + [checkpoint_row(data, split, path, limit) for path in checkpoints]


def table1_markdown(rows: list[dict]) -> str:
    """Table 1 as Markdown, the paper's figures (MIME pouring test) in the last column."""
    columns = ["method", "L1 (0-255)", "L2 (RMSE, 0-255)", "PSNR dB", "SSIM", "samples"]
    lines = ["| " + " | ".join([*columns, "paper (L2, L1, PSNR, SSIM)"]) + " |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        paper = ", ".join(f"{v:g}" for v in r["paper"]) if r.get("paper") else "-"
        lines.append(f"| {r['method']} | {r['l1']:.2f} | {r['l2']:.2f} | {r['psnr']:.2f} | "
                     f"{r['ssim']:.3f} | {r['samples']} | {paper} |")  # fmt: skip
    return "\n".join(lines)


def load_generator(path):
    """The goal generator of a checkpoint: pix2pix's or the CycleGAN ablation's (its kind says).

    Raises:
        CheckpointError: a checkpoint of any other kind.

    """
    ckpt = load_checkpoint(path)
    for model_class in (GoalGenerator, CycleGAN):
        if ckpt.kind == model_class.kind:
            return ckpt.build(model_class)
    raise CheckpointError(
        f"{path} is a {ckpt.kind!r} checkpoint; Table 1 scores goal generators "
        f"({GoalGenerator.kind!r} or {CycleGAN.kind!r} checkpoints)"
    )


def method_row(model) -> tuple[str, str]:
    """The row's name and its key in :data:`PAPER` for a loaded goal generator."""
    if isinstance(model, CycleGAN):
        return "CycleGAN (unpaired)", "cyclegan"
    cfg = model.config
    return f"goal generator, {cfg.loss}" + (", residual" if cfg.residual else ""), cfg.loss


def table(data, checkpoints, split: str = "test", max_samples: int | None = None) -> dict:
    """Table 1: the "copy s_t" floor and one row per goal-generator checkpoint."""
    results = {"versions": versions(), "data": str(data), "split": split, "rows": []}
    models = [(path, load_generator(path)) for path in checkpoints]
    k, context = 10, 0
    if models:
        k, context = models[-1][1].config.k, models[-1][1].config.human_context
    floor = score(data, split, lambda b: b["robot_t"], k, context, max_samples)
    results["rows"].append({"method": "copy s_t (floor)", **floor})
    for path, model in models:
        cfg = model.config
        row = score(
            data,
            split,
            lambda b, m=model: m.generate(b["input"]),
            cfg.k,
            cfg.human_context,
            max_samples,
        )
        method, paper = method_row(model)
        results["rows"].append(
            {"method": method, "checkpoint": str(path), "paper": PAPER.get(paper), **row}
        )
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--checkpoint", action="append", default=[], help="repeatable")
    parser.add_argument("--split", default="test")
    parser.add_argument("--max-samples", type=int, default=None)
    parser.add_argument("--json")
    args = parser.parse_args()
    torch.set_num_threads(2)

    results = table(args.data, args.checkpoint, args.split, args.max_samples)
    columns = ["method", "L1 (0-255)", "L2 (RMSE, 0-255)", "PSNR dB", "SSIM", "samples"]
    print("| " + " | ".join([*columns, "paper (L2, L1, PSNR, SSIM)"]) + " |")
    print("|---|---|---|---|---|---|---|")
    for r in results["rows"]:
        paper = ", ".join(f"{v:g}" for v in r["paper"]) if r.get("paper") else "-"
        print(f"| {r['method']} | {r['l1']:.2f} | {r['l2']:.2f} | {r['psnr']:.2f} | "
              f"{r['ssim']:.3f} | {r['samples']} | {paper} |")  # fmt: skip
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
