"""The README's plug-in example runs as written: its Python file and its eval command."""

from __future__ import annotations

import json
import re
import runpy
import shlex
import sys
from pathlib import Path

import pytest

from baxter_imitate.cli import main

README = Path(__file__).resolve().parents[1] / "README.md"


def _block(marker: str) -> str:
    """The first fenced code block after ``<!-- plugin-example: MARKER -->``."""
    text = README.read_text()
    start = text.find(f"<!-- plugin-example: {marker} -->")
    assert start >= 0, f"README.md lost its `<!-- plugin-example: {marker} -->` marker"
    match = re.compile(r"```[a-z]*\n(.*?)```", re.S).search(text, start)
    assert match, f"no code block after the {marker} marker"
    return match.group(1)


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A user's folder holding the README's my_policy.py, as the current folder.

    Both examples run in this process (the episodes' human demos are recorded once), with
    the folder off sys.path, as under the ``baxter-imitate`` console script.
    """
    (tmp_path / "my_policy.py").write_text(_block("my_policy.py"))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))])
    monkeypatch.delitem(sys.modules, "my_policy", raising=False)
    yield tmp_path
    sys.modules.pop("my_policy", None)


def _check(result_dir: Path) -> None:
    info = json.loads((result_dir / "eval_info.json").read_text())
    assert info["settings"]["policy"] == "my_policy:StartPose"
    assert info["settings"]["options"] == {"grip": 0.0}
    assert info["aggregate"]["episodes"] == 2
    assert all(e["steps"] == 200 for e in info["episodes"])


def test_the_example_and_its_command_run_as_written(folder, capsys):
    # `python my_policy.py`
    runpy.run_path(str(folder / "my_policy.py"), run_name="__main__")
    _check(folder / "results" / "start_pose-pour")
    assert "'count': 0" in capsys.readouterr().out  # holding still never pours
    # the `baxter-imitate eval ...` line
    argv = shlex.split(_block("shell").strip())
    assert argv[0] == "baxter-imitate"
    assert main([*argv[1:], "--no-progress"]) == 0
    _check(folder / "results" / "start_pose-pour-cli")
