"""Procedural props for every task, built with :class:`mujoco.MjSpec`.

The props, each described by a frozen, validated, JSON round-trippable spec:

* :class:`CupSpec`: a hollow cup (one floor plus flat wall boxes) that holds beads;
  shapes ``straight``, ``tapered``, ``mug`` (straight with a handle), ``square``, ``hex``.
* :class:`BeadSpec`: the pouring "liquid", free spheres placed on a lattice inside a cup.
* :class:`BoxSpec`: an open-top box (floor plus four walls) that objects are placed into.
* :class:`PlaceObjectSpec`: a small object a parallel gripper (jaw 0.04-0.11 m) can hold;
  shapes ``block``, ``can``, ``ball``, ``toy_star``, ``toy_l``, and the broad, flat
  ``slab`` and ``disc`` that the novel set stacks onto.
* The table-top tasks' others: :class:`MarkerSpec` (a flat, visual-only disc marking where
  an object is pushed or pulled), :class:`ButtonSpec` (a cap on a spring-loaded slide in
  a fixed base), :class:`BookSpec` (its front cover hinged at the spine) and
  :class:`CrateSpec` (a box too wide for one hand: a closed ``carton`` or an open ``tote``).

Frames. Every prop's body frame has its origin at the centre of the prop's underside and
+z along its axis, pointing up out of the opening when the prop stands upright, so a prop
placed with ``pos=(x, y, table_top)`` and the identity quaternion rests on the table.

Cup geometry. A cup is a regular polygon in cross-section (16 sides for the round shapes,
4 for ``square``, 6 for ``hex``); ``radius`` is the OUTER apothem at the rim (centre to the
middle of a wall's outer face), so the square cup's half-width is ``radius``. One wall
always faces +y and one -y (and, for 4 and 16 sides, +x and -x). Tapered cups have an outer
radius of ``TAPER_RATIO * radius`` at the bottom. Walls are ``wall`` thick and the floor
is ``wall`` thick, so the inner floor is at ``z = wall`` and the rim at ``z = height``.

Collision classes (:mod:`baxter_imitate.world.collision`). Props use single geoms, both
visual and collision, in ``VISUAL_GROUP``, which keeps the renderer's and the collider's
cost low: cups and boxes are ``CONTAINER`` (they catch beads), objects ``SOLID``, beads
``BEAD`` (never each other). Sites are in group 5 and transparent (never in images).

Grasp convention. The gripper's jaws close along the prop's y axis; it approaches along +x
of the prop frame (coming from -x), the cup axis perpendicular to the approach direction.
A cup is held around its outer wall at ``GRASP_HEIGHT_FRACTION`` (55 %) of its height,
on two flat wall faces, so :func:`cup_grasp_width` is the outer width across flats there.
The mug's handle points along +x, away from the gripper, clear of the jaws. A place object
is held at the centre of its graspable part (:func:`place_object_grasp_offset`) across its
y extent (:func:`place_object_grasp_width`, equal to ``size``), from the side or from above.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import mujoco
import numpy as np

from baxter_imitate.world import collision
from baxter_imitate.world.paths import asset_path

CUP_SHAPES = ("straight", "tapered", "mug", "square", "hex")
PLACE_OBJECT_SHAPES = ("block", "can", "ball", "toy_star", "toy_l", "slab", "disc")
CRATE_SHAPES = ("carton", "tote")

# Cup construction.
TAPER_RATIO = 0.75  # bottom outer radius / rim outer radius of a tapered cup
GRASP_HEIGHT_FRACTION = 0.55  # a cup is held at this fraction of its height
ROUND_SIDES = 16  # wall boxes of the round cups (straight, tapered, mug)
_CUP_SIDES = {
    "straight": ROUND_SIDES,
    "tapered": ROUND_SIDES,
    "mug": ROUND_SIDES,
    "square": 4,
    "hex": 6,
}
MUG_HANDLE_RADIUS = 0.006  # capsule radius of the mug handle [m]
MUG_HANDLE_REACH = 0.025  # how far the handle stands off the wall [m]

# Contact parameters. Friction 1.0 on what a gripper holds (the fingers' condim 6 decides
# the contact dimension there).
PROP_FRICTION = (1.0, 0.005, 0.0001)
# Beads are frictionless (condim 1), a liquid-like "slide and pour": with elliptic cones and
# impratio 10 a frictional bead contact is 3 rows that the solver iterates on, and 20
# beads with condim 3 (friction 0.4) cost about 2x more per second of pouring (44 vs 20 ms
# of CPU per simulated second; resting in a cup: 23 vs 18 ms). Set BEAD_CONDIM = 3 to use the
# friction below. Frictionless and rolling spheres both keep moving on a flat table; only
# condim 6 (rolling friction) stops them, at 3x the cost. Timings: assets/objects/README.md.
BEAD_FRICTION = (0.4, 0.005, 0.0001)
BEAD_CONDIM = 1
# Beads have priority 1, so their condim, friction and solref win in bead-container
# contacts (otherwise MuJoCo takes the larger condim and mixes solref). solref (0.004, 1)
# is 2 timesteps at env v0's 2 ms, the stiffest MuJoCo allows there: beads sink less into
# walls than with the default 0.02 s, at no measurable cost. At v1's 5 ms step MuJoCo
# raises it to 0.01 s (twice the step): beads sink up to 6 mm, and still pour (measured).
BEAD_SOLREF = (0.004, 1.0)
BEAD_PRIORITY = 1
BEAD_DENSITY = 1200.0  # plastic beads [kg/m^3]: 1.1 g for a 6 mm radius
BEAD_GAP = 0.15  # lattice spacing is (2 + BEAD_GAP) * radius

_SITE_GROUP = 5
_SITE_RGBA = (0.0, 0.0, 0.0, 0.0)
_SITE_SIZE = (0.003, 0.0, 0.0)


# --------------------------------------------------------------------------- validation
def _fail(cls: str, name: str, value: Any, why: str) -> None:
    raise ValueError(f"{cls}.{name}={value!r}: {why}")


def _check_number(cls: str, name: str, value: Any, lo: float, hi: float, unit: str = "") -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        _fail(cls, name, value, "must be a finite number")
    if not lo <= value <= hi:
        _fail(cls, name, value, f"must be within [{lo}, {hi}]{unit}")
    return float(value)


def _check_int(cls: str, name: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        _fail(cls, name, value, "must be an integer")
    if not lo <= value <= hi:
        _fail(cls, name, value, f"must be within [{lo}, {hi}]")
    return int(value)


def _check_choice(cls: str, name: str, value: Any, choices: Sequence[str]) -> str:
    if value not in choices:
        _fail(cls, name, value, f"unknown; valid values are {', '.join(choices)}")
    return value


def _check_rgba(cls: str, value: Any) -> tuple[float, float, float, float]:
    try:
        items = tuple(value)
    except TypeError:
        items = ()
    if len(items) != 4:
        _fail(cls, "rgba", value, "must be 4 numbers (r, g, b, a) in [0, 1]")
    return tuple(_check_number(cls, "rgba", v, 0.0, 1.0) for v in items)  # type: ignore[return-value]


def _check_str(cls: str, name: str, value: Any) -> str:
    if not isinstance(value, str):
        _fail(cls, name, value, "must be a string")
    return value


class _Spec:
    """JSON round trip shared by the prop specs (frozen dataclasses)."""

    _tuple_fields: ClassVar[tuple[str, ...]] = ("rgba",)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-serialisable dict; ``from_dict(to_dict())`` equals the spec."""
        out = dataclasses.asdict(self)  # type: ignore[call-overload]
        for key in self._tuple_fields:
            out[key] = list(out[key])
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]):
        """Build a spec from :meth:`to_dict` output.

        Raises:
            ValueError: on unknown or missing keys, or on invalid values.

        """
        names = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise ValueError(f"{cls.__name__}: unknown keys {unknown}; valid keys are {names}")
        try:
            return cls(**data)
        except TypeError as err:
            raise ValueError(f"{cls.__name__}: {err}") from None

    def to_json(self) -> str:
        """Return the spec as a JSON string."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_json(cls, text: str):
        """Build a spec from :meth:`to_json` output."""
        return cls.from_dict(json.loads(text))


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


# --------------------------------------------------------------------------------- specs
@dataclass(frozen=True)
class CupSpec(_Spec):
    """A hollow cup.

    Args:
        shape: one of :data:`CUP_SHAPES`.
        radius: outer apothem at the rim, 0.03-0.05 m (half-width for ``square``).
        height: outer height, floor underside to rim, 0.08-0.12 m.
        rgba: colour, 4 numbers in [0, 1].
        wall: wall and floor thickness, 0.003-0.008 m.
        mass: total mass (floor, walls and handle), 0.05-0.3 kg.
        color_name: the palette name of ``rgba``, for metadata only.

    """

    shape: str
    radius: float
    height: float
    rgba: tuple[float, float, float, float]
    wall: float = 0.005
    mass: float = 0.15
    color_name: str = ""

    def __post_init__(self) -> None:
        c = "CupSpec"
        _check_choice(c, "shape", self.shape, CUP_SHAPES)
        _set(self, "radius", _check_number(c, "radius", self.radius, 0.03, 0.05, " m"))
        _set(self, "height", _check_number(c, "height", self.height, 0.08, 0.12, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _set(self, "wall", _check_number(c, "wall", self.wall, 0.003, 0.008, " m"))
        _set(self, "mass", _check_number(c, "mass", self.mass, 0.05, 0.3, " kg"))
        _check_str(c, "color_name", self.color_name)


@dataclass(frozen=True)
class BeadSpec(_Spec):
    """Beads to pour.

    Args:
        count: number of beads, 1-40 (the catalog samples 10-30).
        radius: bead radius, 0.004-0.008 m.
        rgba: colour, 4 numbers in [0, 1].
        color_name: the palette name of ``rgba``, for metadata only.

    """

    count: int
    radius: float
    rgba: tuple[float, float, float, float]
    color_name: str = ""

    def __post_init__(self) -> None:
        c = "BeadSpec"
        _set(self, "count", _check_int(c, "count", self.count, 1, 40))
        _set(self, "radius", _check_number(c, "radius", self.radius, 0.004, 0.008, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _check_str(c, "color_name", self.color_name)


@dataclass(frozen=True)
class BoxSpec(_Spec):
    """An open-top box: a floor and four walls.

    Args:
        size_x: outer length along x, 0.15-0.25 m.
        size_y: outer length along y, 0.15-0.25 m.
        height: outer height, 0.05-0.12 m.
        rgba: colour, 4 numbers in [0, 1].
        wall: wall and floor thickness, 0.004-0.02 m.
        mass: total mass if the box is free, 0.1-2 kg.
        color_name: the palette name of ``rgba``, for metadata only.

    """

    size_x: float
    size_y: float
    height: float
    rgba: tuple[float, float, float, float]
    wall: float = 0.008
    mass: float = 0.5
    color_name: str = ""

    def __post_init__(self) -> None:
        c = "BoxSpec"
        _set(self, "size_x", _check_number(c, "size_x", self.size_x, 0.15, 0.25, " m"))
        _set(self, "size_y", _check_number(c, "size_y", self.size_y, 0.15, 0.25, " m"))
        _set(self, "height", _check_number(c, "height", self.height, 0.05, 0.12, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _set(self, "wall", _check_number(c, "wall", self.wall, 0.004, 0.02, " m"))
        _set(self, "mass", _check_number(c, "mass", self.mass, 0.1, 2.0, " kg"))
        _check_str(c, "color_name", self.color_name)


@dataclass(frozen=True)
class PlaceObjectSpec(_Spec):
    """A small object to place into the box.

    Args:
        shape: one of :data:`PLACE_OBJECT_SHAPES`.
        size: graspable width (the jaws' separation when holding it), 0.05-0.08 m; the
            other dimensions follow from it (see :func:`place_object_height`).
        rgba: colour, 4 numbers in [0, 1].
        mass: 0.05-0.2 kg.
        color_name: the palette name of ``rgba``, for metadata only.

    """

    shape: str
    size: float
    rgba: tuple[float, float, float, float]
    mass: float = 0.1
    color_name: str = ""

    def __post_init__(self) -> None:
        c = "PlaceObjectSpec"
        _check_choice(c, "shape", self.shape, PLACE_OBJECT_SHAPES)
        _set(self, "size", _check_number(c, "size", self.size, 0.05, 0.08, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _set(self, "mass", _check_number(c, "mass", self.mass, 0.05, 0.2, " kg"))
        _check_str(c, "color_name", self.color_name)


@dataclass(frozen=True)
class MarkerSpec(_Spec):
    """A goal mark on the table: a thin disc that nothing collides with.

    Args:
        radius: disc radius, 0.03-0.08 m (the catalogs use the 5 cm success radius).
        rgba: colour, 4 numbers in [0, 1].
        color_name: the palette name of ``rgba``, for metadata only.

    """

    radius: float
    rgba: tuple[float, float, float, float]
    color_name: str = ""

    def __post_init__(self) -> None:
        c = "MarkerSpec"
        _set(self, "radius", _check_number(c, "radius", self.radius, 0.03, 0.08, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _check_str(c, "color_name", self.color_name)


MARKER_THICKNESS = 0.002  # m: drawn just above the table top

BUTTON_CAP_SHAPES = ("round", "square")
BUTTON_TRAVEL = 0.012  # m: how far the cap goes down before it stops
BUTTON_CAP_HEIGHT = 0.018  # m: the cap stands this far above its base at rest
BUTTON_STIFFNESS = 150.0  # N/m: the spring that returns the cap (1.8 N at the stop)
BUTTON_DAMPING = 2.0  # N s/m
BUTTON_CAP_MASS = 0.02  # kg


@dataclass(frozen=True)
class ButtonSpec(_Spec):
    """A push button: a square base fixed on the table, a cap that slides down into it.

    Args:
        cap_shape: one of :data:`BUTTON_CAP_SHAPES`.
        cap_size: the cap's radius (round) or half-width (square), 0.015-0.03 m.
        base_size: the base's side, 0.07-0.12 m.
        base_height: the base's height, 0.015-0.04 m.
        rgba: the cap's colour.
        base_rgba: the base's colour.
        color_name, base_color_name: the palette names, for metadata only.

    """

    cap_shape: str
    cap_size: float
    base_size: float
    base_height: float
    rgba: tuple[float, float, float, float]
    base_rgba: tuple[float, float, float, float]
    color_name: str = ""
    base_color_name: str = ""

    _tuple_fields: ClassVar[tuple[str, ...]] = ("rgba", "base_rgba")

    def __post_init__(self) -> None:
        c = "ButtonSpec"
        _check_choice(c, "cap_shape", self.cap_shape, BUTTON_CAP_SHAPES)
        _set(self, "cap_size", _check_number(c, "cap_size", self.cap_size, 0.015, 0.03, " m"))
        _set(self, "base_size", _check_number(c, "base_size", self.base_size, 0.07, 0.12, " m"))
        _set(self, "base_height",
             _check_number(c, "base_height", self.base_height, 0.015, 0.04, " m"))  # fmt: skip
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _set(self, "base_rgba", _check_rgba(c, self.base_rgba))
        _check_str(c, "color_name", self.color_name)
        _check_str(c, "base_color_name", self.base_color_name)


BOOK_OPEN_ANGLE = np.deg2rad(110.0)  # the cover starts this far open, against its stop
BOOK_COVER_THICKNESS = 0.006  # m
BOOK_HINGE_DAMPING = 0.02  # N m s/rad: a falling cover closes without bouncing open


@dataclass(frozen=True)
class BookSpec(_Spec):
    """A book lying flat, its spine along its own y axis at its -x edge (toward the robot).

    The front cover turns about the spine on the hinge ``<name>_hinge`` (0 closed, up to
    :data:`BOOK_OPEN_ANGLE` open, leaning back toward the spine's side, where it starts).

    Args:
        length: along x, spine to the cover's free edge, 0.12-0.18 m.
        width: along y (the spine's length), 0.15-0.24 m.
        thickness: the closed book's pages and back cover, 0.015-0.04 m.
        rgba: the covers' colour.
        pages_rgba: the pages' colour.
        color_name, pages_color_name: the palette names, for metadata only.

    """

    length: float
    width: float
    thickness: float
    rgba: tuple[float, float, float, float]
    pages_rgba: tuple[float, float, float, float]
    color_name: str = ""
    pages_color_name: str = ""

    _tuple_fields: ClassVar[tuple[str, ...]] = ("rgba", "pages_rgba")

    def __post_init__(self) -> None:
        c = "BookSpec"
        _set(self, "length", _check_number(c, "length", self.length, 0.12, 0.18, " m"))
        _set(self, "width", _check_number(c, "width", self.width, 0.15, 0.24, " m"))
        _set(self, "thickness", _check_number(c, "thickness", self.thickness, 0.015, 0.04, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _set(self, "pages_rgba", _check_rgba(c, self.pages_rgba))
        _check_str(c, "color_name", self.color_name)
        _check_str(c, "pages_color_name", self.pages_color_name)


CRATE_WALL = 0.01  # m: a tote's walls and floor


@dataclass(frozen=True)
class CrateSpec(_Spec):
    """A wide box on the table, moved with both hands (MIME's two-handed tasks).

    Its frame's origin is the centre of its underside; it is ``length`` deep along x (toward
    and away from the robot) and ``width`` wide along y, wider than one hand can push
    straight.

    Args:
        shape: one of :data:`CRATE_SHAPES`: ``carton`` (a closed box) or ``tote`` (open-top:
            a floor and four walls :data:`CRATE_WALL` thick).
        length: along x, 0.08-0.16 m.
        width: along y, 0.30-0.50 m.
        height: 0.06-0.14 m.
        rgba: colour, 4 numbers in [0, 1].
        mass: 0.2-1.5 kg.
        color_name: the palette name of ``rgba``, for metadata only.

    """

    shape: str
    length: float
    width: float
    height: float
    rgba: tuple[float, float, float, float]
    mass: float = 0.5
    color_name: str = ""

    def __post_init__(self) -> None:
        c = "CrateSpec"
        _check_choice(c, "shape", self.shape, CRATE_SHAPES)
        _set(self, "length", _check_number(c, "length", self.length, 0.08, 0.16, " m"))
        _set(self, "width", _check_number(c, "width", self.width, 0.30, 0.50, " m"))
        _set(self, "height", _check_number(c, "height", self.height, 0.06, 0.14, " m"))
        _set(self, "rgba", _check_rgba(c, self.rgba))
        _set(self, "mass", _check_number(c, "mass", self.mass, 0.2, 1.5, " kg"))
        _check_str(c, "color_name", self.color_name)


def add_crate(parent, crate: CrateSpec, name: str, pos, quat=(1.0, 0.0, 0.0, 0.0)):
    """Add a free crate as a body of ``parent``.

    Geoms ``<name>_geom<k>`` (``SOLID``: Baxter's fingers push it); sites ``<name>_center``
    (its box's centre) and ``<name>_grasp`` (the same point, the tasks' object centre).
    """
    body = _new_body(parent, name, pos, quat, True)
    hx, hy, h = crate.length / 2, crate.width / 2, crate.height
    if crate.shape == "carton":
        parts = [([hx, hy, h / 2], [0, 0, h / 2])]
    else:
        t = CRATE_WALL
        parts = [
            ([hx, hy, t / 2], [0, 0, t / 2]),
            ([t / 2, hy, (h - t) / 2], [hx - t / 2, 0, (h + t) / 2]),
            ([t / 2, hy, (h - t) / 2], [-hx + t / 2, 0, (h + t) / 2]),
            ([hx - t, t / 2, (h - t) / 2], [0, hy - t / 2, (h + t) / 2]),
            ([hx - t, t / 2, (h - t) / 2], [0, -hy + t / 2, (h + t) / 2]),
        ]
    total = sum(math.prod(size) for size, _ in parts)
    for k, (size, gpos) in enumerate(parts):
        body.add_geom(
            name=f"{name}_geom{k}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=size,
            pos=gpos,
            mass=crate.mass * math.prod(size) / total,
            **_geom_kwargs(collision.SOLID, crate.rgba),
        )
    _add_site(body, f"{name}_center", (0, 0, h / 2))
    _add_site(body, f"{name}_grasp", (0, 0, h / 2))
    return body


def book_hinge(book: BookSpec) -> np.ndarray:
    """The spine's hinge axis point in the book's frame (its -x edge, on the pages' top)."""
    return np.array([-book.length / 2, 0.0, book.thickness])


def add_book(parent, book: BookSpec, name: str, pos, quat=(1.0, 0.0, 0.0, 0.0)):
    """Add a book: the fixed pages ``<name>_base`` and its front cover, the body ``name``.

    The cover's frame is on the hinge (:func:`book_hinge`); it turns about -y, so that a
    positive angle lifts its free edge; it starts at :data:`BOOK_OPEN_ANGLE`. Pages and
    cover collide with Baxter's fingers, not with each other.
    """
    base = _new_body(parent, f"{name}_base", pos, quat, free=False)
    half_l, half_w, t = book.length / 2, book.width / 2, book.thickness
    base.add_geom(
        name=f"{name}_pages",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_l, half_w, t / 2],
        pos=[0, 0, t / 2],
        mass=0.4,
        **_geom_kwargs(_BUTTON_PART, book.pages_rgba),
    )
    hinge = book_hinge(book)
    cover = base.add_body(name=name, pos=list(map(float, hinge)))
    cover.add_joint(
        name=f"{name}_hinge",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0, -1, 0],
        range=[0.0, float(BOOK_OPEN_ANGLE)],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        damping=BOOK_HINGE_DAMPING,
        ref=0.0,
    )
    c = BOOK_COVER_THICKNESS
    cover.add_geom(
        name=f"{name}_cover",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_l, half_w, c / 2],
        pos=[half_l, 0, c / 2],
        mass=0.08,
        **_geom_kwargs(_BUTTON_PART, book.rgba),
    )
    _add_site(cover, f"{name}_edge", (book.length, 0, c / 2))
    return cover


def button_top_height(button: ButtonSpec) -> float:
    """Height of the cap's top above the base's underside at rest [m]."""
    return button.base_height + BUTTON_CAP_HEIGHT


# ----------------------------------------------------------------------- cup geometry
def _cup_sides(cup: CupSpec) -> int:
    return _CUP_SIDES[cup.shape]


def _wall_angles(sides: int) -> np.ndarray:
    """Outward normal angles of the walls: one wall always faces +y."""
    return math.pi / 2 + 2 * math.pi * np.arange(sides) / sides


def cup_bottom_radius(cup: CupSpec) -> float:
    """Outer apothem at the cup's underside [m] (``TAPER_RATIO * radius`` if tapered)."""
    return cup.radius * TAPER_RATIO if cup.shape == "tapered" else cup.radius


def cup_outer_radius(cup: CupSpec, z: float) -> float:
    """Outer apothem at height ``z`` of the cup frame [m] (linear between bottom and rim)."""
    r0 = cup_bottom_radius(cup)
    return r0 + (cup.radius - r0) * z / cup.height


def _wall_tilt(cup: CupSpec) -> float:
    return math.atan2(cup.radius - cup_bottom_radius(cup), cup.height)


def cup_inner_radius(cup: CupSpec, z: float | None = None) -> float:
    """Inner apothem [m]: centre to a wall's inner face, at height ``z`` (the rim if None).

    The inner volume is ``cup_floor_height(cup) <= z <= cup_rim_height(cup)`` inside the
    polygon of this apothem.
    """
    z = cup.height if z is None else z
    return cup_outer_radius(cup, z) - cup.wall / math.cos(_wall_tilt(cup))


def cup_rim_height(cup: CupSpec) -> float:
    """Height of the rim (the mouth plane) in the cup frame [m]."""
    return cup.height


def cup_floor_height(cup: CupSpec) -> float:
    """Height of the inner floor's top surface in the cup frame [m]."""
    return cup.wall


def cup_grasp_offset(cup: CupSpec) -> np.ndarray:
    """Grasp point in the cup frame: on the axis at ``GRASP_HEIGHT_FRACTION`` of the height."""
    return np.array([0.0, 0.0, GRASP_HEIGHT_FRACTION * cup.height])


def cup_grasp_width(cup: CupSpec) -> float:
    """Outer width across the two flat walls facing +-y at the grasp height [m]."""
    return 2.0 * cup_outer_radius(cup, GRASP_HEIGHT_FRACTION * cup.height)


def _to_local(point_world, pos, quat) -> np.ndarray:
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float))
    return rot.reshape(3, 3).T @ (np.asarray(point_world, dtype=float) - np.asarray(pos, float))


