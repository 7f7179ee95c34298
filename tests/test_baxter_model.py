"""Baxter model tests: loading, stability, kinematics against the URDF and by hand, gains,
head camera framing and the gripper."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest
import yourdfpy

from baxter_imitate.world import robot
from baxter_imitate.world.paths import asset_path
from baxter_imitate.world.robot import ARM_JOINTS, Baxter

BAXTER_XML = asset_path("baxter", "baxter.xml")
SCENE_XML = asset_path("baxter", "scene.xml")
BAXTER_URDF = asset_path("baxter", "baxter.urdf")
MIRROR = np.diag([1.0, -1.0, 1.0])  # reflection y -> -y
# Mirrored left/right configurations: joints about in-plane axes (s0, e0, w0, w2) flip sign.
MIRROR_SIGNS = np.array([-1, 1, -1, 1, -1, 1, -1])


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(BAXTER_XML))


@pytest.fixture(scope="module")
def urdf() -> yourdfpy.URDF:
    return yourdfpy.URDF.load(str(BAXTER_URDF), build_scene_graph=True, load_meshes=False)


def home_data(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return data


def pose_in_base(model, data, site: str) -> tuple[np.ndarray, np.ndarray]:
    base = model.body("base").id
    rb, pb = data.xmat[base].reshape(3, 3), data.xpos[base]
    sid = model.site(site).id
    return rb.T @ (data.site_xpos[sid] - pb), rb.T @ data.site_xmat[sid].reshape(3, 3)


def rotation_angle_deg(ra: np.ndarray, rb: np.ndarray) -> float:
    cos = np.clip((np.trace(ra.T @ rb) - 1.0) / 2.0, -1.0, 1.0)
    return float(np.degrees(np.arccos(cos)))


def random_arm_config(model, rng) -> np.ndarray:
    lo, hi = model.jnt_range[[model.joint(n).id for n in ARM_JOINTS]].T
    return rng.uniform(lo, hi)


# ------------------------------------------------------------------ loading and stability
@pytest.mark.parametrize("path", [BAXTER_XML, SCENE_XML], ids=["baxter", "scene"])
def test_steps_under_random_control_without_warnings(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange.T
    resample = round(0.1 / m.opt.timestep)
    for step in range(round(1.0 / m.opt.timestep)):
        if step % resample == 0:
            d.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(m, d)
    warnings = {mujoco.mjtWarning(i).name: d.warning[i].number for i in range(len(d.warning))}
    assert all(n == 0 for n in warnings.values()), warnings
    for name in ("qpos", "qvel", "qacc", "act", "ctrl"):
        assert np.all(np.isfinite(getattr(d, name))), name


def test_options_names_and_limits(model):
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.timestep == pytest.approx(0.002)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert model.opt.impratio == pytest.approx(10.0)
    root = model.body("base")
    assert root.parentid[0] == 0 and root.pos[2] == pytest.approx(0.93)
    for i, name in enumerate(ARM_JOINTS):
        j = model.joint(name)
        assert j.type[0] == mujoco.mjtJoint.mjJNT_HINGE and j.limited[0]
        np.testing.assert_allclose(j.range, robot.ARM_JOINT_LIMITS[i])
        a = model.actuator(name)
        assert a.trnid[0] == j.id
        np.testing.assert_allclose(a.ctrlrange, robot.ARM_JOINT_LIMITS[i])
        np.testing.assert_allclose(a.forcerange, [-robot.EFFORT_LIMITS[i], robot.EFFORT_LIMITS[i]])
        assert model.body_gravcomp[j.bodyid[0]] == 1.0
    np.testing.assert_allclose(model.joint("head_pan").range, robot.HEAD_PAN_LIMITS)
    names = [model.actuator(i).name for i in range(model.nu)]
    assert names == [*ARM_JOINTS, "left_gripper", "right_gripper", "head_pan"]
    for arm in robot.ARMS:
        np.testing.assert_allclose(model.actuator(robot.gripper_actuator(arm)).ctrlrange, [0, 1])
    # visual / collision classes (collision.py conventions)
    for g in range(model.ngeom):
        if model.geom_group[g] == 2:
            assert model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0
        else:
            assert model.geom_group[g] == 3
            assert model.geom_contype[g] == 1 and model.geom_conaffinity[g] == 1


def test_home_keyframe(model):
    d = home_data(model)
    bx = Baxter(model)
    np.testing.assert_allclose(bx.arm_qpos(d), robot.HOME_QPOS)
    np.testing.assert_allclose(d.ctrl[bx.actuator_ids], robot.HOME_QPOS)
    np.testing.assert_allclose(bx.gripper_opening(d), [1.0, 1.0])
    np.testing.assert_allclose(d.ctrl[bx.gripper_actuator_ids], [1.0, 1.0])
    assert d.ncon == 0
    # gravity compensation + position servo: the hands stay put at home
    p0 = d.site_xpos[bx.grip_site_ids].copy()
    for _ in range(500):
        mujoco.mj_step(model, d)
    assert np.abs(d.site_xpos[bx.grip_site_ids] - p0).max() < 1e-3


# ------------------------------------------------------------------ kinematics
def test_urdf_matches_table_and_mjcf(model, urdf):
    joints = urdf.joint_map
    for i, name in enumerate(ARM_JOINTS):
        lim = joints[name].limit
        np.testing.assert_allclose([lim.lower, lim.upper], robot.ARM_JOINT_LIMITS[i])
        assert lim.effort == robot.EFFORT_LIMITS[i]
        assert lim.velocity == robot.VELOCITY_LIMITS[i]
        np.testing.assert_allclose(joints[name].axis, [0, 0, 1])
    for name, link in urdf.link_map.items():
        if link.inertial is None:
            continue
        body = model.body(name)
        assert body.mass[0] == pytest.approx(link.inertial.mass)
        np.testing.assert_allclose(body.inertia, np.diag(link.inertial.inertia), atol=1e-12)
        np.testing.assert_allclose(body.ipos, link.inertial.origin[:3, 3], atol=1e-12)


def test_fk_matches_urdf(model, urdf):
    d = mujoco.MjData(model)
    bx = Baxter(model)
    rng = np.random.default_rng(20190601)
    frames = ("left_hand", "right_hand", "head_camera")
    for _ in range(60):
        q = random_arm_config(model, rng)
        pan = rng.uniform(*robot.HEAD_PAN_LIMITS)
        bx.set_arm_qpos(d, q)
        d.qpos[model.jnt_qposadr[model.joint("head_pan").id]] = pan
        mujoco.mj_kinematics(model, d)
        urdf.update_cfg({**dict(zip(ARM_JOINTS, q, strict=True)), "head_pan": pan})
        for frame in frames:
            pos, rot = pose_in_base(model, d, frame)
            t = urdf.get_transform(frame, "base")
            assert np.linalg.norm(pos - t[:3, 3]) < 1e-3, frame
            assert rotation_angle_deg(rot, t[:3, :3]) < 0.1, frame
        # the URDF gripper endpoint (0.025 m beyond the hand) is the MJCF body of that name
        for arm in robot.ARMS:
            b = model.body(f"{arm}_gripper").id
            t = urdf.get_transform(f"{arm}_gripper", "base")
            np.testing.assert_allclose(d.xpos[b] - [0, 0, 0.93], t[:3, 3], atol=1e-6)


def test_fk_zero_pose_by_hand(model, urdf):
    """All joints at zero: the left arm lies straight out along its mount's x axis.

    In the mount frame the joint offsets of the table add up as follows (at zero every
    revolute joint keeps the frames of the chain alternating between "z along the arm" and
    "x along the arm", so each offset is a step along mount X or a drop along mount -Z):
      s0 (0.055695, 0, 0.011038) + s1 (0.069, 0, 0.27035)           -> (0.124695, 0, 0.281388)
      + e0 0.102 along X                                               -> (0.226695, 0, 0.281388)
      + e1 0.26242 along X, 0.069 along -Z                             -> (0.489115, 0, 0.212388)
      + w0 0.10359 along X                                             -> (0.592705, 0, 0.212388)
      + w1 0.2707 along X, 0.01 along -Z                               -> (0.863405, 0, 0.202388)
      + w2 0.115975 along X                                            -> (0.979380, 0, 0.202388)
      + hand 0.11355 along X                                           -> (1.092930, 0, 0.202388)
    The hand frame: x = mount -Z, y = mount Y, z = mount X. The mount sits at
    (0.024645, 0.219645, 0.118588) in base, yawed by 0.7854 rad.
    """
    hand_in_mount = np.array([1.092930, 0.0, 0.202388])
    yaw = 0.7854
    c, s = np.cos(yaw), np.sin(yaw)
    mount_rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    expected = np.array([0.024645, 0.219645, 0.118588]) + mount_rot @ hand_in_mount
    # c = 0.70710548, s = 0.70710808: expected = (0.797461, 0.992465, 0.320976)
    np.testing.assert_allclose(expected, [0.797461, 0.992465, 0.320976], atol=1e-6)
    expected_rot = mount_rot @ np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # columns x, y, z

    d = mujoco.MjData(model)
    mujoco.mj_kinematics(model, d)
    pos, rot = pose_in_base(model, d, "left_hand")
    np.testing.assert_allclose(pos, expected, atol=1e-6)
    np.testing.assert_allclose(rot, expected_rot, atol=1e-6)
    urdf.update_cfg(dict.fromkeys(ARM_JOINTS, 0.0))
    np.testing.assert_allclose(urdf.get_transform("left_hand", "base")[:3, 3], expected, atol=1e-6)
    # right hand: the mirror image
    pos_r, rot_r = pose_in_base(model, d, "right_hand")
    np.testing.assert_allclose(pos_r, MIRROR @ expected, atol=1e-6)
    # grip site: GRIP_OFFSET along the hand's z (here mount X)
    grip, _ = pose_in_base(model, d, "left_grip")
    np.testing.assert_allclose(grip, expected + robot.GRIP_OFFSET * expected_rot[:, 2], atol=1e-6)


def test_mirror_symmetry(model):
    d = mujoco.MjData(model)
    bx = Baxter(model)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q_left = random_arm_config(model, rng)[:7]
        bx.set_arm_qpos(d, np.concatenate([q_left, MIRROR_SIGNS * q_left]))
        mujoco.mj_kinematics(model, d)
        for site in ("hand", "grip"):
            pl, rl = pose_in_base(model, d, f"left_{site}")
            pr, rr = pose_in_base(model, d, f"right_{site}")
            np.testing.assert_allclose(pr, MIRROR @ pl, atol=1e-9)
            np.testing.assert_allclose(rr, MIRROR @ rl @ MIRROR, atol=1e-9)


def test_s0_rotates_hand_about_mount_z(model):
    d = mujoco.MjData(model)
    bx = Baxter(model)
    rng = np.random.default_rng(3)
    q = random_arm_config(model, rng)
    q[0] = 0.0
    bx.set_arm_qpos(d, q)
    mujoco.mj_kinematics(model, d)
    mount = model.body("left_arm_mount").id
    rm, pm = d.xmat[mount].reshape(3, 3), d.xpos[mount]
    axis_point = pm + rm @ np.array([0.055695, 0.0, 0.011038])  # s0 joint origin
    p0 = rm.T @ (d.site_xpos[bx.hand_site_ids[0]] - axis_point)
    for theta in (-1.2, 0.5, 1.6):
        q[0] = theta
        bx.set_arm_qpos(d, q)
        mujoco.mj_kinematics(model, d)
        p = rm.T @ (d.site_xpos[bx.hand_site_ids[0]] - axis_point)
        c, s = np.cos(theta), np.sin(theta)
        np.testing.assert_allclose(p, np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ p0, atol=1e-9)


# ------------------------------------------------------------------ actuators
def step_response(model, mask: np.ndarray, delta: float = 0.3, duration: float = 0.5):
    d = home_data(model)
    bx = Baxter(model)
    target = robot.HOME_QPOS + delta * mask
    bx.set_ctrl(d, target, np.ones(2))
    limits = model.actuator_forcerange[bx.actuator_ids, 1]
    peak = np.zeros(14)
    for _ in range(round(duration / model.opt.timestep)):
        mujoco.mj_step(model, d)
        peak = np.maximum(peak, np.abs(d.actuator_force[bx.actuator_ids]))
    assert np.all(peak <= limits + 1e-9)
    return np.degrees(np.abs(bx.arm_qpos(d) - target))


def test_tracks_step_of_all_joints(model):
    for sign in (1.0, -1.0):
        err = step_response(model, sign * np.ones(14))
        assert err.max() < 1.0, err


@pytest.mark.parametrize("joint", range(7), ids=robot.JOINT_SUFFIXES)
def test_tracks_step_of_one_joint(model, joint):
    mask = np.zeros(14)
    mask[[joint, joint + 7]] = 1.0
    err = step_response(model, mask)
    assert err.max() < 1.0, err


# ------------------------------------------------------------------ head camera
def project(model, data, camera: str, points: np.ndarray, size: int = 128) -> np.ndarray:
    """Pinhole projection to (column, row) pixels; MuJoCo cameras look along -z, +y up."""
    cid = model.camera(camera).id
    rot, pos = data.cam_xmat[cid].reshape(3, 3), data.cam_xpos[cid]
    local = (np.atleast_2d(points) - pos) @ rot  # rows: camera-frame coordinates
    assert np.all(local[:, 2] < 0), "point behind the camera"
    focal = 0.5 * size / np.tan(np.radians(model.cam_fovy[cid]) / 2)
    col = size / 2 + focal * local[:, 0] / -local[:, 2]
    row = size / 2 - focal * local[:, 1] / -local[:, 2]
    return np.stack([col, row], axis=1)


def inside(pixels: np.ndarray, size: int = 128, margin: float = 2.0) -> bool:
    return bool(np.all((pixels >= margin) & (pixels <= size - margin)))


def reach(model, data, bx: Baxter, arm: str, target: np.ndarray) -> None:
    """Position-only damped least squares on one arm's grip site (test helper)."""
    i = bx.arm_index(arm)
    cols = bx.dof_adr[7 * i : 7 * i + 7]
    jac = np.zeros((3, model.nv))
    lo, hi = robot.ARM_JOINT_LIMITS[7 * i : 7 * i + 7].T
    for _ in range(100):
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        err = target - data.site_xpos[bx.grip_site_ids[i]]
        if np.linalg.norm(err) < 1e-4:
            break
        mujoco.mj_jacSite(model, data, jac, None, bx.grip_site_ids[i])
        j = jac[:, cols]
        dq = j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(3), err)
        adr = bx.qpos_adr[7 * i : 7 * i + 7]
        data.qpos[adr] = np.clip(data.qpos[adr] + dq, lo, hi)
    assert np.linalg.norm(target - data.site_xpos[bx.grip_site_ids[i]]) < 1e-3


