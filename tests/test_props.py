"""Tests of the procedural props: specs, object sets, geometry helpers and physics."""

from __future__ import annotations

import itertools
import json
import math

import mujoco
import numpy as np
import pytest

from baxter_imitate.world import collision, props

TIMESTEP = 0.002
RED = (0.8, 0.15, 0.15, 1.0)
WHITE = (0.92, 0.92, 0.92, 1.0)
JAW_MIN, JAW_MAX = 0.04, 0.11  # Baxter's parallel gripper opening [m]


# ------------------------------------------------------------------------------ helpers
def base_spec() -> mujoco.MjSpec:
    """A floor (a container, so beads land on it) and the robot scene's solver options."""
    spec = mujoco.MjSpec()
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[3, 3, 0.1],
        contype=collision.CONTAINER[0],
        conaffinity=collision.CONTAINER[1],
    )
    spec.worldbody.add_light(pos=[0, 0, 2], dir=[0, 0, -1])
    return spec


def step(model, data, seconds: float, before_step=None) -> None:
    for _ in range(round(seconds / model.opt.timestep)):
        if before_step is not None:
            before_step(data)
        mujoco.mj_step(model, data)


def assert_no_warnings(data) -> None:
    counts = {mujoco.mjtWarning(i).name: data.warning[i].number for i in range(len(data.warning))}
    assert not any(counts.values()), counts


def quat_axis_angle(axis, angle: float) -> np.ndarray:
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])


def cup(shape: str, radius: float = 0.04, height: float = 0.1) -> props.CupSpec:
    return props.CupSpec(shape=shape, radius=radius, height=height, rgba=RED)


BEADS = props.BeadSpec(count=20, radius=0.006, rgba=WHITE)
SETS = {name: props.load_object_set(name) for name in ("train", "novel")}


def bead_world_positions(model, data, n: int) -> np.ndarray:
    return np.array([data.body(f"bead_{i}").xpos for i in range(n)])


# ------------------------------------------------------------------------- object sets
def test_catalog_lists_train_and_novel():
    assert props.object_set_names() == ["novel", "train"]


def test_unknown_object_set_lists_valid_names():
    with pytest.raises(ValueError, match="novel, train"):
        props.load_object_set("test")


def test_train_and_novel_share_no_shape_and_no_colour():
    train, novel = SETS["train"], SETS["novel"]
    assert not train.shapes & novel.shapes
    assert not set(train.colors) & set(novel.colors)
    for (a, rgba_a), (b, rgba_b) in itertools.product(train.colors.items(), novel.colors.items()):
        distance = np.linalg.norm(np.subtract(rgba_a[:3], rgba_b[:3]))
        assert distance > 0.25, f"train {a} and novel {b} look alike ({distance:.2f})"


def test_palettes_agree_within_a_set():
    for s in SETS.values():
        for palette in (s.cup_colors, s.box_colors, s.place_object_colors, s.bead_colors):
            for name, rgba in palette.items():
                assert s.colors[name] == rgba


@pytest.mark.parametrize("set_name", sorted(SETS))
def test_samples_lie_in_their_set(set_name):
    s = SETS[set_name]
    rng = np.random.default_rng(0)
    for _ in range(50):
        c, b, o, beads = (
            s.sample_cup(rng),
            s.sample_box(rng),
            s.sample_place_object(rng),
            s.sample_beads(rng),
        )
        assert c.shape in s.cup_shapes and s.cup_colors[c.color_name] == c.rgba
        assert s.cup_radius[0] <= c.radius <= s.cup_radius[1]
        assert s.cup_height[0] <= c.height <= s.cup_height[1]
        assert s.box_colors[b.color_name] == b.rgba
        assert s.box_size_x[0] <= b.size_x <= s.box_size_x[1]
        assert o.shape in s.place_object_shapes and s.place_object_colors[o.color_name] == o.rgba
        assert s.place_object_size[0] <= o.size <= s.place_object_size[1]
        assert s.bead_colors[beads.color_name] == beads.rgba
        assert s.bead_count[0] <= beads.count <= s.bead_count[1]
        props.bead_positions(beads, c)  # the beads fit in the cup


@pytest.mark.parametrize("set_name", sorted(SETS))
def test_sampling_is_deterministic_for_a_seed(set_name):
    s = SETS[set_name]

    def draw(seed):
        rng = np.random.default_rng(seed)
        return [
            f(rng)
            for _ in range(10)
            for f in (s.sample_cup, s.sample_box, s.sample_place_object, s.sample_beads)
        ]

    assert draw(7) == draw(7)
    assert draw(7) != draw(8)


