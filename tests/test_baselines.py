"""Baselines: the end-to-end model and policy, several training files, nearest-neighbour replay.

Tiny networks (width 4, 32 px) on the synthetic fixture files of ``tests/synthetic.py``
(noise images, uniform labels), so the file runs in seconds on two cores.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import gymnasium as gym
import h5py
import numpy as np
import pytest
import torch
from baxter_imitate.policies.end_to_end import (
    PRESETS,
    EndToEnd,
    EndToEndConfig,
    EndToEndPolicy,
    preset,
)
from baxter_imitate.policies.hierarchy import HUMAN_RATE
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig
from baxter_imitate.policies.nearest import NearestNeighbourPolicy, embed, index
from benchmark_scripts import load_benchmark
from synthetic import write_synthetic

import baxter_imitate
from baxter_imitate.data.loaders import EndToEndDataset
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.evaluation.rollout import run_episode
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

gym.register_envs(baxter_imitate)
SIZE = 32
CROP = 27  # round(32 * 0.85)


@pytest.fixture(scope="module")
def pour(tmp_path_factory):
    root = tmp_path_factory.mktemp("pour")
    return write_synthetic(root, {"train": 3, "val": 1, "test": 1}, SIZE, task="pour", seed=1)


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    root = tmp_path_factory.mktemp("place")
    return write_synthetic(root, {"train": 2, "val": 1, "test": 1}, SIZE, task="place", seed=2)


pytestmark = pytest.mark.usefixtures("torch_one_thread_seeded")


def tiny(**overrides) -> EndToEndConfig:
    fields = {"image_size": SIZE, "width": 4, "head": (16,), "batch_size": 8, "epochs": 1}
    return EndToEndConfig(**{**fields, **overrides})


def _batch(n: int = 6, context: int = 2, side: int = CROP) -> dict:
    target = torch.rand(n, 16) * 2 - 1
    target[:, 14:] = torch.randint(0, 2, (n, 2)).float()
    return {
        "human": torch.rand(n, 3 * (2 * context + 1), side, side) * 2 - 1,
        "robot_t": torch.rand(n, 3, side, side) * 2 - 1,
        "target": target,
        "agent_pos_t": torch.rand(n, 16) * 2 - 1,
    }


def _options(data, out, **kw):
    return TrainOptions(data=data, out=out, threads=1, steps_per_epoch=3, val_batches=2,
                        progress=False, log=None, **kw)  # fmt: skip


# ---------------------------------------------------------------------------- end-to-end model
def test_the_model_shares_the_inverse_models_trunk_over_every_frame():
    model = EndToEnd(tiny(human_context=1))
    assert model.kind == "end_to_end" and model.val_metric == "joint_rmse"
    assert type(model.trunk) is type(InverseModel(InverseModelConfig(width=4)).trunk)
    b = _batch(3, context=1)
    model.eval()
    with torch.no_grad():
        frames = [*b["human"].split(3, dim=1), b["robot_t"]]
        feats = model.trunk(torch.cat(frames))  # 3 human frames and s_t through one trunk
        expected = model.head(torch.cat(feats.split(3), 1))
        assert torch.allclose(model(b["human"], b["robot_t"]), expected, atol=1e-6)
    assert model.head[0].in_features == 4 * model.trunk.out_features
    with_state = EndToEnd(tiny(use_state=True))
    assert with_state.head[0].in_features == 6 * with_state.trunk.out_features + 16


def test_predict_centre_crops_and_checks_its_inputs():
    model = EndToEnd(tiny())
    b = _batch(2, side=SIZE)
    o = (SIZE - CROP) // 2
    crop = (slice(None), slice(None), slice(o, o + CROP), slice(o, o + CROP))
    full = model.predict(b["human"], b["robot_t"])
    assert full.shape == (2, 16) and ((full[:, 14:] >= 0) & (full[:, 14:] <= 1)).all()
    assert torch.allclose(full, model.predict(b["human"][crop], b["robot_t"][crop]))
    assert torch.allclose(model.predict(b["human"][0], b["robot_t"][0]), full[:1], atol=1e-6)
    with pytest.raises(ValueError, match=r"human must be \(N, 15, H, W\): 5 frames"):
        model.predict(b["human"][:, :9], b["robot_t"])
    with pytest.raises(ValueError, match="30x30 px: this end-to-end model takes 32x32"):
        model.predict(b["human"][..., :30, :30], b["robot_t"][..., :30, :30])
    delta = EndToEnd(tiny(predict_delta=True))
    with pytest.raises(ValueError, match="predict needs agent_pos"):
        delta.predict(b["human"], b["robot_t"])


@pytest.mark.parametrize("options", [{}, {"use_state": True, "predict_delta": True}])
def test_loss_decreases_on_a_fixed_batch(options):
    model = EndToEnd(tiny(width=8, lr=1e-2, human_context=1, **options))
    opts = model.configure_optimizers()
    b = _batch(8, context=1)
    model.train()
    losses = [model.train_step(b, opts)["loss"] for _ in range(30)]
    assert all(math.isfinite(v) for v in losses)
    assert losses[-1] < 0.5 * losses[0]


def test_configs_and_presets():
    assert set(PRESETS) == {"paper", "cpu"}
    cpu, paper = preset("cpu"), preset("paper")
    inverse_cpu = InverseModelConfig()  # the inverse model's cpu preset values are its defaults
    for name in ("image_size", "crop", "width", "blocks", "stem", "head", "batch_size", "lr"):
        assert getattr(cpu, name) == getattr(inverse_cpu, name), name
    assert cpu.human_context == 2 and cpu.images == 6 and cpu.k == 1
    assert (paper.image_size, paper.width, paper.stem) == (128, 64, "resnet")
    assert preset("cpu", use_state=True).use_state
    assert tiny(k=10).k == 10  # the inverse model's horizon, offered to the baseline too
    with pytest.raises(ValueError, match="human_context"):
        tiny(human_context=-1)
    with pytest.raises(ValueError, match="unknown end-to-end config fields"):
        preset("cpu", context=3)
    with pytest.raises(ValueError, match="unknown end-to-end preset"):
        preset("gpu")


def test_make_dataset_and_its_normaliser(pour):
    model = EndToEnd(tiny(human_context=1, predict_delta=True))
    data = model.make_dataset(pour, "train")
    assert isinstance(data, EndToEndDataset) and len(data) == 3 * 199
    assert data[0]["human"].shape == (9, CROP, CROP)
    with h5py.File(pour, "r") as f:
        robot = [f[f"data/train/demo_{i}/robot"] for i in range(3)]
        delta = np.concatenate([g["actions"][1:, :14] - g["agent_pos"][:-1, :14] for g in robot])
    assert np.allclose(model.target_mean.numpy(), delta.mean(0), atol=1e-5)
    with pytest.raises(ValueError, match=r"32 px images but this end-to-end model is configured"):
        EndToEnd(tiny(image_size=64)).make_dataset(pour, "val")


# ---------------------------------------------------------------------------- training
def test_trains_through_the_trainer_and_its_checkpoint_round_trips(pour, tmp_path):
    config = tiny(use_state=True, predict_delta=True)
    summary = train(EndToEnd, config, _options(pour, tmp_path / "run"))
    assert summary["epochs"] == 1 and math.isfinite(summary["best"])
    ckpt = load_checkpoint(tmp_path / "run" / "best.pt", kind="end_to_end", image_size=SIZE)
    model = ckpt.build(EndToEnd)
    assert model.config == config and model.normalizer_fitted
    b = _batch(2)
    again = EndToEnd.from_config_dict(model.config_dict())
    again.load_state_dict(model.state_dict())
    assert torch.equal(
        model.predict(b["human"], b["robot_t"], b["agent_pos_t"]),
        again.predict(b["human"], b["robot_t"], b["agent_pos_t"]),
    )
    with pytest.raises(CheckpointError, match="'end_to_end' checkpoint where a 'inverse_model'"):
        load_checkpoint(tmp_path / "run" / "best.pt", kind="inverse_model")
    with pytest.raises(CheckpointError, match="not a 'inverse_model' one"):
        ckpt.build(InverseModel)
    inverse = InverseModel(InverseModelConfig(image_size=SIZE, width=4, head=(16,)))
    save_checkpoint(tmp_path / "inv.pt", inverse, {}, 1, 0.0, [], {"task": "pour"})
    with pytest.raises(CheckpointError, match="'inverse_model' checkpoint where a 'end_to_end'"):
        EndToEndPolicy.from_checkpoint(tmp_path / "inv.pt")
    with pytest.raises(CheckpointError, match="'end_to_end' run; this command trains a"):
        train(InverseModel, inverse.config, _options(pour, tmp_path / "run"))


def test_trains_on_several_files(pour, place, tmp_path):
    model = EndToEnd(tiny())
    both = model.make_datasets([pour, place], "train")
    assert len(both) == (3 + 2) * 199
    with h5py.File(pour, "r") as f, h5py.File(place, "r") as g:
        actions = [f[f"data/train/demo_{i}/robot/actions"][1:, :14] for i in range(3)]
        actions += [g[f"data/train/demo_{i}/robot/actions"][1:, :14] for i in range(2)]
    assert np.allclose(model.target_mean.numpy(), np.concatenate(actions).mean(0), atol=1e-5)

    summary = train(EndToEnd, tiny(epochs=1), _options([pour, place], tmp_path / "all"))
    ckpt = load_checkpoint(tmp_path / "all" / "last.pt")
    assert ckpt.dataset["task"] == "pour+place" and ckpt.dataset["image_size"] == SIZE
    assert ckpt.dataset["path"] == [str(pour), str(place)]
    resumed = train(EndToEnd, tiny(epochs=1), _options([pour, place], tmp_path / "all"))
    assert summary["epochs"] == 1 and resumed["resumed_from"] == 1  # nothing left to do
    with pytest.raises(CheckpointError, match="task 'pour\\+place' dataset"):
        train(EndToEnd, tiny(epochs=1), _options(pour, tmp_path / "all"))


def test_several_files_of_other_sizes_or_twice_are_refused(pour, tmp_path):
    small = write_synthetic(tmp_path, {"train": 1, "val": 1, "test": 0}, 16, task="place")
    with pytest.raises(ValueError, match=r"different image sizes: .*\(32 px\), .*\(16 px\)"):
        train(EndToEnd, tiny(), _options([pour, small], tmp_path / "x"))
    with pytest.raises(ValueError, match="given twice"):
        train(EndToEnd, tiny(), _options([pour, pour], tmp_path / "x"))
    assert not (tmp_path / "x").exists()


def test_table2_rows_of_end_to_end_checkpoints(pour, place, tmp_path):
    table2 = load_benchmark("inverse_model")
    model = EndToEnd(tiny(use_state=True))
    model.make_dataset(pour, "train")
    rows = []
    for task in ("pour", "pour+place"):
        save_checkpoint(tmp_path / f"{task}.pt", model, {}, 1, 0.0, [], {"task": task})
        rows.append(table2.checkpoint_row(pour, "test", tmp_path / f"{task}.pt"))
    assert rows[0]["method"] == "end-to-end (single task: pour, k=1, state=True, delta=False)"
    assert rows[1]["method"].startswith("end-to-end (all: pour+place")
    assert rows[0]["paper"] == (8.9, 1.7) and rows[1]["paper"] == (14.7, 2.3)
    # the row is the model's joint RMSE on the test demo's samples, in radians and degrees
    samples = EndToEndDataset(pour, "test", augment=False)
    batch = torch.utils.data.default_collate([samples[i] for i in range(len(samples))])
    pred = model.predict(batch["human"], batch["robot_t"], batch["agent_pos_t"])
    rmse = float(((pred[:, :14] - batch["target"][:, :14]) ** 2).mean().sqrt())
    assert rows[0]["rmse_rad"] == pytest.approx(rmse, rel=1e-5) and rows[0]["demos"] == 1
    assert rows[0]["rmse_deg"] == pytest.approx(math.degrees(rmse), rel=1e-5)


def test_a_checkpoint_predicting_k_steps_ahead_is_scored_on_the_targets_k_steps_ahead(
    pour, tmp_path
):
    # scored against the next step's targets, a k = 10 model looked 2.6 degrees off where
    # repeating the joints is 0.4: Table 3's end-to-end row compared it with the wrong targets
    table2 = load_benchmark("inverse_model")
    model = EndToEnd(tiny(use_state=True, k=3))
    model.make_dataset(pour, "train")
    save_checkpoint(tmp_path / "k3.pt", model, {}, 1, 0.0, [], {"task": "pour"})
    assert table2._horizon(tmp_path / "k3.pt") == 3
    row = table2.checkpoint_row(pour, "test", tmp_path / "k3.pt")
    errors = {}
    for k in (1, 3):
        samples = EndToEndDataset(pour, "test", k=k, augment=False)
        batch = torch.utils.data.default_collate([samples[i] for i in range(len(samples))])
        pred = model.predict(batch["human"], batch["robot_t"], batch["agent_pos_t"])
        errors[k] = float(((pred[:, :14] - batch["target"][:, :14]) ** 2).mean().sqrt())
    assert errors[1] != pytest.approx(errors[3], rel=1e-3)  # the two horizons tell apart
    assert row["rmse_rad"] == pytest.approx(errors[3], rel=1e-5)


# ---------------------------------------------------------------------------- policy
def test_the_policy_runs_a_full_episode_built_by_name(tmp_path):
    model = EndToEnd(tiny(use_state=True, predict_delta=True))
    save_checkpoint(tmp_path / "e2e.pt", model, {}, 1, 0.0, [], {"task": "place"})
    env = gym.make("BaxterImitate/Place-v1", image_size=48)  # resized to the model's 32 px
    policy = make_policy("end_to_end", env, [tmp_path / "e2e.pt"])
    assert isinstance(policy, EndToEndPolicy) and policy.human_rate == HUMAN_RATE["place"]
    seen = []
    act = policy.act

    def recording_act(observation):
        action = act(observation)
        seen.append((policy.human_index, action))
        return action

    policy.act = recording_act
    rollout = run_episode(env, policy, seed=1)
    env.close()
    assert rollout.steps == 200 and "is_success" in rollout.final
    assert [i for i, _ in seen] == [min(199, round(n * HUMAN_RATE["place"])) for n in range(200)]
    actions = np.stack([a for _, a in seen])
    assert actions.shape == (200, 16) and actions.dtype == np.float32
    assert np.isfinite(actions).all() and ((actions[:, 14:] >= 0) & (actions[:, 14:] <= 1)).all()
    with pytest.raises(ValueError, match="takes one end_to_end checkpoint"):
        make_policy("end_to_end", env, [])


def test_an_evaluation_records_the_tasks_its_checkpoint_saw_and_a_task_it_did_not(tmp_path):
    from baxter_imitate.evaluation.runner import EvalSettings, evaluate

    saw = {"task": "pour+place", "human_rate": 1.5}  # a multi-task run's record
    path = save_checkpoint(tmp_path / "e2e.pt", EndToEnd(tiny()), {}, 1, 0.0, [], saw)
    runs = {}
    for task in ("pick", "place"):
        messages = []
        settings = EvalSettings(policy="end_to_end", task=task, episodes=1,
                                checkpoints=(str(path),), image_size=SIZE)  # fmt: skip
        runs[task] = evaluate(settings, tmp_path / task, log=messages.append), messages
    (pick, said), (place, quiet) = runs["pick"], runs["place"]
    assert pick["checkpoints"][0]["trained_on"] == "pour+place" and pick["unseen_task"] is True
    assert any("pick is a task the checkpoints did not all train on (trained on pour+place)"
               in m for m in said)  # fmt: skip
    assert place["unseen_task"] is False and not any("did not all train" in m for m in quiet)


# ---------------------------------------------------------------------------- nearest
def test_nearest_replays_the_demo_whose_video_it_is_shown(pour):
    policy = NearestNeighbourPolicy(pour, task="pour", image_size=SIZE)
    with h5py.File(pour, "r") as f:
        videos = [f[f"data/train/demo_{i}/human/images"][()] for i in range(3)]
        actions = [f[f"data/train/demo_{i}/robot/actions"][()] for i in range(3)]
    rate = HUMAN_RATE["pour"]
    for demo in (2, 0):
        policy.reset(videos[demo], {})
        assert policy.demo == demo and policy.distance == pytest.approx(0.0, abs=1e-5)
        replay = np.stack([policy.act({}) for _ in range(200)])
        expected = [actions[demo][min(199, round((n + 1) * rate))] for n in range(200)]
        np.testing.assert_array_equal(replay, np.stack(expected))
    # a video close to a demo's (brightened, noisy) still finds that demo
    noisy = np.clip(
        videos[1].astype(int) + 20 + np.random.default_rng(0).integers(-30, 30, videos[1].shape),
        0,
        255,
    )  # noqa: E501
    policy.reset(noisy.astype(np.uint8), {})
    assert policy.demo == 1 and policy.distance > 0


def test_the_index_is_built_once_and_embeds_as_the_videos_do(pour):
    first = index(pour, "train")
    assert index(pour, "train") is first  # cached: one read of the file per process
    assert first.embeddings.shape == (3, 16 * 16 * 16) and first.actions.shape == (3, 200, 16)
    with h5py.File(pour, "r") as f:
        video = f["data/train/demo_1/human/images"][()]
    np.testing.assert_allclose(first.embeddings[1], embed(video), atol=1e-6)
    assert np.linalg.norm(embed(video)) == pytest.approx(1.0)
    val = NearestNeighbourPolicy(pour, split="val")
    assert val.index.embeddings.shape[0] == 1 and val.index is not first
    with pytest.raises(ValueError, match="T >= 16"):
        embed(video[:10])


def test_nearest_refuses_a_dataset_of_another_task_or_size(pour, place, tmp_path):
    with pytest.raises(ValueError, match="holds 'place' demos but the env's task is 'pour'"):
        NearestNeighbourPolicy(place, task="pour")
    env = SimpleNamespace(unwrapped=SimpleNamespace(task="pour", image_size=64))
    with pytest.raises(ValueError, match="32 px videos but the env renders 64 px"):
        make_policy("nearest", env, [pour])
    with pytest.raises(ValueError, match="one dataset file"):
        make_policy("nearest", env, [pour, place])
    env.unwrapped.image_size = SIZE
    policy = make_policy("nearest", env, [pour], {"split": "val"})
    assert policy.index.split == "val"
    with pytest.raises(ValueError, match=r"\(T, 32, 32, 3\) video"):
        policy.reset(np.zeros((200, 16, 16, 3), np.uint8), {})
    with pytest.raises(FileNotFoundError, match="baxter-imitate generate"):
        NearestNeighbourPolicy(tmp_path / "none.h5")
