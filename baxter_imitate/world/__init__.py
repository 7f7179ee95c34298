"""The simulated world: Baxter, the props, the person, scene composition and rendering.

Layer 1 of the package (nothing here knows about tasks, data or learning):
:mod:`~baxter_imitate.world.robot` (joint names, limits, sites), :mod:`~.kinematics` (IK),
:mod:`~.props` (cups, box, objects, beads), :mod:`~.human` (the demonstrator's body),
:mod:`~.workspace` (where things may be), :mod:`~.dynamics` (the simulation settings each
env version fixes), :mod:`~.scene` (one configuration's MuJoCo
model) and :mod:`~.rendering` (offscreen cameras).
"""