def test_every_catalog_shape_is_sampled():
    for s in SETS.values():
        rng = np.random.default_rng(1)
        assert {s.sample_cup(rng).shape for _ in range(100)} == set(s.cup_shapes)
        assert {s.sample_place_object(rng).shape for _ in range(100)} == set(s.place_object_shapes)


def test_all_shapes_are_in_some_set():
    buttons = {f"button_{shape}" for shape in props.BUTTON_CAP_SHAPES}
    crates = {f"crate_{shape}" for shape in props.CRATE_SHAPES}
    every = set(props.CUP_SHAPES) | set(props.PLACE_OBJECT_SHAPES) | buttons | crates
    assert every == SETS["train"].shapes | SETS["novel"].shapes


# ---------------------------------------------------------------------------- specs
def all_specs():
    rng = np.random.default_rng(3)
    specs = [cup(shape) for shape in props.CUP_SHAPES]
    specs += [props.PlaceObjectSpec(shape, 0.06, RED) for shape in props.PLACE_OBJECT_SHAPES]
    specs += [props.BoxSpec(0.2, 0.18, 0.07, RED, color_name="red"), BEADS]
    specs += [props.CrateSpec(shape, 0.12, 0.4, 0.09, RED) for shape in props.CRATE_SHAPES]
    for s in SETS.values():
        specs += [s.sample_cup(rng), s.sample_box(rng), s.sample_place_object(rng)]
        specs += [s.sample_crate(rng)]
        specs += [s.sample_beads(rng)]
    return specs


@pytest.mark.parametrize("spec", all_specs(), ids=lambda s: type(s).__name__)
def test_specs_round_trip_json_exactly(spec):
    text = json.dumps(spec.to_dict())
    again = type(spec).from_dict(json.loads(text))
    assert again == spec
    assert json.dumps(again.to_dict()) == text
    assert type(spec).from_json(spec.to_json()) == spec


@pytest.mark.parametrize(
    ("cls", "kwargs", "field"),
    [
        (props.CupSpec, dict(shape="straight", radius=0.06, height=0.1, rgba=RED), "radius"),
        (props.CupSpec, dict(shape="straight", radius=0.02, height=0.1, rgba=RED), "radius"),
        (props.CupSpec, dict(shape="teapot", radius=0.04, height=0.1, rgba=RED), "shape"),
        (props.CupSpec, dict(shape="mug", radius=0.04, height=0.2, rgba=RED), "height"),
        (props.CupSpec, dict(shape="mug", radius=0.04, height=0.1, rgba=(1, 0, 0)), "rgba"),
        (props.CupSpec, dict(shape="mug", radius=0.04, height=0.1, rgba=(2, 0, 0, 1)), "rgba"),
        (props.CupSpec, dict(shape="mug", radius=0.04, height=0.1, rgba=RED, mass=1.0), "mass"),
        (props.CupSpec, dict(shape="mug", radius=float("nan"), height=0.1, rgba=RED), "radius"),
        (props.BoxSpec, dict(size_x=0.1, size_y=0.2, height=0.07, rgba=RED), "size_x"),
        (props.BoxSpec, dict(size_x=0.2, size_y=0.3, height=0.07, rgba=RED), "size_y"),
        (props.BoxSpec, dict(size_x=0.2, size_y=0.2, height=0.2, rgba=RED), "height"),
        (props.PlaceObjectSpec, dict(shape="block", size=0.1, rgba=RED), "size"),
        (props.PlaceObjectSpec, dict(shape="duck", size=0.06, rgba=RED), "shape"),
        (props.PlaceObjectSpec, dict(shape="can", size=0.06, rgba=RED, mass=0.5), "mass"),
        (props.BeadSpec, dict(count=0, radius=0.006, rgba=WHITE), "count"),
        (props.BeadSpec, dict(count=2.5, radius=0.006, rgba=WHITE), "count"),
        (props.BeadSpec, dict(count=20, radius=0.02, rgba=WHITE), "radius"),
        (
            props.CrateSpec,
            dict(shape="carton", length=0.12, width=0.2, height=0.1, rgba=RED),
            "width",
        ),
        (
            props.CrateSpec,
            dict(shape="sack", length=0.12, width=0.4, height=0.1, rgba=RED),
            "shape",
        ),
        (
            props.CrateSpec,
            dict(shape="tote", length=0.3, width=0.4, height=0.1, rgba=RED),
            "length",
        ),
    ],  # fmt: skip
)
def test_invalid_specs_name_the_field(cls, kwargs, field):
    with pytest.raises(ValueError, match=rf"\.{field}="):
        cls(**kwargs)


