"""The simulated human demonstrator: appearance, stature, pose and arm inverse kinematics.

The person is ``assets/human/human.xml``: a kinematic, purely visual MJCF (no contacts, no
actuators, every body gravity compensated). Whoever drives it writes its joint values into
``data.qpos`` with zero ``qvel`` (:func:`set_human_qpos`); physics steps then leave the
pose exactly where it was set.

Frames (in the human's own root frame, body ``human``): origin on the floor between the
feet, x the way the person faces, y to the person's left, z up. Hand sites
``human_left_hand``/``human_right_hand`` sit at the centre of the grip (where the axis
of a held cup of about 6.5 cm diameter passes, like the point between a parallel
gripper's fingers) with site x toward the thumb (the held cup's axis, "up" for an upright
cup held thumb-up), site z out of the palm toward the held object (the approach
direction) and y = z cross x (toward the fingertips on the right hand, toward the wrist on
the left hand).

Composing the person into a scene (MuJoCo 4.0.1)::

    import mujoco
    from baxter_imitate.world.human import apply_appearance, HumanAppearance
    from baxter_imitate.world.paths import asset_path

    scene = mujoco.MjSpec()  # or the scene being composed
    human = mujoco.MjSpec.from_file(str(asset_path("human", "human.xml")))
    # Stand at x = 1.4 facing -x (a half turn about z). attach_body brings the subtree,
    # the materials and the stature numeric, all prefixed, but not the file's light.
    frame = scene.worldbody.add_frame(pos=[1.4, 0.0, 0.0], quat=[0.0, 0.0, 0.0, 1.0])
    frame.attach_body(human.body("human"), prefix="human/")
    apply_appearance(scene, HumanAppearance(height=1.68), prefix="human/")
    model = scene.compile()

Posture. The arm IK (:func:`solve_arm_ik`, :func:`solve_arm_axis_ik`, :class:`HumanArm`)
makes the arm do the reaching: the trunk is five times stiffer than the arm in the
weighted solve and the null space pulls it back upright, so the person leans only for
what the arm cannot reach (about 0.1-0.5 rad over the benchmark's table, the tallest
people the most, instead of a 1-1.5 rad stoop). A grasp of an upright object is free in
its yaw: :meth:`HumanArm.solve_side_grasp` tries a few approach turns and keeps the most
natural (:func:`posture_cost`), and :func:`solve_arm_axis_ik` holds an axially symmetric
object (a cup) by its axis only, leaving the hand's roll about it to the natural posture.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from baxter_imitate.world import kinematics

# --------------------------------------------------------------------------------------
# Names in human.xml (before any attach prefix).
# --------------------------------------------------------------------------------------

ROOT_BODY = "human"
STATURE_NUMERIC = "human_stature"
REFERENCE_STATURE = 1.75  # metres: the stature human.xml is built at

MATERIALS = {
    "skin": "human_skin",
    "shirt": "human_shirt",
    "pants": "human_pants",
    "hair": "human_hair",
    "shoes": "human_shoes",
}

SIDES = ("left", "right")
HAND_SITES = {"left": "human_left_hand", "right": "human_right_hand"}
WAIST_JOINTS = ("human_waist_yaw", "human_waist")
NECK_JOINT = "human_neck"
ARM_JOINTS = {
    side: tuple(
        f"human_{s}_{j}"
        for j in (
            "shoulder_y",
            "shoulder_x",
            "shoulder_z",
            "elbow",
            "wrist_z",
            "wrist_x",
            "wrist_y",
        )
    )
    for side, s in (("left", "l"), ("right", "r"))
}
# Every joint of the human, in the order human.xml declares them (and qpos holds them).
HUMAN_JOINTS = (*WAIST_JOINTS, NECK_JOINT, *ARM_JOINTS["left"], *ARM_JOINTS["right"])
# Shoulder joint centres in the root frame with the trunk upright, at REFERENCE_STATURE.
SHOULDER_IN_ROOT = {"left": (0.0, 0.19, 1.4015), "right": (0.0, -0.19, 1.4015)}

# --------------------------------------------------------------------------------------
# Appearance.
# --------------------------------------------------------------------------------------


def _hex(code: str) -> tuple[float, float, float]:
    code = code.lstrip("#")
    return tuple(round(int(code[i : i + 2], 16) / 255.0, 4) for i in (0, 2, 4))


# Skin tones: the ten swatches of the Monk Skin Tone scale (Google, 2022; sRGB values as
# published), from lightest to darkest.
SKIN_TONES = {
    f"monk_{i + 1:02d}": _hex(c)
    for i, c in enumerate(
        (
            "f6ede4",
            "f3e7db",
            "f7ead0",
            "eadaba",
            "d7bd96",
            "a07e56",
            "825c43",
            "604134",
            "3a312a",
            "292420",
        )
    )
}

# Shirts: everyday colours. Saturated reds are left out on purpose: Baxter is red and
# black, and a red-shirted demonstrator would hand the image translation model a shortcut
# (arm pixels the same colour in both domains) the real third-person gap does not offer.
SHIRT_COLOURS = {
    "navy": (0.12, 0.16, 0.32),
    "royal_blue": (0.16, 0.33, 0.65),
    "sky_blue": (0.50, 0.70, 0.88),
    "teal": (0.10, 0.48, 0.48),
    "forest_green": (0.15, 0.38, 0.20),
    "olive": (0.45, 0.45, 0.22),
    "mustard": (0.85, 0.68, 0.20),
    "white": (0.92, 0.92, 0.90),
    "light_grey": (0.68, 0.68, 0.68),
    "charcoal": (0.22, 0.22, 0.24),
    "black": (0.07, 0.07, 0.08),
    "purple": (0.38, 0.22, 0.52),
    "lavender": (0.70, 0.62, 0.82),
    "beige": (0.82, 0.74, 0.60),
}

PANTS_COLOURS = {
    "denim": (0.22, 0.32, 0.50),
    "dark_denim": (0.13, 0.17, 0.28),
    "black": (0.08, 0.08, 0.09),
    "charcoal": (0.25, 0.25, 0.27),
    "khaki": (0.72, 0.64, 0.46),
    "brown": (0.36, 0.25, 0.17),
    "olive": (0.33, 0.35, 0.20),
    "grey": (0.50, 0.50, 0.52),
}

HAIR_COLOURS = {
    "black": (0.06, 0.05, 0.05),
    "dark_brown": (0.20, 0.13, 0.08),
    "brown": (0.38, 0.25, 0.15),
    "auburn": (0.50, 0.22, 0.12),
    "blonde": (0.80, 0.66, 0.40),
    "grey": (0.62, 0.62, 0.62),
    "white": (0.88, 0.87, 0.84),
}

SHOE_COLOURS = {
    "white": (0.92, 0.92, 0.90),
    "black": (0.07, 0.07, 0.07),
    "brown": (0.33, 0.20, 0.11),
    "grey": (0.45, 0.45, 0.47),
    "navy": (0.12, 0.14, 0.28),
    "tan": (0.70, 0.55, 0.36),
}

STATURE_RANGE = (1.40, 2.10)  # accepted by HumanAppearance (metres)
SAMPLED_STATURE_RANGE = (1.60, 1.90)  # drawn by sample_appearance for "train" (metres)
COLOUR_JITTER = 0.03  # +- per channel added to a sampled palette colour

# The "novel" person set: a demonstrator no "train" episode shows, to test generalisation
# to who demonstrates as the "novel" object set tests it to what is handled. Each novel
# colour differs from every train colour of the same garment (or skin, or hair) by at least
# 2 * COLOUR_JITTER + NOVEL_COLOUR_CLEARANCE in some channel (max-abs), so however both are
# jittered, a novel sample and a train sample stay NOVEL_COLOUR_CLEARANCE apart. Saturated
# reds are left out for the reason SHIRT_COLOURS gives: they would test the red arm, not
# the person.
NOVEL_COLOUR_CLEARANCE = 0.04

# Skin tones off the Monk scale: between its 5th and 6th swatches (its widest gap) and with
# rosier, more olive, ruddier, coppery and warmer deep undertones than its swatches.
NOVEL_SKIN_TONES = {
    "almond": (0.74, 0.62, 0.46),
    "rosy": (0.92, 0.74, 0.70),
    "olive": (0.76, 0.68, 0.44),
    "ruddy": (0.76, 0.52, 0.40),
    "copper": (0.64, 0.38, 0.22),
    "umber": (0.30, 0.20, 0.06),
}

NOVEL_SHIRT_COLOURS = {
    "orange": (0.95, 0.50, 0.10),
    "hot_pink": (0.88, 0.30, 0.62),
    "lime": (0.55, 0.82, 0.20),
    "turquoise": (0.20, 0.78, 0.82),
    "lemon": (0.98, 0.92, 0.35),
    "mint": (0.62, 0.90, 0.72),
    "mid_grey": (0.45, 0.45, 0.46),
    "chocolate": (0.45, 0.28, 0.15),
    "peach": (0.96, 0.70, 0.58),
    "kelly_green": (0.15, 0.65, 0.30),
}

NOVEL_PANTS_COLOURS = {
    "white": (0.92, 0.92, 0.90),
    "light_wash": (0.45, 0.60, 0.78),
    "cream": (0.88, 0.82, 0.68),
    "forest_green": (0.12, 0.32, 0.20),
    "camel": (0.62, 0.45, 0.25),
    "light_grey": (0.72, 0.72, 0.72),
    "royal_blue": (0.18, 0.28, 0.70),
}

# Natural shades the train palette lacks, and dyed colours.
NOVEL_HAIR_COLOURS = {
    "ginger": (0.78, 0.40, 0.16),
    "light_brown": (0.58, 0.44, 0.26),
    "platinum": (0.94, 0.88, 0.70),
    "dyed_blue": (0.15, 0.30, 0.70),
    "dyed_pink": (0.90, 0.45, 0.65),
    "dyed_green": (0.20, 0.60, 0.40),
    "dyed_purple": (0.45, 0.20, 0.60),
}

NOVEL_SHOE_COLOURS = {
    "olive": (0.40, 0.42, 0.22),
    "bright_blue": (0.15, 0.40, 0.80),
    "light_grey": (0.72, 0.72, 0.74),
    "pink": (0.92, 0.60, 0.70),
    "yellow": (0.92, 0.80, 0.25),
    "green": (0.20, 0.55, 0.30),
}

# Statures drawn for "novel": a shorter and a taller band, each 4 cm clear of the train
# range, short and very tall adults but not outliers. The scripted demos still succeed at
# both ends (8 seeds a task at 1.45, 1.50, 2.00 and 2.05 m; 12 sampled novel people a
# task); the tallest lean the most, up to about 0.75 rad at 2.00 m (0.55 at 1.90 m).
NOVEL_STATURE_BANDS = ((1.50, 1.56), (1.94, 2.00))

# The palette each appearance field draws from: the sampled palettes and the novel ones.
PALETTES = {
    "train": {
        "skin_rgb": SKIN_TONES,
        "shirt_rgb": SHIRT_COLOURS,
        "pants_rgb": PANTS_COLOURS,
        "hair_rgb": HAIR_COLOURS,
        "shoes_rgb": SHOE_COLOURS,
    },
    "novel": {
        "skin_rgb": NOVEL_SKIN_TONES,
        "shirt_rgb": NOVEL_SHIRT_COLOURS,
        "pants_rgb": NOVEL_PANTS_COLOURS,
        "hair_rgb": NOVEL_HAIR_COLOURS,
        "shoes_rgb": NOVEL_SHOE_COLOURS,
    },
}
# The stature bands drawn from, uniformly over their total length: the sampled range and
# the novel bands.
STATURE_BANDS = {"train": (SAMPLED_STATURE_RANGE,), "novel": NOVEL_STATURE_BANDS}

# Each person set as its (colours, statures): the key of its PALETTES and of its
# STATURE_BANDS. "novel" changes two things at once; its two factors, each alone with the
# other kept at "train", tell which one a policy that fails on "novel" cannot read through.
PERSON_SET_FACTORS = {
    "train": ("train", "train"),
    "novel": ("novel", "novel"),
    "novel_colours": ("novel", "train"),
    "novel_stature": ("train", "novel"),
}
PERSON_SETS = tuple(PERSON_SET_FACTORS)

_COLOUR_FIELDS = ("skin_rgb", "shirt_rgb", "pants_rgb", "hair_rgb", "shoes_rgb")


def check_person_set(person_set: str) -> str:
    """Return ``person_set`` if it is one of :data:`PERSON_SETS`.

    Raises:
        ValueError: naming the allowed values otherwise.

    """
    if not isinstance(person_set, str) or person_set not in PERSON_SETS:
        raise ValueError(f"person_set must be one of {PERSON_SETS}, got {person_set!r}")
    return person_set


def _rgb(field: str, value) -> tuple[float, float, float]:
    try:
        rgb = tuple(float(v) for v in value)
    except TypeError as exc:
        raise ValueError(f"{field} must be three numbers in [0, 1], got {value!r}") from exc
    if len(rgb) != 3 or not all(math.isfinite(v) and 0.0 <= v <= 1.0 for v in rgb):
        raise ValueError(f"{field} must be three numbers in [0, 1], got {value!r}")
    return rgb


@dataclasses.dataclass(frozen=True)
class HumanAppearance:
    """How the demonstrator looks: clothing and skin colours and stature.

    Attributes:
        skin_rgb: skin colour (head, neck, arms, hands), RGB in [0, 1].
        shirt_rgb: shirt colour (short sleeves: torso, shoulders, upper sleeves).
        pants_rgb: trousers colour (pelvis and legs).
        hair_rgb: hair colour.
        shoes_rgb: shoe colour.
        height: stature in metres, in :data:`STATURE_RANGE`; the whole body is scaled
            uniformly from the reference stature of 1.75 m.

    """

    skin_rgb: tuple[float, float, float] = SKIN_TONES["monk_05"]
    shirt_rgb: tuple[float, float, float] = SHIRT_COLOURS["royal_blue"]
    pants_rgb: tuple[float, float, float] = PANTS_COLOURS["dark_denim"]
    hair_rgb: tuple[float, float, float] = HAIR_COLOURS["dark_brown"]
    shoes_rgb: tuple[float, float, float] = SHOE_COLOURS["white"]
    height: float = REFERENCE_STATURE

    def __post_init__(self) -> None:
        for field in _COLOUR_FIELDS:
            object.__setattr__(self, field, _rgb(field, getattr(self, field)))
        height = float(self.height)
        lo, hi = STATURE_RANGE
        if not (math.isfinite(height) and lo <= height <= hi):
            raise ValueError(f"height must be in [{lo}, {hi}] m, got {self.height!r}")
        object.__setattr__(self, "height", height)

    def to_dict(self) -> dict:
        """Return a JSON-ready dict (colours as lists); :meth:`from_dict` inverts it."""
        d = {field: list(getattr(self, field)) for field in _COLOUR_FIELDS}
        d["height"] = self.height
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> HumanAppearance:
        """Build from :meth:`to_dict` output (or its JSON round trip).

        Raises:
            ValueError: on missing or unknown keys, or invalid values.

        """
        keys = set(_COLOUR_FIELDS) | {"height"}
        if set(d) != keys:
            raise ValueError(
                f"human appearance needs exactly the keys {sorted(keys)}, got {sorted(d)}"
            )
        return cls(**{k: d[k] for k in keys})


def sample_appearance(rng: np.random.Generator, person_set: str = "train") -> HumanAppearance:
    """Draw a demonstrator's appearance from a person set, every draw from ``rng``.

    Each colour is a uniform pick from its palette in :data:`PALETTES` plus a uniform
    jitter of +-:data:`COLOUR_JITTER` per channel (clipped to [0, 1]); the stature is
    uniform over its :data:`STATURE_BANDS` (for ``"train"``, :data:`SAMPLED_STATURE_RANGE`).
    Which palettes and bands a set draws from is its :data:`PERSON_SET_FACTORS` entry.
    Every set makes the same calls on ``rng`` in the same order (a pick, then a jitter, per
    colour; one stature draw), so what a caller draws afterwards does not depend on the set
    (barring numpy's bounded-integer rejection, which takes a second draw for fewer than 1
    in 10^8 picks).

    Args:
        rng: the caller's generator (same state, same appearance).
        person_set: one of :data:`PERSON_SETS`: ``"train"``, ``"novel"`` (colours and
            statures ``"train"`` never draws), or one of its two factors alone,
            ``"novel_colours"`` or ``"novel_stature"``.

    Raises:
        ValueError: for an unknown person set (before any draw).

    """
    colour_set, stature_set = PERSON_SET_FACTORS[check_person_set(person_set)]
    palettes = PALETTES[colour_set]

    def pick(palette: Mapping[str, tuple[float, float, float]]) -> tuple[float, ...]:
        names = sorted(palette)
        base = np.asarray(palette[names[int(rng.integers(len(names)))]])
        rgb = np.clip(base + rng.uniform(-COLOUR_JITTER, COLOUR_JITTER, 3), 0.0, 1.0)
        return tuple(float(v) for v in rgb)

    # Colours in the order the fields are declared (what "train" has always drawn).
    colours = {field: pick(palettes[field]) for field in _COLOUR_FIELDS}
    return HumanAppearance(**colours, height=_sample_stature(rng, STATURE_BANDS[stature_set]))


def _sample_stature(rng: np.random.Generator, bands: Sequence[tuple[float, float]]) -> float:
    """One uniform draw over the bands' total length, mapped into the band it falls in.

    For a single band ``(lo, hi)`` this is bit for bit ``rng.uniform(lo, hi)``: numpy
    computes ``lo + (hi - lo) * u`` and this ``lo + (0 + (hi - lo) * u)``.
    """
    widths = [hi - lo for lo, hi in bands]
    offset = float(rng.uniform(0.0, sum(widths)))
    for (lo, _), width in zip(bands[:-1], widths[:-1], strict=True):
        if offset < width:
            return lo + offset
        offset -= width
    return bands[-1][0] + offset


def _scale_subtree(root: mujoco.MjsBody, factor: float) -> None:
    """Scale every length under ``root`` (not root's own placement) by ``factor``."""
    for body in root.find_all(mujoco.mjtObj.mjOBJ_BODY):
        body.pos = np.asarray(body.pos) * factor
        if body.explicitinertial:
            body.ipos = np.asarray(body.ipos) * factor
            body.mass = body.mass * factor**3
            body.inertia = np.asarray(body.inertia) * factor**5
    for geom in root.find_all(mujoco.mjtObj.mjOBJ_GEOM):
        if geom.type in (mujoco.mjtGeom.mjGEOM_MESH, mujoco.mjtGeom.mjGEOM_HFIELD):
            raise ValueError(f"cannot scale mesh/hfield geom {geom.name!r}")
        geom.pos = np.asarray(geom.pos) * factor
        geom.size = np.asarray(geom.size) * factor
        if not np.isnan(geom.fromto[0]):
            geom.fromto = np.asarray(geom.fromto) * factor
    for site in root.find_all(mujoco.mjtObj.mjOBJ_SITE):
        site.pos = np.asarray(site.pos) * factor
        site.size = np.asarray(site.size) * factor
        if not np.isnan(site.fromto[0]):
            site.fromto = np.asarray(site.fromto) * factor
    for joint in root.find_all(mujoco.mjtObj.mjOBJ_JOINT):
        joint.pos = np.asarray(joint.pos) * factor
    for kind in (mujoco.mjtObj.mjOBJ_CAMERA, mujoco.mjtObj.mjOBJ_LIGHT, mujoco.mjtObj.mjOBJ_FRAME):
        for element in root.find_all(kind):
            element.pos = np.asarray(element.pos) * factor


def apply_appearance(spec: mujoco.MjSpec, appearance: HumanAppearance, prefix: str = "") -> None:
    """Recolour and resize the human in ``spec`` (in place; compile afterwards).

    Sets the rgb of the materials ``human_skin/shirt/pants/hair/shoes`` and scales the
    subtree of body ``human`` uniformly about that body's origin (the floor point between
    the feet) so that the stature becomes ``appearance.height``: body, joint, geom, site,
    camera and light positions, geom and site sizes and ``fromto`` ends are multiplied by
    ``height / current stature``; the root body's own placement is left alone. The current
    stature is read from (and written back to) the custom numeric ``human_stature``, so
    applying twice does not compound the scaling. Joint angles, ranges and orientations are
    unchanged, so a pose in joint space looks the same at any stature (with hands and
    shoulders proportionally higher or lower).

    Args:
        spec: a spec holding the human, e.g. ``MjSpec.from_file(asset_path("human",
            "human.xml"))`` or a scene it was attached to with ``prefix``.
        appearance: the appearance to apply.
        prefix: the attach prefix of the human's elements (``""`` for the file itself).

    Raises:
        ValueError: if the human's root body or one of its materials is missing.

    """
    root = spec.body(prefix + ROOT_BODY)
    if root is None:
        raise ValueError(f"no body {prefix + ROOT_BODY!r} in the spec (wrong prefix?)")
    for key, material in MATERIALS.items():
        mat = spec.material(prefix + material)
        if mat is None:
            raise ValueError(f"no material {prefix + material!r} in the spec")
        rgb = getattr(appearance, f"{key}_rgb")
        mat.rgba = [*rgb, 1.0]

    numeric = spec.numeric(prefix + STATURE_NUMERIC)
    current = float(numeric.data[0]) if numeric is not None else REFERENCE_STATURE
    factor = appearance.height / current
    if factor != 1.0:
        _scale_subtree(root, factor)
    if numeric is not None:
        numeric.data = [appearance.height]
    else:
        spec.add_numeric(name=prefix + STATURE_NUMERIC, data=[appearance.height])


# --------------------------------------------------------------------------------------
# Poses.
# --------------------------------------------------------------------------------------

# Arms relaxed at the sides: slightly abducted, elbows a little bent, palms to the thighs.
REST_POSE = {
    "human_l_shoulder_x": 0.10,
    "human_r_shoulder_x": 0.10,
    "human_l_shoulder_y": 0.05,
    "human_r_shoulder_y": 0.05,
    "human_l_elbow": 0.20,
    "human_r_elbow": 0.20,
}

# Ready to reach: standing tall, forearms forward over the table edge, hands thumb-up.
READY_POSE = {
    "human_neck": 0.35,
    "human_l_shoulder_y": 0.35,
    "human_r_shoulder_y": 0.35,
    "human_l_shoulder_x": 0.15,
    "human_r_shoulder_x": 0.15,
    "human_l_shoulder_z": 0.25,
    "human_r_shoulder_z": 0.25,
    "human_l_elbow": 1.35,
    "human_r_elbow": 1.35,
}

# The posture the arm IK prefers within its null space: a relaxed reach with the elbow
# below the hand and slightly out, wrists neutral, trunk upright.
NATURAL_ARM_POSE = {
    "shoulder_y": 0.6,
    "shoulder_x": 0.25,
    "shoulder_z": 0.2,
    "elbow": 1.2,
    "wrist_z": 0.0,
    "wrist_x": 0.0,
    "wrist_y": 0.0,
}


def pose_dict(pose: Mapping[str, float] | None = None) -> dict[str, float]:
    """Return a value for every joint in :data:`HUMAN_JOINTS` (0 unless ``pose`` says).

    Raises:
        ValueError: if ``pose`` names a joint the human does not have.

    """
    pose = {} if pose is None else dict(pose)
    unknown = set(pose) - set(HUMAN_JOINTS)
    if unknown:
        raise ValueError(f"unknown human joints {sorted(unknown)}")
    return {name: float(pose.get(name, 0.0)) for name in HUMAN_JOINTS}


def human_qpos_adr(model: mujoco.MjModel, prefix: str = "") -> np.ndarray:
    """Return the qpos addresses of :data:`HUMAN_JOINTS` (in that order) in ``model``."""
    return np.array([model.joint(prefix + name).qposadr[0] for name in HUMAN_JOINTS])


def human_dof_adr(model: mujoco.MjModel, prefix: str = "") -> np.ndarray:
    """Return the dof addresses of :data:`HUMAN_JOINTS` (in that order) in ``model``."""
    return np.array([model.joint(prefix + name).dofadr[0] for name in HUMAN_JOINTS])


def get_human_qpos(model: mujoco.MjModel, data: mujoco.MjData, prefix: str = "") -> np.ndarray:
    """Return the human's joint values in :data:`HUMAN_JOINTS` order (a copy)."""
    return data.qpos[human_qpos_adr(model, prefix)].copy()


def set_human_qpos(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    qpos: Mapping[str, float] | Sequence[float] | np.ndarray,
    prefix: str = "",
    *,
    forward: bool = False,
) -> None:
    """Write the human's pose into ``data`` and zero the human's joint velocities.

    Args:
        model: the model holding the human.
        data: written in place: ``qpos`` and ``qvel`` of the human's joints only.
        qpos: either a mapping from (unprefixed) joint names in :data:`HUMAN_JOINTS` to
            values (joints not named are left as they are), or a sequence with one value
            per joint of :data:`HUMAN_JOINTS`, in that order. Values are clipped to the
            joint ranges.
        prefix: the attach prefix of the human's elements.
        forward: also run ``mj_kinematics`` so ``data``'s frames reflect the pose.

    Raises:
        ValueError: on unknown joint names or a sequence of the wrong length.

    """
    if isinstance(qpos, Mapping):
        unknown = set(qpos) - set(HUMAN_JOINTS)
        if unknown:
            raise ValueError(f"unknown human joints {sorted(unknown)}")
        names = [n for n in HUMAN_JOINTS if n in qpos]
        values = np.array([float(qpos[n]) for n in names])
    else:
        values = np.asarray(qpos, dtype=float).reshape(-1)
        if values.shape != (len(HUMAN_JOINTS),):
            raise ValueError(f"expected {len(HUMAN_JOINTS)} values, got {values.shape}")
        names = list(HUMAN_JOINTS)
    for name, value in zip(names, values, strict=True):
        joint = model.joint(prefix + name)
        lo, hi = joint.range
        data.qpos[joint.qposadr[0]] = float(np.clip(value, lo, hi))
        data.qvel[joint.dofadr[0]] = 0.0
    if forward:
        mujoco.mj_kinematics(model, data)


# --------------------------------------------------------------------------------------
# Arm inverse kinematics.
# --------------------------------------------------------------------------------------

# The trunk is five times stiffer than the arm in the weighted solve, and the null space
# pulls it back upright firmly: the shoulder and elbow do the reaching and the person
# leans only for what the arm cannot reach (a stoop of 1-1.5 rad over the table otherwise).
_DEFAULT_WAIST_WEIGHT = 0.2
# Null-space pull per iteration toward NATURAL_ARM_POSE: the trunk firmly, shoulder and
# elbow gently, the wrist harder (a reach that ends with a neutral wrist looks natural).
_NULLSPACE_GAIN = {"waist": 0.3, "shoulder": 0.05, "elbow": 0.05, "wrist": 0.3}
_REFINE_ITERS = 50
_NEAR_POS, _NEAR_ROT = 0.005, 0.05  # axis IK: errors (m, rad) within which posture refines
TRACK_REFINE_ITERS = 2  # posture refinement of a warm-started HumanArm.solve_axis


def arm_joint_names(side: str, include_waist: bool = True, prefix: str = "") -> list[str]:
    """Return the (prefixed) joints the arm IK moves: waist (optional), then the arm."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    names = (list(WAIST_JOINTS) if include_waist else []) + list(ARM_JOINTS[side])
    return [prefix + n for n in names]


def solve_arm_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    side: str,
    target_pos,
    target_quat=None,
    prefix: str = "",
    *,
    q_init=None,
    include_waist: bool = True,
    waist_weight: float = _DEFAULT_WAIST_WEIGHT,
    nullspace_gain=None,
    scratch: mujoco.MjData | None = None,
    **ik_kwargs,
) -> kinematics.IKResult:
    """Solve the human arm for a world hand pose (the ``human_{side}_hand`` site).

    Moves the waist (yaw, pitch; unless ``include_waist`` is false) and the arm's seven
    joints with :func:`baxter_imitate.world.kinematics.solve_ik`, preferring in the null space
    a natural posture (:data:`NATURAL_ARM_POSE`, trunk upright). The solve starts from
    ``q_init``, or else from the joint values in ``data``: track a path by writing each
    solution back (:func:`set_human_qpos` or :meth:`IKResult.apply`) or passing the
    previous solution, so consecutive solutions stay on the same branch. ``data`` is not
    modified. When both hands must hold poses, solve the leading arm with the waist and
    the other with ``include_waist=False``.

    Args:
        model: the model holding the human (with any placement in the world).
        data: the current configuration (other joints, and the warm start).
        side: ``"left"`` or ``"right"`` (the person's own left or right).
        target_pos: world position (3,) of the hand site.
        target_quat: world orientation ``(w, x, y, z)`` of the hand site, or ``None``.
        prefix: the attach prefix of the human's elements.
        q_init: starting values of :func:`arm_joint_names` joints.
        include_waist: let the trunk lean and turn.
        waist_weight: relative mobility of the waist joints in the weighted solve.
        nullspace_gain: pull toward the natural posture per iteration (one number or
            one per joint; default gentle for the trunk and arm, firmer for the wrist).
        scratch: an ``MjData`` of ``model`` to compute in (overwritten).
        **ik_kwargs: passed on to :func:`~baxter_imitate.world.kinematics.solve_ik`
            (``tol_pos``, ``tol_rot``, ``max_iters``, ``damping``, ...).

    Returns:
        The :class:`~baxter_imitate.world.kinematics.IKResult`; ``result.as_dict(model)`` maps
        prefixed joint names to values.

    """
    names, natural, weights, nullspace_gain = _ik_setup(
        side, include_waist, prefix, waist_weight, nullspace_gain
    )
    ik_kwargs.setdefault("max_iters", 300)
    ik_kwargs.setdefault("refine_iters", _REFINE_ITERS)
    return kinematics.solve_ik(
        model,
        data,
        prefix + HAND_SITES[side],
        target_pos,
        target_quat,
        joints=names,
        q_init=q_init,
        nullspace_target=natural,
        nullspace_gain=nullspace_gain,
        joint_weights=weights,
        scratch=scratch,
        **ik_kwargs,
    )


def _ik_setup(side, include_waist, prefix, waist_weight, nullspace_gain):
    names = arm_joint_names(side, include_waist, prefix)
    natural = [0.0] * (2 if include_waist else 0) + list(NATURAL_ARM_POSE.values())
    weights = [waist_weight] * (2 if include_waist else 0) + [1.0] * 7
    if nullspace_gain is None:
        nullspace_gain = [
            _NULLSPACE_GAIN[next(k for k in _NULLSPACE_GAIN if k in name[len(prefix) :])]
            for name in names
        ]
    return names, np.array(natural), np.array(weights), nullspace_gain


def solve_arm_axis_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    side: str,
    target_pos,
    target_axis,
    prefix: str = "",
    *,
    q_init=None,
    include_waist: bool = True,
    waist_weight: float = _DEFAULT_WAIST_WEIGHT,
    nullspace_gain=None,
    scratch: mujoco.MjData | None = None,
    damping: float = 1e-2,
    max_iters: int = 300,
    tol_pos: float = 1e-3,
    tol_rot: float = 1e-2,
    rot_weight: float = 0.5,
    step_limit: float = 0.2,
    refine_iters: int = _REFINE_ITERS,
) -> kinematics.IKResult:
    """Solve the human arm for a hand position and the direction of the hand site's x axis.

    Like :func:`solve_arm_ik`, but only the thumb axis (site x, the held object's axis) is
    prescribed: the hand's roll about it is left free, so the null space's natural posture
    chooses it. Holding an axially symmetric object (a cup) that is all a grasp fixes. The
    damped least-squares iteration of :func:`baxter_imitate.world.kinematics.solve_ik` (weighted,
    with joint-limit active set, step limit and null-space refinement) on the position
    error and the swing taking the site's x axis to ``target_axis``, whose Jacobian has
    the rotation about the site's x axis projected out. The pull toward the natural
    posture acts only within 5 mm and 0.05 rad of the target (further out the damped null
    space would hold a hard reach short of it).

    Args:
        model: the model holding the human.
        data: the current configuration (joints not solved for; the warm start if
            ``q_init`` is ``None``); not modified.
        side: ``"left"`` or ``"right"``.
        target_pos: world position (3,) of the hand site.
        target_axis: world direction (3,) for the hand site's x axis.
        prefix: the attach prefix of the human's elements.
        q_init: starting values of the :func:`arm_joint_names` joints.
        include_waist: let the trunk lean and turn.
        waist_weight: relative mobility of the waist joints.
        nullspace_gain: pull toward the natural posture per iteration.
        scratch: an ``MjData`` of ``model`` to compute in (overwritten).
        damping: the damping (m of error) of the least-squares step.
        max_iters: iteration budget.
        tol_pos: position tolerance (m) for success.
        tol_rot: tolerance (rad) on the angle between the site's x axis and the target.
        rot_weight: metres of position error one radian of axis error counts as.
        step_limit: largest change of any joint in one iteration (rad).
        refine_iters: extra iterations after convergence spent on the natural posture.

    Returns:
        The :class:`~baxter_imitate.world.kinematics.IKResult` (``rot_error``: the axis angle).

    """
    names, q_null, w, gain = _ik_setup(side, include_waist, prefix, waist_weight, nullspace_gain)
    gain = np.broadcast_to(np.asarray(gain, dtype=float), q_null.shape)
    sid = model.site(prefix + HAND_SITES[side]).id
    ids = kinematics.joint_ids(model, names)
    qadr = model.jnt_qposadr[list(ids)]
    dadr = model.jnt_dofadr[list(ids)]
    lo, hi = kinematics.joint_limits(model, ids)
    n = len(ids)
    target_pos = np.asarray(target_pos, dtype=float).reshape(3)
    axis = np.asarray(target_axis, dtype=float).reshape(3)
    axis = axis / np.linalg.norm(axis)
    q = data.qpos[qadr].copy() if q_init is None else np.asarray(q_init, dtype=float).copy()
    q = np.clip(q, lo, hi)
    d = scratch if scratch is not None else mujoco.MjData(model)
    if d is data:
        raise ValueError("scratch must be a separate MjData, not data itself")
    d.qpos[:] = data.qpos
    d.mocap_pos[:] = data.mocap_pos
    d.mocap_quat[:] = data.mocap_quat
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    damp = damping**2 * np.eye(6)
    e = np.empty(6)
    J = np.empty((6, n))
    ax, ay, az = axis
    best = None  # (cost, q, pos_err, rot_err); cost -1 marks an iterate within tolerance
    refined = 0
    iters = 0
    for it in range(max_iters + 1):
        d.qpos[qadr] = q
        mujoco.mj_kinematics(model, d)
        pos_err = target_pos - d.site_xpos[sid]
        xmat = d.site_xmat[sid]
        x_now = xmat[[0, 3, 6]]
        bx, by, bz = x_now
        cross = np.array([by * az - bz * ay, bz * ax - bx * az, bx * ay - by * ax])
        sin, cos = math.sqrt(float(cross @ cross)), float(x_now @ axis)
        angle = math.atan2(sin, cos)
        perr = math.sqrt(float(pos_err @ pos_err))
        ok = perr <= tol_pos and angle <= tol_rot
        if ok:
            best = (-1.0, q.copy(), perr, angle)
            refined += 1
        elif best is None or (best[0] >= 0.0 and perr + rot_weight * angle < best[0]):
            best = (perr + rot_weight * angle, q.copy(), perr, angle)
        iters = it
        if (ok and refined > refine_iters) or it == max_iters:
            break
        if sin > 1e-12:
            rot_err = cross * (angle / sin)
        elif cos > 0.0:
            rot_err = np.zeros(3)
        else:  # opposite: swing about the site's y axis
            rot_err = np.array([xmat[1], xmat[4], xmat[7]]) * math.pi
        mujoco.mj_comPos(model, d)
        mujoco.mj_jacSite(model, d, jacp, jacr, sid)
        jr = jacr[:, dadr]
        J[:3] = jacp[:, dadr]
        J[3:] = rot_weight * (jr - np.outer(x_now, x_now @ jr))  # the roll about x is free
        e[:3] = pos_err
        e[3:] = rot_weight * rot_err
        active = np.ones(n, dtype=bool)
        # The posture is refined only near the target: the damped null space leaks, and a
        # pull toward the upright trunk would hold a hard reach short of its target.
        near = perr <= _NEAR_POS and angle <= _NEAR_ROT
        pull = gain * (q_null - q) if near else np.zeros(n)
        for _ in range(n):
            Ja = J * active
            JW = Ja * w
            sol = np.linalg.solve(JW @ J.T + damp, np.column_stack([e, Ja]))
            dq = JW.T @ sol[:, 0]
            pa = pull * active
            dq += pa - JW.T @ (sol[:, 1:] @ pa)
            blocked = active & (((q <= lo) & (dq < 0)) | ((q >= hi) & (dq > 0)))
            if not blocked.any():
                break
            active &= ~blocked
        else:
            dq = np.zeros(n)
        big = float(np.max(np.abs(dq)))
        if big > step_limit:
            dq *= step_limit / big
        q_new = np.clip(q + dq, lo, hi)
        if np.max(np.abs(q_new - q)) < 1e-10:
            break
        q = q_new
    _, q_best, perr, rerr = best
    return kinematics.IKResult(
        qpos=q_best,
        pos_error=perr,
        rot_error=rerr,
        success=bool(perr <= tol_pos and rerr <= tol_rot),
        iterations=iters,
        joint_ids=ids,
    )


def model_stature(model: mujoco.MjModel, prefix: str = "") -> float:
    """Return the human's stature (m) in a compiled model (its ``human_stature`` numeric)."""
    nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, prefix + STATURE_NUMERIC)
    if nid < 0:
        return REFERENCE_STATURE
    return float(model.numeric_data[model.numeric_adr[nid]])


def side_grasp_quat(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    side: str,
    target_pos,
    prefix: str = "",
    turn: float = 1.0,
) -> np.ndarray:
    """Return a natural world hand-site orientation for holding an upright cup at a point.

    Thumb up (site x = world +z, the cup's axis); the approach (site z, out of the palm)
    is horizontal: the direction from the (upright) shoulder to ``target_pos`` turned ``turn``
    radians toward the person's midline, so the palm faces the cup from its outer side
    as in a relaxed reach (``turn = pi/2`` would be a pure handshake orientation).

    Args:
        model: the model holding the human.
        data: with current kinematics (only the human's fixed root frame is read).
        side: ``"left"`` or ``"right"``.
        target_pos: world position of the grasp point.
        prefix: the attach prefix of the human's elements.
        turn: rotation (radians) of the approach toward the midline.

    """
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    # The shoulder as it is when standing upright (so the result does not depend on the
    # current lean): fixed in the root frame, which never moves.
    root = model.body(prefix + ROOT_BODY).id
    scale = model_stature(model, prefix) / REFERENCE_STATURE
    local = np.asarray(SHOULDER_IN_ROOT[side]) * scale
    shoulder = data.xpos[root] + data.xmat[root].reshape(3, 3) @ local
    approach = np.asarray(target_pos, dtype=float) - shoulder
    approach[2] = 0.0
    norm = np.linalg.norm(approach)
    if norm < 1e-9:
        raise ValueError("target is straight below or above the shoulder")
    # The person's left arm turns toward its right (clockwise seen from above) and v.v.
    angle = -turn if side == "left" else turn
    c, s = math.cos(angle), math.sin(angle)
    ax, ay = approach[:2] / norm
    z_axis = np.array([c * ax - s * ay, s * ax + c * ay, 0.0])
    x_axis = np.array([0.0, 0.0, 1.0])
    return kinematics.quat_from_mat(np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis]))


