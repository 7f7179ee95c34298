"""Paired dataset generation: layout, attributes, determinism, resume after a kill, CLI, errors.

One small file (2 train, 1 val, 1 test demos at 64 pixels, one worker) is generated once;
the resume test regenerates it with two workers, killing first a worker and then the whole
run, and compares every array.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import h5py
import numpy as np
import pytest

from baxter_imitate.cli import main
from baxter_imitate.data import dataset
from baxter_imitate.data.dataset import DatasetError
from baxter_imitate.tasks.config import TaskConfig
from baxter_imitate.world import robot

SIZE = 64
COUNTS = {"train": 2, "val": 1, "test": 1}
ARGS = [
    "--task",
    "pour",
    "--n-train",
    "2",
    "--n-val",
    "1",
    "--n-test",
    "1",
    "--image-size",
    str(SIZE),
    "--seed",
    "7",
    "--no-progress",
]


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ds") / "pour.h5"
    assert main(["generate", *ARGS, "--out", str(out), "--workers", "1"]) == 0
    return out


def _arrays(path: Path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
            out[name + "@attrs"] = {k: v for k, v in obj.attrs.items() if k != "complete"}

        f["data"].visititems(visit)
    return out


def _assert_same_data(a: Path, b: Path) -> None:
    x, y = _arrays(a), _arrays(b)
    assert x.keys() == y.keys()
    for key in x:
        if key.endswith("@attrs"):
            assert json.dumps(x[key], default=str, sort_keys=True) == json.dumps(
                y[key], default=str, sort_keys=True
            ), key
        else:
            assert x[key].dtype == y[key].dtype and np.array_equal(x[key], y[key]), key


# ---------------------------------------------------------------------------- layout
def test_layout_and_file_attributes(small):
    import mujoco

    import baxter_imitate

    with h5py.File(small, "r") as f:
        a = f.attrs
        assert a["format_version"] == dataset.FORMAT_VERSION and a["complete"]
        assert a["package_version"] == baxter_imitate.__version__
        assert a["mujoco_version"] == mujoco.__version__
        assert a["env_id"] == "BaxterImitate/Pour-v1"
        assert json.loads(a["env_kwargs"])["image_size"] == SIZE
        assert json.loads(a["env_args"])["env_name"] == "BaxterImitate/Pour-v1"
        assert a["image_size"] == SIZE and a["n_steps"] == 200 and a["seed"] == 7
        assert json.loads(a["splits"]) == COUNTS and a["total"] == 4
        assert json.loads(a["object_sets"]) == {"train": "train", "val": "train", "test": "novel"}
        assert set(json.loads(a["failures"])) == set(COUNTS)
        assert "mujoco" in json.loads(a["versions"])
        assert json.loads(a["settings"])["n_train"] == 2
        assert sorted(f["data"]) == sorted(COUNTS)
        for split, n in COUNTS.items():
            g = f["data"][split]
            assert g.attrs["num_demos"] == n and sorted(g) == [f"demo_{i}" for i in range(n)]
            for i in range(n):
                demo = g[f"demo_{i}"]
                assert demo.attrs["complete"] and demo.attrs["num_samples"] == 200
                assert demo.attrs["split"] == split and demo.attrs["index"] == i
                for cam in ("human", "robot"):
                    images = demo[f"{cam}/images"]
                    assert images.shape == (200, SIZE, SIZE, 3) and images.dtype == np.uint8
                    assert images.chunks == (1, SIZE, SIZE, 3)
                    assert images.compression == "gzip"
                for key in ("robot/agent_pos", "robot/actions"):
                    assert demo[key].shape == (200, 16) and demo[key].dtype == np.float32
                assert demo["human/time_warp"].shape == (200,)
                raw = int(demo.attrs["robot_raw_length"])
                assert demo["robot/raw_agent_pos"].shape == (raw, 16)
                assert demo.attrs["robot_record_hz"] == 20  # two frames per control step
                assert demo["robot/raw_actions"].shape == ((raw - 1) // 2, 16)
                assert raw == 2 * len(demo["robot/raw_actions"]) + 1
    # failures recorded in the file equal the retries the demos needed
    with h5py.File(small, "r") as f:
        failures = json.loads(f.attrs["failures"])
        for split, n in COUNTS.items():
            attempts = sum(int(f["data"][split][f"demo_{i}"].attrs["attempt"]) for i in range(n))
            assert failures[split] == attempts


def test_demos_are_successful_and_within_limits(small):
    lo = np.concatenate([robot.ARM_JOINT_LIMITS[:, 0], [0.0, 0.0]]) - 1e-3
    hi = np.concatenate([robot.ARM_JOINT_LIMITS[:, 1], [1.0, 1.0]]) + 1e-3
    with h5py.File(small, "r") as f:
        for split in COUNTS:
            for name, demo in f["data"][split].items():
                joints = demo["robot/agent_pos"][()]
                assert np.all(joints >= lo) and np.all(joints <= hi), name
                assert np.all(np.isfinite(joints))
                assert json.loads(demo.attrs["robot_success"])["is_success"]
                idx = demo["robot/time_index"][()]
                raw = int(demo.attrs["robot_raw_length"])
                assert idx[0] == 0 and idx[-1] == raw - 1
                assert raw > 200 and np.all(np.diff(idx) > 0)  # a true subsample: no repeats
                assert np.array_equal(joints, demo["robot/raw_agent_pos"][()][idx])
                np.testing.assert_allclose(demo["robot/time"][()], idx / 20.0)
                assert np.all(np.diff(demo["human/time_warp"][()]) >= 0)
                assert demo.attrs["human_raw_length"] > 0
                # the robot video moves: first and last frames differ
                images = demo["robot/images"]
                assert not np.array_equal(images[0], images[199])


def test_human_and_robot_share_one_task_configuration(small):
    from baxter_imitate.tasks.experts.human import record_human_demo
    from baxter_imitate.tasks.sim import TaskSim

    with h5py.File(small, "r") as f:
        for split in COUNTS:
            object_set = dataset.SPLIT_OBJECT_SETS[split]
            for demo in f["data"][split].values():
                config = TaskConfig.from_json(demo.attrs["config"])
                assert config.task == "pour" and config.object_set == object_set
                assert demo.attrs["object_set"] == object_set
        demo = f["data/train/demo_0"]
        config = TaskConfig.from_json(demo.attrs["config"])
        human_video = demo["human/images"][()]
        joints0 = demo["robot/agent_pos"][0]
        seeds = int(demo.attrs["config_seed"]), int(demo.attrs["demo_seed"])
        attempt = int(demo.attrs["attempt"])
    assert dataset.demo_seeds(7, "train", 0, attempt) == seeds
    # the same configuration replays the robot's start and the human's whole video
    np.testing.assert_array_equal(TaskSim(config).agent_pos(), joints0)
    replay = record_human_demo(
        config.with_actor("human"), np.random.default_rng(seeds[1]), image_size=SIZE
    )
    np.testing.assert_array_equal(np.asarray(replay.video), human_video)
    # and so does the environment, given the demo's configuration and demo seed
    env = gym.make("BaxterImitate/Pour-v1", image_size=SIZE)
    obs, info = env.reset(options={"task_config": config, "demo_seed": seeds[1]})
    np.testing.assert_array_equal(info["human_demo"], human_video)
    np.testing.assert_array_equal(obs["agent_pos"], joints0)
    # replay_options gives the same episode with the stored video, nothing re-rendered
    obs2, info2 = env.reset(options=dataset.replay_options(small, "train", 0))
    env.close()
    np.testing.assert_array_equal(info2["human_demo"], human_video)
    np.testing.assert_array_equal(obs2["pixels"]["head"], obs["pixels"]["head"])
    with pytest.raises(ValueError, match="image_size is 32"):
        gym.make("BaxterImitate/Pour-v1", image_size=32).reset(
            options=dataset.replay_options(small, "train", 0)
        )


def test_action_labels_carry_the_gripper_commands(small):
    with h5py.File(small, "r") as f:
        for demo in f["data/train"].values():
            config = TaskConfig.from_json(demo.attrs["config"])
            acting = 14 + robot.ARMS.index(config.arm)
            actions, obs = demo["robot/actions"][()], demo["robot/agent_pos"][()]
            raw = demo["robot/raw_actions"][()]
            np.testing.assert_array_equal(actions[:, :14], obs[:, :14])
            # pouring holds the cup throughout: the command is closed, the opening is not
            assert np.all(actions[:, acting] == 0.0) and np.all(obs[:, acting] > 0.3)
            assert set(np.unique(actions[:, 14:])) <= set(np.unique(raw[:, 14:]))
            idle = 14 + 1 - robot.ARMS.index(config.arm)
            assert np.all(actions[:, idle] == 1.0)


def test_test_split_draws_fresh_seeds_and_novel_objects(small):
    seeds = set()
    with h5py.File(small, "r") as f:
        for split in COUNTS:
            for demo in f["data"][split].values():
                seeds.add(int(demo.attrs["config_seed"]))
    assert len(seeds) == sum(COUNTS.values())


# ---------------------------------------------------------------------------- reruns
def test_rerun_with_same_settings_does_nothing(small, capsys):
    before = small.stat().st_mtime_ns
    assert main(["generate", *ARGS, "--out", str(small), "--workers", "1"]) == 0
    assert "nothing to do" in capsys.readouterr().out
    assert small.stat().st_mtime_ns == before


@pytest.mark.parametrize(
    "change", [["--image-size", "32"], ["--n-train", "3"], ["--seed", "8"], ["--task", "place"]]
)
def test_rerun_with_other_settings_is_refused(small, capsys, change):
    args = [*ARGS, *change, "--out", str(small)]
    assert main(["generate", *args]) == 2
    err = capsys.readouterr().err
    assert "other settings" in err and "another --out or delete the file" in err


def _as_written_by(source: Path, copy: Path, release: str) -> Path:
    """A copy of ``source`` whose settings name ``release`` as files did before data versions."""
    shutil.copyfile(source, copy)
    with h5py.File(copy, "r+") as f:
        settings = json.loads(f.attrs["settings"])
        del settings["data_version"]
        f.attrs["settings"] = json.dumps({**settings, "package_version": release}, sort_keys=True)
    return copy


@pytest.mark.parametrize("release", ["0.7.0", "0.8.0"])
def test_files_of_releases_that_wrote_the_same_data_are_kept(small, tmp_path, capsys, release):
    # an upgrade that leaves the demos alone must not throw away the data (and every
    # result trained on it): the file is complete for this release's identical settings
    old = _as_written_by(small, tmp_path / "old.h5", release)
    before = old.read_bytes()
    assert main(["generate", *ARGS, "--out", str(old), "--workers", "1"]) == 0
    assert "nothing to do" in capsys.readouterr().out
    assert old.read_bytes() == before


def test_files_of_another_data_version_are_refused(small, tmp_path, capsys):
    old = _as_written_by(small, tmp_path / "old.h5", "0.6.0")
    assert main(["generate", *ARGS, "--out", str(old), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "data_version: file 'unknown (release 0.6.0)', asked 1" in err
    assert "another --out or delete the file" in err
    with h5py.File(small, "r") as f:
        assert json.loads(f.attrs["settings"])["data_version"] == dataset.DATA_VERSION


def test_an_interrupted_run_of_a_release_with_the_same_data_resumes(tmp_path):
    out = tmp_path / "x.h5"
    settings = dataset.GenerateSettings("pour", 1, 0, 0, image_size=SIZE).to_dict()
    del settings["data_version"]
    parts = out.with_name("x.h5.parts")
    parts.mkdir()
    (parts / "settings.json").write_text(json.dumps({**settings, "package_version": "0.8.0"}))
    result = dataset.generate("pour", out, 1, 0, 0, image_size=SIZE, workers=1, log=None)
    assert result["status"] == "generated" and out.exists() and not parts.exists()


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(p) for p in text.split()]


def _workers(pid: int) -> list[int]:
    out = []
    for child in _children(pid):
        try:
            cmd = Path(f"/proc/{child}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in cmd:
            out.append(child)
    return out


def _wait_for_parts(parts: Path, n: int, proc: subprocess.Popen, timeout: float = 240) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if len(list(parts.glob("*/demo_*.h5"))) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"generate ended (rc {proc.returncode}) before {n} demos were written")
        time.sleep(0.05)
    proc.kill()
    pytest.fail(f"no {n} demos in {parts} after {timeout} s")


def _parts_are_whole(parts: Path) -> int:
    files = list(parts.glob("*/demo_*.h5"))
    for p in files:
        with h5py.File(p, "r") as f:
            assert f["demo"].attrs["complete"]
            assert f["demo/human/images"].shape == (200, SIZE, SIZE, 3)
    return len(files)


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_resume_after_killed_worker_and_killed_run_matches_uninterrupted(small, tmp_path):
    out = tmp_path / "pour.h5"
    parts = out.with_name(out.name + ".parts")
    cmd = [sys.executable, "-m", "baxter_imitate.cli", "generate", *ARGS, "--out", str(out)]
    cmd += ["--workers", "2"]

    # 1. kill one worker after the first demo is written: the run fails cleanly
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _wait_for_parts(parts, 1, proc)
        workers = _workers(proc.pid)
        assert workers, "no worker processes found"
        os.kill(workers[0], signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 2
    assert "worker process died" in err and "rerun the same command" in err
    assert not out.exists()
    first = _parts_are_whole(parts)
    assert 1 <= first < 4

    # 2. resume, then kill the whole run (parent and workers) after one more demo
    second = first
    if first + 1 < 4:  # (else the run could finish before the kill)
        proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
        )
        try:
            _wait_for_parts(parts, first + 1, proc)
        finally:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
        assert not out.exists()
        second = _parts_are_whole(parts)
        assert second > first
    with pytest.raises(FileNotFoundError, match="interrupted generation"):
        dataset.open_dataset(out)

    # 3. the same command completes the rest; the result equals the one-worker run
    result = dataset.generate(
        "pour", out, n_train=2, n_val=1, n_test=1, image_size=SIZE, seed=7, workers=2,
        progress=False, log=None,
    )  # fmt: skip
    assert result["status"] == "generated" and result["resumed"] == second
    assert not parts.exists()
    _assert_same_data(out, small)
    with h5py.File(out, "r") as a, h5py.File(small, "r") as b:
        assert a.attrs["failures"] == b.attrs["failures"]


def test_parts_of_other_settings_are_refused(tmp_path):
    out = tmp_path / "x.h5"
    parts = out.with_name("x.h5.parts")
    parts.mkdir()
    (parts / "settings.json").write_text(json.dumps({"task": "place"}))
    with pytest.raises(DatasetError, match="interrupted run .* other settings"):
        dataset.generate("pour", out, 1, 0, 0, image_size=SIZE, workers=1, log=None)


# ---------------------------------------------------------------------------- CLI
def test_cli_info(small, capsys):
    assert main(["dataset", "info", str(small)]) == 0
    text = capsys.readouterr().out
    for word in ("pour", "BaxterImitate/Pour-v1", "train", "val", "test", "novel"):
        assert word in text
    assert "(200, 64, 64, 3)" in text and "MuJoCo" in text and "MB per demo" in text


def test_cli_show_draws_human_row_above_robot_row(small, tmp_path, capsys):
    import cv2

    out = tmp_path / "sheet.png"
    assert main(["dataset", "show", str(small), "--demo", "1", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    image = cv2.imread(str(out))
    assert image.shape == (2 * SIZE + 2, 20 * SIZE + 19 * 2, 3)
    demo = dataset.read_demo(small, "train", 1)
    # below the label band, the first column of each row is that step's frame
    band = 12
    rgb = image[..., ::-1]
    np.testing.assert_array_equal(rgb[band:SIZE, :SIZE], demo["human/images"][0][band:])
    np.testing.assert_array_equal(
        rgb[SIZE + 2 + band : 2 * SIZE + 2, SIZE + 2 : 2 * SIZE + 2],
        demo["robot/images"][10][band:],
    )
    assert main(["dataset", "show", str(small), "--demo", "5", "--out", str(out)]) == 2
    assert "out of range" in capsys.readouterr().err


# ---------------------------------------------------------------------------- errors
def test_error_missing_file(tmp_path, capsys):
    with pytest.raises(FileNotFoundError, match="baxter-imitate generate"):
        dataset.open_dataset(tmp_path / "none.h5")
    assert main(["dataset", "info", str(tmp_path / "none.h5")]) == 2
    assert "no dataset file" in capsys.readouterr().err


def test_error_wrong_format_version(small, tmp_path):
    bad = tmp_path / "v99.h5"
    shutil.copy(small, bad)
    with h5py.File(bad, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(DatasetError, match="format version 99.*reads format version 2"):
        dataset.open_dataset(bad)


def test_error_missing_split(small):
    with pytest.raises(DatasetError, match="no split 'holdout'.*train \\(2 demos\\)"):
        with dataset.open_dataset(small) as f:
            dataset.split_group(f, "holdout")


def test_error_truncated_file(small, tmp_path):
    bad = tmp_path / "cut.h5"
    bad.write_bytes(small.read_bytes()[: small.stat().st_size // 2])
    with pytest.raises(DatasetError, match="is truncated .* bytes.*delete it and rerun"):
        dataset.open_dataset(bad)


def test_error_incomplete_demo(small, tmp_path):
    bad = tmp_path / "half.h5"
    shutil.copy(small, bad)
    with h5py.File(bad, "a") as f:
        del f["data/val/demo_0"].attrs["complete"]
    with pytest.raises(DatasetError, match="demo_0 is missing or incomplete"):
        dataset.read_demo(bad, "val", 0)


def test_error_not_a_dataset(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.create_dataset("x", data=[1])
    with pytest.raises(DatasetError, match="not a baxter-imitate dataset"):
        dataset.open_dataset(other)
    with pytest.raises(DatasetError, match="delete it or choose another --out"):
        dataset.generate("pour", other, 1, 0, 0, image_size=SIZE, workers=1, log=None)


def test_settings_are_validated():
    with pytest.raises(ValueError, match="n-train"):
        dataset.GenerateSettings("pour", n_train=-1)
    with pytest.raises(ValueError, match="nothing to generate"):
        dataset.GenerateSettings("pour", 0, 0, 0)
    with pytest.raises(ValueError, match="task"):
        dataset.GenerateSettings("stir")
    with pytest.raises(ValueError, match="action-noise"):
        dataset.GenerateSettings("pour", action_noise=-1.0)
    # files written before the option have no action_noise key: 0 must still match them
    assert "action_noise" not in dataset.GenerateSettings("pour").to_dict()
    assert dataset.GenerateSettings("pour", action_noise=4).to_dict()["action_noise"] == 4.0


def test_joint_noise_is_smooth_seeded_and_spares_the_grippers():
    a = dataset.joint_noise(np.random.default_rng(3), 400, 5.0)
    assert np.array_equal(a, dataset.joint_noise(np.random.default_rng(3), 400, 5.0))
    assert np.all(a[:, 14:] == 0.0)
    assert np.rad2deg(a[:, :14].std()) == pytest.approx(5.0, rel=0.25)
    # correlated over about a second (10 control steps), not white
    lag1 = np.corrcoef(a[:-1, :14].ravel(), a[1:, :14].ravel())[0, 1]
    assert lag1 > 0.8


def test_noisy_demo_labels_are_the_joints_reached(tmp_path):
    clean = dataset.make_demo("pour", "train", 0, 7, SIZE)
    noisy = dataset.make_demo("pour", "train", 0, 7, SIZE, action_noise=6.0)
    again = dataset.make_demo("pour", "train", 0, 7, SIZE, action_noise=6.0)
    c, n = clean["arrays"], noisy["arrays"]
    assert all(np.array_equal(n[k], again["arrays"][k]) for k in n)  # same seed, same bytes
    # the same scene and plan, pushed off it: labels stay the joints really reached
    assert clean["attrs"]["config"] == noisy["attrs"]["config"]
    np.testing.assert_array_equal(n["robot/actions"][:, :14], n["robot/agent_pos"][:, :14])
    off = np.rad2deg(np.abs(n["robot/agent_pos"][:, :14] - c["robot/agent_pos"][:, :14]))
    assert off.max() > 3.0
    np.testing.assert_array_equal(n["human/images"], c["human/images"])
    executed = n["robot/raw_actions"] - c["robot/raw_actions"]
    assert np.all(executed[:, 14:] == 0.0) and np.abs(executed[:, :14]).max() > 0.03


def test_seeds_and_subsampling():
    a = dataset.demo_seeds(0, "train", 3, 0)
    assert a == dataset.demo_seeds(0, "train", 3, 0)
    others = {
        dataset.demo_seeds(0, s, i, k) for s in ("train", "test") for i in (3, 4) for k in (0, 1)
    }
    assert len(others) == 8 and all(0 <= x < 2**63 for pair in others for x in pair)
    idx = dataset.subsample_indices(146)
    assert len(idx) == 200 and idx[0] == 0 and idx[-1] == 145 and np.all(np.diff(idx) >= 0)
    assert len(set(dataset.subsample_indices(146).tolist())) == 146
    down = dataset.subsample_indices(400)
    assert down[-1] == 399 and np.all(np.diff(down) >= 1)


def test_the_dataset_and_the_envs_agree_on_the_demo_length():
    from baxter_imitate.data import dataset
    from baxter_imitate.tasks.sim import DEMO_STEPS

    assert dataset.N_STEPS == DEMO_STEPS