def test_head_camera_sees_table_and_hands_over_it(model):
    d = home_data(model)
    bx = Baxter(model)
    cam = model.camera(robot.HEAD_CAMERA)
    assert cam.bodyid[0] == model.body("head").id
    # near the URDF head camera frame (the camera is 3 cm in front of it, off the screen)
    cam_pos = d.cam_xpos[cam.id]
    assert np.linalg.norm(cam_pos - d.site_xpos[bx.head_camera_site_id]) < 0.05
    # looks down at the table: centre ray through world (0.75, 0, 0.80)
    view = -d.cam_xmat[cam.id].reshape(3, 3)[:, 2]
    to_target = np.array([0.75, 0.0, 0.80]) - cam_pos
    assert np.degrees(np.arccos(view @ to_target / np.linalg.norm(to_target))) < 0.5
    # the table region where objects stand, at the table top (z = 0.75) and 12 cm above
    xs, ys = np.meshgrid([0.55, 0.725, 0.9], [-0.35, 0.0, 0.35])
    table = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.75)], axis=1)
    assert inside(project(model, d, "head", table))
    assert inside(project(model, d, "head", table + [0, 0, 0.12]))
    # both hands over the table (grip sites 20 cm above its near and far object rows)
    for arm, y in (("left", 0.3), ("right", -0.3)):
        for x in (0.55, 0.9):
            reach(model, d, bx, arm, np.array([x, y, 0.95]))
            mujoco.mj_kinematics(model, d)
            i = bx.arm_index(arm)
            sites = np.stack([d.site_xpos[bx.grip_site_ids[i]], d.site_xpos[bx.hand_site_ids[i]]])
            assert inside(project(model, d, "head", sites))


