"""Browser-playable videos (H.264 MP4 through imageio-ffmpeg's bundled ffmpeg)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np


def write_mp4(path: str | Path, frames: Iterable[np.ndarray], fps: int = 10) -> int:
    """Write RGB uint8 frames (all the same size) as an H.264 MP4; returns the frame count.

    Raises:
        ValueError: if no frames are given or their sizes differ.

    """
    import imageio_ffmpeg

    path = Path(path)
    if path.suffix.lower() != ".mp4":
        raise ValueError(f"videos are written as .mp4, got {path.name!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    writer, shape, count = None, None, 0
    try:
        for frame in frames:
            frame = np.ascontiguousarray(frame, dtype=np.uint8)
            if shape is None:
                shape = frame.shape
                writer = imageio_ffmpeg.write_frames(
                    str(path),
                    (shape[1], shape[0]),
                    fps=fps,
                    codec="libx264",
                    pix_fmt_out="yuv420p",  # what browsers decode
                    macro_block_size=2,
                    output_params=["-movflags", "+faststart", "-crf", "20"],
                )
                writer.send(None)
            elif frame.shape != shape:
                raise ValueError(f"frame {count} has shape {frame.shape}, the first had {shape}")
            writer.send(frame)
            count += 1
    finally:
        if writer is not None:
            writer.close()
    if count == 0:
        raise ValueError("no frames to write")
    return count
