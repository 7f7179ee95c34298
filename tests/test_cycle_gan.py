"""The CycleGAN goal generator: networks, losses, pools, the unpaired dataset, training, Table 1.

Tiny networks (4-8 filters, 32 px) so the file runs in seconds on a busy CPU; the dataset
file comes from ``tests/synthetic.py`` (noise images, so a frame's source can be told from
its pixels exactly).
"""

from __future__ import annotations

import dataclasses
import json

import gymnasium as gym
import h5py
import numpy as np
import pytest
import torch
import torch.nn.functional as F  # noqa: N812
from baxter_imitate.policies import TRAINABLE, trainable
from baxter_imitate.policies.cycle_gan import (
    PRESETS,
    CycleGAN,
    CycleGANConfig,
    ImagePool,
    preset,
)
from baxter_imitate.policies.goal_generator import GoalGenerator, GoalGeneratorConfig
from baxter_imitate.policies.hierarchy import HierarchicalPolicy, load_goal_generator
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig
from benchmark_scripts import load_benchmark
from synthetic import write_synthetic

import baxter_imitate
from baxter_imitate.data.loaders import (
    GoalGeneratorDataset,
    UnpairedImageDataset,
    to_images,
    to_tensor,
)
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

SIZE = 32
N_DEMOS = {"train": 3, "val": 1, "test": 1}
gym.register_envs(baxter_imitate)


pytestmark = pytest.mark.usefixtures("torch_one_thread_seeded")


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("data"), N_DEMOS, SIZE)


def tiny(**overrides) -> CycleGANConfig:
    fields = dict(image_size=SIZE, base_filters=4, disc_filters=4, batch_size=4, epochs=1,
                  decay_epochs=0, num_workers=0, pool_size=4)  # fmt: skip
    return CycleGANConfig(**{**fields, **overrides})


def smooth(n: int, seed: int, size: int = SIZE) -> torch.Tensor:
    """Smooth random images (4x4 noise upsampled): what a tiny U-Net can fit quickly."""
    g = torch.Generator().manual_seed(seed)
    low = torch.rand(n, 3, 4, 4, generator=g) * 2 - 1
    return F.interpolate(low, size=size, mode="bilinear").contiguous()


def val_batch(n: int = 4) -> dict:
    """A GoalGeneratorDataset-shaped batch: ``input`` = cat(h_t, s_t, h_tk), ``target``."""
    h_t, s_t, h_tk, s_tk = smooth(n, 1), smooth(n, 2), smooth(n, 3), smooth(n, 4)
    return {"human_tk": h_tk, "target": s_tk, "input": torch.cat([h_t, s_t, h_tk], 1)}


# ---------------------------------------------------------------------------------- networks
def test_outputs_have_the_goal_generator_shape_and_range():
    model = CycleGAN(tiny())
    batch = val_batch(2)
    x = batch["input"] * 5  # far outside [-1, 1]: tanh still bounds it
    for out in (model.generate(x), model.translate(x[:, -3:])):
        assert out.shape == (2, 3, SIZE, SIZE)
        assert out.min() >= -1 and out.max() <= 1
    # only h_{t+k}, the last frame, is translated: h_t and s_t do not matter
    other = torch.cat([torch.zeros_like(x[:, :6]), x[:, 6:]], 1)
    assert torch.equal(model.generate(x), model.generate(other))
    assert torch.equal(model.generate(x[0]), model.generate(x)[0])
    assert model.training  # generate restores the mode
    with pytest.raises(ValueError, match=r"inputs must be \(N, 9, 32, 32\)"):
        model.generate(torch.zeros(2, 3, SIZE, SIZE))
    with pytest.raises(ValueError, match=r"translates \(N, 3, 32, 32\) human frames"):
        model.translate(torch.zeros(2, 3, 16, 16))


