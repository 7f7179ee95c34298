"""How the hierarchy walks through the human video: a sweep of its step ratio and command lead.

The human video and the robot's episode are not aligned in time (see
:mod:`baxter_imitate.policies.hierarchy`): the policy advances ``human_rate`` dataset steps
of the video per env step, and the evaluation commands ``command_lead`` env steps' share of
the way to the inverse model's target (:mod:`baxter_imitate.evaluation.action_help`;
``none``: the target itself). This script scores a grid of both in closed loop, on the
protocol's validation episodes by default (``--split``), so the defaults are a measured
choice that no test episode made:

* with ``--oracle-data FILE``: the inverse model given perfect goals (the test demos' own
  robot frames; :func:`closed_loop.oracle_goals`), which isolates the inverse model and the
  timing from the goal generator;
* with ``--goal-generator``: the whole hierarchy on the protocol's novel episodes through the
  harness (:func:`baxter_imitate.evaluation.runner.evaluate`, cached under ``--out``).

``default`` in the rate grid stands for the policy's own default value, ``none`` in the lead
grid for no lead. The perfect-goal rows replay the data file's test demos (the only demos
with a robot video to give as goals): use a file whose test split is not the one you report.

    python benchmarks/step_ratio.py --inverse-model runs/inv/best.pt
        --oracle-data data/pour.h5 --human-rates 1.0 default 1.8
        --command-leads none 1 2.5 --episodes 20          (one line)
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from closed_loop import oracle_goals  # noqa: E402

from baxter_imitate.doctor import versions  # noqa: E402
from baxter_imitate.evaluation.action_help import HOLD_WRIST_MODES, ActionHelp  # noqa: E402
from baxter_imitate.evaluation.protocol import SPLITS  # noqa: E402
from baxter_imitate.evaluation.runner import FLAGS, EvalSettings, evaluate  # noqa: E402


def _grid_value(text: str) -> float | None:
    return None if text in ("default", "none") else float(text)


def _cell(agg: dict, flag: str) -> str:
    lo, hi = agg[flag]["wilson95"]
    return f"{agg[flag]['count']}/{agg['episodes']} [{lo:.2f}, {hi:.2f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inverse-model", required=True)
    parser.add_argument("--goal-generator", help="score the whole hierarchy (harness episodes)")
    parser.add_argument("--oracle-data", help="score the inverse model with perfect goals")
    parser.add_argument("--task", default="pour", choices=tuple(FLAGS))
    parser.add_argument("--human-rates", nargs="+", default=["default"])
    parser.add_argument("--command-leads", nargs="+", default=["none"])
    parser.add_argument("--hold-wrist", default="off", choices=HOLD_WRIST_MODES)
    parser.add_argument("--split", default="val", choices=SPLITS)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--image-size", type=int, default=64)
    parser.add_argument("--out", type=Path, default=Path("results/step_ratio"))
    parser.add_argument("--json")
    args = parser.parse_args()
    if not (args.oracle_data or args.goal_generator):
        parser.error("give --oracle-data (perfect goals) or --goal-generator (the hierarchy)")

    rows = []
    grid = itertools.product(args.human_rates, args.command_leads)
    for rate_text, lead_text in grid:
        options = {}
        if _grid_value(rate_text) is not None:
            options["human_rate"] = _grid_value(rate_text)
        help = ActionHelp(args.hold_wrist, _grid_value(lead_text))  # noqa: A001
        start = time.perf_counter()
        if args.oracle_data:
            oracle = oracle_goals(
                args.oracle_data, args.inverse_model, args.episodes, help=help, **options
            )
            agg, args.task = oracle["aggregate"], oracle["task"]  # the file's task sets the flags
            mode = "perfect goals"
        else:
            settings = EvalSettings(
                policy="hierarchy",
                task=args.task,
                object_set="novel",
                episodes=args.episodes,
                checkpoints=(args.goal_generator, args.inverse_model),
                options=tuple(sorted(options.items())),
                image_size=args.image_size,
                split=args.split,
                hold_wrist=help.hold_wrist,
                command_lead=help.command_lead,
            )
            name = f"{args.task}-{args.split}-rate{rate_text}-lead{lead_text}-{args.hold_wrist}"
            agg = evaluate(settings, args.out / name, workers=args.workers)["aggregate"]
            mode = "hierarchy"
        rows.append({"mode": mode, "human_rate": rate_text, "command_lead": lead_text,
                     "aggregate": agg, "seconds": time.perf_counter() - start})  # fmt: skip

    task = args.task
    flags = FLAGS[task]
    print(f"\n| goals | human_rate | command_lead | {' | '.join(flags)} | beads |")
    print("|---|---|---|" + "---|" * len(flags) + "---|")
    for r in rows:
        agg = r["aggregate"]
        beads = agg["mean_beads_in_target"]
        beads = "-" if beads is None else f"{beads:.2f}"
        cells = " | ".join(_cell(agg, f) for f in flags)
        print(f"| {r['mode']} | {r['human_rate']} | {r['command_lead']} | {cells} | {beads} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"versions": versions(), "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
