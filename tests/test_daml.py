"""DAML: its data, the inner step, the second-order meta-gradient, training, checkpoints, policy.

Tiny networks (4 filters, 32 px images, 8 human frames) so the file runs in seconds on two
cores; the dataset file comes from ``tests/synthetic.py`` (noise images, uniform labels).
"""

from __future__ import annotations

import dataclasses
import json

import gymnasium as gym
import h5py
import numpy as np
import pytest
import torch
from baxter_imitate.policies.daml import (
    DAML,
    PRESETS,
    DAMLConfig,
    DAMLDataset,
    DAMLPolicy,
    preset,
    spaced_indices,
    spatial_soft_argmax,
)
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig
from synthetic import write_synthetic

import baxter_imitate
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.evaluation.rollout import run_episode
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

gym.register_envs(baxter_imitate)
SIZE = 32
N_DEMOS = {"train": 2, "val": 1, "test": 0}


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("data"), N_DEMOS, SIZE)


pytestmark = pytest.mark.usefixtures("torch_one_thread_seeded")


def tiny(**overrides) -> DAMLConfig:
    fields = {
        "image_size": SIZE, "filters": 4, "strides": (2, 2), "image_bias_channels": 1,
        "bias_dim": 3, "hidden": (16, 16), "adapt_filters": 4, "adapt_kernel": 3,
        "human_frames": 8, "robot_steps": 4, "k": 2, "batch_size": 2, "epochs": 1,
        "num_workers": 0,
    }  # fmt: skip
    return DAMLConfig(**{**fields, **overrides})


def _batch(config: DAMLConfig, n: int = 2) -> dict:
    s, h, r = config.image_size, config.human_frames, config.robot_steps
    target = torch.rand(n, r, 16) * 2 - 1
    target[..., 14:] = torch.randint(0, 2, (n, r, 2)).float()
    return {
        "human": torch.rand(n, h, 3, s, s) * 2 - 1,
        "robot": torch.rand(n, r, 3, s, s) * 2 - 1,
        "agent_pos": torch.rand(n, r, 16) * 2 - 1,
        "target": target,
    }


# ---------------------------------------------------------------------------- the inner step
def test_the_inner_step_changes_the_parameters_by_the_clipped_gradient():
    model = DAML(tiny(inner_lr=0.5, inner_clip=1e-3))
    human = _batch(model.config)["human"][0]
    theta = {k: v.detach().clone() for k, v in model.policy_params().items()}
    adapted, before = model.adapt(human, create_graph=False)
    assert before > 0 and set(adapted) == set(theta)
    changed = {k for k in theta if not torch.equal(adapted[k], theta[k])}
    # every layer the hidden activations depend on moves; the output layer does not feed
    # the learned loss, so the inner step leaves it as it is
    assert changed == set(theta) - {"out.weight", "out.bias"}
    for k in changed:  # each entry moves by at most inner_lr * inner_clip
        assert (adapted[k] - theta[k]).abs().max() <= 0.5 * 1e-3 + 1e-7
    # the adapted parameters lower the learned loss on that video (a small step)
    small = DAML(tiny(inner_lr=1e-3))
    small.load_state_dict(model.state_dict())
    params, before = small.adapt(human, create_graph=False)
    _, hidden = small.run_policy(params, human, None)
    assert float(small.adapt_loss(hidden).detach()) < before
    # without inner steps theta is left as it is
    none, before = DAML(tiny(inner_steps=0)).adapt(human)
    assert np.isnan(before) and all(p.requires_grad for p in none.values())


def test_more_inner_steps_move_further():
    one, three = DAML(tiny()), DAML(tiny(inner_steps=3))
    three.load_state_dict(one.state_dict())
    human = _batch(one.config)["human"][0]
    theta = one.policy_params()["convs.0.weight"].detach()
    d1 = (one.adapt(human, False)[0]["convs.0.weight"] - theta).norm()
    d3 = (three.adapt(human, False)[0]["convs.0.weight"] - theta).norm()
    assert d3 > 2 * d1 > 0


# ---------------------------------------------------------------------------- second order
def test_the_outer_gradient_reaches_the_adaptation_loss_only_through_second_order():
    model = DAML(tiny())
    batch = _batch(model.config)
    model.train()
    loss, _ = model._meta_batch(batch, create_graph=False)  # first order
    loss.backward()
    assert model.policy.convs[0].weight.grad.abs().sum() > 0  # theta learns either way
    assert all(p.grad is None for p in model.adapt_loss.parameters())
    model.zero_grad(set_to_none=True)
    loss, _ = model._meta_batch(batch, create_graph=True)  # DAML: second order
    loss.backward()
    grads = [p.grad for p in model.adapt_loss.parameters()]
    assert all(g is not None and torch.isfinite(g).all() for g in grads)
    assert model.adapt_loss.net[1].weight.grad.abs().sum() > 0  # first temporal conv
    assert model.adapt_loss.net[-1].weight.grad.abs().sum() > 0  # its output conv


