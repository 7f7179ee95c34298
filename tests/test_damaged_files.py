"""Damaged input files fail where they are opened, with a message naming the file and the fix.

Each test writes a small valid file with the project's own code (a synthetic dataset, a tiny
checkpoint, a shipped set, an evaluation folder), then damages a copy the way a crash, a full
disk or a bad copy does: bytes overwritten in the middle, the end cut off, garbage.
"""

from __future__ import annotations

import json
import re
import shutil

import h5py
import numpy as np
import pytest
import torch
from synthetic import write_parts, write_synthetic
from torch import nn
from torch.utils.data import DataLoader

from baxter_imitate.cli import main
from baxter_imitate.data import dataset
from baxter_imitate.data.dataset import DatasetError
from baxter_imitate.data.demo_cache import DemoCache
from baxter_imitate.data.loaders import InverseModelDataset
from baxter_imitate.evaluation.runner import EvalSettings, _finished, evaluate
from baxter_imitate.learning import shipped
from baxter_imitate.learning.checkpoint import (
    FORMAT,
    CheckpointError,
    export_safetensors,
    file_sha256,
    load_checkpoint,
    save_checkpoint,
)

SIZE = 16
COUNTS = {"train": 1, "val": 1, "test": 0}


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    return write_synthetic(tmp_path_factory.mktemp("good"), COUNTS, SIZE)


def _command(path) -> str:
    return (
        f"delete it and regenerate it with `baxter-imitate generate --task pour --out {path} "
        f"--n-train 1 --n-val 1 --n-test 0 --image-size {SIZE} --seed 0`"
    )


def _overwrite(src, dst, offset: int, junk: bytes = b"XXXX"):
    data = bytearray(src.read_bytes())
    data[offset : offset + len(junk)] = junk
    dst.write_bytes(bytes(data))
    return dst


# ---------------------------------------------------------------------------- datasets
@pytest.mark.parametrize("nth", [0, 2], ids=["root-group", "demo-group"])
def test_a_damaged_symbol_table_fails_at_open_with_the_command_that_remakes_it(good, tmp_path, nth):
    # the nth symbol table node (signature "SNOD"): the root group's, then a demo group's
    offsets = [m.start() for m in re.finditer(b"SNOD", good.read_bytes())]
    bad = _overwrite(good, tmp_path / "bad.h5", offsets[nth])
    with pytest.raises(DatasetError) as caught:
        dataset.open_dataset(bad)
    message = str(caught.value)
    assert message.startswith(f"{bad} is damaged")
    assert "bad symbol table node signature" in message and _command(bad) in message
    assert isinstance(caught.value.__cause__, RuntimeError | KeyError | OSError)
    with pytest.raises(DatasetError, match="bad symbol table node signature"):
        InverseModelDataset(bad)  # the loaders open through open_dataset


def test_a_truncated_an_empty_and_a_foreign_file_say_so(good, tmp_path):
    cut = tmp_path / "cut.h5"
    cut.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(DatasetError) as caught:
        dataset.open_dataset(cut)
    half, whole = good.stat().st_size // 2, good.stat().st_size
    assert str(caught.value).startswith(f"{cut} is truncated ({half} of its {whole} bytes)")
    # its settings are past the cut: the command is named, not spelled out
    assert f"delete it and rerun the `baxter-imitate generate --task ... --out {cut}`" in str(
        caught.value
    )
    empty = tmp_path / "empty.h5"
    empty.write_bytes(b"")
    with pytest.raises(DatasetError, match=f"^{empty} is empty"):
        dataset.open_dataset(empty)
    text = tmp_path / "notes.h5"
    text.write_text("not a dataset\n" * 100)
    with pytest.raises(DatasetError, match=f"^{text} is not an HDF5 file"):
        dataset.open_dataset(text)


def test_a_missing_name_is_not_called_damage(good):
    with pytest.raises(KeyError, match="doesn't exist"):  # the caller's mistake, as h5py says
        with dataset.open_dataset(good) as f:
            f["data/dev"]


