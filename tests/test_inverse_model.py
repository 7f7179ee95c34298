"""The inverse model: shapes, shared trunk, variants, learning, configs, crops, normaliser.

Tiny networks (width 4, 32 px images) so the whole file runs in seconds on two cores. The
synthetic dataset file comes from ``tests/synthetic.py`` (noise images, uniform labels).
"""

from __future__ import annotations

import dataclasses
import json
import math

import h5py
import numpy as np
import pytest
import torch
from baxter_imitate.policies.inverse_model import (
    PRESETS,
    InverseModel,
    InverseModelConfig,
    SpatialSoftmax,
    crop_offsets,
    preset,
)
from synthetic import write_synthetic
from torch import nn

from baxter_imitate.data.loaders import InverseModelDataset
from baxter_imitate.learning.model import TrainableModel

SIZE = 32
CROP = 27  # round(32 * 0.85)
N_DEMOS = {"train": 2, "val": 1, "test": 1}


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("data"), N_DEMOS, SIZE)


pytestmark = pytest.mark.usefixtures("torch_one_thread_seeded")


def tiny(**overrides) -> InverseModelConfig:
    fields = {"image_size": SIZE, "width": 4, "head": (16,), "batch_size": 8, "epochs": 1}
    return InverseModelConfig(**{**fields, **overrides})


def _batch(n: int = 6, side: int = CROP) -> dict:
    target = torch.rand(n, 16) * 2 - 1
    target[:, 14:] = torch.randint(0, 2, (n, 2)).float()
    return {
        "robot_t": torch.rand(n, 3, side, side) * 2 - 1,
        "robot_tk": torch.rand(n, 3, side, side) * 2 - 1,
        "target": target,
        "agent_pos_t": torch.rand(n, 16) * 2 - 1,
    }


# ---------------------------------------------------------------------------- network
def test_is_a_trainable_model():
    model = InverseModel(tiny())
    assert isinstance(model, TrainableModel)
    assert model.kind == "inverse_model"
    assert model.val_metric == "joint_rmse"
    with pytest.raises(TypeError, match="InverseModelConfig"):
        InverseModel({"width": 4})


def test_output_shape_and_gripper_range():
    model = InverseModel(tiny())
    b = _batch(5)
    assert model(b["robot_t"], b["robot_tk"]).shape == (5, 16)
    action = model.predict(b["robot_t"], b["robot_tk"])
    assert action.shape == (5, 16)
    assert torch.isfinite(action).all()
    assert ((action[:, 14:] >= 0) & (action[:, 14:] <= 1)).all()


def test_trunk_is_shared():
    model = InverseModel(tiny())
    convs = [m for m in model.modules() if isinstance(m, nn.Conv2d)]
    trunk_convs = [m for m in model.trunk.modules() if isinstance(m, nn.Conv2d)]
    assert len(convs) == len(trunk_convs) == 1 + 8 * 2 + 3  # stem, 8 blocks, 3 projections
    n_trunk = sum(p.numel() for p in model.trunk.parameters())
    n_head = sum(p.numel() for p in model.head.parameters())
    assert sum(p.numel() for p in model.parameters()) == n_trunk + n_head
    # the head sees the trunk feature of each image: swapping the images changes the output
    model.eval()
    b = _batch(3)
    with torch.no_grad():
        feats = model.trunk(torch.cat([b["robot_t"], b["robot_tk"]]))
        expected = model.head(torch.cat([feats[:3], feats[3:]], 1))
        assert torch.allclose(model(b["robot_t"], b["robot_tk"]), expected, atol=1e-6)


def test_trunk_feature_width_and_stems():
    for stem in ("small", "resnet"):
        model = InverseModel(tiny(stem=stem, width=8))
        assert model.trunk.out_features == 64
        x = torch.zeros(2, 3, CROP, CROP)
        assert model.trunk(x).shape == (2, 64)


