"""The tasks that start with the source on the table: pick, stack, push, pull, rotate, drop,
press, close_book and push_two_hands.

Every one: its configuration round trip, a reset that reproduces the episode, the robot
expert and the person succeeding, the success flags on hand-built states just inside and
just outside each threshold, a novel object set disjoint from train, and no MuJoCo warning
under random control.
"""

from __future__ import annotations

import hashlib
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from baxter_imitate.envs import LATEST_IDS

import baxter_imitate  # noqa: F401  (registers the envs)
from baxter_imitate.evaluation.protocol import episode_seeds
from baxter_imitate.tasks import success
from baxter_imitate.tasks.config import CRATE_CENTER_Y, TaskConfig, sample_task_config
from baxter_imitate.tasks.experts.human import seeded_human_demo
from baxter_imitate.tasks.experts.plan import HAND_SPREAD
from baxter_imitate.tasks.experts.robot import plan_robot_trajectory
from baxter_imitate.tasks.registry import TASK_INFO, TASKS, acting_arms, task_info
from baxter_imitate.tasks.sim import EPISODE_STEPS, TaskSim
from baxter_imitate.world import props
from baxter_imitate.world.scene import compose_scene

TABLE_TASKS = [t for t in TASKS if task_info(t).start == "table"]


def _run_expert(config: TaskConfig) -> tuple[dict, TaskSim]:
    sim = TaskSim(config)
    trajectory = plan_robot_trajectory(sim)
    for k in range(EPISODE_STEPS):
        sim.step(trajectory[min(k, len(trajectory) - 1)])
    return sim.success_info(), sim


def test_registry_is_consistent():
    assert TASKS[:2] == ("pour", "place")  # the protocol's task keys 0 and 1 stay
    assert set(TABLE_TASKS) == {
        "pick",
        "stack",
        "push",
        "pull",
        "rotate",
        "drop",
        "press",
        "close_book",
        "push_two_hands",
    }
    for name, info in TASK_INFO.items():
        assert LATEST_IDS[name] == f"BaxterImitate/{info.env_name}-v1"
        assert set(success.MEASURES[name]) == set(info.measures)
    with pytest.raises(ValueError, match="task must be one of"):
        task_info("stir")


@pytest.mark.parametrize("object_set", ["train", "novel"])
@pytest.mark.parametrize("task", TABLE_TASKS)
def test_config_round_trip_and_workspace(task, object_set):
    for seed in range(5):
        config = sample_task_config(task, np.random.default_rng(seed), object_set)
        assert TaskConfig.from_json(config.to_json()) == config
        assert "source_yaw" in config.to_dict()
        assert config.object_set == object_set
        if task_info(task).hands == 2:  # across the midline, both arms
            assert config.arm == "both" and abs(config.source_xy[1]) <= CRATE_CENTER_Y
        else:
            assert (config.source_xy[1] > 0) == (config.arm == "left")
        if task_info(task).target is None:
            assert config.target is None and config.target_xy is None
        if task in ("push", "pull", "push_two_hands"):
            dx = config.target_xy[0] - config.source_xy[0]
            assert (dx > 0) == (task != "pull") and 0.12 <= abs(dx) <= 0.14


# sha256 of the compiled Pour and Place scenes of seed 5 (sizes, poses, colours, masses,
# joints) as baxter-imitate 0.4.0 built them, before the task registry: new tasks must not
# change the paper's two
SCENE_SHA256 = {
    "pour": "74dfebd41e91982395819723d07b7cf2ea00e90c5dd736bc47bdf0d293e49e6b",
    "place": "85226c64bda930e551ee4cab5cd08e0df1f5cd587a20c28d2861b08fd553f0d5",
}


@pytest.mark.parametrize("task", ["pour", "place"])
def test_pour_and_place_scenes_are_built_as_before(task):
    model = compose_scene(sample_task_config(task, np.random.default_rng(5))).model
    digest = hashlib.sha256()
    for name in ("geom_size", "geom_pos", "geom_quat", "geom_rgba", "geom_contype",
                 "geom_conaffinity", "body_pos", "body_quat", "body_mass", "jnt_type",
                 "jnt_range", "qpos0"):  # fmt: skip
        digest.update(np.ascontiguousarray(getattr(model, name)).tobytes())
    assert digest.hexdigest() == SCENE_SHA256[task]


