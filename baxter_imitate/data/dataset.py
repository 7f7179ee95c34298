"""A MIME-like paired dataset: human videos and robot demonstrations, generated and stored.

The paper trains on MIME: pairs of a third-person human video and a kinesthetic robot
demonstration of the same task with the same objects, paired but not aligned in time. This
module generates the equivalent from the simulated tasks (:func:`generate`), stores it as
one HDF5 file per task (format :data:`FORMAT_VERSION`, robomimic style) and reads it back
(:func:`open_dataset`, :func:`read_demo`, :func:`replay_options`); the PyTorch datasets
live in :mod:`baxter_imitate.data.loaders`. The file's every attribute and array is
described in the manual's Dataset page (``docs/dataset.md``).

Every demo is one :class:`~baxter_imitate.tasks.config.TaskConfig` played twice, by the
scripted robot expert (recorded from its ``head`` camera at :data:`ROBOT_RECORD_HZ`, twice
per control step, so that :data:`N_STEPS` = 200 steps are a true subsample) and by the
scripted person (the ``third_person`` camera, at their own varied pace); both are brought to
200 steps, as in the paper, and the raw lengths and time warps are kept so the misalignment
is known. Only demos whose two performances succeed are kept (a failure is retried and
counted); ``action_noise`` makes off-path data for the inverse model instead, kept whether
it succeeds or not.

Why it is built this way: demo ``i`` of a split draws its seeds from
``SeedSequence(seed, spawn_key=(split, i, attempt))``, so the file does not depend on the
number of workers or the order they finish in; each worker writes a finished demo to its own
part file (a temporary name, then a rename) and the parent assembles the file and renames it
into place, so a kill leaves either a complete file or the parts a rerun resumes from, and a
writer lock keeps a second run off the same file. Workers run on a
:mod:`baxter_imitate.parallel` backend (local processes or Ray); the bytes are the same on
either.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import shlex
import shutil
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from baxter_imitate import arguments, parallel
from baxter_imitate.parallel import Backend
from baxter_imitate.tasks.registry import TASKS, latest_env_id, task_info

FORMAT_VERSION = 2
N_STEPS = 200  # = baxter_imitate.tasks.sim.DEMO_STEPS; literal so reading a file loads no simulator
# The robot's head video and state are recorded twice per 10 Hz control step, so that the
# expert's 115-145 control steps give 231-291 raw frames and 200 is a true subsample.
ROBOT_RECORD_HZ = 20
SPLITS = ("train", "val", "test")
SPLIT_KEYS = {"train": 0, "val": 1, "test": 2}
DEFAULT_COUNTS = {"train": 230, "val": 29, "test": 30}
SPLIT_OBJECT_SETS = {"train": "train", "val": "train", "test": "novel"}
ENV_VERSION = 1  # the environment version the demos are played in
# The version of the demos' bytes: bump it with any change that alters what `generate`
# writes for the same settings (the world, a task, an expert, the person, rendering,
# subsampling). A complete file or a resumed run is refused only across data versions, so
# a release that leaves the demos alone keeps every file, and every result trained on one.
DATA_VERSION = 1
# Files written before the data version was recorded name their release instead; these
# releases wrote data version 1 (their generating code is the same, and their demos were
# compared byte for byte with this release's).
_DATA_VERSION_OF_RELEASE = {"0.7.0": 1, "0.8.0": 1}
ENV_IDS = {task: latest_env_id(task) for task in TASKS}
MAX_ATTEMPTS = 20
MAX_ACTION_NOISE = 20.0  # degrees: beyond it the arm leaves the workspace, not the path
NOISE_CORRELATION_S = 1.0
COMPRESSION = {"compression": "gzip", "compression_opts": 4}


class DatasetError(ValueError):
    """A dataset file that is missing a part, of another format, or cannot be used as asked."""


# what h5py raises for damaged bytes, from wherever it first reads them: it reads lazily, so
# a damaged group or dataset surfaces only when something looks inside it
H5_DAMAGE = (OSError, RuntimeError, KeyError)


# h5py's KeyErrors for a name that is simply not there: a caller's mistake, not damage
_MISSING = ("doesn't exist", "component not found", "can't locate attribute")


def is_h5py_damage(err: BaseException) -> bool:
    """True if ``err`` is h5py failing to read a file's bytes.

    Not a name that is missing, nor an error of the code that reads the file: raised inside
    h5py, which the innermost frame of its traceback tells.
    """
    if not isinstance(err, H5_DAMAGE) or (
        isinstance(err, KeyError) and any(m in str(err) for m in _MISSING)
    ):
        return False
    tb = err.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb is not None and str(tb.tb_frame.f_globals.get("__name__", "")).startswith("h5py")


def _generate_command(out: Path, settings_json: str | None) -> str | None:
    """The ``baxter-imitate generate`` command that wrote ``out`` (its stored settings)."""
    try:
        s = json.loads(settings_json)
        words = ["baxter-imitate", "generate", "--task", str(s["task"]), "--out", str(out)]
        for split in SPLITS:
            words += [f"--n-{split}", str(int(s[f"n_{split}"]))]
        words += ["--image-size", str(int(s["image_size"])), "--seed", str(int(s["seed"]))]
        if s.get("action_noise"):
            words += ["--action-noise", f"{float(s['action_noise']):g}"]
    except (TypeError, ValueError, KeyError):  # no settings, or damaged ones
        return None
    return shlex.join(words)


def damaged_file_error(
    path: str | Path, err: BaseException, settings_json: str | None = None, where: str = ""
) -> DatasetError:
    """The error for a dataset file h5py cannot read: the file, what is wrong, how to remake it.

    Args:
        path: the dataset file.
        err: h5py's error (the caller chains it: ``raise ... from err``).
        settings_json: the file's stored ``settings`` attribute when it could be read: the
            message then gives the exact command that regenerates the file.
        where: what was being read (``"train/demo_3 step 17"``), when past the open.

    """
    path = Path(path)
    text = str(err)
    reason = text[text.rfind("(") + 1 : text.rfind(")")] if text.endswith(")") else text
    try:
        empty = path.stat().st_size == 0
    except OSError:
        empty = None  # gone
    if empty is None:
        what = "cannot be opened: it was moved or deleted while in use"
    elif empty:
        what = "is empty (0 bytes)"
    elif "file signature not found" in text:
        what = (
            "is not an HDF5 file (no HDF5 signature: a file of another kind, or one damaged at "
            "its start)"
        )
    elif "truncated file" in text:
        sizes = re.search(r"\beof = (\d+).*stored_eof = (\d+)", text)
        got = f" ({sizes[1]} of its {sizes[2]} bytes)" if sizes else ""
        what = f"is truncated{got}: cut off by a crash, a full disk or an incomplete copy"
    else:
        what = f"is damaged (corrupt HDF5 data: {reason})"
    if where:
        what += f", found reading {where}"
    return DatasetError(f"{path} {what}; {_regenerate(path, settings_json)}")


def without_worker_traceback(err: DatasetError) -> DatasetError:
    """A :class:`DatasetError` from a ``DataLoader`` worker, with its own message alone.

    torch re-raises a worker's exception in the main process with the worker's whole
    traceback as its message; a command line should print just the line that names the file
    and the fix. Any other error is returned as it is.
    """
    text, marker = str(err), f"{DatasetError.__module__}.DatasetError: "
    if not text.startswith("Caught DatasetError") or marker not in text:
        return err
    return DatasetError(text.rsplit(marker, 1)[1].strip())


def _regenerate(path: Path, settings_json: str | None) -> str:
    """What to do about a damaged or unfinished dataset file: delete it, run its command."""
    command = _generate_command(path, settings_json)
    if command:
        return f"delete it and regenerate it with `{command}` (the command that wrote it)"
    return (
        "delete it and rerun the `baxter-imitate generate --task ... --out "
        f"{shlex.quote(str(path))}` command that wrote it to regenerate it"
    )


# ---------------------------------------------------------------------------- settings
@dataclasses.dataclass(frozen=True)
class GenerateSettings:
    """What a dataset file is generated from; a rerun must ask for exactly the same."""

    task: str
    n_train: int = DEFAULT_COUNTS["train"]
    n_val: int = DEFAULT_COUNTS["val"]
    n_test: int = DEFAULT_COUNTS["test"]
    image_size: int = 128
    seed: int = 0
    action_noise: float = 0.0

    def __post_init__(self) -> None:
        if self.task not in ENV_IDS:
            raise ValueError(f"task must be one of {sorted(ENV_IDS)}, got {self.task!r}")
        for split in SPLITS:
            n = getattr(self, f"n_{split}")
            if not isinstance(n, int | np.integer) or n < 0:
                raise ValueError(f"--n-{split} must be a non-negative integer, got {n!r}")
        if sum(self.counts().values()) == 0:
            raise ValueError("nothing to generate: --n-train, --n-val and --n-test are all 0")
        if not isinstance(self.image_size, int | np.integer) or not 16 <= self.image_size <= 512:
            raise ValueError(f"--image-size must be an integer in [16, 512], got {self.image_size}")
        if not isinstance(self.seed, int | np.integer) or self.seed < 0:
            raise ValueError(f"--seed must be a non-negative integer, got {self.seed!r}")
        if not 0.0 <= float(self.action_noise) <= MAX_ACTION_NOISE:
            raise ValueError(
                f"--action-noise is a joint noise in degrees in [0, {MAX_ACTION_NOISE:g}], got "
                f"{self.action_noise!r}"
            )

    def counts(self) -> dict[str, int]:
        """Demos per split."""
        return {split: int(getattr(self, f"n_{split}")) for split in SPLITS}

    def to_dict(self) -> dict:
        """The settings as stored in the file (plus the format version and step count)."""
        d = {
            k: v if k == "task" else int(v)
            for k, v in dataclasses.asdict(self).items()
            if k != "action_noise"
        }
        if self.action_noise:  # absent when 0, so files written before the option still match
            d["action_noise"] = float(self.action_noise)
        d["n_steps"] = N_STEPS
        d["format_version"] = FORMAT_VERSION
        # a resumed run must not mix demos of another env version or generator
        d["env_version"] = ENV_VERSION
        d["data_version"] = DATA_VERSION
        return d


def _comparable_settings(stored: dict) -> dict:
    """Stored settings as :meth:`GenerateSettings.to_dict` writes them now.

    Settings written before :data:`DATA_VERSION` name the package release instead; a
    release known to have written the same bytes stands for its data version.
    """
    if not isinstance(stored, dict) or "data_version" in stored or "package_version" not in stored:
        return stored
    stored = dict(stored)
    release = stored.pop("package_version")
    stored["data_version"] = _DATA_VERSION_OF_RELEASE.get(release, f"unknown (release {release})")
    return stored


def demo_seeds(seed: int, split: str, index: int, attempt: int) -> tuple[int, int]:
    """``(config_seed, demo_seed)`` of a demo attempt, each in ``[0, 2**63)``."""
    ss = np.random.SeedSequence(int(seed), spawn_key=(SPLIT_KEYS[split], int(index), int(attempt)))
    a, b = ss.generate_state(2, dtype=np.uint64) >> np.uint64(1)
    return int(a), int(b)


def subsample_indices(raw_length: int, n: int = N_STEPS) -> np.ndarray:
    """Indices into a raw sequence of ``raw_length`` that bring it to ``n`` steps.

    ``round(linspace(0, raw_length - 1, n))``: a longer sequence is subsampled, a shorter
    one repeats frames; the first and last frames are always kept.
    """
    if raw_length < 1:
        raise ValueError("cannot subsample an empty sequence")
    return np.round(np.linspace(0, raw_length - 1, n)).astype(np.int32)


# ---------------------------------------------------------------------------- one demo
class _AttemptError(Exception):
    """An expert attempt that did not succeed (the demo is retried with new seeds)."""


def _flags(obj) -> dict:
    """JSON-ready dict of a success-flags object (dict, dataclass or namedtuple)."""
    if dataclasses.is_dataclass(obj):
        obj = dataclasses.asdict(obj)
    elif hasattr(obj, "_asdict"):
        obj = obj._asdict()
    elif not isinstance(obj, dict):
        return {"value": _plain(obj)}
    return {str(k): _plain(v) for k, v in obj.items()}


def _plain(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    return v


def _first_words(err: Exception, n: int = 6) -> str:
    """The start of an error message, without numbers: a reason that can be counted."""
    words = [w for w in str(err).split() if not any(c.isdigit() for c in w)]
    return " ".join(words[:n])


def _renderer(cache: dict, key: str, model, image_size: int):
    from baxter_imitate.world.rendering import Renderer

    r = cache.get(key)
    if r is None or r.width != image_size:
        if r is not None:
            r.close()
        r = cache[key] = Renderer(model, image_size, image_size)
    else:
        r.set_model(model)
    return r


def joint_noise(rng: np.random.Generator, steps: int, std_deg: float) -> np.ndarray:
    """``(steps, 16)`` smooth arm-joint offsets: an Ornstein-Uhlenbeck process per joint.

    Stationary standard deviation ``std_deg`` degrees, correlation time
    :data:`NOISE_CORRELATION_S` (a drift that builds up and decays over about a second, like
    a policy's error, not jitter); zero on the two gripper commands.
    """
    from baxter_imitate.world.dynamics import CONTROL_HZ

    decay = np.exp(-1.0 / (CONTROL_HZ * NOISE_CORRELATION_S))
    std = np.deg2rad(std_deg)
    noise = np.zeros((steps, 16))
    x = rng.normal(0.0, std, 14)
    for n in range(steps):
        noise[n, :14] = x
        x = decay * x + np.sqrt(1.0 - decay**2) * rng.normal(0.0, std, 14)
    return noise


def _robot_demo(
    config, image_size: int, cache: dict, noise_std: float = 0.0, noise_seed: int = 0
) -> dict:
    """Play the scripted expert on ``config``; raw head frames, states and actions.

    With ``noise_std`` > 0, each executed action is the plan's plus that step's offset of
    :func:`joint_noise` (drawn from ``noise_seed``), and the demo is kept whether or not it
    succeeds: such demos are data for the inverse model, whose labels are the joints the
    robot really reached (hindsight).
    """
    from baxter_imitate.tasks.experts.robot import plan_robot_trajectory
    from baxter_imitate.tasks.sim import CONTROL_HZ, TaskSim

    try:
        sim = TaskSim(config, ENV_VERSION)
    except RuntimeError as err:
        raise _AttemptError(f"robot start: {_first_words(err)}") from err
    try:
        trajectory = plan_robot_trajectory(sim)
    except RuntimeError as err:
        raise _AttemptError(f"robot plan: {_first_words(err)}") from err
    renderer = _renderer(cache, "robot", sim.model, image_size)
    frames, states = [], []

    def record() -> None:
        frames.append(renderer.render(sim.data, "head"))
        states.append(sim.agent_pos())

    record()
    every = sim.substeps * CONTROL_HZ // ROBOT_RECORD_HZ
    noisy = noise_std > 0
    if noisy:
        rng = np.random.default_rng(np.random.SeedSequence(noise_seed, spawn_key=(1,)))
        trajectory = np.asarray(trajectory) + joint_noise(rng, len(trajectory), noise_std)
    for row in trajectory:
        sim.step(row, observer=record, observe_every=every)
    info = _flags(sim.success_info())
    if not noisy and not info.get("is_success"):
        failed = [k for k in task_info(config.task).flags if k in info and not info[k]]
        raise _AttemptError("robot " + ("not " + "/".join(failed) if failed else "failed"))
    return {
        "frames": np.stack(frames),
        "states": np.stack(states).astype(np.float32),
        "actions": np.asarray(trajectory, dtype=np.float32),
        "info": info,
        "model": sim.model,
    }


def _human_demo(config, demo_seed: int, image_size: int, renderer):
    from baxter_imitate.tasks.experts.human import seeded_human_demo

    demo = seeded_human_demo(config, demo_seed, image_size, renderer, ENV_VERSION)
    flags = _flags(demo.success)
    if "is_success" in flags and not flags["is_success"]:
        raise _AttemptError("human demonstrator failed")
    return demo, flags


def make_demo(
    task: str,
    split: str,
    index: int,
    seed: int,
    image_size: int,
    renderers: dict | None = None,
    action_noise: float = 0.0,
) -> dict:
    """Generate demo ``index`` of ``split``: retry attempts until both experts succeed.

    Args:
        task: ``"pour"`` or ``"place"``.
        split: ``"train"``, ``"val"`` or ``"test"`` (its object set: :data:`SPLIT_OBJECT_SETS`).
        index: the demo's index in the split.
        seed: the dataset's seed.
        image_size: side of the images.
        renderers: a dict in which the renderers are cached between calls (a worker keeps
            one), or ``None`` for renderers that are closed at the end.
        action_noise: standard deviation (degrees) of the joint noise added to the robot
            expert's actions (:func:`joint_noise`, seeded by the attempt's ``demo_seed``);
            0 plays the plan as it is. Noisy robot demos are kept even when they fail.

    Returns:
        ``{"arrays": {path: ndarray}, "attrs": {name: value}}`` in the file layout.

    Raises:
        RuntimeError: if :data:`MAX_ATTEMPTS` attempts all fail.

    """
    from baxter_imitate.tasks.config import sample_task_config
    from baxter_imitate.world.rendering import RenderingError

    cache = {} if renderers is None else renderers
    reasons: list[str] = []
    try:
        for attempt in range(MAX_ATTEMPTS):
            config_seed, demo_seed = demo_seeds(seed, split, index, attempt)
            config = sample_task_config(
                task, np.random.default_rng(config_seed), SPLIT_OBJECT_SETS[split]
            ).with_actor("robot")
            try:
                robot = _robot_demo(config, image_size, cache, action_noise, demo_seed)
                renderer = _renderer(cache, "human", robot["model"], image_size)
                try:
                    human, human_flags = _human_demo(config, demo_seed, image_size, renderer)
                except RuntimeError as err:
                    if isinstance(err, RenderingError):
                        raise
                    raise _AttemptError(f"human: {_first_words(err)}") from err
            except _AttemptError as err:
                reasons.append(str(err))
                continue
            meta = {
                "index": int(index),
                "split": split,
                "attempt": int(attempt),
                "config_seed": config_seed,
                "demo_seed": demo_seed,
                "failure_reasons": json.dumps(reasons),
            }
            return _assemble(robot, human, human_flags, config, image_size, meta)
    finally:
        if renderers is None:
            for r in cache.values():
                r.close()
    raise RuntimeError(
        f"demo {index} of the {split} split failed {MAX_ATTEMPTS} attempts in a row "
        f"({Counter(reasons).most_common(3)}); the experts cannot do this task reliably"
    )


def action_labels(raw_agent_pos: np.ndarray, raw_actions: np.ndarray) -> np.ndarray:
    """The action label of every raw frame: its arm joints and the gripper command then.

    Raw frame ``j`` (20 Hz) was recorded during control step ``(j - 1) // 2`` (frame 0 at
    the start, under the first step's command), so its gripper command is that step's.

    Args:
        raw_agent_pos: (T_raw, 16) observations at 20 Hz, ``T_raw = 2 T + 1``.
        raw_actions: (T, 16) actions at 10 Hz.

    """
    from baxter_imitate.world.dynamics import CONTROL_HZ

    per_step = ROBOT_RECORD_HZ // CONTROL_HZ
    frames = np.arange(len(raw_agent_pos))
    step = np.clip((frames - 1) // per_step, 0, len(raw_actions) - 1)
    labels = np.array(raw_agent_pos, dtype=np.float32, copy=True)
    labels[:, 14:] = raw_actions[step, 14:]
    return labels


def _assemble(robot: dict, human, human_flags: dict, config, size: int, meta: dict) -> dict:
    """Bring both performances to :data:`N_STEPS` and lay them out as the file stores them."""
    raw_len = len(robot["frames"])
    idx = subsample_indices(raw_len)
    video = np.asarray(human.video, dtype=np.uint8)
    if video.shape != (N_STEPS, size, size, 3):
        raise RuntimeError(
            f"record_human_demo returned a video of shape {video.shape}, expected "
            f"{(N_STEPS, size, size, 3)}"
        )
    arrays = {
        "human/images": video,
        "human/time_warp": np.asarray(human.time_warp, dtype=np.float64),
        "robot/images": robot["frames"][idx],
        "robot/agent_pos": robot["states"][idx],
        "robot/actions": action_labels(robot["states"], robot["actions"])[idx],
        "robot/time_index": idx,
        "robot/time": idx.astype(np.float64) / ROBOT_RECORD_HZ,
        "robot/raw_agent_pos": robot["states"],
        "robot/raw_actions": robot["actions"],
    }
    attrs = {
        **meta,
        "num_samples": N_STEPS,
        "config": config.to_json(),
        "object_set": config.object_set,
        "robot_raw_length": int(raw_len),
        "robot_record_hz": ROBOT_RECORD_HZ,
        "human_raw_length": int(human.raw_length),
        "robot_success": json.dumps(robot["info"], sort_keys=True),
        "human_success": json.dumps(human_flags, sort_keys=True),
        "human_beads_in_target": float(getattr(human, "beads_in_target", 0.0) or 0.0),
        "human_speed": float(getattr(human, "speed", 1.0)),
    }
    return {"arrays": arrays, "attrs": attrs}


def write_demo_group(group: h5py.Group, demo: dict) -> None:
    """Write a demo's arrays and attributes into ``group``; ``complete=True`` goes last."""
    for path, arr in demo["arrays"].items():
        if arr.dtype == np.uint8 and arr.ndim == 4:
            group.create_dataset(path, data=arr, chunks=(1, *arr.shape[1:]), **COMPRESSION)
        else:
            group.create_dataset(path, data=arr)
    for key, value in demo["attrs"].items():
        group.attrs[key] = value
    group.attrs["complete"] = True


