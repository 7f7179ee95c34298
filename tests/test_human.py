"""The human demonstrator model, its appearance and arm IK, and the generic IK solver."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

import mujoco
import numpy as np
import pytest

from baxter_imitate.world import collision, human, kinematics
from baxter_imitate.world.paths import asset_path

PREFIX = "human/"
STANCE_X = 1.4  # the human's root in the test scene: across the table, facing -x
FACING_MINUS_X = (0.0, 0.0, 0.0, 1.0)  # half turn about z


def human_spec() -> mujoco.MjSpec:
    return mujoco.MjSpec.from_file(str(asset_path("human", "human.xml")))


def scene_spec(appearance: human.HumanAppearance | None = None) -> mujoco.MjSpec:
    """Floor, table (top at z = 0.75, x in [0.45, 1.25]) and the human at x = 1.4 facing -x."""
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1])
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0.85, 0.0, 0.73], size=[0.4, 0.6, 0.02]
    )
    frame = spec.worldbody.add_frame(pos=[STANCE_X, 0.0, 0.0], quat=list(FACING_MINUS_X))
    frame.attach_body(human_spec().body(human.ROOT_BODY), prefix=PREFIX)
    if appearance is not None:
        human.apply_appearance(spec, appearance, prefix=PREFIX)
    return spec


@pytest.fixture(scope="module")
def scene():
    model = scene_spec().compile()
    data = mujoco.MjData(model)
    human.set_human_qpos(model, data, human.READY_POSE, prefix=PREFIX)
    mujoco.mj_forward(model, data)
    return model, data


# ----------------------------------------------------------------------------- model


def test_model_loads_with_names_and_conventions():
    model = mujoco.MjModel.from_xml_path(str(asset_path("human", "human.xml")))
    for name in human.MATERIALS.values():
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, name) >= 0, name
    for name in human.HAND_SITES.values():
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0, name
    names = tuple(model.joint(i).name for i in range(model.njnt))
    assert names == human.HUMAN_JOINTS
    assert all(int(t) == int(mujoco.mjtJoint.mjJNT_HINGE) for t in model.jnt_type)
    assert model.jnt_limited.all()
    assert (model.dof_damping > 0).all()
    assert model.nu == 0
    assert model.ngeom < 40
    assert set(model.geom_contype) == {collision.NONE[0]}
    assert set(model.geom_conaffinity) == {collision.NONE[1]}
    assert set(model.geom_group) == {collision.VISUAL_GROUP}
    assert (model.body_gravcomp[1:] == 1).all()
    assert model.body(human.ROOT_BODY).id == 1
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.site("human_head_top").xpos[2] == pytest.approx(human.REFERENCE_STATURE)
    for side, pos in human.SHOULDER_IN_ROOT.items():
        np.testing.assert_allclose(data.body(f"human_{side[0]}_upper_arm").xpos, pos)


def test_hand_site_frames_follow_the_documented_convention():
    """x toward the thumb, z out of the palm, at zero pose (arms hanging, palms to thighs)."""
    model = mujoco.MjModel.from_xml_path(str(asset_path("human", "human.xml")))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for side, medial in (("left", -1.0), ("right", 1.0)):
        R = data.site(human.HAND_SITES[side]).xmat.reshape(3, 3)
        np.testing.assert_allclose(R[:, 0], [1, 0, 0], atol=1e-12)  # thumb forward
        np.testing.assert_allclose(R[:, 2], [0, medial, 0], atol=1e-12)  # palm to the thigh
        # The grip centre is on the palm side of the hand, toward the body midline.
        palm = data.geom(f"human_{side[0]}_palm").xpos
        site = data.site(human.HAND_SITES[side]).xpos
        assert (site - palm)[1] * medial > 0.03


def test_joint_signs_are_anatomical():
    """Positive = flexion, abduction, internal rotation, pronation, radial deviation."""
    model = mujoco.MjModel.from_xml_path(str(asset_path("human", "human.xml")))
    data = mujoco.MjData(model)

    def hand(side, **q):
        data.qpos[:] = 0.0
        for k, v in q.items():
            data.qpos[model.joint(f"human_{side[0]}_{k}").qposadr[0]] = v
        mujoco.mj_kinematics(model, data)
        site = data.site(human.HAND_SITES[side])
        wrist = data.body(f"human_{side[0]}_hand").xpos.copy()
        return site.xpos.copy(), site.xmat.reshape(3, 3).copy(), wrist

    for side, medial in (("left", -1.0), ("right", 1.0)):
        p0, _, w0 = hand(side)
        assert hand(side, shoulder_y=0.5)[2][0] > w0[0] + 0.1  # arm forward
        assert (hand(side, shoulder_x=0.5)[2][1] - w0[1]) * medial < -0.1  # arm out
        bent = hand(side, elbow=1.57)[2]
        assert bent[0] > 0.2  # forearm forward
        assert (hand(side, elbow=1.57, shoulder_z=0.5)[2][1] - bent[1]) * medial > 0.05
        assert hand(side, elbow=1.57, wrist_z=1.0)[1][2, 2] < -0.5  # palm turns down
        assert (hand(side, wrist_x=0.5)[0] - p0)[1] * medial > 0.02  # toward the palm
        assert hand(side, wrist_y=0.3)[0][0] > p0[0] + 0.01  # toward the thumb


# ------------------------------------------------------------------------ appearance


def test_appearance_round_trips_through_json_exactly():
    for seed in range(5):
        app = human.sample_appearance(np.random.default_rng(seed))
        back = human.HumanAppearance.from_dict(json.loads(json.dumps(app.to_dict())))
        assert back == app
        assert back.to_dict() == app.to_dict()


def test_appearance_validation():
    with pytest.raises(ValueError):
        human.HumanAppearance(skin_rgb=(1.2, 0.5, 0.5))
    with pytest.raises(ValueError):
        human.HumanAppearance(shirt_rgb=(0.5, 0.5))
    with pytest.raises(ValueError):
        human.HumanAppearance(height=2.5)
    with pytest.raises(ValueError):
        human.HumanAppearance(height=float("nan"))
    d = human.HumanAppearance().to_dict()
    d["extra"] = 1
    with pytest.raises(ValueError):
        human.HumanAppearance.from_dict(d)
    assert human.HumanAppearance(hair_rgb=[0, 0, 0]).hair_rgb == (0.0, 0.0, 0.0)


def test_sample_appearance_is_seeded():
    a = human.sample_appearance(np.random.default_rng(7))
    b = human.sample_appearance(np.random.default_rng(7))
    c = human.sample_appearance(np.random.default_rng(8))
    assert a == b
    assert a != c
    apps = [human.sample_appearance(np.random.default_rng(s)) for s in range(50)]
    lo, hi = human.SAMPLED_STATURE_RANGE
    assert all(lo <= x.height <= hi for x in apps)
    assert len({x.skin_rgb for x in apps}) == 50


# Drawn by sample_appearance(default_rng(2024)) before person sets existed: "train" (the
# default) must keep drawing exactly this.
TRAIN_APPEARANCE_2024 = human.HumanAppearance(
    skin_rgb=(0.9514593920742955, 0.9061671218529015, 0.8336679658064899),
    shirt_rgb=(0.409748125931928, 0.19853390891680311, 0.49472353202571995),
    pants_rgb=(0.35157881350136105, 0.23017715498242292, 0.17532555893238383),
    hair_rgb=(0.06700845082942669, 0.02632314078490254, 0.053943863061549836),
    shoes_rgb=(0.6979071519645292, 0.5785373318577123, 0.3779657063070898),
    height=1.7790467100112355,
)


def test_train_person_set_draws_what_it_always_drew():
    assert human.sample_appearance(np.random.default_rng(2024)) == TRAIN_APPEARANCE_2024
    assert human.sample_appearance(np.random.default_rng(2024), "train") == TRAIN_APPEARANCE_2024
    # Both sets make the same calls, so what a caller draws next does not depend on the set.
    after = {}
    for person_set in human.PERSON_SETS:
        rng = np.random.default_rng(2024)
        human.sample_appearance(rng, person_set)
        after[person_set] = rng.bit_generator.state
    assert all(state == after["train"] for state in after.values())


def test_novel_colours_stay_clear_of_train_colours_however_jittered():
    jitter, clearance = human.COLOUR_JITTER, human.NOVEL_COLOUR_CLEARANCE
    assert clearance > jitter
    for field in human.PALETTES["train"]:
        train, novel = human.PALETTES["train"][field], human.PALETTES["novel"][field]
        # Max-abs distance between palette entries; each sample lies within +-jitter of its
        # entry (clipping to [0, 1] only moves it toward the entry), so this bounds every pair.
        for (a, rgb_a), (b, rgb_b) in itertools.product(train.items(), novel.items()):
            distance = np.max(np.abs(np.subtract(rgb_a, rgb_b)))
            assert distance >= 2 * jitter + clearance, (field, a, b, distance)
    rng = np.random.default_rng(0)
    for _ in range(200):
        app = human.sample_appearance(rng, "novel")
        for field, train in human.PALETTES["train"].items():
            nearest = min(
                np.max(np.abs(np.subtract(getattr(app, field), t))) for t in train.values()
            )
            assert nearest > jitter + clearance - 1e-12, (field, getattr(app, field))


def test_novel_statures_lie_outside_the_train_range_in_both_bands():
    lo, hi = human.SAMPLED_STATURE_RANGE
    short, tall = human.NOVEL_STATURE_BANDS
    assert human.STATURE_RANGE[0] <= short[0] < short[1] < lo
    assert hi < tall[0] < tall[1] <= human.STATURE_RANGE[1]
    heights = np.array(
        [human.sample_appearance(np.random.default_rng(s), "novel").height for s in range(300)]
    )
    in_short = (heights >= short[0]) & (heights <= short[1])
    in_tall = (heights >= tall[0]) & (heights <= tall[1] + 1e-12)
    assert np.all(in_short | in_tall)
    assert 100 < in_short.sum() < 200  # both bands drawn, about equally (same widths)


def test_each_factor_of_the_novel_person_alone_keeps_the_other_as_in_train():
    train_colours = human.PALETTES["train"]
    lo, hi = human.SAMPLED_STATURE_RANGE

    def from_train_palettes(app):
        return all(
            min(np.max(np.abs(np.subtract(getattr(app, f), t))) for t in p.values())
            <= human.COLOUR_JITTER + 1e-12
            for f, p in train_colours.items()
        )

    for seed in range(100):
        colours = human.sample_appearance(np.random.default_rng(seed), "novel_colours")
        stature = human.sample_appearance(np.random.default_rng(seed), "novel_stature")
        novel = human.sample_appearance(np.random.default_rng(seed), "novel")
        train = human.sample_appearance(np.random.default_rng(seed), "train")
        # the same draws: each factor's set takes novel's value of its factor and train's
        # value of the other, for the same generator state
        assert dataclasses.replace(colours, height=novel.height) == novel
        assert colours.height == train.height and lo <= colours.height <= hi
        assert dataclasses.replace(stature, height=train.height) == train
        assert stature.height == novel.height and not lo <= stature.height <= hi
        assert from_train_palettes(stature) and not from_train_palettes(colours)


def test_unknown_person_set_names_the_allowed_values():
    with pytest.raises(
        ValueError, match=r"person_set must be one of \('train', 'novel', .*\), got 'x'"
    ):
        human.sample_appearance(np.random.default_rng(0), "x")


def test_apply_appearance_scales_stature_and_recolours():
    heights = {}
    for height in (1.60, 1.75, 1.90):
        spec = human_spec()
        app = human.HumanAppearance(shirt_rgb=(0.1, 0.2, 0.3), height=height)
        human.apply_appearance(spec, app)
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        heights[height] = (
            data.site("human_head_top").xpos[2],
            data.body("human_l_upper_arm").xpos[2],
            data.site("human_right_hand").xpos[2],
        )
        rgba = model.mat_rgba[model.material("human_shirt").id]
        np.testing.assert_allclose(rgba, [0.1, 0.2, 0.3, 1.0], atol=1e-6)
        assert human.model_stature(model) == pytest.approx(height)
    for height, (top, shoulder, hand) in heights.items():
        ratio = height / human.REFERENCE_STATURE
        assert top == pytest.approx(height)
        assert shoulder == pytest.approx(heights[1.75][1] * ratio)
        assert hand == pytest.approx(heights[1.75][2] * ratio)


def test_apply_appearance_is_idempotent_and_works_after_attach():
    app = human.HumanAppearance(skin_rgb=(0.3, 0.2, 0.1), height=1.85)
    spec = scene_spec(app)
    human.apply_appearance(spec, app, prefix=PREFIX)  # twice: no compounding
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    top = data.site(PREFIX + "human_head_top").xpos
    assert top[2] == pytest.approx(1.85)
    assert top[0] == pytest.approx(STANCE_X - 0.01 * 1.85 / 1.75)  # facing -x
    rgba = model.mat_rgba[model.material(PREFIX + "human_skin").id]
    np.testing.assert_allclose(rgba[:3], app.skin_rgb, atol=1e-6)

    # MjSpec.attach of the whole file (with its light) through a frame also works.
    parent = mujoco.MjSpec()
    frame = parent.worldbody.add_frame(pos=[STANCE_X, 0, 0], quat=list(FACING_MINUS_X))
    parent.attach(human_spec(), prefix="p/", frame=frame)
    human.apply_appearance(parent, app, prefix="p/")
    model = parent.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.site("p/human_head_top").xpos[2] == pytest.approx(1.85)
    with pytest.raises(ValueError):
        human.apply_appearance(parent, app, prefix="wrong/")


# --------------------------------------------------------------------------- arm IK


def _grid():
    for side, ys in (("left", (-0.4, -0.2, 0.0, 0.1)), ("right", (-0.1, 0.0, 0.2, 0.4))):
        for x in (0.55, 0.7, 0.9):
            for y in ys:
                for z in (0.80, 0.95, 1.10):
                    yield side, np.array([x, y, z])


def test_arm_ik_reaches_grid_over_the_table(scene):
    model, data = scene
    qpos_before = data.qpos.copy()
    scratch = mujoco.MjData(model)
    failures = []
    for side, target in _grid():
        quat = human.side_grasp_quat(model, data, side, target, prefix=PREFIX)
        res = human.solve_arm_ik(model, data, side, target, quat, prefix=PREFIX, scratch=scratch)
        # Check the answer independently of the solver's own error report.
        check = mujoco.MjData(model)
        check.qpos[:] = data.qpos
        res.apply(model, check)
        mujoco.mj_kinematics(model, check)
        pos, q = kinematics.site_pose(model, check, PREFIX + human.HAND_SITES[side])
        pos_err = np.linalg.norm(pos - target)
        rot_err = kinematics.quat_angle_between(q, quat)
        if pos_err > 0.01 or rot_err > math.radians(5):
            failures.append((side, target, pos_err, rot_err))
        lo, hi = kinematics.joint_limits(model, res.joint_ids)
        assert np.all(res.qpos >= lo) and np.all(res.qpos <= hi)
    assert not failures, failures
    np.testing.assert_array_equal(data.qpos, qpos_before)  # the caller's data is untouched


def test_arm_ik_tracks_paths_continuously(scene):
    model, data0 = scene
    paths = (
        ("right", (0.90, 0.10, 1.05), (0.60, 0.35, 0.82)),
        ("left", (0.95, -0.10, 1.05), (0.58, -0.38, 0.80)),
        ("right", (0.60, 0.35, 0.82), (0.88, -0.05, 0.82)),
    )
    for side, a, b in paths:
        data = mujoco.MjData(model)
        data.qpos[:] = data0.qpos
        mujoco.mj_kinematics(model, data)
        arm = human.HumanArm(model, side, prefix=PREFIX)
        a, b = np.array(a), np.array(b)
        n = int(math.ceil(np.linalg.norm(b - a) / 0.01))
        prev = None
        for i in range(n + 1):
            target = a + (b - a) * i / n
            quat = human.side_grasp_quat(model, data, side, target, prefix=PREFIX)
            res = arm.solve(data, target, quat)
            assert res.pos_error < 0.01 and res.rot_error < math.radians(5), (side, i)
            if prev is not None:
                jump = np.abs(res.qpos - prev).max()
                assert jump < 0.3, (side, i, jump)
            prev = res.qpos
            human.set_human_qpos(model, data, arm.pose(), prefix=PREFIX, forward=True)


def test_kinematic_human_holds_its_pose_under_physics(scene):
    model, data0 = scene
    data = mujoco.MjData(model)
    target = np.array([0.7, 0.25, 0.85])
    quat = human.side_grasp_quat(model, data0, "right", target, prefix=PREFIX)
    res = human.solve_arm_ik(model, data0, "right", target, quat, prefix=PREFIX)
    pose = human.pose_dict(human.READY_POSE)
    pose.update({k[len(PREFIX) :]: v for k, v in res.as_dict(model).items()})
    data.qvel[:] = 1.0  # stale velocities must be cleared
    human.set_human_qpos(model, data, pose, prefix=PREFIX)
    before = human.get_human_qpos(model, data, prefix=PREFIX)
    np.testing.assert_allclose(before, list(pose.values()))
    for _ in range(int(round(1.0 / model.opt.timestep))):
        mujoco.mj_step(model, data)
    after = human.get_human_qpos(model, data, prefix=PREFIX)
    np.testing.assert_allclose(after, before, atol=1e-6, rtol=0)


def test_set_human_qpos_checks_inputs(scene):
    model, _ = scene
    data = mujoco.MjData(model)
    with pytest.raises(ValueError):
        human.set_human_qpos(model, data, {"human_tail": 1.0}, prefix=PREFIX)
    with pytest.raises(ValueError):
        human.set_human_qpos(model, data, [0.0, 1.0], prefix=PREFIX)
    human.set_human_qpos(model, data, {"human_l_elbow": 9.0}, prefix=PREFIX)  # clipped
    assert data.joint(PREFIX + "human_l_elbow").qpos[0] == pytest.approx(2.5)


def test_neck_looks_down_at_the_table(scene):
    model, data = scene
    point = [0.5, 0.0, 1.0]
    upright = human.neck_angle_to_look_at(model, data, point, prefix=PREFIX)
    eye = data.xpos[model.body(PREFIX + "human_head").id] + [-0.09, 0, 0.17]
    expected = math.atan2(eye[2] - point[2], eye[0] - point[0])
    assert upright == pytest.approx(expected, abs=0.02)
    leaning = mujoco.MjData(model)
    leaning.qpos[:] = data.qpos
    human.set_human_qpos(model, leaning, {"human_waist": 0.3}, prefix=PREFIX, forward=True)
    lean = human.neck_angle_to_look_at(model, leaning, point, prefix=PREFIX)
    assert lean < upright - 0.2  # leaning forward, the head tips back less far down


# ------------------------------------------------------------------- generic IK solver

PLANAR = """
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <body name="l1">
      <joint name="j1" axis="0 0 1" range="-3 3"/>
      <geom type="capsule" fromto="0 0 0 1 0 0" size="0.05"/>
      <body name="l2" pos="1 0 0">
        <joint name="j2" axis="0 0 1" range="{j2_lo} {j2_hi}"/>
        <geom type="capsule" fromto="0 0 0 0.8 0 0" size="0.05"/>
        <body name="l3" pos="0.8 0 0">
          <joint name="j3" axis="0 0 1" range="-3 3"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.05"/>
          <site name="tip" pos="0.3 0 0"/>
        </body>
      </body>
    </body>
    <body name="other" pos="0 2 0">
      <joint name="other" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.1 0.1 0.1"/>
    </body>
  </worldbody>