def test_pour_and_place_configs_keep_their_json():
    for task in ("pour", "place"):
        config = sample_task_config(task, np.random.default_rng(0))
        assert "source_yaw" not in config.to_dict()
    with pytest.raises(ValueError, match="starts with the source held upright"):
        config = sample_task_config("place", np.random.default_rng(0))
        TaskConfig(**{**config.__dict__, "source_yaw": 0.1})
    pick = sample_task_config("pick", np.random.default_rng(0))
    with pytest.raises(ValueError, match="pick has no target"):
        TaskConfig(**{**pick.__dict__, "target": props.MarkerSpec(0.05, (1, 1, 1, 1))})


@pytest.mark.parametrize("task", TABLE_TASKS)
def test_novel_set_is_disjoint_from_train(task):
    train, novel = props.load_object_set("train"), props.load_object_set("novel")
    for role in ("source", "target"):
        assert not set(train.shapes_for(task, role)) & set(novel.shapes_for(task, role))
    assert not set(train.marker_colors) & set(novel.marker_colors)
    assert not set(train.button_colors) & set(novel.button_colors)
    assert not set(train.button_base_colors) & set(novel.button_base_colors)
    assert not set(train.button_cap_shapes) & set(novel.button_cap_shapes)
    assert not set(train.book_colors) & set(novel.book_colors)
    assert train.book_length[1] <= novel.book_length[0]
    assert not set(train.crate_shapes) & set(novel.crate_shapes)
    assert not set(train.crate_colors) & set(novel.crate_colors)
    assert train.crate_width[1] <= novel.crate_width[0]
    for seed in range(10):
        a = sample_task_config(task, np.random.default_rng(seed), "train")
        b = sample_task_config(task, np.random.default_rng(seed), "novel")
        if task_info(task).source == "button":
            assert a.source.cap_shape in train.button_cap_shapes
            assert b.source.cap_shape in novel.button_cap_shapes
        elif task_info(task).source == "book":  # novel books are bigger, other colours
            assert b.source.length > a.source.length and b.source.thickness > a.source.thickness
        elif task_info(task).source == "crate":  # novel crates are open totes, and wider
            assert a.source.shape in train.crate_shapes and b.source.shape in novel.crate_shapes
            assert b.source.width > a.source.width
        else:
            assert a.source.shape in train.shapes_for(task, "source")
            assert b.source.shape in novel.shapes_for(task, "source")
        assert a.source.color_name != b.source.color_name


@pytest.mark.parametrize("task", TABLE_TASKS)
def test_expert_and_person_succeed_and_reset_reproduces(task):
    seed = episode_seeds(task, "novel", 1)[0]
    config = sample_task_config(task, np.random.default_rng(seed), "novel")
    first, sim = _run_expert(config)
    assert first["is_success"], first
    assert all(first[flag] for flag in task_info(task).flags), first
    again, sim2 = _run_expert(TaskConfig.from_json(config.to_json()))
    assert again == first
    assert sim.data.qpos.tobytes() == sim2.data.qpos.tobytes()
    demo = seeded_human_demo(config, 3, image_size=32)
    assert demo.success["is_success"], demo.success
    assert demo.video.shape == (200, 32, 32, 3)


@pytest.mark.parametrize("task", TABLE_TASKS)
def test_start_state_is_neutral_with_open_grippers(task):
    sim = TaskSim(sample_task_config(task, np.random.default_rng(1)))
    opening = sim.agent_pos()[14:]
    assert np.all(opening > 0.95), opening
    np.testing.assert_allclose(sim.agent_pos()[:14], np.tile([0, -0.55, 0, 0.75, 0, 1.26, 0], 2),
                               atol=0.02)  # fmt: skip
    info = sim.success_info()
    assert not info["is_success"] and not any(info[f] for f in task_info(task).flags)