# ---------------------------------------------------------------------------- workers
_WORKER: dict = {}


def _part_path(parts: Path, split: str, index: int) -> Path:
    return parts / split / f"demo_{index}.h5"


def _work(
    parts: str,
    task: str,
    split: str,
    index: int,
    seed: int,
    image_size: int,
    action_noise: float = 0.0,
) -> dict:
    """Worker job: generate one demo and write it atomically as a part file under ``parts``."""
    start, cpu = time.perf_counter(), time.process_time()
    demo = make_demo(task, split, index, seed, image_size, _WORKER, action_noise)
    final = _part_path(Path(parts), split, index)
    final.parent.mkdir(parents=True, exist_ok=True)  # a Ray task's scratch folder is empty
    tmp = final.with_name(f"{final.name}.tmp{os.getpid()}")
    with h5py.File(tmp, "w") as f:
        write_demo_group(f.create_group("demo"), demo)
    os.replace(tmp, final)
    return {
        "split": split,
        "index": index,
        "attempt": demo["attrs"]["attempt"],
        "seconds": time.perf_counter() - start,
        "cpu_seconds": time.process_time() - cpu,
    }


# ---------------------------------------------------------------------------- generate
def _parts_dir(out: Path) -> Path:
    return out.with_name(out.name + ".parts")


