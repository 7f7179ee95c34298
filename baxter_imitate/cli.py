"""The ``baxter-imitate`` command line.

Subcommands:

* ``sheet``: render a PNG contact sheet of a sampled scene from both cameras, with the
  robot acting and with the human acting.
* ``demo``: run a policy (the scripted expert by default, or any ``--policy`` with its
  ``--checkpoint``) on one episode and write a side-by-side MP4 (the human demonstration |
  the robot's first-person view | the policy's imagined sub-goal when it has one, with the
  success flags drawn).
* ``doctor``: check headless rendering; print the backend, versions and a frame's checksum.
* ``generate``: write the paired human/robot dataset of a task
  (see :mod:`baxter_imitate.data.dataset`).
* ``dataset info`` / ``dataset show``: describe a dataset file; draw a demo's contact sheet.
* ``train MODEL`` (``goal-generator``, ``inverse-model``, ``gripper-cue`` and the
  baselines'): train a model on a dataset file (see :mod:`baxter_imitate.learning.trainer`).
* ``eval``: score a policy on the evaluation protocol's episodes
  (see :mod:`baxter_imitate.evaluation.runner`).
* ``policies``: list the policy names ``eval --policy`` takes: built-in ones and those
  installed packages declare (see :mod:`baxter_imitate.evaluation.registry`).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from baxter_imitate.tasks.registry import TASKS

# OpenMP's default busy-waiting makes torch with 2 threads about 10 times slower than with
# one on a loaded 2-core machine (measured); it must be set before torch starts. A value the
# user set wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def _cmd_sheet(args: argparse.Namespace) -> int:
    from baxter_imitate import sheet

    image = sheet.scene_sheet(
        task=args.task, seed=args.seed, object_set=args.object_set, size=args.size
    )
    sheet.write_png(args.out, image)
    print(f"wrote {args.out} ({image.shape[1]}x{image.shape[0]})")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    import gymnasium as gym

    import baxter_imitate
    from baxter_imitate.arguments import parse_key_value
    from baxter_imitate.evaluation.registry import make_policy
    from baxter_imitate.evaluation.rollout import run_episode
    from baxter_imitate.evaluation.video import write_mp4

    gym.register_envs(baxter_imitate)
    from baxter_imitate.envs import LATEST_IDS

    env_id = LATEST_IDS[args.task]
    options = dict(parse_key_value(o) for o in args.policy_arg)
    limit = {} if args.max_steps is None else {"max_episode_steps": args.max_steps}
    env = gym.make(
        env_id,
        object_set=args.object_set,
        image_size=args.image_size,
        render_mode="rgb_array",
        **limit,
    )
    try:
        policy = make_policy(args.policy, env, args.checkpoint, options)
        rollout = run_episode(env, policy, seed=args.seed, record=True, frame_size=args.size)
    finally:
        env.close()
    frames = write_mp4(args.out, rollout.frames, fps=10)
    final = rollout.final
    flags = ", ".join(f"{k}={final[k]}" for k in final if k != "step")
    print(f"wrote {args.out} ({frames} frames); {flags}")
    return 0


def _cmd_doctor(args: argparse.Namespace) -> int:
    from baxter_imitate import doctor

    return doctor.run(size=args.size)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``baxter-imitate`` command."""
    parser = argparse.ArgumentParser(
        prog="baxter-imitate",
        description="Third-person visual imitation on a simulated Baxter.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    def episode_parser(name: str, help_text: str, size_help: str, out: str):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("--task", choices=TASKS, default="pour")
        p.add_argument("--seed", type=int, default=0)
        p.add_argument("--object-set", choices=("train", "novel"), default="train")
        p.add_argument("--size", type=int, default=256, help=size_help)
        p.add_argument("--out", type=Path, default=Path(out))
        return p

    p = episode_parser(
        "sheet",
        "render a contact sheet of a sampled scene to a PNG",
        "side of each view",
        "scene.png",
    )
    p.set_defaults(func=_cmd_sheet)
    p = episode_parser(
        "demo",
        "run a policy (default: the scripted expert) and write a rollout video",
        "side of each panel of the video",
        "rollout.mp4",
    )
    p.add_argument("--policy", default="expert", help="a policy name or package.module:Class")
    p.add_argument(
        "--checkpoint", action="append", default=[], help="the policy's checkpoint (repeatable)"
    )
    p.add_argument("--policy-arg", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument(
        "--image-size", type=int, default=128, help="side of the camera images the policy sees"
    )
    p.add_argument(
        "--max-steps", type=int, default=None, help="end the episode early (default: 200 steps)"
    )
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("doctor", help="check headless rendering and print versions")
    p.add_argument("--size", type=int, default=128)
    p.set_defaults(func=_cmd_doctor)

    from baxter_imitate.data import dataset

    dataset.add_cli(sub)  # generate, dataset info, dataset show
    from baxter_imitate.learning import trainer

    trainer.add_cli(sub)  # train <model>
    from baxter_imitate.learning import shipped

    shipped.add_cli(sub)  # export-weights
    from baxter_imitate.evaluation import runner

    runner.add_cli(sub)  # eval
    from baxter_imitate.evaluation import registry

    registry.add_cli(sub)  # policies
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``baxter-imitate`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, RuntimeError) as err:
        print(f"baxter-imitate {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
