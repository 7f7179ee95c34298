"""The evaluation harness: score a policy on the protocol's episodes, in parallel, resumably.

:func:`evaluate` runs a policy (by name, :mod:`baxter_imitate.evaluation.registry`) on the
first ``episodes`` seeds of one group of :mod:`baxter_imitate.evaluation.protocol` (a task,
object set, person set and split: ``val`` to choose, ``test`` to report), optionally with
the action-side help of :mod:`baxter_imitate.evaluation.action_help`, in worker processes
(``spawn``; each builds one env and one policy and runs with one torch thread), and writes
to ``out/``:

* ``episodes.jsonl``: one JSON record per finished episode, appended as it finishes
  (index, seed, task configuration JSON, flags, ``beads_in_target``, the success module's
  continuous measures, steps, wall time);
* ``settings.json``: what was asked, written with the first finished episode (a rerun with
  other settings is refused; the same command resumes, keeping the finished episodes);
* ``eval_info.json``: the settings, versions (package, MuJoCo, torch), protocol version,
  each checkpoint's sha256 and the task(s) it was trained on (``trained_on``; a task none
  of them saw is ``unseen_task``: task transfer), every episode, and the aggregate: rates of
  every flag with
  Wilson 95% intervals, mean ``beads_in_target``, mean steps, the median of each measure
  (``closest_m`` and ``tilt_offset_m`` / ``release_offset_m``) (every key, its type and
  meaning: the JSON Schema :data:`baxter_imitate.evaluation.schema.EVAL_INFO_SCHEMA`);
* ``videos/episode_<i>.mp4`` for the first ``videos`` episodes (H.264: human demo | robot
  view | the policy's sub-goal when it has one).

The result does not depend on the number of workers or on the backend they run on
(:mod:`baxter_imitate.parallel`: local processes, or Ray tasks with ``--backend ray``): an
episode is fixed by its seed, and the records are sorted by index. A run interrupted on one
backend resumes on the other.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from baxter_imitate import arguments, parallel
from baxter_imitate.evaluation.action_help import ActionHelp, with_help
from baxter_imitate.evaluation.protocol import PROTOCOL_VERSION, episode_seeds
from baxter_imitate.parallel import Backend
from baxter_imitate.tasks.registry import TASKS, task_info
from baxter_imitate.tasks.success import MEASURES

# every task's latched flags, ``is_success`` last
FLAGS = {task: (*task_info(task).flags, "is_success") for task in TASKS}


def measure_text(name: str, value: float) -> str:
    """A measure for a summary line: ``closest 1.2 cm`` (``*_m``), ``turn 60.0 deg`` (``*_deg``)."""
    field, unit = name.rsplit("_", 1)
    shown = f"{value * 100:.1f} cm" if unit == "m" else f"{value:.1f} deg"
    return f"{field.replace('_', ' ')} {shown}"


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % for ``z = 1.96``)."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # at 0 or n successes the bound is p itself, which rounding can put a hair past p
    # (100/100 gave an upper bound of 0.9999999999999999, and a negative error bar)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


@dataclasses.dataclass(frozen=True)
class EvalSettings:
    """What an evaluation runs (a rerun into the same folder must ask for the same).

    Attributes:
        policy: a name :func:`~baxter_imitate.evaluation.registry.make_policy` takes.
        task: ``"pour"`` or ``"place"``.
        object_set: ``"train"`` or ``"novel"`` objects.
        episodes: the protocol group's first N seeds.
        checkpoints: the policy's files (``shipped:<set>`` names a shipped set).
        options: the policy's keyword options.
        env_version: the env version (``None``: the newest).
        image_size: the head camera's side in pixels.
        protocol_version: the protocol's version.
        split: the protocol group, ``"test"`` (reported) or ``"val"`` (choices are made here).
        person_set: the demonstrator's appearance set (``"train"``, ``"novel"``, or one of
            its factors, ``"novel_colours"`` or ``"novel_stature"``).
        hold_wrist: the action help's wrist hold (``"off"``, ``"orientation"``, ``"approach"``).
        command_lead: the action help's command lead (``None``: the targets as they are).

    """

    policy: str
    task: str
    object_set: str = "novel"
    episodes: int = 50
    checkpoints: tuple[str, ...] = ()
    options: tuple[tuple[str, object], ...] = ()
    env_version: int | None = None
    image_size: int = 128
    protocol_version: int = PROTOCOL_VERSION
    split: str = "test"
    person_set: str = "train"
    hold_wrist: str = "off"
    command_lead: float | None = None

    def __post_init__(self) -> None:
        self.action_help  # noqa: B018 - bad help is refused when the settings are made

    @property
    def action_help(self) -> ActionHelp:
        """The action-side help the policy's targets get."""
        return ActionHelp(self.hold_wrist, self.command_lead)

    def env_id(self) -> str:
        """The Gymnasium id the episodes run in."""
        from baxter_imitate.world.dynamics import LATEST_VERSION

        version = LATEST_VERSION if self.env_version is None else self.env_version
        return f"BaxterImitate/{task_info(self.task).env_name}-v{version}"

    def to_dict(self) -> dict:
        """JSON-ready, with the env id resolved."""
        d = dataclasses.asdict(self)
        d["checkpoints"] = list(self.checkpoints)
        d["options"] = dict(self.options)
        d["env_id"] = self.env_id()
        return d


