"""Success rates of the scripted robot expert, per task and object set (pure physics).

Runs :class:`~baxter_imitate.tasks.experts.robot.ScriptedRobotExpert`'s trajectory on seeds
``0 .. N-1`` of every requested task and object set (each episode's world is
``sample_task_config(task, np.random.default_rng(seed), object_set)``), for the planned
number of steps (the plan, then :data:`~baxter_imitate.tasks.experts.robot.SETTLE_TIME` of
holding still; never more than the environments' 200), and prints a table of the latched
success flags with counts, 95 % Wilson intervals and the mean fraction of beads that ended
in the target cup, the smallest planned clearance of the acting arm from the table and
the target (``clear cm``, kinematic, after the start row), then one line per failed
episode saying what failed and one per episode where the simulated robot touched the
table or the target. Nothing is rendered.

    python benchmarks/experts.py                              # 100 seeds, every task and set
    python benchmarks/experts.py --tasks pour --object-sets novel --episodes 20
    python benchmarks/experts.py --json experts.json --jobs 2
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import platform
import time

import mujoco
import numpy as np

from baxter_imitate.doctor import versions
from baxter_imitate.evaluation.runner import FLAGS, wilson_interval
from baxter_imitate.tasks import success
from baxter_imitate.tasks.config import sample_task_config
from baxter_imitate.tasks.experts.robot import ScriptedRobotExpert, planned_clearance
from baxter_imitate.tasks.registry import TASKS
from baxter_imitate.tasks.sim import TaskSim
from baxter_imitate.world import props
from baxter_imitate.world.dynamics import DYNAMICS, LATEST_VERSION
from baxter_imitate.world.props import object_set_names


def _robot_bodies(model: mujoco.MjModel) -> set[int]:
    root = model.body("base").id
    out = set()
    for body in range(model.nbody):
        b = body
        while b not in (0, root):
            b = int(model.body_parentid[b])
        if b == root:
            out.add(body)
    return out


def run_episode(task: str, object_set: str, seed: int, version: int = LATEST_VERSION) -> dict:
    """Plan and simulate one episode; return its flags and diagnostics as a JSON-ready dict."""
    config = sample_task_config(task, np.random.default_rng(seed), object_set)
    sim = TaskSim(config, version)
    model, data, scene = sim.model, sim.data, sim.scene
    expert = ScriptedRobotExpert(sim)
    start = time.perf_counter()
    expert.reset(np.zeros((0, 1, 1, 3), np.uint8), {})  # plans; the video is not used
    plan_s = time.perf_counter() - start
    trajectory = expert.trajectory
    clearance = planned_clearance(sim, trajectory[1:])  # row 0 is the start pose

    robot_bodies = _robot_bodies(model)
    table = model.geom("table_top").id
    target_geoms = set(np.flatnonzero(model.geom_bodyid == scene.target_body).tolist())
    target_pos = data.xpos[scene.target_body].copy()
    mouth = model.site("source_mouth").id if task == "pour" else -1
    touch_steps, first_touch = 0, None  # steps ending with the robot on the table or target
    max_tilt, near_tilted = 0.0, math.inf
    for _ in range(len(trajectory)):
        sim.step(expert.act({}))
        touching = False
        for i in range(data.ncon):
            g1, g2 = int(data.contact.geom1[i]), int(data.contact.geom2[i])
            for a, b in ((g1, g2), (g2, g1)):
                if model.geom_bodyid[a] in robot_bodies and (b == table or b in target_geoms):
                    touching = True
        touch_steps += touching
        if touching and first_touch is None:
            first_touch = sim.steps
        if task == "pour":
            tilt = success.tilt_angle(data.xmat[scene.source_body].reshape(3, 3)[:, 2])
            max_tilt = max(max_tilt, tilt)
            if tilt >= success.POUR_ANGLE:
                dist = success.horizontal_distance(data.site_xpos[mouth], target_pos)
                near_tilted = min(near_tilted, dist)

    info = sim.success_info()
    out = {
        "task": task,
        "object_set": object_set,
        "seed": seed,
        "arm": config.arm,
        "source": source_name(config.source),
        "steps": len(trajectory),
        "plan_s": plan_s,
        "robot_touch_steps": touch_steps,
        "first_touch_step": first_touch,
        "planned_clearance": clearance,
        **{k: bool(info[k]) for k in FLAGS[task]},
    }
    if task == "pour":
        out["beads_in_target"] = float(info["beads_in_target"])
        out["max_tilt_deg"] = math.degrees(max_tilt)
        out["mouth_dist_when_tilted"] = None if math.isinf(near_tilted) else near_tilted
    elif task != "place":
        out.update(info_measures(info, task))
    else:
        body = scene.source_body
        centre = data.xpos[body] + data.xmat[body].reshape(3, 3) @ props.place_object_grasp_offset(
            config.source
        )
        adr = model.body_dofadr[body]
        out["object_dist"] = success.horizontal_distance(centre, target_pos)
        out["object_speed"] = float(np.linalg.norm(data.qvel[adr : adr + 3]))
        out["released"] = bool(sim.source_released())
        out["inside_box"] = bool(
            props.point_inside_box(centre, target_pos, data.xquat[scene.target_body], config.target)
        )
    return out


def source_name(spec) -> str:
    """A short name of the source prop for the logs: its shape, or its kind."""
    return str(getattr(spec, "shape", getattr(spec, "cap_shape", type(spec).__name__)))


def info_measures(info: dict, task: str) -> dict:
    """The task's continuous measures from an ``info`` dict (``success.MEASURES``)."""
    return {name: info.get(name) for name in success.MEASURES[task]}


def _run(args: tuple[str, str, int, int]) -> dict:
    return run_episode(*args)


