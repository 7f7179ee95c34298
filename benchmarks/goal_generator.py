"""Table 1 of the paper on our test split: how close imagined goals are to the true ones.

For every goal-generator checkpoint given (its configuration names the loss: ``gan+l1``,
``l1`` or ``l2``; a ``cycle_gan`` checkpoint is Table 1's CycleGAN row, which translates
``h_{t+k}`` alone), imagine ``s_{t+k}`` from ``(h_t, s_t, h_{t+k})`` for every sample of the
test split (novel objects) and compare with the true ``s_{t+k}``: L1 (mean absolute error)
and L2 (root mean squared error) on the 0-255 scale, PSNR (dB) and SSIM, both from
scikit-image. The "copy s_t" row predicts that nothing changes: in this scene most pixels
do not move over k steps, so it is a strong floor, and a generator has to beat it to be
useful. The paper's real-robot figures (MIME, 128 px, units as printed) stand beside ours.

Pixel scores do not say whether a goal shows the motion the low level must make (a blurred
copy of ``s_t`` scores well and moves nothing). With ``--inverse-model CKPT`` every row
also gets the joint RMSE (degrees, mean over test demos, as Table 2) of that inverse
model's actions read from ``(s_t, imagined s_{t+k})`` against the labels ``a_{t+k}``, and
a "true s_{t+k} (perfect goals)" row: a goal generator is of use to the hierarchy only if
its row beats "copy s_t" there. It also gets the same RMSE over *chains* of goals
(``chain_rmse_deg``): for each test demo, every goal ``k, 2k, ..`` is imagined from the first
view on, each from the generator's own previous goal (the hierarchy's ``chain_goals``), or
from the first frames for a ``from_start`` generator, and read from the recorded current
frame and joints: what chained goals give the inverse model if the robot kept to the demo.
In that column "copy s_t" holds the first view and "true" is the demo's own frames.

    python benchmarks/goal_generator.py --data data/pour.h5 --checkpoint runs/gg/best.pt \
        --inverse-model runs/inv/best.pt

(``--checkpoint`` again for each further row, e.g. ``runs/cyclegan/best.pt``).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from baxter_imitate.policies.cycle_gan import CycleGAN
from baxter_imitate.policies.goal_generator import load_goal_reader
from baxter_imitate.policies.hierarchy import goal_generator_of, load_goal_generator
from skimage.metrics import peak_signal_noise_ratio, structural_similarity
from torch.utils.data import DataLoader

from baxter_imitate.data import dataset as ds
from baxter_imitate.data.loaders import GoalGeneratorDataset, to_images
from baxter_imitate.doctor import versions
from baxter_imitate.learning.checkpoint import load_checkpoint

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


def score(
    data,
    split: str,
    predict,
    k: int,
    context: int,
    limit: int | None,
    reader=None,
    from_start: bool = False,
    human_align: str = "index",
):
    """Mean metrics of ``predict(batch) -> (N, 3, S, S)`` over a split's samples.

    With ``reader`` (an inverse model of the same ``k``) also ``goal_rmse_deg``: the joint
    RMSE of its actions on ``(s_t, imagined goal)`` against ``a_{t+k}``, per demo, then
    the mean over demos. ``from_start``: batches carry a ``from_start`` generator's input;
    ``human_align``: the generator's pairing of human frames with robot steps.
    """
    dataset = GoalGeneratorDataset(
        data,
        split,
        k=k,
        human_context=context,
        augment=False,
        from_start=from_start,
        human_align=human_align,
    )
    rows, seen, squared = [], 0, {}
    for batch in DataLoader(dataset, batch_size=64):
        with torch.no_grad():
            imagined = predict(batch)
            if reader is not None:
                actions = reader.predict(batch["robot_t"], imagined, batch["agent_pos_t"])
                errors = ((actions[:, :14] - batch["action_tk"][:, :14]) ** 2).numpy()
        for i, (pred, true) in enumerate(zip(imagined, batch["target"], strict=True)):
            rows.append(image_metrics(to_images(pred)[0], to_images(true)[0]))
            if reader is not None:
                squared.setdefault(int(batch["demo"][i]), []).append(errors[i])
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
    if reader is not None:
        per_demo = [np.sqrt(np.mean(v)) for v in squared.values()]
        out["goal_rmse_deg"] = float(np.rad2deg(np.mean(per_demo)))
    return out


def chain_score(
    data, split: str, imagine, k: int, context: int, reader, human_align: str = "index"
) -> float:
    """The reader's joint RMSE (deg, mean over demos) over each demo's chain of goals.

    ``imagine(item, j, previous) -> (1, 3, S, S)`` is goal ``j + 1`` (human frame
    ``(j + 1) k``) of a :class:`GoalGeneratorDataset` item of the whole chain, given the goal
    before it (``previous``: the first view for ``j = 0``); the reader acts on it from the
    recorded frame and joints of step ``jk`` against the label ``a_{(j+1)k}``; the human
    frames beside those steps are paired by ``human_align`` (the generator's).
    """
    with ds.open_dataset(data) as f:
        links = (int(f.attrs["n_steps"]) - 1) // k
    dataset = GoalGeneratorDataset(
        data,
        split,
        k=k,
        human_context=context,
        augment=False,
        unroll=links,
        human_align=human_align,
    )
    per_demo = []
    for i in np.flatnonzero(dataset.index[:, 1] == 0):  # each demo's chain from its first view
        item = dataset[int(i)]
        goal, squared = item["chain_robot"][0:1], []
        with torch.no_grad():
            for j in range(links):
                goal = imagine(item, j, goal)
                actions = reader.predict(
                    item["chain_robot"][j : j + 1], goal, item["chain_agent_pos"][j : j + 1]
                )
                squared.append(((actions[0, :14] - item["chain_action"][j + 1, :14]) ** 2).numpy())
        per_demo.append(np.sqrt(np.mean(squared)))
    return float(np.rad2deg(np.mean(per_demo)))


def _model_chain(model):
    """:func:`chain_score`'s ``imagine`` for a generator: chained, or from the first frames."""
    from_start = getattr(model.config, "from_start", False)

    def imagine(item, j, previous):
        human = item["chain_human"]
        now, view = (
            (human[0:1], item["chain_robot"][0:1]) if from_start else (human[j : j + 1], previous)
        )
        return model.generate(torch.cat([now, view, human[j + 1 : j + 2]], 1))

    return imagine


def checkpoint_row(data, split: str, path, limit: int | None = None, reader=None) -> dict:
    """Table 1's row of one goal-generator checkpoint, pix2pix's or a CycleGAN's.

    A pix2pix row is named by its configuration's loss; a ``cycle_gan`` checkpoint is the
    paper's CycleGAN row, which imagines ``s_{t+k}`` from ``h_{t+k}`` alone.
    """
    ckpt = load_checkpoint(path)  # read once: the model and the data it was trained on
    model = goal_generator_of(ckpt)
    cfg = model.config
    human_align = getattr(cfg, "human_align", "index")  # a CycleGAN pairs nothing
    row = score(
        data,
        split,
        lambda b: model.generate(b["input"]),
        cfg.k,
        cfg.human_context,
        limit,
        reader,
        from_start=getattr(cfg, "from_start", False),
        human_align=human_align,
    )
    if reader is not None:
        row["chain_rmse_deg"] = chain_score(
            data, split, _model_chain(model), cfg.k, cfg.human_context, reader, human_align
        )
    if isinstance(model, CycleGAN):
        method, paper = "CycleGAN (unpaired)", PAPER["cyclegan"]
    else:
        method = f"goal generator, {cfg.loss}" + (", residual" if cfg.residual else "")
        if cfg.inverse_weight:
            method += f", + {cfg.inverse_weight:g} x inverse-model loss"
            if cfg.reader_crop == "random":
                method += " at random crops"
        if cfg.unroll > 1:
            method += f", unrolled over {cfg.unroll} goals"
        if cfg.from_start:
            method += ", goals from the first view"
        if cfg.human_align == "phase":
            method += ", human frames paired by phase"
        # the paper's figures stand beside its own losses only, not beside our departures
        paper = None if cfg.residual or cfg.inverse_weight else PAPER.get(cfg.loss)
    trained_on = set(str(ckpt.dataset.get("task", "")).split("+")) - {""}
    with ds.open_dataset(data) as f:
        if trained_on and trained_on != {str(f.attrs["task"])}:  # e.g. pour's, on placing
            method += f" (trained on {' + '.join(sorted(trained_on))})"
    return {"method": method, "checkpoint": str(path), "paper": paper, **row}


def table1_rows(
    data, checkpoints, split: str = "test", limit: int | None = None, inverse_model=None
) -> list[dict]:
    """The "copy s_t" floor, then one row per goal-generator checkpoint (either kind).

    The floor is scored with the first checkpoint's ``k`` and human context (10 and 0
    without one; a CycleGAN has none), so it covers the same samples as the models. With
    ``inverse_model`` (a checkpoint path) every row gets ``goal_rmse_deg`` and a "true
    s_{t+k}" row comes first (see the module docstring).
    """
    k, context = 10, 0
    if checkpoints:
        cfg = load_goal_generator(checkpoints[0]).config
        k, context = cfg.k, cfg.human_context
    if inverse_model is None:
        reader = None
    else:
        with ds.open_dataset(data) as f:
            reader = load_goal_reader(inverse_model, k, int(f.attrs["image_size"]))
    rows = []
    if reader is not None:
        true = score(data, split, lambda b: b["target"], k, context, limit, reader)
        true["chain_rmse_deg"] = chain_score(
            data, split, lambda item, j, _: item["chain_robot"][j + 1 : j + 2], k, context, reader
        )
        rows.append({"method": "true s_t+k (perfect goals)", "paper": None, **true})
    floor = score(data, split, lambda b: b["robot_t"], k, context, limit, reader)
    if reader is not None:  # chained copies: the first view throughout
        floor["chain_rmse_deg"] = chain_score(
            data, split, lambda item, j, previous: previous, k, context, reader
        )
    rows.append({"method": "copy s_t (floor)", "paper": None, **floor})
    return rows + [checkpoint_row(data, split, path, limit, reader) for path in checkpoints]


def table1_markdown(rows: list[dict]) -> str:
    """Table 1 as Markdown, the paper's figures (MIME pouring test) in the last column."""
    columns = ["method", "L1 (0-255)", "L2 (RMSE, 0-255)", "PSNR dB", "SSIM", "samples"]
    read = any("goal_rmse_deg" in r for r in rows)
    if read:
        columns.append("inverse model's joint RMSE deg with these goals")
        columns.append("the same, goals chained from the first view")
    columns.append("paper (L2, L1, PSNR, SSIM)")
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        paper = ", ".join(f"{v:g}" for v in r["paper"]) if r.get("paper") else "-"
        goal = f" {r['goal_rmse_deg']:.2f} | {r['chain_rmse_deg']:.2f} |" if read else ""
        lines.append(f"| {r['method']} | {r['l1']:.2f} | {r['l2']:.2f} | {r['psnr']:.2f} | "
                     f"{r['ssim']:.3f} | {r['samples']} |{goal} {paper} |")  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--checkpoint", action="append", default=[], help="repeatable")
    parser.add_argument("--split", default="test")
    parser.add_argument("--max-samples", type=int, default=None)
    parser.add_argument(
        "--inverse-model",
        help="an inverse-model checkpoint: score how well it acts on each row's goals",
    )
    parser.add_argument("--json")
    args = parser.parse_args()
    torch.set_num_threads(2)

    rows = table1_rows(args.data, args.checkpoint, args.split, args.max_samples, args.inverse_model)
    print(table1_markdown(rows))
    if args.json:
        results = {"versions": versions(), "data": args.data, "split": args.split, "rows": rows}
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