@pytest.mark.parametrize("env_id", [LATEST_IDS[t] for t in TABLE_TASKS])
def test_random_control_gives_no_mujoco_warning(env_id):
    env = gym.make(env_id, image_size=16)
    env.reset(seed=0)
    space = env.action_space
    space.seed(0)
    for _ in range(40):
        env.step(space.sample())
    warnings = env.unwrapped.sim.data.warning
    assert all(w.number == 0 for w in warnings), [
        (mujoco.mjtWarning(i).name, w.number) for i, w in enumerate(warnings) if w.number
    ]
    env.close()


# ------------------------------------------------------------ flags on hand-built states
TABLE_Z = 0.75


def test_pick_flags_at_the_lift_line():
    flags = success.PickFlags()
    flags = success.update_pick(flags, TABLE_Z + 0.005, held=True, table_z=TABLE_Z)
    assert not flags.grasped  # in the hand but still on the table
    flags = success.update_pick(flags, TABLE_Z + 0.0999, held=True, table_z=TABLE_Z)
    assert flags.grasped and not flags.lifted and math.isclose(flags.lift, 0.0999)
    assert not success.update_pick(flags, TABLE_Z + 0.2, held=False, table_z=TABLE_Z).lifted
    flags = success.update_pick(flags, TABLE_Z + 0.1001, held=True, table_z=TABLE_Z)
    assert flags.lifted and flags.is_success
    assert success.update_pick(flags, TABLE_Z, held=False, table_z=TABLE_Z).lifted  # latched
    assert flags.measures() == {"reach_m": None, "lift_m": pytest.approx(0.1001)}


def _stack(dx: float, dz: float, released=True, speed=0.0, tilt=0.0):
    top = np.array([0.7, 0.1, TABLE_Z + 0.05])
    center = top + np.array([dx, 0.0, 0.03 + dz])
    return success.update_stack(success.StackFlags(held=True), center, top[2] + dz, speed,
                                released, top, tilt)  # fmt: skip


def test_stack_flags_at_each_threshold():
    tol, r = success.STACK_TOLERANCE, success.REACH_RADIUS
    assert _stack(0.0, tol - 1e-4).stacked
    assert not _stack(0.0, tol + 1e-4).stacked  # hovering above the target
    assert _stack(r - 1e-4, 0.0).stacked and not _stack(r + 1e-4, 0.0).stacked
    assert not _stack(0.0, 0.0, released=False).stacked
    assert not _stack(0.0, 0.0, speed=success.OBJECT_REST_SPEED + 1e-3).stacked
    assert not _stack(0.0, 0.0, tilt=success.UPRIGHT_TILT + 1e-3).stacked
    assert _stack(0.0, 0.0).release_offset == 0.0


def _move(goal_dx: float, lift: float = 0.0, released=True, speed=0.0):
    start = np.array([0.6, 0.1, TABLE_Z + 0.03])
    center = start + np.array([0.13, 0.0, lift])
    goal = (0.73 + goal_dx, 0.1)
    return success.update_move(success.MoveFlags(task="push"), center, start,
                               TABLE_Z + lift, speed, released, goal, TABLE_Z)  # fmt: skip


def test_move_flags_at_each_threshold():
    g, on = success.GOAL_RADIUS, success.ON_TABLE_TOLERANCE
    assert _move(g - 1e-4).at_goal and not _move(g + 1e-4).at_goal
    assert _move(0.0, lift=on - 1e-4).at_goal and not _move(0.0, lift=on + 1e-4).at_goal
    assert not _move(0.0, released=False).at_goal
    assert not _move(0.0, speed=success.OBJECT_REST_SPEED + 1e-3).at_goal
    flags = _move(0.02)
    assert flags.moved and flags.closest == pytest.approx(0.02)
    assert flags.measures() == {"closest_m": pytest.approx(0.02)}
    near = success.update_move(success.MoveFlags(), np.array([0.61, 0.1, 0.78]),
                               np.array([0.6, 0.1, 0.78]), TABLE_Z, 0.0, True, (0.9, 0.1),
                               TABLE_Z)  # fmt: skip
    assert not near.moved  # 1 cm is not a move


