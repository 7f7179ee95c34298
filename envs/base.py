"""The Gymnasium environment shared by every task.

Subclasses fix the task and write its docstring (Description, Observation Space, Action
Space, Success, Version History); all behaviour lives here and in the core modules it
wraps: :class:`baxter_imitate.tasks.sim.TaskSim` (physics and success), the scripted human
demonstrator (:func:`baxter_imitate.tasks.experts.human.record_human_demo`) and the offscreen
:class:`baxter_imitate.world.rendering.Renderer`.
"""

from __future__ import annotations

import collections
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from baxter_imitate.data.demo_cache import DemoCache
from baxter_imitate.tasks.config import TaskConfig, sample_task_config
from baxter_imitate.tasks.registry import TASKS
from baxter_imitate.tasks.sim import CONTROL_HZ, DEMO_STEPS, TaskSim
from baxter_imitate.world import robot
from baxter_imitate.world.dynamics import LATEST_VERSION
from baxter_imitate.world.human import check_person_set
from baxter_imitate.world.props import object_set_names
from baxter_imitate.world.rendering import Renderer
from baxter_imitate.world.scene import CAMERAS

RENDER_SIZE = 480  # side of the render_mode="rgb_array" view
DEMO_CACHE_SIZE = 8  # human demos kept per process (about 10 MB each at 128x128)

_demo_cache: collections.OrderedDict = collections.OrderedDict()


def _human_demo(
    config: TaskConfig,
    demo_seed: int,
    image_size: int,
    renderer: Renderer,
    version: int,
    disk: DemoCache | None = None,
):
    """Record the human demonstration of a configuration, or fetch it from a cache.

    The process keeps the last :data:`DEMO_CACHE_SIZE` demos; ``disk`` (opt-in) keeps
    every video it has seen, across processes and runs.
    """
    from baxter_imitate.tasks.experts.human import seeded_human_demo

    key = (config.to_json(), int(demo_seed), int(image_size), int(version))
    if key in _demo_cache:
        _demo_cache.move_to_end(key)
        return _demo_cache[key]
    disk_key = DemoCache.key(*key) if disk is not None else None
    video = disk.get(disk_key) if disk is not None else None
    if video is not None:
        demo = GivenDemo(video)
    else:
        demo = seeded_human_demo(config, demo_seed, image_size, renderer, version)
        if disk is not None:
            disk.put(disk_key, demo.video)
    _demo_cache[key] = demo
    while len(_demo_cache) > DEMO_CACHE_SIZE:
        _demo_cache.popitem(last=False)
    return demo


class GivenDemo:
    """A human demonstration passed to ``reset`` (``options["human_demo"]``), not recorded."""

    def __init__(self, video: np.ndarray) -> None:
        self.video = video


def _as_config(value: Any, task: str) -> TaskConfig:
    if isinstance(value, TaskConfig):
        config = value
    elif isinstance(value, dict):
        config = TaskConfig.from_dict(value)
    elif isinstance(value, str):
        config = TaskConfig.from_json(value)
    else:
        raise ValueError(
            "options['task_config'] must be a TaskConfig, its to_dict() or its to_json(), "
            f"got {type(value).__name__}"
        )
    if config.task != task:
        raise ValueError(f"this environment runs the {task!r} task, got a {config.task!r} config")
    return config


