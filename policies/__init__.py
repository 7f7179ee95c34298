"""Learned policies, their models and the baselines (installed as ``baxter_imitate.policies``).

Each model module defines a configuration dataclass with ``paper`` and ``cpu`` presets
(``preset(name, **overrides)``) and a :class:`~baxter_imitate.learning.model.TrainableModel`;
:data:`TRAINABLE` names the ones ``baxter-imitate train`` knows.
"""

from __future__ import annotations

import importlib

# CLI name -> "module:Class" (modules are imported on demand: torch models are heavy)
TRAINABLE = {
    "goal-generator": "baxter_imitate.policies.goal_generator:GoalGenerator",
    "inverse-model": "baxter_imitate.policies.inverse_model:InverseModel",
    "end-to-end": "baxter_imitate.policies.end_to_end:EndToEnd",
    "daml": "baxter_imitate.policies.daml:DAML",
    "cycle-gan": "baxter_imitate.policies.cycle_gan:CycleGAN",
    "gripper-cue": "baxter_imitate.policies.gripper_cue:GripperCue",
}


def trainable(name: str):
    """The model class and the ``preset`` function of a :data:`TRAINABLE` name."""
    if name not in TRAINABLE:
        raise ValueError(f"no trainable model {name!r}; the models are {sorted(TRAINABLE)}")
    module_name, class_name = TRAINABLE[name].split(":")
    module = importlib.import_module(module_name)
    return getattr(module, class_name), module.preset
