"""Run a policy in an environment and make side-by-side rollout videos.

A rollout video shows, frame by frame, the human demonstration the policy imitates (left)
next to the robot's first-person view (right), with the step and the success flags drawn
on the frames.
"""

from __future__ import annotations

import dataclasses

import cv2
import gymnasium as gym
import numpy as np

from baxter_imitate.policy import Policy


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


def _flags_text(info: dict) -> str:
    keys = [k for k in ("reached", "poured", "dropped", "is_success") if k in info]
    text = "  ".join(f"{k}:{'Y' if info[k] else '-'}" for k in keys)
    if "beads_in_target" in info:
        text += f"  beads:{info['beads_in_target']:.0%}"
    return text


def side_by_side(human: np.ndarray, robot: np.ndarray, info: dict, size: int = 256) -> np.ndarray:
    """One video frame: human demo frame | robot view, with the step and flags drawn."""
    left = cv2.resize(human, (size, size), interpolation=cv2.INTER_NEAREST)
    right = cv2.resize(robot, (size, size), interpolation=cv2.INTER_AREA)
    frame = np.concatenate([left, np.full((size, 4, 3), 255, np.uint8), right], axis=1)
    band = np.zeros((22, frame.shape[1], 3), np.uint8)
    frame = np.concatenate([frame, band], axis=0)
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(frame, "human demo", (4, 14), font, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(
        frame, "robot head camera", (size + 8, 14), font, 0.4, (255, 255, 255), 1, cv2.LINE_AA
    )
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

    if record:
        frames.append(side_by_side(demo[0], robot_view(), info, frame_size))
    steps, done = 0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        steps += 1
        done = terminated or truncated
        infos.append(info)
        if record:
            # the demo plays at its own pace: show the frame at the same fraction of the episode
            t = min(len(demo) - 1, steps * len(demo) // max(1, env.spec.max_episode_steps or 200))
            frames.append(side_by_side(demo[t], robot_view(), info, frame_size))
    return Rollout(infos=infos, frames=frames, steps=steps)
