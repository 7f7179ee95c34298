"""Speed of the simulated world and of the environments.

1. The composed pouring scene (Baxter holding a cup with beads, target cup, table): physics
   steps/s and head frames/s at 64/128/256 px in both presets, beside a bare MuJoCo scene of
   a few boxes measured in the same run, as ratios.
2. The environments with one 128x128 head camera at 10 Hz: env steps/s and reset time
   (human demo included, never from the cache), beside a bare MuJoCo loop over the same
   model (50 ``mj_step`` + one ``mujoco.Renderer`` frame a step, shadows and multisampling
   off, a 128x128 framebuffer): the floor an env step can approach.

The process is pinned to ``--cores`` cores (default 1), as the
targets are stated per core. Absolute numbers only mean something with the machine line
printed first; compare ratios across machines.

    python benchmarks/speed.py                  # default: 2 s per measurement
    python benchmarks/speed.py --seconds 5 --json speed.json
"""

from __future__ import annotations

import os

# mujoco binds its own Renderer's backend at import: give the bare reference loop the
# backend our Renderer would pick on a headless machine (a MUJOCO_GL you set wins).
os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from baxter_imitate.doctor import versions  # noqa: E402
from baxter_imitate.world.rendering import Renderer, select_backend  # noqa: E402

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


def env_rates(task: str, seconds: float, resets: int) -> dict[str, float]:
    """Env steps/s and mean reset time, and the bare step+render loop on the same model."""
    import gymnasium as gym

    import baxter_imitate

    gym.register_envs(baxter_imitate)
    env_id = {"pour": "BaxterImitate/Pour-v0", "place": "BaxterImitate/Place-v0"}[task]
    env = gym.make(env_id, image_size=128)
    env.reset(seed=0)  # warm-up: GL contexts, imports
    start = time.perf_counter()
    for seed in range(1, resets + 1):
        obs, _ = env.reset(seed=1000 + seed)  # new seeds: the demo cache never hits
    reset_s = (time.perf_counter() - start) / resets
    hold = obs["agent_pos"]
    step_rate = timed_rate(lambda: env.step(hold), seconds, min_calls=20)

    sim = env.unwrapped.sim
    model = sim.model
    model.vis.quality.shadowsize = 0
    model.vis.quality.offsamples = 0
    model.vis.global_.offwidth = model.vis.global_.offheight = 128  # as our fast renderer
    data = mujoco.MjData(model)
    mujoco.mj_copyData(data, model, sim.data)
    renderer = mujoco.Renderer(model, 128, 128)
    # the same view as an observation: no shadow or reflection pass, sites hidden
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
    option = mujoco.MjvOption()
    option.sitegroup[:] = 0

    def bare_step() -> None:
        for _ in range(50):
            mujoco.mj_step(model, data)
        renderer.update_scene(data, "head", scene_option=option)
        renderer.render()

    bare_rate = timed_rate(bare_step, seconds, min_calls=20)
    renderer.close()
    env.close()
    return {"env_steps_per_s": step_rate, "bare_steps_per_s": bare_rate, "reset_s": reset_s}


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
        f"\n{'env (128x128 head, 10 Hz)':<28}{'env steps/s':>12}{'bare steps/s':>14}"
        f"{'env/bare':>10}{'reset s':>10}"
    )
    for task in ("pour", "place"):
        r = env_rates(task, args.seconds, args.resets)
        results["figures"][f"{task}_env"] = r
        verdict = "meets" if r["env_steps_per_s"] >= targets[task] else "MISSES"
        reset_ok = "meets" if r["reset_s"] < 2.0 else "MISSES"
        print(
            f"{task:<28}{r['env_steps_per_s']:>12.1f}{r['bare_steps_per_s']:>14.1f}"
            f"{r['env_steps_per_s'] / r['bare_steps_per_s']:>10.2f}{r['reset_s']:>10.2f}"
            f"   {verdict} {targets[task]:.0f} steps/s, {reset_ok} the 2 s reset"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
