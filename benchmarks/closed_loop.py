"""Table 4 of the paper: policies in closed loop on the novel objects, beside the expert.

A thin layer over the evaluation harness (:func:`baxter_imitate.evaluation.runner.evaluate`,
the same code as ``baxter-imitate eval``): every row runs the protocol's first
``--episodes`` seeds of the task on the ``novel`` object set, in ``--workers`` processes,
and reports reached / poured (or dropped) / is_success with Wilson 95% intervals and the
mean ``beads_in_target``. Rows:

* the scripted expert (privileged: the ceiling) and ``hold_still`` (the floor);
* the hierarchy trained on pouring, on pouring, and on placing (the paper's protocol: it
  was trained on pouring only and evaluated on placing): ``--goal-generator`` and
  ``--inverse-model``, or ``--hierarchy`` with checkpoint specs; with neither, the weights
  the package ships (``shipped:hierarchy-pour-cpu``: pouring's recipe, the training seed
  best on val, made by ``benchmarks/paper_tables.py``), so the README's first command scores
  the method with no training;
* the hierarchy trained on placing, on placing (``--place-goal-generator``,
  ``--place-inverse-model``), and with ``--place-gripper-cue`` a second row of the same
  hierarchy whose gripper commands come from a gripper cue read from the human video (our
  departure, :mod:`baxter_imitate.policies.gripper_cue`); with none of them, the placing
  weights the package ships with their cue (``shipped:hierarchy-place-cpu``);
* ``--baseline NAME=CKPT`` (repeatable): any registered policy with its checkpoint, e.g.
  ``end_to_end=runs/pour_e2e/best.pt``, ``daml=runs/pour_daml/best.pt``,
  ``nearest=data/pour64.h5`` (trained on pouring: on placing it is the paper's protocol);
* with ``--oracle-data FILE`` (repeatable), the inverse model trained on the file's task
  given perfect goals (the test demos' own robot frames) on its test demos replayed in the
  env; on placing also with the placing hierarchy's gripper cue (the low level's ceiling
  with a learned release).

Every learned row says which action-side help its joint targets got
(:mod:`baxter_imitate.evaluation.action_help`: the task's command lead and wrist hold, or
none): ``--action-help task`` (the default: the figures the shipped weights were measured
with), ``none``, or ``both`` (a row of each, which separates the method from the help). The
expert and the floor never get help. ``--split val`` runs the validation episodes instead
of the test episodes (choose there, report on test).

Results are cached in ``--out/<row>/`` (a rerun resumes); the paper's real-robot figures
stand beside ours.

    python benchmarks/closed_loop.py --goal-generator runs/gg/best.pt
        --inverse-model runs/inv/best.pt --episodes 50 --workers 2   (one line)
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
from pathlib import Path

from baxter_imitate.doctor import versions
from baxter_imitate.evaluation.action_help import help_for
from baxter_imitate.evaluation.protocol import SPLITS
from baxter_imitate.evaluation.runner import FLAGS, EvalSettings, evaluate, help_settings
from baxter_imitate.learning.shipped import expand_checkpoints, shipped_sets

# the weights the package ships (assets/weights/, made by benchmarks/paper_tables.py: each
# task's recipe, the training seed best on val; each set's README gives its test figures)
SHIPPED_HIERARCHY = "hierarchy-pour-cpu"
SHIPPED_PLACE_HIERARCHY = "hierarchy-place-cpu"  # placing's: generator, inverse model, cue

PAPER = {  # joint evaluation on the real Baxter: reach, pour (or drop) success
    ("hierarchy", "pour"): (0.75, 0.60),
    ("hierarchy", "place"): (0.70, 0.50),
    ("end-to-end", "pour"): (0.20, 0.08),
    ("end-to-end", "place"): (0.20, 0.10),
    ("DAML", "pour"): (0.25, 0.15),
    ("DAML", "place"): (0.20, 0.10),
}
# a baseline's policy name -> its key in PAPER
PAPER_NAMES = {"end_to_end": "end-to-end", "daml": "DAML", "hierarchy": "hierarchy"}


def oracle_goals(
    data: str,
    inverse_model: str,
    episodes: int,
    gripper_cue: str | None = None,
    help=None,  # noqa: A002
    **policy_options,
) -> dict:
    """The inverse model given perfect goals: the paper's "given perfect information" row.

    Episodes are the data file's test demos replayed in the env (their configuration and
    stored human video); the goals are the demo's own robot frames, ``k`` steps ahead of
    where the policy is in the video, so the goal generator is out of the loop. With
    ``gripper_cue`` (a checkpoint) the gripper commands come from that cue, read from the
    human video, as in the placing hierarchy: the ceiling of the low level with a learned
    release. ``policy_options`` go to
    :class:`~baxter_imitate.policies.hierarchy.HierarchicalPolicy`; ``help`` is the action
    help its targets get.
    """
    import gymnasium as gym
    import h5py
    from baxter_imitate.policies.gripper_cue import GripperCue
    from baxter_imitate.policies.hierarchy import HierarchicalPolicy
    from baxter_imitate.policies.inverse_model import InverseModel

    import baxter_imitate
    from baxter_imitate.data.dataset import replay_options
    from baxter_imitate.evaluation.action_help import NO_HELP, with_help
    from baxter_imitate.evaluation.runner import aggregate
    from baxter_imitate.learning.checkpoint import load_checkpoint
    from baxter_imitate.tasks.registry import latest_env_id

    gym.register_envs(baxter_imitate)
    inv = load_checkpoint(inverse_model, kind=InverseModel.kind).build(InverseModel)
    with h5py.File(data, "r") as f:
        task, size = str(f.attrs["task"]), int(f.attrs["image_size"])
        n = min(episodes, int(f["data/test"].attrs["num_demos"]))
        robot_videos = [f[f"data/test/demo_{i}/robot/images"][()] for i in range(n)]
    env = gym.make(latest_env_id(task), image_size=size, object_set="novel")
    cue = None
    if gripper_cue is not None:
        cue = load_checkpoint(gripper_cue, kind=GripperCue.kind).build(GripperCue)
    policy = HierarchicalPolicy(None, inv, task=task, gripper_cue=cue, **policy_options)
    policy = with_help(policy, help or NO_HELP)
    records = []
    for i in range(n):
        obs, info = env.reset(options=replay_options(data, "test", i))
        policy.reset(info["human_demo"], obs, perfect_goals=robot_videos[i])
        steps, done = 0, False
        while not done:
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            steps += 1
            done = terminated or truncated
        flags = {k: bool(info[k]) for k in FLAGS[task]}
        records.append({"flags": flags, "steps": steps,
                        "beads_in_target": info.get("beads_in_target")})  # fmt: skip
    env.close()
    return {"task": task, "aggregate": aggregate(task, records)}


def table4_markdown(rows: list[dict]) -> str:
    """Table 4 as Markdown: each flag's count and Wilson 95% interval, the paper's beside.

    A row is ``{"task", "method", "aggregate"`` (:func:`~baxter_imitate.evaluation.runner.
    aggregate`), ``"paper"`` (reach, pour-or-drop rates, or ``None``)``}``.
    """
    lines = ["| task | method | reached | poured / dropped | is_success | beads | paper |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        if r.get("skipped"):  # a policy that cannot run this task: said, never given numbers
            lines.append(f"| {r['task']} | {r['method']} | not run: {r['skipped']} | | | | |")
            continue
        agg, n = r["aggregate"], r["aggregate"]["episodes"]
        cells = []
        for flag in FLAGS[r["task"]]:
            lo, hi = agg[flag]["wilson95"]
            cells.append(f"{agg[flag]['count']}/{n} [{lo:.2f}, {hi:.2f}]")
        beads = agg["mean_beads_in_target"]
        beads = "-" if beads is None else f"{beads:.2f}"
        paper = "-" if not r["paper"] else f"{r['paper'][0]:.0%} / {r['paper'][1]:.0%}"
        lines.append(f"| {r['task']} | {r['method']} | " + " | ".join(cells)
                     + f" | {beads} | {paper} |")  # fmt: skip
    return "\n".join(lines)


def help_label(task: str, help_name: str) -> str:
    """What a learned row's label says of its action help."""
    chosen = help_for(help_name, task)
    return f", help: {chosen.label()}" if chosen.active else ", no help"


