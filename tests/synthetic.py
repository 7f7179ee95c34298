"""A synthetic paired dataset file in the generator's format, for tests that need one fast.

Noise images (so a crop's offset can be recovered exactly) and random vectors, written
through the generator's own writer and consolidation, so the file passes every check a
generated one does.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from baxter_imitate.data import dataset


def synthetic_demo(rng, split: str, index: int, size: int, grippers=None) -> dict:
    """One demo's arrays and attributes (noise), in the file layout.

    ``grippers``: ``(200, 2)`` gripper commands to write in place of the noise.
    """
    idx = dataset.subsample_indices(241)  # 120 control steps recorded at 20 Hz
    actions = rng.uniform(-1, 1, (200, 16)).astype(np.float32)
    if grippers is not None:
        actions[:, 14:16] = grippers
    return {
        "arrays": {
            "human/images": rng.integers(0, 256, (200, size, size, 3), dtype=np.uint8),
            "human/time_warp": np.linspace(0, 20, 200),
            "robot/images": rng.integers(0, 256, (200, size, size, 3), dtype=np.uint8),
            "robot/agent_pos": rng.uniform(-1, 1, (200, 16)).astype(np.float32),
            "robot/actions": actions,
            "robot/time_index": idx,
            "robot/time": idx / dataset.ROBOT_RECORD_HZ,
            "robot/raw_agent_pos": rng.uniform(-1, 1, (241, 16)).astype(np.float32),
            "robot/raw_actions": rng.uniform(-1, 1, (120, 16)).astype(np.float32),
        },
        "attrs": {"index": index, "split": split, "attempt": 0, "failure_reasons": "[]",
                  "config": "{}"},
    }  # fmt: skip


def write_synthetic(
    root: Path, counts: dict, size: int, task: str = "pour", seed: int = 0, grippers=None
):
    """Write ``root/synthetic.h5`` with ``counts`` demos per split; returns its path.

    ``grippers``: every demo's ``(200, 2)`` gripper commands (default: noise).
    """
    out, parts, settings = write_parts(root, counts, size, task, seed, grippers)
    dataset._consolidate(out, parts, settings)
    return out


def write_parts(
    root: Path, counts: dict, size: int, task: str = "pour", seed: int = 0, grippers=None
):
    """The part files of ``root/synthetic.h5``, not yet consolidated: ``(out, parts, settings)``."""
    out, parts = Path(root) / "synthetic.h5", Path(root) / "synthetic.h5.parts"
    rng = np.random.default_rng(seed)
    for split, n in counts.items():
        (parts / split).mkdir(parents=True)
        for i in range(n):
            with h5py.File(parts / split / f"demo_{i}.h5", "w") as f:
                dataset.write_demo_group(
                    f.create_group("demo"), synthetic_demo(rng, split, i, size, grippers)
                )
    settings = dataset.GenerateSettings(task, *counts.values(), image_size=size)
    return out, parts, settings