_WORKER: dict = {}


def _init_worker(settings: EvalSettings) -> None:
    """Build this process's env and policy (once per worker process)."""
    import gymnasium as gym
    import torch

    import baxter_imitate
    from baxter_imitate.evaluation.registry import make_policy

    torch.set_num_threads(1)  # also when the episodes run in this process (one local worker)
    _close_worker()
    gym.register_envs(baxter_imitate)
    env = gym.make(
        settings.env_id(),
        image_size=settings.image_size,
        object_set=settings.object_set,
        person_set=settings.person_set,
    )
    _WORKER["env"] = env
    try:
        policy = make_policy(settings.policy, env, settings.checkpoints, dict(settings.options))
        _WORKER["policy"] = with_help(policy, settings.action_help)
    except Exception as err:  # noqa: BLE001 - raised by the first episode, with its message
        # an exception in a pool's initializer only says "a worker process died": keep it
        # for the first job, whose failure carries the policy's own message back
        _WORKER["error"] = err


def _close_worker() -> None:
    env = _WORKER.pop("env", None)
    _WORKER.pop("policy", None)
    _WORKER.pop("error", None)
    if env is not None:
        env.close()


def _episode(out: str, index: int, seed: int, video: str | None) -> dict:
    """Worker job: run one episode; write its video (``video``: a name) under ``out``."""
    from baxter_imitate.evaluation.rollout import run_episode
    from baxter_imitate.evaluation.video import write_mp4

    if "error" in _WORKER:
        raise _WORKER["error"]
    env, policy = _WORKER["env"], _WORKER["policy"]
    if video is not None:
        video = str(Path(out) / "videos" / video)
    start = time.perf_counter()
    rollout = run_episode(env, policy, seed=seed, record=video is not None)
    if video is not None:
        write_mp4(video, rollout.frames, fps=10)
    final = rollout.final
    flags = {k: bool(final[k]) for k in FLAGS[env.unwrapped.task] if k in final}
    measures = {k: final.get(k) for k in MEASURES[env.unwrapped.task]}
    return {
        "index": index,
        "seed": seed,
        "task_config": env.unwrapped.task_config.to_json(),
        "flags": flags,
        "beads_in_target": float(final["beads_in_target"]) if "beads_in_target" in final else None,
        "measures": measures,
        "steps": rollout.steps,
        "wall_s": time.perf_counter() - start,
        "video": None if video is None else Path(video).name,
    }