def test_from_dict_rejects_unknown_keys():
    data = cup("straight").to_dict() | {"colour": "red"}
    with pytest.raises(ValueError, match="colour"):
        props.CupSpec.from_dict(data)


def test_unknown_shape_error_lists_valid_shapes():
    with pytest.raises(ValueError, match="square"):
        cup("teapot")


# ------------------------------------------------------------------- geometry helpers
@pytest.mark.parametrize("shape", props.CUP_SHAPES)
def test_point_inside_cup_on_hand_made_points(shape):
    c = cup(shape)
    pos = np.array([0.3, -0.2, 0.75])
    quat = quat_axis_angle([1, 2, 0.5], 0.7)  # any pose: the test points move with the cup
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, quat)
    rot = rot.reshape(3, 3)

    def inside(local):
        return props.point_inside_cup(pos + rot @ np.asarray(local), pos, quat, c)

    eps = 1e-4
    floor, rim, mid = props.cup_floor_height(c), props.cup_rim_height(c), 0.5 * c.height
    assert inside([0, 0, floor + eps]) and not inside([0, 0, floor - eps])
    assert inside([0, 0, rim - eps]) and not inside([0, 0, rim + eps])
    r_in = props.cup_inner_radius(c, mid)
    for direction in ([0, 1, 0], [0, -1, 0]):  # walls always face +-y
        d = np.array(direction, float)
        assert inside(d * (r_in - eps) + [0, 0, mid])
        assert not inside(d * (r_in + eps) + [0, 0, mid])
    assert not inside([0, 0.2, mid])  # well outside


def test_point_inside_box_on_hand_made_points():
    b = props.BoxSpec(0.2, 0.16, 0.07, RED, wall=0.01)
    pos = np.array([0.5, 0.1, 0.8])
    quat = quat_axis_angle([0, 0, 1], 0.4)
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, quat)
    rot = rot.reshape(3, 3)

    def inside(local):
        return props.point_inside_box(pos + rot @ np.asarray(local), pos, quat, b)

    eps = 1e-4
    hx, hy = props.box_inner_half_extents(b)
    assert (hx, hy) == pytest.approx((0.09, 0.07))
    assert inside([0, 0, 0.01 + eps]) and not inside([0, 0, 0.01 - eps])
    assert inside([hx - eps, 0, 0.03]) and not inside([hx + eps, 0, 0.03])
    assert inside([0, -hy + eps, 0.03]) and not inside([0, -hy - eps, 0.03])
    assert inside([0, 0, 0.07 - eps]) and not inside([0, 0, 0.07 + eps])


@pytest.mark.parametrize("shape", props.CUP_SHAPES)
def test_cup_inner_radius_matches_the_walls(shape):
    """A horizontal ray from the axis hits the inner wall at cup_inner_radius."""
    c = cup(shape)
    spec = mujoco.MjSpec()
    props.add_cup(spec.worldbody, c, "cup", (0, 0, 0), free=False)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geomid = np.zeros(1, dtype=np.int32)
    for z in (0.3 * c.height, 0.5 * c.height, 0.9 * c.height):
        for direction in ([0, 1, 0], [0, -1, 0]):
            hit = mujoco.mj_ray(
                model, data, np.array([0, 0, z]), np.array(direction, float), None, 1, -1, geomid
            )
            assert hit == pytest.approx(props.cup_inner_radius(c, z), abs=1e-6)


@pytest.mark.parametrize("shape", props.CUP_SHAPES)
def test_cup_sites_and_grasp(shape):
    c = cup(shape, radius=0.035)
    spec = mujoco.MjSpec()
    props.add_cup(spec.worldbody, c, "cup", (0.1, 0.2, 0.3))
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    base = np.array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(data.site("cup_mouth").xpos, base + [0, 0, c.height])
    np.testing.assert_allclose(data.site("cup_bottom").xpos, base + [0, 0, c.wall])
    np.testing.assert_allclose(data.site("cup_grasp").xpos, base + props.cup_grasp_offset(c))
    assert model.body("cup").mass[0] == pytest.approx(c.mass)
    # The jaws close on flat walls at +-y: a ray from outside hits at half the grasp width.
    geomid = np.zeros(1, dtype=np.int32)
    z = base[2] + props.cup_grasp_offset(c)[2]
    hit = mujoco.mj_ray(
        model, data, np.array([0.1, 0.5, z]), np.array([0, -1.0, 0]), None, 1, -1, geomid
    )
    assert 0.3 - hit == pytest.approx(props.cup_grasp_width(c) / 2, abs=1e-6)
    assert model.ngeom <= 21