def test_two_generators_two_unconditional_discriminators():
    model = CycleGAN(tiny())
    assert model.gen_hs is not model.gen_sh
    assert model.disc_s.model[0].in_channels == 3 == model.disc_h.model[0].in_channels
    optimizers = model.configure_optimizers()
    assert set(optimizers) == {"generators", "discriminators"}
    generators = {id(p) for g in optimizers["generators"].param_groups for p in g["params"]}
    expected = {id(p) for m in (model.gen_hs, model.gen_sh) for p in m.parameters()}
    assert generators == expected
    discriminators = {id(p) for g in optimizers["discriminators"].param_groups for p in g["params"]}
    assert discriminators == {id(p) for m in (model.disc_s, model.disc_h) for p in m.parameters()}
    assert model.gan_loss.mode == "lsgan"


# -------------------------------------------------------------------------------- training
def test_losses_decrease_on_a_fixed_batch():
    # 16 px (a 2-layer PatchGAN) and 16 filters: the cycles close within a few dozen steps
    config = tiny(image_size=16, disc_layers=2, base_filters=16, disc_filters=8, lr=2e-3)
    model = CycleGAN(config)
    optimizers = model.configure_optimizers()
    batch = {"human": smooth(4, 5, 16), "robot": smooth(4, 6, 16)}
    history = [model.train_step(batch, optimizers) for _ in range(25)]
    expected = {"loss", "gan_s", "gan_h", "cycle_h", "cycle_s", "idt_s", "idt_h", "d_s", "d_h"}
    assert set(history[0]) == expected
    assert all(isinstance(v, float) and np.isfinite(v) for h in history for v in h.values())

    def mean(key, rows):
        return np.mean([h[key] for h in rows])

    for key in ("loss", "cycle_h", "cycle_s", "idt_s", "idt_h", "d_s", "d_h"):
        assert mean(key, history[-3:]) < 0.8 * mean(key, history[:3]), key
    assert all(p.requires_grad for p in model.parameters())  # discriminators unfrozen again
    without = CycleGAN(dataclasses.replace(config, lambda_identity=0.0))
    assert set(without.train_step(batch, without.configure_optimizers())) == expected - {
        "idt_s", "idt_h"}  # fmt: skip


def test_val_step_scores_the_translation_against_the_true_goal():
    model = CycleGAN(tiny())
    batch = val_batch()
    metrics = model.val_step(batch)
    assert set(metrics) == {"loss", "l1", "l2", "cycle_h", "cycle_s"} and model.training
    imagined = model.generate(batch["input"])
    assert metrics[CycleGAN.val_metric] == pytest.approx(
        float((imagined - batch["target"]).abs().mean()), rel=1e-5
    )
    assert metrics["l2"] == pytest.approx(float(F.mse_loss(imagined, batch["target"])), rel=1e-5)


def test_sample_images_grid():
    model = CycleGAN(tiny())
    batch = val_batch(6)
    grid = model.sample_images(batch)
    assert grid.shape == (4 * SIZE, 5 * SIZE, 3) and grid.dtype == np.uint8
    row = grid[SIZE : 2 * SIZE]
    np.testing.assert_array_equal(row[:, :SIZE], to_images(batch["human_tk"][1])[0])
    np.testing.assert_array_equal(
        row[:, SIZE : 2 * SIZE], to_images(model.generate(batch["input"][1]))[0]
    )
    np.testing.assert_array_equal(row[:, 2 * SIZE : 3 * SIZE], to_images(batch["target"][1])[0])


def test_image_pool_fills_then_swaps_and_is_checkpointed():
    pool = ImagePool(3, 4)
    first = torch.arange(2 * 3 * 16, dtype=torch.float32).reshape(2, 3, 4, 4)
    assert torch.equal(pool.query(first), first) and int(pool.count) == 2
    images = torch.rand(50, 3, 4, 4)
    out = pool.query(images)
    assert int(pool.count) == 3 and out.shape == images.shape
    swapped = [not torch.equal(o, i) for o, i in zip(out, images, strict=True)]
    assert 10 < sum(swapped) < 40  # about half are older images, the rest pass through
    stored = {tuple(x.flatten().tolist()) for x in torch.cat([first, images])}
    assert all(tuple(x.flatten().tolist()) in stored for x in out)
    assert set(pool.state_dict()) == {"images", "count"}
    assert torch.equal(ImagePool(0, 4).query(images), images)