def aggregate(task: str, records: list[dict]) -> dict:
    """Rates with Wilson 95% intervals, mean beads and steps of a list of episode records."""
    n = len(records)
    out: dict = {"episodes": n}
    for flag in FLAGS[task]:
        k = sum(r["flags"].get(flag, False) for r in records)
        lo, hi = wilson_interval(k, n)
        out[flag] = {"count": k, "rate": k / n if n else 0.0, "wilson95": [lo, hi]}
    beads = [r["beads_in_target"] for r in records if r.get("beads_in_target") is not None]
    out["mean_beads_in_target"] = sum(beads) / len(beads) if beads else None
    out["mean_steps"] = sum(r["steps"] for r in records) / n if n else 0.0
    out["measures"] = {}
    for name in MEASURES[task]:  # records written before the measures existed have none
        values = [
            r["measures"][name] for r in records if r.get("measures", {}).get(name) is not None
        ]
        median = statistics.median(values) if values else None
        out["measures"][name] = {"median": median, "measured": len(values)}
    return out


def _finished(path: Path) -> dict[int, dict]:
    done: dict[int, dict] = {}
    if path.exists():
        # bytes a disk or copy damaged spoil only their line (replaced, not a decode error)
        for line in path.read_text(errors="replace").splitlines():
            try:
                record = json.loads(line)
                done[int(record["index"])] = record
            except (ValueError, KeyError, TypeError):  # a line torn by a kill: it runs again
                continue
    return done


def trained_on(path) -> str | None:
    """The task(s) a checkpoint (or a dataset file, nearest neighbour's) holds, ``+``-joined.

    ``None`` where the file records none (a checkpoint written without a dataset).
    """
    path = Path(path)
    if path.suffix == ".h5":
        from baxter_imitate.data import dataset as ds

        with ds.open_dataset(path) as f:
            return str(f.attrs["task"])
    from baxter_imitate.learning.checkpoint import load_checkpoint

    return load_checkpoint(path).dataset.get("task")