def _check_existing(out: Path, settings: GenerateSettings) -> bool:
    """True if ``out`` is a complete file of these settings; raise if it is anything else."""
    try:
        f = open_dataset(out)
    except DatasetError as err:
        raise DatasetError(
            f"{out} exists but is not a usable dataset ({err}); delete it or choose another --out"
        ) from err
    with f:
        stored = _comparable_settings(json.loads(f.attrs.get("settings", "{}")))
    if stored != settings.to_dict():
        diff = {k: (stored.get(k), v) for k, v in settings.to_dict().items() if stored.get(k) != v}
        raise DatasetError(
            f"{out} was generated with other settings ("
            + ", ".join(f"{k}: file {a!r}, asked {b!r}" for k, (a, b) in diff.items())
            + "); choose another --out or delete the file"
        )
    return True


def _prepare_parts(parts: Path, settings: GenerateSettings, out: Path) -> None:
    marker = parts / "settings.json"
    if parts.exists():
        try:
            stored = _comparable_settings(json.loads(marker.read_text()))
        except (OSError, ValueError) as err:
            raise DatasetError(
                f"{parts} (an interrupted run's demos) has no readable settings.json; "
                "delete that folder or choose another --out"
            ) from err
        if stored != settings.to_dict():
            raise DatasetError(
                f"{parts} holds an interrupted run of {out} with other settings ({stored}); "
                "rerun that command to finish it, or delete the folder, or choose another --out"
            )
    else:
        parts.mkdir(parents=True)
        tmp = parts / f"settings.json.tmp{os.getpid()}"
        tmp.write_text(json.dumps(settings.to_dict(), sort_keys=True))
        os.replace(tmp, marker)
    for split in SPLITS:
        (parts / split).mkdir(exist_ok=True)
        for stale in (parts / split).glob("*.tmp*"):
            stale.unlink()