def test_press_flags_at_the_depth_line():
    flags = success.update_press(success.PressFlags(), success.PRESS_DEPTH - 1e-4)
    assert not flags.pressed
    flags = success.update_press(flags, success.PRESS_DEPTH + 1e-4)
    assert flags.pressed and flags.is_success
    flags = success.update_press(flags, 0.0)
    assert flags.pressed and flags.measures() == {"reach_m": None, "depth_m": pytest.approx(0.0081)}


def test_button_rests_up_and_stops_at_its_travel():
    sim = TaskSim(sample_task_config("press", np.random.default_rng(2)))
    adr = sim.scene.source_qpos_adr
    assert abs(sim.data.qpos[adr]) < 2e-4  # the spring holds the cap at its rest
    model = sim.model
    joint = model.joint("source_press")
    assert tuple(joint.range) == (-props.BUTTON_TRAVEL, 0.0)
    assert sim.data.ncon == 0  # the cap slides inside its base without touching it


def _drop(hand_height: float, inside=True, speed=0.0):
    rim = TABLE_Z + 0.07
    flags = success.DropFlags()
    center = np.array([0.7, 0.1, rim + hand_height + 0.03])
    flags = success.update_drop(flags, center, rim + hand_height, 0.0, False, False, (0.7, 0.1),
                                rim)  # fmt: skip
    falling = center - np.array([0.0, 0.0, 0.05])  # first seen released 5 cm lower
    flags = success.update_drop(flags, falling, rim + hand_height - 0.05, 1.0, True, False,
                                (0.7, 0.1), rim)  # fmt: skip
    resting = np.array([0.7, 0.1, TABLE_Z + 0.04])
    return success.update_drop(flags, resting, TABLE_Z + 0.01, speed, True, inside, (0.7, 0.1),
                               rim)  # fmt: skip


def test_drop_flags_at_the_release_height():
    h = success.DROP_HEIGHT
    assert _drop(h + 1e-4).dropped and not _drop(h - 1e-4).dropped
    assert _drop(h + 1e-4).release_height == pytest.approx(h + 1e-4)  # the last held step
    assert not _drop(h + 0.02, inside=False).dropped
    assert not _drop(h + 0.02, speed=success.OBJECT_REST_SPEED + 1e-3).dropped


def test_close_book_flags_at_the_closed_line():
    closed, rest = success.CLOSED_ANGLE, success.COVER_REST_SPEED
    flags = success.update_close_book(success.CloseBookFlags(), np.deg2rad(95), 0.0)
    assert not flags.turned and flags.angle == pytest.approx(95)
    flags = success.update_close_book(flags, np.deg2rad(89), 3.0)
    assert flags.turned and not flags.closed
    assert not success.update_close_book(flags, closed - 1e-3, rest + 0.1).closed  # falling
    assert not success.update_close_book(flags, closed + 1e-3, 0.0).closed
    flags = success.update_close_book(flags, closed - 1e-3, 0.0)
    assert flags.closed and flags.is_success
    assert flags.measures() == {
        "reach_m": None,
        "angle_deg": pytest.approx(np.rad2deg(closed - 1e-3)),
    }


def test_book_cover_starts_open_against_its_stop():
    sim = TaskSim(sample_task_config("close_book", np.random.default_rng(2)))
    angle = float(sim.data.qpos[sim.scene.source_qpos_adr])
    assert angle == pytest.approx(props.BOOK_OPEN_ANGLE, abs=0.01)
    for _ in range(10):  # left alone, it stays open
        sim.step(sim.agent_pos()[[*range(14), 14, 15]].astype(float))
    assert not sim.success_info()["turned"]


def _rotate(turn_deg: float, shift=0.0, tilt=0.0, lift=0.0, released=True):
    return success.update_rotate(success.RotateFlags(), np.deg2rad(turn_deg), tilt, shift,
                                 TABLE_Z + lift, 0.0, released, TABLE_Z)  # fmt: skip