def test_grasp_widths_fit_the_gripper():
    """Across the catalog's size ranges every prop fits Baxter's jaw (0.04-0.11 m)."""
    for s in SETS.values():
        for shape, r, h in itertools.product(s.cup_shapes, s.cup_radius, s.cup_height):
            width = props.cup_grasp_width(props.CupSpec(shape, r, h, RED))
            assert JAW_MIN + 0.01 <= width <= JAW_MAX - 0.01, (shape, r, h, width)
        for shape, size in itertools.product(s.place_object_shapes, s.place_object_size):
            obj = props.PlaceObjectSpec(shape, size, RED)
            assert 0.05 <= props.place_object_grasp_width(obj) <= 0.08
            assert props.place_object_grasp_offset(obj)[2] == pytest.approx(
                props.place_object_height(obj) / 2
            )


@pytest.mark.parametrize("shape", props.PLACE_OBJECT_SHAPES)
def test_place_object_grasp_width_matches_geoms(shape):
    """Rays along -y and +y at the grasp point span place_object_grasp_width."""
    obj = props.PlaceObjectSpec(shape, 0.06, RED, mass=0.12)
    spec = mujoco.MjSpec()
    props.add_place_object(spec.worldbody, obj, "obj", (0, 0, 0))
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.body("obj").mass[0] == pytest.approx(0.12)
    g = data.site("obj_grasp").xpos
    geomid = np.zeros(1, dtype=np.int32)
    far = 0.5
    d_pos = mujoco.mj_ray(model, data, g + [0, far, 0], np.array([0, -1.0, 0]), None, 1, -1, geomid)
    d_neg = mujoco.mj_ray(model, data, g - [0, far, 0], np.array([0, 1.0, 0]), None, 1, -1, geomid)
    assert 2 * far - d_pos - d_neg == pytest.approx(props.place_object_grasp_width(obj), abs=1e-6)


def footprint_cases():
    cases = [(f"cup-{s}", cup(s, radius=0.045)) for s in props.CUP_SHAPES]
    cases += [("box", props.BoxSpec(0.22, 0.18, 0.07, RED))]
    cases += [(f"obj-{s}", props.PlaceObjectSpec(s, 0.07, RED)) for s in props.PLACE_OBJECT_SHAPES]
    cases += [(f"crate-{s}", props.CrateSpec(s, 0.12, 0.42, 0.1, RED)) for s in props.CRATE_SHAPES]
    return cases


@pytest.mark.parametrize(
    "spec_", [c[1] for c in footprint_cases()], ids=[c[0] for c in footprint_cases()]
)
def test_footprint_radius_covers_the_geoms(spec_):
    """Rays from far outside towards the axis never hit beyond the footprint radius."""
    spec = mujoco.MjSpec()
    add = {
        props.CupSpec: props.add_cup,
        props.BoxSpec: props.add_box,
        props.PlaceObjectSpec: props.add_place_object,
        props.CrateSpec: lambda parent, crate, name, pos, free: props.add_crate(
            parent, crate, name, pos
        ),
    }[type(spec_)]
    add(spec.worldbody, spec_, "prop", (0, 0, 0), free=False)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    radius, far, reach = props.footprint_radius(spec_), 1.0, 0.0
    geomid = np.zeros(1, dtype=np.int32)
    for angle in np.radians(np.arange(360)):
        u = np.array([math.cos(angle), math.sin(angle), 0.0])
        for z in (0.002, 0.01, 0.03, 0.05, 0.07, 0.09, 0.0995, 0.115):
            for lateral in np.linspace(-radius, radius, 11):  # parallel rays cover corners
                start = far * u + lateral * np.array([-u[1], u[0], 0]) + [0, 0, z]
                hit = mujoco.mj_ray(model, data, start, -u, None, 1, -1, geomid)
                if hit >= 0:
                    reach = max(reach, np.linalg.norm((start - hit * u)[:2]))
    assert reach <= radius + 1e-6
    assert reach >= 0.97 * radius


