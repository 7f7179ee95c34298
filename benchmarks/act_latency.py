"""A policy's act() latency per env step on the CPU, one torch thread (the budget: 10 ms).

Builds the policy by name (as ``baxter-imitate eval`` does), resets an env of the given
image size, and times ``act`` over ``--steps`` steps of one episode (the env's own step
time is excluded and reported beside it), and the policy's ``reset`` once.

    python benchmarks/act_latency.py --policy hierarchy --checkpoint runs/gg/best.pt \
        --checkpoint runs/inv/best.pt --image-size 64
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import numpy as np
import torch

import baxter_imitate
from baxter_imitate.doctor import versions
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.tasks.registry import latest_env_id


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="hierarchy")
    parser.add_argument("--checkpoint", action="append", default=[])
    parser.add_argument("--task", default="pour")
    parser.add_argument("--image-size", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument(
        "--policy-arg", action="append", default=[], metavar="KEY=VALUE",
        help="a policy option, as for baxter-imitate eval (e.g. replan_every=2)",
    )  # fmt: skip
    parser.add_argument("--json")
    args = parser.parse_args()
    from baxter_imitate.arguments import parse_key_value

    options = dict(parse_key_value(o) for o in args.policy_arg)
    torch.set_num_threads(1)
    gym.register_envs(baxter_imitate)
    env = gym.make(latest_env_id(args.task), image_size=args.image_size)
    policy = make_policy(args.policy, env, args.checkpoint, options)
    obs, info = env.reset(seed=0)
    start = time.perf_counter()
    policy.reset(info.pop("human_demo"), obs)  # once an episode (a gripper cue reads the video)
    reset_ms = 1e3 * (time.perf_counter() - start)
    acts, steps = [], []
    for _ in range(args.steps):
        start = time.perf_counter()
        action = policy.act(obs)
        acts.append(time.perf_counter() - start)
        start = time.perf_counter()
        obs, *_ = env.step(action)
        steps.append(time.perf_counter() - start)
    env.close()
    act_ms, step_ms = 1e3 * np.mean(acts[5:]), 1e3 * np.mean(steps[5:])
    verdict = "meets" if act_ms <= 10.0 else "MISSES"
    shown = "".join(f", {k}={v}" for k, v in options.items())
    print(f"{args.policy}{shown}: act {act_ms:.2f} ms per step ({verdict} the 10 ms budget), "
          f"env step {step_ms:.2f} ms, reset {reset_ms:.1f} ms, one torch thread, "
          f"{args.image_size} px")  # fmt: skip
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"versions": versions(), "act_ms": act_ms, "env_step_ms": step_ms,
                       "reset_ms": reset_ms, "options": options}, f)  # fmt: skip


if __name__ == "__main__":
    main()
