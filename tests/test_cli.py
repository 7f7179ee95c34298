import cv2
import gymnasium as gym
import numpy as np
import pytest

import baxter_imitate
from baxter_imitate import cli
from baxter_imitate.evaluation.rollout import run_episode
from baxter_imitate.evaluation.video import write_mp4
from baxter_imitate.tasks.experts.robot import ScriptedRobotExpert

gym.register_envs(baxter_imitate)


def test_sheet_writes_a_png_with_four_views(tmp_path):
    out = tmp_path / "scene.png"
    args = ["sheet", "--task", "place", "--seed", "1", "--size", "64", "--out", str(out)]
    assert cli.main(args) == 0
    image = cv2.imread(str(out))
    assert image.shape == (2 * 64 + 2, 2 * 64 + 2, 3)


def test_doctor_renders_and_reports(capsys):
    assert cli.main(["doctor", "--size", "32"]) == 0
    out = capsys.readouterr().out
    assert "mujoco" in out and "sha256" in out and "rendering works" in out


def test_recorded_versions_name_the_code_that_ran_not_the_last_install(monkeypatch):
    """Data and result files record ``versions()``: a checkout moved on since its install."""
    import importlib.metadata

    import baxter_imitate
    from baxter_imitate import doctor

    monkeypatch.setattr(importlib.metadata, "version", lambda name: "0.0.1")  # stale metadata
    found = doctor.versions()
    assert found["baxter-imitate"] == baxter_imitate.__version__ and found["mujoco"] == "0.0.1"


def test_bad_arguments_give_a_clean_error(tmp_path, capsys):
    assert cli.main(["sheet", "--size", "64", "--out", str(tmp_path / "x.jpg2")]) == 2
    assert "error" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["sheet", "--task", "stir"])


def test_rollout_video_is_browser_playable_h264(tmp_path):
    env = gym.make("BaxterImitate/Place-v0", image_size=64, max_episode_steps=6)
    rollout = run_episode(
        env, ScriptedRobotExpert(env.unwrapped), seed=0, record=True, frame_size=64
    )
    env.close()
    assert rollout.steps == 6 and len(rollout.frames) == 7
    path = tmp_path / "rollout.mp4"
    assert write_mp4(path, rollout.frames) == 7
    capture = cv2.VideoCapture(str(path))
    frames = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
    fourcc = int(capture.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little").decode()
    capture.release()
    assert frames == 7 and fourcc.lower() in ("avc1", "h264")
    with pytest.raises(ValueError, match="no frames"):
        write_mp4(tmp_path / "empty.mp4", [])
    with pytest.raises(ValueError, match="shape"):
        write_mp4(tmp_path / "bad.mp4", [np.zeros((8, 8, 3)), np.zeros((8, 10, 3))])
