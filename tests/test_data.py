"""The PyTorch datasets: shapes, value ranges, targets, crops and jitter, workers, errors.

They read a synthetic file in the generator's format (noise images, so a crop's offset can be
recovered exactly), written through the generator's own writer; ``test_dataset.py`` checks
the generated data itself.
"""

from __future__ import annotations

import pickle

import cv2
import h5py
import numpy as np
import pytest
import torch
from synthetic import write_synthetic
from torch.utils.data import DataLoader

from baxter_imitate.data import loaders as data
from baxter_imitate.data.dataset import DatasetError
from baxter_imitate.data.loaders import (
    EndToEndDataset,
    GoalGeneratorDataset,
    InverseModelDataset,
)

SIZE = 32
N_DEMOS = {"train": 2, "val": 1, "test": 1}


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("data"), N_DEMOS, SIZE)


def _stored(path, split="train", demo=0):
    with h5py.File(path, "r") as f:
        g = f["data"][split][f"demo_{demo}"]
        return g["human/images"][()], g["robot/images"][()], Vectors(g)


class Vectors:
    """A stored demo's observations and action labels."""

    def __init__(self, group):
        self.agent_pos = group["robot/agent_pos"][()]
        self.actions = group["robot/actions"][()]


def _as_uint8(x: torch.Tensor) -> np.ndarray:
    return data.to_images(x)


def _find_crop(big: np.ndarray, crop: np.ndarray) -> tuple[int, int]:
    """The unique offset of ``crop`` in ``big`` (noise images: exactly one matches)."""
    side = crop.shape[0]
    hits = [
        (y, x)
        for y in range(big.shape[0] - side + 1)
        for x in range(big.shape[1] - side + 1)
        if np.array_equal(big[y : y + side, x : x + side], crop)
    ]
    assert len(hits) == 1, hits
    return hits[0]


def test_conversion_round_trip():
    images = np.random.default_rng(1).integers(0, 256, (3, 8, 8, 3), dtype=np.uint8)
    x = data.to_tensor(images)
    assert x.shape == (9, 8, 8) and x.dtype == torch.float32
    assert x.min() >= -1 and x.max() <= 1
    np.testing.assert_array_equal(data.to_images(x), images)
    assert float(data.to_tensor(np.zeros((1, 1, 1, 3), np.uint8)).min()) == -1.0
    assert float(data.to_tensor(np.full((1, 1, 1, 3), 255, np.uint8)).max()) == 1.0


# ---------------------------------------------------------------------------- goal generator
def test_goal_generator_items_without_jitter(path):
    d = GoalGeneratorDataset(path, "val")
    assert not d.augment and len(d) == 1 * (200 - 10)
    human, robot, vec = _stored(path, "val")
    item = d[57]  # demo 0, t = 57
    assert int(item["t"]) == 57 and int(item["demo"]) == 0
    for key, shape in {"human_t": 3, "human_tk": 3, "robot_t": 3, "target": 3, "input": 9}.items():
        assert item[key].shape == (shape, SIZE, SIZE) and item[key].dtype == torch.float32
        assert item[key].min() >= -1 and item[key].max() <= 1
    np.testing.assert_array_equal(_as_uint8(item["human_t"])[0], human[57])
    np.testing.assert_array_equal(_as_uint8(item["human_tk"])[0], human[67])
    np.testing.assert_array_equal(_as_uint8(item["robot_t"])[0], robot[57])
    np.testing.assert_array_equal(_as_uint8(item["target"])[0], robot[67])
    assert torch.equal(
        item["input"], torch.cat([item["human_t"], item["robot_t"], item["human_tk"]])
    )
    np.testing.assert_array_equal(item["agent_pos_t"].numpy(), vec.agent_pos[57])
    assert d.in_channels == 9


def test_goal_generator_jitter_is_one_crop_for_every_image(path):
    torch.manual_seed(0)
    d = GoalGeneratorDataset(path, "train", human_context=1)
    assert d.augment
    human, robot, _ = _stored(path, "train", 1)
    big = round(SIZE * 140 / 128)
    offsets = set()
    for i in (190 + 20, 190 + 100, 190 + 100, 190 + 189):  # demo 1
        item = d[i]
        t = int(item["t"])
        frames = {
            "human_t": [human[max(t - 1, 0)], human[t], human[t + 1]],
            "human_tk": [human[t + 9], human[t + 10], human[min(t + 11, 199)]],
            "robot_t": [robot[t]],
            "target": [robot[t + 10]],
        }
        found = set()
        for key, sources in frames.items():
            out = _as_uint8(item[key])
            assert out.shape == (len(sources), SIZE, SIZE, 3)
            for src, crop in zip(sources, out, strict=True):
                resized = cv2.resize(src, (big, big), interpolation=cv2.INTER_LINEAR)
                found.add(_find_crop(resized, crop))
        assert len(found) == 1  # the same crop for all ten images
        offsets |= found
    assert len(offsets) > 1  # and a new one per sample
    assert d.in_channels == 3 * 7 and d[0]["input"].shape == (21, SIZE, SIZE)


def test_goal_generator_context_is_clipped_at_the_ends(path):
    d = GoalGeneratorDataset(path, "test", k=10, human_context=2)
    human, _, _ = _stored(path, "test")
    first = _as_uint8(d[0]["human_t"])
    for j, t in enumerate([0, 0, 0, 1, 2]):
        np.testing.assert_array_equal(first[j], human[t])
    last = _as_uint8(d[len(d) - 1]["human_tk"])  # t + k = 199
    for j, t in enumerate([197, 198, 199, 199, 199]):
        np.testing.assert_array_equal(last[j], human[t])


