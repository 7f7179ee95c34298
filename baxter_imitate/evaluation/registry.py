"""Policies by name: built-in, learned, installed through entry points, or ``module:Class``.

:func:`make_policy` builds a policy for an environment from a name, checkpoint files and
keyword options, in the process that will run it (each evaluation worker builds its own).
A name is looked up in this order:

1. :data:`BUILTIN`, the built-in names (``baxter-imitate policies`` lists them all):

   * ``expert``: the privileged scripted oracle (reads the simulator).
   * ``hold_still``: holds the start pose (the floor).
   * ``hierarchy``: the paper's goal generator + inverse model, from a ``goal_generator``
     and an ``inverse_model`` checkpoint (given in any order: checkpoints say what they
     are), and optionally a ``gripper_cue`` checkpoint whose commands, read from the human
     video, replace the inverse model's; options ``human_rate``, ``replan_every``...
   * each learned policy and baseline, as it lands.

2. An entry point of the group :data:`ENTRY_POINT_GROUP` (``baxter_imitate.policies``)
   that an installed package declares in its ``pyproject.toml``::

       [project.entry-points."baxter_imitate.policies"]
       mypolicy = "mypkg.module:MyPolicy"

   A built-in name wins over an entry point of the same name (:func:`available_policies`
   reports the clash); such an entry point stays reachable as its ``module:Class``.
3. ``package.module:Class``: any importable class.

A class (from an entry point or a path) must be a :class:`~baxter_imitate.policy.Policy`
subclass that implements ``reset`` and ``act``; it is built as ``Class(**options)``, with
``checkpoint=PATH`` added when one checkpoint is given. Every refusal is a
:class:`ValueError` whose message names the policy and what was wrong.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import os
import sys

from baxter_imitate.policy import HoldStill, Policy

ENTRY_POINT_GROUP = "baxter_imitate.policies"


def _expert(env, checkpoints, options):
    """The privileged scripted oracle: plans the task from the simulator's state."""
    from baxter_imitate.tasks.experts.robot import ScriptedRobotExpert

    return ScriptedRobotExpert(env.unwrapped)


def _hold_still(env, checkpoints, options):
    """Holds the start pose and grip: the floor of every table."""
    return HoldStill()


def _hierarchy(env, checkpoints, options):
    """The paper's goal generator + inverse model (a checkpoint of each; a gripper cue's too)."""
    from baxter_imitate.learning.checkpoint import load_checkpoint
    from baxter_imitate.policies.hierarchy import HierarchicalPolicy

    by_kind: dict[str, list[str]] = {}
    for path in checkpoints:
        kind = load_checkpoint(path).kind
        # a CycleGAN translates h_t+k into the sub-goal: it fills the goal generator's slot
        by_kind.setdefault("goal_generator" if kind == "cycle_gan" else kind, []).append(str(path))
    for kind in ("goal_generator", "inverse_model", "gripper_cue"):
        if len(by_kind.get(kind, [])) > 1:
            raise ValueError(
                f"the hierarchy takes one {kind} checkpoint; got {len(by_kind[kind])}: "
                f"{', '.join(by_kind[kind])}"
            )
    if "oracle" in options:  # perfect goals are a dataset demo's robot video: no env has one
        raise ValueError(
            "the hierarchy with perfect goals runs on a dataset's test demos, not on protocol "
            "episodes: use benchmarks/closed_loop.py --oracle-data FILE"
        )
    if {"goal_generator", "inverse_model"} - set(by_kind):
        raise ValueError(
            "the hierarchy needs a goal_generator and an inverse_model checkpoint "
            f"(--checkpoint twice); got {sorted(by_kind) or 'none'}"
        )
    unknown = set(by_kind) - {"goal_generator", "inverse_model", "gripper_cue"}
    if unknown:
        raise ValueError(
            f"the hierarchy takes goal_generator, inverse_model and gripper_cue checkpoints; "
            f"got a {sorted(unknown)[0]} checkpoint"
        )
    options.setdefault("task", env.unwrapped.task)
    return HierarchicalPolicy.from_checkpoints(
        by_kind["goal_generator"][0],
        by_kind["inverse_model"][0],
        gripper_cue=by_kind.get("gripper_cue", [None])[0],
        **options,
    )


