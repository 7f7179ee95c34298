"""Command-line pieces that several ``baxter-imitate`` subcommands read the same way.

Each subcommand's parser lives beside the code it runs (``add_cli`` in
:mod:`baxter_imitate.data.dataset`, :mod:`baxter_imitate.learning.trainer`,
:mod:`baxter_imitate.evaluation.runner`, ...), and :mod:`baxter_imitate.cli` only gathers
them. What more than one of them parses lives here, below all of them, so the imports run
one way: the command line imports the library, never the reverse. Two things are shared:

* ``KEY=VALUE`` options (``train --set``, ``eval`` and ``demo --policy-arg``), the value
  read as JSON when it parses (``k=10`` is an int, ``chain_goals=true`` a bool) and kept
  as a string otherwise;
* the worker backend of ``generate`` and ``eval`` (``--backend``, ``--ray-address``),
  which becomes a :class:`~baxter_imitate.parallel.Backend`.

This module imports nothing heavier than :mod:`baxter_imitate.parallel` (no torch, no
MuJoCo), so a parser is cheap to build.
"""

from __future__ import annotations

import argparse
import json

from baxter_imitate.parallel import BACKENDS, INSTALL_HINT, Backend


def parse_value(text: str):
    """``text`` read as JSON when it parses (numbers, booleans, null, lists), else itself."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def parse_key_value(text: str) -> tuple[str, object]:
    """``"key=value"`` -> ``("key", value)``, the value read by :func:`parse_value`.

    Dashes in the key become underscores (``--set human-align=phase`` sets
    ``human_align``).

    Raises:
        ValueError: if ``text`` has no ``=``.

    """
    if "=" not in text:
        raise ValueError(f"--set takes KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    return key.strip().replace("-", "_"), parse_value(value)


def add_backend_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--backend`` and ``--ray-address`` to a subcommand's parser."""
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="local",
        help="where the workers run: local processes, or Ray tasks (" + INSTALL_HINT + ")",
    )
    parser.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDR",
        help="the Ray cluster to use (e.g. auto, ray://head:10001); default: a local Ray "
        "started for the run",
    )


def backend_from_args(args: argparse.Namespace) -> Backend:
    """The :class:`~baxter_imitate.parallel.Backend` ``--backend`` and ``--ray-address`` name."""
    return Backend(args.backend, args.ray_address)