def point_inside_cup(point_world, cup_pos, cup_quat, cup: CupSpec) -> bool:
    """Whether a world point lies in the cup's inner volume (between floor and rim plane).

    Args:
        point_world: (3,) point, e.g. a bead centre.
        cup_pos: (3,) world position of the cup frame (``data.xpos`` of the cup body).
        cup_quat: (4,) world orientation (w, x, y, z) of the cup frame (``data.xquat``).
        cup: the cup's spec.

    """
    p = _to_local(point_world, cup_pos, cup_quat)
    if not cup_floor_height(cup) <= p[2] <= cup_rim_height(cup):
        return False
    angles = _wall_angles(_cup_sides(cup))
    reach = np.max(p[0] * np.cos(angles) + p[1] * np.sin(angles))
    return bool(reach <= cup_inner_radius(cup, p[2]))


# ------------------------------------------------------------------------ box geometry
def box_inner_half_extents(box: BoxSpec) -> tuple[float, float]:
    """Half-lengths (x, y) of the box's inner floor [m]."""
    return box.size_x / 2 - box.wall, box.size_y / 2 - box.wall


def point_inside_box(point_world, box_pos, box_quat, box: BoxSpec) -> bool:
    """Whether a world point lies in the box's inner volume (between floor and rim plane).

    Args:
        point_world: (3,) point, e.g. an object's centre.
        box_pos: (3,) world position of the box frame (bottom centre).
        box_quat: (4,) world orientation (w, x, y, z) of the box frame.
        box: the box's spec.

    """
    p = _to_local(point_world, box_pos, box_quat)
    hx, hy = box_inner_half_extents(box)
    return bool(abs(p[0]) <= hx and abs(p[1]) <= hy and box.wall <= p[2] <= box.height)


