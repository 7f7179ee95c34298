"""The Ray backend (``--backend ray``) gives what the local backend gives, on a local Ray.

One local Ray with 2 CPUs serves the module. A tiny dataset (3 demos at 32 px) generated with
Ray, resuming a part file the local backend wrote, is byte-identical to the local file; a
tiny evaluation (hold_still, 2 episodes) has the same per-episode records and video, resumes
a local run, and builds its policy once per Ray worker process, not once per episode (3
episodes on 2 workers: at most 2 builds, none twice in one process).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import h5py
import pytest

from baxter_imitate import parallel
from baxter_imitate.cli import main
from baxter_imitate.data import dataset
from baxter_imitate.evaluation.runner import EvalSettings, evaluate
from baxter_imitate.policy import HoldStill

SIZE = 32
SEED = 3
GEN = ["--task", "pour", "--n-train", "2", "--n-val", "0", "--n-test", "1"]
GEN += ["--image-size", str(SIZE), "--seed", str(SEED), "--no-progress"]
EVAL = EvalSettings(policy="hold_still", task="place", episodes=2, image_size=SIZE)


@pytest.fixture(scope="module")
def ray_local():
    """A local Ray with 2 CPUs for the module; the backend uses it rather than starting one."""
    ray = pytest.importorskip("ray", reason=f"Ray is not installed ({parallel.INSTALL_HINT})")
    with pytest.MonkeyPatch.context() as mp:
        # the workers import this module for CountingHoldStill (module:Class), as a user's
        # own package would be importable on every node
        here = str(Path(__file__).parent)
        mp.setenv("PYTHONPATH", os.pathsep.join(filter(None, [here, os.environ.get("PYTHONPATH")])))
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    try:
        yield ray
    finally:
        ray.shutdown()


class CountingHoldStill(HoldStill):
    """hold_still that appends its process id to ``builds_log`` each time it is built."""

    def __init__(self, builds_log: str) -> None:
        super().__init__()
        with open(builds_log, "a") as f:
            f.write(f"{os.getpid()}\n")


def _without_wall_times(info: dict) -> dict:
    info = dict(
        info, episodes=[{k: v for k, v in e.items() if k != "wall_s"} for e in info["episodes"]]
    )
    info.pop("wall_s_this_run")
    return info


# ---------------------------------------------------------------------------- generate
def test_generate_on_ray_resumes_a_local_run_and_writes_the_same_bytes(ray_local, tmp_path):
    local = tmp_path / "local.h5"
    assert main(["generate", *GEN, "--out", str(local), "--workers", "1"]) == 0
    # an interrupted local run: one finished part file (the local file's demo, as the part
    # file it was copied from held it), the rest left to Ray
    out = tmp_path / "ray.h5"
    parts = dataset._parts_dir(out)
    dataset._prepare_parts(parts, dataset.GenerateSettings("pour", 2, 0, 1, SIZE, SEED), out)
    with h5py.File(local, "r") as src, h5py.File(dataset._part_path(parts, "train", 1), "w") as f:
        src.copy(src["data/train/demo_1"], f, name="demo")
    result = dataset.generate(
        "pour", out, 2, 0, 1, image_size=SIZE, seed=SEED, workers=2, progress=False, log=None,
        backend="ray",
    )  # fmt: skip
    assert (result["resumed"], result["generated"], result["workers"]) == (1, 2, 2)
    assert result["backend"] == "ray (local)"
    assert not parts.exists()
    assert out.read_bytes() == local.read_bytes()


# ---------------------------------------------------------------------------- evaluate
@pytest.fixture(scope="module")
def local_eval(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval") / "local"
    return out, evaluate(EVAL, out, workers=1, videos=1, progress=False, log=None)


def test_eval_on_ray_gives_the_local_records_and_video(ray_local, local_eval, tmp_path, capsys):
    local_out, local_info = local_eval
    out = tmp_path / "ray"
    args = ["eval", "--policy", "hold_still", "--task", "place", "--episodes", "2"]
    args += ["--image-size", str(SIZE), "--videos", "1", "--workers", "2", "--no-progress"]
    assert main([*args, "--backend", "ray", "--out", str(out)]) == 0, capsys.readouterr().err
    info = json.loads((out / "eval_info.json").read_text())
    assert [e["index"] for e in info["episodes"]] == [0, 1]
    assert _without_wall_times(info) == _without_wall_times(json.loads(json.dumps(local_info)))
    # the settings file does not name the backend: either resumes the other's run
    assert (out / "settings.json").read_bytes() == (local_out / "settings.json").read_bytes()
    video = "videos/episode_000.mp4"
    assert (out / video).read_bytes() == (local_out / video).read_bytes()


def test_eval_on_ray_resumes_a_local_run(ray_local, local_eval, tmp_path):
    local_out, local_info = local_eval
    out = tmp_path / "resumed"
    shutil.copytree(local_out, out)
    journal = out / "episodes.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text(next(line for line in lines if json.loads(line)["index"] == 0))
    messages = []
    info = evaluate(EVAL, out, workers=2, progress=False, log=messages.append, backend="ray")
    assert any("1 of 2 episodes already finished" in m for m in messages)
    assert _without_wall_times(info) == _without_wall_times(local_info)
    assert len(journal.read_text().splitlines()) == 2


def test_ray_workers_build_the_policy_once_per_process(ray_local, tmp_path):
    log = tmp_path / "builds.txt"
    settings = EvalSettings(
        policy=f"{__name__}:CountingHoldStill", task="place", episodes=3, image_size=SIZE,
        options=(("builds_log", str(log)),),
    )  # fmt: skip
    info = evaluate(settings, tmp_path / "out", workers=2, progress=False, log=None, backend="ray")
    assert len(info["episodes"]) == 3
    pids = log.read_text().split()
    assert len(set(pids)) == len(pids) < 3, f"policy builds by process: {pids}"


# ---------------------------------------------------------------------------- refusals
def test_missing_ray_names_the_extra(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # as if Ray were not installed
    with pytest.raises(ValueError, match=r"pip install 'baxter-imitate\[ray\]'"):
        parallel.run(print, [(1,)], print, tmp_path, backend="ray")
    assert main(["generate", *GEN, "--out", str(tmp_path / "x.h5"), "--backend", "ray"]) == 2
    assert "--backend ray needs Ray, which is not installed" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # refused before any work


def test_backend_settings_are_checked(capsys, tmp_path):
    with pytest.raises(ValueError, match="--backend must be one of local, ray"):
        parallel.Backend("dask")
    args = ["eval", "--policy", "hold_still", "--episodes", "1", "--out", str(tmp_path)]
    assert main([*args, "--ray-address", "auto"]) == 2
    assert "--ray-address auto needs --backend ray" in capsys.readouterr().err