def evaluate(
    settings: EvalSettings,
    out: str | Path,
    workers: int = 1,
    videos: int = 0,
    progress: bool = True,
    log: Callable[[str], None] | None = print,
    backend: Backend | str = "local",
) -> dict:
    """Run (or finish) an evaluation; returns the content of ``eval_info.json``.

    ``workers`` episodes run at a time on ``backend`` (a
    :class:`~baxter_imitate.parallel.Backend`: ``"local"`` processes, 1 runs in this process;
    or ``"ray"`` tasks). Neither changes the result nor the settings it is stored under.

    Raises:
        ValueError: if ``out`` holds an evaluation with other settings, or for bad settings
            (unknown policy, task, too many episodes, unusable checkpoints).

    """
    import mujoco
    import torch

    import baxter_imitate
    from baxter_imitate.evaluation.registry import resolve_policy

    say = log or (lambda _m: None)
    out = Path(out)
    seeds = episode_seeds(
        settings.task,
        settings.object_set,
        settings.episodes,
        settings.protocol_version,
        split=settings.split,
        person_set=settings.person_set,
    )
    from baxter_imitate.learning.checkpoint import file_sha256
    from baxter_imitate.learning.shipped import expand_checkpoints

    # settings keep shipped:<name> as given; the files behind it are hashed below
    checkpoint_files = expand_checkpoints(settings.checkpoints)
    missing = [c for c in checkpoint_files if not Path(c).exists()]
    if missing:
        raise ValueError(f"no checkpoint at {', '.join(missing)}")
    resolve_policy(settings.policy)  # a wrong name fails before anything is written
    tasks_of = {c: trained_on(c) for c in checkpoint_files}  # each file read once
    seen = [t for t in tasks_of.values() if t is not None]
    unseen = any(settings.task not in t.split("+") for t in seen) if seen else None
    if unseen:
        say(f"{settings.task} is a task the checkpoints did not all train on (trained on "
            f"{', '.join(dict.fromkeys(seen))}): task transfer")  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    marker = out / "settings.json"
    wanted = settings.to_dict()
    if marker.exists():
        try:
            stored = json.loads(marker.read_text())
            if not isinstance(stored, dict):
                raise ValueError(f"a JSON {type(stored).__name__}")
        except ValueError as err:  # UnicodeDecodeError is one too
            raise ValueError(
                f"{marker} is damaged (not the JSON object eval writes: {err}); if this is "
                f"the command that started {out}, delete it and rerun (the finished episodes "
                "are kept), else choose another --out"
            ) from err
        # a folder written before a setting existed ran at that setting's default
        defaults = EvalSettings(policy=settings.policy, task=settings.task).to_dict()
        stored = {k: stored.get(k, defaults[k]) for k in wanted} | stored
        if stored != wanted:
            diff = [k for k in wanted if stored.get(k) != wanted[k]]
            raise ValueError(
                f"{out} holds an evaluation with other settings ({', '.join(diff)}); rerun "
                "the same command to finish it, or choose another --out"
            )
    # written with the first finished episode, so a run that fails before one (a policy
    # that cannot be built from these options) leaves nothing to refuse its corrected command
    unmarked = not marker.exists()
    journal = out / "episodes.jsonl"
    done = _finished(journal)
    todo = [(i, s) for i, s in enumerate(seeds) if i not in done]
    if done:
        say(f"resuming {out}: {len(done)} of {len(seeds)} episodes already finished")
    start = time.perf_counter()
    if todo:
        from tqdm import tqdm

        bar = tqdm(total=len(seeds), initial=len(done), desc=f"{settings.policy} {settings.task}",
                   unit="ep", disable=not progress)  # fmt: skip

        def video_name(i: int) -> str | None:
            return f"episode_{i:03d}.mp4" if i < videos else None

        def record(result: dict) -> None:
            nonlocal unmarked
            if unmarked:
                marker.write_text(json.dumps(wanted, indent=1, sort_keys=True))
                unmarked = False
            done[result["index"]] = result
            with open(journal, "a") as f:
                f.write(json.dumps(result) + "\n")
                f.flush()
                os.fsync(f.fileno())
            wins = sum(r["flags"].get("is_success", False) for r in done.values())
            bar.set_postfix(success=f"{wins}/{len(done)}", refresh=False)
            bar.update()

        jobs = [(i, s, video_name(i)) for i, s in todo]
        try:
            parallel.run(
                _episode, jobs, record, out, max(1, workers), backend, _init_worker, (settings,)
            )
        finally:
            _close_worker()  # the env of a run in this process (one local worker)
            bar.close()
    records = [done[i] for i in sorted(done)]
    info = {
        "settings": wanted,
        "protocol_version": settings.protocol_version,
        "split": settings.split,
        "action_help": settings.action_help.label(),
        "versions": {
            "baxter_imitate": baxter_imitate.__version__,
            "mujoco": mujoco.__version__,
            "torch": torch.__version__,
        },
        "checkpoints": [
            {"path": c, "sha256": file_sha256(c), "trained_on": tasks_of[c]}
            for c in checkpoint_files
        ],
        "unseen_task": unseen,
        "aggregate": aggregate(settings.task, records),
        "episodes": records,
        "wall_s_this_run": time.perf_counter() - start,
    }
    tmp = out / "eval_info.json.tmp"
    tmp.write_text(json.dumps(info, indent=1))
    os.replace(tmp, out / "eval_info.json")
    agg = info["aggregate"]
    say(
        f"{settings.policy} on {settings.task}/{settings.object_set} ({settings.split}"
        + ("" if settings.person_set == "train" else f", {settings.person_set} person")
        + ("" if not settings.action_help.active else f", help {settings.action_help.label()}")
        + "): "
        + ", ".join(
            f"{f} {agg[f]['count']}/{agg['episodes']} "
            f"[{agg[f]['wilson95'][0]:.2f}, {agg[f]['wilson95'][1]:.2f}]"
            for f in FLAGS[settings.task]
        )
        + (
            f", beads {agg['mean_beads_in_target']:.2f}"
            if agg["mean_beads_in_target"] is not None
            else ""
        )
        + "".join(
            f", median {measure_text(name, m['median'])}"
            for name, m in agg["measures"].items()
            if m["median"] is not None
        )
    )
    return info


