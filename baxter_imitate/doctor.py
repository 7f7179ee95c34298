"""``baxter-imitate doctor``: check that headless rendering works and report versions."""

from __future__ import annotations

import hashlib
import importlib.metadata
import platform
import time


def versions() -> dict[str, str]:
    """Versions of Python, of the baxter-imitate code that runs and of the packages it uses."""
    import baxter_imitate

    # the code's own version, not the installed metadata's: an editable checkout that moved
    # on (or is shadowed on sys.path) keeps the metadata of its last `pip install`
    out = {"python": platform.python_version(), "baxter-imitate": baxter_imitate.__version__}
    for name in (
        "mujoco",
        "dm-control",
        "gymnasium",
        "numpy",
        "torch",
        "opencv-python-headless",
        "h5py",
    ):
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def run(size: int = 128) -> int:
    """Print versions, the OpenGL backend and a rendered head frame's checksum; 0 if all works."""
    import numpy as np

    from baxter_imitate.tasks.config import sample_task_config
    from baxter_imitate.tasks.grasping import initial_state
    from baxter_imitate.world.rendering import Renderer, RenderingError, select_backend
    from baxter_imitate.world.scene import compose_scene

    for name, version in versions().items():
        print(f"{name:>24}: {version}")
    try:
        backend = select_backend()
    except RenderingError as err:
        print(f"{'rendering':>24}: FAILED: {err}")
        return 1
    print(f"{'MUJOCO_GL':>24}: {backend}")
    scene = compose_scene(sample_task_config("pour", np.random.default_rng(0)))
    data = initial_state(scene)
    with Renderer(scene.model, size, size) as renderer:
        renderer.render(data, "head")
        start = time.perf_counter()
        frames = 50
        for _ in range(frames):
            image = renderer.render(data, "head")
        per_frame = (time.perf_counter() - start) / frames
    digest = hashlib.sha256(image.tobytes()).hexdigest()[:16]
    print(
        f"{'head frame':>24}: {size}x{size}, fast preset, {per_frame * 1e3:.2f} ms, sha256 {digest}"
    )
    print("rendering works")
    return 0
