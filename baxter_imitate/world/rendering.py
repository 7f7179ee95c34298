"""Headless offscreen rendering: backend selection, quality presets and a reusable renderer.

MuJoCo binds its OpenGL backend when ``mujoco`` is first imported, from ``MUJOCO_GL``. A
benchmark must run headless without the user knowing that, so :class:`Renderer` picks the
backend itself, lazily, on its first frame:

* a ``MUJOCO_GL`` the user set is respected (and a failure names it and the fix);
* otherwise ``egl`` then ``osmesa`` are tried, each in a short subprocess (a failed OpenGL
  platform cannot be unloaded from a process), and the first that renders is exported to
  ``MUJOCO_GL``/``PYOPENGL_PLATFORM`` so worker processes inherit the choice.

The GL context is created on the first render, not in ``__init__``, so a renderer can be
built in a parent process and used in a forked or spawned worker. Call :meth:`Renderer.close`
(or use it as a context manager) to free it.

On software GL (Mesa llvmpipe) MuJoCo's default 4096x4096 shadow map and 4x multisampling
cost 20-100 ms a frame; the ``fast`` preset turns both off (about 1 ms a 128x128 frame) and is
the default for observations. Unless ``LP_NUM_THREADS`` is set, llvmpipe is told to render in
the calling thread, which is faster for observation-sized frames. ``pretty`` keeps shadows,
reflections and multisampling for videos.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import subprocess
import sys
from collections.abc import Sequence

import mujoco
import numpy as np

BACKENDS = ("egl", "osmesa")


class RenderingError(RuntimeError):
    """No working OpenGL backend, or a render request that cannot be met."""


@dataclasses.dataclass(frozen=True)
class RenderQuality:
    """Visual quality settings, applied when a model's render context is built.

    Attributes:
        name: preset name.
        shadow_size: shadow map side in pixels (0 disables shadows).
        multisamples: offscreen multisampling (0 disables it).
        reflections: render reflective materials (a second pass).
        num_slices: tessellation of spheres, capsules and cylinders.

    """

    name: str
    shadow_size: int
    multisamples: int
    reflections: bool
    num_slices: int


PRESETS = {
    "fast": RenderQuality("fast", shadow_size=0, multisamples=0, reflections=False, num_slices=16),
    "pretty": RenderQuality(
        "pretty", shadow_size=2048, multisamples=4, reflections=True, num_slices=28
    ),
}

_PROBE = (
    "import os, sys; os.environ['MUJOCO_GL'] = sys.argv[1]; import mujoco; "
    "c = mujoco.GLContext(8, 8); c.make_current(); c.free()"
)
_selected_backend: str | None = None


def _probe_backend(name: str) -> tuple[bool, str]:
    env = dict(os.environ)
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        result = subprocess.run(
            [sys.executable, "-c", _PROBE, name],
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
        )
    except subprocess.TimeoutExpired:
        return False, "timed out"
    last = result.stderr.strip().splitlines()[-1:] or [""]
    return result.returncode == 0, last[0]


def select_backend() -> str:
    """Return the OpenGL backend to render with, choosing and exporting one if none is set.

    Raises:
        RenderingError: if ``MUJOCO_GL`` names an unknown backend, or none of ``egl``,
            ``osmesa`` works; the message says what to install or set.

    """
    global _selected_backend
    if _selected_backend is not None:
        return _selected_backend
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    if requested:
        if requested not in BACKENDS + ("glfw", "glx"):
            raise RenderingError(
                f"MUJOCO_GL={requested!r} is not a backend baxter-imitate can render with; "
                "set MUJOCO_GL=egl (headless, recommended), osmesa or glfw (needs a display), "
                "or unset it to let baxter-imitate choose."
            )
        _selected_backend = requested
        return requested
    failures = []
    for name in BACKENDS:
        ok, why = _probe_backend(name)
        if ok:
            os.environ["MUJOCO_GL"] = name
            os.environ.setdefault("PYOPENGL_PLATFORM", name)
            _selected_backend = name
            return name
        failures.append(f"{name}: {why}")
    raise RenderingError(
        "no headless OpenGL backend works (" + "; ".join(failures) + "). On Debian/Ubuntu "
        "install Mesa: `apt-get install libegl1 libgl1-mesa-dri libosmesa6`, or set MUJOCO_GL "
        "to a backend that works on this machine."
    )


def gl_context_class(backend: str):
    """MuJoCo's ``GLContext`` class of ``backend`` (``egl``, ``osmesa``, ``glfw``)."""
    module = {"egl": "mujoco.egl", "osmesa": "mujoco.osmesa", "glfw": "mujoco.glfw"}.get(
        backend, "mujoco.glfw"
    )
    try:
        return importlib.import_module(module).GLContext
    except Exception as err:  # noqa: BLE001 - any import failure means the backend is unusable
        raise RenderingError(
            f"cannot load the {backend!r} OpenGL backend ({err}); set MUJOCO_GL=egl or "
            "MUJOCO_GL=osmesa, or unset it, and make sure Mesa is installed "
            "(`apt-get install libegl1 libgl1-mesa-dri libosmesa6`)."
        ) from err


