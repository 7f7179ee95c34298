"""Collision classes shared by every model file and builder.

MuJoCo collides two geoms when ``(contype1 & conaffinity2) or (contype2 & conaffinity1)``.
Beads (the pouring "liquid") are the physics cost of the pouring task, so they touch
only containers and the table/floor: never each other, the robot or the human.
"""

SOLID_BIT = 1
BEAD_BIT = 2

# (contype, conaffinity) pairs.
SOLID = (SOLID_BIT, SOLID_BIT)  # robot links, fingers, objects to place
CONTAINER = (SOLID_BIT, SOLID_BIT | BEAD_BIT)  # cups, box, table, floor: also catch beads
BEAD = (BEAD_BIT, 0)  # collides with containers only
NONE = (0, 0)  # visual geoms and the kinematic human

# Geom groups, as in mujoco_menagerie: visual and collision geoms are kept apart.
VISUAL_GROUP = 2
COLLISION_GROUP = 3
