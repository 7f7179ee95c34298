"""Speed of the simulated world and of the environments.

1. The composed pouring scene (Baxter holding a cup with beads, target cup, table): physics
   steps/s and head frames/s at 64/128/256 px in both presets, beside a bare MuJoCo scene of
   a few boxes measured in the same run, as ratios.
2. The environments, v0 and v1 side by side, with one 128x128 head camera at 10 Hz: env
   steps/s (and v1's as a ratio of v0's) and reset time (human demo recorded, never from
   the process cache; then with the opt-in on-disk demo cache filling and hit), beside a
   bare MuJoCo loop over the same model (the version's substeps of ``mj_step`` + one
   ``mujoco.Renderer`` frame a step, shadows and multisampling off, a 128x128
   framebuffer): the floor an env step can approach.

3. Every other task's v1 env, timed the same way, as a ratio of Pour-v1's steps/s in the
   same run (target: at least :data:`NEW_TASK_RATIO`).

The process is pinned to ``--cores`` cores (default 1), as the
targets are stated per core. Absolute numbers only mean something with the machine line
printed first; compare ratios across machines.

    python benchmarks/speed.py                  # default: 2 s per measurement
    python benchmarks/speed.py --seconds 5 --json speed.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time

import mujoco
import numpy as np
from baxter_imitate.envs import LATEST_IDS

from baxter_imitate.doctor import versions
from baxter_imitate.tasks.registry import TASKS
from baxter_imitate.world.rendering import Renderer, gl_context_class, select_backend

NEW_TASK_RATIO = 0.5  # issue 24: each new env steps at least half as fast as Pour-v1

BARE_XML = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" castshadow="true"/>
    <geom type="plane" size="2 2 .1" rgba=".5 .5 .5 1"/>
    <body pos="0.7 0 0.05"><freejoint/><geom type="box" size=".05 .05 .05" rgba="1 0 0 1"/></body>
    <body pos="0.7 0.2 0.05"><freejoint/><geom type="box" size=".05 .05 .05" rgba="0 1 0 1"/></body>
    <body pos="0.7 -0.2 0.05"><freejoint/><geom type="box" size=".05 .05 .05" rgba="0 0 1 1"/>
    </body>
    <camera name="head" pos="0.2 0 1.6" xyaxes="0 -1 0 0.8 0 0.6"/>
  </worldbody>
</mujoco>
"""

SIZES = (64, 128, 256)
PRESETS = ("fast", "pretty")


def timed_rate(fn, seconds: float, min_calls: int = 5) -> float:
    """Calls per second of ``fn`` over about ``seconds`` of wall time (after one warm-up)."""
    fn()
    calls, start = 0, time.perf_counter()
    while True:
        fn()
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds and calls >= min_calls:
            return calls / elapsed


def physics_rate(model, data, seconds: float) -> float:
    """Physics steps per second (100 steps a call)."""
    snapshot = mujoco.MjData(model)
    mujoco.mj_copyData(snapshot, model, data)

    def run() -> None:
        for _ in range(100):
            mujoco.mj_step(model, data)

    rate = 100 * timed_rate(run, seconds)
    mujoco.mj_copyData(data, model, snapshot)
    return rate


def render_rates(model, data, seconds: float) -> dict[str, float]:
    """Head frames per second for every size and preset."""
    out = {}
    for preset in PRESETS:
        for size in SIZES:
            with Renderer(model, size, size, quality=preset) as renderer:
                out[f"{preset}_{size}"] = timed_rate(
                    lambda r=renderer: r.render(data, "head"), seconds / 2
                )
    return out


def composed_scene():
    """The benchmark's composed scene: pouring, robot acting, cup with beads in the hand."""
    from baxter_imitate.tasks.config import sample_task_config
    from baxter_imitate.tasks.grasping import initial_state
    from baxter_imitate.world.scene import compose_scene

    scene = compose_scene(sample_task_config("pour", np.random.default_rng(0)))
    return scene, initial_state(scene)


