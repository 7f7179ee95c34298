"""Griffe extension: the docstrings' reStructuredText roles as Markdown, for the API reference.

The package's docstrings are Google style with Sphinx roles (``:class:`~a.b.C```,
``:func:``, ``:data:`` ...), which mkdocstrings would print as they are. :func:`to_markdown`
turns a role naming an object of the package by its full path into a cross-reference link
(``[`C`][a.b.C]``, resolved by mkdocs-autorefs, so a stale name fails the strict build) and
any other role into inline code; ``docs/gen_pages.py`` uses it for the environment pages.
``::`` literal blocks and ``====`` tables are left alone: they read as text.
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|exc|obj):`(~?)([\w.]+)`")
PACKAGE = "baxter_imitate."


def _role(match: re.Match) -> str:
    short, path = match.group(1), match.group(2)
    text = path.rsplit(".", 1)[-1] if short else path
    if path.startswith(PACKAGE):
        return f"[`{text}`][{path}]"
    return f"`{text}`"


def to_markdown(text: str) -> str:
    """``text`` with every Sphinx role replaced by a link or inline code."""
    return ROLE.sub(_role, text)


class RstRoles(griffe.Extension):
    """Rewrite every loaded object's docstring with :func:`to_markdown`."""

    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        """Called by griffe for each module, class, function and attribute it loads."""
        if obj.docstring is not None:
            obj.docstring.value = to_markdown(obj.docstring.value)
