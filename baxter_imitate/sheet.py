"""Contact sheets: several labelled views tiled into one image, written as PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np


def label(image: np.ndarray, text: str, scale: float = 0.4) -> np.ndarray:
    """A copy of an RGB image with ``text`` on a dark band along its top edge."""
    out = image.copy()
    band = max(12, int(28 * scale))
    out[:band] = (out[:band] * 0.35).astype(np.uint8)
    cv2.putText(
        out,
        text,
        (4, band - 4),
        cv2.FONT_HERSHEY_SIMPLEX,
        scale,
        (255, 255, 255),
        1,
        cv2.LINE_AA,
    )
    return out


def tile(images: Sequence[np.ndarray], columns: int, gap: int = 2) -> np.ndarray:
    """Tile equally sized HxWx3 images row by row into one image, on a white background."""
    if not images:
        raise ValueError("nothing to tile: no images given")
    h, w = images[0].shape[:2]
    if any(im.shape[:2] != (h, w) for im in images):
        raise ValueError("all images of a sheet must have the same size")
    rows = -(-len(images) // columns)
    sheet = np.full(
        (rows * h + (rows - 1) * gap, columns * w + (columns - 1) * gap, 3), 255, dtype=np.uint8
    )
    for i, im in enumerate(images):
        r, c = divmod(i, columns)
        sheet[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = im
    return sheet


def write_png(path: str | Path, image: np.ndarray) -> None:
    """Write an RGB uint8 image as PNG, creating the parent folder.

    Raises:
        ValueError: if ``path`` does not end in ``.png``.
        RuntimeError: if the file cannot be written.

    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"contact sheets are written as .png, got {path.name!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
        raise RuntimeError(f"could not write {path}: is its folder writable?")


def scene_sheet(
    task: str = "pour", seed: int = 0, object_set: str = "train", size: int = 256
) -> np.ndarray:
    """Render a sampled scene from both cameras, robot acting and human acting (2x2 sheet)."""
    from baxter_imitate.tasks.config import sample_task_config
    from baxter_imitate.tasks.grasping import initial_state
    from baxter_imitate.world.rendering import Renderer
    from baxter_imitate.world.scene import CAMERAS, compose_scene

    config = sample_task_config(task, np.random.default_rng(seed), object_set)
    views = []
    for actor in ("robot", "human"):
        scene = compose_scene(config.with_actor(actor))
        data = initial_state(scene)
        with Renderer(scene.model, size, size, quality="pretty") as renderer:
            for camera in CAMERAS:
                views.append(label(renderer.render(data, camera), f"{actor} acting: {camera}"))
    return tile(views, columns=2)


def gallery_sheet(
    tasks: Sequence[str] | None = None, seed: int = 0, size: int = 112, per_row: int = 6
) -> np.ndarray:
    """Every task at a glance: Baxter's first-person view at the start, the person mid-task.

    Two labelled views per task (the robot's ``head`` camera at the episode's start; the
    person's video, as the robot sees it, at its middle frame), ``per_row`` tasks a row.
    """
    from baxter_imitate.tasks.config import sample_task_config
    from baxter_imitate.tasks.experts.human import seeded_human_demo
    from baxter_imitate.tasks.grasping import initial_state
    from baxter_imitate.tasks.registry import TASKS, task_info
    from baxter_imitate.world.rendering import Renderer
    from baxter_imitate.world.scene import compose_scene

    views = []
    for task in TASKS if tasks is None else tasks:
        config = sample_task_config(task, np.random.default_rng(seed))
        scene = compose_scene(config)
        with Renderer(scene.model, size, size, quality="pretty") as renderer:
            head = renderer.render(initial_state(scene), "head")
            demo = seeded_human_demo(config, seed, image_size=size, renderer=renderer)
        name = task_info(task).env_name
        views.append(label(head, f"{name}: robot"))
        views.append(label(demo.video[len(demo.video) // 2], f"{name}: person"))
    return tile(views, columns=2 * per_row)
