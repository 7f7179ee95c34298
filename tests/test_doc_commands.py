"""Every shell and Python block of the README and the manual runs, so the docs cannot drift.

A block is marked by an HTML comment on the line before its fence (invisible on GitHub and
in the built site):

* ``<!-- runnable -->``: the block runs as written. A page's runnable blocks run in order in
  one fresh folder (a later block may read what an earlier one wrote), so they are toy-sized.
* ``<!-- runnable: args -->``: for the long commands, each is checked without running it:
  ``baxter-imitate ...`` against the command's own parser, ``python SCRIPT ...`` against
  ``SCRIPT --help`` (every ``--flag`` it uses must be listed), ``pip install`` against
  pyproject.toml's extras and ``.ci/run``'s torch pin.
* ``<!-- plugin-example: ... -->``: the README's plug-in example, which
  ``tests/test_readme_plugin.py`` runs.

Every ``bash`` and ``python`` block must carry one of them.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import io
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

from baxter_imitate.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.M | re.S)
MARKER = re.compile(r"<!-- (runnable(?:: args)?|plugin-example: [^>]*?) -->")
LANGUAGES = {"bash": "bash", "sh": "bash", "shell": "bash", "python": "python"}
# commands the args check accepts as they are: the tests, the linters and the manual's build
ACCEPTED = {("python", "-m", "pytest"), ("ruff",), ("mkdocs",)}


def blocks(page: Path) -> list[tuple[str, str, str]]:
    """``(marker, language, code)`` of every bash or Python block of a page, in order."""
    text = page.read_text()
    found = []
    for match in FENCE.finditer(text):
        language = LANGUAGES.get(match.group(1))
        if language is None:
            continue
        before = text[: match.start()].rstrip().rsplit("\n", 1)[-1]
        marker = MARKER.fullmatch(before.strip())
        found.append((marker.group(1) if marker else "", language, match.group(2)))
    return found


def _name(page: Path) -> str:
    return page.relative_to(ROOT).as_posix()


def _with(kind: str) -> list:
    return [pytest.param(p, id=_name(p)) for p in PAGES if any(m == kind for m, _, _ in blocks(p))]


def test_every_block_is_marked():
    unmarked = [
        f"{_name(p)}: {code.splitlines()[0] if code else ''}"
        for p in PAGES
        for marker, _, code in blocks(p)
        if not marker
    ]
    assert not unmarked, "mark these <!-- runnable --> or <!-- runnable: args -->: " + "; ".join(
        unmarked
    )


def test_the_readme_opens_with_the_install_and_the_test_command_ci_runs():
    readme = (ROOT / "README.md").read_text()
    first = FENCE.search(readme)
    assert readme[: first.start()].count("\n") <= 3, "the two commands must open the README"
    install, test = first.group(2).strip().splitlines()
    ci = (ROOT / ".ci" / "run").read_text()
    assert install.startswith("pip install torch==") and "pip install -e '.[dev]'" in install
    assert f"\n{test}\n" in ci, f".ci/run must run the README's test command {test!r}"
    assert "python -m pip install -q -e '.[dev" in ci


# ---------------------------------------------------------------------------- runnable
@pytest.mark.parametrize("page", _with("runnable"))
def test_runnable_blocks_run(page, tmp_path):
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    for i, (marker, language, code) in enumerate(blocks(page)):
        if marker != "runnable":
            continue
        script = tmp_path / f"block_{i}.{'py' if language == 'python' else 'sh'}"
        script.write_text(code)
        command = [sys.executable, script.name] if language == "python" else [
            "bash", "-euo", "pipefail", script.name]  # fmt: skip
        run = subprocess.run(
            command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900
        )
        assert run.returncode == 0, (
            f"{_name(page)}, block {i} failed ({run.returncode}):\n{code}\n"
            f"--- stdout\n{run.stdout[-3000:]}\n--- stderr\n{run.stderr[-3000:]}"
        )


# ---------------------------------------------------------------------------- args
def commands(code: str) -> list[list[str]]:
    """The commands of a shell block as argument lists: lines joined, ``NAME="..."`` expanded."""
    variables, found = {}, []
    for line in code.replace("\\\n", " ").splitlines():
        assignment = re.fullmatch(r'\s*([A-Z_][A-Z0-9_]*)="([^"]*)"\s*', line)
        if assignment:
            variables[assignment.group(1)] = assignment.group(2)
            continue
        for name, value in variables.items():
            line = line.replace(f"${name}", value)
        words = shlex.split(line, comments=True)
        while words:
            end = words.index("&&") if "&&" in words else len(words)
            command, words = words[:end], words[end + 1 :]
            if ">" in command:  # a redirection: not an argument
                command = command[: command.index(">")]
            found.append(command)
    return found


@functools.cache
def _help(script: str) -> str:
    run = subprocess.run(
        [sys.executable, script, "--help"], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, f"{script} --help failed: {run.stderr[-2000:]}"
    return run.stdout


def _extras() -> set[str]:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return set(tomllib.load(f)["project"]["optional-dependencies"])


def check(command: list[str]) -> None:
    """Fail if ``command`` would not parse (see the module docstring)."""
    head = command[0]
    if any(tuple(command[: len(a)]) == a for a in ACCEPTED):
        return
    if head == "baxter-imitate":
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                build_parser().parse_args(command[1:])
            except SystemExit as exit_:
                assert exit_.code == 0, f"{shlex.join(command)}: {err.getvalue()}"
    elif head == "python" and command[1] == "-m":
        assert importlib.util.find_spec(command[2]), f"no module {command[2]}"
    elif head == "python":
        script = command[1]
        assert (ROOT / script).is_file(), f"no script {script}"
        text = _help(script)
        for word in command[2:]:
            flag = word.split("=", 1)[0]
            if flag.startswith("--"):
                assert re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", text), (
                    f"{script} has no {flag} (its --help)"
                )
    elif head == "pip" and command[1] == "install":
        ci = (ROOT / ".ci" / "run").read_text()
        for spec in command[2:]:
            for extras in re.findall(r"\[([\w,-]+)\]", spec):
                assert set(extras.split(",")) <= _extras(), f"no extra {extras} in pyproject.toml"
            if spec.startswith("torch=="):
                assert spec in ci, f".ci/run installs another torch than {spec}"
    else:
        raise AssertionError(f"the args check does not know how to check {shlex.join(command)}")


@pytest.mark.parametrize("page", _with("runnable: args"))
def test_long_commands_parse(page):
    checked = 0
    for marker, language, code in blocks(page):
        if marker == "runnable: args":
            assert language == "bash", f"{_name(page)}: only shell blocks take the args check"
            for command in commands(code):
                check(command)
                checked += 1
    assert checked


def test_the_args_check_catches_a_stale_command():
    with pytest.raises(AssertionError, match="--no-such-flag"):
        check(["baxter-imitate", "eval", "--policy", "expert", "--out", "x", "--no-such-flag"])
    with pytest.raises(AssertionError, match="has no --no-such-flag"):
        check(["python", "benchmarks/vector_env.py", "--no-such-flag"])
    with pytest.raises(AssertionError, match="no extra"):
        check(["pip", "install", "-e", ".[nosuchextra]"])
    assert commands('A="--data x.h5"\nbaxter-imitate train daml $A --out r  # c\\\n') == [
        ["baxter-imitate", "train", "daml", "--data", "x.h5", "--out", "r"]
    ]