</mujoco>
"""


def planar(j2_lo=-2.8, j2_hi=2.8):
    model = mujoco.MjModel.from_xml_string(PLANAR.format(j2_lo=j2_lo, j2_hi=j2_hi))
    return model, mujoco.MjData(model)


def two_link(x, y, l1=1.0, l2=0.8, elbow=1.0):
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    q2 = elbow * math.acos(c2)
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return q1, q2


def test_solve_ik_planar_position_and_orientation_match_analytic():
    model, data = planar()
    data.qpos[model.joint("other").qposadr[0]] = 0.37
    before = data.qpos.copy()
    phi = 0.6  # tip heading in the plane
    wrist = np.array([1.1, 0.7])
    target = np.array([*(wrist + 0.3 * np.array([math.cos(phi), math.sin(phi)])), 0.0])
    quat = kinematics.quat_from_axis_angle([0, 0, 1], phi)
    res = kinematics.solve_ik(
        model, data, "tip", target, quat, joints=["j1", "j2", "j3"], q_init=[0.2, 0.8, 0.0]
    )
    assert res.success and res.pos_error < 1e-3 and res.rot_error < 1e-2
    q1, q2 = two_link(*wrist)
    np.testing.assert_allclose(res.qpos, [q1, q2, phi - q1 - q2], atol=5e-3)
    np.testing.assert_array_equal(data.qpos, before)  # data untouched, "other" included
    assert res.as_dict(model).keys() == {"j1", "j2", "j3"}

    # Position only, two joints: the elbow-up branch from an elbow-up start.
    res = kinematics.solve_ik(
        model, data, "tip", [1.2, 0.9, 0], joints=["j1", "j2"], q_init=[0.5, -0.5], tol_pos=1e-5
    )
    assert res.success
    data2 = mujoco.MjData(model)
    data2.qpos[[0, 1]] = res.qpos
    mujoco.mj_kinematics(model, data2)
    pos, _ = kinematics.site_pose(model, data2, "tip")
    np.testing.assert_allclose(pos, [1.2, 0.9, 0.0], atol=1e-5)
    assert res.qpos[1] < 0


def test_solve_ik_orientation_only_turns_the_last_joint_to_the_heading():
    model, data = planar()
    data.qpos[[0, 1]] = [0.4, -0.3]  # j1, j2 held where they are
    quat = kinematics.quat_from_axis_angle([0, 0, 1], 0.9)
    res = kinematics.solve_ik(model, data, "tip", None, quat, joints=["j3"], tol_rot=1e-6)
    assert res.success and res.pos_error == 0.0 and res.rot_error < 1e-6
    np.testing.assert_allclose(res.qpos, [0.9 - 0.4 + 0.3], atol=1e-6)
    with pytest.raises(ValueError, match="needs a target"):
        kinematics.solve_ik(model, data, "tip", None, None, joints=["j3"])


def test_solve_ik_respects_joint_limits_and_reports_failure():
    model, data = planar(j2_lo=-1.0, j2_hi=1.0)
    # Close to the base: needs |j2| > 2.5, beyond the +-1 rad limit.
    res = kinematics.solve_ik(
        model, data, "tip", [0.5, 0.0, 0.0], joints=["j1", "j2"], q_init=[0.1, 0.3]
    )
    assert not res.success
    lo, hi = kinematics.joint_limits(model, res.joint_ids)
    assert np.all(res.qpos >= lo) and np.all(res.qpos <= hi)
    assert abs(res.qpos[1]) == pytest.approx(1.0)  # pinned at the limit: the best it can do
    l1, l2 = 1.0, 0.8 + 0.3
    closest = math.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * math.cos(1.0))
    assert res.pos_error == pytest.approx(closest - 0.5, abs=2e-3)

    # Out of reach entirely: fails, the arm stretched toward the target.
    res = kinematics.solve_ik(model, data, "tip", [0.0, 3.0, 0.0], joints=["j1", "j2", "j3"])
    assert not res.success
    assert res.pos_error == pytest.approx(3.0 - 2.1, abs=0.02)


def test_solve_ik_is_deterministic_and_checks_joints():
    model, data = planar()
    runs = [
        kinematics.solve_ik(
            model,
            data,
            "tip",
            [1.0, 1.0, 0],
            joints=["j1", "j2", "j3"],
            nullspace_target=[0, 0.5, 0.5],
        )
        for _ in range(2)
    ]
    np.testing.assert_array_equal(runs[0].qpos, runs[1].qpos)
    with pytest.raises(ValueError):
        kinematics.solve_ik(model, data, "tip", [1, 1, 0], joints=["nope"])
    with pytest.raises(ValueError):
        kinematics.solve_ik(model, data, "nope", [1, 1, 0], joints=["j1"])
    with pytest.raises(ValueError):
        kinematics.solve_ik(model, data, "tip", [1, 1, 0], joints=["j1", "j1"])
    ball = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint name="b" type="ball"/><geom size="0.1"/>'
        '<site name="s" pos="1 0 0"/></body></worldbody></mujoco>'
    )
    with pytest.raises(ValueError):
        kinematics.solve_ik(ball, mujoco.MjData(ball), "s", [0, 1, 0], joints=["b"])


def test_quaternion_helpers_wrap_mujoco_consistently():
    q = kinematics.quat_from_axis_angle([1, 2, 3], 0.7)
    np.testing.assert_allclose(kinematics.quat_from_mat(kinematics.mat_from_quat(q)), q)
    axis, angle = kinematics.quat_to_axis_angle(q)
    np.testing.assert_allclose(axis, np.array([1, 2, 3]) / math.sqrt(14))
    assert angle == pytest.approx(0.7)
    r = kinematics.quat_from_axis_angle([0, 0, 1], 0.4)
    qr = kinematics.quat_mul(q, r)
    np.testing.assert_allclose(
        kinematics.mat_from_quat(qr), kinematics.mat_from_quat(q) @ kinematics.mat_from_quat(r)
    )
    np.testing.assert_allclose(
        kinematics.quat_mul(q, kinematics.quat_conj(q)), [1, 0, 0, 0], atol=1e-12
    )
    v = np.array([0.3, -0.2, 0.5])
    np.testing.assert_allclose(kinematics.rotate_vector(q, v), kinematics.mat_from_quat(q) @ v)
    assert kinematics.quat_angle_between(qr, q) == pytest.approx(0.4)
    assert kinematics.quat_angle_between(q, -q) == pytest.approx(0.0, abs=1e-12)


# --------------------------------------------------------------- posture at the table


def _table_scene(height: float):
    """The benchmark's human-acting scene (real stance and table) with a given stature."""
    import dataclasses

    from baxter_imitate.tasks.config import sample_task_config
    from baxter_imitate.world.scene import compose_scene

    config = sample_task_config("place", np.random.default_rng(0)).with_actor("human")
    config = dataclasses.replace(config, human=dataclasses.replace(config.human, height=height))
    scene = compose_scene(config)
    data = mujoco.MjData(scene.model)
    human.set_human_qpos(scene.model, data, human.REST_POSE, prefix=PREFIX, forward=True)
    return scene.model, data