def _damage_frame(good, bad, frame: int):
    """Overwrite the middle of frame ``frame``'s compressed chunk of train demo_0's robot video."""
    with h5py.File(good, "r") as f:
        chunk = f["data/train/demo_0/robot/images"].id.get_chunk_info(frame)
    return _overwrite(good, bad, chunk.byte_offset + chunk.size // 2, b"\xde\xad\xbe\xef" * 8)


def test_damaged_image_data_met_mid_training_names_the_file_the_sample_and_the_fix(good, tmp_path):
    bad = _damage_frame(good, tmp_path / "bad.h5", 5)
    data = InverseModelDataset(bad, augment=False)  # opens: h5py reads chunks lazily
    data[3]  # frames 3 and 4: untouched
    with pytest.raises(DatasetError) as caught:
        data[4]
    message = str(caught.value)
    assert message.startswith(f"{bad} is damaged (corrupt HDF5 data: ")
    assert "found reading train/demo_0 step 4" in message and _command(bad) in message
    assert isinstance(caught.value.__cause__, OSError)
    data.close()
    # a DataLoader worker reopens the file: the main process gets the same message back
    with pytest.raises(DatasetError) as in_worker:
        for _ in DataLoader(data, batch_size=8, num_workers=1):
            pass
    assert "Traceback" in str(in_worker.value)  # torch's wrapping
    assert str(dataset.without_worker_traceback(in_worker.value)).startswith(
        f"{bad} is damaged (corrupt HDF5 data: "
    )


def test_the_cli_prints_the_message_not_a_traceback(good, tmp_path, capsys):
    bad = _overwrite(good, tmp_path / "bad.h5", good.read_bytes().find(b"SNOD"))
    assert main(["dataset", "info", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"baxter-imitate dataset: error: {bad} is damaged")
    assert _command(bad) in err
    args = ["train", "inverse-model", "--data", str(bad), "--out", str(tmp_path / "run"),
            "--image-size", str(SIZE), "--no-progress"]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"baxter-imitate train: error: {bad} is damaged")
    assert "Traceback" not in err


def test_a_damaged_part_of_an_interrupted_run_names_the_part(tmp_path):
    out, parts, settings = write_parts(tmp_path, COUNTS, SIZE)
    part = parts / "val" / "demo_0.h5"
    part.write_bytes(part.read_bytes()[:1000])
    with pytest.raises(DatasetError, match=f"^{part} .*cannot be read.*delete it and rerun"):
        dataset._consolidate(out, parts, settings)


# ---------------------------------------------------------------------------- checkpoints
class _Tiny(nn.Module):
    kind = "toy"

    def __init__(self):
        super().__init__()
        self.layer = nn.Linear(32, 32)

    def config_dict(self):
        return {"image_size": SIZE}


@pytest.fixture
def checkpoint(tmp_path):
    model = _Tiny()
    return save_checkpoint(tmp_path / "run" / "best.pt", model, {}, 1, 0.5, [], {}), model


def test_a_checkpoint_with_changed_bytes_is_refused_not_loaded_as_other_weights(checkpoint):
    path, model = checkpoint
    weights = model.layer.weight.detach().numpy().tobytes()
    offset = path.read_bytes().find(weights) + len(weights) // 2
    _overwrite(path, path, offset, b"\xde\xad\xbe\xef")
    with pytest.raises(CheckpointError) as caught:
        load_checkpoint(path)  # torch.load alone returns the changed weights
    message = str(caught.value)
    assert message.startswith(f"{path} cannot be read as a checkpoint: it is damaged (its bytes")
    assert "retrain it with `baxter-imitate train" in message


def test_truncated_garbage_and_foreign_checkpoints_say_what_they_are(checkpoint, tmp_path):
    path, _ = checkpoint
    cases = {
        "torn.pt": (path.read_bytes()[:300], "is truncated or damaged: its zip directory"),
        "junk.pt": (np.random.default_rng(0).bytes(3000), "is not a file that torch.save writes"),
        "empty.pt": (b"", "is empty"),
    }
    for name, (content, says) in cases.items():
        bad = tmp_path / name
        bad.write_bytes(content)
        with pytest.raises(CheckpointError) as caught:
            load_checkpoint(bad)
        assert str(caught.value).startswith(f"{bad} cannot be read as a checkpoint: it {says}")
        assert "retrain it" in str(caught.value) and caught.value.__cause__ is not None
    pickled = tmp_path / "module.pt"
    torch.save(nn.Linear(2, 2), pickled)
    with pytest.raises(CheckpointError, match="holds pickled Python objects.*not a baxter-imi"):
        load_checkpoint(pickled)
    partial = tmp_path / "partial.pt"
    torch.save({"format": FORMAT, "format_version": 1}, partial)
    with pytest.raises(CheckpointError, match=f"^{partial} is damaged: it has no 'kind' entry"):
        load_checkpoint(partial)


def test_eval_prints_a_damaged_checkpoints_message(checkpoint, tmp_path, capsys):
    path, _ = checkpoint
    torn = tmp_path / "torn.pt"
    torn.write_bytes(path.read_bytes()[:300])
    args = ["eval", "--policy", "end_to_end", "--checkpoint", str(torn), "--task", "pour",
            "--episodes", "1", "--image-size", str(SIZE), "--out", str(tmp_path / "ev"),
            "--no-progress"]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"baxter-imitate eval: error: {torn} cannot be read as a checkpoint")
    assert "Traceback" not in err


