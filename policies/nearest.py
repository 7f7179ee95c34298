"""Nearest-neighbour replay: find the training demo whose human video looks most alike, replay it.

No learning. The policy embeds the episode's human video, finds the closest demo of a
dataset file's split by the same embedding, and replays that demo's robot action labels
(``robot/actions``: 14 joints and 2 gripper commands, what ``env.step`` takes) open loop,
stretched in time to the env's steps. It tells whether a benchmark rewards generalising to
new object positions or remembering trajectories: if it scores near the hierarchy, the
tasks are too easy. (The paper's nearest-neighbour row used I3D features of the video; we
have no pretrained network, so the embedding is of pixels.)

* **Embedding** (:func:`embed`): ``steps`` frames evenly spaced in time, each converted to
  grey and area-resized to ``size x size`` pixels, the whole standardised to zero mean and
  unit norm (so a global change of brightness or contrast does not move it); the distance
  is Euclidean between embeddings. The person's pace varies from demo to demo, so the
  frames at equal fractions of two videos show roughly the same phase of the task; the
  defaults (16 frames of 16 x 16) keep the positions of the person's arm and the objects.
* **Index** (:func:`index`): every demo of the split embedded once, read frame by frame (a
  few frames a demo, never the whole video) and kept in memory for the process, keyed by
  the file (path, size, modification time), the split and the embedding settings; every
  policy on that file shares it.
* **Replay**: a dataset demo brings the expert's ``T`` control steps to 200 steps, one env
  step being :data:`~baxter_imitate.policies.hierarchy.HUMAN_RATE` dataset steps. The label
  ``a_t`` is the pose the robot had at step ``t`` (with the gripper command then), so at
  env step ``n`` the policy sends the pose one env step ahead, label
  ``min(199, round((n + 1) human_rate))``, and holds the last one after the end.

Built in as ``--policy nearest --checkpoint data/pour.h5`` (options ``split``, ``size``,
``steps``, ``human_rate``); a file of another task or image size than the env's is refused.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from pathlib import Path

import cv2
import numpy as np
from baxter_imitate.policies.hierarchy import default_human_rate

from baxter_imitate.data import dataset as ds
from baxter_imitate.data.dataset import DatasetError
from baxter_imitate.policy import Policy

EMBED_SIZE = 16  # pixels on a side of each embedded frame
EMBED_STEPS = 16  # frames of a video in its embedding


def _sample_times(length: int, steps: int) -> np.ndarray:
    """``steps`` frame indices evenly spaced over a video of ``length`` frames."""
    return np.unique(np.round(np.linspace(0, length - 1, steps)).astype(int))


def _embed_frames(frames: np.ndarray, size: int) -> np.ndarray:
    grey = [cv2.cvtColor(np.ascontiguousarray(f), cv2.COLOR_RGB2GRAY) for f in frames]
    small = [cv2.resize(g, (size, size), interpolation=cv2.INTER_AREA) for g in grey]
    x = np.stack(small).astype(np.float64).ravel()
    x -= x.mean()
    norm = np.linalg.norm(x)
    return (x / norm if norm > 0 else x).astype(np.float32)


def embed(video: np.ndarray, size: int = EMBED_SIZE, steps: int = EMBED_STEPS) -> np.ndarray:
    """The embedding of a ``(T, H, W, 3)`` uint8 video (see the module docstring).

    Raises:
        ValueError: for an array that is not a video of at least ``steps`` frames.

    """
    video = np.asarray(video)
    if video.ndim != 4 or video.shape[-1] != 3 or len(video) < steps:
        raise ValueError(
            f"a human video must be (T, H, W, 3) with T >= {steps}, got shape {video.shape}"
        )
    return _embed_frames(video[_sample_times(len(video), steps)], size)


@dataclasses.dataclass(frozen=True, eq=False)  # arrays: compared by identity
class Index:
    """The embedded demos of one split of a dataset file.

    Attributes:
        path: the dataset file.
        split: its split.
        task: the file's task.
        image_size: the file's image side.
        embeddings: ``(N, D)`` float32, one row per demo.
        actions: ``(N, 200, 16)`` float32, each demo's ``robot/actions``.
        dataset: ``{"task", "human_rate"}``: the file's task and pairing rate
            (:func:`~baxter_imitate.data.dataset.pairing_rate`), as a checkpoint records them.

    """

    path: str
    split: str
    task: str
    image_size: int
    embeddings: np.ndarray
    actions: np.ndarray
    dataset: dict = dataclasses.field(default_factory=dict)

    def nearest(self, video: np.ndarray, size: int, steps: int) -> tuple[int, float]:
        """The closest demo to ``video`` and its distance."""
        distances = np.linalg.norm(self.embeddings - embed(video, size, steps), axis=1)
        best = int(np.argmin(distances))
        return best, float(distances[best])


def index(path, split: str = "train", size: int = EMBED_SIZE, steps: int = EMBED_STEPS) -> Index:
    """The :class:`Index` of a file's split, built once per process (see the module doc).

    Raises:
        FileNotFoundError, DatasetError: for a missing or unusable file, or a split without
            demos.

    """
    path = Path(path).resolve()
    if not path.exists():
        ds.open_dataset(path)  # raises the dataset's own message (how to generate one)
    stat = os.stat(path)
    return _build_index(str(path), stat.st_size, stat.st_mtime_ns, split, int(size), int(steps))


@functools.lru_cache(maxsize=8)
def _build_index(path: str, _bytes: int, _mtime: int, split: str, size: int, steps: int) -> Index:
    # the file's size and modification time are in the key: a regenerated file is re-read
    embeddings, actions = [], []
    with ds.open_dataset(path) as f:
        group = ds.split_group(f, split)
        names = ds.demo_names(group)
        if not names:
            raise DatasetError(f"the {split} split of {path} has no demos to replay")
        for name in names:
            human = group[name]["human/images"]
            frames = np.stack([human[int(i)] for i in _sample_times(len(human), steps)])
            embeddings.append(_embed_frames(frames, size))
            actions.append(group[name]["robot/actions"][()])
        return Index(
            path=path,
            split=split,
            task=str(f.attrs["task"]),
            image_size=int(f.attrs["image_size"]),
            embeddings=np.stack(embeddings),
            actions=np.stack(actions).astype(np.float32),
            dataset={"task": str(f.attrs["task"]), "human_rate": ds.pairing_rate(f, split)},
        )


class NearestNeighbourPolicy(Policy):
    """Replays the robot actions of the training demo whose human video is closest.

    Args:
        checkpoint: the dataset file whose demos are replayed (``--checkpoint`` on the CLI).
        split: its split to search (``"train"``: the demos a learned policy trains on).
        task: the env's task; a file of another task is refused (``None``: the file's).
        image_size: the env's image side; a file of another size is refused (``None``: not
            checked here; :meth:`reset` refuses a video of another size).
        human_rate: dataset steps per env step (default:
            :func:`~baxter_imitate.policies.hierarchy.default_human_rate` of the task).
        size: side of each embedded frame.
        steps: frames in a video's embedding.

    Attributes:
        demo: the index of the demo being replayed (in the split), after :meth:`reset`.
        distance: its embedding's distance from the episode's video.

    Raises:
        ValueError: for a file of another task or image size (the message says what to use).

    """

    name = "nearest"

    def __init__(
        self,
        checkpoint,
        split: str = "train",
        task: str | None = None,
        image_size: int | None = None,
        human_rate: float | None = None,
        size: int = EMBED_SIZE,
        steps: int = EMBED_STEPS,
    ) -> None:
        if int(size) < 1 or int(steps) < 1:
            raise ValueError(f"size and steps must be positive, got {size} and {steps}")
        self.size, self.steps_embedded = int(size), int(steps)
        self.index = index(checkpoint, split, self.size, self.steps_embedded)
        if task is not None and task != self.index.task:
            raise ValueError(
                f"{checkpoint} holds {self.index.task!r} demos but the env's task is {task!r}: "
                f"give a {task} dataset file (baxter-imitate generate --task {task})"
            )
        if image_size is not None and int(image_size) != self.index.image_size:
            raise ValueError(
                f"{checkpoint} holds {self.index.image_size} px videos but the env renders "
                f"{image_size} px: run the env with --image-size {self.index.image_size} or "
                f"give a dataset file of {image_size} px"
            )
        rate = default_human_rate(self.index.task, self.index) if human_rate is None else human_rate
        if not float(rate) > 0:
            raise ValueError(f"human_rate must be > 0, got {human_rate}")
        self.human_rate = float(rate)
        self.demo: int | None = None
        self.distance = float("nan")

    def reset(self, human_demo: np.ndarray, observation: dict) -> None:
        """Find the closest demo to ``human_demo`` and start replaying it.

        Raises:
            ValueError: for a video whose frames are not the file's size.

        """
        video = np.asarray(human_demo)
        side = self.index.image_size
        if video.ndim != 4 or video.shape[1:] != (side, side, 3):
            raise ValueError(
                f"human_demo must be a (T, {side}, {side}, 3) video like the demos of "
                f"{self.index.path}, got shape {video.shape}"
            )
        self.demo, self.distance = self.index.nearest(video, self.size, self.steps_embedded)
        self.trajectory = self.index.actions[self.demo]
        self.step = 0

    def act(self, observation: dict) -> np.ndarray:
        """The replayed demo's action label one env step ahead (see the module docstring)."""
        last = len(self.trajectory) - 1
        t = min(last, int(round((self.step + 1) * self.human_rate)))
        self.step += 1
        return self.trajectory[t].copy()


def policy_factory(env, checkpoints, options) -> NearestNeighbourPolicy:
    """The registry's ``nearest`` factory: the dataset file as the one checkpoint.

    The env's task and image size are checked against the file's. Options: ``split``,
    ``human_rate``, ``size``, ``steps``.

    Raises:
        ValueError: unless exactly one file is given, or for a file of another task or size.

    """
    from baxter_imitate.evaluation.registry import one_checkpoint

    what = "dataset file whose demos it replays, e.g. data/pour.h5"
    path, options = one_checkpoint("nearest", env, checkpoints, options, what)
    options.setdefault("image_size", env.unwrapped.image_size)
    return NearestNeighbourPolicy(path, **options)