def one_checkpoint(policy: str, env, checkpoints, options, what: str) -> tuple[str, dict]:
    """The one checkpoint of a single-checkpoint policy, and its options with the env's task.

    Every learned built-in's factory starts here; ``what`` names what the file must be.

    Raises:
        ValueError: unless exactly one checkpoint is given.

    """
    if len(checkpoints) != 1:
        raise ValueError(
            f"the {policy} policy takes one {what} (one --checkpoint); got {len(checkpoints)}"
        )
    options = dict(options)
    options.setdefault("task", env.unwrapped.task)
    return str(checkpoints[0]), options


# Built-in policy name -> "module:factory"; a factory is ``f(env, checkpoints, options)``
# and returns the Policy. Learned policies register here as they land.
BUILTIN = {
    "expert": f"{__name__}:_expert",
    "hold_still": f"{__name__}:_hold_still",
    "hierarchy": f"{__name__}:_hierarchy",
    "end_to_end": "baxter_imitate.policies.end_to_end:policy_factory",
    "nearest": "baxter_imitate.policies.nearest:policy_factory",
    "daml": "baxter_imitate.policies.daml:make_policy",
}


def _factory(spec: str):
    module_name, attr = spec.split(":")
    return getattr(importlib.import_module(module_name), attr)


def _summary(obj) -> str:
    """The first line of an object's own docstring (a class's is not inherited)."""
    doc = (getattr(obj, "__doc__", None) or "").strip()
    return doc.splitlines()[0].strip().replace("``", "`") if doc else ""  # reST to plain


@dataclasses.dataclass(frozen=True)
class PolicyInfo:
    """A policy name :func:`make_policy` resolves, as ``baxter-imitate policies`` lists it.

    Attributes:
        name: what ``--policy`` takes.
        source: ``"built-in"``, or ``"entry point (DIST VERSION)"`` for an installed package's.
        target: the ``module:attr`` it loads (a factory for built-ins, a class otherwise).
        description: the first line of that object's docstring.
        problem: why the name cannot be used as listed (``None`` when it can): a failing
            import, a class that is not a usable Policy, or a name clash.

    """

    name: str
    source: str
    target: str
    description: str
    problem: str | None = None


def _entry_points() -> list:
    """The installed entry points of :data:`ENTRY_POINT_GROUP`, each (name, value) once."""
    found, seen = [], set()
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        if (ep.name, ep.value) not in seen:  # a package visible twice on sys.path
            seen.add((ep.name, ep.value))
            found.append(ep)
    return found


def _dist_label(ep) -> str:
    dist = getattr(ep, "dist", None)
    return f"{dist.name} {dist.version}" if dist is not None else "an unnamed distribution"


def _load_entry_point(ep):
    """The object an entry point names; a failure is a ValueError naming the entry point."""
    try:
        return ep.load()
    except Exception as err:  # an entry point may fail in any way its package can
        raise ValueError(
            f"policy {ep.name!r}: the entry point `{ep.name} = {ep.value}` (group "
            f"{ENTRY_POINT_GROUP}, from {_dist_label(ep)}) failed to load: "
            f"{type(err).__name__}: {err}"
        ) from err


def _check_policy_class(label: str, cls) -> None:
    """Refuse what is not a Policy subclass implementing every abstract method."""
    if not (isinstance(cls, type) and issubclass(cls, Policy)):
        raise ValueError(
            f"policy {label!r} is not a baxter_imitate.policy.Policy subclass (got "
            f"{type(cls).__name__} {getattr(cls, '__name__', cls)!r}): subclass Policy and "
            "implement reset(human_demo, observation) and act(observation)"
        )
    abstract = sorted(getattr(cls, "__abstractmethods__", ()))
    if abstract:
        raise ValueError(
            f"policy {label!r} does not implement {', '.join(abstract)}: a Policy needs "
            "reset(human_demo, observation) and act(observation)"
        )


def _import_class(name: str):
    module_name, class_name = name.split(":", 1)
    # as `python -m` does, a module in the current folder is found (a console script's
    # sys.path lacks it), but after the installed packages, so it shadows none of them
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except Exception as err:  # a plug-in's module may fail in any way its code can
        raise ValueError(
            f"policy {name!r}: importing {module_name} failed ({type(err).__name__}: {err}); "
            "the module is looked for on sys.path, then in the current folder"
        ) from err
    cls = getattr(module, class_name, None)
    if cls is None:
        raise ValueError(f"policy {name!r}: {module_name} has no {class_name}")
    return cls