# ---------------------------------------------------------------------------- shipped weights
@pytest.fixture
def shipped_set(checkpoint, tmp_path, monkeypatch):
    """A one-file shipped set ``tiny`` under a temporary weights root."""
    folder = tmp_path / "weights" / "tiny"
    target = export_safetensors(load_checkpoint(checkpoint[0]), folder / "toy.safetensors")
    entry = {"file": target.name, "kind": "toy", "sha256": file_sha256(target),
             "bytes": target.stat().st_size}  # fmt: skip
    (folder / shipped.MANIFEST).write_text(json.dumps({"files": [entry]}))
    monkeypatch.setattr(shipped, "weights_root", lambda: tmp_path / "weights")
    return target


def test_a_shipped_file_that_does_not_match_its_manifest_says_reinstall(shipped_set):
    target, reinstall = shipped_set, "reinstall it (`pip install --force-reinstall baxter-imitate"
    assert shipped.expand_checkpoints(["shipped:tiny"]) == [str(target)]
    whole = target.read_bytes()
    _overwrite(target, target, len(whole) - 64, b"\xde\xad\xbe\xef")  # a weight's bytes
    load_checkpoint(target)  # safetensors has no checksum: it loads changed weights
    with pytest.raises(CheckpointError) as caught:
        shipped.expand_checkpoints(["shipped:tiny"])
    assert str(caught.value).startswith(f"{target} is damaged or was changed (sha256 ")
    assert reinstall in str(caught.value)
    target.write_bytes(whole[:300])
    with pytest.raises(CheckpointError, match=f"^{target} is truncated .*reinstall it"):
        shipped.expand_checkpoints(["shipped:tiny"])
    with pytest.raises(CheckpointError, match="cannot be read as safetensors.*reinstall it"):
        load_checkpoint(target)  # a shipped file named by its path: reinstall, too
    target.unlink()
    with pytest.raises(CheckpointError, match=f"^{target}, listed in .* is missing"):
        shipped.expand_checkpoints(["shipped:tiny"])
    manifest = target.parent / shipped.MANIFEST
    manifest.write_bytes(b"\xff\xfe{ garbage")
    with pytest.raises(CheckpointError, match=f"^{manifest} is damaged.*reinstall it"):
        shipped.expand_checkpoints(["shipped:tiny"])


# ---------------------------------------------------------------------------- evaluation
def test_a_damaged_settings_json_names_itself_and_what_to_do(tmp_path):
    settings = EvalSettings(policy="hold_still", task="place", episodes=1, image_size=SIZE)
    marker = tmp_path / "settings.json"
    for garbage in (b'{"policy": "hold_st', b"\xff\x00\x13", b"[1, 2]"):
        marker.write_bytes(garbage)
        with pytest.raises(ValueError) as caught:
            evaluate(settings, tmp_path, progress=False, log=None)
        assert str(caught.value).startswith(f"{marker} is damaged (not the JSON object")
        assert "delete it and rerun" in str(caught.value)


def test_damaged_lines_of_episodes_jsonl_are_run_again(tmp_path):
    journal = tmp_path / "episodes.jsonl"
    good = json.dumps({"index": 3, "flags": {}})
    journal.write_bytes(
        b"\n".join([good.encode(), b"\xff\xfe\x00garbage", b"[1, 2]", b'{"seed": 1}', b'{"ind'])
    )
    assert list(_finished(journal)) == [3]


# ---------------------------------------------------------------------------- demo cache
def test_a_damaged_demo_cache_entry_is_never_an_error(tmp_path):
    cache = DemoCache(tmp_path)
    key = DemoCache.key("{}", 1, 8, 1)
    video = np.random.default_rng(0).integers(0, 50, (4, 8, 8, 3), dtype=np.uint8)
    path = cache.put(key, video)
    whole = path.read_bytes()
    for offset in range(0, len(whole), 5):  # some raise zlib.error, NotImplementedError, ...
        _overwrite(path, path, offset, b"\xde\xad\xbe")
        got = cache.get(key)
        assert got is None or got.tobytes() == video.tobytes()
        path.write_bytes(whole)
    shutil.rmtree(tmp_path / path.parent.name)
    assert cache.get(key) is None
