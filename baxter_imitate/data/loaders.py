"""PyTorch datasets over a paired dataset file (see :mod:`baxter_imitate.data.dataset`).

One dataset per model family, each indexing every ``(demo, t)`` of a split whose targets
exist: :class:`GoalGeneratorDataset` (``(h_t, s_t, h_{t+k}) -> s_{t+k}``, the paper's
pix2pix jitter: resize to 140/128 and one random crop for all images of a sample),
:class:`InverseModelDataset` (``(s_t, s_{t+k}) -> a_{t+k}``, a random 85 % crop),
:class:`EndToEndDataset` (human frames around ``h_t`` and ``s_t`` -> ``a_{t+1}``),
:class:`GripperCueDataset` (human frames -> the person's gripper state) and, for Table 1's
unpaired CycleGAN, :class:`UnpairedImageDataset` (a human and a robot frame of different
demos).

Every item is a dict of tensors. Images are float32, channels first, in **[-1, 1]** (the
generator's tanh range), several frames of one input stacked on the channel axis. Two kinds
of 16-value vectors are never mixed up: ``target`` is an **action** (``robot/actions``: 14
joint angles, then the gripper *commands*, what ``env.step`` takes) and ``agent_pos_t`` an
**observation** (the same joints, then the gripper *openings*); a model trained on openings
as commands opens the hand it should keep closed.

Augmentation is on for the ``train`` split and off otherwise, where the goal generator gets
the full frames and the cropping datasets the centre crop (robomimic's convention). Random
draws come from torch's generator, which :class:`torch.utils.data.DataLoader` seeds
differently in each worker. The HDF5 file is opened lazily on the first item in each
process, never in ``__init__``, so ``DataLoader(num_workers > 0)`` works: every worker opens
its own handle. The full description of each item: the manual's Dataset page.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import h5py
import numpy as np
import torch
from torch.utils.data import Dataset

from baxter_imitate.data import dataset as ds
from baxter_imitate.data.dataset import DatasetError

GOAL_JITTER = 140 / 128  # the paper's resize-then-crop ratio
INVERSE_CROP = 0.85  # the paper's random-crop fraction
CHUNK_CACHE = 128 * 1024  # bytes of chunk cache per open image dataset (frames are read once)


def crop_side(image_size: int, crop: float) -> int:
    """Side of a crop of ``crop`` of an ``image_size`` image's side (at least 1, at most all)."""
    return min(image_size, max(1, int(round(image_size * crop))))


def crop_offsets(slack: int, crops: int) -> list[tuple[int, int]]:
    """``crops`` crop positions ``(y, x)`` in an image with ``slack`` px to spare per side.

    1: the centre (the evaluation crop of these datasets and of the inverse model's
    ``predict``); 5: the centre and the four corners; 9: a 3x3 grid over the slack (the
    centre, the corners and the edges' middles): the positions a training crop takes at
    random, spread evenly, for test-time averaging.

    Raises:
        ValueError: for another number of crops.

    """
    centre = slack // 2
    if crops == 1:
        return [(centre, centre)]
    corners = [(0, 0), (0, slack), (slack, 0), (slack, slack)]
    if crops == 5:
        return [(centre, centre), *corners]
    if crops == 9:
        edges = [(0, centre), (centre, 0), (centre, slack), (slack, centre)]
        return [(centre, centre), *corners, *edges]
    raise ValueError(f"crops must be 1, 5 or 9 (crop positions to average over), got {crops}")


def to_array(images: np.ndarray) -> np.ndarray:
    """``(N, H, W, 3)`` uint8 -> ``(3N, H, W)`` float32 in [-1, 1] (frame-major channels)."""
    n, h, w, c = images.shape
    out = images.transpose(0, 3, 1, 2).reshape(n * c, h, w).astype(np.float32)
    out *= 1.0 / 127.5
    out -= 1.0
    return out


def to_tensor(images: np.ndarray) -> torch.Tensor:
    """:func:`to_array` as a tensor.

    The arithmetic runs in NumPy: on a busy machine, torch's thread pool makes each
    elementwise op on a small tensor cost milliseconds.
    """
    return torch.from_numpy(to_array(images))


def _tensors(**arrays: np.ndarray) -> dict:
    return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in arrays.items()}