def test_linear_lr_decay_is_the_goal_generators():
    model = CycleGAN(tiny(epochs=4, decay_epochs=2))
    optimizers = model.configure_optimizers()
    lrs = []
    for epoch in range(4):
        lrs.append(optimizers["generators"].param_groups[0]["lr"])
        assert optimizers["discriminators"].param_groups[0]["lr"] == lrs[-1]
        model.end_epoch(epoch, optimizers)
    assert lrs == pytest.approx([2e-4, 2e-4, 2e-4 * 2 / 3, 2e-4 / 3])


# ---------------------------------------------------------------------------------- config
def test_presets_and_bad_fields():
    assert set(PRESETS) == {"paper", "cpu"} and PRESETS["paper"] == CycleGANConfig()
    paper = PRESETS["paper"]
    assert (paper.image_size, paper.base_filters, paper.disc_filters, paper.batch_size) == (
        128, 64, 64, 1)  # fmt: skip
    assert (paper.lambda_cycle, paper.lambda_identity, paper.pool_size) == (10.0, 0.5, 50)
    assert (paper.epochs, paper.decay_epochs, paper.dropout) == (200, 100, 0.0)
    cpu = preset("cpu", epochs=1)
    assert cpu.epochs == 1 and cpu.image_size == 64
    with pytest.raises(ValueError, match="unknown CycleGAN preset 'gpu'.*'cpu', 'paper'"):
        preset("gpu")
    with pytest.raises(ValueError, match=r"unknown CycleGAN config fields \['ngf'\]"):
        preset("cpu", ngf=8)
    with pytest.raises(ValueError, match="power of two"):
        CycleGANConfig(image_size=48)
    with pytest.raises(ValueError, match="disc_layers=3 needs image_size >= 32"):
        CycleGANConfig(image_size=16)
    with pytest.raises(ValueError, match="lambda_cycle must be >= 0"):
        CycleGANConfig(lambda_cycle=-1.0)
    with pytest.raises(ValueError, match="pool_size must be a non-negative integer"):
        CycleGANConfig(pool_size=-1)
    with pytest.raises(TypeError, match="CycleGANConfig"):
        CycleGAN(GoalGeneratorConfig())


def test_registered_for_the_train_command():
    assert TRAINABLE["cycle-gan"] == "baxter_imitate.policies.cycle_gan:CycleGAN"
    model_class, make = trainable("cycle-gan")
    assert model_class is CycleGAN and make("cpu") == PRESETS["cpu"]


def test_config_round_trip():
    model = CycleGAN(tiny(lambda_identity=0.0, k=5))
    data = json.loads(json.dumps(model.config_dict()))
    again = CycleGAN.from_config_dict(data)
    assert again.config == model.config and again.kind == "cycle_gan"
    again.load_state_dict(model.state_dict())  # strict: same layers and pool buffers


# ------------------------------------------------------------------- the unpaired dataset
def _frames(path, split):
    with h5py.File(path, "r") as f:
        group = f["data"][split]
        names = sorted(group, key=lambda n: int(n.split("_")[1]))
        return [(group[n]["human/images"][()], group[n]["robot/images"][()]) for n in names]


def test_unpaired_items_come_from_different_demos(path):
    data = UnpairedImageDataset(path, "train", augment=False)
    assert len(data) == 3 * 200 and not data.augment
    assert UnpairedImageDataset(path, "train").augment
    frames = _frames(path, "train")
    partners = set()
    for i in range(0, len(data), 37):
        item = data[i]
        demo, t = int(item["demo"]), int(item["t"])
        robot_demo, robot_step = int(item["robot_demo"]), int(item["robot_step"])
        assert (demo, t) == divmod(i, 200)
        assert robot_demo != demo  # never the paired demo
        assert torch.equal(item["human"], to_tensor(frames[demo][0][t][None]))
        assert torch.equal(item["robot"], to_tensor(frames[robot_demo][1][robot_step][None]))
        partners.add((robot_demo, robot_step))
    assert len(partners) > 10  # robot frames from many places, not one fixed pairing


def test_unpaired_draws_are_seeded(path):
    data = UnpairedImageDataset(path, "train")

    def draws(seed):
        torch.manual_seed(seed)
        items = [data[i] for i in range(0, 600, 50)]
        return [(int(x["robot_demo"]), int(x["robot_step"])) for x in items], items

    a, items_a = draws(1)
    b, items_b = draws(1)
    assert a == b
    assert all(torch.equal(x["robot"], y["robot"]) for x, y in zip(items_a, items_b, strict=True))
    assert draws(2)[0] != a