def test_a_train_step_updates_the_learned_loss_and_reports_metrics():
    model = DAML(tiny())
    opts = model.configure_optimizers()
    phi = [p.detach().clone() for p in model.adapt_loss.parameters()]
    model.train()
    out = model.train_step(_batch(model.config), opts)
    assert set(out) == {"loss", "joint_rmse", "gripper_mae", "adapt_loss"}
    assert all(np.isfinite(v) for v in out.values())
    assert any(
        not torch.equal(a, p) for a, p in zip(phi, model.adapt_loss.parameters(), strict=True)
    )
    model.eval()
    with torch.no_grad():  # as the trainer validates: the adaptation still gets gradients
        val = model.val_step(_batch(model.config))
    assert val["joint_rmse_deg"] == pytest.approx(np.degrees(val["joint_rmse"]))
    assert val["joint_rmse_unadapted"] != val["joint_rmse"]


# ---------------------------------------------------------------------------- network
def test_spatial_soft_argmax_finds_a_peak():
    maps = torch.full((1, 2, 5, 7), -50.0)
    maps[0, 0, 0, 6] = 50.0  # top right
    maps[0, 1, 2, 3] = 50.0  # centre
    points = spatial_soft_argmax(maps)
    assert torch.allclose(points, torch.tensor([[1.0, -1.0, 0.0, 0.0]]), atol=1e-4)


def test_network_shapes_and_features():
    config = tiny()
    model = DAML(config)
    raw, hidden = model.run_policy(model.policy_params(), torch.zeros(3, 3, SIZE, SIZE), None)
    assert raw.shape == (3, 16) and hidden.shape == (3, 16)
    assert model.adapt_loss(torch.rand(8, 16)).shape == ()
    assert config.feature_side == 8
    # the paper's sizes: 16 filters -> 32 soft-argmax points, + 16 state + 20 bias
    paper = DAML(preset("paper"))
    assert paper.policy.fc[0].in_features == 32 + 16 + 20
    assert [m.out_features for m in paper.policy.fc if hasattr(m, "out_features")] == [200] * 3


# ---------------------------------------------------------------------------- data
def test_dataset_items_are_a_human_subsample_and_robot_steps_of_one_demo(path):
    val = DAMLDataset(path, "val", human_frames=8, robot_steps=5, k=2)
    assert len(val) == 1
    item = val[0]
    assert item["human"].shape == (8, 3, SIZE, SIZE) and item["robot"].shape == (5, 3, SIZE, SIZE)
    np.testing.assert_array_equal(item["human_t"], spaced_indices(200, 8))
    np.testing.assert_array_equal(item["robot_t"], spaced_indices(198, 5))
    with h5py.File(path, "r") as f:
        g = f["data/val/demo_0"]
        t, h = item["robot_t"].numpy(), item["human_t"].numpy()
        np.testing.assert_array_equal(item["target"], g["robot/actions"][t + 2])
        np.testing.assert_array_equal(item["agent_pos"], g["robot/agent_pos"][t])
        human = g["human/images"][h]
    expected = torch.from_numpy(human).permute(0, 3, 1, 2).float() / 127.5 - 1
    assert torch.allclose(item["human"], expected, atol=1e-6)
    train_set = DAMLDataset(path, "train", human_frames=8, robot_steps=5, k=2)
    a, b = train_set[0], train_set[0]
    assert not torch.equal(a["robot_t"], b["robot_t"])  # random steps in training
    assert torch.all(a["robot_t"][1:] > a["robot_t"][:-1]) and a["robot_t"].max() < 198
    assert torch.all(torch.diff(a["human_t"]) >= 24)  # evenly spaced: strides of 25
    with pytest.raises(ValueError, match="robot_steps must be in"):
        DAMLDataset(path, "val", robot_steps=199, k=2)
    with pytest.raises(ValueError, match="human_frames must be in"):
        DAMLDataset(path, "val", human_frames=201)


def test_normaliser_is_fitted_on_the_train_split(path):
    model = DAML(tiny())
    model.make_dataset(path, "val")
    assert not model.normalizer_fitted
    model.make_dataset(path, "train")
    with h5py.File(path, "r") as f:
        g = [f[f"data/train/demo_{i}/robot"] for i in range(2)]
        delta = np.concatenate([d["actions"][2:, :14] - d["agent_pos"][:-2, :14] for d in g])
    assert model.normalizer_fitted
    assert np.allclose(model.target_mean.numpy(), delta.mean(0), atol=1e-5)
    with pytest.raises(ValueError, match="image_size 64"):
        DAML(tiny(image_size=64)).make_dataset(path, "val")