def test_rotate_flags_at_each_threshold():
    line = np.rad2deg(success.TURN_ANGLE)
    assert _rotate(line + 0.1).turned and not _rotate(line - 0.1).turned
    assert _rotate(-(line + 0.1)).turned  # either way round
    assert not _rotate(60, shift=success.GOAL_RADIUS + 1e-3).turned
    assert not _rotate(60, tilt=success.UPRIGHT_TILT + 1e-3).turned
    assert not _rotate(60, lift=success.ON_TABLE_TOLERANCE + 1e-3).turned
    assert not _rotate(60, released=False).turned
    assert _rotate(60).measures() == {"reach_m": None, "turn_deg": pytest.approx(60)}
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert success.yaw_change(np.eye(3), rot) == pytest.approx(np.pi / 2)


def test_two_handed_push_needs_both_arms():
    config = sample_task_config("push_two_hands", np.random.default_rng(0))
    assert acting_arms(config.task, config.arm) == ("left", "right")
    with pytest.raises(ValueError, match='done with 2 hand.*arm must be "both"'):
        TaskConfig(**{**config.__dict__, "arm": "left"})
    push = sample_task_config("push", np.random.default_rng(0))
    with pytest.raises(ValueError, match="done with 1 hand"):
        TaskConfig(**{**push.__dict__, "arm": "both"})
    sim = TaskSim(config)
    trajectory = plan_robot_trajectory(sim)
    start = sim.agent_pos()[:14]
    # both arms move, each pushing the crate's back face on its own side of its centre
    for arm in (0, 1):
        moved = trajectory[:, 7 * arm : 7 * arm + 7] - start[7 * arm : 7 * arm + 7]
        assert np.abs(moved).max() > 0.3
    np.testing.assert_array_equal(trajectory[:, 14:], 0.0)  # fists: both grippers closed
    contact = int(np.argmax(np.abs(trajectory[:, :7] - start[:7]).sum(1)))
    sim.data.qpos[sim.scene.robot.qpos_adr] = trajectory[contact, :14]
    mujoco.mj_kinematics(sim.model, sim.data)
    left, right = (sim.data.site_xpos[i] for i in sim.scene.robot.grip_site_ids)
    centre_y = config.source_xy[1]
    spread = HAND_SPREAD * config.source.width
    assert left[1] == pytest.approx(centre_y + spread, abs=0.01)
    assert right[1] == pytest.approx(centre_y - spread, abs=0.01)


def test_two_handed_person_uses_both_hands():
    config = sample_task_config("push_two_hands", np.random.default_rng(2), "novel")
    scene = compose_scene(config.with_actor("human"))
    assert scene.human_sides == ("right", "left")  # the mirrors of Baxter's left and right
    demo = seeded_human_demo(config, 5, image_size=16)
    assert demo.success["is_success"], demo.success


@pytest.mark.parametrize("task", [t for t in TABLE_TASKS if "reach_m" in success.MEASURES[t]])
def test_reach_tells_a_near_miss_from_a_wild_one(task):
    """reach_m: the hand's least distance to the object, for the robot and the person."""
    flags = success.update_reach(success.update_reach(judge_flags(task), 0.3), 0.05)
    assert flags.reach == 0.05 and success.update_reach(flags, 0.2).reach == 0.05
    config = sample_task_config(task, np.random.default_rng(1))
    expert, sim = _run_expert(config)
    still = TaskSim(config)
    for _ in range(3):
        still.step(plan_robot_trajectory(still)[0])
    start = still.success_info()["reach_m"]
    grip = still.data.site_xpos[
        still.scene.robot.grip_site_ids[["left", "right"].index(config.arm)]
    ]
    assert start == pytest.approx(np.linalg.norm(grip - still.judge.reach_point(still.data)))
    assert start > 0.3 and expert["reach_m"] < 0.03  # the fingers at, or on, the object
    person = seeded_human_demo(config, 3, image_size=16).success
    assert person["reach_m"] < 0.03


def judge_flags(task):
    """A task's fresh flags, as its judge starts them."""
    return {
        "pick": success.PickFlags,
        "rotate": success.RotateFlags,
        "press": success.PressFlags,
        "close_book": success.CloseBookFlags,
    }[task]()