def stock_renderer(model, size: int):
    """MuJoCo's own ``mujoco.Renderer`` on the backend our :class:`Renderer` renders with.

    MuJoCo binds its Renderer's backend when it is first imported: in a process that
    imported it before a backend was chosen (a test run, a notebook) that is GLFW, which
    fails without a display, so the reference would not measure what our renderer does.
    """
    from mujoco.rendering.classic import gl_context

    bound = gl_context.GLContext
    gl_context.GLContext = gl_context_class(select_backend())
    try:
        return mujoco.Renderer(model, size, size)
    finally:
        gl_context.GLContext = bound


def env_rates(env_id: str, seconds: float, resets: int, cache_dir: str) -> dict[str, float]:
    """Env steps/s, reset times, and the bare step+render loop on the same model.

    Resets are timed three ways on fresh seeds (the process cache never hits): recording
    the human demo (cold), with the on-disk demo cache filling (``demo_cache``, first
    visit), and again from the filled cache (a repeat of the same episodes).
    """
    import gymnasium as gym
    from baxter_imitate.envs import base

    import baxter_imitate

    gym.register_envs(baxter_imitate)
    env = gym.make(env_id, image_size=128, demo_cache=False)  # records, even under a cache
    cached = gym.make(env_id, image_size=128, demo_cache=cache_dir)
    env.reset(seed=0)  # warm-up: GL contexts, imports
    cached.reset(seed=0)
    seeds = [1000 + s for s in range(1, resets + 1)]

    def mean_reset(which) -> float:
        start = time.perf_counter()
        for seed in seeds:
            base._demo_cache.clear()
            obs, _ = which.reset(seed=seed)
        return (time.perf_counter() - start) / resets

    reset_s = mean_reset(env)
    cache_fill_s = mean_reset(cached)
    cache_hit_s = mean_reset(cached)
    cached.close()
    obs, _ = env.reset(seed=seeds[-1])
    hold = obs["agent_pos"]
    step_rate = timed_rate(lambda: env.step(hold), seconds, min_calls=20)

    sim = env.unwrapped.sim
    model = sim.model
    model.vis.quality.shadowsize = 0
    model.vis.quality.offsamples = 0
    model.vis.global_.offwidth = model.vis.global_.offheight = 128  # as our fast renderer
    data = mujoco.MjData(model)
    mujoco.mj_copyData(data, model, sim.data)
    renderer = stock_renderer(model, 128)
    # the same view as an observation: no shadow or reflection pass, sites hidden
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
    option = mujoco.MjvOption()
    option.sitegroup[:] = 0
    substeps = sim.substeps

    def bare_step() -> None:
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        renderer.update_scene(data, "head", scene_option=option)
        renderer.render()

    bare_rate = timed_rate(bare_step, seconds, min_calls=20)
    renderer.close()
    env.close()
    return {
        "env_steps_per_s": step_rate,
        "bare_steps_per_s": bare_rate,
        "reset_s": reset_s,
        "reset_cache_fill_s": cache_fill_s,
        "reset_cache_hit_s": cache_hit_s,
    }