# ------------------------------------------------------------------- object geometry
def place_object_height(obj: PlaceObjectSpec) -> float:
    """Height of a place object standing on its base [m].

    ``block``: a cube of side ``size``; ``can``: a cylinder of diameter ``size`` and height
    1.3 ``size``; ``ball``: a sphere of diameter ``size``; ``toy_star``: three crossed bars
    (tip to tip ``size``, 0.3 ``size`` wide) 0.5 ``size`` thick; ``toy_l``: an L of two
    bars 0.3 ``size`` wide, 0.5 ``size`` thick, the long leg ``size`` along y; ``slab``: a
    square plate of side ``size``, 0.5 ``size`` thick; ``disc``: a cylinder of diameter
    ``size``, 0.5 ``size`` thick.
    """
    return obj.size * _HEIGHT_FACTOR[obj.shape]


_HEIGHT_FACTOR = {
    "block": 1.0, "can": 1.3, "ball": 1.0, "toy_star": 0.5, "toy_l": 0.5, "slab": 0.5, "disc": 0.5,
}  # fmt: skip


def place_object_grasp_offset(obj: PlaceObjectSpec) -> np.ndarray:
    """Grasp point in the object frame: the centre of the part held between the jaws."""
    return np.array([0.0, 0.0, place_object_height(obj) / 2])