def describe_failure(ep: dict) -> str:
    """One log line saying which flags failed and the final distances of an episode."""
    failed = [k for k in FLAGS[ep["task"]] if not ep[k]]
    arms = "both arms" if ep["arm"] == "both" else f"{ep['arm']} arm"
    head = (
        f"FAIL {ep['task']}/{ep['object_set']} seed {ep['seed']} ({arms}, "
        f"{ep['source']}): not {', '.join(failed)}"
    )
    if ep["task"] == "pour":
        dist = ep["mouth_dist_when_tilted"]
        dist_txt = "never tilted past 90 deg" if dist is None else f"{dist * 100:.1f} cm"
        return (
            f"{head}; max tilt {ep['max_tilt_deg']:.0f} deg, mouth-to-axis when tilted "
            f"{dist_txt}, beads in target {ep['beads_in_target']:.2f}"
        )
    if ep["task"] != "place":
        measures = ", ".join(
            f"{k} {'-' if ep[k] is None else format(ep[k], '.3f')}"
            for k in success.MEASURES[ep["task"]]
        )
        return f"{head}; {measures}"
    return (
        f"{head}; object centre {ep['object_dist'] * 100:.1f} cm from the box centre, "
        f"speed {ep['object_speed']:.3f} m/s, released {ep['released']}, "
        f"inside box {ep['inside_box']}"
    )


def summarise(episodes: list[dict], task: str, object_set: str) -> dict:
    """Counts, rates and Wilson intervals of one (task, object set) group."""
    group = [e for e in episodes if e["task"] == task and e["object_set"] == object_set]
    n = len(group)
    out: dict = {"task": task, "object_set": object_set, "episodes": n}
    for flag in FLAGS[task]:
        k = sum(e[flag] for e in group)
        lo, hi = wilson_interval(k, n)
        out[flag] = {"count": k, "rate": k / n if n else 0.0, "wilson95": [lo, hi]}
    if task == "pour":
        out["mean_beads_in_target"] = float(np.mean([e["beads_in_target"] for e in group]))
    out["mean_steps"] = float(np.mean([e["steps"] for e in group]))
    out["mean_plan_s"] = float(np.mean([e["plan_s"] for e in group]))
    out["episodes_robot_touching"] = sum(e["robot_touch_steps"] > 0 for e in group)
    out["min_planned_clearance"] = float(min(e["planned_clearance"] for e in group))
    return out


def main(argv=None) -> int:
    """Run the benchmark; returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", choices=TASKS, default=list(TASKS))
    parser.add_argument("--object-sets", nargs="+", default=["train", "novel"])
    parser.add_argument("--episodes", type=int, default=100, help="seeds 0 .. N-1 per group")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    parser.add_argument("--json", help="write the summary and every episode to this file")
    parser.add_argument(
        "--env-version",
        type=int,
        default=LATEST_VERSION,
        choices=sorted(DYNAMICS),
        help="environment version whose dynamics the episodes run in (default the newest)",
    )
    args = parser.parse_args(argv)
    for name in args.object_sets:
        if name not in object_set_names():
            parser.error(f"unknown object set {name!r}; known: {object_set_names()}")

    vers = versions()
    print(
        f"baxter-imitate {vers['baxter-imitate']}, mujoco {vers['mujoco']}, "
        f"numpy {vers['numpy']}, python {vers['python']}, {platform.machine()}"
    )
    print(f"env version {args.env_version}")
    jobs = [
        (t, o, s, args.env_version)
        for t in args.tasks
        for o in args.object_sets
        for s in range(args.episodes)
    ]
    start = time.perf_counter()
    if args.jobs > 1:
        with multiprocessing.Pool(args.jobs) as pool:
            episodes = pool.map(_run, jobs, chunksize=4)
    else:
        episodes = [_run(j) for j in jobs]
    wall = time.perf_counter() - start

    summaries = [summarise(episodes, t, o) for t in args.tasks for o in args.object_sets]
    print(
        f"\n{'task':<10} {'set':<6} {'first flag':>18} {'is_success':>11} "
        f"{'95% Wilson':>14} {'beads':>6} {'steps':>6} {'clear cm':>8}"
    )
    for s in summaries:
        first = FLAGS[s["task"]][0]  # reached, grasped, moved ...: the progress flag
        n = s["episodes"]
        lo, hi = s["is_success"]["wilson95"]
        beads = f"{s['mean_beads_in_target']:.3f}" if s["task"] == "pour" else "-"
        print(
            f"{s['task']:<10} {s['object_set']:<6} {first:>9} {s[first]['count']:>4}/{n:<3} "
            f"{s['is_success']['count']:>7}/{n:<3} "
            f"[{lo:.3f}, {hi:.3f}] {beads:>6} {s['mean_steps']:>6.1f} "
            f"{100 * s['min_planned_clearance']:>8.2f}"
        )
    failures = [e for e in episodes if not e["is_success"]]
    if failures:
        print()
        for ep in failures:
            print(describe_failure(ep))
    touching = [e for e in episodes if e["robot_touch_steps"]]
    if touching:
        print(f"\n{len(touching)} episodes where the robot touched the table or the target:")
        for ep in touching:
            print(
                f"  {ep['task']}/{ep['object_set']} seed {ep['seed']}: "
                f"{ep['robot_touch_steps']} steps, the first at step {ep['first_touch_step']}"
            )
    plan_ms = 1e3 * float(np.mean([e["plan_s"] for e in episodes]))
    print(
        f"\n{len(episodes)} episodes in {wall:.1f} s wall ({args.jobs} job(s)); "
        f"planning {plan_ms:.1f} ms per episode on average"
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "versions": vers,
                    "env_version": args.env_version,
                    "wall_s": wall,
                    "summary": summaries,
                    "episodes": episodes,
                },
                f,
                indent=1,
            )
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