@pytest.mark.parametrize("height", [1.60, 1.75, 1.90])
def test_side_grasps_over_the_table_keep_the_trunk_nearly_upright(height):
    """Holding an upright object anywhere in the object region, just above the table."""
    from baxter_imitate.world import workspace

    model, data = _table_scene(height)
    for side, region in (("right", "left"), ("left", "right")):  # the hand on the objects' side
        r = workspace.ARM_REGIONS[region]
        arm = human.HumanArm(model, side, prefix=PREFIX)
        for x in (r.x_min, (r.x_min + r.x_max) / 2, r.x_max):
            for y in (r.y_min, (r.y_min + r.y_max) / 2, r.y_max):
                target = np.array([x, y, 0.89])
                result, quat = arm.solve_side_grasp(data, target)
                assert result.success, (height, side, target)
                R = kinematics.mat_from_quat(quat)
                np.testing.assert_allclose(R[:, 0], [0, 0, 1], atol=1e-9)  # thumb up
                waist_yaw, lean = result.qpos[:2]
                assert lean < 0.6, (height, side, target, lean)
                assert abs(waist_yaw) < 0.45, (height, side, target, waist_yaw)
                assert arm.posture_cost() == pytest.approx(
                    human.posture_cost(model, arm.joint_names, result.qpos)
                )


