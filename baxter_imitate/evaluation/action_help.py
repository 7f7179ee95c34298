"""Action-side help any joint-target policy can take: a command lead and a held wrist.

A learned policy's joint targets can be helped on their way to the robot by two things
that need no learning, only the robot's own joint angles and kinematics. They belong to
the evaluation, not to one method, so that a comparison can offer them to every method
and say in every row whether they were used (:class:`ActionHelp`, recorded in the
harness's settings):

* **A command lead** (``command_lead``). A policy whose targets lie ``H`` env steps ahead
  (its :attr:`~baxter_imitate.policy.Policy.target_horizon`: the inverse model reads ``k``
  dataset steps ahead and one env step walks ``human_rate`` of them, so
  ``H = k / human_rate``) is commanded ``lead`` steps' share of the way each step,
  ``q + min(1, lead / H) (target - q)``. In env v1 the set-points slew at Baxter's joint
  speed limits and the servo trails them, so the arm lags goals it is commanded at their
  own pace (lead 1), the slow shoulder more than the fast wrist; on pouring that tilts the
  cup before it stands beside the target. Without a lead the targets are sent as they are.
* **A held wrist** (``hold_wrist``, :class:`~baxter_imitate.world.robot.WristHold`). The
  shoulder and elbow of each target are kept and the three wrist joints re-solved, so the
  hand keeps the orientation it had at ``reset`` (``"orientation"``: placing's experts
  carry the object as grasped) or its approach axis, with the roll about it left to the
  policy (``"approach"``: pouring rolls the cup about that axis). A policy that reads the
  arm from 64 px images sees the wrist least, yet 20 degrees of its pitch move a held
  object 8-10 cm.

:data:`TASK_HELP` is each task's help (``--action-help task``); its values were chosen with
the hierarchy (the results page has the figures). :class:`HelpedPolicy` applies an
:class:`ActionHelp` to any :class:`~baxter_imitate.policy.Policy`; with neither part it is
not built (:func:`with_help` returns the policy itself), so the default changes nothing.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter_imitate.policy import Policy

HOLD_WRIST_MODES = ("off", "orientation", "approach")


@dataclasses.dataclass(frozen=True)
class ActionHelp:
    """What is done to a policy's joint targets before they are sent (see the module doc).

    Attributes:
        hold_wrist: ``"off"``, ``"orientation"`` or ``"approach"``.
        command_lead: env steps' share of the way to the target commanded each step
            (``None``: the targets as they are).

    """

    hold_wrist: str = "off"
    command_lead: float | None = None

    def __post_init__(self) -> None:
        if self.hold_wrist not in HOLD_WRIST_MODES:
            raise ValueError(
                f"hold_wrist must be one of {', '.join(HOLD_WRIST_MODES)}, got {self.hold_wrist!r}"
            )
        if self.command_lead is not None and not float(self.command_lead) > 0:
            raise ValueError(
                f"command_lead must be > 0 env steps (or None: send the targets as they are), "
                f"got {self.command_lead}"
            )

    @property
    def active(self) -> bool:
        """Whether it changes any action."""
        return self.hold_wrist != "off" or self.command_lead is not None

    def label(self) -> str:
        """How a table row names it: ``none``, or e.g. ``lead 2.5 + wrist approach``."""
        parts = []
        if self.command_lead is not None:
            parts.append(f"lead {self.command_lead:g}")
        if self.hold_wrist != "off":
            parts.append(f"wrist {self.hold_wrist}")
        return " + ".join(parts) or "none"


# The help each task is offered with ``--action-help task``. Pouring: the approach axis held
# (the roll is the pour) and a lead of 2.5 steps; placing: the whole orientation held, lead 1.
TASK_HELP = {
    "pour": ActionHelp(hold_wrist="approach", command_lead=2.5),
    "place": ActionHelp(hold_wrist="orientation", command_lead=1.0),
}
NO_HELP = ActionHelp()
HELP_CHOICES = ("none", "task")


def help_for(name: str, task: str) -> ActionHelp:
    """The :class:`ActionHelp` ``"none"`` or ``"task"`` (:data:`TASK_HELP`) names for a task.

    Raises:
        ValueError: for another name, or a task without help.

    """
    if name == "none":
        return NO_HELP
    if name != "task":
        raise ValueError(f"action help must be one of {', '.join(HELP_CHOICES)}, got {name!r}")
    if task not in TASK_HELP:
        raise ValueError(
            f"no action help is tuned for task {task!r} (only for {sorted(TASK_HELP)}): use "
            "--action-help none, or set --hold-wrist and --command-lead yourself"
        )
    return TASK_HELP[task]


def step_share(horizon: float, lead: float) -> float:
    """The part of the way to a target ``horizon`` env steps ahead commanded per step.

    One env step's share is ``1 / horizon``; ``lead`` steps' share is commanded, at most
    the whole way.
    """
    return min(1.0, float(lead) / float(horizon))


class HelpedPolicy(Policy):
    """A policy whose joint targets get an :class:`ActionHelp` (see the module docstring).

    Everything else (``subgoal``, ``human_index``, ``name``, ...) is the wrapped policy's,
    and ``reset`` passes its keyword arguments on (the hierarchy's ``perfect_goals``).

    Args:
        policy: any :class:`~baxter_imitate.policy.Policy` that sends 14 absolute joint
            targets (a privileged expert is refused: it needs no help, and a row that
            gave it some would no longer be the ceiling).
        help: what to do to its targets.

    """

    def __init__(self, policy: Policy, help: ActionHelp) -> None:  # noqa: A002
        if getattr(policy, "privileged", False):
            raise ValueError(
                f"action help is for learned policies; {getattr(policy, 'name', policy)!r} is "
                "privileged (it plans from the simulator): evaluate it without help"
            )
        self.policy = policy
        self.help = help
        self.wrist_hold = None
        if help.hold_wrist != "off":
            from baxter_imitate.world.robot import WristHold

            self.wrist_hold = WristHold(free_roll=help.hold_wrist == "approach")

    # the Policy class's own attributes would shadow the wrapped policy's
    name = property(lambda self: self.policy.name)
    target_horizon = property(lambda self: getattr(self.policy, "target_horizon", 1.0))

    def __getattr__(self, name: str):
        # only reached for attributes this wrapper lacks: the wrapped policy's own
        if name == "policy":  # not set yet (unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.policy, name)

    @property
    def step_fraction(self) -> float:
        """The share of the way to the target commanded each step (1 without a lead)."""
        if self.help.command_lead is None:
            return 1.0
        return step_share(self.target_horizon, self.help.command_lead)

    def reset(self, human_demo: np.ndarray, observation: dict, **kwargs) -> None:
        """Reset the wrapped policy; hold the hands as they are in ``observation``."""
        self.policy.reset(human_demo, observation, **kwargs)
        if self.wrist_hold is not None:
            self.wrist_hold.reset(observation["agent_pos"])

    def act(self, observation: dict) -> np.ndarray:
        """The wrapped policy's action with the lead and the wrist hold applied."""
        action = np.array(self.policy.act(observation), dtype=np.float32)
        if self.help.command_lead is not None:  # else the targets stay exactly as sent
            joints = np.asarray(observation["agent_pos"], np.float32)[:14]
            action[:14] = joints + self.step_fraction * (action[:14] - joints)
        if self.wrist_hold is not None:
            action[:14] = self.wrist_hold(action[:14])
        return action


def with_help(policy: Policy, help: ActionHelp) -> Policy:  # noqa: A002
    """``policy`` with ``help`` applied (itself when the help changes nothing)."""
    return HelpedPolicy(policy, help) if help.active else policy