def test_free_prop_needs_a_top_level_parent():
    spec = mujoco.MjSpec()
    holder = spec.worldbody.add_body(name="holder")
    with pytest.raises(ValueError, match="free=False"):
        props.add_cup(holder, cup("mug"), "cup", (0, 0, 0))
    props.add_cup(holder, cup("mug"), "cup", (0, 0, 0), free=False)
    frame = spec.worldbody.add_frame(pos=[1, 0, 0])
    props.add_place_object(frame, props.PlaceObjectSpec("can", 0.06, RED), "can", (0, 0, 0))
    spec.compile()


def test_too_many_beads_for_the_cup_raise():
    beads = props.BeadSpec(count=40, radius=0.008, rgba=WHITE)
    with pytest.raises(ValueError, match="count"):
        props.bead_positions(beads, cup("tapered", radius=0.03, height=0.08))


def test_bead_lattice_is_inside_and_jitter_is_seeded():
    c = cup("tapered", radius=0.035, height=0.09)
    pts = props.bead_positions(BEADS, c)
    assert len(pts) == BEADS.count
    origin, ident = np.zeros(3), np.array([1.0, 0, 0, 0])
    assert all(props.point_inside_cup(p, origin, ident, c) for p in pts)
    a = props.bead_positions(BEADS, c, np.random.default_rng(5))
    b = props.bead_positions(BEADS, c, np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert 0 < np.abs(a - pts).max() <= 0.05 * BEADS.radius


# ------------------------------------------------------------------------------ physics
def prop_cases():
    cases = [(f"cup-{s}", "cup", cup(s)) for s in props.CUP_SHAPES]
    cases += [("box", "box", props.BoxSpec(0.2, 0.2, 0.07, RED))]
    cases += [
        (f"obj-{s}", "obj", props.PlaceObjectSpec(s, 0.06, RED)) for s in props.PLACE_OBJECT_SHAPES
    ]
    cases += [
        (f"crate-{s}", "crate", props.CrateSpec(s, 0.12, 0.4, 0.1, RED)) for s in props.CRATE_SHAPES
    ]
    return cases


@pytest.mark.parametrize(
    ("kind", "spec_"), [c[1:] for c in prop_cases()], ids=[c[0] for c in prop_cases()]
)
def test_prop_compiles_and_steps_without_warnings(kind, spec_):
    spec = base_spec()
    quat = quat_axis_angle([0, 0, 1], 0.3)
    if kind == "cup":
        props.add_cup(spec.worldbody, spec_, "prop", (0, 0, 0.001), quat)
    elif kind == "box":
        props.add_box(spec.worldbody, spec_, "prop", (0, 0, 0.001), quat, free=True)
    elif kind == "crate":
        props.add_crate(spec.worldbody, spec_, "prop", (0, 0, 0.001), quat)
    else:
        props.add_place_object(spec.worldbody, spec_, "prop", (0, 0, 0.001), quat)
    model = spec.compile()
    data = mujoco.MjData(model)
    step(model, data, 1.0)
    assert_no_warnings(data)
    assert np.abs(data.qvel).max() < 1e-2, "the prop should rest on the floor"
    np.testing.assert_allclose(data.body("prop").xquat, quat, atol=2e-3)


def pouring_scene(c: props.CupSpec, height: float):
    """A cup welded to a mocap target, full of beads, `height` above the floor."""
    spec = base_spec()
    pos = (0.0, 0.0, height)
    props.add_cup(spec.worldbody, c, "cup", pos)
    spec.worldbody.add_body(name="target", pos=list(pos), mocap=True)
    spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1="target",
        name2="cup",
        data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1],  # anchor, relative pose: identity
        solref=[0.004, 1],
    )
    props.add_beads(spec.worldbody, BEADS, c, pos)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def fraction_inside(model, data, c) -> float:
    cup_body = data.body("cup")
    pts = bead_world_positions(model, data, BEADS.count)
    return np.mean([props.point_inside_cup(p, cup_body.xpos, cup_body.xquat, c) for p in pts])


@pytest.mark.parametrize("shape", props.CUP_SHAPES)
def test_beads_stay_in_an_upright_cup(shape):
    c = cup(shape, radius=0.035, height=0.09)  # the smallest cup in the catalog
    spec = base_spec()
    props.add_cup(spec.worldbody, c, "cup", (0, 0, 0))
    props.add_beads(spec.worldbody, BEADS, c, (0, 0, 0), rng=np.random.default_rng(0))
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert fraction_inside(model, data, c) == 1.0
    step(model, data, 5.0)
    assert_no_warnings(data)
    assert fraction_inside(model, data, c) == 1.0
    assert np.linalg.norm(data.body("cup").xpos) < 1e-3, "the beads should not move the cup"