def object_height(spec: PlaceObjectSpec | CrateSpec) -> float:
    """Height of an object that rests on the table and is moved (a place object, a crate)."""
    if isinstance(spec, CrateSpec):
        return spec.height
    return place_object_height(spec)


def object_center_offset(spec: PlaceObjectSpec | CrateSpec) -> np.ndarray:
    """The centre of such an object in its own frame (half its height above the underside)."""
    return np.array([0.0, 0.0, object_height(spec) / 2])


def place_object_grasp_width(obj: PlaceObjectSpec) -> float:
    """Extent of the object along its y axis at the grasp point (the jaw separation) [m]."""
    return obj.size


def footprint_radius(spec: CupSpec | BoxSpec | PlaceObjectSpec) -> float:
    """Radius of a circle about the prop frame's origin that covers its footprint [m].

    Exact for the geoms :func:`add_cup`, :func:`add_box` and :func:`add_place_object`
    build (polygon corners, the mug's handle, the L's short leg), for any yaw.

    Raises:
        TypeError: for anything but a cup, box, place-object or marker spec.

    """
    if isinstance(spec, CupSpec):
        corner = spec.radius / math.cos(math.pi / _cup_sides(spec))  # the rim is widest
        if spec.shape == "mug":
            return max(corner, spec.radius + MUG_HANDLE_REACH + MUG_HANDLE_RADIUS)
        return corner
    if isinstance(spec, BoxSpec):
        return math.hypot(spec.size_x / 2, spec.size_y / 2)
    if isinstance(spec, MarkerSpec):
        return spec.radius
    if isinstance(spec, ButtonSpec):
        return math.sqrt(0.5) * spec.base_size
    if isinstance(spec, BookSpec):
        return math.hypot(spec.length / 2, spec.width / 2)
    if isinstance(spec, CrateSpec):
        return math.hypot(spec.length / 2, spec.width / 2)
    if isinstance(spec, PlaceObjectSpec):
        s = spec.size
        return (
            s
            * {
                "block": math.sqrt(0.5),
                "can": 0.5,
                "ball": 0.5,
                "toy_star": math.hypot(0.5, 0.15),
                "toy_l": math.hypot(0.75, 0.5),
                "slab": math.sqrt(0.5),
                "disc": 0.5,
            }[spec.shape]
        )
    raise TypeError(
        f"footprint_radius: expected a CupSpec, BoxSpec, PlaceObjectSpec or MarkerSpec, "
        f"got {spec!r}"
    )


# ---------------------------------------------------------------------------- builders
def _mat_quat(x_axis, y_axis, z_axis) -> np.ndarray:
    quat = np.empty(4)
    mat = np.column_stack([x_axis, y_axis, z_axis]).reshape(9)
    mujoco.mju_mat2Quat(quat, mat)
    return quat


def _yaw_quat(angle: float) -> list[float]:
    return [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]