# Approach turns (see side_grasp_quat) tried by HumanArm.solve_side_grasp: from the palm
# facing the object along the reach (0) past the handshake (pi/2) to a palm turned back
# toward the body (2.4), which a close object near the midline needs.
GRASP_TURNS = (0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.4)
COMFORT_LEAN = 0.15  # rad: a forward lean of the trunk up to this costs nothing
_LIMIT_MARGIN = 0.2  # rad: an arm joint closer than this to a limit is penalised


def posture_cost(model: mujoco.MjModel, joint_names: Sequence[str], qpos) -> float:
    """Return how unnatural a pose of the arm IK's joints looks (0 for a relaxed reach).

    The sum of: the trunk's forward lean beyond :data:`COMFORT_LEAN` (2 per radian) and
    its lean back and twist (1 per radian); for each arm joint, how far it is inside
    ``0.2`` rad of a joint limit (3 per radian); and a small pull (0.1 per square radian)
    toward :data:`NATURAL_ARM_POSE`.

    Args:
        model: the model holding the human (for the joint limits).
        joint_names: the (prefixed) joints ``qpos`` gives values for, as
            :func:`arm_joint_names` lists them.
        qpos: their values.

    """
    cost = 0.0
    for name, q in zip(joint_names, np.asarray(qpos, dtype=float), strict=True):
        base = name.rsplit("human_", 1)[-1]
        if base == "waist":
            cost += 2.0 * max(q - COMFORT_LEAN, 0.0) + max(-q, 0.0)
            continue
        if base == "waist_yaw":
            cost += abs(q)
            continue
        lo, hi = model.joint(name).range
        cost += 3.0 * max(_LIMIT_MARGIN - min(q - lo, hi - q), 0.0)
        cost += 0.1 * (q - NATURAL_ARM_POSE[base[2:]]) ** 2
    return float(cost)


