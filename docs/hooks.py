"""MkDocs hook: lay out the package's sources as they install, for the API reference.

pyproject.toml maps folders of the checkout to the package's names (``envs/`` installs as
``baxter_imitate.envs``, ``policies/`` as ``baxter_imitate.policies``). mkdocstrings reads
the sources without importing them (griffe), from folders laid out by name, so before
anything is read this hook writes ``build/docs-api-src/``: a ``baxter_imitate`` folder of
links to the checkout's files, one link per mapped package. The links are rewritten only
where they are missing or stale, so two builds at once find the same tree.
"""

from __future__ import annotations

from pathlib import Path

import tomllib
from mkdocs.plugins import event_priority

ROOT = Path(__file__).resolve().parents[1]
MIRROR = ROOT / "build" / "docs-api-src"  # mkdocs.yml's mkdocstrings `paths`


def _link(link: Path, target: Path) -> None:
    if link.is_symlink() and link.resolve() == target.resolve():
        return
    if link.is_symlink() or link.exists():
        link.unlink()
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target)


def write_mirror(root: Path = ROOT, mirror: Path = MIRROR) -> Path:
    """Link ``mirror/<package path>`` to each folder pyproject.toml maps; returns ``mirror``."""
    with open(root / "pyproject.toml", "rb") as f:
        package_dir = tomllib.load(f)["tool"]["setuptools"]["package-dir"]
    top = mirror / "baxter_imitate"
    mapped = {name.split(".", 1)[1] for name in package_dir if "." in name}
    entries = {
        e.name: e
        for e in (root / package_dir["baxter_imitate"]).iterdir()
        if e.name not in mapped and e.name != "__pycache__"
    }
    for name, entry in entries.items():
        _link(top / name, entry)
    for stale in top.iterdir():  # a module removed from the checkout leaves the reference
        if stale.is_symlink() and stale.name not in {*entries, *mapped}:
            stale.unlink()
    for name, folder in package_dir.items():
        if "." in name:
            _link(mirror.joinpath(*name.split(".")), root / folder)
    return mirror


@event_priority(100)  # before mkdocstrings starts its handler on the `paths` above
def on_config(config):
    """Write the source tree the API reference is read from."""
    write_mirror()
    return config
