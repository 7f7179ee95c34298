"""Policies by name: the built-in ones, the learned ones, and ``module:Class`` plug-ins.

:func:`make_policy` builds a policy for an environment from a name, checkpoint files and
keyword options, in the process that will run it (each evaluation worker builds its own):

* ``expert``: the privileged scripted oracle (reads the simulator).
* ``hold_still``: holds the start pose (the floor).
* ``hierarchy``: the paper's goal generator + inverse model, from a ``goal_generator`` and
  an ``inverse_model`` checkpoint (given in any order: checkpoints say what they are);
  options ``human_rate``, ``replan_every``.
* ``package.module:Class``: any :class:`~baxter_imitate.policy.Policy` subclass, built as
  ``Class(**options)``, with ``checkpoint=PATH`` added when one checkpoint is given.
"""

from __future__ import annotations

import importlib

from baxter_imitate.policy import HoldStill, Policy



def _expert(env, checkpoints, options):
    from baxter_imitate.tasks.experts.robot import ScriptedRobotExpert

    return ScriptedRobotExpert(env.unwrapped)


def _hold_still(env, checkpoints, options):
    return HoldStill()


def _hierarchy(env, checkpoints, options):
    from baxter_imitate.learning.checkpoint import load_checkpoint
    from baxter_imitate.policies.hierarchy import HierarchicalPolicy

    by_kind = {}
    for path in checkpoints:
        by_kind[load_checkpoint(path).kind] = str(path)
    missing = {"goal_generator", "inverse_model"} - set(by_kind)
    if "inverse_model" in missing or ("goal_generator" in missing and not options.get("oracle")):
        raise ValueError(
            "the hierarchy needs a goal_generator and an inverse_model checkpoint "
            f"(--checkpoint twice); got {sorted(by_kind) or 'none'}"
        )
    options = {k: v for k, v in options.items() if k != "oracle"}
    options.setdefault("task", env.unwrapped.task)
    return HierarchicalPolicy.from_checkpoints(
        by_kind.get("goal_generator"), by_kind["inverse_model"], **options
    )


# Built-in policy name -> "module:factory"; a factory is ``f(env, checkpoints, options)``
# and returns the Policy. Learned policies register here as they land.
BUILTIN = {
    "expert": f"{__name__}:_expert",
    "hold_still": f"{__name__}:_hold_still",
    "hierarchy": f"{__name__}:_hierarchy",
}


def _factory(spec: str):
    module_name, attr = spec.split(":")
    return getattr(importlib.import_module(module_name), attr)


def make_policy(name: str, env, checkpoints=(), options: dict | None = None) -> Policy:
    """Build the policy ``name`` for ``env`` (see the module docstring).

    Raises:
        ValueError: for an unknown name, a class that is not a Policy or lacks a method,
            a module that fails to import, or checkpoints the policy cannot use.

    """
    options = dict(options or {})
    checkpoints = [str(c) for c in checkpoints]
    if name in BUILTIN:
        return _factory(BUILTIN[name])(env, checkpoints, options)
    if ":" not in name:
        raise ValueError(
            f"unknown policy {name!r}: the built-in policies are {', '.join(BUILTIN)}; a "
            "policy of your own is given as package.module:Class"
        )
    module_name, class_name = name.split(":", 1)
    try:
        module = importlib.import_module(module_name)
    except Exception as err:
        raise ValueError(f"policy {name!r}: importing {module_name} failed ({err})") from err
    cls = getattr(module, class_name, None)
    if cls is None:
        raise ValueError(f"policy {name!r}: {module_name} has no {class_name}")
    if not (isinstance(cls, type) and issubclass(cls, Policy)):
        raise ValueError(f"policy {name!r} is not a baxter_imitate.policy.Policy subclass")
    abstract = sorted(getattr(cls, "__abstractmethods__", ()))
    if abstract:
        raise ValueError(f"policy {name!r} does not implement {', '.join(abstract)}")
    if len(checkpoints) > 1:
        raise ValueError(f"policy {name!r} takes at most one --checkpoint")
    if checkpoints:
        options["checkpoint"] = checkpoints[0]
    return cls(**options)