def _env_kwargs(settings: GenerateSettings) -> dict:
    return {"image_size": settings.image_size, "cameras": ["head"]}


def _consolidate(out: Path, parts: Path, settings: GenerateSettings) -> dict:
    """Copy every part into ``<out>.tmp``, rename it to ``out``; return the failure counts."""
    import mujoco

    import baxter_imitate
    from baxter_imitate.doctor import versions

    counts = settings.counts()
    tmp = out.with_name(out.name + ".tmp")
    failures = dict.fromkeys(SPLITS, 0)
    reasons: Counter = Counter()
    with h5py.File(tmp, "w") as f:
        env_kwargs = _env_kwargs(settings)
        a = f.attrs
        a["format_version"] = FORMAT_VERSION
        a["package_version"] = baxter_imitate.__version__
        a["mujoco_version"] = mujoco.__version__
        a["versions"] = json.dumps(versions(), sort_keys=True)
        a["task"] = settings.task
        a["env_id"] = ENV_IDS[settings.task]
        a["env_version"] = ENV_VERSION
        a["env_kwargs"] = json.dumps(env_kwargs, sort_keys=True)
        a["env_args"] = json.dumps(
            {"env_name": ENV_IDS[settings.task], "type": "gymnasium", "env_kwargs": env_kwargs}
        )
        a["image_size"] = settings.image_size
        a["n_steps"] = N_STEPS
        a["seed"] = settings.seed
        a["settings"] = json.dumps(settings.to_dict(), sort_keys=True)
        a["splits"] = json.dumps(counts)
        a["object_sets"] = json.dumps(SPLIT_OBJECT_SETS)
        a["total"] = sum(counts.values())
        data = f.create_group("data")
        for split in SPLITS:
            g = data.create_group(split)
            g.attrs["num_demos"] = counts[split]
            g.attrs["object_set"] = SPLIT_OBJECT_SETS[split]
            for i in range(counts[split]):
                part = _part_path(parts, split, i)
                try:
                    with h5py.File(part, "r") as src:
                        f.copy(src["demo"], g, name=f"demo_{i}")
                        failures[split] += int(src["demo"].attrs["attempt"])
                        reasons.update(json.loads(src["demo"].attrs["failure_reasons"]))
                except H5_DAMAGE as err:  # parts are renamed in whole: a disk or copy fault
                    if not is_h5py_damage(err):
                        raise
                    raise DatasetError(
                        f"{part} (a finished demo of an interrupted run) cannot be read "
                        f"({err}); delete it and rerun the same command: that demo is "
                        "generated again"
                    ) from err
        a["failures"] = json.dumps(failures)
        a["failure_reasons"] = json.dumps(dict(sorted(reasons.items())))
        a["complete"] = True
    os.replace(tmp, out)
    shutil.rmtree(parts)
    return failures


