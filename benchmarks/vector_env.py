"""Evaluation throughput: the harness's process pool against a Gymnasium async vector env.

Runs the same protocol episodes of one policy three ways, side by side in one process:

* **pool**: ``baxter_imitate.evaluation.runner.evaluate`` with ``--workers`` processes,
  each holding one env and one policy and running whole episodes;
* **vector**: ``gym.make_vec(..., vectorization_mode="async")`` with as many sub-env
  processes, the policies (one copy per sub-env) acting in this process on the batched
  observations, a sub-env reset with its episode's protocol seed when it finishes
  (autoreset off, ``reset_mask``).

The vector env runs once with Gymnasium's default start method on Linux (``fork``) and
once with the harness's (``spawn``), so the start method and the design are told apart.
Every run gives the same flags per episode (checked); it prints episodes per minute of
each and the throughput ratio to the pool. A policy that reads the simulator
(``expert``) cannot run in the vector env: its sub-envs live in other processes.

    python benchmarks/vector_env.py --episodes 4 --workers 2 --image-size 64
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time

import gymnasium as gym
import numpy as np

import baxter_imitate
from baxter_imitate.doctor import versions
from baxter_imitate.evaluation.protocol import episode_seeds
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.evaluation.runner import EvalSettings, evaluate

FLAGS = ("reached", "poured", "dropped", "is_success")


def run_pool(settings: EvalSettings, workers: int) -> tuple[float, list[dict]]:
    """Seconds and per-episode flags of the harness's own run."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        info = evaluate(settings, out, workers=workers, progress=False, log=None)
        return time.perf_counter() - start, [e["flags"] for e in info["episodes"]]


def run_vector(settings: EvalSettings, workers: int, context: str) -> tuple[float, list[dict]]:
    """Seconds and per-episode flags of the same episodes in an async vector env."""
    seeds = episode_seeds(settings.task, settings.object_set, settings.episodes)
    start = time.perf_counter()
    venv = gym.make_vec(
        settings.env_id(),
        num_envs=workers,
        vectorization_mode="async",
        vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.DISABLED, "context": context},
        image_size=settings.image_size,
        object_set=settings.object_set,
    )
    # policies are built here, next to the batched observations (a spec-only env suffices
    # for the ones that do not read the simulator)
    probe = gym.make(settings.env_id(), image_size=settings.image_size)
    policies = [make_policy(settings.policy, probe) for _ in range(workers)]
    results: dict[int, dict] = {}
    slot_episode = [-1] * workers  # the episode index each sub-env runs (-1: idle)
    queue = list(range(len(seeds)))

    def start_episodes(mask: np.ndarray):
        chosen = [queue.pop(0) if m and queue else None for m in mask]
        mask = np.array([c is not None for c in chosen])
        if not mask.any():
            return None, None, mask
        for slot, episode in enumerate(chosen):
            if episode is not None:
                slot_episode[slot] = episode
        obs, info = venv.reset(
            seed=[None if c is None else seeds[c] for c in chosen],
            options={"reset_mask": mask},
        )
        for slot in np.flatnonzero(mask):
            view = {"pixels": {k: v[slot] for k, v in obs["pixels"].items()},
                    "agent_pos": obs["agent_pos"][slot]}  # fmt: skip
            policies[slot].reset(info["human_demo"][slot], view)
        return obs, info, mask

    obs, _, running = start_episodes(np.ones(workers, bool))
    actions = np.zeros((workers, 16), np.float32)
    while running.any():
        for slot in np.flatnonzero(running):
            view = {"pixels": {k: v[slot] for k, v in obs["pixels"].items()},
                    "agent_pos": obs["agent_pos"][slot]}  # fmt: skip
            actions[slot] = policies[slot].act(view)
        obs, _, terminated, truncated, info = venv.step(actions)
        finished = running & (terminated | truncated)
        for slot in np.flatnonzero(finished):
            results[slot_episode[slot]] = {k: bool(info[k][slot]) for k in FLAGS if k in info}
        running = running & ~finished
        if finished.any():
            new_obs, _, started = start_episodes(finished)
            if started.any():
                for key in obs["pixels"]:
                    obs["pixels"][key][started] = new_obs["pixels"][key][started]
                obs["agent_pos"][started] = new_obs["agent_pos"][started]
                running = running | started
    venv.close()
    probe.close()
    return time.perf_counter() - start, [results[i] for i in range(len(seeds))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="hold_still")
    parser.add_argument("--task", default="pour", choices=("pour", "place"))
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--image-size", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--json")
    args = parser.parse_args()
    gym.register_envs(baxter_imitate)
    settings = EvalSettings(policy=args.policy, task=args.task, episodes=args.episodes,
                            image_size=args.image_size)  # fmt: skip
    runs = {
        "process pool (harness, spawn)": lambda: run_pool(settings, args.workers),
        "async vector env (fork)": lambda: run_vector(settings, args.workers, "fork"),
        "async vector env (spawn)": lambda: run_vector(settings, args.workers, "spawn"),
    }
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    flags = {}
    for repeat in range(args.repeats):  # alternate the order: the machine's load drifts
        for name in list(runs)[:: 1 if repeat % 2 == 0 else -1]:
            took, flags[name] = runs[name]()
            seconds[name].append(took)
    if len({json.dumps(f) for f in flags.values()}) != 1:
        raise SystemExit(f"the runs disagree on the episodes' flags: {flags}")
    best = {name: min(s) for name, s in seconds.items()}
    pool = best["process pool (harness, spawn)"]
    print(f"{args.policy} on {args.task}, {args.episodes} episodes of 200 steps, "
          f"{args.workers} workers, {args.image_size} px, best of {args.repeats} (same flags "
          "in every run)")  # fmt: skip
    print("| runner | seconds | episodes/min | throughput / pool |\n|---|---|---|---|")
    for name, took in best.items():
        print(f"| {name} | {took:.1f} | {60 * args.episodes / took:.1f} | {pool / took:.2f} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"versions": versions(), "settings": vars(args), "seconds": seconds}, f,
                      indent=1)  # fmt: skip


if __name__ == "__main__":
    main()