def test_a_single_demo_split_pairs_other_steps(path):
    data = UnpairedImageDataset(path, "val", augment=False)
    assert len(data) == 200
    for i in range(0, 200, 7):
        item = data[i]
        assert int(item["robot_demo"]) == 0 and int(item["robot_step"]) != int(item["t"])


def test_partner_draws_cover_every_other_frame(path):
    data = UnpairedImageDataset(path, "train", augment=False)
    seen = {data.partner(1, 5) for _ in range(4000)}
    assert {d for d, _ in seen} == {0, 2} and all(0 <= s < 200 for _, s in seen)
    assert len(seen) > 300  # of the 400 frames of the two other demos


def test_make_dataset_unpaired_for_train_paired_for_validation(path):
    model = CycleGAN(tiny(k=5))
    train_data = model.make_dataset(path, "train")
    assert isinstance(train_data, UnpairedImageDataset) and train_data.augment
    val = model.make_dataset(path, "val")
    assert isinstance(val, GoalGeneratorDataset) and not val.augment and val.horizon == 5
    with pytest.raises(ValueError, match="32 px images.*configured for 64 px.*--image-size 32"):
        CycleGAN(tiny(image_size=64)).make_dataset(path, "train")


# ------------------------------------------------------------- trainer, checkpoints, Table 1
@pytest.fixture(scope="module")
def run(path, tmp_path_factory):
    """A two-epoch run of a few steps through the shared trainer."""
    out = tmp_path_factory.mktemp("run")
    torch.manual_seed(0)
    options = TrainOptions(data=path, out=out, threads=1, steps_per_epoch=3, val_batches=2,
                           progress=False, log=None)  # fmt: skip
    summary = train(CycleGAN, tiny(epochs=2, k=5), options)
    return out, summary


def test_trains_through_the_shared_trainer(run):
    out, summary = run
    assert summary["epochs"] == 2
    for name in ("run.json", "metrics.csv", "last.pt", "best.pt", "samples/epoch_002.png"):
        assert (out / name).exists(), name
    header = (out / "metrics.csv").read_text().splitlines()[0].split(",")
    assert {"train_cycle_h", "train_d_s", "val_l1", "val_cycle_s"} <= set(header)
    assert summary["best"] == min(row["val_l1"] for row in summary["history"])


def test_checkpoint_round_trip_and_refusals(run, path):
    out, _ = run
    ckpt = load_checkpoint(out / "last.pt", kind="cycle_gan", image_size=SIZE)
    model = ckpt.build(CycleGAN)
    assert not model.training and model.config == tiny(epochs=2, k=5)
    for key, value in model.state_dict().items():
        assert torch.equal(value, ckpt.model[key]), key
    assert int(model.pool_s.count) > 0  # the pools' images travel with the weights
    again = load_goal_generator(out / "last.pt")  # what the hierarchy loads
    x = val_batch(2)["input"]
    assert isinstance(again, CycleGAN) and torch.equal(again.generate(x), model.generate(x))
    with pytest.raises(CheckpointError, match="'cycle_gan' checkpoint where a 'goal_generator'"):
        load_checkpoint(out / "last.pt", kind=GoalGenerator.kind)
    with pytest.raises(CheckpointError, match="not a 'goal_generator' one"):
        ckpt.build(GoalGenerator)
    # the trainer refuses to resume a CycleGAN run as another model, and vice versa
    with pytest.raises(CheckpointError, match="'cycle_gan' run.*choose another --out"):
        train(GoalGenerator, GoalGeneratorConfig(image_size=SIZE, base_filters=4,
              disc_filters=4, loss="l1", epochs=3, decay_epochs=0, num_workers=0),
              TrainOptions(data=path, out=out, threads=1, progress=False, log=None))  # fmt: skip