def test_home_hands_are_outside_a_72_degree_head_view(model):
    """Documented limitation: Rethink's neutral pose holds the hands at y = +-0.83 m, 63 deg
    off the head's forward axis; no camera at the head with fovy < ~97 deg sees them."""
    d = home_data(model)
    bx = Baxter(model)
    grips = d.site_xpos[bx.grip_site_ids]
    np.testing.assert_allclose(np.abs(grips[:, 1]), 0.836, atol=0.005)
    px = project(model, d, "head", grips)
    assert np.all((px[:, 0] < 0) | (px[:, 0] > 128))


# ------------------------------------------------------------------ gripper
def jaw_width(model, data, arm: str) -> float:
    """Distance between the inner faces of the two finger pads, measured in the hand frame."""
    site = model.site(robot.hand_site(arm)).id
    rot = data.site_xmat[site].reshape(3, 3)
    faces = []
    for finger in ("l", "r"):
        body = model.body(f"{arm}_{finger}_finger").id
        pads = [
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == body and model.geom_condim[g] == 6
        ]
        assert len(pads) == 1
        g = pads[0]
        y = (rot.T @ (data.geom_xpos[g] - data.site_xpos[site]))[1]
        faces.append(y - np.sign(y) * model.geom_size[g][1])
    return faces[0] - faces[1]


