"""The training loop, checkpoints and resume, on a toy model and a synthetic dataset file."""

from __future__ import annotations

import dataclasses

import pytest
import torch
from synthetic import write_synthetic
from torch import nn

from baxter_imitate.data.loaders import InverseModelDataset
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint
from baxter_imitate.learning.model import LinearDecay, TrainableModel
from baxter_imitate.learning.trainer import TrainOptions, train

SIZE = 16


@dataclasses.dataclass(frozen=True)
class ToyConfig:
    image_size: int = SIZE
    epochs: int = 3
    batch_size: int = 8
    width: int = 4
    lr: float = 1e-2


class Toy(TrainableModel):
    kind = "toy"
    config_class = ToyConfig
    val_metric = "loss"

    def __init__(self, config):
        super().__init__(config)
        self.net = nn.Sequential(
            nn.Conv2d(6, config.width, 3, 2), nn.ReLU(), nn.Dropout(0.2),
            nn.AdaptiveAvgPool2d(1), nn.Flatten(), nn.Linear(config.width, 16),
        )  # fmt: skip

    def make_dataset(self, path, split):
        return InverseModelDataset(path, split)

    def configure_optimizers(self):
        return {"model": torch.optim.Adam(self.parameters(), lr=self.config.lr)}

    def train_step(self, batch, optimizers):
        loss = nn.functional.mse_loss(self.net(batch["input"]), batch["target"])
        optimizers["model"].zero_grad()
        loss.backward()
        optimizers["model"].step()
        return {"loss": float(loss.detach())}

    def val_step(self, batch):
        return {"loss": float(nn.functional.mse_loss(self.net(batch["input"]), batch["target"]))}


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("d"), {"train": 2, "val": 1, "test": 0}, SIZE)


def _options(data, out, **kw):
    return TrainOptions(data=data, out=out, threads=1, steps_per_epoch=4, val_batches=2,
                        progress=False, log=None, **kw)  # fmt: skip


def _weights(path):
    return load_checkpoint(path).model


def test_a_run_writes_logs_curves_and_checkpoints(data, tmp_path):
    summary = train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "run"))
    run = tmp_path / "run"
    assert summary["epochs"] == 2 and summary["resumed_from"] == 0
    for name in ("run.json", "metrics.csv", "last.pt", "best.pt", "curves.png"):
        assert (run / name).exists(), name
    rows = (run / "metrics.csv").read_text().splitlines()
    assert rows[0].startswith("epoch,seconds,train_loss,val_loss") and len(rows) == 3
    ckpt = load_checkpoint(run / "last.pt", kind="toy", image_size=SIZE)
    assert ckpt.epoch == 2 and ckpt.dataset["image_size"] == SIZE
    assert set(ckpt.versions) == {"baxter_imitate", "mujoco", "torch"}
    model = ckpt.build(Toy)
    assert not model.training
    # torch.load(weights_only=True) reads it: no pickled code
    raw = torch.load(run / "last.pt", weights_only=True)
    assert raw["kind"] == "toy"


def test_keep_epochs_keeps_every_epochs_checkpoint(data, tmp_path):
    run = tmp_path / "run"
    train(Toy, ToyConfig(epochs=3), _options(data, run, keep_epochs=True))
    kept = sorted(p.name for p in run.glob("epoch_*.pt"))
    assert kept == ["epoch_001.pt", "epoch_002.pt", "epoch_003.pt"]
    assert [load_checkpoint(run / name).epoch for name in kept] == [1, 2, 3]
    last, third = _weights(run / "last.pt"), _weights(run / "epoch_003.pt")
    first = _weights(run / "epoch_001.pt")
    assert all(torch.equal(last[k], third[k]) for k in last)
    assert not all(torch.equal(last[k], first[k]) for k in last)
    # without the option only last.pt and best.pt are written
    train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "plain"))
    assert not list((tmp_path / "plain").glob("epoch_*.pt"))


def test_same_seed_same_weights_and_another_seed_differs(data, tmp_path):
    a = train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "a", seed=3))
    b = train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "b", seed=3))
    c = train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "c", seed=4))
    wa, wb, wc = (_weights(tmp_path / x / "last.pt") for x in "abc")
    assert all(torch.equal(wa[k], wb[k]) for k in wa)
    assert not all(torch.equal(wa[k], wc[k]) for k in wa)
    assert a["history"][-1]["val_loss"] == b["history"][-1]["val_loss"]
    assert c["epochs"] == 2


