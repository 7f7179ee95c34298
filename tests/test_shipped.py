"""Shipped weight sets: export, manifest, the recorded training command, ``shipped:`` names."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from synthetic import write_synthetic

from baxter_imitate.cli import main
from baxter_imitate.learning import shipped
from baxter_imitate.learning.checkpoint import CheckpointError, file_sha256, load_checkpoint

SIZE = 32
TINY = ["--set", "width=4", "--set", "head=[16]", "--set", "k=2", "--set", "use_state=true"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("shipped")
    data = write_synthetic(root, {"train": 2, "val": 1, "test": 0}, SIZE)
    out = root / "inv"
    args = ["train", "inverse-model", "--data", str(data), "--out", str(out), "--epochs", "1",
            "--image-size", str(SIZE), "--threads", "1", "--steps-per-epoch", "2",
            "--no-progress", *TINY]  # fmt: skip
    assert main(args) == 0
    return out


def test_export_writes_safetensors_and_a_manifest_that_names_the_command(run, tmp_path):
    manifest = shipped.export_set([run], tmp_path / "set")
    (entry,) = manifest["files"]
    target = tmp_path / "set" / entry["file"]
    assert entry["kind"] == "inverse_model" and entry["sha256"] == file_sha256(target)
    assert json.loads((tmp_path / "set" / shipped.MANIFEST).read_text()) == manifest
    assert entry["versions"]["baxter_imitate"] and entry["dataset"]["task"] == "pour"
    # the shipped file is the run's best model, weights equal
    a = load_checkpoint(run / "best.pt").model
    b = load_checkpoint(target, kind="inverse_model", image_size=SIZE).model
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_export_ships_a_kept_epoch_given_its_file(run, tmp_path):
    epochs = tmp_path / "epochs"
    data = json.loads((run / "run.json").read_text())["dataset"]["path"]
    args = ["train", "inverse-model", "--data", str(data), "--out", str(epochs), "--epochs", "2",
            "--image-size", str(SIZE), "--threads", "1", "--steps-per-epoch", "2",
            "--no-progress", "--keep-epochs", *TINY]  # fmt: skip
    assert main(args) == 0
    (entry,) = shipped.export_set([epochs / "epoch_001.pt"], tmp_path / "set")["files"]
    assert entry["epochs"] == 1 and "--set epochs=2" in entry["train_command"]
    a = load_checkpoint(epochs / "epoch_001.pt").model
    b = load_checkpoint(tmp_path / "set" / entry["file"], kind="inverse_model").model
    assert all(torch.equal(a[k], b[k]) for k in a)
    with pytest.raises(CheckpointError, match="epoch_009.pt"):
        shipped.export_set([epochs / "epoch_009.pt"], tmp_path / "missing")


def test_the_recorded_command_retrains_the_same_weights(run, tmp_path):
    manifest = shipped.export_set([run], tmp_path / "set")
    command = manifest["files"][0]["train_command"]
    assert command.startswith("baxter-imitate train inverse-model --data ")
    words = command.split()[1:]
    words[words.index("RUN")] = str(tmp_path / "again")
    assert main([*words, "--no-progress"]) == 0
    a, b = load_checkpoint(run / "best.pt").model, load_checkpoint(tmp_path / "again" / "best.pt")
    assert all(torch.equal(a[k], b.model[k]) for k in a)


def test_a_fine_tuned_run_records_the_checkpoint_it_started_from(run, tmp_path):
    out = tmp_path / "tuned"
    data = json.loads((run / "run.json").read_text())["dataset"]["path"]
    args = ["train", "inverse-model", "--data", str(data), "--out", str(out), "--epochs", "1",
            "--image-size", str(SIZE), "--threads", "1", "--steps-per-epoch", "2",
            "--no-progress", "--init", str(run / "best.pt"), *TINY]  # fmt: skip
    assert main(args) == 0
    (entry,) = shipped.export_set([out], tmp_path / "set")["files"]
    assert f"--init {run / 'best.pt'}" in entry["train_command"]
    assert entry["init"]["sha256"] == file_sha256(run / "best.pt")
    (plain,) = shipped.export_set([run], tmp_path / "plain")["files"]
    assert "--init" not in plain["train_command"] and "init" not in plain


def test_shipped_names_expand_to_the_files_of_the_set(run, tmp_path, monkeypatch):
    shipped.export_set([run], tmp_path / "weights" / "tiny-set")
    monkeypatch.setattr(shipped, "weights_root", lambda: tmp_path / "weights")
    assert shipped.shipped_sets() == ["tiny-set"]
    files = shipped.expand_checkpoints(["shipped:tiny-set", "other.pt"])
    assert files == [
        str(tmp_path / "weights" / "tiny-set" / "inverse_model.safetensors"),
        "other.pt",
    ]
    with pytest.raises(CheckpointError, match=r"no shipped weights 'nope'.*\['tiny-set'\]"):
        shipped.expand_checkpoints(["shipped:nope"])


def test_a_set_over_the_size_limit_is_refused_and_leaves_nothing(run, tmp_path):
    with pytest.raises(CheckpointError, match="over the 0.001 MB limit"):
        shipped.export_set([run], tmp_path / "set", max_megabytes=0.001)
    assert not list((tmp_path / "set").iterdir())
    with pytest.raises(CheckpointError, match="two runs are of kind .inverse_model."):
        shipped.export_set([run, run], tmp_path / "twice")
    assert not (tmp_path / "twice").exists()  # refused before anything is written


def test_a_manifest_that_extends_another_set_is_refused_with_what_to_do(run, tmp_path, monkeypatch):
    """Sets extending another (an ensemble's extra generators) were removed in 0.8.0."""
    weights = tmp_path / "weights"
    monkeypatch.setattr(shipped, "weights_root", lambda: weights)
    shipped.export_set([run], weights / "more")
    manifest_file = weights / "more" / shipped.MANIFEST
    manifest_file.write_text(json.dumps(json.loads(manifest_file.read_text()) | {"extends": "a"}))
    with pytest.raises(CheckpointError, match="extends the set 'a': sets that extend another"):
        shipped.expand_checkpoints(["shipped:more"])


SHIPPED_SETS = {"hierarchy-pour-cpu": "pour", "hierarchy-place-cpu": "place"}
UNITS = Path(__file__).resolve().parents[1] / "results" / "comparison" / "units"


def test_the_package_ships_the_pour_and_place_sets():
    assert shipped.shipped_sets() == sorted(SHIPPED_SETS)


@pytest.mark.parametrize("name", sorted(SHIPPED_SETS))
def test_a_shipped_set_is_the_pipelines_seed_best_on_val_with_its_recorded_figures(name):
    """The manifest names the recipe, seed and command; its figures are the unit's record."""
    task = SHIPPED_SETS[name]
    folder = shipped.weights_root() / name
    provenance = json.loads((folder / shipped.MANIFEST).read_text())["provenance"]
    assert provenance["command"] == "python benchmarks/paper_tables.py"
    assert provenance["recipe"] == f"hierarchy-{task}"
    records = {s: json.loads((UNITS / f"hierarchy-{task}-seed{s}.json").read_text())
               for s in provenance["recipe_mean_test_rate"]["seeds"]}  # fmt: skip
    mine = records[provenance["seed"]]
    assert provenance["selection"] == mine["selection"]  # the record's own choice, on val

    def val_successes(record):
        chosen = record["selection"]["chosen"]
        return max(c["val_success"] for c in record["selection"]["candidates"]
                   if c["checkpoint"] == chosen)  # fmt: skip

    # the best on val of the seeds whose files were on the exporting machine; it says which
    competed, elsewhere = provenance["competed"], provenance["trained_elsewhere"]
    assert sorted(competed + elsewhere) == sorted(records) and provenance["seed"] in competed
    assert val_successes(mine) == max(val_successes(records[s]) for s in competed)
    test_row = next(r for r in mine["runs"] if (r["trained_on"], r["scored_on"], r["split"],
                    r["person_set"]) == (task, task, "test", "train"))  # fmt: skip
    assert provenance["test"]["rates"] == test_row["rates"]
    card = (folder / "README.md").read_text()
    flag = "poured" if task == "pour" else "dropped"
    assert f"this set: {flag} {test_row['rates'][flag]:.0%}" in card
    assert f"--checkpoint shipped:{name}" in card


@pytest.mark.parametrize("name", sorted(SHIPPED_SETS))
def test_the_shipped_hierarchy_is_whole_small_and_runs(name):
    import gymnasium as gym

    import baxter_imitate
    from baxter_imitate.evaluation.registry import make_policy

    task = SHIPPED_SETS[name]
    folder = shipped.weights_root() / name
    manifest = json.loads((folder / shipped.MANIFEST).read_text())
    assert sum(f["bytes"] for f in manifest["files"]) <= 25e6
    for entry in manifest["files"]:  # the files are the ones the manifest describes
        assert file_sha256(folder / entry["file"]) == entry["sha256"], entry["file"]
        assert entry["train_command"].startswith("baxter-imitate train ")
        assert entry["dataset"]["task"].split("+")[0] == task
    gym.register_envs(baxter_imitate)
    env = gym.make(f"BaxterImitate/{task.capitalize()}-v1", image_size=64)
    policy = make_policy("hierarchy", env, [f"shipped:{name}"])
    assert (policy.gripper_cue is not None) == (task == "place")  # placing's cue ships too
    assert policy.goal_generator is not None
    obs, info = env.reset(seed=0)
    policy.reset(info["human_demo"], obs)
    for _ in range(3):
        obs, *_ = env.step(policy.act(obs))
    assert policy.subgoal.shape == (64, 64, 3)
    env.close()