def to_images(tensor: torch.Tensor) -> np.ndarray:
    """Invert :func:`to_tensor`: ``(3N, H, W)`` in [-1, 1] -> ``(N, H, W, 3)`` uint8."""
    t = tensor.detach().cpu().float().clamp(-1, 1).add(1).mul(127.5).round().byte()
    c, h, w = t.shape
    return t.reshape(c // 3, 3, h, w).permute(0, 2, 3, 1).numpy()


def _randint(high: int) -> int:
    """A draw in ``[0, high]`` from torch's generator."""
    return int(torch.randint(0, high + 1, (1,)).item()) if high > 0 else 0


def _frames(data: h5py.Dataset, idx) -> np.ndarray:
    """Read frames ``idx`` (any order, repeats allowed) of an image dataset.

    One read per distinct frame: h5py's list indexing is about 100 times slower.
    """
    cache: dict[int, np.ndarray] = {}
    return np.stack([cache[i] if i in cache else cache.setdefault(i, data[i]) for i in idx])


class _Demo:
    """A demo's open image datasets, observations and action labels (a few kB in memory)."""

    __slots__ = ("human", "robot", "agent_pos", "actions")

    def __init__(self, group: h5py.Group) -> None:
        self.human = group["human/images"]
        self.robot = group["robot/images"]
        self.agent_pos = group["robot/agent_pos"][()]
        self.actions = group["robot/actions"][()]


class _PairedDataset(Dataset):
    """Index over ``(demo, t)`` of one split; lazy, per-process file handle."""

    horizon = 1  # steps of future a sample needs (t + horizon <= last step)

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        augment: bool | None = None,
        with_gripper: bool = True,
    ) -> None:
        self.path = Path(path)
        self.split = split
        self.augment = (split == "train") if augment is None else bool(augment)
        self.with_gripper = bool(with_gripper)
        if self.horizon < 1:
            raise ValueError(f"the step offset k must be at least 1, got {self.horizon}")
        with ds.open_dataset(self.path) as f:
            self.settings_json = f.settings_json  # for the message if a later read fails
            group = ds.split_group(f, split)
            self.demo_names = ds.demo_names(group)
            self.image_size = int(f.attrs["image_size"])
            self.n_steps = int(f.attrs["n_steps"])
            self.task = str(f.attrs["task"])
            for name in self.demo_names:
                shape = group[name]["robot/images"].shape
                if shape[0] != self.n_steps or group[name]["human/images"].shape != shape:
                    raise DatasetError(
                        f"{self.path}: {group.name}/{name} has images of shape {shape}, "
                        f"expected {self.n_steps} steps of {self.image_size}x{self.image_size}"
                    )
        if self.horizon >= self.n_steps:
            raise ValueError(
                f"k = {self.horizon} leaves no samples in demos of {self.n_steps} steps"
            )
        per_demo = self.n_steps - self.horizon
        self.index = np.stack(
            np.meshgrid(np.arange(len(self.demo_names)), np.arange(per_demo), indexing="ij"),
            axis=-1,
        ).reshape(-1, 2)
        self._file: h5py.File | None = None
        self._pid: int | None = None

    def __len__(self) -> int:
        return len(self.index)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_file"] = None
        state["_pid"] = None
        state.pop("_demos", None)
        return state

    def _demo(self, demo: int) -> _Demo:
        if self._file is None or self._pid != os.getpid():
            self._file = h5py.File(self.path, "r", rdcc_nbytes=CHUNK_CACHE)
            self._pid = os.getpid()
            self._demos: dict[int, _Demo] = {}
        if demo not in self._demos:
            self._demos[demo] = _Demo(self._file["data"][self.split][self.demo_names[demo]])
        return self._demos[demo]

    def close(self) -> None:
        """Close this process's file handle (reopened on the next item)."""
        if self._file is not None and self._pid == os.getpid():
            self._demos = {}
            self._file.close()
        self._file = None

    def _vector(self, rows: np.ndarray, t: int) -> torch.Tensor:
        row = rows[t]
        return torch.from_numpy(np.array(row if self.with_gripper else row[:14]))

    def _action(self, demo: _Demo, t: int) -> torch.Tensor:
        """The action label of step ``t`` (joints, gripper commands)."""
        return self._vector(demo.actions, t)

    def _agent_pos(self, demo: _Demo, t: int) -> torch.Tensor:
        """The observation of step ``t`` (joints, gripper openings)."""
        return self._vector(demo.agent_pos, t)

    def _window(self, centre: int, context: int) -> np.ndarray:
        return np.clip(np.arange(centre - context, centre + context + 1), 0, self.n_steps - 1)

    def __getitem__(self, i: int) -> dict:
        if not -len(self) <= i < len(self):
            raise IndexError(f"sample {i} out of range for {len(self)} samples")
        demo, t = (int(v) for v in self.index[i])
        try:
            return self._sample(self._demo(demo), demo, t)
        except ds.H5_DAMAGE as err:  # also when a worker process (re)opens the file
            if not ds.is_h5py_damage(err):
                raise
            where = f"{self.split}/{self.demo_names[demo]} step {t}"
            raise ds.damaged_file_error(self.path, err, self.settings_json, where) from err

    def _sample(self, d: _Demo, demo: int, t: int) -> dict:
        raise NotImplementedError

    def _crop(self, images: np.ndarray, fraction: float) -> np.ndarray:
        """The same crop of ``fraction`` of the side from every image (random or centre)."""
        size = self.image_size
        side = crop_side(size, fraction)
        if side >= size:
            return images
        slack = size - side
        y, x = (_randint(slack), _randint(slack)) if self.augment else crop_offsets(slack, 1)[0]
        return images[:, y : y + side, x : x + side]

    def _jitter(self, images: np.ndarray) -> np.ndarray:
        """The paper's jitter: resize to 140/128 of the side, the same random crop back."""
        size = self.image_size
        big = int(round(size * GOAL_JITTER))
        resized = np.stack(
            [cv2.resize(im, (big, big), interpolation=cv2.INTER_LINEAR) for im in images]
        )
        slack = big - size
        y, x = _randint(slack), _randint(slack)
        return resized[:, y : y + size, x : x + size]