def available_policies() -> list[PolicyInfo]:
    """Every policy name :func:`make_policy` knows: the built-ins, then installed entry points.

    Loading is tried for each (so the descriptions are the docstrings' first lines); a
    failure is reported in :attr:`PolicyInfo.problem`, never raised. Entry points that clash
    with a built-in or with each other are reported too.
    """
    found = []
    for name, spec in BUILTIN.items():
        try:
            description, problem = _summary(_factory(spec)), None
        except Exception as err:  # a broken built-in is listed, not fatal to the listing
            description, problem = "", f"cannot be loaded: {type(err).__name__}: {err}"
        found.append(PolicyInfo(name, "built-in", spec, description, problem))
    points = _entry_points()
    for ep in points:
        description, problem = "", None
        try:
            target = _load_entry_point(ep)
            _check_policy_class(ep.name, target)
            description = _summary(target)
        except ValueError as err:
            problem = str(err)
        others = [o for o in points if o.name == ep.name and o is not ep]
        if ep.name in BUILTIN:
            problem = (
                f"shadowed by the built-in {ep.name!r} (built-ins win): rename the entry "
                f"point, or pass --policy {ep.value}"
            )
        elif others:
            problem = (
                f"the name is also declared by {', '.join(_dist_label(o) for o in others)}: "
                f"pass --policy {ep.value}"
            )
        found.append(
            PolicyInfo(ep.name, f"entry point ({_dist_label(ep)})", ep.value, description, problem)
        )
    return found


def resolve_policy(name: str):
    """What ``name`` names, loaded and checked but not built: a built-in's factory or a class.

    :func:`make_policy` goes through it; the harness calls it before it writes anything, so a
    wrong name fails at once.

    Raises:
        ValueError: for an unknown or ambiguous name, an entry point or module that fails
            to load, or a class that is not a Policy or lacks a method.

    """
    if name in BUILTIN:
        return _factory(BUILTIN[name])
    if ":" in name:
        cls = _import_class(name)
    else:
        matches = [ep for ep in _entry_points() if ep.name == name]
        if not matches:
            installed = sorted({ep.name for ep in _entry_points()})
            raise ValueError(
                f"unknown policy {name!r}: the built-in policies are {', '.join(BUILTIN)}"
                + (f"; installed entry points: {', '.join(installed)}" if installed else "")
                + "; a policy of your own is given as package.module:Class or declared in "
                f"the entry point group {ENTRY_POINT_GROUP} (`baxter-imitate policies` "
                "lists what is found)"
            )
        if len(matches) > 1:
            raise ValueError(
                f"policy {name!r} is declared by several installed packages ("
                + "; ".join(f"{ep.value} from {_dist_label(ep)}" for ep in matches)
                + "): pass the one you mean as --policy package.module:Class"
            )
        cls = _load_entry_point(matches[0])
    _check_policy_class(name, cls)
    return cls


def make_policy(name: str, env, checkpoints=(), options: dict | None = None) -> Policy:
    """Build the policy ``name`` for ``env`` (see the module docstring for the names).

    Raises:
        ValueError: what :func:`resolve_policy` raises, and for options the class does not
            take or checkpoints the policy cannot use.

    """
    from baxter_imitate.learning.shipped import expand_checkpoints

    options = dict(options or {})
    checkpoints = expand_checkpoints(checkpoints)  # shipped:<name> -> its files
    target = resolve_policy(name)
    if name in BUILTIN:
        return target(env, checkpoints, options)
    if len(checkpoints) > 1:
        raise ValueError(f"policy {name!r} takes at most one --checkpoint")
    if checkpoints:
        options["checkpoint"] = checkpoints[0]
    try:
        return target(**options)
    except TypeError as err:  # most often an option the class does not take
        raise ValueError(
            f"policy {name!r} could not be built as {target.__name__}(**{options!r}): {err}"
        ) from err


# ---------------------------------------------------------------------------- CLI
def _cmd_policies(args) -> int:
    import json

    found = available_policies()
    if args.json:
        print(json.dumps([dataclasses.asdict(p) for p in found], indent=1))
        return 0
    width = max(len("name"), *(len(p.name) for p in found))
    source_width = max(len("source"), *(len(p.source) for p in found))
    rows = [("name", "source", "description")]
    rows += [(p.name, p.source, p.description) for p in found]
    for name, source, description in rows:
        print(f"{name:<{width}}  {source:<{source_width}}  {description}")
    for p in found:
        if p.problem:
            print(f"! {p.name} ({p.source}): {p.problem}")
    return 0


def add_cli(subparsers) -> None:
    """Register ``policies`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "policies", help="list the policy names --policy takes (built-in and entry points)"
    )
    p.add_argument("--json", action="store_true", help="print the list as JSON")
    p.set_defaults(func=_cmd_policies)
