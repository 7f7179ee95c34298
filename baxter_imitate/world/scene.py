"""Compose the MuJoCo model of one task configuration from the shipped asset files.

:func:`compose_scene` builds, with :class:`mujoco.MjSpec`, a world of floor, sky, lights and
table; attaches Baxter (``assets/baxter/baxter.xml``); adds the source object (a cup with
beads, or an object to place) and the target (a cup or a box) from their specs; and, when
the human acts, attaches the demonstrator (``assets/human/human.xml``) across the table
with the configuration's appearance, plus a mocap driver welded to the source object so
the kinematic hand carries it.

Cameras:

* ``head``: Baxter's first-person view (defined in ``baxter.xml``): table, both hands and
  the objects.
* ``third_person``: the view the human demonstration is recorded from: by default the
  robot's head looking across the table at the person (the robot watches the human).
"""

from __future__ import annotations

import dataclasses
import functools

import mujoco
import numpy as np

from baxter_imitate.tasks.config import TaskConfig
from baxter_imitate.tasks.registry import acting_arms, task_info
from baxter_imitate.world import collision, human, props, workspace
from baxter_imitate.world.dynamics import Dynamics, dynamics
from baxter_imitate.world.kinematics import look_at_quat, quat_from_yaw
from baxter_imitate.world.paths import asset_path
from baxter_imitate.world.robot import Baxter

CAMERAS = ("head", "third_person")
THIRD_PERSON_EYE = (0.19, 0.0, 1.68)  # Baxter's head camera, in the world frame
THIRD_PERSON_TARGET = (1.0, 0.0, 1.12)  # between the objects and the person's chest
THIRD_PERSON_FOVY = 75.0
SOURCE_START_LIFT = 0.10  # the held object starts lifted this far above the table top

SOURCE = "source"
TARGET = "target"
BEADS = "bead"
SOURCE_DRIVER = "source_driver"
SOURCE_WELD = "source_weld"
HUMAN_PREFIX = "human/"  # names of the attached person: "human/human_left_hand", ...


@dataclasses.dataclass
class Scene:
    """A compiled model and the ids the simulation, experts and predicates need.

    Attributes:
        model: the compiled model.
        config: the configuration it was built from.
        robot: the resolved Baxter joints, actuators and sites.
        source_body, target_body: body ids of the held object and of the target.
        bead_bodies: body ids of the beads (empty for ``place``).
        source_qpos_adr: address of the source object's free joint in ``qpos``.
        bead_qpos_adr: addresses of the beads' free joints in ``qpos``.
        driver_mocap: mocap index of the body that carries the source for the human
            (``None`` when the robot acts).
        source_weld: equality id of the weld from the source to its driver (or ``None``).
        dynamics: the environment version's simulation settings the model was built with.

    """

    model: mujoco.MjModel
    config: TaskConfig
    robot: Baxter
    source_body: int
    target_body: int
    bead_bodies: np.ndarray
    source_qpos_adr: int
    bead_qpos_adr: np.ndarray
    driver_mocap: int | None
    source_weld: int | None
    dynamics: Dynamics

    @property
    def human_sides(self) -> tuple[str, ...]:
        """The human's hands that do the task: the mirrors of the acting robot arms."""
        return tuple(
            human_hand_for_arm(arm) for arm in acting_arms(self.config.task, self.config.arm)
        )

    @property
    def human_side(self) -> str:
        """The human's hand on the objects' side (the human faces the robot).

        Of two, the first of :attr:`human_sides` (the one whose arm IK moves the trunk).
        """
        return self.human_sides[0]


def human_hand_for_arm(arm: str) -> str:
    """The human's hand that mirrors a robot arm: facing the robot, the human's left is -y."""
    return {"left": "right", "right": "left"}[arm]