def test_gripper_open_close(model):
    d = home_data(model)
    bx = Baxter(model)
    closed, opened = robot.GRIPPER_OPEN_RANGE
    for arm in robot.ARMS:
        assert jaw_width(model, d, arm) == pytest.approx(opened, abs=1e-6)
    for command, width in ((0.0, closed), (1.0, opened), (0.5, (closed + opened) / 2)):
        bx.set_ctrl(d, robot.HOME_QPOS, np.full(2, command))
        for _ in range(250):
            mujoco.mj_step(model, d)
        for arm in robot.ARMS:
            assert jaw_width(model, d, arm) == pytest.approx(width, abs=2e-3), (arm, command)
        np.testing.assert_allclose(bx.gripper_opening(d), command, atol=0.05)
        force = d.actuator_force[bx.gripper_actuator_ids]
        assert np.all(np.abs(force) <= 40.0 + 1e-9)
    # fingers slide along the hand's y axis, symmetrically about the grip site
    mujoco.mj_kinematics(model, d)
    for arm in robot.ARMS:
        hand = model.site(robot.hand_site(arm)).id
        rot = d.site_xmat[hand].reshape(3, 3)
        grip = rot.T @ (d.site_xpos[model.site(robot.grip_site(arm)).id] - d.site_xpos[hand])
        np.testing.assert_allclose(grip, robot.GRIP_OFFSET * robot.APPROACH_AXIS, atol=1e-9)
        for finger in ("l", "r"):
            axis = model.joint(f"{arm}_finger_{finger}").axis
            sign = 1.0 if finger == "l" else -1.0
            np.testing.assert_allclose(axis, sign * robot.FINGER_SLIDE_AXIS)


