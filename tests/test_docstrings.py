"""Module docstrings say what a module is for and why, briefly: the history goes to the manual."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MODULES = sorted(
    p for folder in ("baxter_imitate", "envs", "policies") for p in (ROOT / folder).rglob("*.py")
)
MAX_LINES = 40  # issue 26: about 30 lines, measured figures on the Results page


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(ROOT)))
def test_module_docstring_is_short(path):
    doc = ast.get_docstring(ast.parse(path.read_text()))
    assert doc, f"{path.relative_to(ROOT)} has no module docstring"
    assert len(doc.splitlines()) <= MAX_LINES, (
        f"{path.relative_to(ROOT)}: a {len(doc.splitlines())}-line module docstring; keep it "
        f"to {MAX_LINES} and move measured history to docs/results.md"
    )