def pin_cores(cores: int) -> None:
    """Run on ``cores`` CPUs to measure per-core speed."""
    if hasattr(os, "sched_setaffinity"):
        available = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(0, set(available[:cores]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="time per measurement")
    parser.add_argument("--resets", type=int, default=5, help="resets timed per task")
    parser.add_argument("--cores", type=int, default=1, help="CPU cores to run on")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    parser.add_argument(
        "--tasks",
        nargs="+",
        choices=TASKS,
        default=list(TASKS),
        help="the tasks whose v1 env is timed beside Pour-v1 (default all)",
    )
    args = parser.parse_args()
    pin_cores(args.cores)

    backend = select_backend()
    print(
        f"machine: {platform.processor() or platform.machine()}, {platform.system()}, "
        f"{args.cores} of {os.cpu_count()} cores, MUJOCO_GL={backend}, "
        f"mujoco {mujoco.__version__}"
    )
    scene, data = composed_scene()
    model = scene.model
    bare = mujoco.MjModel.from_xml_string(BARE_XML)
    bare_data = mujoco.MjData(bare)
    mujoco.mj_forward(bare, bare_data)
    print(
        f"composed scene: {model.nbody} bodies, {model.ngeom} geoms, "
        f"{len(scene.bead_bodies)} beads; bare scene: {bare.ngeom} geoms"
    )

    results = {"versions": versions(), "backend": backend, "figures": {}}
    rows = [
        (
            "physics steps/s",
            physics_rate(model, data, args.seconds),
            physics_rate(bare, bare_data, args.seconds),
        )
    ]
    ours, theirs = (
        render_rates(model, data, args.seconds),
        render_rates(bare, bare_data, args.seconds),
    )
    for key in ours:
        preset, size = key.split("_")
        rows.append((f"head {size}x{size} {preset} frames/s", ours[key], theirs[key]))

    print(f"{'measure':<32}{'composed':>12}{'bare':>12}{'composed/bare':>15}")
    for name, value, reference in rows:
        print(f"{name:<32}{value:>12.1f}{reference:>12.1f}{value / reference:>15.2f}")
        results["figures"][name] = {"composed": value, "bare": reference}
    fast128 = 1e3 / ours["fast_128"]
    verdict = "meets" if fast128 <= 3.0 else "MISSES"
    print(f"128x128 fast head frame: {fast128:.2f} ms ({verdict} the 3 ms target)")

    targets = {"pour": 100.0, "place": 250.0}
    print(
        f"\n{'env (128x128 head, 10 Hz)':<26}{'steps/s':>9}{'bare':>8}{'env/bare':>9}"
        f"{'v1/v0':>7}{'reset s':>9}{'cache fill':>11}{'cache hit':>10}"
    )
    with tempfile.TemporaryDirectory() as cache_dir:
        pour_v1 = None
        for task in ("pour", "place"):
            rates = {}
            for version in (0, 1):
                env_id = f"BaxterImitate/{task.capitalize()}-v{version}"
                r = rates[version] = env_rates(env_id, args.seconds, args.resets, cache_dir)
                results["figures"][f"{task}_v{version}_env"] = r
                ratio = r["env_steps_per_s"] / rates[0]["env_steps_per_s"]
                print(
                    f"{env_id:<26}{r['env_steps_per_s']:>9.1f}{r['bare_steps_per_s']:>8.1f}"
                    f"{r['env_steps_per_s'] / r['bare_steps_per_s']:>9.2f}{ratio:>7.2f}"
                    f"{r['reset_s']:>9.2f}{r['reset_cache_fill_s']:>11.2f}"
                    f"{r['reset_cache_hit_s']:>10.3f}"
                )
            new = rates[1]
            pour_v1 = pour_v1 or new["env_steps_per_s"]
            verdict = "meets" if new["env_steps_per_s"] >= targets[task] else "MISSES"
            speedup = new["env_steps_per_s"] / rates[0]["env_steps_per_s"]
            reset_ratio = new["reset_s"] / rates[0]["reset_s"]
            print(
                f"  {task} v1: {verdict} {targets[task]:.0f} steps/s; {speedup:.2f}x v0's steps/s "
                f"(target 1.5x); cold reset {reset_ratio:.2f} of v0's, cached reset "
                f"{new['reset_cache_hit_s'] / rates[0]['reset_s']:.3f} of v0's (target 0.5)"
            )
        print(
            f"\n{'every other task, v1':<26}{'steps/s':>9}{'bare':>8}{'env/bare':>9}"
            f"{'/Pour-v1':>9}{'reset s':>9}"
        )
        for task in TASKS:
            if task in ("pour", "place") or task not in args.tasks:
                continue
            env_id = LATEST_IDS[task]
            r = env_rates(env_id, args.seconds, args.resets, cache_dir)
            results["figures"][f"{task}_v1_env"] = r
            ratio = r["env_steps_per_s"] / pour_v1
            verdict = "meets" if ratio >= NEW_TASK_RATIO else "MISSES"
            print(
                f"{env_id:<26}{r['env_steps_per_s']:>9.1f}{r['bare_steps_per_s']:>8.1f}"
                f"{r['env_steps_per_s'] / r['bare_steps_per_s']:>9.2f}{ratio:>9.2f}"
                f"{r['reset_s']:>9.2f}  {verdict} {NEW_TASK_RATIO}x Pour-v1"
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
