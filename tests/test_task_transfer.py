"""Task transfer (the paper's Table 3): the multi-task recipes, the table's arithmetic, --quick."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from benchmark_scripts import load_benchmark

from baxter_imitate.evaluation.protocol import split_tasks
from baxter_imitate.learning import recipes as rc
from baxter_imitate.learning.checkpoint import load_checkpoint
from baxter_imitate.tasks.registry import TASKS

pytestmark = pytest.mark.usefixtures("torch_one_thread_seeded")


@pytest.fixture(scope="module")
def transfer():
    return load_benchmark("task_transfer")


@pytest.fixture(scope="module")
def quick_data(tmp_path_factory):
    """One data folder for the module's quick runs: every task's toy files, made once."""
    return str(tmp_path_factory.mktemp("quick-data"))


def test_every_method_trains_on_the_same_files_the_train_tasks_evenly():
    files = {r.method: r.files() for r in rc.TRANSFER_RECIPES.values()}
    assert set(files) == {"inverse-model", "end-to-end", "daml"}
    train = [f.task for f in files["inverse-model"]]
    assert train == list(split_tasks("train")) and len({*map(tuple, files.values())}) == 1
    for r in rc.TRANSFER_RECIPES.values():
        (stage,) = r.stages
        assert stage.balance_tasks and stage.steps_per_epoch == rc.TRANSFER_STEPS[r.method]
        assert r.policy is None  # scored offline: no closed-loop selection
    # every task has a clean file of pouring's size and seed; the recipes' own are reused
    assert {rc.task_file(t).task for t in TASKS} == set(TASKS)
    assert rc.task_file("pour") is rc.DATA["pour"][0]
    assert rc.task_file("stack") == rc.DataFile("stack64", "stack", 0, (230, 29, 30))


def test_the_closed_loops_hierarchies_train_on_the_train_tasks_or_on_the_held_out_one():
    multi = rc.TRANSFER_HIERARCHY
    assert multi.policy == "hierarchy" and multi.task == rc.TRANSFER
    assert multi.stages[0] == rc.TRANSFER_RECIPES["inverse-model"].stages[0]  # Table 3's
    assert [s.trainable for s in multi.stages] == ["inverse-model", "gripper-cue", "goal-generator"]
    for stage in multi.stages:  # no file of a held-out task, every task an even share
        assert stage.balance_tasks and {rc.DATA_FILES[n].task for n in stage.data} == set(
            split_tasks("train")
        )
    assert dict(multi.stages[2].reads) == {"inverse_model": "inverse-model"}
    pick = rc.recipe("hierarchy", "pick")
    for task in split_tasks("held_out"):  # the ceiling: pick's recipe on the task's own files
        own = rc.recipe("hierarchy", task)
        assert [f.task for f in own.files()] == [task, task] and own.report_help == ("none",)
        assert [(s.trainable, s.fields, s.epochs) for s in own.stages] == [
            (s.trainable, s.fields, s.epochs) for s in pick.stages
        ]


def test_the_table_pools_demos_per_group_and_averages_seeds(transfer):
    def rows(values):  # one task's Table 2 row: per-demo RMSE in radians
        return {"per_demo_rad": list(np.deg2rad(values)), "rmse_rad": np.deg2rad(np.mean(values))}

    by_seed = {
        0: {"a": rows([1.0, 3.0]), "b": rows([2.0]), "c": rows([4.0])},
        1: {"a": rows([2.0, 2.0]), "b": rows([5.0]), "c": rows([8.0])},
    }
    floors = {10: {"a": rows([9.0]), "b": rows([9.0]), "c": rows([9.0])}}
    (model, floor) = transfer.table3_rows({"inverse-model": by_seed}, floors, ("a", "b"), ("c",))
    seed0, seed1 = model["per_seed"]
    assert seed0["seen"]["rmse_deg"] == pytest.approx(2.0) and seed0["seen"]["demos"] == 3
    assert seed0["seen"]["stderr_deg"] == pytest.approx(np.std([1, 3, 2], ddof=1) / np.sqrt(3))
    assert seed1["unseen"]["rmse_deg"] == pytest.approx(8.0)
    assert model["seen_deg"] == pytest.approx(2.5) and model["unseen_deg"] == pytest.approx(6.0)
    assert model["unseen_over_seen"] == pytest.approx(6.0 / 2.5)
    assert model["per_task_deg"]["a"] == pytest.approx(2.0) and model["paper"] == (18.05, 16.9)
    assert floor["label"] == "repeat the current joints (floor, k=10)" and floor["seeds"] == [None]
    markdown = transfer.table3_markdown([model, floor])
    assert "| inverse model (ours) | 2.50 | 6.00 | 2.40 | 0: 2.00" in markdown
    assert "c (held out)" in transfer.per_task_markdown([model], ("a", "b"), ("c",))


def test_quick_trains_every_method_on_the_train_tasks_and_scores_the_held_out(
    transfer, quick_data, tmp_path
):
    out = tmp_path / "transfer"
    assert transfer.main(["--quick", "--out", str(out), "--data-dir", quick_data]) == 0
    summary = json.loads((out / "summary.json").read_text())
    train, held_out = split_tasks("train"), split_tasks("held_out")
    assert summary["task_split"] == {"train": list(train), "held_out": list(held_out)}
    assert {f["task"] for f in summary["data"].values()} == set(TASKS)
    assert {(t["recipe"], t["seed"]) for t in summary["trainings"]} == {
        (f"{m}-transfer", s) for m in transfer.METHODS for s in (0, 1)
    }
    for training in summary["trainings"]:
        (stage,) = training["stages"].values()
        ckpt = load_checkpoint(stage["best"])
        # the checkpoint records the tasks it saw, and that each had an even share
        assert ckpt.dataset["task"] == "+".join(train)
        assert ckpt.dataset["task_sampling"] == "even"
    rows = {r["method"]: r for r in summary["rows"]}
    assert set(rows) >= set(transfer.METHODS) and any(m.startswith("floor-k") for m in rows)
    for method in transfer.METHODS:
        assert rows[method]["seeds"] == [0, 1]
        for seed in rows[method]["per_seed"]:  # one test demo a file at toy size
            assert (seed["seen"]["demos"], seed["unseen"]["demos"]) == (len(train), len(held_out))
        assert np.isfinite([rows[method]["seen_deg"], rows[method]["unseen_deg"]]).all()
    assert "push_two_hands (held out)" in (out / "table3.md").read_text()
    # every unit names the bytes it trained and was scored on: every task's file here
    shas = {name: f["sha256"] for name, f in summary["data"].items()}
    for unit in summary["data_sha256_by_unit"].values():
        assert unit == {rc.task_file(t).name: shas[rc.task_file(t).name] for t in TASKS}
    assert summary["data_differences"] == {}
    # the multi-task hierarchy's inverse model is this table's: copied, not trained again
    tables = transfer.paper_tables
    trained = tables.train_recipe(rc.TRANSFER_HIERARCHY, 0, summary["data"], out, tables.QUICK)
    table3_run = out / "runs" / "inverse-model-transfer" / "seed0" / "inverse-model"
    inverse = trained["stages"]["inverse-model"]
    assert inverse["copied_from"] == str(table3_run)
    assert Path(inverse["best"]).read_bytes() == (table3_run / "best.pt").read_bytes()
    assert not list(Path(inverse["out"]).glob("epoch_*.pt"))  # not the last stage: none kept
    assert trained["stages"]["goal-generator"]["copied_from"] is None
    assert "copied, not trained again" in (out / "train.log").read_text()
    # a fresh machine with the unit records: nothing trained or generated, the same table
    fresh = tmp_path / "fresh"
    shutil.copytree(out / "units", fresh / "units")
    assert transfer.main(["--quick", "--out", str(fresh)]) == 0
    again = json.loads((fresh / "summary.json").read_text())
    assert again["data"] == {} and not (fresh / "runs").exists()
    assert len(again["restored_units"]) == 2 * len(transfer.METHODS)
    assert again["markdown"] == summary["markdown"]
    assert again["partial"] is None and not again["from_records"]
    # where a long run stands: the records alone, one unit not made yet; nothing runs
    (fresh / "units" / "daml-transfer-seed1.json").unlink()
    assert transfer.main(["--quick", "--out", str(fresh), "--from-records"]) == 0
    standing = json.loads((fresh / "summary.json").read_text())
    assert standing["from_records"] and not (fresh / "runs").exists()
    assert standing["units"] == {"recorded": 5, "to_do": ["daml-transfer-seed1"]}
    assert standing["partial"] == "5 of 6 units recorded; to do: daml-transfer-seed1"
    assert {r["method"]: r["seeds"] for r in standing["rows"]}["daml"] == [0]
    assert "Partial: 5 of 6 units recorded" in (fresh / "table3.md").read_text()
    # the closed loop asked for with none of its units recorded: said, not an empty table
    assert transfer.main(["--quick", "--out", str(fresh), "--from-records", "--closed-loop"]) == 0
    table = (fresh / "table3.md").read_text()
    loop = table[table.index("## Closed loop on the held-out tasks") :]
    assert loop.count(transfer.NO_UNIT_YET) == 2 and "| task |" not in loop
    # a unit made on another machine, from other bytes of pick's file, is named as such
    other = fresh / "units" / "daml-transfer-seed0.json"
    record = json.loads(other.read_text())
    record["data_sha256"]["pick64"] = "0" * 64
    other.write_text(json.dumps(record))
    assert transfer.main(["--quick", "--out", str(fresh), "--from-records"]) == 0
    differs = json.loads((fresh / "summary.json").read_text())["data_differences"]
    assert list(differs) == ["pick64"] and differs["pick64"]["0" * 64] == ["daml-transfer-seed0"]
    assert "different bytes of pick64" in (fresh / "table3.md").read_text()


def test_quick_closed_loop_runs_the_multi_task_hierarchy_on_tasks_it_never_saw(
    transfer, quick_data, tmp_path
):
    out = tmp_path / "loop"
    args = ["--quick", "--closed-loop", "--methods", "--seeds", "0", "--data-dir", quick_data]
    args += ["--out", str(out)]
    assert transfer.main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    train, held_out = split_tasks("train"), split_tasks("held_out")
    loop = summary["closed_loop"]
    assert summary["trainings"] == [] and set(loop["recipes"]) == {
        "hierarchy-transfer",
        *(f"hierarchy-{t}" for t in held_out),
    }
    multi = next(t for t in loop["trainings"] if t["recipe"] == "hierarchy-transfer")
    assert list(multi["stages"]) == ["inverse-model", "gripper-cue", "goal-generator"]
    for stage in multi["stages"].values():  # every model of it saw the train tasks only
        assert load_checkpoint(stage["best"]).dataset["task"] == "+".join(train)
    # each held-out task: the expert, the multi-task and the task's own hierarchy
    rows = {(r["task"], r["method"], r["trained_on"], r["person_set"]) for r in loop["rows"]}
    for task in held_out:
        assert {(task, "expert", "-", "train"), (task, "hierarchy", "transfer", "train"),
                (task, "hierarchy", task, "train")} <= rows  # fmt: skip
    runs = [r for r in loop["runs"] if r["trained_on"] == "transfer"]
    assert sorted(r["scored_on"] for r in runs) == sorted(held_out)
    for r in runs:  # the harness's own record says the task was never seen
        info = json.loads((Path(r["out"]) / "eval_info.json").read_text())
        assert info["unseen_task"] and r["split"] == "test" and r["action_help"] == "none"
    perfect = {r["task"]: r for r in loop["perfect_goals"]}
    assert set(perfect) == set(held_out)
    assert all(r["seeds"] == [0] and r["per_seed"][0][2] == 1 for r in perfect.values())
    table = (out / "table3.md").read_text()
    assert "## Closed loop on the held-out tasks" in table and "| close_book |" in table
    # a fresh machine with the unit records: the same tables, nothing trained or generated
    fresh = tmp_path / "fresh"
    shutil.copytree(out / "units", fresh / "units")
    assert transfer.main([*args[:-1], str(fresh)]) == 0
    again = json.loads((fresh / "summary.json").read_text())
    assert again["data"] == {} and not (fresh / "runs").exists()
    assert again["closed_loop"]["markdown"] == loop["markdown"]
    assert len(again["restored_units"]) == 1 + 2 * len(held_out)