HUMAN_ALIGNS = ("index", "phase")


def phase_aligned_frames(time_warp: np.ndarray, robot_time: np.ndarray) -> np.ndarray:
    """For each robot frame, the human frame that shows the same moment of the task plan.

    The person's video and the robot's are paired step by step, but the person's pace
    varies (``human/time_warp``: the plan time each human frame shows) while the robot keeps
    the plan's own pace (``robot/time``: seconds since its start; its plan time, held at
    the plan's end while the robot settles). Robot frame ``i`` shows plan time
    ``min(robot_time[i], time_warp[-1])``; the result's entry ``i`` is the human frame whose
    plan time is nearest to it (the first such frame, so a pause maps to where it starts).

    Args:
        time_warp: ``(T,)`` non-decreasing plan times of the human frames.
        robot_time: ``(T,)`` times of the robot frames.

    Returns:
        ``(T,)`` int64 human frame indices.

    """
    warp = np.asarray(time_warp, dtype=np.float64)
    plan_time = np.minimum(np.asarray(robot_time, dtype=np.float64), warp[-1])
    after = np.clip(np.searchsorted(warp, plan_time, side="left"), 0, len(warp) - 1)
    before = np.clip(after - 1, 0, len(warp) - 1)
    # the frame before is nearer when its plan time is closer (a tie keeps the later one)
    nearer_before = (plan_time - warp[before]) < (warp[after] - plan_time)
    # ... but within a pause (equal plan times) keep the pause's first frame
    first = np.searchsorted(warp, warp[before], side="left")
    return np.where(nearer_before, first, after).astype(np.int64)


