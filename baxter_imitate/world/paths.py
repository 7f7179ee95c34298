"""Locate the asset files shipped as package data (works installed and editable)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def asset_path(*parts: str) -> Path:
    """Return the filesystem path of a shipped asset, e.g. ``asset_path("baxter", "baxter.xml")``.

    Raises:
        FileNotFoundError: if the asset does not exist, naming the path that was looked up.

    """
    path = Path(str(resources.files("baxter_imitate.assets").joinpath(*parts)))
    if not path.exists():
        raise FileNotFoundError(
            f"asset {'/'.join(parts)!r} not found at {path}; is baxter-imitate installed "
            "with its package data (pip install -e .)?"
        )
    return path
