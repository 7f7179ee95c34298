"""A dm_control-style interface: the Gymnasium environments as :class:`dm_env.Environment`.

``suite.load(task)`` makes the Gymnasium environment ``BaxterImitate/<Task>-v<N>`` (the newest
registered version unless ``version`` is given) and wraps it, by composition, in
:class:`BaxterImitateEnvironment`: every episode, observation, reward and success flag is the
Gymnasium env's own, only the calling convention changes.

* ``reset()`` returns a ``FIRST`` :class:`dm_env.TimeStep`; ``step(action)`` returns ``MID``
  steps (reward ``float(is_success)``, discount 1.0) and a ``LAST`` truncation step (discount
  1.0) when the Gymnasium ``max_episode_steps`` is reached; a ``step`` after ``LAST`` (or on
  a fresh environment) starts the next episode and ignores its action.
* Observations are flat :class:`collections.OrderedDict` s: ``"pixels/<camera>"`` (uint8
  ``HxWx3``, in the order of ``cameras``), ``"agent_pos"`` (float32[16]), then the success
  flags as arrays of shape ``()``: ``reached``, ``poured`` (pour) or ``dropped`` (place) and
  ``is_success`` (bool), and ``beads_in_target`` (float64, pour only).
* ``environment.physics`` is a :class:`dm_control.mujoco.Physics` over the live ``MjModel``
  and ``MjData`` that the Gymnasium env steps (shared, not copied), so dm_control's named
  indexing works: ``physics.named.data.qpos["left_s0"]``. Baxter's names carry no prefix in
  the composed scene (``left_s0`` ... ``right_w2``, ``left_finger_l``, ``head_pan``, sites
  ``left_grip``...); the person's carry ``human/``.

Example::

    from baxter_imitate import suite

    env = suite.load("pour", seed=0, image_size=64)
    ts = env.reset()
    while not ts.last():
        ts = env.step(ts.observation["agent_pos"])
    print(ts.observation["is_success"], env.physics.named.data.qpos["left_s0"])
"""

from __future__ import annotations

import collections
from typing import Any

import dm_env
import gymnasium as gym
import numpy as np
from dm_env import specs
from gymnasium import spaces
from gymnasium.envs.registration import parse_env_id

from baxter_imitate.tasks.registry import TASKS, task_info

NAMESPACE = "BaxterImitate"
# Success flags copied from the Gymnasium info into the observation, per task, with their specs.
_FLAGS = {
    task: (*task_info(task).flags, "is_success", *(("beads_in_target",) if task_info(task).beads
                                                    else ()))
    for task in TASKS
}  # fmt: skip
_FLOAT_FLAGS = ("beads_in_target",)  # fractions in [0, 1]; every other flag is a bool


def registered_versions(task: str) -> list[int]:
    """The versions of ``BaxterImitate/<Task>-v<N>`` in ``gymnasium.registry``, ascending.

    Args:
        task: one of :data:`~baxter_imitate.tasks.registry.TASKS` (case-insensitive).

    """
    versions = []  # importing baxter_imitate (this package) has registered its ids
    want = task_info(task.lower()).env_name.lower()
    for env_id in gym.registry:
        namespace, name, version = parse_env_id(env_id)
        if namespace == NAMESPACE and name.lower() == want and version is not None:
            versions.append(int(version))
    return sorted(versions)


def env_id(task: str, version: int | None = None) -> str:
    """The Gymnasium id of a task: the newest registered version unless ``version`` is given.

    Raises:
        ValueError: for an unknown task, or a version that is not registered.

    """
    if task not in TASKS:
        raise ValueError(f"task must be one of {TASKS}, got {task!r}")
    versions = registered_versions(task)
    if not versions:
        name = task_info(task).env_name
        raise ValueError(f"no {NAMESPACE}/{name}-v<N> id is registered with Gymnasium")
    if version is None:
        version = versions[-1]
    elif version not in versions:
        raise ValueError(
            f"{NAMESPACE}/{task_info(task).env_name}-v{version} is not registered; "
            f"registered versions: {versions}"
        )
    return f"{NAMESPACE}/{task_info(task).env_name}-v{int(version)}"


def load(
    task: str, version: int | None = None, *, seed: int | None = None, **env_kwargs: Any
) -> BaxterImitateEnvironment:
    """Make a task's environment with the dm_env interface.

    Args:
        task: one of :data:`~baxter_imitate.tasks.registry.TASKS`.
        version: the environment version (``BaxterImitate/<Task>-v<version>``); by default
            the newest one registered.
        seed: seeds the first reset (``reset(seed=seed)`` of the Gymnasium env; later
            resets continue its generator), so a seed gives the same sequence of episodes as
            the Gymnasium env reset that way. ``None`` draws fresh entropy.
        **env_kwargs: passed to ``gymnasium.make``: the env's ``image_size``, ``cameras``,
            ``object_set``, ``person_set``, ``render_mode``, and ``gymnasium.make``'s own (e.g.
            ``max_episode_steps`` to shorten episodes).

    Returns:
        A :class:`BaxterImitateEnvironment`.

    """
    return BaxterImitateEnvironment(gym.make(env_id(task, version), **env_kwargs), seed=seed)