def generate(
    task: str,
    out: str | Path,
    n_train: int = DEFAULT_COUNTS["train"],
    n_val: int = DEFAULT_COUNTS["val"],
    n_test: int = DEFAULT_COUNTS["test"],
    image_size: int = 128,
    seed: int = 0,
    workers: int | None = None,
    progress: bool = True,
    log: Callable[[str], None] | None = print,
    action_noise: float = 0.0,
    backend: Backend | str = "local",
) -> dict:
    """Generate (or finish, or confirm) the paired dataset file of a task.

    Args:
        task: ``"pour"`` or ``"place"``.
        out: the HDF5 file to write.
        n_train: demos of the train split (``train`` object set).
        n_val: demos of the val split (``train`` object set).
        n_test: demos of the test split (``novel`` object set, fresh positions).
        image_size: side of every image.
        seed: the dataset's seed (see the module docstring).
        workers: demos generated at a time (default: all cores, or all CPUs of the Ray
            cluster at ``backend.ray_address``); 1 with the local backend runs in this
            process.
        progress: show a progress bar.
        log: where to print one-line messages (``None``: silent).
        action_noise: joint noise (degrees) on the robot expert's actions, for inverse-model
            data off the demonstrated path (see :func:`make_demo`); recorded in the settings.
        backend: where the workers run (:class:`~baxter_imitate.parallel.Backend`:
            ``"local"`` processes or ``"ray"`` tasks). The file does not depend on it, and a
            run interrupted on one backend resumes on the other.

    Returns:
        A summary: ``{"out", "status" ("exists" | "generated"), "generated", "resumed",
        "seconds", "workers", "backend", "demos_per_minute_per_worker", "cpu_seconds_per_demo",
        "failures", "bytes"}`` (only ``out``, ``status``, ``generated`` and ``bytes`` when
        the file was already complete).

    Worker processes are started with ``spawn``: a script that calls this with
    ``workers > 1`` must do so under ``if __name__ == "__main__":``.

    One run at a time writes ``out``: it holds the lock ``<out>.lock``
    (:class:`~baxter_imitate.data.locking.WriterLock`) from before it looks at ``out`` until the
    file is complete; the kernel drops the lock of a run that dies, even by ``kill -9``.

    Raises:
        DatasetError: if ``out`` (or its parts folder) holds data of other settings.
        LockedError: (a ``RuntimeError``) if another live run is writing ``out``.
        RuntimeError: if a worker dies (finished demos are kept; rerun to resume).

    """
    from baxter_imitate.data.locking import WriterLock

    settings = GenerateSettings(task, n_train, n_val, n_test, image_size, seed, action_noise)
    backend = Backend(backend) if isinstance(backend, str) else backend
    out = Path(out)
    say = log or (lambda _msg: None)
    out.parent.mkdir(parents=True, exist_ok=True)
    with WriterLock(out, log=say):
        return _generate_locked(settings, out, workers, progress, say, backend)