def neck_angle_to_look_at(
    model: mujoco.MjModel, data: mujoco.MjData, point, prefix: str = ""
) -> float:
    """Return the ``human_neck`` angle that pitches the face toward ``point`` (clipped).

    Uses the current trunk pose in ``data`` (kinematics must be current); only the pitch is
    solved, the head does not turn sideways.

    Args:
        model: the model holding the human.
        data: with current kinematics.
        point: world point to look at (e.g. the held cup or the target).
        prefix: the attach prefix of the human's elements.

    """
    joint = model.joint(prefix + NECK_JOINT)
    head = data.xpos[model.body(prefix + "human_head").id]
    xmat = data.xmat[model.body(prefix + "human_head").id].reshape(3, 3)
    q_now = data.qpos[joint.qposadr[0]]
    # Undo the current neck angle to get the neck's parent frame (rotation about local y).
    c, s = math.cos(-q_now), math.sin(-q_now)
    base = xmat @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    scale = model_stature(model, prefix) / REFERENCE_STATURE
    eye = head + base @ (np.array([0.09, 0.0, 0.17]) * scale)
    local = base.T @ (np.asarray(point, dtype=float) - eye)
    angle = math.atan2(-local[2], local[0])  # positive = nod down
    lo, hi = joint.range
    return float(np.clip(angle, lo, hi))


