"""The table-top workspace as named data: where the table, objects and the human are.

World frame: z up, floor at z = 0, Baxter's ``base`` frame above the origin facing +x.
The table stands in front of the robot; the human stands across it, facing the robot.
Every randomised placement samples from the regions below through a caller's
``numpy.random.Generator`` (see :class:`Region`), never from global state.
"""

from __future__ import annotations

import dataclasses

import numpy as np

# Baxter's base frame is 0.93 m above the floor, so the arm mounts are about 1.05 m high
# (baxter.md: "the arm mounts are about 1 m above the floor in the usual set-up").
ROBOT_BASE_HEIGHT = 0.93

TABLE_TOP_Z = 0.75
TABLE_CENTER_XY = (0.70, 0.0)
TABLE_HALF_EXTENT_XY = (0.30, 0.65)  # x from 0.40 to 1.00 m, y from -0.65 to 0.65 m
TABLE_THICKNESS = 0.04
TABLE_RGBA = (0.55, 0.40, 0.26, 1.0)

# The human stands across the table, facing -x (toward the robot), as close as the thighs
# allow: their front, 0.08 m ahead of the root at the tallest stature (1.90 m), just clears
# the table edge at x = 1.00.
HUMAN_STANCE_XY = (1.09, 0.0)


@dataclasses.dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle on the table top (metres, world frame)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def __post_init__(self) -> None:
        if not (self.x_min < self.x_max and self.y_min < self.y_max):
            raise ValueError(f"empty region {self}")

    def sample(self, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
        """Draw a uniform (x, y) at least ``margin`` inside the region."""
        lo = np.array([self.x_min + margin, self.y_min + margin])
        hi = np.array([self.x_max - margin, self.y_max - margin])
        if np.any(lo >= hi):
            raise ValueError(f"margin {margin} leaves nothing of {self}")
        return rng.uniform(lo, hi)

    def contains(self, xy, margin: float = 0.0) -> bool:
        """Whether (x, y) lies at least ``margin`` inside the region."""
        x, y = float(xy[0]), float(xy[1])
        return (
            self.x_min + margin <= x <= self.x_max - margin
            and self.y_min + margin <= y <= self.y_max - margin
        )


# Where objects may be placed: the part of the table both Baxter arms (with a horizontal,
# forward-pointing gripper) and the human across the table reach comfortably.
OBJECT_REGION = Region(x_min=0.58, x_max=0.86, y_min=-0.36, y_max=0.36)

# Per acting arm: the half of OBJECT_REGION on that arm's side (the robot uses the arm on
# the objects' side, as a person would). A 4 cm band around y = 0 is left to neither so
# the choice of arm is never ambiguous.
ARM_REGIONS = {
    "left": Region(x_min=0.58, x_max=0.86, y_min=0.02, y_max=0.36),
    "right": Region(x_min=0.58, x_max=0.86, y_min=-0.36, y_max=-0.02),
}

# Minimum clearance (metres) between the footprints of two objects at reset.
OBJECT_CLEARANCE = 0.06

# Where each arm's shoulder (s0 axis) stands, in the world (x, y): the arm mount of the
# baxter.md table (0.024645, +-0.219645) plus the s0 offset 0.055695 turned by +-45 deg.
SHOULDER_XY = {"left": (0.0640, 0.2590), "right": (0.0640, -0.2590)}

# The target's footprint must stay this far from the segment shoulder -> source, so the
# arm that holds the source at the start does not rest on the target.
ARM_PATH_CLEARANCE = 0.06