class GoalGeneratorDataset(_PairedDataset):
    """Samples for the goal generator: ``(h_t, s_t, h_{t+k}) -> s_{t+k}``.

    Items: ``human_t`` ``(3(2c+1), S, S)``, ``human_tk`` (same), ``robot_t`` ``(3, S, S)``,
    ``input`` = ``cat(human_t, robot_t, human_tk)`` (9 channels for ``c = 0``, the paper's
    generator input), ``target`` = ``robot_tk`` ``(3, S, S)``, ``agent_pos_t``, ``action_tk``
    (the action label ``a_{t+k}`` that reaches the goal: the inverse model's target, which
    the goal generator's ``inverse_weight`` term uses), ``demo``, ``t``.

    With ``unroll = u > 1`` a sample also carries the ``u + 1`` steps ``t, t+k, .., t+uk``
    of a chain of goals (the generator's ``unroll`` training, which feeds its own goal back
    as the next step's ``s``): ``chain_human`` ``(u+1, 3(2c+1), S, S)``, ``chain_robot``
    ``(u+1, 3, S, S)``, ``chain_agent_pos`` and ``chain_action`` ``(u+1, 16)``; its samples
    then start at ``t = 0 .. n_steps - uk - 1``.

    Args:
        path: the dataset file.
        split: ``"train"``, ``"val"`` or ``"test"``.
        k: steps between the current and the goal frame (10, about 2 s, as in the paper).
        human_context: extra human frames on each side of ``h_t`` and of ``h_{t+k}``
            (0: one frame each; 2: five each), clipped at the demo's ends.
        augment: jitter (resize to 140/128 of the side, the same random crop back for every
            image of the sample); default on for ``train`` only.
        with_gripper: 16-value vectors (with the gripper entries) rather than 14.
        unroll: steps of ``k`` each sample spans (1: one goal; ``u``: the ``chain_*`` items).
        from_start: ``input`` is ``cat(h_0, s_0, h_{t+k})``, the demo's first human and
            robot frames in place of ``h_t`` and ``s_t`` (a generator that imagines every
            goal from the first view); ``robot_t`` and ``agent_pos_t`` stay step ``t``'s.
        human_align: which human frame stands beside robot step ``t``: ``"index"``, the
            one of the same dataset step (the paper's pairing); ``"phase"``, the one that
            shows the same moment of the task (:func:`phase_aligned_frames`, from the file's
            ``human/time_warp`` and ``robot/time``; our departure). The person keeps another
            pace than the robot (on pouring's train split the human frame of the robot's
            moment lies up to 31 steps later, 14 on average, varying 4-7 steps between demos),
            so by index the generator is asked for a robot view the human frame does not
            determine. ``h_0`` is frame 0 either way.

    """

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        k: int = 10,
        human_context: int = 0,
        augment: bool | None = None,
        with_gripper: bool = True,
        unroll: int = 1,
        from_start: bool = False,
        human_align: str = "index",
    ) -> None:
        if human_context < 0:
            raise ValueError(f"human_context must be >= 0, got {human_context}")
        if human_align not in HUMAN_ALIGNS:
            raise ValueError(f"human_align must be one of {HUMAN_ALIGNS}, got {human_align!r}")
        self.human_align = human_align
        if unroll < 1:
            raise ValueError(f"unroll must be at least 1, got {unroll}")
        if from_start and unroll > 1:
            raise ValueError("from_start goals are not chained: use unroll=1 with from_start")
        self.from_start = bool(from_start)
        self.k = int(k)
        self.unroll = int(unroll)
        self.horizon = self.k * self.unroll
        self.human_context = int(human_context)
        super().__init__(path, split, augment, with_gripper)
        self.human_steps: list[np.ndarray] | None = None  # per demo: robot step -> human frame
        if human_align == "phase":
            self.human_steps = []
            with ds.open_dataset(self.path) as f:
                group = ds.split_group(f, split)
                for name in self.demo_names:
                    demo = group[name]
                    if "human/time_warp" not in demo or "robot/time" not in demo:
                        raise DatasetError(
                            f"{self.path}: {group.name}/{name} has no human/time_warp or "
                            "robot/time, which human_align='phase' needs: regenerate the "
                            "dataset with this version, or use human_align='index'"
                        )
                    warp, time = demo["human/time_warp"][()], demo["robot/time"][()]
                    self.human_steps.append(phase_aligned_frames(warp, time))

    @property
    def in_channels(self) -> int:
        """Channels of ``input``."""
        return 3 * (2 * (2 * self.human_context + 1) + 1)

    def _sample(self, d: _Demo, demo: int, t: int) -> dict:
        k, c, u = self.k, self.human_context, self.unroll
        steps = [t + j * k for j in range(u + 1)]
        start = [0] if self.from_start else []  # h_0 and s_0 come after the steps' frames
        aligned = self.human_steps[demo] if self.human_steps is not None else None
        h_steps = [int(aligned[s]) if aligned is not None else s for s in steps] + start
        h_idx = np.concatenate([self._window(step, c) for step in h_steps])
        human = _frames(d.human, h_idx)
        robot = _frames(d.robot, steps + start)
        images = np.concatenate([human, robot])
        if self.augment:
            images = self._jitter(images)
        n = 3 * (2 * c + 1)  # channels of one human window
        x = to_array(images)
        frames = len(steps) + len(start)
        human_all = x[: n * frames].reshape(frames, n, *x.shape[1:])
        robot_all = x[n * frames :].reshape(frames, 3, *x.shape[1:])
        chain_human, chain_robot = human_all[: u + 1], robot_all[: u + 1]
        human_t, human_tk, robot_t = chain_human[0], chain_human[1], chain_robot[0]
        # the generator's view of "now": the first frames for from_start, else step t's
        human_in, robot_in = (human_all[-1], robot_all[-1]) if start else (human_t, robot_t)
        item = {
            **_tensors(
                human_t=human_t,
                human_tk=human_tk,
                robot_t=robot_t,
                input=np.concatenate([human_in, robot_in, human_tk]),
                target=chain_robot[1],
            ),
            "agent_pos_t": self._agent_pos(d, t),
            "action_tk": self._action(d, t + k),
            "demo": torch.tensor(demo),
            "t": torch.tensor(t),
        }
        if u > 1:
            item.update(
                _tensors(chain_human=chain_human, chain_robot=chain_robot),
                chain_agent_pos=torch.stack([self._agent_pos(d, step) for step in steps]),
                chain_action=torch.stack([self._action(d, step) for step in steps]),
            )
        return item


