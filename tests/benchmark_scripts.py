"""The benchmark scripts as modules, for tests (``benchmarks/`` is not a package)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load_benchmark(stem: str):
    """``benchmarks/<stem>.py`` as a freshly executed module named ``benchmark_<stem>``.

    It is registered in ``sys.modules`` first, as dataclasses defined in a script look their
    module up there.
    """
    spec = importlib.util.spec_from_file_location(f"benchmark_{stem}", BENCHMARKS / f"{stem}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