class Renderer:
    """Offscreen RGB renderer for one model at a time, with a lazily created GL context.

    Args:
        model: the model to render.
        width: image width in pixels.
        height: image height in pixels.
        quality: ``"fast"`` (observations) or ``"pretty"`` (videos), or a :class:`RenderQuality`.

    Images are ``HxWx3 uint8`` with the origin at the top-left (OpenCV/PIL orientation).
    Sites, collision geoms (group 3) and decorations are hidden.

    """

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int = 128,
        height: int = 128,
        quality: str | RenderQuality = "fast",
    ) -> None:
        if isinstance(quality, str):
            if quality not in PRESETS:
                raise ValueError(
                    f"unknown render quality {quality!r}; choose one of {sorted(PRESETS)}"
                )
            quality = PRESETS[quality]
        if width <= 0 or height <= 0:
            raise ValueError(f"image size must be positive, got {width}x{height}")
        self.width = int(width)
        self.height = int(height)
        self.quality = quality
        self._model = model
        self._gl = None
        self._mjr: mujoco.MjrContext | None = None
        self._mjr_model: mujoco.MjModel | None = None
        self._scene: mujoco.MjvScene | None = None
        self._init_view()
        self._pixels = np.empty((self.height, self.width, 3), dtype=np.uint8)

    def _init_view(self) -> None:
        self._camera = mujoco.MjvCamera()
        self._option = mujoco.MjvOption()
        self._option.sitegroup[:] = 0
        self._option.geomgroup[:] = 0
        self._option.geomgroup[:3] = 1  # groups 0-2; collision geoms live in group 3
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)

    @property
    def model(self) -> mujoco.MjModel:
        """The model currently rendered."""
        return self._model

    def set_model(self, model: mujoco.MjModel) -> None:
        """Switch to another model, keeping the GL context (a new episode's scene)."""
        self._model = model

    def _ensure_context(self) -> None:
        if self._gl is None:
            backend = select_backend()
            # Mesa's llvmpipe: rasterising a small frame in the calling thread beats handing it
            # to worker threads (2.6 vs 3.7 ms at 128x128 here; same pixels). Read when the
            # driver loads; a value the user set wins; GPU drivers ignore it.
            os.environ.setdefault("LP_NUM_THREADS", "0")
            self._gl = gl_context_class(backend)(max(self.width, 1), max(self.height, 1))
        self._gl.make_current()
        if self._mjr_model is not self._model:
            self._build_model_context()

    def _build_model_context(self) -> None:
        model = self._model
        q = self.quality
        vis = model.vis
        saved = (
            vis.quality.shadowsize,
            vis.quality.offsamples,
            vis.quality.numslices,
            vis.global_.offwidth,
            vis.global_.offheight,
        )
        vis.quality.shadowsize = q.shadow_size
        vis.quality.offsamples = q.multisamples
        vis.quality.numslices = q.num_slices
        # the offscreen buffer is exactly the image: software GL clears all of it each frame
        vis.global_.offwidth = self.width
        vis.global_.offheight = self.height
        try:
            if self._mjr is not None:
                self._mjr.free()
            self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
            self._scene = mujoco.MjvScene(model, maxgeom=max(1000, 2 * model.ngeom + 100))
        finally:
            (
                vis.quality.shadowsize,
                vis.quality.offsamples,
                vis.quality.numslices,
                vis.global_.offwidth,
                vis.global_.offheight,
            ) = saved
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = q.shadow_size > 0
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = q.reflections
        self._mjr_model = model

    def _camera_id(self, camera: str | int) -> int:
        if isinstance(camera, str):
            cam_id = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
            if cam_id < 0:
                names = [self._model.camera(i).name for i in range(self._model.ncam)]
                raise ValueError(f"camera {camera!r} not in the model; cameras: {names}")
            return cam_id
        if not 0 <= camera < self._model.ncam:
            raise ValueError(f"camera id {camera} out of range [0, {self._model.ncam})")
        return int(camera)

    def render(self, data: mujoco.MjData, camera: str | int) -> np.ndarray:
        """Render ``data`` from a named (or numbered) model camera; returns a new HxWx3 array."""
        cam_id = self._camera_id(camera)
        self._ensure_context()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = cam_id
        mujoco.mjv_updateScene(
            self._model,
            data,
            self._option,
            None,
            self._camera,
            mujoco.mjtCatBit.mjCAT_ALL,
            self._scene,
        )
        mujoco.mjr_render(self._rect, self._scene, self._mjr)
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._mjr)
        return np.flipud(self._pixels).copy()

    def render_many(self, data: mujoco.MjData, cameras: Sequence[str | int]) -> dict:
        """Render several cameras of the same state; returns ``{camera: image}``."""
        return {cam: self.render(data, cam) for cam in cameras}

    def close(self) -> None:
        """Free the GL resources; the renderer can be used again (it recreates them)."""
        if self._gl is not None:
            try:
                self._gl.make_current()
                if self._mjr is not None:
                    self._mjr.free()
            finally:
                self._gl.free()
        self._gl = None
        self._mjr = None
        self._mjr_model = None
        self._scene = None

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown may have torn GL down already
            pass

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for key in ("_gl", "_mjr", "_mjr_model", "_scene"):
            state[key] = None
        for key in ("_camera", "_option", "_rect"):
            state.pop(key)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._init_view()
