"""The goal generator: U-Net and PatchGAN shapes, the three losses, config, presets, dataset.

Tiny networks (a few filters, 16-64 px) so the whole file runs in seconds on a busy CPU.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
import torch.nn.functional as F  # noqa: N812
from baxter_imitate.policies.goal_generator import (
    PRESETS,
    GoalGenerator,
    GoalGeneratorConfig,
    PatchDiscriminator,
    UnetGenerator,
    UnetSkipBlock,
    preset,
)
from benchmark_scripts import load_benchmark
from synthetic import write_synthetic
from torch import nn
from torch.utils.data import DataLoader

from baxter_imitate.data.loaders import to_array, to_images
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint

torch.set_num_threads(1)


def tiny(**overrides) -> GoalGeneratorConfig:
    fields = dict(image_size=32, base_filters=4, disc_filters=4, batch_size=4, epochs=2,
                  decay_epochs=0, num_workers=0)  # fmt: skip
    return GoalGeneratorConfig(**{**fields, **overrides})


def fake_batch(config: GoalGeneratorConfig, n: int = 4, seed: int = 0) -> dict:
    """Smooth random images (4x4 noise upsampled): a target a tiny U-Net can fit quickly."""
    g = torch.Generator().manual_seed(seed)
    low = torch.rand(n, config.in_channels + 3, 4, 4, generator=g) * 2 - 1
    x = F.interpolate(low, size=config.image_size, mode="bilinear")
    return {"input": x[:, :-3].contiguous(), "target": x[:, -3:].contiguous()}


# ---------------------------------------------------------------------------------- networks
@pytest.mark.parametrize("context", [0, 2])
@pytest.mark.parametrize("size", [16, 32, 64])
def test_generator_output_shape_and_range(size, context):
    torch.manual_seed(0)
    config = tiny(image_size=size, human_context=context, loss="l1")
    assert config.in_channels == (9 if context == 0 else 33)
    model = GoalGenerator(config)
    x = fake_batch(config, n=2)["input"] * 5  # far outside [-1, 1]: tanh still bounds it
    for out in (model(x), model.generate(x)):
        assert out.shape == (2, 3, size, size)
        assert out.min() >= -1 and out.max() <= 1
    assert model.generate(x[0]).shape == (3, size, size)
    with pytest.raises(ValueError, match="inputs must be"):
        model.generate(torch.zeros(2, config.in_channels + 3, size, size))


def _count(module: nn.Module, kind: type, **attrs) -> int:
    return sum(
        isinstance(m, kind) and all(getattr(m, k) == v for k, v in attrs.items())
        for m in module.modules()
    )


@pytest.mark.parametrize(("size", "depth", "dropouts"), [(128, 7, 2), (64, 6, 1), (32, 5, 0)])
def test_unet_follows_pix2pix(size, depth, dropouts):
    net = UnetGenerator(9, 3, size, ngf=1, dropout=0.5)
    assert _count(net, nn.Conv2d, stride=(2, 2), kernel_size=(4, 4)) == depth
    assert _count(net, nn.ConvTranspose2d, stride=(2, 2)) == depth
    assert _count(net, nn.Dropout) == dropouts
    assert _count(net, nn.Tanh) == 1
    convs = [m for m in net.modules() if isinstance(m, nn.Conv2d)]
    assert [c.out_channels for c in convs] == [min(2**i, 8) for i in range(depth)]
    innermost = [m for m in net.modules() if isinstance(m, UnetSkipBlock)][-1]
    seen = {}

    def hook(module, inputs, output):
        seen["shape"] = output.shape

    innermost.model[1].register_forward_hook(hook)
    net(torch.zeros(1, 9, size, size))
    assert seen["shape"] == (1, 8, 1, 1)  # the 1x1 bottleneck
    assert _count(innermost, nn.BatchNorm2d) == 1  # up path only
    outer = net.model
    assert _count(outer, nn.BatchNorm2d) == _count(outer, nn.Conv2d) * 2 - 3  # none outermost


def test_paper_sized_networks_have_pix2pix_parameter_counts():
    model = GoalGenerator(PRESETS["paper"])
    count = sum(p.numel() for p in model.generator.parameters())
    assert count == 41_828_995 + 6 * 64 * 4 * 4  # pix2pix unet_128 (3 in) + 6 input channels
    assert model.discriminator.model[0].in_channels == 12


@pytest.mark.parametrize(("size", "layers", "side"), [(128, 3, 14), (64, 3, 6), (32, 2, 6)])
def test_discriminator_patch_map(size, layers, side):
    disc = PatchDiscriminator(12, 2, layers)
    out = disc(torch.zeros(3, 12, size, size))
    assert out.shape == (3, 1, side, side)
    assert PatchDiscriminator.patch_side(size, layers) == side
    assert _count(disc, nn.BatchNorm2d) == layers  # none after the first conv


def test_weights_are_initialised_as_pix2pix():
    torch.manual_seed(0)
    model = GoalGenerator(tiny(base_filters=16, disc_filters=16))
    conv = [m for m in model.modules() if isinstance(m, nn.Conv2d | nn.ConvTranspose2d)]
    weights = torch.cat([m.weight.detach().flatten() for m in conv])
    assert abs(float(weights.mean())) < 2e-3 and abs(float(weights.std()) - 0.02) < 2e-3
    bn = torch.cat([m.weight.detach() for m in model.modules() if isinstance(m, nn.BatchNorm2d)])
    assert abs(float(bn.mean()) - 1) < 5e-3 and float(bn.std()) < 0.03


# -------------------------------------------------------------------------------- training
@pytest.mark.parametrize("loss", ["gan+l1", "l1", "l2"])
def test_each_loss_trains_on_a_fixed_batch(loss):
    torch.manual_seed(0)
    config = tiny(loss=loss, base_filters=8, disc_filters=8, lr=1e-3)
    model = GoalGenerator(config)
    optimizers = model.configure_optimizers()
    gan = loss == "gan+l1"
    assert set(optimizers) == ({"generator", "discriminator"} if gan else {"generator"})
    assert (model.discriminator is not None) == gan
    batch = fake_batch(config)
    history = [model.train_step(batch, optimizers) for _ in range(30)]
    expected = {"loss", "l1"} | ({"gan_g", "d_loss"} if gan else set())
    expected |= {"l2"} if loss == "l2" else set()
    assert set(history[0]) == expected
    assert all(isinstance(v, float) and np.isfinite(v) for h in history for v in h.values())
    first = np.mean([h["loss"] for h in history[:3]])
    last = np.mean([h["loss"] for h in history[-3:]])
    assert last < 0.7 * first, (first, last)
    assert history[-1]["l1"] < history[0]["l1"]
    if gan:
        assert all(p.requires_grad for p in model.discriminator.parameters())
    metrics = model.val_step(batch)
    assert set(metrics) == {"loss", "l1", "l2"} and model.training  # mode restored
    assert metrics[GoalGenerator.val_metric] == pytest.approx(
        float((model.generate(batch["input"]) - batch["target"]).abs().mean()), rel=1e-5
    )


def test_generate_is_deterministic_despite_dropout():
    torch.manual_seed(0)
    model = GoalGenerator(tiny(image_size=64, loss="l1"))  # 64 px: one dropout block
    x = fake_batch(model.config, n=2)["input"]
    assert torch.equal(model.generate(x), model.generate(x))
    assert model.training


def test_linear_lr_decay_over_the_last_epochs():
    model = GoalGenerator(tiny(epochs=5, decay_epochs=3))
    optimizers = model.configure_optimizers()
    lrs = []
    for epoch in range(5):
        lrs.append(optimizers["discriminator"].param_groups[0]["lr"])
        assert optimizers["generator"].param_groups[0]["lr"] == lrs[-1]
        model.end_epoch(epoch, optimizers)
    assert lrs == pytest.approx([2e-4 * f for f in (1, 1, 3 / 4, 2 / 4, 1 / 4)])
    constant = GoalGenerator(tiny(epochs=3, decay_epochs=0))
    optimizers = constant.configure_optimizers()
    for epoch in range(3):
        constant.end_epoch(epoch, optimizers)
        assert optimizers["generator"].param_groups[0]["lr"] == 2e-4


@pytest.mark.parametrize("context", [0, 2])
def test_sample_images_grid(context):
    torch.manual_seed(0)
    model = GoalGenerator(tiny(image_size=16, human_context=context, loss="l1"))
    s = 16
    batch = fake_batch(model.config, n=6)
    grid = model.sample_images(batch)
    assert grid.shape == (4 * s, 5 * s, 3) and grid.dtype == np.uint8
    n = 3 * (2 * context + 1)
    x = batch["input"]
    panels = [x[1, 3 * context : 3 * context + 3], x[1, n : n + 3], model.generate(x[1]),
              batch["target"][1], x[1, n + 3 + 3 * context : n + 6 + 3 * context]]  # fmt: skip
    for j, panel in enumerate(panels):
        np.testing.assert_array_equal(grid[s : 2 * s, j * s : (j + 1) * s], to_images(panel)[0])
    assert model.sample_images({k: v[:2] for k, v in batch.items()}).shape == (2 * s, 5 * s, 3)


# ---------------------------------------------------------------------------------- config
@pytest.mark.parametrize("size", [8, 48, 100, 0])
def test_non_power_of_two_image_size_is_refused(size):
    with pytest.raises(ValueError, match="power of two >= 16.*log2"):
        GoalGeneratorConfig(image_size=size)


def test_bad_fields_are_refused():
    with pytest.raises(ValueError, match="loss must be one of gan\\+l1, l1, l2.*'foo'"):
        GoalGeneratorConfig(loss="foo")
    with pytest.raises(ValueError, match="disc_layers=3 needs image_size >= 32"):
        GoalGeneratorConfig(image_size=16)
    GoalGeneratorConfig(image_size=16, loss="l1")  # no discriminator, no constraint
    with pytest.raises(ValueError, match="decay_epochs"):
        GoalGeneratorConfig(epochs=2, decay_epochs=3)
    with pytest.raises(ValueError, match="dropout"):
        GoalGeneratorConfig(dropout=1.0)
    with pytest.raises(ValueError, match="batch_size"):
        GoalGeneratorConfig(batch_size=0)
    with pytest.raises(ValueError, match="unroll must be a positive integer, got 0"):
        GoalGeneratorConfig(unroll=0)
    with pytest.raises(TypeError, match="GoalGeneratorConfig"):
        GoalGenerator({"image_size": 32})


def test_presets():
    assert set(PRESETS) == {"paper", "cpu"}
    assert PRESETS["paper"] == GoalGeneratorConfig()
    paper = PRESETS["paper"]
    assert (paper.image_size, paper.base_filters, paper.disc_filters, paper.batch_size) == (
        128, 64, 64, 1)  # fmt: skip
    assert (paper.epochs, paper.decay_epochs, paper.lambda_l1, paper.lr) == (200, 100, 100, 2e-4)
    cpu = preset("cpu", epochs=1)
    assert cpu.epochs == 1 and cpu.image_size == 64 == PRESETS["cpu"].image_size
    assert cpu == GoalGeneratorConfig(**{**PRESETS["cpu"].__dict__, "epochs": 1})
    with pytest.raises(ValueError, match="unknown goal generator preset 'gpu'.*'cpu', 'paper'"):
        preset("gpu")
    with pytest.raises(ValueError, match="unknown goal generator config fields \\['ngf'\\]"):
        preset("cpu", ngf=8)
    with pytest.raises(ValueError, match="power of two"):
        preset("cpu", image_size=60)


def test_config_round_trip():
    model = GoalGenerator(tiny(human_context=2, loss="l2", lambda_l1=10.0))
    data = json.loads(json.dumps(model.config_dict()))
    again = GoalGenerator.from_config_dict(data)
    assert again.config == model.config and again.kind == "goal_generator"
    again.load_state_dict(model.state_dict())  # strict: same layers
    with pytest.raises(ValueError, match="unknown fields"):
        GoalGenerator.from_config_dict({**data, "ngf": 4})


# ------------------------------------------------------------------- a tiny dataset file
SIZE = 32
N_DEMOS = {"train": 1, "val": 1, "test": 1}


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("data"), N_DEMOS, SIZE)


@pytest.mark.parametrize("context", [0, 2])
def test_make_dataset_feeds_the_model(path, context):
    torch.manual_seed(0)
    model = GoalGenerator(tiny(image_size=SIZE, human_context=context, k=5))
    data = model.make_dataset(path, "train")
    assert len(data) == 200 - 5 and data.augment
    assert data.in_channels == model.config.in_channels
    assert not model.make_dataset(path, "val").augment
    batch = next(iter(DataLoader(data, batch_size=4, shuffle=True)))
    assert batch["input"].shape == (4, model.config.in_channels, SIZE, SIZE)
    metrics = model.train_step(batch, model.configure_optimizers())
    assert np.isfinite(metrics["loss"])
    assert model.sample_images(batch).shape == (4 * SIZE, 5 * SIZE, 3)


def test_make_dataset_refuses_another_image_size(path):
    model = GoalGenerator(tiny(image_size=64, loss="l1"))
    with pytest.raises(ValueError, match="32x32 images.*64x64.*--image-size 32.*regenerate"):
        model.make_dataset(path, "train")


def test_a_residual_generator_starts_near_copying_the_current_view():
    torch.manual_seed(0)
    model = GoalGenerator(tiny(image_size=32, residual=True, loss="l1"))
    x = torch.rand(2, model.config.in_channels, 32, 32) * 2 - 1
    for p in model.generator.parameters():
        torch.nn.init.zeros_(p)  # a U-Net whose change is 0: the output is s_t exactly
    robot_t = x[:, 3:6]
    assert torch.equal(model.generate(x), robot_t)
    plain = GoalGenerator(tiny(image_size=32, loss="l1"))
    for p in plain.generator.parameters():
        torch.nn.init.zeros_(p)
    assert not torch.equal(plain.generate(x), robot_t)


# ------------------------------------------------------------ chains of goals (unroll)
def test_an_unrolled_sample_carries_the_chain_of_recorded_steps(path):
    from baxter_imitate.data.loaders import GoalGeneratorDataset

    one = GoalGeneratorDataset(path, "val", k=5, human_context=1, augment=False)
    chain = GoalGeneratorDataset(path, "val", k=5, human_context=1, augment=False, unroll=3)
    assert len(chain) == 200 - 15 and len(one) == 200 - 5
    assert "chain_robot" not in one[0]
    t = 40
    item = chain[t]
    assert item["chain_human"].shape == (4, 9, SIZE, SIZE)
    assert item["chain_robot"].shape == (4, 3, SIZE, SIZE)
    assert item["chain_agent_pos"].shape == item["chain_action"].shape == (4, 16)
    for key in ("input", "target", "robot_t", "agent_pos_t", "action_tk"):
        assert torch.equal(item[key], one[t][key])  # step 0 is the one-goal sample
    for j in range(4):
        step = one[t + 5 * j]
        assert torch.equal(item["chain_human"][j], step["human_t"])
        assert torch.equal(item["chain_robot"][j], step["robot_t"])
        assert torch.equal(item["chain_agent_pos"][j], step["agent_pos_t"])
    assert torch.equal(item["chain_action"][3], one[t + 10]["action_tk"])
    with pytest.raises(ValueError, match="unroll must be at least 1"):
        GoalGeneratorDataset(path, "val", k=5, unroll=0)


@pytest.mark.parametrize("loss", ["l1", "gan+l1"])
def test_an_unrolled_generator_imagines_each_goal_from_its_last(path, loss):
    torch.manual_seed(0)
    model = GoalGenerator(tiny(image_size=SIZE, k=5, loss=loss, unroll=2, residual=True))
    data = model.make_dataset(path, "train")
    assert len(data) == 200 - 10
    batch = next(iter(DataLoader(data, batch_size=4)))
    with torch.no_grad():
        first, second = model._chain(batch)
    assert torch.equal(second["input"][:, 3:6], first["fake"])  # s of link 2 = goal 1
    assert torch.equal(second["input"][:, :3], batch["human_tk"])
    assert torch.equal(second["target"], batch["chain_robot"][:, 2])
    val = model.val_step(batch)
    if loss == "l1":  # the objective is the chain's mean; l1 is the first goal's
        assert val["loss"] == pytest.approx((val["l1"] + val["chain_l1"]) / 2, rel=1e-5)
    optimizers = model.configure_optimizers()
    start = model.train_step(batch, optimizers)
    assert {"loss", "l1", "chain_l1"} <= set(start) and np.isfinite(start["loss"])
    for _ in range(20):
        end = model.train_step(batch, optimizers)
    assert end["chain_l1"] < start["chain_l1"]


def test_a_from_start_sample_imagines_from_the_first_frames(path):
    from baxter_imitate.data.loaders import GoalGeneratorDataset

    now = GoalGeneratorDataset(path, "val", k=5, human_context=1, augment=False)
    start = GoalGeneratorDataset(path, "val", k=5, human_context=1, augment=False,
                                 from_start=True)  # fmt: skip
    assert len(start) == len(now)
    t = 60
    item, first = start[t], now[0]
    n = 9  # channels of a human window of context 1
    assert torch.equal(item["input"][:n], first["human_t"])  # h_0
    assert torch.equal(item["input"][n : n + 3], first["robot_t"])  # s_0
    assert torch.equal(item["input"][n + 3 :], now[t]["human_tk"])  # h_{t+k}
    for key in ("target", "robot_t", "agent_pos_t", "action_tk", "human_t"):
        assert torch.equal(item[key], now[t][key])  # the reader still reads from step t
    model = GoalGenerator(tiny(image_size=SIZE, k=5, human_context=1, loss="l1",
                               from_start=True, residual=True))  # fmt: skip
    batch = next(iter(DataLoader(model.make_dataset(path, "train"), batch_size=2)))
    assert np.isfinite(model.train_step(batch, model.configure_optimizers())["loss"])
    with pytest.raises(ValueError, match="from_start goals .* not chained: set unroll=1"):
        tiny(from_start=True, unroll=2)


def test_phase_aligned_frames_pair_each_robot_moment_with_the_person_showing_it():
    from baxter_imitate.data.loaders import phase_aligned_frames

    # the person waits 3 frames, moves, pauses at 0.4 s of the plan, and ends at 0.6 s
    warp = np.array([0.0, 0.0, 0.0, 0.1, 0.2, 0.4, 0.4, 0.4, 0.5, 0.6])
    robot_time = np.arange(10) * 0.1  # the robot keeps the plan's pace, then settles
    frames = phase_aligned_frames(warp, robot_time)
    assert frames.tolist() == [0, 3, 4, 5, 5, 8, 9, 9, 9, 9]
    assert np.all(np.diff(frames) >= 0)


def test_a_phase_aligned_sample_takes_the_human_frames_of_the_robots_moment(path, tmp_path):
    import shutil

    import h5py

    from baxter_imitate.data.dataset import DatasetError
    from baxter_imitate.data.loaders import GoalGeneratorDataset, phase_aligned_frames

    by_index = GoalGeneratorDataset(path, "val", k=5, augment=False, from_start=True)
    by_phase = GoalGeneratorDataset(path, "val", k=5, augment=False, from_start=True,
                                    human_align="phase")  # fmt: skip
    assert len(by_phase) == len(by_index)
    with h5py.File(path) as f:
        demo = f["data/val"][by_phase.demo_names[0]]
        aligned = phase_aligned_frames(demo["human/time_warp"][()], demo["robot/time"][()])
        human = demo["human/images"][()]
    t = 60
    assert aligned[t + 5] != t + 5  # the synthetic person is slower than the robot
    item, same_step = by_phase[t], by_index[t]
    assert torch.equal(item["human_tk"], torch.from_numpy(to_array(human[aligned[t + 5]][None])))
    assert torch.equal(item["input"][:3], same_step["input"][:3])  # h_0 is frame 0 either way
    for key in ("target", "robot_t", "agent_pos_t", "action_tk"):
        assert torch.equal(item[key], same_step[key])  # the robot side is unchanged
    model = GoalGenerator(tiny(image_size=SIZE, k=5, loss="l1", from_start=True,
                               human_align="phase"))  # fmt: skip
    assert model.make_dataset(path, "train").human_align == "phase"
    with pytest.raises(ValueError, match="human_align must be one of index, phase"):
        tiny(human_align="time")
    with pytest.raises(ValueError, match="human_align must be one of"):
        GoalGeneratorDataset(path, "val", human_align="warp")
    old = shutil.copy(path, tmp_path / "old.h5")  # a file without the time warp
    with h5py.File(old, "a") as f:
        del f["data/val"][by_phase.demo_names[0]]["human/time_warp"]
    with pytest.raises(DatasetError, match="no human/time_warp .* human_align='index'"):
        GoalGeneratorDataset(old, "val", human_align="phase")


# ------------------------------------------------------- the goal reader (inverse_weight)
def _reader_checkpoint(tmp_path, path, k=5):
    """A tiny trained inverse-model checkpoint (k steps, 32 px) to read goals with."""
    from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig

    from baxter_imitate.learning.trainer import TrainOptions, train

    config = InverseModelConfig(image_size=SIZE, k=k, width=4, head=(8,), batch_size=4, epochs=1,
                                num_workers=0, use_state=True, predict_delta=True)  # fmt: skip
    out = tmp_path / f"inv_k{k}"
    train(InverseModel, config, TrainOptions(data=path, out=out, threads=1, steps_per_epoch=2,
                                             val_batches=1, progress=False, log=None))  # fmt: skip
    return out / "last.pt"


def test_inverse_weight_and_inverse_model_go_together():
    with pytest.raises(ValueError, match="go together"):
        tiny(inverse_weight=10.0)
    with pytest.raises(ValueError, match="go together"):
        tiny(inverse_model="runs/inv/best.pt")
    with pytest.raises(ValueError, match="inverse_weight must be >= 0"):
        tiny(inverse_weight=-1.0, inverse_model="x.pt")


def test_the_goal_reader_trains_the_generator_and_stays_frozen_and_unsaved(path, tmp_path):
    reader_path = _reader_checkpoint(tmp_path, path)
    torch.manual_seed(0)
    model = GoalGenerator(tiny(image_size=SIZE, k=5, loss="l1", inverse_weight=10.0,
                               inverse_model=str(reader_path)))  # fmt: skip
    optimizers = model.configure_optimizers()  # loads the reader
    reader = model.goal_reader()
    before = {k: v.clone() for k, v in reader.state_dict().items()}
    batch = next(iter(DataLoader(model.make_dataset(path, "train"), batch_size=4)))
    assert batch["action_tk"].shape == (4, 16)
    first = model.train_step(batch, optimizers)
    for _ in range(15):
        last = model.train_step(batch, optimizers)
    assert last["inverse"] < first["inverse"]  # the goals grow easier for the reader to act on
    assert first["loss"] == pytest.approx(first["l1"] + 10.0 * first["inverse"], rel=1e-5)
    assert all(torch.equal(before[k], v) for k, v in reader.state_dict().items())
    assert not any(k.startswith("_goal_reader") for k in model.state_dict())
    assert "inverse" in model.val_step(batch)
    plain = GoalGenerator(tiny(image_size=SIZE, k=5, loss="l1"))
    assert plain.goal_reader() is None and "inverse" not in plain.val_step(batch)


def test_a_random_crop_reader_reads_each_goal_at_a_random_crop_in_training_only(path, tmp_path):
    reader_path = _reader_checkpoint(tmp_path, path)
    with pytest.raises(ValueError, match="reader_crop must be one of centre, random.*'edge'"):
        tiny(reader_crop="edge")
    fields = {"image_size": SIZE, "k": 5, "loss": "l1", "inverse_weight": 10.0,
              "inverse_model": str(reader_path)}  # fmt: skip
    centre, random = (GoalGenerator(tiny(**fields, reader_crop=c)) for c in ("centre", "random"))
    random.load_state_dict(centre.state_dict())
    batch = next(iter(DataLoader(centre.make_dataset(path, "train"), batch_size=4)))
    centre.goal_reader(), random.goal_reader()
    centre.train(), random.train()

    def inverse(model, seed):
        torch.manual_seed(seed)  # the dropout's and the crops' draws
        with torch.no_grad():
            return float(model._terms(model._chain(batch)[0])["inverse"])

    assert inverse(random, 1) == inverse(random, 1)  # seeded: the same crops
    assert inverse(random, 1) != inverse(centre, 1)
    centre.eval(), random.eval()  # validation reads the centre crop either way
    assert inverse(random, 1) == pytest.approx(inverse(centre, 1), rel=1e-5)


def test_a_goal_reader_of_another_horizon_is_refused(path, tmp_path):
    reader_path = _reader_checkpoint(tmp_path, path, k=3)
    model = GoalGenerator(tiny(image_size=SIZE, k=5, loss="l1", inverse_weight=1.0,
                               inverse_model=str(reader_path)))  # fmt: skip
    with pytest.raises(ValueError, match="k=3 steps ahead at 32 px.*k=5 ahead at 32 px"):
        model.configure_optimizers()
    missing = GoalGenerator(tiny(loss="l1", inverse_weight=1.0,
                                 inverse_model=str(tmp_path / "none.pt")))  # fmt: skip
    with pytest.raises(CheckpointError):
        missing.configure_optimizers()


def test_table1_scores_goals_by_the_actions_an_inverse_model_reads_from_them(path, tmp_path):
    from baxter_imitate.policies.inverse_model import InverseModel

    from baxter_imitate.learning.trainer import TrainOptions, train

    reader_path = _reader_checkpoint(tmp_path, path)
    gg = tmp_path / "gg"
    train(GoalGenerator, tiny(image_size=SIZE, k=5, loss="l1", epochs=1),
          TrainOptions(data=path, out=gg, threads=1, steps_per_epoch=2, val_batches=1,
                       progress=False, log=None))  # fmt: skip
    bench = load_benchmark("goal_generator")
    rows = bench.table1_rows(path, [gg / "best.pt"], "test", inverse_model=reader_path)
    assert [r["method"] for r in rows] == [
        "true s_t+k (perfect goals)", "copy s_t (floor)", "goal generator, l1"
    ]  # fmt: skip
    assert all(np.isfinite(r["goal_rmse_deg"]) for r in rows)
    # with the true goals it is Table 2's figure for that inverse model on the same samples
    from baxter_imitate.data.loaders import InverseModelDataset

    reader = load_checkpoint(reader_path).build(InverseModel)
    samples = InverseModelDataset(path, "test", k=5, crop=reader.config.crop, augment=False)
    batch = next(iter(DataLoader(samples, batch_size=len(samples))))
    with torch.no_grad():
        pred = reader.predict(batch["robot_t"], batch["robot_tk"], batch["agent_pos_t"])
    rmse = torch.sqrt(torch.mean((pred[:, :14] - batch["target"][:, :14]) ** 2))
    assert rows[0]["goal_rmse_deg"] == pytest.approx(np.rad2deg(float(rmse)), rel=1e-4)
    # over chains, true goals are the same reads at t = 0, k, 2k, ..: the samples of t % k == 0
    links = slice(0, 39 * 5, 5)  # 200 steps: goals at 5 .. 195, read from steps 0 .. 190
    chain = torch.sqrt(torch.mean((pred[links, :14] - batch["target"][links, :14]) ** 2))
    assert rows[0]["chain_rmse_deg"] == pytest.approx(np.rad2deg(float(chain)), rel=1e-4)
    assert all(np.isfinite(r["chain_rmse_deg"]) for r in rows)
    assert rows[1]["chain_rmse_deg"] != rows[1]["goal_rmse_deg"]  # the copies hold view 0
    assert "joint RMSE deg with these goals" in bench.table1_markdown(rows)
    assert "goals chained from the first view" in bench.table1_markdown(rows)
    assert "joint RMSE" not in bench.table1_markdown(bench.table1_rows(path, [gg / "best.pt"]))
    with pytest.raises(ValueError, match="k=5 steps ahead.*k=3 ahead.*trained with k=3"):
        bench.load_goal_reader(reader_path, 3, SIZE)


def test_table1_scores_a_from_start_generator_on_its_own_inputs(path, tmp_path):
    from baxter_imitate.learning.trainer import TrainOptions, train

    reader_path = _reader_checkpoint(tmp_path, path)
    gg = tmp_path / "gg_start"
    train(GoalGenerator, tiny(image_size=SIZE, k=5, loss="l1", epochs=1, from_start=True),
          TrainOptions(data=path, out=gg, threads=1, steps_per_epoch=2, val_batches=1,
                       progress=False, log=None))  # fmt: skip
    bench = load_benchmark("goal_generator")
    calls = []
    generate = GoalGenerator.generate

    def spy(self, inputs):
        calls.append(inputs)
        return generate(self, inputs)

    GoalGenerator.generate = spy
    try:
        row = bench.table1_rows(path, [gg / "best.pt"], "test", 20, reader_path)[-1]
    finally:
        GoalGenerator.generate = generate
    assert row["method"] == "goal generator, l1, goals from the first view"
    assert np.isfinite(row["goal_rmse_deg"]) and np.isfinite(row["chain_rmse_deg"])
    first_view = calls[0][0, 3:6]  # every input, sampled or chained, holds the first view
    assert all(torch.equal(c[i, 3:6], first_view) for c in calls for i in range(len(c)))