class BaxterImitateEnv(gym.Env):
    """Third-person imitation on a simulated Baxter (see the task subclasses' docstrings).

    Args:
        task: one of :data:`~baxter_imitate.tasks.registry.TASKS` (fixed by the subclass).
        image_size: side of the square camera observations and of the human demo frames.
        cameras: the robot cameras to observe, from ``("head", "third_person")``.
        object_set: ``"train"`` or ``"novel"``: where reset draws its objects from.
        person_set: ``"train"`` or ``"novel"``: where reset draws the demonstrator's
            colours and stature from (``"novel"``: palettes and statures ``"train"`` never
            draws; ``"novel_colours"`` and ``"novel_stature"``: one of the two alone,
            :data:`baxter_imitate.world.human.PERSON_SETS`). The person's draws are the
            same calls under every set, so a seed gives the same objects and places under
            each; only the person differs.
        render_mode: ``None`` or ``"rgb_array"`` (a 480x480 ``pretty`` head view).
        demo_cache: a folder in which to keep the human demo videos across runs (opt-in,
            :mod:`baxter_imitate.data.demo_cache`; default the ``BAXTER_IMITATE_DEMO_CACHE``
            environment variable, else none; ``False``: none, whatever the variable says): a
            reset of an episode seen before then skips recording the person, with
            byte-identical videos.

    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": CONTROL_HZ}
    task: str = ""
    version: int = LATEST_VERSION  # the -v<N> of the id: the simulation settings it runs

    def __init__(
        self,
        task: str | None = None,
        image_size: int = 128,
        cameras: Sequence[str] = ("head",),
        object_set: str = "train",
        render_mode: str | None = None,
        demo_cache: str | bool | None = None,
        person_set: str = "train",
    ) -> None:
        task = task or self.task
        if task not in TASKS:
            raise ValueError(f"task must be one of {TASKS}, got {task!r}")
        if not isinstance(image_size, int | np.integer) or not 16 <= image_size <= 1024:
            raise ValueError(f"image_size must be an integer in [16, 1024], got {image_size!r}")
        cameras = tuple(cameras)
        unknown = [c for c in cameras if c not in CAMERAS]
        if not cameras or unknown:
            raise ValueError(f"cameras must be a non-empty subset of {CAMERAS}, got {cameras}")
        if object_set not in object_set_names():
            raise ValueError(f"object_set must be one of {object_set_names()}, got {object_set!r}")
        check_person_set(person_set)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.task = task
        self.image_size = int(image_size)
        self.cameras = cameras
        self.object_set = object_set
        self.person_set = person_set
        self.render_mode = render_mode
        self.demo_cache = DemoCache.from_setting(demo_cache)

        image = spaces.Box(0, 255, (self.image_size, self.image_size, 3), np.uint8)
        lo = np.concatenate([robot.ARM_JOINT_LIMITS[:, 0], [0.0, 0.0]]).astype(np.float32)
        hi = np.concatenate([robot.ARM_JOINT_LIMITS[:, 1], [1.0, 1.0]]).astype(np.float32)
        self.observation_space = spaces.Dict(
            {
                "pixels": spaces.Dict({cam: image for cam in cameras}),
                "agent_pos": spaces.Box(lo, hi, dtype=np.float32),
            }
        )
        self.action_space = spaces.Box(lo, hi, dtype=np.float32)
        self.sim: TaskSim | None = None
        self.task_config: TaskConfig | None = None
        self.human_demo = None
        self._renderer: Renderer | None = None
        self._demo_renderer: Renderer | None = None
        self._view_renderer: Renderer | None = None

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode: a sampled (or given) configuration and its human demonstration.

        ``options={"task_config": cfg}`` resets to ``cfg`` exactly (a TaskConfig, its
        ``to_dict()`` or ``to_json()``, with its own objects and person whatever the env's
        ``object_set`` and ``person_set``). With the same ``seed`` the episode, human demo
        included, is the same whether the configuration was sampled or given.
        ``options={"demo_seed": s}`` fixes the human demonstrator's pace instead: a dataset
        demo's ``config`` and ``demo_seed`` attributes replay its human video exactly.
        ``options={"human_demo": video}`` uses a given video (a ``(200, S, S, 3)`` uint8
        array, ``S`` the env's ``image_size``) rather than recording one: a dataset demo's
        ``human/images`` with its ``config`` replays that episode without re-rendering
        (:func:`baxter_imitate.data.dataset.replay_options` gathers all three).
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"task_config", "demo_seed", "human_demo"}
        if unknown:
            raise ValueError(
                f"unknown reset options {sorted(unknown)}; the options are 'task_config', "
                "'demo_seed' and 'human_demo'"
            )
        given_video = None
        if "human_demo" in options:
            given_video = self._check_video(options["human_demo"])
        config_seed, demo_seed = (int(s) for s in self.np_random.integers(0, 2**63 - 1, size=2))
        if "demo_seed" in options:
            demo_seed = int(options["demo_seed"])
        if "task_config" in options:
            config = _as_config(options["task_config"], self.task)
        else:
            config = sample_task_config(
                self.task,
                np.random.default_rng(config_seed),
                self.object_set,
                person_set=self.person_set,
            )
        self.task_config = config.with_actor("robot")
        self.sim = TaskSim(self.task_config, self.version)
        if given_video is not None:
            self.human_demo = GivenDemo(given_video)
        else:
            if self._demo_renderer is None:
                self._demo_renderer = Renderer(self.sim.model, self.image_size, self.image_size)
            self.human_demo = _human_demo(
                self.task_config,
                demo_seed,
                self.image_size,
                self._demo_renderer,
                self.version,
                self.demo_cache,
            )
        if self._renderer is None:
            self._renderer = Renderer(self.sim.model, self.image_size, self.image_size)
        else:
            self._renderer.set_model(self.sim.model)
        info = self._info()
        info["human_demo"] = self.human_demo.video.copy()  # the cached demo stays intact
        info["task_config"] = self.task_config
        return self._observation(), info

    def step(self, action):
        """Apply one action (see Action Space); returns obs, reward, terminated, truncated, info.

        The reward is 1.0 while the task's success flag holds and 0.0 before (sparse);
        episodes never terminate on their own: they are truncated by the registered
        ``max_episode_steps`` (200 steps, 20 s).
        """
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        self.sim.step(action)
        info = self._info()
        return self._observation(), float(info["is_success"]), False, False, info

    def render(self):
        """A 480x480 ``pretty`` view from the head camera (``render_mode="rgb_array"``)."""
        if self.render_mode != "rgb_array":
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        if self._view_renderer is None:
            self._view_renderer = Renderer(
                self.sim.model, RENDER_SIZE, RENDER_SIZE, quality="pretty"
            )
        else:
            self._view_renderer.set_model(self.sim.model)
        return self._view_renderer.render(self.sim.data, "head")

    def close(self) -> None:
        """Free the renderers' GL contexts."""
        for renderer in (self._renderer, self._demo_renderer, self._view_renderer):
            if renderer is not None:
                renderer.close()
        self._renderer = self._demo_renderer = self._view_renderer = None

    # ------------------------------------------------------------------ helpers
    def _check_video(self, video) -> np.ndarray:
        arr = np.asarray(video)
        want = (DEMO_STEPS, self.image_size, self.image_size, 3)
        if arr.dtype != np.uint8 or arr.shape != want:
            raise ValueError(
                f"options['human_demo'] must be a uint8 array of shape {want} (this env's "
                f"image_size is {self.image_size}), got {arr.dtype} {arr.shape}"
            )
        return arr

    def _observation(self) -> dict:
        pixels = {cam: self._renderer.render(self.sim.data, cam) for cam in self.cameras}
        return {"pixels": pixels, "agent_pos": self.sim.agent_pos()}

    def _info(self) -> dict:
        info = self.sim.success_info()
        info["step"] = self.sim.steps
        return info