# ------------------------------------------------------------------ robot helper
def test_robot_helper_round_trip_and_prefix(model):
    d = mujoco.MjData(model)
    bx = Baxter(model)
    q = random_arm_config(model, np.random.default_rng(1))
    bx.set_arm_qpos(d, q)
    np.testing.assert_allclose(bx.arm_qpos(d), q)
    bx.set_gripper_opening(d, 0.25, 0.75)
    np.testing.assert_allclose(bx.gripper_opening(d), [0.25, 0.75])
    bx.set_ctrl(d, q + 10.0, np.array([2.0, -1.0]))
    np.testing.assert_allclose(d.ctrl[bx.actuator_ids], robot.ARM_JOINT_LIMITS[:, 1])
    np.testing.assert_allclose(d.ctrl[bx.gripper_actuator_ids], [1.0, 0.0])
    assert robot.opening_to_width(0.5) == pytest.approx(0.075)
    assert robot.width_to_opening(0.075) == pytest.approx(0.5)
    with pytest.raises(ValueError):
        robot.hand_site("middle")

    # <option> is not carried over by attach: a parent must set Baxter's options itself
    # (a mismatch is reported as an "Attach conflict" warning and the parent's value kept).
    parent = mujoco.MjSpec()
    parent.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    parent.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    parent.option.impratio = 10.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parent.attach(
            mujoco.MjSpec.from_file(str(BAXTER_XML)),
            prefix="bx/",
            frame=parent.worldbody.add_frame(),
        )
        attached = parent.compile()
    assert attached.opt.integrator == model.opt.integrator
    bx2 = Baxter(attached, prefix="bx/")
    np.testing.assert_array_equal(bx2.qpos_adr, bx.qpos_adr)
    assert attached.site(int(bx2.grip_site_ids[1])).name == "bx/right_grip"
    with pytest.raises(KeyError):
        Baxter(attached)


