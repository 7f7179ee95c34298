"""Speed and size of the paired dataset: generation, storage and PyTorch loading.

1. Generation: a small file (``--demos`` demos of the task, split like the paper's file) is
   generated at each ``--sizes`` with ``--workers`` worker processes; reported are demos per
   minute per worker (wall clock in the worker and CPU seconds per demo), the file size per
   demo, and the extrapolated wall time of the paper-sized file (289 demos: 230/29/30).
2. Loading: DataLoader samples per second for each dataset class of
   :mod:`baxter_imitate.data.loaders` on the largest file, ``--batch-size`` 32, with 0 and
   ``--loader-workers`` worker processes.

The target is the full pouring file (289 demos at 128x128) in under 15 minutes on a 2-core
machine. Other processes on the machine slow the wall-clock figures; the CPU seconds per
demo are what to compare across runs.

    python benchmarks/dataset.py                          # pour, 64 and 128 px, 8 demos
    python benchmarks/dataset.py --task place --demos 12 --json dataset.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from baxter_imitate.data import dataset
from baxter_imitate.doctor import versions

PAPER_DEMOS = sum(dataset.DEFAULT_COUNTS.values())


def _split(n: int) -> tuple[int, int, int]:
    """``n`` demos split roughly as the paper's 230/29/30 (at least one val and test)."""
    n_test = max(1, round(n * 30 / PAPER_DEMOS)) if n >= 3 else 0
    n_val = max(1, round(n * 29 / PAPER_DEMOS)) if n >= 3 else 0
    return n - n_val - n_test, n_val, n_test


def bench_generation(task: str, size: int, demos: int, workers: int, root: Path) -> dict:
    out = root / f"{task}_{size}.h5"
    n_train, n_val, n_test = _split(demos)
    start = time.perf_counter()
    result = dataset.generate(
        task, out, n_train, n_val, n_test, image_size=size, seed=0, workers=workers,
        progress=False, log=None,
    )  # fmt: skip
    wall = time.perf_counter() - start  # including worker start-up and the final copy
    wall_rate = demos / wall * 60
    return {
        "task": task,
        "image_size": size,
        "demos": demos,
        "workers": result["workers"],
        "wall_s": wall,
        "demos_per_min": wall_rate,
        "demos_per_min_per_worker": result["demos_per_minute_per_worker"],
        "cpu_s_per_demo": result["cpu_seconds_per_demo"],
        "mb_per_demo": result["bytes"] / demos / 1e6,
        "paper_file_min": PAPER_DEMOS / wall_rate,
        "paper_file_gb": result["bytes"] / demos * PAPER_DEMOS / 1e9,
        "retried_failures": sum(result["failures"].values()),
        "path": str(out),
    }


def bench_loading(path: str, loader_workers: int, batch_size: int, seconds: float) -> list:
    import torch
    from torch.utils.data import DataLoader

    from baxter_imitate.data import loaders as data

    torch.set_num_threads(1)
    rows = []
    for cls in (data.GoalGeneratorDataset, data.InverseModelDataset, data.EndToEndDataset):
        ds = cls(path, "train")
        for workers in sorted({0, loader_workers}):
            loader = DataLoader(
                ds, batch_size=batch_size, shuffle=True, num_workers=workers, drop_last=True,
                persistent_workers=workers > 0,
            )  # fmt: skip
            n, start = 0, None
            deadline = None
            while deadline is None or time.perf_counter() < deadline:
                for batch in loader:
                    if start is None:  # the first batch pays for worker start-up
                        start = time.perf_counter()
                        deadline = start + seconds
                        continue
                    n += len(batch["target"])
                    if time.perf_counter() >= deadline:
                        break
            rate = n / (time.perf_counter() - start)
            rows.append(
                {
                    "dataset": cls.__name__,
                    "num_workers": workers,
                    "batch_size": batch_size,
                    "samples_per_s": rate,
                    "input_shape": list(ds[0]["input"].shape),
                }
            )
            del loader
        ds.close()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", choices=("pour", "place"), default="pour")
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 128])
    parser.add_argument("--demos", type=int, default=8, help="demos per generated file")
    parser.add_argument("--workers", type=int, default=None, help="default: all cores")
    parser.add_argument("--loader-workers", type=int, default=2)
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--seconds", type=float, default=5.0, help="per loading measurement")
    parser.add_argument("--keep", type=Path, default=None, help="keep the files in this folder")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    v = versions()
    print(f"baxter-imitate {v['baxter-imitate']}, mujoco {v['mujoco']}, torch {v['torch']}")
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        gen = []
        print(
            f"\n{'size':>5} {'demos':>5} {'wkrs':>4} {'wall s':>7} {'demo/min':>8} "
            f"{'/worker':>7} {'cpu s/demo':>10} {'MB/demo':>7} {'289 demos':>10} {'GB':>5}"
        )
        for size in args.sizes:
            r = bench_generation(args.task, size, args.demos, args.workers, root)
            gen.append(r)
            print(
                f"{size:>5} {r['demos']:>5} {r['workers']:>4} {r['wall_s']:>7.1f} "
                f"{r['demos_per_min']:>8.1f} {r['demos_per_min_per_worker']:>7.1f} "
                f"{r['cpu_s_per_demo']:>10.2f} {r['mb_per_demo']:>7.2f} "
                f"{r['paper_file_min']:>7.1f} min {r['paper_file_gb']:>5.2f}"
            )
        largest = max(gen, key=lambda r: r["image_size"])
        print(f"\nDataLoader on the {largest['image_size']} px file, batch {args.batch_size}:")
        load = bench_loading(largest["path"], args.loader_workers, args.batch_size, args.seconds)
        for r in load:
            print(
                f"  {r['dataset']:<22} num_workers={r['num_workers']}  "
                f"{r['samples_per_s']:>8.0f} samples/s  input {tuple(r['input_shape'])}"
            )
    if args.json:
        args.json.write_text(
            json.dumps({"versions": v, "generation": gen, "loading": load}, indent=2)
        )
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