def test_an_interrupted_run_resumes_and_ends_where_an_uninterrupted_one_does(data, tmp_path):
    train(Toy, ToyConfig(), _options(data, tmp_path / "whole"))

    calls = {"n": 0}
    original = Toy.train_step

    def dies_in_epoch_two(self, batch, optimizers):
        calls["n"] += 1
        if calls["n"] == 6:  # the second step of epoch 2 (4 steps an epoch)
            raise KeyboardInterrupt
        return original(self, batch, optimizers)

    Toy.train_step = dies_in_epoch_two
    try:
        with pytest.raises(KeyboardInterrupt):
            train(Toy, ToyConfig(), _options(data, tmp_path / "cut"))
    finally:
        Toy.train_step = original
    assert load_checkpoint(tmp_path / "cut" / "last.pt").epoch == 1
    summary = train(Toy, ToyConfig(), _options(data, tmp_path / "cut"))
    assert summary["resumed_from"] == 1 and summary["epochs"] == 3
    whole, cut = _weights(tmp_path / "whole" / "last.pt"), _weights(tmp_path / "cut" / "last.pt")
    assert all(torch.equal(whole[k], cut[k]) for k in whole)


def test_a_finished_run_extended_by_epochs_ends_where_a_longer_run_does(data, tmp_path):
    train(Toy, ToyConfig(epochs=3), _options(data, tmp_path / "whole"))
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "short"))
    messages = []
    options = dataclasses.replace(_options(data, tmp_path / "short"), log=messages.append)
    summary = train(Toy, ToyConfig(epochs=3), options)
    assert summary["resumed_from"] == 1 and summary["epochs"] == 3
    assert "after epoch 1 of 3 (extended from 1)" in messages[0]
    whole, extended = (_weights(tmp_path / x / "last.pt") for x in ("whole", "short"))
    assert all(torch.equal(whole[k], extended[k]) for k in whole)
    with pytest.raises(CheckpointError, match="already trained 3 epochs; --epochs 2 asks"):
        train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "short"))


@dataclasses.dataclass(frozen=True)
class DecayConfig(ToyConfig):
    decay_epochs: int = 1


class DecayToy(LinearDecay, Toy):
    config_class = DecayConfig


def test_an_extension_that_changes_a_trained_epochs_learning_rate_is_refused(data, tmp_path):
    # 2 epochs, the last at half the rate: as a 3-epoch run, epoch 2 would have run at full
    train(DecayToy, DecayConfig(epochs=2), _options(data, tmp_path / "run"))
    with pytest.raises(CheckpointError, match="learning rate of epoch 2.*--init"):
        train(DecayToy, DecayConfig(epochs=3), _options(data, tmp_path / "run"))


def test_resume_refuses_another_configuration_or_kind(data, tmp_path):
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "run"))
    with pytest.raises(CheckpointError, match="width: run 4, asked 5"):
        train(Toy, ToyConfig(epochs=1, width=5), _options(data, tmp_path / "run"))

    class Other(Toy):
        kind = "other"

    with pytest.raises(CheckpointError, match="'toy' run; this command trains a 'other'"):
        train(Other, ToyConfig(epochs=1), _options(data, tmp_path / "run"))


def test_resume_refuses_another_seed_or_epoch_size_and_says_another_thread_count(data, tmp_path):
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "run", seed=3))
    with pytest.raises(
        CheckpointError, match="started with --seed 3; this command asks for --seed 4"
    ):
        train(Toy, ToyConfig(epochs=2), _options(data, tmp_path / "run", seed=4))
    options = dataclasses.replace(_options(data, tmp_path / "run", seed=3), steps_per_epoch=2)
    with pytest.raises(CheckpointError, match="--steps-per-epoch 4; this command asks for "
                       "--steps-per-epoch 2"):  # fmt: skip
        train(Toy, ToyConfig(epochs=2), options)
    assert load_checkpoint(tmp_path / "run" / "last.pt").epoch == 1  # nothing trained
    messages = []
    options = dataclasses.replace(
        _options(data, tmp_path / "run", seed=3), threads=2, log=messages.append
    )
    try:
        assert train(Toy, ToyConfig(epochs=2), options)["epochs"] == 2
    finally:
        torch.set_num_threads(1)
    assert any("resuming with 2 threads where the run trained with 1" in m for m in messages)