# ---------------------------------------------------------------------------- training
def test_trains_with_the_trainer_and_round_trips_its_checkpoint(path, tmp_path):
    options = TrainOptions(data=path, out=tmp_path / "run", threads=1, steps_per_epoch=1,
                           progress=False, log=None)  # fmt: skip
    summary = train(DAML, tiny(epochs=2), options)
    assert summary["epochs"] == 2
    row = summary["history"][-1]
    for key in ("train_loss", "train_adapt_loss", "val_joint_rmse", "val_joint_rmse_unadapted"):
        assert np.isfinite(row[key]), key
    assert (tmp_path / "run" / "metrics.csv").exists()
    ckpt = load_checkpoint(tmp_path / "run" / "last.pt", kind="daml", image_size=SIZE)
    model = ckpt.build(DAML)
    assert model.normalizer_fitted and model.config == tiny(epochs=2)
    human = _batch(model.config)["human"][0]
    again = DAML.from_config_dict(json.loads(json.dumps(model.config_dict())))
    again.load_state_dict(model.state_dict())
    a, b = model.adapt(human, False)[0], again.adapt(human, False)[0]
    assert all(torch.allclose(a[k], b[k]) for k in a)
    inverse = InverseModel(InverseModelConfig(image_size=SIZE, width=4, head=(8,)))
    save_checkpoint(tmp_path / "inv.pt", inverse, {}, 1, 0.0, [], {"image_size": SIZE})
    with pytest.raises(CheckpointError, match="'inverse_model' checkpoint where a 'daml'"):
        DAMLPolicy.from_checkpoint(tmp_path / "inv.pt")
    with pytest.raises(CheckpointError, match="'daml' run; this command trains a"):
        train(InverseModel, InverseModelConfig(image_size=SIZE, width=4, epochs=1), options)
    # Table 2's row: adapted per demo, every step of the split scored
    from benchmark_scripts import load_benchmark

    table2 = load_benchmark("inverse_model")
    row = table2.checkpoint_row(path, "val", tmp_path / "run" / "last.pt")
    assert row["method"].startswith("DAML (k=2") and row["demos"] == N_DEMOS["val"]
    assert np.isfinite(row["rmse_deg"]) and row["paper"] == table2.PAPER["DAML, single task"]


# ---------------------------------------------------------------------------- policy
def test_the_policy_adapts_in_reset_and_runs_a_full_episode(tmp_path):
    model = DAML(tiny())
    save_checkpoint(tmp_path / "daml.pt", model, {}, 1, 0.0, [], {"image_size": SIZE})
    env = gym.make("BaxterImitate/Pour-v1", image_size=48)  # resized to the model's 32 px
    with pytest.raises(ValueError, match="one --checkpoint"):
        make_policy("daml", env, [])
    policy = make_policy("daml", env, [tmp_path / "daml.pt"])
    assert isinstance(policy, DAMLPolicy) and policy.target_horizon == pytest.approx(1.45, 0.01)
    with pytest.raises(RuntimeError, match="before reset"):
        policy.act({})
    obs, info = env.reset(seed=1)
    policy.reset(info["human_demo"], obs)
    theta = model.policy_params()
    assert not torch.equal(policy.params["convs.0.weight"], theta["convs.0.weight"])
    assert not any(p.requires_grad for p in policy.params.values())
    action = policy.act(obs)
    assert action.shape == (16,) and action.dtype == np.float32
    assert np.all((action[14:] >= 0) & (action[14:] <= 1))
    rollout = run_episode(env, policy, seed=2)
    env.close()
    assert rollout.steps == 200 and "is_success" in rollout.final


# ---------------------------------------------------------------------------- configs
@pytest.mark.parametrize(
    ("bad", "match"),
    [
        ({"filters": 0}, "filters"),
        ({"strides": ()}, "strides"),
        ({"hidden": (16, 0)}, "hidden"),
        ({"inner_steps": -1}, "inner_steps"),
        ({"inner_lr": 0.0}, "inner_lr"),
        ({"inner_clip": -1.0}, "inner_clip"),
        ({"human_frames": 0}, "human_frames"),
        ({"batch_size": 1.5}, "batch_size"),
        ({"kernel": 4}, "kernel must be odd"),
        ({"image_size": 8, "strides": (2, 2, 2)}, "1x1 feature maps"),
    ],
)
def test_bad_configs_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        tiny(**bad)


def test_presets_hold_the_papers_meta_learning_settings():
    assert set(PRESETS) == {"paper", "cpu"}
    for name in PRESETS:
        c = preset(name)
        assert (c.inner_steps, c.inner_lr, c.inner_clip, c.lr) == (1, 0.01, 10.0, 1e-3)
        assert (c.filters, c.kernel, c.strides, c.bias_dim) == (16, 5, (2, 2, 2, 2), 20)
        assert (c.hidden, c.adapt_filters, c.adapt_kernel) == ((200, 200, 200), 32, 10)
    assert preset("paper").image_size == 128 and preset("cpu").image_size == 64
    assert preset("cpu", inner_steps=5).inner_steps == 5
    with pytest.raises(ValueError, match="cpu"):
        preset("gpu")
    with pytest.raises(ValueError, match="inner_stpes"):
        preset("cpu", inner_stpes=5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        tiny().k = 3