def test_spatial_softmax_gives_each_keypoints_expected_image_coordinates():
    pool = SpatialSoftmax(channels=2, keypoints=2)
    with torch.no_grad():  # keypoint j reads channel j; a low temperature makes it an argmax
        pool.keypoints.weight.copy_(torch.eye(2).reshape(2, 2, 1, 1))
        pool.keypoints.bias.zero_()
        pool.log_temperature.fill_(-6.0)
    maps = torch.zeros(1, 2, 5, 5)
    maps[0, 0, 1, 4] = 1.0  # row 1 of 5 (y = -0.5), column 4 of 5 (x = 1)
    maps[0, 1, 2, 0] = 1.0  # the centre row (y = 0), the first column (x = -1)
    assert pool(maps)[0].tolist() == pytest.approx([1.0, -0.5, -1.0, 0.0], abs=1e-3)
    flat = SpatialSoftmax(channels=2, keypoints=3)(torch.zeros(4, 2, 3, 3))
    assert flat.shape == (4, 6) and torch.allclose(flat, torch.zeros(4, 6), atol=1e-6)


def test_spatial_softmax_trunk_keeps_the_feature_width():
    model = InverseModel(tiny(width=8, pool="spatial_softmax"))
    assert model.trunk.out_features == 64
    features = model.trunk(torch.rand(2, 3, CROP, CROP))
    assert features.shape == (2, 64) and features.abs().max() <= 1.0  # coordinates in [-1, 1]


@pytest.mark.parametrize(
    "options",
    [
        {"use_state": True},
        {"predict_delta": True},
        {"use_state": True, "predict_delta": True},
        {"use_state": True, "predict_delta": True, "pool": "spatial_softmax"},
    ],
)
def test_state_and_delta_variants(options):
    model = InverseModel(tiny(**options))
    b = _batch(4)
    opts = model.configure_optimizers()
    out = model.train_step(b, opts)
    assert set(out) == {"loss", "joint_rmse", "gripper_mae"}
    action = model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"])
    assert action.shape == (4, 16)
    with pytest.raises(ValueError, match="agent_pos"):
        model.predict(b["robot_t"], b["robot_tk"])


def test_delta_adds_the_current_joints_back():
    model = InverseModel(tiny(predict_delta=True))
    b = _batch(3)
    zero = torch.zeros_like(b["agent_pos_t"])
    a = model.predict(b["robot_t"], b["robot_tk"], zero)
    moved = model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"])
    assert torch.allclose(moved[:, :14] - a[:, :14], b["agent_pos_t"][:, :14], atol=1e-5)
    assert torch.allclose(moved[:, 14:], a[:, 14:])  # gripper commands stay absolute


# ---------------------------------------------------------------------------- learning
@pytest.mark.parametrize(
    "options", [{}, {"use_state": True, "predict_delta": True}, {"pool": "spatial_softmax"}]
)
def test_loss_decreases_on_a_fixed_batch(options):
    model = InverseModel(tiny(width=8, lr=1e-2, **options))  # memorise one batch quickly
    opts = model.configure_optimizers()
    b = _batch(8)
    model.train()
    losses = [model.train_step(b, opts)["loss"] for _ in range(30)]
    assert all(math.isfinite(v) for v in losses)
    assert losses[-1] < 0.5 * losses[0]


def test_val_step_metrics_in_radians_and_degrees():
    model = InverseModel(tiny())
    model.eval()
    b = _batch(4)
    out = model.val_step(b)
    assert set(out) == {"loss", "joint_rmse", "joint_rmse_deg", "gripper_mae"}
    assert out["joint_rmse_deg"] == pytest.approx(math.degrees(out["joint_rmse"]))
    action = model.predict(b["robot_t"], b["robot_tk"])
    rmse = ((action[:, :14] - b["target"][:, :14]) ** 2).mean().sqrt()
    assert out["joint_rmse"] == pytest.approx(float(rmse), rel=1e-4)
    assert out["gripper_mae"] == pytest.approx(
        float((action[:, 14:] - b["target"][:, 14:]).abs().mean()), rel=1e-4
    )