def test_axis_ik_reaches_the_axis_and_leaves_the_roll_free():
    model, data = _table_scene(1.75)
    site = PREFIX + human.HAND_SITES["right"]
    before = data.qpos.copy()
    target, axis = np.array([0.75, 0.15, 0.97]), np.array([0.0, -0.8, -0.6])  # a cup tipped over
    axis /= np.linalg.norm(axis)
    # A hold of that axis with the palm pinned (facing -x cross the axis) by a full-pose solve.
    palm = -np.cross(axis, [1.0, 0.0, 0.0])
    palm /= np.linalg.norm(palm)
    pinned_quat = kinematics.quat_from_mat(np.column_stack([axis, np.cross(palm, axis), palm]))
    pinned = human.solve_arm_ik(model, data, "right", target, pinned_quat, PREFIX)
    assert pinned.success
    names = human.arm_joint_names("right", True, PREFIX)
    res = human.solve_arm_axis_ik(model, data, "right", target, axis, PREFIX, q_init=pinned.qpos)
    assert res.success
    check = mujoco.MjData(model)
    check.qpos[:] = data.qpos
    res.apply(model, check)
    mujoco.mj_kinematics(model, check)
    pos, quat = kinematics.site_pose(model, check, site)
    R = kinematics.mat_from_quat(quat)
    assert np.linalg.norm(pos - target) < 1e-3
    assert math.acos(np.clip(R[:, 0] @ axis, -1, 1)) < 1e-2
    np.testing.assert_array_equal(data.qpos, before)
    # The roll about the axis was free: the solver turned the palm to a more natural pose.
    assert R[:, 2] @ palm < 0.99
    cost = human.posture_cost(model, names, res.qpos)
    assert cost < human.posture_cost(model, names, pinned.qpos)
    arm = human.HumanArm(model, "right", prefix=PREFIX)
    first = arm.solve_axis(data, target, axis)
    again = arm.solve_axis(data, target + [0, 0, 0.01], axis)  # warm-started: a small step
    assert first.success and again.success
    assert np.abs(again.qpos - first.qpos).max() < 0.1
