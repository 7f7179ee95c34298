"""Run a policy in an environment and make side-by-side rollout videos.

A rollout video shows, frame by frame, the human demonstration the policy imitates (left)
next to the robot's first-person view, and, for a policy that exposes one (``subgoal``),
the sub-goal image it is pursuing (right: the paper's Figure 4), with the step and the
success flags drawn on the frames.
"""

from __future__ import annotations

import dataclasses

import cv2
import gymnasium as gym
import numpy as np

from baxter_imitate.policy import Policy
from baxter_imitate.tasks.registry import TASKS, task_info


@dataclasses.dataclass
class Rollout:
    """What one episode produced.

    Attributes:
        infos: the info dict of the reset and of every step (without the human video).
        frames: the side-by-side video frames (empty unless recorded).
        steps: the number of steps taken.

    """

    infos: list
    frames: list
    steps: int

    @property
    def final(self) -> dict:
        """The last step's info (flags are latched, so this is the episode's outcome)."""
        return self.infos[-1]


# every task's flags, in the registry's order, ``is_success`` last (the video's caption)
ALL_FLAGS = (*dict.fromkeys(f for t in TASKS for f in task_info(t).flags), "is_success")


def _flags_text(info: dict) -> str:
    keys = [k for k in ALL_FLAGS if k in info]
    text = "  ".join(f"{k}:{'Y' if info[k] else '-'}" for k in keys)
    if "beads_in_target" in info:
        text += f"  beads:{info['beads_in_target']:.0%}"
    return text


def side_by_side(
    human: np.ndarray,
    robot: np.ndarray,
    info: dict,
    size: int = 256,
    subgoal: np.ndarray | None = None,
) -> np.ndarray:
    """One video frame: human demo | robot view (| imagined sub-goal), step and flags drawn."""
    panels = [
        ("human demo", human, cv2.INTER_NEAREST),
        ("robot head camera", robot, cv2.INTER_AREA),
    ]
    if subgoal is not None:
        panels.append(("imagined sub-goal", subgoal, cv2.INTER_NEAREST))
    gap = np.full((size, 4, 3), 255, np.uint8)
    row = []
    for i, (_, image, interp) in enumerate(panels):
        row += [gap] if i else []
        row.append(cv2.resize(np.ascontiguousarray(image), (size, size), interpolation=interp))
    frame = np.concatenate(row, axis=1)
    band = np.zeros((22, frame.shape[1], 3), np.uint8)
    frame = np.concatenate([frame, band], axis=0)
    font = cv2.FONT_HERSHEY_SIMPLEX
    for i, (title, _, _) in enumerate(panels):
        x = i * (size + 4) + 4
        cv2.putText(frame, title, (x, 14), font, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    text = f"step {info.get('step', 0):3d}  " + _flags_text(info)
    colour = (80, 255, 80) if info.get("is_success") else (255, 255, 255)
    cv2.putText(frame, text, (4, size + 16), font, 0.4, colour, 1, cv2.LINE_AA)
    return frame


def run_episode(
    env: gym.Env,
    policy: Policy,
    seed: int | None = None,
    options: dict | None = None,
    record: bool = False,
    frame_size: int = 256,
) -> Rollout:
    """Reset ``env``, let ``policy`` act until the episode is truncated or terminated."""
    obs, info = env.reset(seed=seed, options=options)
    demo = info.pop("human_demo")
    policy.reset(demo, obs)
    infos, frames = [info], []
    view = env.render if env.unwrapped.render_mode == "rgb_array" else None

    def robot_view():
        return view() if view is not None else obs["pixels"]["head"]

    # a policy that pursues sub-goals gets the third panel from the first frame on (blank
    # until its first sub-goal), so every frame of the video has the same size
    has_subgoal = hasattr(policy, "subgoal")

    def subgoal_panel():
        goal = getattr(policy, "subgoal", None)
        if goal is None and has_subgoal:
            goal = np.zeros_like(demo[0])
        return goal

    if record:
        frames.append(side_by_side(demo[0], robot_view(), info, frame_size, subgoal_panel()))
    steps, done = 0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        steps += 1
        done = terminated or truncated
        infos.append(info)
        if record:
            # a policy that tracks the video says where it is; else show the frame at the
            # same fraction of the episode (the demo plays at its own pace)
            t = getattr(policy, "human_index", None)
            if t is None:
                t = steps * len(demo) // max(1, env.spec.max_episode_steps or 200)
            t = min(len(demo) - 1, int(t))
            frames.append(side_by_side(demo[t], robot_view(), info, frame_size, subgoal_panel()))
    return Rollout(infos=infos, frames=frames, steps=steps)
