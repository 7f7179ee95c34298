"""The policy interface every baseline, learned model and scripted expert implements.

A policy imitates one third-person human video: :meth:`Policy.reset` hands it the video and
the first observation of an episode, :meth:`Policy.act` maps each observation to an action
(14 absolute joint targets in radians, then left/right gripper commands in [0, 1]; see
:mod:`baxter_imitate.tasks.sim`). Policies that read more than a real robot could (the task
configuration, the simulator state) set ``privileged = True`` so benchmark tables can mark
them as oracles.
"""

from __future__ import annotations

import abc

import numpy as np


class Policy(abc.ABC):
    """Maps (human demo, robot observations) to joint-target actions.

    Attributes:
        name: a short name for tables and file names.
        privileged: whether the policy reads information a real robot would not have.
        target_horizon: how many env steps ahead its joint targets lie (1: the next step's
            pose). The evaluation's command lead is measured against it
            (:mod:`baxter_imitate.evaluation.action_help`); a policy whose targets lie
            further ahead sets it.

    """

    name: str = "policy"
    privileged: bool = False
    target_horizon: float = 1.0

    @abc.abstractmethod
    def reset(self, human_demo: np.ndarray, observation: dict) -> None:
        """Start an episode: ``human_demo`` is the TxHxWx3 uint8 video to imitate."""

    @abc.abstractmethod
    def act(self, observation: dict) -> np.ndarray:
        """Return the float32[16] action for the current observation."""


class HoldStill(Policy):
    """Holds the start pose and grip: the floor of every benchmark table."""

    name = "hold_still"

    def reset(self, human_demo: np.ndarray, observation: dict) -> None:
        """Remember the start posture as joint targets, the grippers as they are."""
        self.start = np.asarray(observation["agent_pos"], np.float32).copy()
        # agent_pos ends with openings; a hand holding something must keep closing
        self.start[14:] = np.where(self.start[14:] < 0.99, 0.0, 1.0)

    def act(self, observation: dict) -> np.ndarray:
        """The start posture, every step."""
        return self.start.copy()