def _add_world(spec: mujoco.MjSpec, dyn: Dynamics) -> None:
    dyn.apply(spec.option)
    vis = spec.visual
    vis.global_.offwidth = 1280
    vis.global_.offheight = 960
    vis.headlight.ambient = [0.35, 0.35, 0.35]
    vis.headlight.diffuse = [0.45, 0.45, 0.45]
    vis.headlight.specular = [0.0, 0.0, 0.0]
    vis.quality.numslices = 16
    vis.quality.numstacks = 8

    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.62, 0.72, 0.84],
        rgb2=[0.95, 0.95, 0.97],
        width=256,
        height=1536,
    )
    spec.add_texture(
        name="floor",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.30, 0.32, 0.35],
        rgb2=[0.38, 0.40, 0.43],
        width=256,
        height=256,
    )
    floor_mat = spec.add_material(name="floor", texrepeat=[6, 6], reflectance=0.1)
    floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    spec.add_material(name="table", rgba=list(workspace.TABLE_RGBA), specular=0.2)

    world = spec.worldbody
    world.add_light(
        name="key",
        pos=[0.6, -0.6, 3.0],
        dir=[0.1, 0.2, -1.0],
        castshadow=True,
        diffuse=[0.55, 0.55, 0.55],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
    )
    contype, conaffinity = collision.CONTAINER
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[4, 4, 1.0],  # size[2] is the render-grid spacing: a fine grid costs ms a frame
        material="floor",
        contype=contype,
        conaffinity=conaffinity,
        group=0,
    )
    cx, cy = workspace.TABLE_CENTER_XY
    hx, hy = workspace.TABLE_HALF_EXTENT_XY
    half_t = workspace.TABLE_THICKNESS / 2
    table = world.add_body(name="table", pos=[cx, cy, workspace.TABLE_TOP_Z - half_t])
    table.add_geom(
        name="table_top",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, half_t],
        material="table",
        contype=contype,
        conaffinity=conaffinity,
        group=0,
    )
    leg_half = (workspace.TABLE_TOP_Z - workspace.TABLE_THICKNESS) / 2
    for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        table.add_geom(
            name=f"table_leg{i}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.025, 0.025, leg_half],
            pos=[sx * (hx - 0.05), sy * (hy - 0.05), -half_t - leg_half],
            material="table",
            contype=0,
            conaffinity=0,
            group=collision.VISUAL_GROUP,
        )


@functools.lru_cache(maxsize=4)
def _asset_xml(*parts: str) -> str:
    return asset_path(*parts).read_text()


def _load_asset_spec(*parts: str) -> mujoco.MjSpec:
    spec = mujoco.MjSpec.from_string(_asset_xml(*parts))
    spec.modelfiledir = str(asset_path(*parts).parent)
    return spec


def _source_start_pos(config: TaskConfig) -> np.ndarray:
    x, y = config.source_xy
    lift = SOURCE_START_LIFT if task_info(config.task).start == "held" else 0.0
    return np.array([x, y, workspace.TABLE_TOP_Z + lift])


def _target_pos(config: TaskConfig) -> np.ndarray:
    x, y = config.target_xy
    return np.array([x, y, workspace.TABLE_TOP_Z])


def _add_props(world, config: TaskConfig, source_pos) -> None:
    """The source (and its beads) and the target, as the task's kinds say."""
    info = task_info(config.task)
    source_quat = quat_from_yaw(config.source_yaw)
    if info.source == "cup":
        props.add_cup(world, config.source, SOURCE, pos=source_pos, free=True)
    elif info.source == "button":
        props.add_button(world, config.source, SOURCE, pos=source_pos, quat=source_quat)
    elif info.source == "book":
        props.add_book(world, config.source, SOURCE, pos=source_pos, quat=source_quat)
    elif info.source == "crate":
        props.add_crate(world, config.source, SOURCE, pos=source_pos, quat=source_quat)
    else:
        props.add_place_object(world, config.source, SOURCE, pos=source_pos, quat=source_quat)
    target_quat = quat_from_yaw(config.target_yaw)
    if info.target == "cup":
        props.add_cup(
            world, config.target, TARGET, pos=_target_pos(config), quat=target_quat, free=False
        )
    elif info.target == "box":
        props.add_box(world, config.target, TARGET, pos=_target_pos(config), quat=target_quat)
    elif info.target == "place_object":
        props.add_place_object(world, config.target, TARGET, pos=_target_pos(config),
                               quat=target_quat)  # fmt: skip
    elif info.target == "marker":
        props.add_marker(world, config.target, TARGET, pos=_target_pos(config))
    if info.beads:
        props.add_beads(world, config.beads, config.source, source_pos, BEADS)


