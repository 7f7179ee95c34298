"""The package's imports run one way: no import circle, and nothing imports the command line.

The modules are read with :mod:`ast` (nothing is imported), from the folders
``[tool.setuptools] package-dir`` in pyproject.toml maps to the package's names.
"""

from __future__ import annotations

import ast
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]


def _modules() -> dict[str, Path]:
    """Every module of the package by its dotted name (a package by its own name)."""
    with open(ROOT / "pyproject.toml", "rb") as f:
        package_dir = tomllib.load(f)["tool"]["setuptools"]["package-dir"]
    found = {}
    for name, folder in package_dir.items():
        if name == "baxter_imitate.assets":
            continue
        for path in (ROOT / folder).rglob("*.py"):
            parts = list(path.relative_to(ROOT / folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join([name, *parts])] = path
    return found


def _skipped(node: ast.If) -> bool:
    """``if __name__ == "__main__":`` (an entry point) or ``if TYPE_CHECKING:``."""
    test = node.test
    if isinstance(test, ast.Compare) and isinstance(test.left, ast.Name):
        return test.left.id == "__name__"
    return isinstance(test, ast.Name) and test.id == "TYPE_CHECKING"


def _imports(path: Path, modules: dict, at_import_only: bool) -> set[str]:
    """The package's modules that ``path`` imports: at import time only, or anywhere."""

    def owner(name: str) -> str | None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    found = set()

    def visit(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _skipped(child):
                continue
            if at_import_only and isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            if isinstance(child, ast.Import):
                found.update(owner(a.name) for a in child.names)
            elif isinstance(child, ast.ImportFrom) and child.module and not child.level:
                found.update(owner(f"{child.module}.{a.name}") for a in child.names)
            visit(child)

    visit(ast.parse(path.read_text()))
    return found - {None}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph`` (its modules in order), or ``None``."""
    state, path = {}, []

    def walk(node):
        state[node] = "open"
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (found := walk(nxt)):
                return found
        state[node] = "done"
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := walk(node)):
            return found
    return None


def test_the_module_graph_at_import_time_has_no_circle():
    modules = _modules()
    assert "baxter_imitate.cli" in modules and "baxter_imitate.policies.hierarchy" in modules
    graph = {m: _imports(p, modules, at_import_only=True) - {m} for m, p in modules.items()}
    circle = _cycle(graph)
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_nothing_but_an_entry_point_imports_the_command_line():
    modules = _modules()
    importers = sorted(
        m
        for m, p in modules.items()
        if m != "baxter_imitate.cli"
        and "baxter_imitate.cli" in _imports(p, modules, at_import_only=False)
    )
    assert not importers, f"{importers} import baxter_imitate.cli: use baxter_imitate.arguments"


def test_the_shared_argument_helpers_import_no_library_layer():
    modules = _modules()
    used = _imports(modules["baxter_imitate.arguments"], modules, at_import_only=False)
    assert used <= {"baxter_imitate.parallel"}


def test_the_circle_check_finds_a_circle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
