"""The results report (tables, plots, rollout videos) and paper_tables' pipeline.

The page is checked where people open it: in headless Chromium, every ``<video>`` must
report a duration and every plot must load. Those tests are skipped where no Chromium is
installed (``.ci/run`` installs Debian's ``chromium``).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import shutil
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from benchmark_scripts import load_benchmark

from baxter_imitate.data.demo_cache import ENV_VAR as DEMO_CACHE_VAR
from baxter_imitate.data.locking import LockedError
from baxter_imitate.evaluation import report
from baxter_imitate.evaluation.runner import aggregate
from baxter_imitate.evaluation.video import write_mp4
from baxter_imitate.learning.checkpoint import file_sha256

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = report.find_chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no chromium on PATH (apt-get install chromium; .ci/run installs it), so the "
    "report cannot be loaded in a browser",
)


def paper_tables():
    """benchmarks/paper_tables.py as a module (benchmarks/ is not a package)."""
    return load_benchmark("paper_tables")


def fake_eval(folder: Path, task: str, wins: int, n: int) -> report.EvalEntry:
    """An evaluation folder as the harness writes it, with one short H.264 video."""
    flag = "poured" if task == "pour" else "dropped"
    records = [
        {
            "index": i,
            "seed": 100 + i,
            "steps": 200,
            "beads_in_target": 0.5,
            "flags": {"reached": i < wins + 1, flag: i < wins, "is_success": i < wins},
            "video": "episode_000.mp4" if i == 0 else None,
        }
        for i in range(n)
    ]
    ramp = np.linspace(40, 250, 72, dtype=np.uint8)[None, :, None]
    frames = [np.broadcast_to(ramp, (24, 72, 3)) // (1 + i % 2) for i in range(8)]
    write_mp4(folder / "videos" / "episode_000.mp4", frames, fps=10)
    info = {"aggregate": aggregate(task, records), "episodes": records}
    (folder / "eval_info.json").write_text(json.dumps(info))
    return report.EvalEntry(f"policy {wins}/{n}", task, folder)


def fake_run(folder: Path) -> report.RunEntry:
    """A training run folder with a metrics.csv of three epochs."""
    folder.mkdir(parents=True)
    with open(folder / "metrics.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["epoch", "seconds", "train_loss", "val_loss"])
        writer.writeheader()
        for epoch in (1, 2, 3):
            writer.writerow(
                {"epoch": epoch, "seconds": 1.0, "train_loss": 1 / epoch, "val_loss": 1.2 / epoch}
            )
    return report.RunEntry("a model on pour", folder)


def tiny_report(root: Path) -> Path:
    evals = [
        fake_eval(root / "evals" / "a", "pour", 2, 3),
        fake_eval(root / "evals" / "b", "place", 0, 2),
    ]
    table = "| method | rate | paper |\n|---|---|---|\n| a <b> | 2/3 | 60% |\nnote under it"
    return report.write_report(
        root / "results",
        title="tiny report",
        tables=[("Table 4", table, ["a note"])],
        evals=evals,
        runs=[fake_run(root / "runs" / "m")],
        missing=["daml: policy 'daml' is not in BUILTIN"],
        meta={"profile": "test"},
    )


def test_markdown_table_html_escapes_and_keeps_notes():
    text = "| a | b |\n|---|---|\n| <x> | 1 |\nafter"
    out = report.markdown_table_html(text)
    assert "<th>a</th><th>b</th>" in out
    assert "<td>&lt;x&gt;</td><td>1</td>" in out
    assert "---" not in out and "<p>after</p>" in out


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    """One tiny report for the tests that only read it."""
    return tiny_report(tmp_path_factory.mktemp("tiny"))


def test_report_links_relative_media(tiny):
    page = tiny
    text = page.read_text()
    assert text.count("<video ") == 2
    assert 'src="../evals/a/videos/episode_000.mp4"' in text  # relative to the page
    for src in ("report_files/success.png", "report_files/training.png"):
        assert f'src="{src}"' in text and (page.parent / src).stat().st_size > 1000
    assert "a &lt;b&gt;" in text and "daml: policy" in text


def test_report_refuses_an_unfinished_evaluation(tmp_path):
    with pytest.raises(FileNotFoundError, match="no eval_info.json"):
        report.write_report(tmp_path, "x", evals=[report.EvalEntry("a", "pour", tmp_path)])


def check_media(record: dict, videos: int, images: int) -> None:
    assert record["done"], f"the page's media check did not finish: {record}"
    assert len(record["videos"]) == videos and len(record["images"]) == images
    for src, video in record["videos"].items():
        assert video["error"] is None, f"{src} failed to load: {video}"
        duration = video["duration"]  # NaN (JSON null) until the metadata loads
        assert duration is not None and math.isfinite(duration) and duration > 0, (src, video)
        assert video["width"] > 0, (src, video)
    for src, image in record["images"].items():
        assert image["width"] > 0, f"{src} did not load"


@needs_chromium
def test_report_in_chromium(tiny, tmp_path):
    page = tiny
    shot = tmp_path / "report.png"
    record = report.browser_check(page, screenshot=shot)
    check_media(record, videos=2, images=2)
    assert record["videos"]["../evals/a/videos/episode_000.mp4"]["duration"] == pytest.approx(
        0.8, abs=0.15
    )  # 8 frames at 10 fps
    assert shot.stat().st_size > 10_000


@needs_chromium
def test_chromium_check_catches_a_broken_video(tmp_path):
    page = tiny_report(tmp_path)
    (tmp_path / "evals" / "b" / "videos" / "episode_000.mp4").write_bytes(b"not a video")
    record = report.browser_check(page)
    broken = record["videos"]["../evals/b/videos/episode_000.mp4"]
    assert broken["error"] is not None and broken["duration"] is None  # NaN: no metadata


def test_the_untrained_rows_of_the_pipeline_and_their_rerun(tmp_path, monkeypatch):
    """paper_tables' pipeline at its smallest: one 4-demo file, 1 episode of 3 methods."""
    monkeypatch.delenv(DEMO_CACHE_VAR, raising=False)
    pt = paper_tables()
    profile = dataclasses.replace(pt.QUICK, name="test", seeds=(0,), videos=1)
    methods = pt.select_methods(["expert", "hold_still", "nearest"])
    out = tmp_path / "results"
    summary = pt.run_pipeline(
        profile, out, methods, ["pour"], tmp_path / "data", workers=1, log=lambda _m: None
    )
    assert set(summary["versions"]) >= {"baxter_imitate", "mujoco", "torch"}
    assert [d["status"] for d in summary["data"].values()] == ["generated"]
    runs = summary["runs"]
    # each method on the normal and the novel demonstrator, test episodes only
    assert sorted((r["method"], r["person_set"]) for r in runs) == sorted(
        (m, p) for m in methods for p in ("train", "novel")
    )
    assert all(r["split"] == "test" and r["episodes"] == 1 for r in runs)
    assert all(r["action_help"] == "none" for r in runs)
    nearest = next(r for r in runs if r["method"] == "nearest")
    assert nearest["data_sha256"] == [summary["data"]["pour64"]["sha256"]]  # the recipe's name
    assert summary["data"]["pour64"]["path"].endswith("pour32.h5")  # at the profile's size
    assert "| pour | scripted expert" in summary["tables"]["4"]["markdown"]
    # the three rows scored the same two episodes: each person's video recorded once, kept
    assert len(list((out / "demo_cache").rglob("*.npz"))) == 2
    assert DEMO_CACHE_VAR not in os.environ  # and the setting ends with the run
    assert json.loads((out / "summary.json").read_text())["runs"] == runs
    page = out / "report.html"
    assert page.read_text().count("<video ") == 0  # videos are the learned rows' first seed

    # a rerun restores the finished rows from their records: nothing generated or rerun
    journal = Path(runs[0]["out"]) / "episodes.jsonl"
    before = journal.read_text()
    again = pt.run_pipeline(
        profile, out, methods, ["pour"], tmp_path / "data", workers=1, log=lambda _m: None
    )
    assert again["data"] == {} and sorted((out / "units").iterdir()) == sorted(
        out / "units" / f"{m}-pour.json" for m in methods
    )
    assert journal.read_text() == before and again["runs"] == runs
    # each invocation records the machine's speed floor beside the budget
    floors = again["budget"]["speed_floor"]
    assert len(floors) == 2 and floors[0] == summary["budget"]["speed_floor"][0]
    assert all(f["pour_v1_env_steps_per_s"] > 0 and f["bare_steps_per_s"] > 0 for f in floors)
    assert all(f["load_1m"] >= 0 and isinstance(f["nice"], int) for f in floors)
    status = pt.unit_status(out, profile, methods, ["pour"])  # what --status prints
    assert [(r["unit"], r["done"]) for r in status] == [(f"{m}-pour", True) for m in methods]
    assert pt.unit_status(tmp_path / "elsewhere", profile, methods, ["pour"])[2] == {
        "unit": "nearest-pour",
        "done": False,
        "train_wall_s": None,
        "files": ["pour64"],
        "making": None,
    }
    with pt.unit_lock(tmp_path / "elsewhere", "nearest-pour"):  # another run is making it
        making = pt.unit_status(tmp_path / "elsewhere", profile, methods, ["pour"])[2]["making"]
    assert making.startswith(f"pid {os.getpid()} on ")
    # the restored rows' evaluations are still here, so the rerun's page still shows them
    assert 'src="report_files/success.png"' in page.read_text()
    if CHROMIUM is not None:
        check_media(report.browser_check(page), videos=0, images=2)

    # each record carries its invocation's speed floor, and --from-records writes where a
    # run stands from the records alone: nothing generated, trained or evaluated
    record = json.loads((out / "units" / "expert-pour.json").read_text())
    assert record["speed_floor"] == summary["budget"]["speed_floor"][0]
    elsewhere = tmp_path / "records"
    (elsewhere / "units").mkdir(parents=True)
    for m in ("expert", "hold_still"):
        shutil.copy(out / "units" / f"{m}-pour.json", elsewhere / "units")
    standing = pt.run_pipeline(profile, elsewhere, methods, ["pour"], tmp_path / "no-data",
                               workers=1, log=lambda _m: None, from_records=True)  # fmt: skip
    assert standing["partial"] == "2 of 3 units recorded; to do: nearest-pour"
    assert standing["units"] == {"recorded": 2, "to_do": ["nearest-pour"]}
    assert standing["runs"] == [r for r in runs if r["method"] != "nearest"]
    assert standing["budget"]["speed_floor"] == summary["budget"]["speed_floor"][:1]
    assert standing["data"] == {}
    assert "| pour | scripted expert" in standing["tables"]["4"]["markdown"]
    assert not (tmp_path / "no-data").exists() and not (elsewhere / "evals").exists()