class _Tagged(torch.utils.data.Dataset):
    """A file's samples, each tagged with the file's task (which file a draw came from)."""

    def __init__(self, inner, task):
        self.inner, self.task = inner, task

    def __len__(self):
        return len(self.inner)

    def __getitem__(self, i):
        return {**self.inner[i], "task": self.task}


class TaskCounting(Toy):
    """The toy, counting the tasks of the samples it trains on."""

    seen: list = []

    def make_dataset(self, path, split):
        import h5py

        with h5py.File(path) as f:
            task = str(f.attrs["task"])
        return _Tagged(super().make_dataset(path, split), task)

    def train_step(self, batch, optimizers):
        TaskCounting.seen += list(batch.pop("task"))
        return super().train_step(batch, optimizers)


@pytest.fixture(scope="module")
def two_tasks(tmp_path_factory):
    """A long task (4 train demos) and a short one (1): 80% and 20% of the samples."""
    root = tmp_path_factory.mktemp("tasks")
    counts = {"pour": {"train": 4, "val": 1, "test": 0}, "place": {"train": 1, "val": 1, "test": 0}}
    return [write_synthetic(root / t, c, SIZE, task=t, seed=i)
            for i, (t, c) in enumerate(counts.items())]  # fmt: skip


@pytest.mark.parametrize("balance", [False, True])
def test_several_tasks_train_together_each_recorded_and_evenly_sampled_if_asked(
    two_tasks, tmp_path, balance
):
    TaskCounting.seen = []
    options = dataclasses.replace(
        _options(two_tasks, tmp_path / "run", balance_tasks=balance), steps_per_epoch=25
    )
    train(TaskCounting, ToyConfig(epochs=1), options)
    share = TaskCounting.seen.count("place") / len(TaskCounting.seen)
    assert set(TaskCounting.seen) == {"pour", "place"} and len(TaskCounting.seen) == 200
    # a plain shuffle follows the samples (place 20%); balanced, each task about half
    assert 0.4 < share < 0.6 if balance else share < 0.3
    ckpt = load_checkpoint(tmp_path / "run" / "last.pt")
    assert ckpt.dataset["task"] == "pour+place"
    assert [f["task"] for f in ckpt.dataset["files"]] == ["pour", "place"]
    assert ckpt.dataset["task_sampling"] == ("even" if balance else "proportional")
    # the draws come from the run's seeded generator: the same run, the same draws
    first, TaskCounting.seen = TaskCounting.seen, []
    train(TaskCounting, ToyConfig(epochs=1), dataclasses.replace(options, out=tmp_path / "b"))
    assert TaskCounting.seen == first
    # a resumed run must keep its sampling
    with pytest.raises(CheckpointError, match="task_sampling"):
        train(TaskCounting, ToyConfig(epochs=2),
              dataclasses.replace(options, balance_tasks=not balance))  # fmt: skip


def test_a_tasks_clean_and_off_path_files_record_the_task_once(data, tmp_path):
    import json

    off_path = write_synthetic(tmp_path / "noise", {"train": 2, "val": 1, "test": 0}, SIZE, seed=1)
    run = tmp_path / "run"
    train(Toy, ToyConfig(epochs=1), _options([data, off_path], run))
    ckpt = load_checkpoint(run / "last.pt")
    assert ckpt.dataset["task"] == "pour"
    assert [f["task"] for f in ckpt.dataset["files"]] == ["pour", "pour"]
    # a run recorded before (a task named once per file, "pour+pour") still resumes
    payload = torch.load(run / "last.pt", weights_only=False)
    payload["dataset"] = json.dumps({**json.loads(payload["dataset"]), "task": "pour+pour"})
    torch.save(payload, run / "last.pt")
    summary = train(Toy, ToyConfig(epochs=2), _options([data, off_path], run))
    assert summary["resumed_from"] == 1 and summary["epochs"] == 2


def test_balancing_one_task_is_a_plain_shuffle(data, tmp_path):
    messages = []
    options = dataclasses.replace(
        _options(data, tmp_path / "even", balance_tasks=True), log=messages.append
    )
    train(Toy, ToyConfig(epochs=1), options)
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "plain"))
    even, plain = _weights(tmp_path / "even" / "last.pt"), _weights(tmp_path / "plain" / "last.pt")
    assert all(torch.equal(even[k], plain[k]) for k in even)
    assert any("holds one task (pour): a plain shuffle" in m for m in messages)