@pytest.mark.parametrize("shape", props.CUP_SHAPES)
def test_beads_pour_out_of_a_cup_tilted_to_120_degrees(shape):
    c = cup(shape, radius=0.045, height=0.11)  # the largest cup in the catalog
    model, data = pouring_scene(c, height=0.3)
    origin = np.array([0.0, 0.0, 0.3])
    pivot = origin + props.cup_grasp_offset(c)  # rotate about the grasp point, like a wrist
    axis = np.array([1.0, 0, 0])  # horizontal, the gripper's approach axis

    def drive(d):
        angle = math.radians(120) * min(1.0, d.time / 1.0)
        quat = quat_axis_angle(axis, angle)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        d.mocap_quat[0] = quat
        d.mocap_pos[0] = pivot + rot.reshape(3, 3) @ (origin - pivot)

    assert fraction_inside(model, data, c) == 1.0
    step(model, data, 2.5, before_step=drive)
    assert_no_warnings(data)
    tilt = 2 * math.degrees(math.acos(min(1.0, abs(data.body("cup").xquat[0]))))
    assert tilt == pytest.approx(120, abs=2)
    assert fraction_inside(model, data, c) <= 0.1


@pytest.mark.parametrize("shape", props.PLACE_OBJECT_SHAPES)
def test_dropped_object_comes_to_rest_in_the_box(shape):
    box = props.BoxSpec(0.18, 0.18, 0.06, RED)  # the smallest box in the catalog
    obj = props.PlaceObjectSpec(shape, 0.07, RED, mass=0.15)
    spec = base_spec()
    box_quat = quat_axis_angle([0, 0, 1], 0.2)
    props.add_box(spec.worldbody, box, "box", (0.1, 0.1, 0), box_quat)
    start = (0.12, 0.08, box.height + 0.15)  # its underside 15 cm above the rim
    props.add_place_object(spec.worldbody, obj, "obj", start, quat_axis_angle([1, 1, 0], 0.35))
    model = spec.compile()
    data = mujoco.MjData(model)
    step(model, data, 2.0)
    assert_no_warnings(data)
    center = data.site("obj_center").xpos
    assert props.point_inside_box(center, data.body("box").xpos, data.body("box").xquat, box)
    if shape != "ball":  # a ball on a frictional floor keeps rolling (no rolling friction)
        assert np.abs(data.qvel).max() < 1e-2


def test_box_walls_stop_a_pushed_object():
    box = props.BoxSpec(0.18, 0.18, 0.06, RED)
    obj = props.PlaceObjectSpec("block", 0.05, RED)
    spec = base_spec()
    props.add_box(spec.worldbody, box, "box", (0, 0, 0))
    props.add_place_object(spec.worldbody, obj, "obj", (0, 0, box.wall + 0.001))
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qvel[:3] = [2.0, 0.5, 0]  # thrown at the +x wall at 2 m/s
    step(model, data, 1.0)
    assert_no_warnings(data)
    assert props.point_inside_box(data.site("obj_center").xpos, (0, 0, 0), (1, 0, 0, 0), box)


@pytest.mark.parametrize("shape", props.CRATE_SHAPES)
def test_crate_mass_size_and_centre(shape):
    crate = props.CrateSpec(shape, 0.12, 0.4, 0.1, RED, mass=0.7)
    spec = mujoco.MjSpec()
    props.add_crate(spec.worldbody, crate, "crate", (0, 0, 0))
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.body("crate").mass[0] == pytest.approx(0.7)
    np.testing.assert_allclose(data.site("crate_center").xpos, props.object_center_offset(crate))
    assert props.object_height(crate) == 0.1
    geomid = np.zeros(1, dtype=np.int32)
    centre = data.site("crate_center").xpos.copy()
    # the back face is where the pushing hands meet it, half the length behind the centre,
    # across the whole width
    for lateral in (-0.18, 0.0, 0.18):
        start = centre + np.array([-1.0, lateral, -0.03])
        hit = mujoco.mj_ray(model, data, start, np.array([1.0, 0, 0]), None, 1, -1, geomid)
        assert hit == pytest.approx(1.0 - crate.length / 2, abs=1e-9)