def checkpoint_of(checkpoints, kind: str) -> str | None:
    """The file of ``kind`` among checkpoint specs (``shipped:`` names expanded), or None."""
    from baxter_imitate.learning.checkpoint import load_checkpoint

    for path in expand_checkpoints(checkpoints):
        if load_checkpoint(path).kind == kind:
            return path
    return None


def data_task(path: str) -> str:
    """The task a dataset file was generated for (its ``task`` attribute)."""
    import h5py

    with h5py.File(path, "r") as f:
        return str(f.attrs["task"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goal-generator", help="pour-trained goal generator checkpoint")
    parser.add_argument("--inverse-model", help="pour-trained inverse model checkpoint")
    parser.add_argument(
        "--hierarchy",
        nargs="+",
        metavar="CKPT",
        help="the pour-trained hierarchy's checkpoints in one go, e.g. shipped:"
        f"{SHIPPED_HIERARCHY} (the default when no --goal-generator/--inverse-model is given)",
    )
    parser.add_argument(
        "--baseline",
        action="append",
        default=[],
        metavar="NAME=CKPT",
        help="a registered policy and its checkpoint, scored in the same run (repeatable)",
    )
    parser.add_argument("--place-goal-generator")
    parser.add_argument("--place-inverse-model")
    parser.add_argument(
        "--place-gripper-cue",
        help="a place-trained gripper cue: adds the placing hierarchy with its commands",
    )
    parser.add_argument("--tasks", nargs="+", default=["pour", "place"], choices=tuple(FLAGS))
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--image-size", type=int, default=64)
    parser.add_argument("--videos", type=int, default=2)
    parser.add_argument("--policy-arg", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument(
        "--action-help",
        choices=("task", "none", "both"),
        default="task",
        help="the learned rows' action help: the task's lead and wrist hold, none, or a row "
        "of each",
    )
    parser.add_argument("--split", choices=SPLITS, default="test")
    parser.add_argument("--out", type=Path, default=Path("results/closed_loop"))
    parser.add_argument("--json")
    parser.add_argument(
        "--oracle-data",
        action="append",
        default=[],
        help="a dataset file: add its task's inverse model with perfect goals on its test "
        "demos (on placing, with and without the gripper cue; repeatable)",
    )
    args = parser.parse_args()
    from baxter_imitate.arguments import parse_key_value

    options = tuple(sorted(dict(parse_key_value(o) for o in args.policy_arg).items()))
    pour_hierarchy, tag = (), "pour"
    if args.goal_generator and args.inverse_model:
        pour_hierarchy = (args.goal_generator, args.inverse_model)
    elif args.goal_generator or args.inverse_model:
        parser.error("give both --goal-generator and --inverse-model (or --hierarchy)")
    else:
        specs = args.hierarchy or (
            [f"shipped:{SHIPPED_HIERARCHY}"] if SHIPPED_HIERARCHY in shipped_sets() else []
        )
        pour_hierarchy = tuple(specs)
        if specs and all(s.startswith("shipped:") for s in specs):
            tag = "-".join(s.split(":", 1)[1] for s in specs)
        elif specs:
            tag = "pour-" + hashlib.sha256(" ".join(specs).encode()).hexdigest()[:8]
    # the place-trained checkpoints: the rows' and the perfect-goal row's inverse model and cue
    if bool(args.place_goal_generator) != bool(args.place_inverse_model):
        parser.error("give both --place-goal-generator and --place-inverse-model")
    if args.place_goal_generator:
        place_hierarchy = (args.place_goal_generator, args.place_inverse_model)
        place_hierarchy += (args.place_gripper_cue,) if args.place_gripper_cue else ()
    elif SHIPPED_PLACE_HIERARCHY in shipped_sets():
        place_hierarchy = (f"shipped:{SHIPPED_PLACE_HIERARCHY}",)
    else:
        place_hierarchy = ()
    oracles = []  # (data, task, inverse model, cue or None): checked before any episode
    for data in args.oracle_data:
        task = data_task(data)
        trained = place_hierarchy if task == "place" else pour_hierarchy
        inverse = checkpoint_of(trained, "inverse_model")
        if inverse is None:
            parser.error(f"--oracle-data {data}: no {task}-trained inverse model to give goals to")
        oracles.append((data, task, inverse, checkpoint_of(trained, "gripper_cue")))
    rows = []
    for task in args.tasks:
        plan = [("scripted expert (privileged)", "expert", (), "-"),
                ("hold still (floor)", "hold_still", (), "-")]  # fmt: skip
        if pour_hierarchy:
            label = "hierarchy, trained on pour" + (" (paper protocol)" if task == "place" else "")
            if tag != "pour":
                label += f" [{tag}]"
            plan.append((label, "hierarchy", pour_hierarchy, tag))
        for spec in args.baseline:
            name, _, ckpt = spec.partition("=")
            if not ckpt:
                parser.error(f"--baseline {spec!r}: give NAME=CHECKPOINT")
            label = f"{name}, trained on pour" + (" (paper protocol)" if task == "place" else "")
            plan.append((label, name, (ckpt,), "pour"))
        if task == "place" and args.place_goal_generator:
            ckpts = (args.place_goal_generator, args.place_inverse_model)
            plan.append(("hierarchy, trained on place", "hierarchy", ckpts, "place"))
            if args.place_gripper_cue:
                label = "hierarchy + gripper cue, trained on place (ours)"
                plan.append((label, "hierarchy", place_hierarchy, "place-cue"))
        elif task == "place" and place_hierarchy:
            label = f"hierarchy + gripper cue, trained on place (ours) [{SHIPPED_PLACE_HIERARCHY}]"
            plan.append((label, "hierarchy", place_hierarchy, SHIPPED_PLACE_HIERARCHY))
        helps = ("none", "task") if args.action_help == "both" else (args.action_help,)
        runs = [
            (label + ("" if trained == "-" else help_label(task, h)), policy, ckpts, trained, h)
            for label, policy, ckpts, trained in plan
            for h in (("none",) if trained == "-" else helps)
        ]
        for label, policy, ckpts, trained, help_name in runs:
            settings = EvalSettings(
                policy=policy,
                task=task,
                object_set="novel",
                episodes=args.episodes,
                checkpoints=tuple(ckpts),
                options=options if policy == "hierarchy" else (),
                image_size=args.image_size,
                split=args.split,
                **help_settings(task, help_name, None, None),
            )
            name = f"{task}-{policy}" + (f"-{trained}" if trained != "-" else "")
            name += ("-help" if help_name == "task" else "") + (
                "-val" if args.split == "val" else ""
            )
            if policy == "hierarchy" and options:  # one folder per option set: no clash
                shown = ", ".join(f"{k}={v}" for k, v in options)
                name += "-" + "-".join(f"{k}={v}" for k, v in options)
                label = f"{label} ({shown})"
            try:
                info = evaluate(settings, args.out / name, workers=args.workers, videos=args.videos)
            except ValueError as err:
                if policy in ("expert", "hold_still"):
                    raise
                # e.g. nearest-neighbour replay of pouring demos has nothing to replay on placing
                print(f"{label} on {task}: not run ({err})")
                rows.append({"task": task, "method": label, "skipped": str(err).split(":")[0]})
                continue
            paper = PAPER.get((PAPER_NAMES.get(policy, policy), task)) if trained != "-" else None
            rows.append({"task": task, "method": label, "aggregate": info["aggregate"],
                         "paper": paper, "out": str(args.out / name)})  # fmt: skip

    for data, task, inverse, cue in oracles:
        helps = ("none", "task") if args.action_help == "both" else (args.action_help,)
        for with_cue, help_name in itertools.product((None, cue) if cue else (None,), helps):
            oracle = oracle_goals(data, inverse, args.episodes, gripper_cue=with_cue,
                                  help=help_for(help_name, task), **dict(options))  # fmt: skip
            label = f"inverse model, trained on {task}, perfect goals (test demos)"
            label += (" + gripper cue" if with_cue else "") + help_label(task, help_name)
            rows.append({"task": task, "method": label, "aggregate": oracle["aggregate"],
                         "paper": None})  # fmt: skip
    print()
    print(table4_markdown(rows))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"versions": versions(), "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
