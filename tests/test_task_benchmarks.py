"""The expert benchmark and the gallery cover every registered task."""

from __future__ import annotations

import re

import numpy as np
import pytest
from benchmark_scripts import load_benchmark

from baxter_imitate import sheet


def test_expert_benchmark_runs_and_explains_a_new_task():
    experts = load_benchmark("experts")
    episode = experts.run_episode("press", "novel", 0)
    assert episode["pressed"] and episode["is_success"] and episode["source"] == "square"
    failed = {**episode, "pressed": False, "is_success": False, "depth_m": 0.001}
    line = experts.describe_failure(failed)
    assert "not pressed" in line and "depth_m 0.001" in line
    summary = experts.summarise([episode], "press", "novel")
    assert summary["is_success"]["count"] == 1


def test_expert_benchmark_table_covers_every_kind_of_task(capsys):
    experts = load_benchmark("experts")
    tasks = ["pour", "rotate", "close_book"]
    assert experts.main(["--tasks", *tasks, "--object-sets", "novel", "--episodes", "1"]) == 0
    table = capsys.readouterr().out
    for task, first in (("pour", "reached"), ("rotate", "grasped"), ("close_book", "turned")):
        assert re.search(rf"^{task} +novel +{first} +1/1 +1/1 ", table, re.M), table


def test_gallery_shows_two_views_of_each_task():
    image = sheet.gallery_sheet(tasks=["pick", "close_book"], size=32, per_row=2)
    assert image.shape == (32, 4 * 32 + 3 * 2, 3) and image.dtype == np.uint8


def test_an_evaluation_of_a_new_task_records_its_own_flags(tmp_path):
    import json

    import jsonschema

    from baxter_imitate.evaluation.runner import EvalSettings, evaluate
    from baxter_imitate.evaluation.schema import EVAL_INFO_SCHEMA

    settings = EvalSettings(policy="expert", task="close_book", episodes=1, image_size=16)
    evaluate(settings, tmp_path, workers=1, progress=False, log=None)
    info = json.loads((tmp_path / "eval_info.json").read_text())
    jsonschema.validate(info, EVAL_INFO_SCHEMA)
    assert info["episodes"][0]["flags"] == {"turned": True, "closed": True, "is_success": True}
    assert info["aggregate"]["closed"]["count"] == 1
    del info["episodes"][0]["flags"]["closed"]
    with pytest.raises(jsonschema.ValidationError, match="'closed' is a required property"):
        jsonschema.validate(info, EVAL_INFO_SCHEMA)