# ---------------------------------------------------------------------------- inverse model
def test_inverse_model_items_and_centre_crop(path):
    d = InverseModelDataset(path, "val")
    side = round(0.85 * SIZE)
    assert d.crop_size == side and len(d) == 199
    _, robot, vec = _stored(path, "val")
    item = d[10]
    assert item["robot_t"].shape == (3, side, side) and item["input"].shape == (6, side, side)
    lo = (SIZE - side) // 2
    np.testing.assert_array_equal(
        _as_uint8(item["robot_t"])[0], robot[10, lo : lo + side, lo : lo + side]
    )
    np.testing.assert_array_equal(
        _as_uint8(item["robot_tk"])[0], robot[11, lo : lo + side, lo : lo + side]
    )
    np.testing.assert_array_equal(item["target"].numpy(), vec.actions[11])
    np.testing.assert_array_equal(item["agent_pos_t"].numpy(), vec.agent_pos[10])
    assert item["target"].dtype == torch.float32


def test_inverse_model_random_crop_is_shared_and_varies(path):
    torch.manual_seed(3)
    d = InverseModelDataset(path, "train", k=5, with_gripper=False)
    assert len(d) == 2 * 195
    _, robot, vec = _stored(path, "train", 0)
    offsets = set()
    for _ in range(6):
        item = d[30]
        a = _find_crop(robot[30], _as_uint8(item["robot_t"])[0])
        b = _find_crop(robot[35], _as_uint8(item["robot_tk"])[0])
        assert a == b
        offsets.add(a)
        assert item["target"].shape == (14,)
        np.testing.assert_array_equal(item["target"].numpy(), vec.actions[35, :14])
    assert len(offsets) > 1
    full = InverseModelDataset(path, "train", crop=1.0)
    assert full[0]["robot_t"].shape == (3, SIZE, SIZE)


# ---------------------------------------------------------------------------- end-to-end
def test_end_to_end_items(path):
    torch.manual_seed(1)
    d = EndToEndDataset(path, "train")
    assert len(d) == 2 * 199
    human, robot, vec = _stored(path, "train", 0)
    item = d[100]
    side = round(0.85 * SIZE)
    assert item["human"].shape == (15, side, side) and item["robot_t"].shape == (3, side, side)
    assert item["input"].shape == (18, side, side)
    crops = _as_uint8(item["human"])
    offset = _find_crop(robot[100], _as_uint8(item["robot_t"])[0])
    for j, t in enumerate(range(98, 103)):
        assert _find_crop(human[t], crops[j]) == offset
    np.testing.assert_array_equal(item["target"].numpy(), vec.actions[101])
    np.testing.assert_array_equal(item["agent_pos_t"].numpy(), vec.agent_pos[100])
    ahead = EndToEndDataset(path, "train", k=10, augment=False)  # the inverse model's horizon
    assert len(ahead) == 2 * 190
    np.testing.assert_array_equal(ahead[100]["target"].numpy(), vec.actions[110])
    np.testing.assert_array_equal(ahead[100]["agent_pos_t"].numpy(), vec.agent_pos[100])


# ---------------------------------------------------------------------------- loading
@pytest.mark.parametrize("cls", [GoalGeneratorDataset, InverseModelDataset, EndToEndDataset])
def test_dataloader_with_workers(path, cls):
    d = cls(path, "train")
    assert d._file is None  # nothing opened before the first item
    loader = DataLoader(d, batch_size=8, shuffle=True, num_workers=2)
    batches = 0
    for batch in loader:
        assert batch["input"].shape[0] == batch["target"].shape[0] <= 8
        assert batch["input"].min() >= -1 and batch["input"].max() <= 1
        batches += 1
        if batches == 5:
            break
    assert batches == 5
    d[0]
    assert d._file is not None
    clone = pickle.loads(pickle.dumps(d))  # the handle is not pickled; the copy reopens
    assert clone._file is None and torch.equal(clone[3]["agent_pos_t"], d[3]["agent_pos_t"])
    d.close()


def test_errors(path, tmp_path):
    with pytest.raises(FileNotFoundError, match="no dataset file"):
        InverseModelDataset(tmp_path / "missing.h5")
    with pytest.raises(
        DatasetError, match="no split 'dev'.*train \\(2 demos\\), val \\(1 demos\\)"
    ):
        GoalGeneratorDataset(path, "dev")
    with pytest.raises(ValueError, match="k = 200 leaves no samples"):
        GoalGeneratorDataset(path, k=200)
    with pytest.raises(ValueError, match="at least 1"):
        InverseModelDataset(path, k=0)
    with pytest.raises(ValueError, match="crop"):
        InverseModelDataset(path, crop=1.5)
    with pytest.raises(IndexError):
        InverseModelDataset(path, "val")[199]
    truncated = tmp_path / "cut.h5"
    truncated.write_bytes(path.read_bytes()[:-1000])
    with pytest.raises(DatasetError, match=f"^{truncated} is truncated"):
        EndToEndDataset(truncated)
    old = tmp_path / "old.h5"
    old.write_bytes(path.read_bytes())
    with h5py.File(old, "a") as f:
        f.attrs["format_version"] = 0
    with pytest.raises(DatasetError, match="format version 0"):
        InverseModelDataset(old)
