"""Griffe extension: the package's docstring conventions, read the way mkdocstrings needs them.

The package's docstrings are Google style with two habits griffe does not know:

* Sphinx roles (``:class:`~a.b.C```, ``:func:``, ``:data:`` ...), which mkdocstrings would
  print as they are. :func:`to_markdown` turns a role naming an object of the package by its
  full path into a cross-reference link (``[`C`][a.b.C]``, resolved by mkdocs-autorefs, so a
  stale name fails the strict build) and any other role into inline code;
  ``docs/gen_pages.py`` uses it for the environment pages.
* Several parameters described on one line (``color_name, base_color_name: ...``), which
  :func:`split_shared_params` turns into one entry per name, so griffe can still check that
  every documented parameter is in the signature.

``::`` literal blocks and ``====`` tables are left alone: they read as text.
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|exc|obj):`(~?)([\w.]+)`")
ARGS = re.compile(r"^(\s*)(?:Args|Arguments|Parameters):\s*$")
SHARED = re.compile(r"^(\s+)(\w+(?:, \w+)+): (.*)$")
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


def split_shared_params(text: str) -> str:
    """``a, b: text`` in an Args section becomes ``a: text`` and ``b: text``."""
    out, section = [], None
    for line in text.splitlines():
        indent = len(line) - len(line.lstrip())
        if section is not None and line.strip() and indent <= section:
            section = None
        if (args := ARGS.match(line)) is not None:
            section = len(args.group(1))
        elif section is not None and (shared := SHARED.match(line)) is not None:
            pad, names, rest = shared.groups()
            out += [f"{pad}{name}: {rest}" for name in names.split(", ")]
            continue
        out.append(line)
    return "\n".join(out)


class RstRoles(griffe.Extension):
    """Rewrite every loaded object's docstring with both conversions above."""

    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        """Called by griffe for each module, class, function and attribute it loads."""
        if obj.docstring is not None:
            obj.docstring.value = split_shared_params(to_markdown(obj.docstring.value))