def test_the_quick_pipeline_trains_selects_on_val_and_reports_every_seed(tmp_path):
    """``paper_tables.py --quick``: every recipe, two seeds, both tasks, at toy size."""
    pt = paper_tables()
    out, weights = tmp_path / "quick", tmp_path / "weights"
    assert pt.main(["--quick", "--out", str(out), "--export-shipped", str(weights)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    runs = summary["runs"]
    learned = [r for r in runs if r["method"] in pt.LEARNED]
    # every learned method, both seeds, own task; pour-trained also scored on place
    for method in pt.LEARNED:
        for task in pt.PAPER_TASKS:
            seeds = {r["seed"] for r in learned if (r["method"], r["trained_on"],
                     r["scored_on"], r["person_set"]) == (method, task, task, "train")}  # fmt: skip
            assert seeds == {0, 1}, (method, task)
        assert any(r["method"] == method and (r["trained_on"], r["scored_on"]) == ("pour", "place")
                   for r in learned)  # fmt: skip
    # baselines with and without the help; the hierarchy's recipe with it
    helps = {(r["method"], r["action_help"]) for r in learned if r["trained_on"] == "pour"}
    assert ("end-to-end", "none") in helps and ("end-to-end", "lead 2.5 + wrist approach") in helps
    assert ("hierarchy", "none") not in helps
    # only test episodes are reported; the selection ran on val, in its own folders
    assert {r["split"] for r in runs} == {"test"}
    for training in summary["trainings"]:
        for c in training["selection"]["candidates"]:
            assert "/evals/val/" in c["out"]
            info = json.loads((Path(c["out"]) / "eval_info.json").read_text())
            assert info["split"] == "val"
    # the novel demonstrator: every learned method, each seed, on its own task
    for task in pt.PAPER_TASKS:
        novel = {(r["method"], r["seed"]) for r in learned
                 if (r["person_set"], r["scored_on"]) == ("novel", task)}  # fmt: skip
        assert novel == {(m, s) for m in pt.LEARNED for s in (0, 1)}, task
    assert all(len(r["data_sha256"]) >= 2 and r["train_wall_s"] > 0 for r in learned)
    rows = summary["tables"]["4"]["rows"]
    hierarchy = next(r for r in rows if r["method"] == "hierarchy" and r["task"] == "pour")
    assert hierarchy["seeds"] == [0, 1] and len(hierarchy["rates"]) == 2
    assert hierarchy["rliable"]["iqm_ci95"][0] <= hierarchy["rliable"]["iqm_ci95"][1]
    assert set(summary["stage_wall_s"]) == {"data", "units", "tables"}
    # Table 1's ablations: trained once, scored offline, never in closed loop
    ablations = {(t["recipe"], t["seed"]) for t in summary["trainings"]} - {
        (f"{m}-{task}", s) for m in pt.LEARNED for task in pt.PAPER_TASKS
        for s in (0, 1)}  # fmt: skip
    assert ablations == {(f"{m}-pour", 0) for m in pt.TABLE1_ONLY}
    assert not {r["method"] for r in runs} & set(pt.TABLE1_ONLY)
    table1 = summary["tables"]["1"]
    assert not table1["notes"]
    assert len(table1["rows"]) == 1 + 2 + len(pt.TABLE1_ONLY)  # the floor, 2 hierarchy seeds
    # each model's row names its training seed (the floor has none)
    assert [r["method"].rsplit(", seed ", 1)[-1] for r in table1["rows"][1:]].count("1") == 1
    assert all(", seed " in r["method"] for r in table1["rows"][1:])
    assert (out / "report_files" / "seeds.png").exists()
    # each task's hierarchy ships from the seed best on val, its card beside the seeds' mean
    for task, kinds in (("pour", {"inverse_model", "goal_generator"}),
                        ("place", {"inverse_model", "gripper_cue", "goal_generator"})):  # fmt: skip
        manifest = json.loads((weights / f"hierarchy-{task}-cpu" / "manifest.json").read_text())
        assert {f["kind"] for f in manifest["files"]} == kinds
        provenance = manifest["provenance"]
        assert provenance["recipe"] == f"hierarchy-{task}" and provenance["seed"] in (0, 1)
        assert provenance["command"] == "python benchmarks/paper_tables.py"
        assert provenance["recipe_mean_test_rate"]["seeds"] == [0, 1]
        assert "mean over seeds" in (weights / f"hierarchy-{task}-cpu" / "README.md").read_text()

    # a fresh machine with the committed records: every unit restored, nothing rerun
    units = sorted(p.name for p in (out / "units").glob("*-seed*.json"))
    assert len(units) == 2 * 2 * len(pt.LEARNED) + len(pt.TABLE1_ONLY)
    beside = {p.name for p in (out / "units").iterdir()} - set(units)
    assert beside == {f"{m}-{t}.json" for m in pt.UNTRAINED for t in pt.PAPER_TASKS}
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    shutil.copytree(out / "units", fresh / "units")
    lines = []
    again = pt.run_pipeline(pt.QUICK, fresh, pt.select_methods(None), list(pt.PAPER_TASKS),
                            fresh / "data", log=lines.append)  # fmt: skip
    assert f"restored {len(units)} finished unit(s) from {fresh / 'units'}" in lines
    assert not (fresh / "runs").exists() and len(again["restored_units"]) == len(units)
    assert not (fresh / "evals").exists() and again["data"] == {}  # nothing to generate

    def rows(summary):
        return sorted(
            json.dumps(
                {k: v for k, v in r.items() if k not in ("out", "train_wall_s")}, sort_keys=True
            )
            for r in summary["runs"]
        )

    assert rows(again) == rows(summary)
    for number in ("1", "2", "4"):
        assert again["tables"][number]["markdown"] == summary["tables"][number]["markdown"]
    # a seed whose files here are not the ones it scored (another run wrote over them) does
    # not compete: the other seed ships, and its card says why
    tampered = json.loads(json.dumps(summary))
    for t in tampered["trainings"]:
        if (t["recipe"], t["seed"]) == ("hierarchy-pour", 0):
            t["selection"]["sha256"] = dict.fromkeys(t["selection"]["checkpoints"], "0" * 64)
    said = []
    pt.export_shipped(tampered, tmp_path / "partial", log=said.append)
    partial = tmp_path / "partial" / "hierarchy-pour-cpu"
    provenance = json.loads((partial / "manifest.json").read_text())["provenance"]
    assert provenance["seed"] == 1 and provenance["trained_elsewhere"] == [0]
    assert "seeds [0] were trained on another" in (partial / "README.md").read_text()
    assert any("seeds [0] were trained elsewhere" in line for line in said)
    # shipping needs the files: a restored unit's stayed where it was trained
    shutil.rmtree(out / "runs")
    shipped = []
    assert pt.export_shipped(again, tmp_path / "none", log=shipped.append) == []
    assert all("rerun a unit here" in line for line in shipped) and len(shipped) == 2
    # a record of another recipe is redone; a damaged one is refused, naming it
    record = fresh / "units" / "daml-pour-seed0.json"
    body = json.loads(record.read_text())
    record.write_text(json.dumps({**body, "recipe": {**body["recipe"], "stages": []}}))
    daml = pt.rc.recipe("daml", "pour")
    said = []
    assert pt.load_units(fresh, [(daml, 0), (daml, 1)], pt.QUICK, said.append).keys() == {
        ("daml-pour", 1)}  # fmt: skip
    assert "was made with another recipe or profile: daml-pour-seed0 is redone" in said[0]
    record.write_text("{")
    with pytest.raises(SystemExit, match="daml-pour-seed0.json is damaged.*--redo daml-pour-seed0"):
        pt.load_units(fresh, [(daml, 0)], pt.QUICK, print)


def test_redo_sets_a_units_record_checkpoints_and_evaluations_aside(tmp_path, capsys):
    """``--redo``: a unit recorded elsewhere (or damaged) is made anew here; nothing is lost."""
    pt = paper_tables()
    out = tmp_path / "out"
    theirs = ["units/daml-pour-seed0.json", "runs/daml-pour/seed0/daml/epoch_001.pt",
              "evals/test/pour/daml-pour-seed0-help-none/eval_info.json",
              "evals/test/place/daml-pour-seed0-help-task/eval_info.json",
              "evals/val/pour/daml-seed0-epoch_010/eval_info.json",
              "units/expert-pour.json", "evals/test/pour/expert/eval_info.json",
              "evals/test/pour/expert-novel-person/eval_info.json"]  # fmt: skip
    others = ["units/daml-pour-seed1.json", "runs/daml-pour/seed1/daml/epoch_001.pt",
              "evals/val/pour/daml-seed1-epoch_010/eval_info.json",
              "evals/val/pour/hierarchy-seed0-epoch_001/eval_info.json",
              "evals/test/pour/daml-place-seed0-help-none/eval_info.json",
              "evals/test/place/expert/eval_info.json", "units/expert-place.json",
              "runs/end-to-end-pour/seed0/end-to-end/last.pt"]  # fmt: skip

    def body(i):  # a record of another recipe (the first one damaged), or any file
        keys = ("recipe", "profile", "runs", "training", "selection", "tables")
        return "{" if i == 0 else json.dumps(dict.fromkeys(keys) | {"file": i})

    for i, name in enumerate(theirs + others):
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_text(body(i))
    quick = ["--quick", "--out", str(out)]
    with pytest.raises(SystemExit, match="--redo daml-pour-seed7: not a unit of this run; "
                       "its units are expert-pour, .*daml-pour-seed1"):  # fmt: skip
        pt.main([*quick, "--redo", "daml-pour-seed0", "daml-pour-seed7"])
    assert all((out / name).exists() for name in theirs)  # a bad name moves nothing
    redo = ["daml-pour-seed0", "expert-pour", "hold_still-place", "end-to-end-pour-seed0"]
    assert pt.main([*quick, "--redo", *redo]) == 0
    said = capsys.readouterr().out
    assert "daml-pour-seed0: set aside 5 path(s)" in said and "the next run makes it anew" in said
    # no record: unfinished (maybe running, maybe resumable), so its training stays put
    assert "hold_still-place: not finished in" in said
    assert "end-to-end-pour-seed0: not finished in" in said and "next run resumes it" in said
    (stamp,) = (out / "replaced").iterdir()  # one invocation's folder, the paths kept
    for i, name in enumerate(theirs):
        assert not (out / name).exists()
        assert (stamp / name).read_text() == body(i)
    assert all((out / name).read_text() == body(len(theirs) + i)
               for i, name in enumerate(others))  # fmt: skip
    assert pt.main([*quick, "--status"]) == 0  # the damaged record no longer stops the run
    assert "to do  daml-pour-seed0" in capsys.readouterr().out
    # a record of another recipe, redone, goes aside too rather than being overwritten
    record = pt.save_unit(out, "expert-place", {"method": "expert"}, pt.QUICK, {"runs": []})
    assert json.loads(record.read_text())["runs"] == []
    assert [p.read_text() for p in (out / "replaced").glob("*/units/expert-place.json")] == [
        body(len(theirs) + len(others) - 2)]  # fmt: skip


def test_a_unit_is_made_by_one_run_at_a_time(tmp_path):
    """Two runs on one OUT never train the same unit at once: the second stops before anything."""
    pt = paper_tables()
    out, names, made, done = tmp_path / "out", ["daml-pour-seed0", "daml-pour-seed1"], [], {}

    def make(name):
        # while a unit is made its lock is held: no other run can take it
        with pytest.raises(LockedError, match=f"{name}.json is being written by another"):
            pt.unit_lock(out, name).acquire()
        made.append(name)
        return name

    pt.side_by_side([(make, n) for n in names], 1, done.__setitem__, out, names)
    assert done == {0: names[0], 1: names[1]} and made == names
    assert not list((out / "units").glob("*.lock"))  # released, and removed
    with pt.unit_lock(out, names[1]):  # another run is making seed 1
        with pytest.raises(SystemExit, match=f"unit {names[1]} is being made by another run: "
                           r".*pid \d+.*give this one other --methods"):  # fmt: skip
            pt.side_by_side([(make, n) for n in names], 1, done.__setitem__, out, names)
    assert made == names  # the refused run started neither unit
    # a record carries the speed floor of the invocation that made it, not the journal's
    # last line (another invocation's, started later on the same OUT)
    mine, theirs = ({"time": t, "pour_v1_env_steps_per_s": v} for t, v in (("a", 9), ("b", 5)))
    (out / "speed_floor.jsonl").write_text(f"{json.dumps(mine)}\n{json.dumps(theirs)}\n")

    def record(name):
        return pt.save_unit(out, name, {"method": "expert"}, pt.QUICK, {"runs": []})

    pt.side_by_side([(record, "expert-pour")], 1, done.__setitem__, out, ["expert-pour"], mine)
    assert json.loads(done[0].read_text())["speed_floor"] == mine
    assert pt._UNIT_FLOOR is None  # outside a unit: the journal's last line, as before
    assert json.loads(record("expert-place").read_text())["speed_floor"] == theirs


def test_a_new_tasks_hierarchy_runs_pourings_recipe_with_a_gripper_cue(tmp_path):
    """``paper_tables.py --tasks pick``: the hierarchy's recipe on a new task, no help."""
    pt = paper_tables()
    profile = dataclasses.replace(pt.QUICK, name="test", seeds=(0,))
    methods = pt.select_methods(["expert", "hierarchy", "end-to-end"])
    lines = []
    summary = pt.run_pipeline(
        profile, tmp_path / "out", methods, ["pick"], tmp_path / "data", log=lines.append
    )
    assert "end-to-end has no recipe on pick: its rows are left out" in lines
    assert set(summary["data"]) == {"pick64", "pick64_noise6"}  # pouring's two files
    (training,) = summary["trainings"]
    assert training["recipe"] == "hierarchy-pick"
    assert list(training["stages"]) == ["inverse-model", "gripper-cue", "goal-generator"]
    ours = [r for r in summary["runs"] if r["method"] == "hierarchy"]
    assert {(r["person_set"], r["action_help"], r["split"]) for r in ours} == {
        ("train", "none", "test"), ("novel", "none", "test")}  # fmt: skip
    row = next(r for r in summary["tables"]["4"]["rows"] if r["method"] == "hierarchy")
    assert row["task"] == "pick" and row["first_flag"] == "grasped"
    assert "| pick | hierarchy" in summary["tables"]["4"]["markdown"]


def test_only_a_recipes_select_epochs_compete_on_val(tmp_path, monkeypatch):
    pt = paper_tables()
    daml = pt.rc.recipe("daml", "pour")
    assert daml.select_epochs == (10, 20, 30, 40, 50)
    scored = []

    def fake_evaluation(out, label, settings, workers, log, videos=0):
        scored.append(settings.checkpoints[-1])
        wins = {"epoch_020.pt": 7, "epoch_040.pt": 7}.get(Path(settings.checkpoints[-1]).name, 1)
        counts = {f: {"count": wins} for f in ("is_success", "reached")}
        return {"out": str(tmp_path / label), "aggregate": counts}

    monkeypatch.setattr(pt, "evaluation", fake_evaluation)

    def trained(epochs):
        kept = [str(tmp_path / f"epoch_{e:03d}.pt") for e in range(1, epochs + 1)]
        for path in kept:  # the selection records the chosen files' sha256
            Path(path).write_bytes(path.encode())
        return {"stages": {"daml": {"kept": kept, "best": str(tmp_path / "best.pt")}}}

    choice = pt.select_on_val(daml, 0, trained(50), tmp_path, pt.QUICK, 1, print)
    assert [Path(c).name for c in scored] == [f"epoch_{e:03d}.pt" for e in (10, 20, 30, 40, 50)]
    assert Path(choice["chosen"]).name == "epoch_040.pt"  # a tie goes to the later epoch
    assert choice["sha256"] == {choice["chosen"]: file_sha256(choice["chosen"])}
    scored.clear()  # a short run (quick) has none of them: its last epoch is the model
    choice = pt.select_on_val(daml, 0, trained(3), tmp_path, pt.QUICK, 1, print)
    assert [Path(c).name for c in scored] == ["epoch_003.pt"] == [Path(choice["chosen"]).name]


def test_transfer_adds_table_3_from_task_transfers_own_run(tmp_path, monkeypatch):
    """``paper_tables.py --transfer`` runs task_transfer in OUT/transfer; its table is Table 3."""
    pt = paper_tables()
    asked = {}

    def fake_run(profile, out, methods, data_dir, workers, log):
        asked.update(out=out, methods=methods, data_dir=data_dir, profile=profile.name)
        return {"rows": [{"method": "inverse-model"}], "markdown": "| inverse model |"}

    fake = types.SimpleNamespace(run=fake_run, METHODS=("inverse-model",))
    monkeypatch.setitem(sys.modules, "task_transfer", fake)
    profile = dataclasses.replace(pt.QUICK, name="test", seeds=(0,))
    out = tmp_path / "out"
    summary = pt.run_pipeline(profile, out, ["hold_still"], ["pour"], tmp_path / "data",
                              log=None, transfer=True)  # fmt: skip
    assert asked == {"out": out / "transfer", "methods": ("inverse-model",),
                     "data_dir": tmp_path / "data", "profile": "test"}  # fmt: skip
    table3 = summary["tables"]["3"]
    assert table3["markdown"] == "| inverse model |" and table3["title"].startswith("Table 3")
    assert "transfer" in summary["stage_wall_s"]
    assert "Table 3: task transfer" in (out / "report.html").read_text()


def test_a_run_of_table_1s_ablations_alone_writes_its_table_and_report(tmp_path):
    """An ablation is scored offline only: no closed-loop row, so no per-seed figure."""
    pt = paper_tables()
    record = ROOT / "results" / "comparison" / "units" / "goal-generator-l1-pour-seed0.json"
    out = tmp_path / "ablation"
    (out / "units").mkdir(parents=True)
    shutil.copy(record, out / "units")
    args = ["--from-records", "--out", str(out), "--methods", "goal-generator-l1",
            "--tasks", "pour", "--seeds", "0"]  # fmt: skip
    assert pt.main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == [] and "goal generator, l1, seed 0" in summary["tables"]["1"][
        "markdown"]  # fmt: skip
    assert not (out / "report_files" / "seeds.png").exists()
    assert "Table 1" in (out / "report.html").read_text()
    with pytest.raises(ValueError, match="no rows to draw"):
        report.plot_seed_rates([], tmp_path / "seeds.png")


def test_the_readmes_results_block_is_the_committed_summarys(tmp_path):
    pt = paper_tables()
    committed = ROOT / "results" / "comparison" / "summary.json"
    summary = json.loads(committed.read_text()) if committed.exists() else None
    readme = (ROOT / "README.md").read_text()
    assert pt.readme_block(summary) in readme  # rewrite it: paper_tables.py --readme README.md
    # the block is replaced between its markers, nothing else changes
    copy = tmp_path / "README.md"
    copy.write_text("head\n" + pt.readme_block(None) + "\ntail\n")
    fake = {"versions": {"baxter_imitate": "9", "mujoco": "4", "torch": "2"}, "wall_s": 7200,
            "partial": "1 of 3 seeds done", "tables": {"4": {"markdown": "| a |"}}}  # fmt: skip
    pt.write_readme(copy, fake)
    text = copy.read_text()
    assert text.startswith("head\n") and text.endswith("\ntail\n") and "| a |" in text
    assert "2.0 h of wall time). Partial: 1 of 3 seeds done. Every" in text
    # a summary written from the records (--from-records): their trainings' wall time, and
    # the count of units rather than the list of those to do
    standing = {**fake, "from_records": True, "partial": "2 of 5 units recorded; to do: a, b",
                "units": {"recorded": 2, "to_do": ["a", "b", "c"]},
                "trainings": [{"train_wall_s": 3600.0}, {"train_wall_s": 1800.0}]}  # fmt: skip
    pt.write_readme(copy, standing)
    text = copy.read_text()
    assert "the recorded units' trainings 1.5 h of wall time). Partial: 2 of 5 units" in text
    assert "(`paper_tables.py --status` lists the rest)" in text
    assert "to do: a" not in text
    copy.write_text("no markers")
    with pytest.raises(SystemExit, match="has no results block"):
        pt.write_readme(copy, fake)


def test_table2_flags_end_to_end_rows_scored_with_the_next_steps_targets():
    pt = paper_tables()
    row = {"rmse_deg": 3.3, "stderr_deg": 0.1, "rmse_rad": 0.06, "stderr_rad": 0.002,
           "gripper_mae": 0.0, "demos": 30, "paper": None}  # fmt: skip
    floor = {**row, "method": "repeat the current joints (floor, k=10)"}

    def tables(method: str) -> dict:
        model = {"seed": 0, "rows": {"1": [], "2": [{**row, "method": method}]},
                 "floors": {"1": [], "2": [floor]}, "notes": {"1": [], "2": []}}  # fmt: skip
        return pt.build_tables([model], [])[2]

    legacy = tables("end-to-end (single task: pour, state=True, delta=True)")
    assert legacy["notes"] == [pt.NEXT_STEP_SCORED]
    assert tables("end-to-end (single task: pour, k=10, state=True, delta=True)")["notes"] == []
    assert tables("DAML (k=10, adapted on the demo's human video)")["notes"] == []


def test_a_rows_bootstrap_interval_is_the_same_on_every_call_and_alone_or_among_rows():
    # rliable 1.2 resamples from numpy's global generator, not the random_state it is given
    pt = paper_tables()
    rates = [[0.11], [0.37], [0.52], [0.29], [0.83]]  # five seeds: intervals move with draws
    np.random.seed(123)
    expected_draw = np.random.random()
    np.random.seed(123)
    alone = pt.rliable_estimates({"b": rates})["b"]
    assert np.random.random() == expected_draw  # the caller's global draws are untouched
    assert pt.rliable_estimates({"b": rates})["b"] == alone
    others = {f"r{i}": [[0.1 * i], [0.05 * i], [0.02 * i]] for i in range(1, 6)}
    assert pt.rliable_estimates({**others, "b": rates})["b"] == alone
    assert alone["iqm_ci95"][0] <= alone["iqm"] <= alone["iqm_ci95"][1]
