"""The distribution ships every subpackage and leaks no generic top-level name."""

from __future__ import annotations

from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]


def _config() -> dict:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["tool"]["setuptools"]


def test_every_subpackage_is_listed_so_a_wheel_install_has_it():
    config = _config()
    listed = set(config["packages"])
    found = set()
    for name, folder in config["package-dir"].items():
        for init in (ROOT / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / folder)
            found.add(".".join([name, *rel.parts]))
    missing = sorted(found - listed)
    assert not missing, f"add {missing} to [tool.setuptools] packages in pyproject.toml"


def test_only_the_baxter_imitate_namespace_is_installed():
    config = _config()
    assert all(p == "baxter_imitate" or p.startswith("baxter_imitate.") for p in config["packages"])
    assert all(n.startswith("baxter_imitate") for n in config["package-dir"])