def _generate_locked(
    settings: GenerateSettings, out: Path, workers, progress, say, backend: Backend
) -> dict:
    """:func:`generate`'s work, done while holding the writer lock of ``out``."""
    task, seed, image_size = settings.task, settings.seed, settings.image_size
    if out.exists() and _check_existing(out, settings):
        say(f"{out} is complete with these settings; nothing to do")
        return {"out": str(out), "status": "exists", "generated": 0, "bytes": out.stat().st_size}
    parts = _parts_dir(out)
    _prepare_parts(parts, settings, out)
    jobs = [
        (split, i)
        for split, n in settings.counts().items()
        for i in range(n)
        if not _part_path(parts, split, i).exists()
    ]
    total = sum(settings.counts().values())
    resumed = total - len(jobs)
    if resumed:
        say(f"resuming: {resumed} of {total} demos already in {parts}")
    start = time.perf_counter()
    busy = cpu = 0.0
    workers_used = 0
    if jobs:
        from tqdm import tqdm

        bar = tqdm(
            total=total, initial=resumed, desc=f"{task} demos", unit="demo", disable=not progress
        )

        def finished(done: dict) -> None:  # in this process, as each demo's part file lands
            nonlocal busy, cpu
            busy, cpu = busy + done["seconds"], cpu + done["cpu_seconds"]
            bar.update()

        demo_jobs = [(task, split, i, seed, image_size, settings.action_noise) for split, i in jobs]
        try:
            workers_used = parallel.run(_work, demo_jobs, finished, parts, workers, backend)
        except parallel.WorkerError as err:
            kept = sum(1 for _ in parts.glob("*/demo_*.h5"))
            raise RuntimeError(
                f"{err}; the {kept} demos finished so far are kept in {parts}; rerun the same "
                "command to generate the rest"
            ) from err
        finally:
            bar.close()
    elapsed = time.perf_counter() - start
    failures = _consolidate(out, parts, settings)
    size = out.stat().st_size
    rate = len(jobs) / busy * 60 if busy > 0 else float("nan")
    say(
        f"wrote {out}: {total} demos ({len(jobs)} generated in {elapsed:.0f} s with "
        f"{workers_used} worker(s), {backend.describe()}, {rate:.1f} demos/min/worker; "
        f"{size / 1e6 / total:.2f} MB/demo; "
        f"retried failures {failures})"
    )
    return {
        "out": str(out),
        "status": "generated",
        "generated": len(jobs),
        "resumed": resumed,
        "seconds": elapsed,
        "workers": workers_used,
        "backend": backend.describe(),
        "demos_per_minute_per_worker": rate,
        "cpu_seconds_per_demo": cpu / len(jobs) if jobs else float("nan"),
        "failures": failures,
        "bytes": size,
    }


# ---------------------------------------------------------------------------- reading
def open_dataset(path: str | Path) -> DatasetFile:
    """Open a dataset file read-only after checking that it is a complete file of this format.

    The file's groups are walked (not its data), so a damaged file fails here; damage
    h5py meets later, inside a ``with`` block of the returned :class:`DatasetFile`, is
    reported the same way.

    Raises:
        FileNotFoundError: if there is no file (the message says how to make one).
        DatasetError: for a file that is not HDF5, truncated or damaged
            (:func:`damaged_file_error`: the message names the file and the command that
            regenerates it), of another format version, or whose generation did not finish.

    """
    path = Path(path)
    if not path.exists():
        hint = f"generate it with `baxter-imitate generate --task pour --out {path}`"
        if _parts_dir(path).exists():
            hint = (
                f"an interrupted generation left its demos in {_parts_dir(path)}: rerun the same "
                "`baxter-imitate generate` command to finish it"
            )
        raise FileNotFoundError(f"no dataset file at {path}; {hint}")
    try:
        f = DatasetFile(path, "r")
    except OSError as err:
        raise damaged_file_error(path, err) from err
    try:
        _check_open(f, path)
    except BaseException as err:
        f.close()
        if is_h5py_damage(err):
            raise damaged_file_error(path, err, f.settings_json) from err
        raise
    return f


class DatasetFile(h5py.File):
    """A dataset file as :func:`open_dataset` returns it: an :class:`h5py.File`, read-only.

    h5py reads lazily, so damage that the checks at open do not reach (a demo's dataset
    headers, its image chunks) surfaces only when a ``with`` block reads that part; the
    block's exit turns h5py's raw error into :func:`damaged_file_error`'s message, which
    names the file and the command that regenerates it.
    """

    settings_json: str | None = None  # the stored ``settings``, read at open

    def __exit__(self, exc_type, exc, tb) -> None:
        path = Path(self.filename) if self.id.valid else None
        super().__exit__(exc_type, exc, tb)
        if path is not None and is_h5py_damage(exc):
            raise damaged_file_error(path, exc, self.settings_json) from exc


def _check_open(f: DatasetFile, path: Path) -> None:
    """Refuse a file of another format or an unfinished one; walk its groups for damage."""
    version = f.attrs.get("format_version")
    if version is None:
        raise DatasetError(
            f"{path} is not a baxter-imitate dataset (no format_version): pass a file that "
            "`baxter-imitate generate` wrote; if it is one, it is damaged: "
            + _regenerate(path, None)
        )
    if int(version) != FORMAT_VERSION:
        raise DatasetError(
            f"{path} has dataset format version {int(version)}; this baxter-imitate "
            f"({_package_version()}) reads format version {FORMAT_VERSION}: regenerate "
            "the file with this version, or install the version that wrote it "
            f"({f.attrs.get('package_version', 'unknown')})"
        )
    settings = f.attrs.get("settings")
    f.settings_json = settings if isinstance(settings, str) else None
    if not f.attrs.get("complete", False) or "data" not in f:
        raise DatasetError(
            f"{path} is incomplete (its writer did not finish, or the file is damaged); "
            + _regenerate(path, f.settings_json)
        )
    # every group's links (symbol tables, B-trees, heaps), not the data: a damaged one
    # fails here rather than at some sample mid-training (about 0.1 s for 300 demos)
    f.visit(lambda _name: None)