class UnpairedImageDataset(_PairedDataset):
    """Unpaired single frames for CycleGAN: a human frame and an unrelated robot frame.

    One item per human frame ``(demo, t)`` of the split (every step, ``t = 0 .. 199``).
    Its robot frame is drawn afresh for every item, uniformly from the split's *other*
    demos at any step (the same demo at another step when the split has one demo), so
    no item holds a true human/robot pair: the translation must be learnt without pairs,
    as CycleGAN's unaligned dataset does (which also draws its B image at random). The
    draw comes from torch's generator, like the jitter: ``torch.manual_seed`` (the
    trainer seeds every epoch) makes it repeatable, and DataLoader workers draw
    differently.

    Items: ``human`` and ``robot`` ``(3, S, S)`` in [-1, 1]; ``demo`` and ``t`` say where
    the human frame comes from, ``robot_demo`` and ``robot_step`` where the robot frame
    does.

    Args:
        path: the dataset file.
        split: ``"train"``, ``"val"`` or ``"test"``.
        augment: jitter each image (resize to 140/128 of the side and a random crop back,
            drawn independently for the two, as they are unrelated); default on for
            ``train`` only. CycleGAN also flips images; we do not, since a mirrored
            scene swaps the arms.

    """

    def __init__(self, path: str | Path, split: str = "train", augment: bool | None = None) -> None:
        super().__init__(path, split, augment)
        # every step is a sample: a single frame needs no future step
        n_demos, steps = len(self.demo_names), self.n_steps
        self.index = np.stack(np.divmod(np.arange(n_demos * steps), steps), axis=-1)

    def partner(self, demo: int, t: int) -> tuple[int, int]:
        """Draw the robot frame ``(demo, step)`` of an item whose human frame is ``(demo, t)``."""
        steps, n_demos = self.n_steps, len(self.demo_names)
        if n_demos > 1:  # any step of another demo: skip this demo's block of steps
            r = _randint((n_demos - 1) * steps - 1)
            r += steps if r >= demo * steps else 0
            return divmod(r, steps)
        r = _randint(steps - 2)  # one demo: another step of it
        return demo, r + (r >= t)

    def _sample(self, d: _Demo, demo: int, t: int) -> dict:
        robot_demo, robot_step = self.partner(demo, t)
        human = d.human[t][None]
        robot = self._demo(robot_demo).robot[robot_step][None]
        if self.augment:
            human, robot = self._jitter(human), self._jitter(robot)
        return {
            "human": to_tensor(human),
            "robot": to_tensor(robot),
            "demo": torch.tensor(demo),
            "t": torch.tensor(t),
            "robot_demo": torch.tensor(robot_demo),
            "robot_step": torch.tensor(robot_step),
        }