def test_a_resumed_run_ends_where_an_uninterrupted_one_does(path, tmp_path, monkeypatch):
    # the image pools are state too: they travel in the checkpoint, so a resumed run
    # shows its discriminators the same older fakes
    config = tiny(epochs=2, pool_size=10)

    def run_to(out):
        options = TrainOptions(data=path, out=out, threads=1, steps_per_epoch=2,
                               val_batches=1, progress=False, log=None)  # fmt: skip
        train(CycleGAN, config, options)
        return load_checkpoint(out / "last.pt").model

    whole = run_to(tmp_path / "whole")
    calls, original = {"n": 0}, CycleGAN.train_step

    def dies_in_epoch_two(self, batch, optimizers):
        calls["n"] += 1
        if calls["n"] == 3:  # the first step of epoch 2
            raise KeyboardInterrupt
        return original(self, batch, optimizers)

    with monkeypatch.context() as patch:
        patch.setattr(CycleGAN, "train_step", dies_in_epoch_two)
        with pytest.raises(KeyboardInterrupt):
            run_to(tmp_path / "cut")
    resumed = run_to(tmp_path / "cut")
    assert int(whole["pool_s.count"]) == 10
    for key, value in whole.items():
        assert torch.equal(value, resumed[key]), key


def test_load_goal_generator_refuses_other_kinds(tmp_path):
    inverse = InverseModel(InverseModelConfig(image_size=SIZE, width=4, head=(16,), epochs=1))
    target = save_checkpoint(tmp_path / "inv.pt", inverse, {}, 1, 0.0, [], {})
    with pytest.raises(CheckpointError, match="'inverse_model' checkpoint where a goal generator"):
        load_goal_generator(target)
    # the oracle ablation has no goal generator checkpoint at all
    assert HierarchicalPolicy.from_checkpoints(None, target).goal_generator is None


def test_the_hierarchy_runs_with_a_cycle_gan_goal_generator(run):
    out, _ = run
    inverse = InverseModel(InverseModelConfig(image_size=SIZE, width=4, head=(16,), epochs=1))
    policy = HierarchicalPolicy(load_goal_generator(out / "best.pt"), inverse, task="place")
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    obs, info = env.reset(seed=3)
    policy.reset(info["human_demo"], obs)
    for _ in range(3):
        action = policy.act(obs)
        assert action.shape == (16,) and np.all(np.isfinite(action))
        obs, *_ = env.step(action)
    env.close()
    # the sub-goal is G(h_{t+k}) of the human frame k = 5 steps ahead (the run's k)
    human = policy.human[min(199, policy.human_index + 5)]
    expected = policy.goal_generator.translate(to_tensor(human[None])[None])[0]
    np.testing.assert_array_equal(policy.subgoal, to_images(expected)[0])
    # by name, a cycle_gan checkpoint takes the goal generator's place
    from baxter_imitate.evaluation.registry import make_policy

    save_checkpoint(out / "inv.pt", inverse, {}, 1, 0.0, [], {"task": "place"})
    by_name = make_policy("hierarchy", env, [out / "inv.pt", out / "best.pt"])
    assert by_name.goal_generator.kind == "cycle_gan"


def test_table1_scores_a_cycle_gan_checkpoint(run, path):
    out, _ = run
    bench = load_benchmark("goal_generator")
    rows = bench.table1_rows(path, [out / "best.pt"], split="test", limit=6)
    assert [r["method"] for r in rows] == ["copy s_t (floor)", "CycleGAN (unpaired)"]
    row = rows[1]
    assert row["paper"] == bench.PAPER["cyclegan"] and row["samples"] == 6
    # the same metric code as the pix2pix rows, on the same samples (k of the checkpoint)
    model = load_checkpoint(out / "best.pt").build(CycleGAN)
    data = GoalGeneratorDataset(path, "test", k=5, augment=False)
    metrics = [
        bench.image_metrics(to_images(model.generate(data[i]["input"]))[0],
                            to_images(data[i]["target"])[0])
        for i in range(6)
    ]  # fmt: skip
    for key in ("l1", "l2", "ssim"):
        assert row[key] == pytest.approx(np.mean([m[key] for m in metrics]), rel=1e-6), key
    assert "CycleGAN (unpaired)" in bench.table1_markdown(rows)


def test_a_config_dataclass_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        tiny().k = 3  # type: ignore[misc]