def _package_version() -> str:
    import baxter_imitate

    return baxter_imitate.__version__


def split_group(f: h5py.File, split: str) -> h5py.Group:
    """The group of ``split``, or a :class:`DatasetError` listing the splits there are."""
    data = f["data"]
    if split not in data:
        have = ", ".join(
            f"{s} ({data[s].attrs.get('num_demos', len(data[s]))} demos)" for s in data
        )
        raise DatasetError(f"{f.filename} has no split {split!r}; its splits: {have}")
    return data[split]


def demo_names(group: h5py.Group) -> list[str]:
    """The split's demo group names in index order, each checked to be complete."""
    n = int(group.attrs.get("num_demos", len(group)))
    names = [f"demo_{i}" for i in range(n)]
    for name in names:
        if name not in group or not group[name].attrs.get("complete", False):
            path, settings = Path(group.file.filename), group.file.attrs.get("settings")
            raise DatasetError(
                f"{path}: {group.name}/{name} is missing or incomplete: the file is damaged; "
                + _regenerate(path, settings if isinstance(settings, str) else None)
            )
    return names


def pairing_rate(f: h5py.File, split: str = "train") -> float:
    """Dataset steps per control step of the robot expert, averaged over a split's demos.

    A demo's 200 steps subsample the expert's ``T`` control steps (``2T + 1`` raw frames
    at :data:`ROBOT_RECORD_HZ`), so a policy that follows a video at this rate keeps the
    expert's pace: it is how far along the video one env step goes. The learned policies
    take it from the data their models were trained on (:mod:`baxter_imitate.learning.
    trainer` records it), so a new task needs no constant of its own.
    """
    from baxter_imitate.world.dynamics import CONTROL_HZ

    group = split_group(f, split)
    per_step = ROBOT_RECORD_HZ // CONTROL_HZ
    steps = [(group[n]["robot/raw_agent_pos"].shape[0] - 1) / per_step for n in demo_names(group)]
    return float(np.mean([N_STEPS / s for s in steps]))


def robot_steps_shown(time_warp: np.ndarray, robot_time: np.ndarray) -> np.ndarray:
    """For each human frame, the robot step at the moment of the task plan the frame shows.

    The converse of :func:`~baxter_imitate.data.loaders.phase_aligned_frames`: human frame
    ``i`` shows plan time ``time_warp[i]``; the result's entry ``i`` is the first robot step
    whose time (``robot/time``) is at or past it (the last step where the person's plan
    outlasts the robot's recording).

    Args:
        time_warp: ``(T,)`` non-decreasing plan times of the human frames.
        robot_time: ``(T,)`` increasing times of the robot frames.

    Returns:
        ``(T,)`` int64 robot step indices.

    """
    time = np.asarray(robot_time, dtype=np.float64)
    steps = np.searchsorted(time, np.asarray(time_warp, dtype=np.float64) - 1e-9, side="left")
    return np.clip(steps, 0, len(time) - 1).astype(np.int64)


def gripper_lag(f: h5py.File, split: str = "train") -> float | None:
    """How many dataset steps later the person's video shows a gripper switch than the robot's.

    For every switch of a split's demos (the robot's commands of ``robot/actions``, and the
    same commands at the moments the human frames show, :func:`robot_steps_shown`), the
    person's switch frame less the robot's switch step, averaged (``None``: no demo
    switches). A policy that follows the video at the pairing rate and reads a gripper
    cue from its human frames sends the cue's schedule this far ahead, so its gripper
    switches when the robot's did.
    """
    group = split_group(f, split)
    lags: list[int] = []
    for name in demo_names(group):
        demo = group[name]
        robot = demo["robot/actions"][:, 14:16] > 0.5
        shown = robot_steps_shown(demo["human/time_warp"][()], demo["robot/time"][()])
        person = robot[shown]
        for g in range(robot.shape[1]):
            at_robot = np.flatnonzero(np.diff(robot[:, g]))
            at_person = np.flatnonzero(np.diff(person[:, g]))
            lags += [int(p - r) for p, r in zip(at_person, at_robot, strict=False)]
    return float(np.mean(lags)) if lags else None


def gripper_changes(f: h5py.File, split: str = "train") -> int:
    """The most times either gripper's command switches in one of a split's demos.

    The commands (``robot/actions[:, 14:16]``, 1 open, 0 closed) are read as open above
    0.5, so a close ramped over several steps is one switch. Pouring's demos never switch,
    placing's let go once, picking's close once, stacking's close and let go: a gripper
    cue's schedule (:func:`~baxter_imitate.policies.gripper_cue.fit_schedule`) takes at
    most this many switches, so a new task needs no constant of its own.
    """
    group = split_group(f, split)
    most = 0
    for name in demo_names(group):
        opened = group[name]["robot/actions"][:, 14:16] > 0.5
        most = max(most, int(np.count_nonzero(np.diff(opened, axis=0), axis=0).max()))
    return most


def demo_group(f: h5py.File, split: str, index: int) -> h5py.Group:
    """Demo ``index`` of a split, checked complete; a :class:`DatasetError` if out of range."""
    names = demo_names(split_group(f, split))
    if not 0 <= index < len(names):
        raise DatasetError(
            f"the {split} split of {f.filename} has {len(names)} demos; "
            f"--demo {index} is out of range"
        )
    return f["data"][split][names[index]]


def read_demo(path: str | Path, split: str = "train", index: int = 0) -> dict:
    """Read one demo fully into memory: ``{path: ndarray}`` plus ``"attrs"`` and ``"config"``.

    ``"config"`` is the :class:`~baxter_imitate.tasks.config.TaskConfig` (actor ``"robot"``).
    """
    from baxter_imitate.tasks.config import TaskConfig

    with open_dataset(path) as f:
        g = demo_group(f, split, index)
        out: dict = {}
        g.visititems(
            lambda name, obj: (
                out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None
            )
        )
        out["attrs"] = {k: _plain(v) for k, v in g.attrs.items()}
        out["config"] = TaskConfig.from_json(out["attrs"]["config"])
    return out


