import dataclasses
import hashlib

import mujoco
import numpy as np
import pytest

from baxter_imitate.tasks import grasping, success
from baxter_imitate.tasks.config import TaskConfig, sample_task_config
from baxter_imitate.world import kinematics, robot
from baxter_imitate.world.rendering import Renderer
from baxter_imitate.world.scene import CAMERAS, compose_scene

TASKS = ("pour", "place")


def _config(task, seed=0, object_set="train"):
    return sample_task_config(task, np.random.default_rng(seed), object_set)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("object_set", ["train", "novel"])
def test_config_json_round_trip_is_exact(task, object_set):
    for seed in range(5):
        config = _config(task, seed, object_set)
        again = TaskConfig.from_json(config.to_json())
        assert again == config
        assert again.to_json() == config.to_json()


def test_sampling_is_seeded_and_placements_are_valid():
    assert _config("pour", 3) == _config("pour", 3)
    assert _config("pour", 3) != _config("pour", 4)
    for seed in range(30):
        config = _config("place", seed)
        side = 1 if config.arm == "left" else -1
        assert np.sign(config.target_xy[1]) == side  # the arm on the objects' side acts
        assert np.sign(config.source_xy[1]) == side


# sha256 of sample_task_config("place", default_rng(5)).to_json() before person sets
# existed: a train configuration must keep these bytes (demo cache keys, datasets and result
# files hold them).
PLACE_5_JSON_SHA256 = "9820a37bade8ab4b7523adac1ca3b40619a91f5e745b6cbf054e9ecfab5df22d"


def test_person_set_round_trips_and_a_train_config_keeps_its_old_json():
    train = _config("place", 5)
    assert train.person_set == "train"
    assert "person_set" not in train.to_dict()
    assert hashlib.sha256(train.to_json().encode()).hexdigest() == PLACE_5_JSON_SHA256
    explicit = sample_task_config("place", np.random.default_rng(5), person_set="train")
    assert explicit.to_json() == train.to_json()
    old = train.to_dict()  # what a version without person sets wrote
    assert TaskConfig.from_dict(old).person_set == "train"
    for task in TASKS:
        for seed in range(3):
            novel = sample_task_config(task, np.random.default_rng(seed), person_set="novel")
            assert novel.to_dict()["person_set"] == "novel"
            again = TaskConfig.from_json(novel.to_json())
            assert again == novel and again.to_json() == novel.to_json()
            assert again.with_actor("human").person_set == "novel"


def test_person_set_changes_only_the_person():
    for task in TASKS:
        for seed in range(5):
            train = _config(task, seed)
            novel = sample_task_config(task, np.random.default_rng(seed), person_set="novel")
            assert novel.human != train.human
            assert dataclasses.replace(novel, human=train.human, person_set="train") == train
    with pytest.raises(ValueError, match="person_set must be one of"):
        sample_task_config("pour", np.random.default_rng(0), person_set="test")
    with pytest.raises(ValueError, match="person_set must be one of"):
        TaskConfig.from_dict({**_config("pour").to_dict(), "person_set": "test"})


def test_bad_configurations_say_what_is_wrong():
    config = _config("pour")
    with pytest.raises(ValueError, match="task must be one of"):
        config.__class__(**{**config.__dict__, "task": "stir"})
    with pytest.raises(ValueError, match="beads"):
        config.__class__(**{**config.__dict__, "beads": None})
    with pytest.raises(ValueError, match="format"):
        TaskConfig.from_dict({**config.to_dict(), "format": 99})
    with pytest.raises(ValueError, match="missing the field 'target'"):
        d = config.to_dict()
        del d["target"]
        TaskConfig.from_dict(d)
    with pytest.raises(ValueError, match="not valid JSON"):
        TaskConfig.from_json("{")


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("actor", ["robot", "human"])
def test_scene_steps_one_second_under_random_control_without_warnings(task, actor):
    scene = compose_scene(_config(task, 1).with_actor(actor))
    model = scene.model
    data = grasping.initial_state(scene)
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange.T
    for _ in range(10):
        data.ctrl[:] = rng.uniform(lo, hi)
        for _ in range(50):
            mujoco.mj_step(model, data)
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
    assert np.all(np.isfinite(data.qpos))