def test_model_folder_has_readme_and_license():
    for name in ("README.md", "LICENSE", "baxter.urdf", "scene.xml"):
        assert asset_path("baxter", name).stat().st_size > 0


def test_wrist_hold_keeps_the_hand_orientation_and_the_shoulder_and_elbow():
    from baxter_imitate.world.kinematics import quat_angle_between, rotate_vector

    start = robot.HOME_QPOS.copy()
    hold = robot.WristHold()
    with pytest.raises(RuntimeError, match="reset"):
        hold(start)
    hold.reset(np.concatenate([start, [0.0, 1.0]]))  # agent_pos: the joints, then grippers
    target = start + np.array([0.1, -0.15, 0.05, 0.2, 0.3, -0.25, 0.2] * 2)
    out = hold(target.astype(np.float32))
    assert out.dtype == np.float32 and out.shape == (14,)
    np.testing.assert_array_equal(
        out[np.r_[0:4, 7:11]], target[np.r_[0:4, 7:11]].astype(np.float32)
    )
    for quat, held in zip(hold.hand_orientations(out), hold.orientations, strict=True):
        assert quat_angle_between(quat, held) < 2e-3
    # the wrist alone moved: holding the orientation puts it back where it was
    wrist_only = start.copy()
    wrist_only[[4, 5, 6, 11, 12, 13]] += [0.2, -0.3, 0.1, -0.1, 0.2, 0.3]
    np.testing.assert_allclose(hold(wrist_only), start, atol=3e-3)
    # free_roll: the roll about the approach axis (w2 at the home pose) is the target's
    rolling = robot.WristHold(free_roll=True)
    rolling.reset(start)
    rolled = start.copy()
    rolled[[5, 6]] += [0.3, 0.5]  # a pitch, which is undone, and a roll, which is kept
    out = rolling(rolled)
    np.testing.assert_allclose(out[6], start[6] + 0.5, atol=3e-3)
    np.testing.assert_allclose(out[5], start[5], atol=3e-3)
    for quat, held in zip(rolling.hand_orientations(out), rolling.orientations, strict=True):
        np.testing.assert_allclose(
            rotate_vector(quat, [0, 0, 1]), rotate_vector(held, [0, 0, 1]), atol=2e-3
        )
    with pytest.raises(ValueError, match="14 arm joint angles"):
        hold(start[:7])