def replay_options(path: str | Path, split: str = "test", index: int = 0) -> dict:
    """Reset options that replay a stored demo's episode in the env of the file's version.

    ``env.reset(options=replay_options(...))`` starts from the demo's configuration with its
    stored human video (``options["human_demo"]``: nothing is re-rendered) and its demo seed.
    The env must have the file's image size.
    """
    with open_dataset(path) as f:
        g = demo_group(f, split, index)
        return {
            "task_config": str(g.attrs["config"]),
            "demo_seed": int(g.attrs["demo_seed"]),
            "human_demo": g["human/images"][()],
        }


def info(path: str | Path) -> str:
    """A human-readable summary: splits, counts, shapes, object sets, versions, size."""
    path = Path(path)
    with open_dataset(path) as f:
        a = f.attrs
        lines = [
            f"{path}: baxter-imitate dataset, format version {int(a['format_version'])}",
            f"  task {a['task']} ({a['env_id']}), image size {int(a['image_size'])}, "
            f"{int(a['n_steps'])} steps per demo, seed {int(a['seed'])}",
        ]
        failures = json.loads(a.get("failures", "{}"))
        lines.append(f"  {'split':<6} {'demos':>5}  {'object set':<10} {'retried failures':>16}")
        first = None
        present = [s for s in SPLITS if s in f["data"]]
        present += sorted(s for s in f["data"] if s not in SPLITS)
        for split in present:
            g = f["data"][split]
            n = int(g.attrs.get("num_demos", len(g)))
            lines.append(
                f"  {split:<6} {n:>5}  {g.attrs.get('object_set', '?'):<10} "
                f"{failures.get(split, 0):>16}"
            )
            if first is None and n:
                first = g["demo_0"]
        if first is not None:
            lines.append("  per demo:")
            first.visititems(
                lambda name, obj: (
                    lines.append(f"    {name:<18} {str(obj.shape):<20} {obj.dtype}")
                    if isinstance(obj, h5py.Dataset)
                    else None
                )
            )
        reasons = json.loads(a.get("failure_reasons", "{}"))
        if reasons:
            lines.append("  failure reasons: " + ", ".join(f"{k} x{v}" for k, v in reasons.items()))
        total = int(a.get("total", 0)) or 1
        size = path.stat().st_size
        lines.append(f"  file size {size / 1e6:.1f} MB ({size / 1e6 / total:.2f} MB per demo)")
        lines.append(
            f"  written by baxter-imitate {a['package_version']} with MuJoCo {a['mujoco_version']}"
        )
        vers = json.loads(a.get("versions", "{}"))
        if vers:
            lines.append("  versions: " + ", ".join(f"{k} {v}" for k, v in vers.items()))
    return "\n".join(lines)


def contact_sheet(
    path: str | Path, split: str = "train", demo: int = 0, every: int = 10
) -> np.ndarray:
    """The human row above the robot row, one frame every ``every`` steps, labelled."""
    from baxter_imitate import sheet

    if every < 1:
        raise ValueError(f"--every must be at least 1, got {every}")
    d = read_demo(path, split, demo)
    steps = range(0, N_STEPS, every)
    size = d["human/images"].shape[1]
    scale = 0.3 if size < 100 else 0.4
    human = [sheet.label(d["human/images"][t], f"human {t}", scale) for t in steps]
    robot = [sheet.label(d["robot/images"][t], f"robot {t}", scale) for t in steps]
    return sheet.tile(human + robot, columns=len(human))


# ---------------------------------------------------------------------------- CLI
def _cmd_generate(args) -> int:
    generate(
        args.task,
        args.out,
        n_train=args.n_train,
        n_val=args.n_val,
        n_test=args.n_test,
        image_size=args.image_size,
        seed=args.seed,
        workers=args.workers,
        progress=not args.no_progress,
        action_noise=args.action_noise,
        backend=arguments.backend_from_args(args),
    )
    return 0


def _cmd_info(args) -> int:
    print(info(args.path))
    return 0


def _cmd_show(args) -> int:
    from baxter_imitate import sheet

    image = contact_sheet(args.path, args.split, args.demo, args.every)
    sheet.write_png(args.out, image)
    print(f"wrote {args.out} ({image.shape[1]}x{image.shape[0]})")
    return 0


def add_cli(subparsers) -> None:
    """Register ``generate`` and ``dataset info|show`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "generate", help="generate the paired human/robot dataset of a task (HDF5)"
    )
    p.add_argument("--task", choices=tuple(ENV_IDS), required=True)
    p.add_argument("--out", type=Path, required=True, help="the HDF5 file to write")
    p.add_argument("--n-train", type=int, default=DEFAULT_COUNTS["train"])
    p.add_argument("--n-val", type=int, default=DEFAULT_COUNTS["val"])
    p.add_argument("--n-test", type=int, default=DEFAULT_COUNTS["test"])
    p.add_argument("--image-size", type=int, default=128)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="demos generated at a time (default: all cores, or all CPUs of the Ray cluster "
        "at --ray-address)",
    )
    p.add_argument(
        "--action-noise",
        type=float,
        default=0.0,
        metavar="DEG",
        help="joint noise (degrees, smooth) on the robot expert's actions: inverse-model "
        "data off the demonstrated path, kept even when the noisy demo fails (default 0)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    arguments.add_backend_arguments(p)
    p.set_defaults(func=_cmd_generate)

    p = subparsers.add_parser("dataset", help="inspect a generated dataset file")
    sub = p.add_subparsers(dest="dataset_command", required=True)
    q = sub.add_parser("info", help="print splits, counts, shapes, object sets and versions")
    q.add_argument("path", type=Path)
    q.set_defaults(func=_cmd_info)
    q = sub.add_parser("show", help="draw a demo's contact sheet (human row above robot row)")
    q.add_argument("path", type=Path)
    q.add_argument("--split", default="train")
    q.add_argument("--demo", type=int, default=0)
    q.add_argument("--every", type=int, default=10, help="steps between columns")
    q.add_argument("--out", type=Path, default=Path("sheet.png"))
    q.set_defaults(func=_cmd_show)