def build_spec(config: TaskConfig, version: int | Dynamics | None = None) -> mujoco.MjSpec:
    """The uncompiled :class:`mujoco.MjSpec` of a configuration (see :func:`compose_scene`)."""
    # The scene grows from Baxter's own file, so the robot keeps its names, defaults,
    # actuators and keyframe exactly as shipped; the world and the props are added to it.
    spec = _load_asset_spec("baxter", "baxter.xml")
    spec.modelname = f"baxter_imitate_{config.task}"
    _add_world(spec, dynamics(version))
    head = spec.body("head")
    head_pos = np.array(spec.body("base").pos) + np.array(head.pos)
    head.add_camera(
        name="third_person",
        pos=list(np.asarray(THIRD_PERSON_EYE) - head_pos),
        quat=list(look_at_quat(THIRD_PERSON_EYE, THIRD_PERSON_TARGET)),
        fovy=THIRD_PERSON_FOVY,
    )

    source_pos = _source_start_pos(config)
    world = spec.worldbody
    _add_props(world, config, source_pos)

    if config.actor == "human":
        human_spec = _load_asset_spec("human", "human.xml")
        human.apply_appearance(human_spec, config.human)
        hx, hy = workspace.HUMAN_STANCE_XY
        frame = world.add_frame(pos=[hx, hy, 0.0], quat=list(quat_from_yaw(np.pi)))
        # attach_body brings the person (bodies, materials) without the file's viewing light
        frame.attach_body(human_spec.body("human"), prefix=HUMAN_PREFIX)
        driver = world.add_body(name=SOURCE_DRIVER, mocap=True, pos=list(source_pos))
        driver.add_site(name=f"{SOURCE_DRIVER}_site", size=[0.005, 0, 0])
        weld = spec.add_equality(
            name=SOURCE_WELD,
            type=mujoco.mjtEq.mjEQ_WELD,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=SOURCE,
            name2=SOURCE_DRIVER,
            # anchor, relative pose (identity: the driver is where the source should be),
            # torque scale, and a 12th field MuJoCo 4 added; set all explicitly, as the
            # defaults MjSpec leaves here offset the bodies.
            data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1],
            solref=[0.004, 1.0],  # the default 0.02 lets a held cup lag its driver by ~18 deg
        )
        # a source on the table is free until the person's hand closes on it
        weld.active = task_info(config.task).start == "held"
    return spec


def compose_scene(config: TaskConfig, version: int | Dynamics | None = None) -> Scene:
    """Compile the scene of a task configuration.

    The source object starts on the table at ``config.source_xy`` (with its beads inside);
    :func:`baxter_imitate.tasks.grasping.initial_state` (robot acting) or the human expert then
    puts it in the acting hand.

    Args:
        config: the task configuration.
        version: the environment version whose simulation settings the model gets
            (:mod:`baxter_imitate.world.dynamics`; default the newest).

    """
    dyn = dynamics(version)
    model = build_spec(config, dyn).compile()
    return _resolve(model, config, dyn)


def _resolve(model: mujoco.MjModel, config: TaskConfig, dyn: Dynamics) -> Scene:
    def body(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

    source_body = body(SOURCE)
    beads = np.array(
        [i for i in range(model.nbody) if model.body(i).name.startswith(BEADS + "_")], dtype=int
    )
    driver_body = body(SOURCE_DRIVER)
    weld = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, SOURCE_WELD)
    return Scene(
        model=model,
        config=config,
        robot=Baxter(model),
        source_body=source_body,
        target_body=body(TARGET),
        bead_bodies=beads,
        source_qpos_adr=int(model.jnt_qposadr[model.body_jntadr[source_body]]),
        bead_qpos_adr=np.array([model.jnt_qposadr[model.body_jntadr[b]] for b in beads], dtype=int),
        driver_mocap=None if driver_body < 0 else int(model.body_mocapid[driver_body]),
        source_weld=None if weld < 0 else weld,
        dynamics=dyn,
    )