# ---------------------------------------------------------------------------- CLI
def help_settings(task: str, action_help: str, hold_wrist, command_lead) -> dict:
    """``hold_wrist`` and ``command_lead`` from ``--action-help`` and its two overrides."""
    from baxter_imitate.evaluation.action_help import help_for

    chosen = help_for(action_help, task)
    lead = chosen.command_lead if command_lead is None else command_lead
    if command_lead is not None and command_lead <= 0:  # --command-lead 0: no lead
        lead = None
    return {"hold_wrist": hold_wrist or chosen.hold_wrist, "command_lead": lead}


def _cmd_eval(args) -> int:
    settings = EvalSettings(
        policy=args.policy,
        task=args.task,
        object_set=args.object_set,
        episodes=args.episodes,
        checkpoints=tuple(str(c) for c in args.checkpoint or ()),
        options=tuple(sorted(dict(map(arguments.parse_key_value, args.policy_arg or ())).items())),
        env_version=args.env_version,
        image_size=args.image_size,
        split=args.split,
        person_set=args.person_set,
        **help_settings(args.task, args.action_help, args.hold_wrist, args.command_lead),
    )
    evaluate(
        settings,
        args.out,
        workers=args.workers,
        videos=args.videos,
        progress=not args.no_progress,
        backend=arguments.backend_from_args(args),
    )
    print(f"wrote {Path(args.out) / 'eval_info.json'}")
    return 0


def add_cli(subparsers) -> None:
    """Register ``eval`` on the CLI's subparsers."""
    from baxter_imitate.evaluation.action_help import HELP_CHOICES, HOLD_WRIST_MODES
    from baxter_imitate.evaluation.protocol import PERSON_KEY, SPLITS

    p = subparsers.add_parser("eval", help="score a policy on the protocol's episodes")
    p.add_argument("--policy", required=True, help="expert, hold_still, hierarchy, or module:Class")
    p.add_argument("--checkpoint", action="append", help="a checkpoint file (repeatable)")
    p.add_argument("--task", choices=tuple(FLAGS), default="pour")
    p.add_argument("--object-set", choices=("train", "novel"), default="novel")
    p.add_argument(
        "--split",
        choices=SPLITS,
        default="test",
        help="protocol episodes: test (report) or val (make every choice here)",
    )
    p.add_argument("--person-set", choices=tuple(PERSON_KEY), default="train",
                   help="the demonstrator's appearance set")  # fmt: skip
    p.add_argument("--episodes", type=int, default=50, help="the protocol group's first N seeds")
    p.add_argument(
        "--action-help",
        choices=HELP_CHOICES,
        default="none",
        help="help the policy's joint targets get: none, or the task's command lead and "
        "wrist hold (baxter_imitate.evaluation.action_help)",
    )
    p.add_argument("--hold-wrist", choices=HOLD_WRIST_MODES, default=None,
                   help="override the help's wrist hold")  # fmt: skip
    p.add_argument("--command-lead", type=float, default=None,
                   help="override the help's command lead (env steps; 0: none)")  # fmt: skip
    p.add_argument("--workers", type=int, default=1, help="episodes run at a time")
    p.add_argument("--videos", type=int, default=0, help="MP4s of the first K episodes")
    p.add_argument("--env-version", type=int, default=None, help="default: the newest")
    p.add_argument("--image-size", type=int, default=128)
    p.add_argument("--policy-arg", action="append", metavar="KEY=VALUE", help="policy option")
    p.add_argument("--out", type=Path, required=True, help="the results folder")
    p.add_argument("--no-progress", action="store_true")
    arguments.add_backend_arguments(p)
    p.set_defaults(func=_cmd_eval)