class HumanArm:
    """Tracks hand poses along a path with one arm, warm-starting from the last solution.

    Example::

        arm = HumanArm(model, "right", prefix="human/")
        for pos, quat in path:
            result = arm.solve(data, pos, quat)
            set_human_qpos(model, data, arm.pose(), prefix="human/")

    Args:
        model: the model holding the human.
        side: ``"left"`` or ``"right"``.
        prefix: the attach prefix of the human's elements.
        include_waist: let the trunk lean and turn for this arm.

    """

    def __init__(
        self,
        model: mujoco.MjModel,
        side: str,
        prefix: str = "",
        include_waist: bool = True,
    ) -> None:
        self.model = model
        self.side = side
        self.prefix = prefix
        self.include_waist = include_waist
        self.joint_names = arm_joint_names(side, include_waist, prefix)
        self._scratch = mujoco.MjData(model)
        self._last: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the previous solution (the next solve starts from ``data``)."""
        self._last = None

    def natural_qpos(self) -> np.ndarray:
        """Return :data:`NATURAL_ARM_POSE` (trunk upright) for this arm's joints."""
        waist = [0.0] * (2 if self.include_waist else 0)
        return np.array(waist + list(NATURAL_ARM_POSE.values()))

    def solve(self, data: mujoco.MjData, target_pos, target_quat=None, **kwargs):
        """Solve for a hand pose, starting from the previous solution (see solve_arm_ik).

        If that fails (a warm start can end against the joint limits where a fresh start
        does not), the solve is repeated from :meth:`natural_qpos` and the better of the
        two is kept; only then can consecutive solutions jump.

        Args:
            data: the current configuration (joints not solved for).
            target_pos: world position of the hand site.
            target_quat: world orientation of the hand site, or ``None``.
            **kwargs: passed on to :func:`solve_arm_ik`.

        """

        def run(q_init):
            return solve_arm_ik(
                self.model,
                data,
                self.side,
                target_pos,
                target_quat,
                self.prefix,
                q_init=q_init,
                include_waist=self.include_waist,
                scratch=self._scratch,
                **kwargs,
            )

        result = run(self._last)
        if not result.success:
            retry = run(self.natural_qpos())
            if retry.success or (
                retry.pos_error + retry.rot_error < result.pos_error + result.rot_error
            ):
                result = retry
        self._last = result.qpos.copy()
        return result

    def solve_axis(self, data: mujoco.MjData, target_pos, target_axis, **kwargs):
        """Solve for a hand position and thumb-axis direction (see solve_arm_axis_ik).

        Warm-starts from the previous solution and retries from :meth:`natural_qpos` on a
        failure, like :meth:`solve`. A warm-started solve refines the posture for only
        :data:`TRACK_REFINE_ITERS` iterations (a path tracked at a fine step keeps
        refining it from step to step), unless ``refine_iters`` is given.

        Args:
            data: the current configuration (joints not solved for).
            target_pos: world position of the hand site.
            target_axis: world direction of the hand site's x axis (the held object's axis).
            **kwargs: passed on to :func:`solve_arm_axis_ik`.

        """
        options = {k: v for k, v in kwargs.items() if k != "refine_iters"}

        def run(q_init, refine_iters=_REFINE_ITERS):
            return solve_arm_axis_ik(
                self.model,
                data,
                self.side,
                target_pos,
                target_axis,
                self.prefix,
                q_init=q_init,
                include_waist=self.include_waist,
                scratch=self._scratch,
                refine_iters=refine_iters,
                **options,
            )

        if self._last is None:
            result = run(None)
        else:
            result = run(self._last, kwargs.get("refine_iters", TRACK_REFINE_ITERS))
        if not result.success:
            retry = run(self.natural_qpos(), kwargs.get("refine_iters", _REFINE_ITERS))
            if retry.success or (
                retry.pos_error + retry.rot_error < result.pos_error + result.rot_error
            ):
                result = retry
        self._last = result.qpos.copy()
        return result

    def solve_side_grasp(
        self, data: mujoco.MjData, target_pos, turns: Sequence[float] = GRASP_TURNS, **kwargs
    ) -> tuple[kinematics.IKResult, np.ndarray]:
        """Hold an upright object at ``target_pos`` in the most natural thumb-up grasp.

        Tries each approach turn (:func:`side_grasp_quat`) from :meth:`natural_qpos` and
        keeps the successful solution of least :func:`posture_cost` (or, if none succeeds,
        the one closest to the target). The object's yaw does not matter to the grasp, so
        the hand's is free. The kept solution becomes the warm start of the next solve.

        Args:
            data: the current configuration (joints not solved for).
            target_pos: world position of the hand site (the grasp point).
            turns: the approach turns to try (radians).
            **kwargs: passed on to :func:`solve_arm_ik`.

        Returns:
            The IK result and the world hand-site orientation it reaches.

        """
        # The human's root frame, from data's joints (data's own kinematics may be stale).
        frame = self._scratch
        frame.qpos[:] = data.qpos
        mujoco.mj_kinematics(self.model, frame)
        quats = [
            side_grasp_quat(self.model, frame, self.side, target_pos, self.prefix, turn)
            for turn in turns
        ]
        best = None
        for quat in quats:
            result = solve_arm_ik(
                self.model,
                data,
                self.side,
                target_pos,
                quat,
                self.prefix,
                q_init=self.natural_qpos(),
                include_waist=self.include_waist,
                scratch=self._scratch,
                **kwargs,
            )
            if result.success:
                key = (0, posture_cost(self.model, self.joint_names, result.qpos))
            else:
                key = (1, result.pos_error + result.rot_error)
            if best is None or key < best[0]:
                best = (key, result, quat)
        _, result, quat = best
        self._last = result.qpos.copy()
        return result, quat

    def warm_start(self, qpos) -> None:
        """Start the next solve from ``qpos`` (values of :attr:`joint_names`)."""
        q = np.asarray(qpos, dtype=float)
        if q.shape != (len(self.joint_names),):
            raise ValueError(f"expected {len(self.joint_names)} values, got shape {q.shape}")
        self._last = q.copy()

    @property
    def last_qpos(self) -> np.ndarray | None:
        """The last solution (a copy), or ``None`` before the first solve."""
        return None if self._last is None else self._last.copy()

    def posture_cost(self, qpos=None) -> float:
        """Return :func:`posture_cost` of ``qpos`` (default: the last solution)."""
        q = self._last if qpos is None else qpos
        if q is None:
            raise ValueError("no solution yet")
        return posture_cost(self.model, self.joint_names, q)

    def pose(self) -> dict[str, float]:
        """Return the last solution as ``{unprefixed joint name: value}`` (empty if none)."""
        if self._last is None:
            return {}
        n = len(self.prefix)
        return {name[n:]: float(v) for name, v in zip(self.joint_names, self._last, strict=True)}