def test_same_configuration_renders_identical_bytes():
    config = _config("pour", 2)
    images = []
    for _ in range(2):
        scene = compose_scene(config)
        data = grasping.initial_state(scene)
        with Renderer(scene.model, 64, 64) as renderer:
            images.append([renderer.render(data, cam).tobytes() for cam in CAMERAS])
    assert images[0] == images[1]


@pytest.mark.parametrize("task", TASKS)
def test_head_camera_sees_the_acting_hand_and_the_objects(task):
    for seed in range(3):
        scene = compose_scene(_config(task, seed))
        data = grasping.initial_state(scene)
        points = [
            data.site(robot.grip_site(scene.config.arm)).xpos,
            data.xpos[scene.source_body],
            data.xpos[scene.target_body],
        ]
        pixels = kinematics.project_points(scene.model, data, "head", np.array(points), 128, 128)
        assert np.all((pixels > 0) & (pixels < 128)), pixels


def test_third_person_camera_sees_the_person_and_the_objects():
    scene = compose_scene(_config("pour", 0).with_actor("human"))
    data = grasping.initial_state(scene)
    model = scene.model
    head = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "human/human_head")
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "human/human_torso")
    points = [
        data.xpos[head],
        data.xpos[torso],
        data.xpos[scene.source_body],
        data.xpos[scene.target_body],
    ]
    pixels = kinematics.project_points(model, data, "third_person", np.array(points), 128, 128)
    assert np.all((pixels > 0) & (pixels < 128)), pixels


def test_held_cup_keeps_its_grip_through_a_120_degree_tilt():
    scene = compose_scene(_config("pour", 0))
    model, data, baxter = scene.model, grasping.initial_state(scene), scene.robot
    arm = scene.config.arm
    w2 = robot.ARM_JOINTS.index(f"{arm}_w2")
    grip = robot.grip_site(arm)

    def cup_in_grip():
        pos, quat = kinematics.site_pose(model, data, grip)
        rot = kinematics.mat_from_quat(quat)
        return rot.T @ (data.xpos[scene.source_body] - pos)

    before = cup_in_grip()
    targets = baxter.arm_qpos(data).copy()
    grippers = np.array([1.0, 1.0])
    grippers[robot.ARMS.index(arm)] = 0.0
    start = targets[w2]
    toward_room = 1.0 if start < 0 else -1.0  # roll the way the joint limits leave room
    steps = int(round(1.0 / model.opt.timestep))
    for step in range(2 * steps):  # 1 s turning the wrist roll by 120 degrees, 1 s holding
        targets[w2] = start + toward_room * np.deg2rad(120.0) * min(1.0, step / steps)
        baxter.set_ctrl(data, targets, grippers)
        mujoco.mj_step(model, data)
    tilt = success.tilt_angle(data.xmat[scene.source_body].reshape(3, 3)[:, 2])
    assert np.rad2deg(tilt) == pytest.approx(120.0, abs=6.0)
    assert np.linalg.norm(cup_in_grip() - before) < 0.01  # slipped less than 1 cm


def test_human_carries_the_source_through_its_driver():
    scene = compose_scene(_config("place", 0).with_actor("human"))
    model, data = scene.model, grasping.initial_state(scene)
    assert scene.driver_mocap is not None and data.eq_active[scene.source_weld]
    start = data.xpos[scene.source_body].copy()
    data.mocap_pos[scene.driver_mocap] += [0.0, 0.0, 0.05]
    for _ in range(250):
        mujoco.mj_step(model, data)
    assert data.xpos[scene.source_body][2] - start[2] == pytest.approx(0.05, abs=0.005)
    data.eq_active[scene.source_weld] = 0  # release: the object falls
    for _ in range(250):
        mujoco.mj_step(model, data)
    assert data.xpos[scene.source_body][2] < start[2]