def _bounds(low: np.ndarray, high: np.ndarray):
    """Scalar bounds where a Box's bounds are uniform (keeps pixel specs small)."""
    if low.size and np.all(low == low.flat[0]) and np.all(high == high.flat[0]):
        return low.flat[0], high.flat[0]
    return low, high


def _flat_space_specs(space: spaces.Space, prefix: str = "") -> list[tuple[str, specs.Array]]:
    """``(name, spec)`` for every leaf of a (nested) Dict space, names joined with ``/``."""
    if isinstance(space, spaces.Dict):
        out = []
        for key, sub in space.spaces.items():
            out.extend(_flat_space_specs(sub, f"{prefix}{key}/"))
        return out
    name = prefix.rstrip("/")
    if isinstance(space, spaces.Box):
        low, high = _bounds(space.low, space.high)
        return [(name, specs.BoundedArray(space.shape, space.dtype, low, high, name=name))]
    return [(name, specs.Array(space.shape, space.dtype, name=name))]


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict):
        out = {}
        for key, sub in value.items():
            out.update(_flatten(sub, f"{prefix}{key}/"))
        return out
    return {prefix.rstrip("/"): value}


class BaxterImitateEnvironment(dm_env.Environment):
    """A baxter-imitate Gymnasium environment behind the :class:`dm_env.Environment` API.

    Made by :func:`load`; see the module docstring for the conventions.

    Args:
        gym_env: the environment made by ``gymnasium.make`` (its ``TimeLimit`` wrapper
            decides when an episode ends); it is owned and closed by this object.
        seed: the seed of the first reset (see :func:`load`).

    """

    def __init__(self, gym_env: gym.Env, seed: int | None = None) -> None:
        self._env = gym_env
        self._seed = seed
        self._seeded = False  # whether the first (seeded) reset has happened
        self._reset_next_step = True
        self._physics = None
        self._human_demo: np.ndarray | None = None
        self._task_config = None
        base = gym_env.unwrapped
        self._task = base.task
        space_specs = _flat_space_specs(gym_env.observation_space)
        # Cameras first, in the env's order, then the other observations, then the flags.
        order = [f"pixels/{cam}" for cam in getattr(base, "cameras", ())]
        order += [name for name, _ in space_specs if name not in order]
        by_name = dict(space_specs)
        self._observation_spec = collections.OrderedDict((n, by_name[n]) for n in order)
        for flag in _FLAGS[self._task]:
            if flag in _FLOAT_FLAGS:
                spec = specs.BoundedArray((), np.float64, 0.0, 1.0, name=flag)
            else:
                spec = specs.Array((), bool, name=flag)
            self._observation_spec[flag] = spec
        action = gym_env.action_space
        self._action_spec = specs.BoundedArray(
            action.shape, action.dtype, action.low, action.high, name="action"
        )

    # ------------------------------------------------------------------ dm_env API
    def reset(self) -> dm_env.TimeStep:
        """Start a new episode (the first one seeded with the ``seed`` given to :func:`load`)."""
        return self._reset({})

    def reset_to(
        self, task_config: Any, demo_seed: int | None = None, seed: int | None = None
    ) -> dm_env.TimeStep:
        """Start an episode in a given task configuration, e.g. to replay a saved one.

        Args:
            task_config: a :class:`~baxter_imitate.tasks.config.TaskConfig`, its ``to_dict()`` or
                its ``to_json()`` (e.g. ``environment.task_config`` of an earlier episode, or
                a dataset demo's ``config`` attribute).
            demo_seed: fixes the human demonstrator's pace: a dataset demo's ``demo_seed``
                replays its human video. ``None`` draws it from the env's generator.
            seed: reseeds the Gymnasium env's generator for this reset (by default the
                ``seed`` given to :func:`load` if this is the first reset, else none), so
                ``reset_to(cfg, seed=s)`` reproduces the episode of ``reset(seed=s)``.

        Returns:
            The ``FIRST`` time step.

        """
        options: dict[str, Any] = {"task_config": task_config}
        if demo_seed is not None:
            options["demo_seed"] = int(demo_seed)
        return self._reset(options, seed)

    def step(self, action) -> dm_env.TimeStep:
        """Apply one action (absolute joint targets, see ``action_spec()``).

        Returns a ``MID`` step, or ``LAST`` (a truncation, discount 1.0) at the step limit;
        after ``LAST``, or before any reset, it starts a new episode instead and returns its
        ``FIRST`` step (``action`` is then ignored).
        """
        if self._reset_next_step:
            return self.reset()
        obs, reward, terminated, truncated, info = self._env.step(action)
        observation = self._observation(obs, info)
        if terminated:  # the tasks never terminate; kept for the dm_env contract
            self._reset_next_step = True
            return dm_env.termination(float(reward), observation)
        if truncated:
            self._reset_next_step = True
            return dm_env.truncation(float(reward), observation, discount=1.0)
        return dm_env.transition(float(reward), observation, discount=1.0)

    def observation_spec(self) -> collections.OrderedDict:
        """The flat observation specs, keyed like the observations."""
        return collections.OrderedDict(self._observation_spec)

    def action_spec(self) -> specs.BoundedArray:
        """float32[16] bounded by the joint limits and [0, 1] for the grippers."""
        return self._action_spec

    def reward_spec(self) -> specs.BoundedArray:
        """A float in [0, 1]: ``float(is_success)``."""
        return specs.BoundedArray((), np.float64, 0.0, 1.0, name="reward")

    def close(self) -> None:
        """Free the physics view and close the Gymnasium env (its renderers)."""
        self._free_physics()
        self._env.close()

    # ------------------------------------------------------------------ extras
    @property
    def gym_env(self) -> gym.Env:
        """The wrapped Gymnasium environment (as made by ``gymnasium.make``)."""
        return self._env

    @property
    def task(self) -> str:
        """``"pour"`` or ``"place"``."""
        return self._task

    @property
    def human_demo(self) -> np.ndarray | None:
        """The current episode's human demo, ``(200, H, W, 3)`` uint8 (``None`` before reset)."""
        return self._human_demo

    @property
    def task_config(self):
        """The episode's :class:`~baxter_imitate.tasks.config.TaskConfig` (``None`` before)."""
        return self._task_config

    @property
    def physics(self):
        """A :class:`dm_control.mujoco.Physics` over the current episode's live model and data.

        It wraps the very ``MjModel``/``MjData`` that the Gymnasium env steps
        (``physics.data.ptr is env.gym_env.unwrapped.sim.data``), so it always shows the
        current state; writing to it or stepping it changes the episode (without the success
        flags noticing). Each reset composes a new model, so a new ``Physics`` is made for
        every episode and the previous episode's is released with ``Physics.free()``: read
        ``environment.physics`` again after a reset rather than keeping it.

        Raises:
            RuntimeError: before the first reset.

        """
        if self._physics is None:
            sim = getattr(self._env.unwrapped, "sim", None)
            if sim is None:
                raise RuntimeError("call reset() before using physics")
            mjcf = _dm_control_mujoco()
            # Physics(data) takes a dm_control wrapper.MjData, which wraps (does not copy) a
            # mujoco.MjData, and its model, sim.data.model (the same object as sim.model).
            # Building it runs one mj_forward with actuation off: it only recomputes derived
            # quantities, so the episode is unchanged (tested).
            self._physics = mjcf.Physics(mjcf.wrapper.MjData(sim.data))
        return self._physics

    # ------------------------------------------------------------------ helpers
    def _reset(self, options: dict, seed: int | None = None) -> dm_env.TimeStep:
        if seed is None and not self._seeded:
            seed = self._seed
        self._seeded = True
        self._free_physics()
        obs, info = self._env.reset(seed=seed, options=options or None)
        self._human_demo = info["human_demo"]
        self._task_config = info["task_config"]
        self._reset_next_step = False
        return dm_env.restart(self._observation(obs, info))

    def _free_physics(self) -> None:
        if self._physics is not None:
            self._physics.free()  # GL contexts and the reference to the old episode's data
            self._physics = None

    def _observation(self, obs: dict, info: dict) -> collections.OrderedDict:
        flat = _flatten(obs)
        out = collections.OrderedDict()
        for name, spec in self._observation_spec.items():
            if name in flat:
                out[name] = np.array(flat[name], dtype=spec.dtype, copy=True)
            else:
                out[name] = np.array(info[name], dtype=spec.dtype)
        return out


def _dm_control_mujoco():
    """Import ``dm_control.mujoco`` once an OpenGL backend is chosen.

    dm_control binds its rendering backend from ``MUJOCO_GL`` when first imported (trying
    GLFW first when unset); choosing baxter-imitate's headless backend before makes
    ``physics.render()`` use the same one as the observations.
    """
    from baxter_imitate.world.rendering import RenderingError, select_backend

    try:
        select_backend()
    except RenderingError:  # physics works without OpenGL; only rendering would fail
        pass
    from dm_control import mujoco

    return mujoco
