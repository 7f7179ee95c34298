"""The results report (tables, plots, rollout videos) and paper_tables' pipeline.

The page is checked where people open it: in headless Chromium, every ``<video>`` must
report a duration and every plot must load. Those tests are skipped where no Chromium is
installed (``.ci/run`` installs Debian's ``chromium``).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from benchmark_scripts import load_benchmark

from baxter_imitate.evaluation import report
from baxter_imitate.evaluation.runner import aggregate
from baxter_imitate.evaluation.video import write_mp4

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


def test_quick_pipeline(tmp_path):
    """paper_tables' pipeline at its smallest: a 3-demo dataset, 1 episode of 3 methods."""
    pt = paper_tables()
    profile = pt.Profile("test", 32, (("train", 1), ("val", 1), ("test", 1)), episodes=1, videos=1)
    methods = pt.select_methods(["expert", "hold_still", "nearest"])
    out = tmp_path / "results"
    summary = pt.run_pipeline(
        profile, out, methods, ["pour"], tmp_path / "data", workers=1, log=lambda _m: None
    )
    assert set(summary["versions"]) >= {"baxter_imitate", "mujoco", "torch"}
    assert summary["datasets"]["pour"]["status"] == "generated"
    rows = summary["tables"]["4"]["rows"]
    ran = [m for m, s in summary["methods"].items() if s["status"] == "ran"]
    assert [r["name"] for r in rows] == ran
    assert {"expert", "hold_still"} <= set(ran)
    if "nearest" not in ran:  # not registered yet: listed, with the reason, never numbers
        assert "BUILTIN" in summary["methods"]["nearest"]["reason"]
    assert all(r["aggregate"]["episodes"] == 1 for r in rows)
    assert "| pour | scripted expert" in summary["tables"]["4"]["markdown"]
    assert json.loads((out / "summary.json").read_text())["tables"]["4"]["rows"] == rows
    page = out / "report.html"
    assert page.read_text().count("<video ") == len(rows)

    # a rerun reuses the dataset and the finished episodes
    journal = Path(rows[0]["out"]) / "episodes.jsonl"
    before = journal.read_text()
    again = pt.run_pipeline(
        profile, out, methods, ["pour"], tmp_path / "data", workers=1, log=lambda _m: None
    )
    assert again["datasets"]["pour"]["status"] == "exists" and journal.read_text() == before
    if CHROMIUM is not None:
        check_media(report.browser_check(page), videos=len(rows), images=1)