class _CroppedDataset(_PairedDataset):
    """A paired dataset whose images are cropped to ``crop`` of their side (see subclasses)."""

    def __init__(self, path, split, crop: float, augment, with_gripper) -> None:
        if not 0 < crop <= 1:
            raise ValueError(f"crop must be a fraction in (0, 1], got {crop}")
        self.crop = float(crop)
        super().__init__(path, split, augment, with_gripper)

    @property
    def crop_size(self) -> int:
        """Side of the returned images."""
        return crop_side(self.image_size, self.crop)


class InverseModelDataset(_CroppedDataset):
    """Samples for the inverse model: ``(s_t, s_{t+k}) -> r_{t+k}``.

    Items: ``robot_t``, ``robot_tk`` ``(3, C, C)``, ``input`` = ``cat(robot_t, robot_tk)``,
    ``target`` = the action label ``a_{t+k}``, ``agent_pos_t`` = ``r_t``, ``demo``, ``t``.

    Args:
        path: the dataset file.
        split: ``"train"``, ``"val"`` or ``"test"``.
        k: steps to the goal image (1 as in the paper).
        crop: side fraction of the crop (0.85 as in the paper; 1 disables it), random when
            augmenting, centred otherwise; the output side is ``round(crop * S)``.
        augment: random rather than centre crop; default on for ``train`` only.
        with_gripper: targets of 16 values (arm joints and grippers) rather than 14.

    """

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        k: int = 1,
        crop: float = INVERSE_CROP,
        augment: bool | None = None,
        with_gripper: bool = True,
    ) -> None:
        self.horizon = int(k)
        super().__init__(path, split, crop, augment, with_gripper)

    def _sample(self, d: _Demo, demo: int, t: int) -> dict:
        images = self._crop(_frames(d.robot, [t, t + self.horizon]), self.crop)
        x = to_array(images)
        return {
            **_tensors(robot_t=x[:3], robot_tk=x[3:], input=x),
            "target": self._action(d, t + self.horizon),
            "agent_pos_t": self._agent_pos(d, t),
            "demo": torch.tensor(demo),
            "t": torch.tensor(t),
        }


class EndToEndDataset(_CroppedDataset):
    """Samples for the end-to-end baseline: human frames around ``t`` and ``s_t`` -> ``r_{t+k}``.

    Items: ``human`` ``(3(2c+1), C, C)``, ``robot_t`` ``(3, C, C)``, ``input`` =
    ``cat(human, robot_t)``, ``target`` = the action label ``a_{t+k}``, ``agent_pos_t`` = ``r_t``,
    ``demo``, ``t``.

    Args:
        path: the dataset file.
        split: ``"train"``, ``"val"`` or ``"test"``.
        human_context: human frames on each side of ``t`` (2: frames ``t-2 .. t+2``),
            clipped at the demo's ends.
        k: how many steps ahead the target lies (MIME's baseline: 1, the next step).
        crop: as :class:`InverseModelDataset` (the same crop for every image of a sample).
        augment: random rather than centre crop; default on for ``train`` only.
        with_gripper: targets of 16 values rather than 14.

    """

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        human_context: int = 2,
        crop: float = INVERSE_CROP,
        augment: bool | None = None,
        with_gripper: bool = True,
        k: int = 1,
    ) -> None:
        if human_context < 0:
            raise ValueError(f"human_context must be >= 0, got {human_context}")
        self.horizon = int(k)
        self.human_context = int(human_context)
        super().__init__(path, split, crop, augment, with_gripper)

    def _sample(self, d: _Demo, demo: int, t: int) -> dict:
        human = _frames(d.human, self._window(t, self.human_context))
        robot = d.robot[t][None]
        images = self._crop(np.concatenate([human, robot]), self.crop)
        x = to_array(images)
        return {
            **_tensors(human=x[:-3], robot_t=x[-3:], input=x),
            "target": self._action(d, t + self.horizon),
            "agent_pos_t": self._agent_pos(d, t),
            "demo": torch.tensor(demo),
            "t": torch.tensor(t),
        }