def test_optimizer_is_adam_with_config_values():
    model = InverseModel(tiny(lr=3e-4, weight_decay=1e-4))
    opts = model.configure_optimizers()
    assert set(opts) == {"model"}
    assert isinstance(opts["model"], torch.optim.Adam)
    group = opts["model"].param_groups[0]
    assert group["lr"] == 3e-4 and group["weight_decay"] == 1e-4


def test_learning_rate_decays_linearly_over_the_last_epochs_and_is_constant_by_default():
    for decay, expected in ((0, [1e-3] * 4), (3, [1e-3, 7.5e-4, 5e-4, 2.5e-4])):
        model = InverseModel(tiny(lr=1e-3, epochs=4, decay_epochs=decay))
        opts = model.configure_optimizers()
        lrs = []
        for epoch in range(4):
            lrs.append(opts["model"].param_groups[0]["lr"])
            model.end_epoch(epoch, opts)
        assert lrs == pytest.approx(expected)


def test_gripper_change_weight_weighs_the_samples_that_open_or_close_the_gripper():
    from baxter_imitate.policies.inverse_model import GRIPPER_OPEN

    batch = _batch(n=4)
    batch["agent_pos_t"][:, 14:] = torch.tensor([[0.3, 1.0], [0.3, 1.0], [1.0, 0.0], [0.6, 1.0]])
    batch["target"][:, 14:] = torch.tensor([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
    # changes: sample 1 (opens a closed hand), 2's second gripper (a closed one commanded
    # closed: no), 3 (opens a hand holding at 0.6 < GRIPPER_OPEN): 1 and 3's first gripper
    assert 0.6 < GRIPPER_OPEN < 1.0
    change = torch.tensor([[0, 0], [1, 0], [0, 0], [1, 0]], dtype=torch.float32)
    plain = InverseModel(tiny(gripper_weight=1.0))
    weighted = InverseModel(tiny(gripper_weight=1.0, gripper_change_weight=5.0))
    weighted.load_state_dict(plain.state_dict())
    agent_pos = batch["agent_pos_t"]
    raw = plain._raw(batch, agent_pos).detach()
    joint = torch.nn.functional.mse_loss(
        raw[:, :14], plain._encode_joints(batch["target"], agent_pos)
    )
    bce = torch.nn.functional.binary_cross_entropy_with_logits(
        raw[:, 14:], batch["target"][:, 14:], reduction="none"
    )
    got_plain = plain._loss_of(raw, batch["target"], agent_pos)[0]
    got_weighted = weighted._loss_of(raw, batch["target"], agent_pos)[0]
    assert float(got_plain) == pytest.approx(float(joint + bce.mean()), rel=1e-5)
    assert float(got_weighted) == pytest.approx(
        float(joint + (bce * (1 + 4 * change)).mean()), rel=1e-5
    )


# ---------------------------------------------------------------------------- configs
@pytest.mark.parametrize(
    ("bad", "match"),
    [
        ({"crop": 0.0}, "crop"),
        ({"crop": 1.5}, "crop"),
        ({"width": 0}, "width"),
        ({"image_size": -3}, "image_size"),
        ({"k": 0}, "k must"),
        ({"batch_size": 0}, "batch_size"),
        ({"epochs": 1.5}, "epochs"),
        ({"num_workers": -1}, "num_workers"),
        ({"blocks": (2, 2, 2)}, "blocks"),
        ({"blocks": (2, 0, 2, 2)}, "blocks"),
        ({"head": (16, 0)}, "head"),
        ({"stem": "big"}, "stem"),
        ({"pool": "max"}, r"pool must be one of \('avg', 'spatial_softmax'\)"),
        ({"lr": 0.0}, "lr"),
        ({"gripper_weight": -1.0}, "gripper_weight"),
        ({"gripper_change_weight": 0.0}, "gripper_change_weight must be > 0"),
        ({"decay_epochs": -1}, "decay_epochs must be a non-negative integer"),
        ({"epochs": 2, "decay_epochs": 3}, r"decay_epochs \(3\) cannot exceed epochs \(2\)"),
        ({"image_size": 8}, "at least 8 px"),
    ],
)
def test_bad_configs_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        tiny(**bad)


def test_presets_and_overrides():
    assert set(PRESETS) == {"paper", "cpu"}
    paper = preset("paper")
    assert (paper.image_size, paper.crop, paper.k, paper.width) == (128, 0.85, 1, 64)
    assert paper.blocks == (2, 2, 2, 2) and paper.lr == 1e-3 and paper.weight_decay == 1e-5
    assert not paper.use_state and not paper.predict_delta
    cpu = preset("cpu")
    assert cpu.image_size == 64 and cpu.crop_size == 54
    assert not cpu.use_state and not cpu.predict_delta
    assert preset("cpu", width=24, use_state=True).width == 24
    assert preset("cpu") == PRESETS["cpu"]  # overrides do not touch the preset
    with pytest.raises(ValueError, match="cpu"):
        preset("gpu")
    with pytest.raises(ValueError, match="width"):
        preset("cpu", widht=24)
    with pytest.raises(ValueError, match="crop"):
        preset("cpu", crop=2.0)


def test_config_round_trip_through_json():
    model = InverseModel(tiny(use_state=True, head=(16, 8), blocks=(1, 1, 2, 1)))
    data = json.loads(json.dumps(model.config_dict()))
    again = InverseModel.from_config_dict(data)
    assert again.config == model.config
    assert again.config.blocks == (1, 1, 2, 1)
    again.load_state_dict(model.state_dict())
    with pytest.raises(ValueError, match="unknown fields"):
        InverseModel.from_config_dict({**data, "depth": 3})


def test_config_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        tiny().width = 8


# ---------------------------------------------------------------------------- crops
def test_predict_centre_crops_full_size_images():
    model = InverseModel(tiny())
    b = _batch(2, side=SIZE)
    o = (SIZE - CROP) // 2
    crop = (slice(None), slice(None), slice(o, o + CROP), slice(o, o + CROP))
    full = model.predict(b["robot_t"], b["robot_tk"])
    cropped = model.predict(b["robot_t"][crop], b["robot_tk"][crop])
    assert torch.allclose(full, cropped)
    one = model.predict(b["robot_t"][0], b["robot_tk"][0])  # a single (3, H, W) image
    assert torch.allclose(one, full[:1], atol=1e-6)


def test_crop_offsets_spread_over_the_slack():
    assert crop_offsets(10, 1) == [(5, 5)]
    five, nine = crop_offsets(10, 5), crop_offsets(10, 9)
    assert five[0] == (5, 5) and set(five) < set(nine) and len(set(nine)) == 9
    assert all(0 <= y <= 10 and 0 <= x <= 10 for y, x in nine)
    with pytest.raises(ValueError, match="crops must be 1, 5 or 9.*got 4"):
        crop_offsets(10, 4)


def test_predict_averages_the_actions_over_crop_positions():
    model = InverseModel(tiny(use_state=True, predict_delta=True))
    b = _batch(2, side=SIZE)
    each = [
        model.predict(
            b["robot_t"][:, :, y : y + CROP, x : x + CROP],
            b["robot_tk"][:, :, y : y + CROP, x : x + CROP],
            b["agent_pos_t"],
        )
        for y, x in crop_offsets(SIZE - CROP, 5)
    ]
    averaged = model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"], crops=5)
    assert torch.allclose(averaged, torch.stack(each).mean(0), atol=1e-6)
    assert torch.equal(
        model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"], crops=1),
        model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"]),
    )
    small = _batch(2)  # already cropped: nothing to move the crop over
    with pytest.raises(ValueError, match="averaging over 5 crops takes the full 32x32"):
        model.predict(small["robot_t"], small["robot_tk"], small["agent_pos_t"], crops=5)


def test_predict_matches_the_dataset_centre_crop(path):
    model = InverseModel(tiny())
    data = model.make_dataset(path, "val")
    item = data[5]
    with h5py.File(path, "r") as f:
        frames = f["data/val/demo_0/robot/images"][5:7]
    full = torch.from_numpy(frames).permute(0, 3, 1, 2).float() / 127.5 - 1
    assert torch.allclose(
        model.predict(full[:1], full[1:]), model.predict(item["robot_t"], item["robot_tk"])
    )


def test_predict_refuses_other_sizes():
    model = InverseModel(tiny())
    b = _batch(2, side=30)
    with pytest.raises(ValueError, match=r"30x30.*32x32.*27x27"):
        model.predict(b["robot_t"], b["robot_tk"])
    with pytest.raises(ValueError, match="3, H, W"):
        model.predict(torch.zeros(2, 1, SIZE, SIZE), torch.zeros(2, 1, SIZE, SIZE))


def test_predict_keeps_the_training_mode():
    model = InverseModel(tiny())
    model.train()
    b = _batch(2)
    model.predict(b["robot_t"], b["robot_tk"])
    assert model.training


# ---------------------------------------------------------------------------- data
def test_make_dataset(path):
    model = InverseModel(tiny(k=2))
    data = model.make_dataset(path, "train")
    assert isinstance(data, InverseModelDataset)
    assert len(data) == 2 * (200 - 2)
    item = data[0]
    assert item["robot_t"].shape == (3, CROP, CROP) and item["target"].shape == (16,)
    batch = torch.utils.data.default_collate([data[0], data[1], data[2]])
    model.train()
    out = model.train_step(batch, model.configure_optimizers())
    assert math.isfinite(out["loss"])


def test_make_dataset_refuses_another_image_size(path):
    model = InverseModel(tiny(image_size=64))
    with pytest.raises(ValueError, match=r"32 px.*image_size 64"):
        model.make_dataset(path, "val")


def test_normaliser_fitted_on_train_split(path):
    model = InverseModel(tiny())
    assert not model.normalizer_fitted
    model.make_dataset(path, "val")
    assert not model.normalizer_fitted  # only the train split fits it
    model.make_dataset(path, "train")
    assert model.normalizer_fitted
    with h5py.File(path, "r") as f:
        actions = np.concatenate([f[f"data/train/demo_{i}/robot/actions"][1:] for i in range(2)])
        pos = np.concatenate([f[f"data/train/demo_{i}/robot/agent_pos"][:-1] for i in range(2)])
    assert np.allclose(model.target_mean.numpy(), actions[:, :14].mean(0), atol=1e-5)
    assert np.allclose(model.target_std.numpy(), actions[:, :14].std(0), atol=1e-5)
    assert np.allclose(model.state_mean.numpy(), pos.mean(0), atol=1e-5)
    fitted = model.target_mean.clone()
    model.make_dataset(path, "train")  # a second call (e.g. on resume) keeps the buffers
    assert torch.equal(model.target_mean, fitted)


def test_delta_normaliser_is_of_joint_changes(path):
    model = InverseModel(tiny(predict_delta=True))
    model.make_dataset(path, "train")
    with h5py.File(path, "r") as f:
        g = f["data/train/demo_0/robot"]
        delta0 = g["actions"][1:, :14] - g["agent_pos"][:-1, :14]
        g = f["data/train/demo_1/robot"]
        delta1 = g["actions"][1:, :14] - g["agent_pos"][:-1, :14]
    delta = np.concatenate([delta0, delta1])
    assert np.allclose(model.target_mean.numpy(), delta.mean(0), atol=1e-5)


def test_normaliser_off_leaves_identity(path):
    model = InverseModel(tiny(normalize_targets=False))
    model.make_dataset(path, "train")
    assert torch.equal(model.target_mean, torch.zeros(14))
    assert torch.equal(model.target_std, torch.ones(14))


def test_normaliser_buffers_survive_state_dict_round_trip(path):
    model = InverseModel(tiny(use_state=True))
    model.make_dataset(path, "train")
    state = model.state_dict()
    for name in ("target_mean", "target_std", "state_mean", "state_std", "normalizer_fitted"):
        assert name in state
    again = InverseModel.from_config_dict(model.config_dict())
    assert not again.normalizer_fitted
    again.load_state_dict(state)
    assert again.normalizer_fitted
    assert torch.equal(again.target_std, model.target_std)
    b = _batch(3)
    assert torch.allclose(
        model.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"]),
        again.predict(b["robot_t"], b["robot_tk"], b["agent_pos_t"]),
    )


# ------------------------------------------------- goals imagined by a frozen generator
def _generator_checkpoint(tmp_path, path, **overrides):
    """A tiny trained goal-generator checkpoint (32 px, from the first view, by phase)."""
    from baxter_imitate.policies.goal_generator import GoalGenerator, GoalGeneratorConfig

    from baxter_imitate.learning.trainer import TrainOptions, train

    fields = dict(image_size=SIZE, k=5, base_filters=4, disc_filters=4, loss="l1",
                  batch_size=4, epochs=1, decay_epochs=0, num_workers=0, from_start=True,
                  human_align="phase")  # fmt: skip
    out = tmp_path / "gg"
    train(GoalGenerator, GoalGeneratorConfig(**{**fields, **overrides}),
          TrainOptions(data=path, out=out, threads=1, steps_per_epoch=2, val_batches=1,
                       progress=False, log=None))  # fmt: skip
    return out / "last.pt"


def test_an_inverse_model_trains_on_the_goals_a_frozen_generator_imagines(path, tmp_path):
    from baxter_imitate.policies.inverse_model import GeneratedGoalSamples

    from baxter_imitate.data.loaders import GoalGeneratorDataset
    from baxter_imitate.learning.checkpoint import load_checkpoint
    from baxter_imitate.learning.trainer import TrainOptions, train

    gg_path = _generator_checkpoint(tmp_path, path)
    model = InverseModel(tiny(k=5, use_state=True, predict_delta=True, goal_generator=str(gg_path)))
    data = model.make_dataset(path, "train")
    assert isinstance(data, GeneratedGoalSamples)
    # the generator's own samples: its inputs (h_0, s_0, the phase-aligned h_t+k), full frames
    samples = GoalGeneratorDataset(path, "train", k=5, augment=False, from_start=True,
                                   human_align="phase")  # fmt: skip
    item, expected = data[7], samples[7]
    assert torch.equal(item["generator_input"], expected["input"])
    assert torch.equal(item["target"], expected["action_tk"])
    assert item["robot_t"].shape == (3, SIZE, SIZE)  # cropped with its goal, once imagined
    source = model.goal_source()
    frozen = {k: v.clone() for k, v in source.state_dict().items()}
    batch = torch.utils.data.default_collate([data[i] for i in range(8)])
    optimizers = model.configure_optimizers()
    model.train()
    start = model.train_step(batch, optimizers)["loss"]
    for _ in range(30):
        end = model.train_step(batch, optimizers)["loss"]
    assert end < start
    assert all(torch.equal(v, frozen[k]) for k, v in source.state_dict().items())
    model.eval()  # validation reads the centre crop of both, deterministically
    assert model.val_step(batch) == model.val_step(batch)
    # trained through the one loop; its checkpoint holds the inverse model alone
    out = tmp_path / "inv"
    config = tiny(k=5, use_state=True, predict_delta=True, goal_generator=str(gg_path),
                  num_workers=0, batch_size=4)  # fmt: skip
    train(InverseModel, config, TrainOptions(data=path, out=out, threads=1, steps_per_epoch=2,
                                             val_batches=1, progress=False, log=None))  # fmt: skip
    ckpt = load_checkpoint(out / "last.pt", kind=InverseModel.kind)
    assert not any(key.startswith("generator") or "_goal_source" in key for key in ckpt.model)
    assert ckpt.build(InverseModel).config.goal_generator == str(gg_path)


def test_a_goal_generator_of_another_horizon_is_refused(path, tmp_path):
    gg_path = _generator_checkpoint(tmp_path, path, k=3)
    model = InverseModel(tiny(k=5, goal_generator=str(gg_path)))
    with pytest.raises(ValueError, match="k=3 steps ahead at 32 px.*set k=3"):
        model.make_dataset(path, "train")