def _new_body(parent, name: str, pos, quat, free: bool):
    parent_name = getattr(getattr(parent, "parent", None), "name", None)
    top_level = (
        parent.name == "world" if isinstance(parent, mujoco.MjsBody) else parent_name == "world"
    )
    if free and not top_level:
        raise ValueError(
            f"{name}: free=True needs the worldbody (or a frame of it) as parent, since MuJoCo "
            "allows free joints only on top-level bodies; pass free=False to fix the prop "
            "to its parent"
        )
    body = parent.add_body(name=name, pos=list(map(float, pos)), quat=list(map(float, quat)))
    if free:
        body.add_freejoint(name=f"{name}_free")
    return body


def _add_site(body, name: str, pos) -> None:
    body.add_site(
        name=name,
        pos=list(map(float, pos)),
        size=list(_SITE_SIZE),
        rgba=list(_SITE_RGBA),
        group=_SITE_GROUP,
    )


def _geom_kwargs(klass: tuple[int, int], rgba, friction=PROP_FRICTION) -> dict[str, Any]:
    return {
        "contype": klass[0],
        "conaffinity": klass[1],
        "group": collision.VISUAL_GROUP,
        "rgba": list(rgba),
        "friction": list(friction),
        "condim": 3,
    }


def _shell_geoms(cup: CupSpec) -> list[dict[str, Any]]:
    """Floor, wall and handle geoms of a cup, each with its volume for the mass split."""
    t, h, sides = cup.wall, cup.height, _cup_sides(cup)
    a0, a1 = cup_bottom_radius(cup), cup.radius
    geoms: list[dict[str, Any]] = []
    box, cyl, cap = (
        mujoco.mjtGeom.mjGEOM_BOX,
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        mujoco.mjtGeom.mjGEOM_CAPSULE,
    )
    # Floor, 0 <= z <= t, reaching the walls' outer faces so no bead slips under a wall.
    if sides == ROUND_SIDES:
        geoms.append(
            {
                "suffix": "floor",
                "type": cyl,
                "size": [a0, t / 2, 0],
                "pos": [0, 0, t / 2],
                "vol": math.pi * a0**2 * t,
            }
        )
    elif sides == 4:
        geoms.append(
            {
                "suffix": "floor",
                "type": box,
                "size": [a0, a0, t / 2],
                "pos": [0, 0, t / 2],
                "vol": 8 * a0**2 * t / 2,
            }
        )
    else:  # hexagon = union of three rectangles, each spanning two opposite flats
        # Only the first is full thickness; the others are half as thick and raised, so the
        # floor makes 4 contacts with a table rather than 12.
        half_side = a0 * math.tan(math.pi / sides)
        for k, angle in enumerate(_wall_angles(sides)[: sides // 2]):
            thick = t if k == 0 else t / 2
            geoms.append(
                {
                    "suffix": f"floor{k}",
                    "type": box,
                    "size": [half_side, a0, thick / 2],
                    "pos": [0, 0, t - thick / 2],
                    "quat": _yaw_quat(angle - math.pi / 2),
                    "vol": 4 * a0 * half_side * thick,
                }
            )
    # Walls: flat boxes leaning out by the taper angle; outer corners meet at the rim.
    # They stand on the floor (from z = t/2, overlapping it), so only the floor touches
    # the table: walls reaching z = 0 would add 4 contacts each, costlier than 20 beads.
    tilt = _wall_tilt(cup)
    z0 = t / 2
    slant = (h - z0) / math.cos(tilt)
    half_tangent = a1 * math.tan(math.pi / sides)
    for k, angle in enumerate(_wall_angles(sides)):
        n = np.array([math.cos(angle), math.sin(angle), 0.0])
        ez = np.array([0.0, 0.0, 1.0])
        x_axis = math.cos(tilt) * n - math.sin(tilt) * ez  # outward face normal
        z_axis = math.sin(tilt) * n + math.cos(tilt) * ez  # up the wall
        y_axis = np.cross(z_axis, x_axis)
        z_mid = (z0 + h) / 2
        centre = cup_outer_radius(cup, z_mid) * n + z_mid * ez - t / 2 * x_axis
        geoms.append(
            {
                "suffix": f"wall{k}",
                "type": box,
                "size": [t / 2, half_tangent, slant / 2],
                "pos": centre.tolist(),
                "quat": _mat_quat(x_axis, y_axis, z_axis).tolist(),
                "vol": 4 * t * half_tangent * slant,
            }
        )
    if cup.shape == "mug":
        rc, x0, x1 = MUG_HANDLE_RADIUS, a1 - t / 2, a1 + MUG_HANDLE_REACH
        z_hi, z_lo = 0.8 * h, 0.25 * h
        for k, (p, q) in enumerate(
            [
                ((x0, 0, z_hi), (x1, 0, z_hi)),
                ((x1, 0, z_hi), (x1, 0, z_lo)),
                ((x1, 0, z_lo), (x0, 0, z_lo)),
            ]
        ):
            length = math.dist(p, q)
            geoms.append(
                {
                    "suffix": f"handle{k}",
                    "type": cap,
                    "size": [rc, 0, 0],
                    "fromto": [*p, *q],
                    "vol": math.pi * rc**2 * length + 4 / 3 * math.pi * rc**3,
                }
            )
    return geoms


def add_cup(parent, cup: CupSpec, name: str, pos, quat=(1.0, 0.0, 0.0, 0.0), free: bool = True):
    """Add a cup as a body of ``parent``.

    The cup frame's origin is the centre of its underside, +z its axis towards the mouth.
    Geoms are named ``<name>_floor``, ``<name>_wall<k>`` (and ``<name>_handle<k>``); the
    free joint ``<name>_free``. Sites: ``<name>_mouth`` (centre of the rim opening),
    ``<name>_bottom`` (centre of the inner floor), ``<name>_grasp`` (:func:`cup_grasp_offset`).

    Args:
        parent: an ``MjsBody`` or ``MjsFrame`` (the worldbody, or a frame of it, if free).
        cup: the cup's spec.
        name: body name, also the prefix of its geoms, joint and sites.
        pos: (3,) position of the cup frame in the parent frame.
        quat: (4,) orientation (w, x, y, z) in the parent frame.
        free: give the cup a free joint (it must then be a top-level body).

    Returns:
        The new ``MjsBody``.

    """
    body = _new_body(parent, name, pos, quat, free)
    geoms = _shell_geoms(cup)
    total = sum(g["vol"] for g in geoms)
    for g in geoms:
        kwargs = _geom_kwargs(collision.CONTAINER, cup.rgba)
        extra = {k: g[k] for k in ("pos", "quat", "fromto") if k in g}
        body.add_geom(
            name=f"{name}_{g['suffix']}",
            type=g["type"],
            size=g["size"],
            mass=cup.mass * g["vol"] / total,
            **extra,
            **kwargs,
        )
    _add_site(body, f"{name}_mouth", (0, 0, cup_rim_height(cup)))
    _add_site(body, f"{name}_bottom", (0, 0, cup_floor_height(cup)))
    _add_site(body, f"{name}_grasp", cup_grasp_offset(cup))
    return body


def bead_positions(
    beads: BeadSpec, cup: CupSpec, rng: np.random.Generator | None = None
) -> np.ndarray:
    """Bead centres in the cup frame: square lattices filled layer by layer from the floor.

    Beads are ``(2 + BEAD_GAP) * radius`` apart, clear of the walls, floor and each other;
    odd layers are offset by half the spacing.
    With ``rng`` each bead is jittered by up to ``0.05 * radius`` within its lattice cell.

    Raises:
        ValueError: if the beads do not fit below the rim.

    """
    r = beads.radius
    pitch = (2 + BEAD_GAP) * r
    angles = _wall_angles(_cup_sides(cup))
    out: list[tuple[float, float, float]] = []
    z = cup_floor_height(cup) + r + BEAD_GAP * r / 2
    layer_index = 0
    while len(out) < beads.count:
        if z + r > cup_rim_height(cup) - 0.5 * r:
            raise ValueError(
                f"BeadSpec.count={beads.count}: only {len(out)} beads of radius {r} m fit in a "
                f"{cup.shape} cup of radius {cup.radius} m and height {cup.height} m"
            )
        limit = cup_inner_radius(cup, z - r) - r - BEAD_GAP * r / 2
        # Odd layers are shifted by half a pitch, so beads that settle (beads pass through
        # each other) spread over the floor rather than landing on the layer below.
        shift = pitch / 2 * (layer_index % 2)
        n = int(limit // pitch) + 1
        layer = [
            (i * pitch + shift, j * pitch + shift)
            for i in range(-n, n + 1)
            for j in range(-n, n + 1)
            if np.max((i * pitch + shift) * np.cos(angles) + (j * pitch + shift) * np.sin(angles))
            <= limit
        ]
        layer.sort(key=lambda p: (round(p[0] ** 2 + p[1] ** 2, 12), p))  # centre first
        out.extend((x, y, z) for x, y in layer[: beads.count - len(out)])
        z += pitch
        layer_index += 1
    pts = np.array(out)
    if rng is not None:
        pts += rng.uniform(-0.05 * r, 0.05 * r, size=pts.shape)
    return pts


def add_beads(
    parent,
    beads: BeadSpec,
    cup: CupSpec,
    cup_pos,
    name_prefix: str = "bead",
    cup_quat=(1.0, 0.0, 0.0, 0.0),
    rng: np.random.Generator | None = None,
) -> list:
    """Add free bead bodies inside a cup (see :func:`bead_positions` for the lattice).

    Each bead is a body ``<name_prefix>_<i>`` with a free joint and one sphere geom in the
    ``BEAD`` collision class (touches containers, table and floor, not other beads).

    Args:
        parent: the worldbody (beads are free, so top-level).
        beads: the beads' spec.
        cup: the spec of the cup they start in.
        cup_pos: (3,) world position of that cup's frame.
        name_prefix: prefix of the bead body names.
        cup_quat: (4,) world orientation of that cup's frame.
        rng: optional generator for a small jitter of the lattice.

    Returns:
        The bead ``MjsBody`` objects, in order.

    """
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(cup_quat, dtype=float))
    world = bead_positions(beads, cup, rng) @ rot.reshape(3, 3).T + np.asarray(cup_pos, float)
    bodies = []
    for i, p in enumerate(world):
        body = _new_body(parent, f"{name_prefix}_{i}", p, (1, 0, 0, 0), free=True)
        body.add_geom(
            name=f"{name_prefix}_{i}_geom",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[beads.radius, 0, 0],
            density=BEAD_DENSITY,
            solref=list(BEAD_SOLREF),
            priority=BEAD_PRIORITY,
            **{**_geom_kwargs(collision.BEAD, beads.rgba, BEAD_FRICTION), "condim": BEAD_CONDIM},
        )
        bodies.append(body)
    return bodies


def add_box(parent, box: BoxSpec, name: str, pos, quat=(1.0, 0.0, 0.0, 0.0), free: bool = False):
    """Add an open-top box as a body of ``parent``.

    The box frame's origin is the centre of its underside, +z up through the opening. Geoms
    ``<name>_floor`` and ``<name>_wall<k>`` (``CONTAINER``); sites ``<name>_center`` (centre
    of the inner floor) and ``<name>_opening`` (centre of the rim plane).

    Args:
        parent: an ``MjsBody`` or ``MjsFrame``.
        box: the box's spec.
        name: body name, also the prefix of its geoms, joint and sites.
        pos: (3,) position of the box frame in the parent frame.
        quat: (4,) orientation (w, x, y, z) in the parent frame.
        free: give the box a free joint (default: fixed to its parent, e.g. on the table).

    Returns:
        The new ``MjsBody``.

    """
    body = _new_body(parent, name, pos, quat, free)
    hx, hy, h, t = box.size_x / 2, box.size_y / 2, box.height, box.wall
    parts = [
        ("floor", [hx, hy, t / 2], [0, 0, t / 2]),
        ("wall0", [t / 2, hy, (h - t) / 2], [hx - t / 2, 0, (h + t) / 2]),
        ("wall1", [t / 2, hy, (h - t) / 2], [-hx + t / 2, 0, (h + t) / 2]),
        ("wall2", [hx - t, t / 2, (h - t) / 2], [0, hy - t / 2, (h + t) / 2]),
        ("wall3", [hx - t, t / 2, (h - t) / 2], [0, -hy + t / 2, (h + t) / 2]),
    ]
    total = sum(math.prod(s) for _, s, _ in parts)
    for suffix, size, gpos in parts:
        body.add_geom(
            name=f"{name}_{suffix}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=size,
            pos=gpos,
            mass=box.mass * math.prod(size) / total,
            **_geom_kwargs(collision.CONTAINER, box.rgba),
        )
    _add_site(body, f"{name}_center", (0, 0, t))
    _add_site(body, f"{name}_opening", (0, 0, h))
    return body


def add_place_object(
    parent, obj: PlaceObjectSpec, name: str, pos, quat=(1.0, 0.0, 0.0, 0.0), free: bool = True
):
    """Add an object to place as a body of ``parent``.

    The object frame's origin is the centre of its underside, +z up. Geoms ``<name>_geom<k>``
    (``SOLID``); sites ``<name>_center`` (geometric centre, for :func:`point_inside_box`) and
    ``<name>_grasp`` (:func:`place_object_grasp_offset`).

    Args:
        parent: an ``MjsBody`` or ``MjsFrame`` (the worldbody, or a frame of it, if free).
        obj: the object's spec.
        name: body name, also the prefix of its geoms, joint and sites.
        pos: (3,) position of the object frame in the parent frame.
        quat: (4,) orientation (w, x, y, z) in the parent frame.
        free: give the object a free joint.

    Returns:
        The new ``MjsBody``.

    """
    body = _new_body(parent, name, pos, quat, free)
    s, h = obj.size, place_object_height(obj)
    g = mujoco.mjtGeom
    parts: list[
        tuple[Any, list[float], list[float], list[float], float]
    ] = []  # type,size,pos,quat,vol
    ident = [1.0, 0.0, 0.0, 0.0]
    if obj.shape == "block":
        parts.append((g.mjGEOM_BOX, [s / 2] * 3, [0, 0, h / 2], ident, s**3))
    elif obj.shape == "can":
        parts.append(
            (g.mjGEOM_CYLINDER, [s / 2, h / 2, 0], [0, 0, h / 2], ident, math.pi * s**2 / 4 * h)
        )
    elif obj.shape == "slab":
        parts.append((g.mjGEOM_BOX, [s / 2, s / 2, h / 2], [0, 0, h / 2], ident, s * s * h))
    elif obj.shape == "disc":
        parts.append(
            (g.mjGEOM_CYLINDER, [s / 2, h / 2, 0], [0, 0, h / 2], ident, math.pi * s**2 / 4 * h)
        )
    elif obj.shape == "ball":
        parts.append((g.mjGEOM_SPHERE, [s / 2, 0, 0], [0, 0, h / 2], ident, math.pi / 6 * s**3))
    elif obj.shape == "toy_star":
        for k in range(3):  # bar 0 lies along y, so the jaws hold it tip to tip
            half = [0.15 * s, s / 2, h / 2]
            parts.append(
                (g.mjGEOM_BOX, half, [0, 0, h / 2], _yaw_quat(k * math.pi / 3), 0.3 * s * s * h)
            )
    else:  # toy_l: long leg along y (held), short leg along +x from its -y end
        w = 0.3 * s
        parts.append((g.mjGEOM_BOX, [w / 2, s / 2, h / 2], [0, 0, h / 2], ident, w * s * h))
        parts.append(
            (
                g.mjGEOM_BOX,
                [0.3 * s, w / 2, h / 2],
                [w / 2 + 0.3 * s, -s / 2 + w / 2, h / 2],
                ident,
                0.6 * s * w * h,
            )
        )
    total = sum(p[4] for p in parts)
    for k, (gtype, size, gpos, gquat, vol) in enumerate(parts):
        body.add_geom(
            name=f"{name}_geom{k}",
            type=gtype,
            size=size,
            pos=gpos,
            quat=gquat,
            mass=obj.mass * vol / total,
            **_geom_kwargs(collision.SOLID, obj.rgba),
        )
    _add_site(body, f"{name}_center", (0, 0, h / 2))
    _add_site(body, f"{name}_grasp", place_object_grasp_offset(obj))
    return body


# The cap slides into its base, and MuJoCo's parent filter skips no contact of a child of a
# body fixed to the world: cap and base collide with what takes SOLID (Baxter's fingers,
# objects) but not with each other (contype & conaffinity is 0 both ways).
_BUTTON_PART = (collision.SOLID_BIT, 0)


def add_button(parent, button: ButtonSpec, name: str, pos, quat=(1.0, 0.0, 0.0, 0.0)):
    """Add a push button: a fixed base ``<name>_base`` and its cap, the body ``name``.

    The cap slides on the joint ``<name>_press`` (axis +z, range ``[-BUTTON_TRAVEL, 0]``,
    a spring that holds it up); its top face's centre is the site ``<name>_top``. Both
    collide with Baxter's fingers (:data:`_BUTTON_PART`), not with each other.
    """
    base = _new_body(parent, f"{name}_base", pos, quat, free=False)
    half, h = button.base_size / 2, button.base_height
    base.add_geom(
        name=f"{name}_base_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half, half, h / 2],
        pos=[0, 0, h / 2],
        mass=0.5,
        **_geom_kwargs(_BUTTON_PART, button.base_rgba),
    )
    cap = base.add_body(name=name, pos=[0.0, 0.0, h])
    cap.add_joint(
        name=f"{name}_press",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        range=[-BUTTON_TRAVEL, 0.0],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        stiffness=BUTTON_STIFFNESS,
        springref=BUTTON_CAP_MASS * 9.81 / BUTTON_STIFFNESS,  # at rest at 0 under gravity
        damping=BUTTON_DAMPING,
    )
    top = BUTTON_CAP_HEIGHT
    # the cap reaches down into the base so that pressed it still shows its sides
    body_half = (top + BUTTON_TRAVEL) / 2
    if button.cap_shape == "round":
        kind, size = mujoco.mjtGeom.mjGEOM_CYLINDER, [button.cap_size, body_half, 0]
    else:
        kind, size = mujoco.mjtGeom.mjGEOM_BOX, [button.cap_size, button.cap_size, body_half]
    cap.add_geom(
        name=f"{name}_cap",
        type=kind,
        size=size,
        pos=[0, 0, top - body_half],
        mass=BUTTON_CAP_MASS,
        **_geom_kwargs(_BUTTON_PART, button.rgba),
    )
    _add_site(cap, f"{name}_top", (0, 0, top))
    return cap


def add_marker(parent, marker: MarkerSpec, name: str, pos):
    """Add a goal mark as a fixed body of ``parent``, its underside at ``pos``.

    One visual cylinder ``<name>_geom`` that collides with nothing, and the site
    ``<name>_center`` at the centre of its top face.
    """
    body = _new_body(parent, name, pos, (1.0, 0.0, 0.0, 0.0), free=False)
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[marker.radius, MARKER_THICKNESS / 2, 0],
        pos=[0, 0, MARKER_THICKNESS / 2],
        **_geom_kwargs(collision.NONE, marker.rgba),
    )
    _add_site(body, f"{name}_center", (0, 0, MARKER_THICKNESS))
    return body


# -------------------------------------------------------------------------- object sets
Rgba = tuple[float, float, float, float]
Range = tuple[float, float]


@dataclass(frozen=True)
class ObjectSet:
    """A named set of prop shapes, colours and size ranges to sample from (read-only).

    Loaded from ``assets/objects/catalog.json`` by :func:`load_object_set`. Every sampler
    draws from the given ``numpy.random.Generator`` only, in a fixed order, so a seed fixes
    the result. Sizes are drawn uniformly and rounded to 0.1 mm; bead counts uniformly
    from the inclusive integer range.
    """

    name: str
    cup_shapes: tuple[str, ...]
    cup_colors: Mapping[str, Rgba]
    cup_radius: Range
    cup_height: Range
    box_colors: Mapping[str, Rgba]
    box_size_x: Range
    box_size_y: Range
    box_height: Range
    place_object_shapes: tuple[str, ...]
    place_object_colors: Mapping[str, Rgba]
    place_object_size: Range
    place_object_mass: Range
    bead_colors: Mapping[str, Rgba]
    bead_count: tuple[int, int]
    bead_radius: Range
    marker_colors: Mapping[str, Rgba]
    marker_radius: Range
    button_cap_shapes: tuple[str, ...]
    button_colors: Mapping[str, Rgba]
    button_base_colors: Mapping[str, Rgba]
    button_cap_size: Range
    button_base_size: Range
    button_base_height: Range
    book_colors: Mapping[str, Rgba]
    book_pages_colors: Mapping[str, Rgba]
    book_length: Range
    book_width: Range
    book_thickness: Range
    crate_shapes: tuple[str, ...]
    crate_colors: Mapping[str, Rgba]
    crate_length: Range
    crate_width: Range
    crate_height: Range
    crate_mass: Range
    task_shapes: Mapping[str, Mapping[str, tuple[str, ...]]] = dataclasses.field(
        default_factory=dict
    )

    def shapes_for(self, task: str, role: str) -> tuple[str, ...]:
        """The place-object shapes a task draws its ``role`` (``"source"``/``"target"``) from.

        The catalog's ``task_shapes`` narrows a set's shapes for a task that needs a kind of
        shape (nothing round to push, a flat top to stack on); otherwise the set's
        ``place_objects`` shapes.
        """
        return tuple(self.task_shapes.get(task, {}).get(role, self.place_object_shapes))

    @property
    def shapes(self) -> set[str]:
        """All shape names the set uses (cups, place objects and the tasks' own shapes)."""
        own = {shape for roles in self.task_shapes.values() for v in roles.values() for shape in v}
        caps = {f"button_{shape}" for shape in self.button_cap_shapes}
        crates = {f"crate_{shape}" for shape in self.crate_shapes}
        return set(self.cup_shapes) | set(self.place_object_shapes) | own | caps | crates

    @property
    def colors(self) -> dict[str, Rgba]:
        """All named colours the set uses, over every kind of prop."""
        out: dict[str, Rgba] = {}
        for palette in (
            self.cup_colors,
            self.box_colors,
            self.place_object_colors,
            self.bead_colors,
            self.marker_colors,
            self.button_colors,
            self.button_base_colors,
            self.book_colors,
            self.book_pages_colors,
            self.crate_colors,
        ):
            out.update(palette)
        return out

    @staticmethod
    def _color(rng: np.random.Generator, palette: Mapping[str, Rgba]) -> tuple[str, Rgba]:
        names = list(palette)
        name = names[int(rng.integers(len(names)))]
        return name, palette[name]

    @staticmethod
    def _uniform(rng: np.random.Generator, rng_range: Range) -> float:
        return round(float(rng.uniform(*rng_range)), 4)

    def sample_cup(self, rng: np.random.Generator) -> CupSpec:
        """Draw a cup: shape, colour, radius, height."""
        shape = self.cup_shapes[int(rng.integers(len(self.cup_shapes)))]
        color, rgba = self._color(rng, self.cup_colors)
        return CupSpec(
            shape=shape,
            radius=self._uniform(rng, self.cup_radius),
            height=self._uniform(rng, self.cup_height),
            rgba=rgba,
            color_name=color,
        )

    def sample_box(self, rng: np.random.Generator) -> BoxSpec:
        """Draw a box: colour, size_x, size_y, height."""
        color, rgba = self._color(rng, self.box_colors)
        return BoxSpec(
            size_x=self._uniform(rng, self.box_size_x),
            size_y=self._uniform(rng, self.box_size_y),
            height=self._uniform(rng, self.box_height),
            rgba=rgba,
            color_name=color,
        )

    def sample_place_object(
        self, rng: np.random.Generator, shapes: Sequence[str] | None = None
    ) -> PlaceObjectSpec:
        """Draw an object to place: shape (from ``shapes``, default the set's), colour, size, mass.

        Raises:
            ValueError: if ``shapes`` is empty.

        """
        shapes = self.place_object_shapes if shapes is None else tuple(shapes)
        if not shapes:
            raise ValueError(f"object set {self.name!r}: no shape to draw an object from")
        shape = shapes[int(rng.integers(len(shapes)))]
        color, rgba = self._color(rng, self.place_object_colors)
        return PlaceObjectSpec(
            shape=shape,
            size=self._uniform(rng, self.place_object_size),
            mass=self._uniform(rng, self.place_object_mass),
            rgba=rgba,
            color_name=color,
        )

    def sample_beads(self, rng: np.random.Generator) -> BeadSpec:
        """Draw beads: colour, count, radius."""
        color, rgba = self._color(rng, self.bead_colors)
        count = int(rng.integers(self.bead_count[0], self.bead_count[1] + 1))
        return BeadSpec(
            count=count, radius=self._uniform(rng, self.bead_radius), rgba=rgba, color_name=color
        )

    def sample_button(self, rng: np.random.Generator) -> ButtonSpec:
        """Draw a push button: cap shape and colour, base colour, sizes."""
        shape = self.button_cap_shapes[int(rng.integers(len(self.button_cap_shapes)))]
        color, rgba = self._color(rng, self.button_colors)
        base_color, base_rgba = self._color(rng, self.button_base_colors)
        return ButtonSpec(
            cap_shape=shape,
            cap_size=self._uniform(rng, self.button_cap_size),
            base_size=self._uniform(rng, self.button_base_size),
            base_height=self._uniform(rng, self.button_base_height),
            rgba=rgba,
            base_rgba=base_rgba,
            color_name=color,
            base_color_name=base_color,
        )

    def sample_book(self, rng: np.random.Generator) -> BookSpec:
        """Draw a book: cover and page colours, length, width, thickness."""
        color, rgba = self._color(rng, self.book_colors)
        pages, pages_rgba = self._color(rng, self.book_pages_colors)
        return BookSpec(
            length=self._uniform(rng, self.book_length),
            width=self._uniform(rng, self.book_width),
            thickness=self._uniform(rng, self.book_thickness),
            rgba=rgba,
            pages_rgba=pages_rgba,
            color_name=color,
            pages_color_name=pages,
        )

    def sample_crate(self, rng: np.random.Generator) -> CrateSpec:
        """Draw a crate: shape, colour, length, width, height, mass."""
        shape = self.crate_shapes[int(rng.integers(len(self.crate_shapes)))]
        color, rgba = self._color(rng, self.crate_colors)
        return CrateSpec(
            shape=shape,
            length=self._uniform(rng, self.crate_length),
            width=self._uniform(rng, self.crate_width),
            height=self._uniform(rng, self.crate_height),
            mass=self._uniform(rng, self.crate_mass),
            rgba=rgba,
            color_name=color,
        )

    def sample_marker(self, rng: np.random.Generator) -> MarkerSpec:
        """Draw a goal mark: colour, radius."""
        color, rgba = self._color(rng, self.marker_colors)
        return MarkerSpec(
            radius=self._uniform(rng, self.marker_radius), rgba=rgba, color_name=color
        )


def _palette(entry: Mapping[str, Any]) -> dict[str, Rgba]:
    return {name: _check_rgba("catalog", rgba) for name, rgba in entry["colors"].items()}


def _pair(values: Sequence[float]) -> tuple[float, float]:
    lo, hi = values
    return (lo, hi)


def object_set_names() -> list[str]:
    """Names of the object sets in the catalog."""
    return sorted(_load_catalog()["sets"])


def _load_catalog() -> dict[str, Any]:
    with open(asset_path("objects", "catalog.json"), encoding="utf-8") as f:
        return json.load(f)


def load_object_set(name: str) -> ObjectSet:
    """Load an object set (``"train"`` or ``"novel"``) from ``assets/objects/catalog.json``.

    Raises:
        ValueError: for an unknown name, listing the valid ones.

    """
    sets = _load_catalog()["sets"]
    if name not in sets:
        raise ValueError(f"unknown object set {name!r}; valid sets are {', '.join(sorted(sets))}")
    s = sets[name]
    cups, boxes, objs, beads = s["cups"], s["boxes"], s["place_objects"], s["beads"]
    markers, buttons, books, crates = s["markers"], s["buttons"], s["books"], s["crates"]
    for shape in crates["shapes"]:
        _check_choice("catalog crates", "shapes", shape, CRATE_SHAPES)
    for shape in buttons["cap_shapes"]:
        _check_choice("catalog buttons", "cap_shapes", shape, BUTTON_CAP_SHAPES)
    task_shapes = {
        task: {role: tuple(shapes) for role, shapes in roles.items()}
        for task, roles in s.get("task_shapes", {}).items()
    }
    for roles in task_shapes.values():
        for shapes in roles.values():
            for shape in shapes:
                _check_choice("catalog task_shapes", "shapes", shape, PLACE_OBJECT_SHAPES)
    for shape in cups["shapes"]:
        _check_choice("catalog cups", "shapes", shape, CUP_SHAPES)
    for shape in objs["shapes"]:
        _check_choice("catalog place_objects", "shapes", shape, PLACE_OBJECT_SHAPES)
    return ObjectSet(
        name=name,
        cup_shapes=tuple(cups["shapes"]),
        cup_colors=_palette(cups),
        cup_radius=_pair(cups["radius"]),
        cup_height=_pair(cups["height"]),
        box_colors=_palette(boxes),
        box_size_x=_pair(boxes["size_x"]),
        box_size_y=_pair(boxes["size_y"]),
        box_height=_pair(boxes["height"]),
        place_object_shapes=tuple(objs["shapes"]),
        place_object_colors=_palette(objs),
        place_object_size=_pair(objs["size"]),
        place_object_mass=_pair(objs["mass"]),
        bead_colors=_palette(beads),
        bead_count=(int(beads["count"][0]), int(beads["count"][1])),
        bead_radius=_pair(beads["radius"]),
        marker_colors=_palette(markers),
        marker_radius=_pair(markers["radius"]),
        button_cap_shapes=tuple(buttons["cap_shapes"]),
        button_colors=_palette(buttons),
        button_base_colors=_palette({"colors": buttons["base_colors"]}),
        button_cap_size=_pair(buttons["cap_size"]),
        button_base_size=_pair(buttons["base_size"]),
        button_base_height=_pair(buttons["base_height"]),
        book_colors=_palette(books),
        book_pages_colors=_palette({"colors": books["pages_colors"]}),
        book_length=_pair(books["length"]),
        book_width=_pair(books["width"]),
        book_thickness=_pair(books["thickness"]),
        crate_shapes=tuple(crates["shapes"]),
        crate_colors=_palette(crates),
        crate_length=_pair(crates["length"]),
        crate_width=_pair(crates["width"]),
        crate_height=_pair(crates["height"]),
        crate_mass=_pair(crates["mass"]),
        task_shapes=task_shapes,
    )