def test_bad_inputs_fail_before_any_work(data, tmp_path):
    with pytest.raises(FileNotFoundError, match="baxter-imitate generate"):
        train(Toy, ToyConfig(), _options(tmp_path / "none.h5", tmp_path / "x"))
    with pytest.raises(ValueError, match="holds 16x16 images.*--image-size 16"):
        train(Toy, ToyConfig(image_size=32), _options(data, tmp_path / "x"))
    empty = write_synthetic(tmp_path / "e", {"train": 1, "val": 0, "test": 0}, SIZE)
    with pytest.raises(ValueError, match="val split .* has no samples"):
        train(Toy, ToyConfig(), _options(empty, tmp_path / "y"))
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_checkpoints_of_the_wrong_kind_size_or_bytes_are_refused(data, tmp_path):
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "run"))
    last = tmp_path / "run" / "last.pt"
    with pytest.raises(CheckpointError, match="'toy' checkpoint where a 'goal_generator'"):
        load_checkpoint(last, kind="goal_generator")
    with pytest.raises(CheckpointError, match="trained on 16x16 images, not 64x64"):
        load_checkpoint(last, image_size=64)
    torn = tmp_path / "torn.pt"
    torn.write_bytes(last.read_bytes()[:500])
    with pytest.raises(CheckpointError, match="cannot be read"):
        load_checkpoint(torn)
    with pytest.raises(CheckpointError, match="no checkpoint"):
        load_checkpoint(tmp_path / "nothing.pt")


def test_a_safetensors_export_loads_as_the_same_model_and_is_checked(data, tmp_path):
    from baxter_imitate.learning.checkpoint import export_safetensors

    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "run"))
    ckpt = load_checkpoint(tmp_path / "run" / "best.pt")
    shipped = export_safetensors(ckpt, tmp_path / "toy.safetensors")
    loaded = load_checkpoint(shipped, kind="toy", image_size=SIZE)
    assert loaded.config == ckpt.config and loaded.optimizers == {}
    a, b = ckpt.build(Toy), loaded.build(Toy)
    x = torch.zeros(1, 6, SIZE, SIZE)
    assert torch.equal(a.net(x), b.net(x))
    with pytest.raises(CheckpointError, match="where a 'inverse_model' one is needed"):
        load_checkpoint(shipped, kind="inverse_model")
    torn = tmp_path / "torn.safetensors"
    torn.write_bytes(shipped.read_bytes()[:300])
    with pytest.raises(CheckpointError, match="cannot be read as safetensors"):
        load_checkpoint(torn)


def test_init_starts_a_new_run_from_another_checkpoints_weights(data, tmp_path):
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "a", seed=1))
    source = tmp_path / "a" / "last.pt"
    # lr 0: the new run's weights stay those it started from, whatever its own seed
    summary = train(Toy, ToyConfig(epochs=1, lr=0.0), _options(data, tmp_path / "b", seed=9,
                                                                init=source))  # fmt: skip
    assert summary["resumed_from"] == 0 and summary["epochs"] == 1
    wa, wb = _weights(source), _weights(tmp_path / "b" / "last.pt")
    assert all(torch.equal(wa[k], wb[k]) for k in wa)
    import json

    from baxter_imitate.learning.checkpoint import file_sha256

    run = json.loads((tmp_path / "b" / "run.json").read_text())
    assert run["init"] == {"path": str(source), "sha256": file_sha256(source)}
    fresh = train(Toy, ToyConfig(epochs=1, lr=0.0), _options(data, tmp_path / "c", seed=9))
    assert fresh["history"][-1]["val_loss"] != summary["history"][-1]["val_loss"]


def test_init_refuses_another_architecture_or_kind(data, tmp_path):
    train(Toy, ToyConfig(epochs=1), _options(data, tmp_path / "a"))
    source = tmp_path / "a" / "last.pt"
    with pytest.raises(CheckpointError, match="do not fit this toy.*same architecture"):
        train(Toy, ToyConfig(epochs=1, width=8), _options(data, tmp_path / "b", init=source))

    class Other(Toy):
        kind = "other"

    with pytest.raises(CheckpointError, match="toy"):
        train(Other, ToyConfig(epochs=1), _options(data, tmp_path / "c", init=source))