def table_task_doc(summary: str, description: str, success: str, history: str) -> str:
    """The docstring of a task that starts with the source on the table.

    Its Observation and Action Space sections are the same for every task; ``summary``,
    ``description``, ``success`` and ``history`` (already indented by 8 spaces) are the
    task's own.
    """
    return f"""{summary}

    Description:
{description}
        At every reset a human across the table demonstrates the same task with the same
        objects: the video, recorded from the ``third_person`` camera (the robot's head
        looking at the person), is ``info["human_demo"]`` (200 frames), performed at the
        person's own, randomly varied pace. The objects, their places and the person are
        drawn from the env's seeded generator; ``object_set="novel"`` draws shapes and
        colours the ``"train"`` set never uses, ``person_set="novel"`` a person the
        ``"train"`` set never draws.

    Observation Space:
        ``{{"pixels": {{camera: uint8[H, W, 3]}}, "agent_pos": float32[16]}}``: the head
        image (``image_size`` square, 128 by default) and the 14 arm joint angles followed
        by the left and right gripper openings in [0, 1] (0 closed), as in ``Pour-v1``.

    Action Space:
        ``float32[16]``: absolute targets for the 14 arm joints (radians) and the left and
        right gripper commands in [0, 1] (0 closes), at 10 Hz, Baxter's joint speed limits
        enforced, exactly as in ``Pour-v1``. 200 steps (``max_episode_steps``) are 20 s.
        Baxter starts at its neutral pose with both grippers open.

    Success:
{success}
        Thresholds: :mod:`baxter_imitate.tasks.success`. Reward: ``float(is_success)``;
        no termination.

    Version History:
{history}
    """
