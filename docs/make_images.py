"""Render the documentation's pictures with the package's own code: run it again to refresh them.

* ``docs/images/front.png``: one frame of a rollout video of the shipped pouring hierarchy
  (the person's video | the robot's head view | the imagined sub-goal, the paper's Figure 4),
  what ``baxter-imitate demo --policy hierarchy --checkpoint shipped:...`` writes as an MP4.
* ``docs/images/tasks.png``: the README's gallery (:func:`baxter_imitate.sheet.gallery_sheet`):
  every task's first-person start view and the person mid-task.
* ``docs/images/envs/<task>.png``: a task's contact sheet (``baxter-imitate sheet``): both
  cameras, the robot acting and the person acting. The environment pages show it when it
  exists; a task without one gets a line saying how to make it.

    python docs/make_images.py                 # every picture
    python docs/make_images.py --tasks pour    # one task's sheet (no front picture)

The pictures are committed (a few hundred KB in all), so building the site renders nothing.
"""

from __future__ import annotations

import argparse
from pathlib import Path

IMAGES = Path(__file__).resolve().parent / "images"
FRONT_WEIGHTS = "shipped:hierarchy-pour-cpu"


def front_picture(out: Path, step: int = 60, seed: int = 0, size: int = 200) -> Path:
    """One frame (after ``step`` env steps) of the shipped pouring hierarchy's rollout video."""
    import gymnasium as gym
    from baxter_imitate.envs import LATEST_IDS

    import baxter_imitate
    from baxter_imitate import sheet
    from baxter_imitate.evaluation.action_help import help_for, with_help
    from baxter_imitate.evaluation.registry import make_policy
    from baxter_imitate.evaluation.rollout import run_episode

    gym.register_envs(baxter_imitate)
    env = gym.make(
        LATEST_IDS["pour"],
        object_set="novel",
        image_size=128,  # the person's video at 128 px; the policy resizes to its models' 64
        render_mode="rgb_array",
        max_episode_steps=step,
    )
    try:
        policy = with_help(make_policy("hierarchy", env, [FRONT_WEIGHTS]), help_for("task", "pour"))
        rollout = run_episode(env, policy, seed=seed, record=True, frame_size=size)
    finally:
        env.close()
    sheet.write_png(out, rollout.frames[-1])
    return out


def task_picture(task: str, out: Path, seed: int = 0, size: int = 160) -> Path:
    """A task's contact sheet: head and third-person views, the robot and the person acting."""
    from baxter_imitate import sheet

    sheet.write_png(out, sheet.scene_sheet(task=task, seed=seed, size=size))
    return out


def gallery(folder: Path) -> Path:
    """The README's picture of every task (:func:`baxter_imitate.sheet.gallery_sheet`)."""
    from baxter_imitate import sheet

    out = folder / "tasks.png"
    sheet.write_png(out, sheet.gallery_sheet())
    return out


def main(argv=None) -> int:
    """Write the pictures asked for and print their paths."""
    from baxter_imitate.envs import LATEST_IDS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=None, help="only these tasks' sheets")
    args = parser.parse_args(argv)
    written = [] if args.tasks else [front_picture(IMAGES / "front.png"), gallery(IMAGES)]
    for task in args.tasks or sorted(LATEST_IDS):
        written.append(task_picture(task, IMAGES / "envs" / f"{task}.png"))
    for path in written:
        print(f"wrote {path} ({path.stat().st_size // 1024} KB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