CUE_LABELS = ("person", "robot")
COLOR_GAIN = 0.3  # the gripper cue's colour augmentation: channel gains in [0.7, 1.3]


class GripperCueDataset(_CroppedDataset):
    """Samples for the gripper cue: human frames ``h_{t + o}`` -> the gripper commands at ``t``.

    Items: ``human`` ``(3 F, C, C)`` (the ``F`` frames of ``offsets``, clipped to the demo,
    stacked on the channel axis), ``input`` (the same), ``target`` = two gripper commands
    (0 closed, 1 open), ``demo``, ``t``.

    The person and the robot of a demo are paired step by step but not aligned in time (the
    person's pace varies), so the two labels differ around each grasp and release:
    ``"person"`` is the person's hand in frame ``t``, the robot's gripper commands at the
    moment of the plan the frame shows
    (:func:`~baxter_imitate.data.dataset.robot_steps_shown`, from ``human/time_warp`` and
    ``robot/time``: what the video shows, for any task, closing or opening);
    ``"robot"`` is the robot's commands of ``a_t`` (placing demos all release at one step,
    whatever the person does).

    Args:
        path: the dataset file.
        split: ``"train"``, ``"val"`` or ``"test"``.
        offsets: the human frames of a sample, as offsets from ``t``.
        crop: as :class:`InverseModelDataset` (the same crop for every frame of a sample).
        augment: random rather than centre crop; default on for ``train`` only.
        label: ``"person"`` or ``"robot"`` (see above).
        color_augment: when augmenting, also permute the colour channels and scale each by
            a random gain in ``[1 - COLOR_GAIN, 1 + COLOR_GAIN]`` (the same for every frame of
            a sample): the novel object set's boxes and objects have colours the train set's
            have not, and a cue trained without it fails on them.

    """

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        offsets: tuple[int, ...] = (-10, 0, 10, 20),
        crop: float = INVERSE_CROP,
        augment: bool | None = None,
        label: str = "person",
        color_augment: bool = True,
    ) -> None:
        self.offsets = tuple(int(o) for o in offsets)
        if not self.offsets:
            raise ValueError("offsets must name at least one human frame")
        if label not in CUE_LABELS:
            raise ValueError(f"label must be one of {CUE_LABELS}, got {label!r}")
        self.label = label
        self.color_augment = bool(color_augment)
        self.horizon = 1
        super().__init__(path, split, crop, augment, with_gripper=True)
        self.person_steps: list[np.ndarray] = []  # per demo: human frame -> robot step
        with ds.open_dataset(self.path) as f:
            group = ds.split_group(f, split)
            for name in self.demo_names:
                demo = group[name]
                warp, time = demo["human/time_warp"][()], demo["robot/time"][()]
                self.person_steps.append(ds.robot_steps_shown(warp, time))

    def _target(self, d: _Demo, demo: int, t: int) -> np.ndarray:
        step = t if self.label == "robot" else int(self.person_steps[demo][t])
        return np.array(d.actions[step, 14:16])

    def _recolor(self, images: np.ndarray) -> np.ndarray:
        """A random channel permutation and per-channel gain, the same for every image."""
        order = torch.randperm(3).numpy()
        gain = 1 + COLOR_GAIN * (2 * torch.rand(3).numpy() - 1)
        return np.clip(images[..., order] * gain, 0, 255).astype(np.uint8)

    def _sample(self, d: _Demo, demo: int, t: int) -> dict:
        idx = np.clip(np.add(t, self.offsets), 0, self.n_steps - 1)
        images = self._crop(_frames(d.human, idx), self.crop)
        if self.augment and self.color_augment:
            images = self._recolor(images)
        x = to_array(images)
        return {
            **_tensors(human=x, input=x),
            "target": torch.from_numpy(self._target(d, demo, t)),
            "demo": torch.tensor(demo),
            "t": torch.tensor(t),
        }


__all__ = [
    "DatasetError",
    "EndToEndDataset",
    "GoalGeneratorDataset",
    "GripperCueDataset",
    "InverseModelDataset",
    "UnpairedImageDataset",
    "crop_offsets",
    "crop_side",
    "phase_aligned_frames",
    "to_array",
    "to_images",
    "to_tensor",
]
