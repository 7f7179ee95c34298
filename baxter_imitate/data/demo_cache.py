"""An opt-in on-disk cache of human demonstration videos, so repeated resets skip recording.

Recording the person's demonstration is most of a reset's cost (its physics, inverse
kinematics and 200 rendered frames). An evaluation that replays the same protocol episodes
again and again, or several policies scored on the same seeds, can keep the videos on disk:
pass ``demo_cache="DIR"`` to ``gym.make`` (or set ``BAXTER_IMITATE_DEMO_CACHE=DIR``).

An entry is keyed by everything that determines the video: the task configuration's JSON,
the demo seed, the image size, the environment version, the data version
(:data:`baxter_imitate.data.dataset.DATA_VERSION`, bumped with any change to what the person
or the renderer draws) and the MuJoCo version, so an upgrade that changes a video never
serves a stale one, and one that does not keeps the cache. It is an ``.npz`` file holding the
video and a JSON header that repeats the key and the video's SHA-256; it is written to a
temporary name and renamed into place (a crash leaves no half entry), and one that fails
to load, whose header does not match its key, or whose bytes do not match their checksum
is ignored and rewritten. The cache never grows on its own accord beyond the entries used:
delete the folder to empty it.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path

import numpy as np

ENV_VAR = "BAXTER_IMITATE_DEMO_CACHE"
FORMAT = 1


def _versions() -> dict:
    import mujoco

    from baxter_imitate.data.dataset import DATA_VERSION  # (here: dataset imports the envs)

    return {"data_version": DATA_VERSION, "mujoco": mujoco.__version__}


class DemoCache:
    """Human demo videos on disk, keyed by what determines them (see the module docstring).

    Args:
        root: the cache folder (created on the first write).

    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    @classmethod
    def from_setting(cls, setting: str | Path | bool | None) -> DemoCache | None:
        """The cache named by an env's ``demo_cache`` argument, else by the environment.

        ``False`` is no cache, whatever the environment names (a measurement of recording).
        """
        if setting is False:
            return None
        value = setting if setting is not None else os.environ.get(ENV_VAR)
        return cls(value) if value else None

    @staticmethod
    def key(config_json: str, demo_seed: int, image_size: int, version: int) -> dict:
        """Everything that determines a video."""
        return {
            "format": FORMAT,
            "config": config_json,
            "demo_seed": int(demo_seed),
            "image_size": int(image_size),
            "env_version": int(version),
            **_versions(),
        }

    def path(self, key: dict) -> Path:
        """The entry's file."""
        digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()
        return self.root / digest[:2] / f"{digest}.npz"

    def get(self, key: dict) -> np.ndarray | None:
        """The cached video, or ``None`` when absent, stale or damaged."""
        path = self.path(key)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as f:
                header = json.loads(str(f["header"]))
                video = f["video"]
            fresh = header.get("key") == key and header.get("sha256") == _digest(video)
        except Exception:  # noqa: BLE001 - damaged bytes raise zlib.error, TokenError, ...
            return None  # an entry that cannot be read is recorded again and rewritten
        return video if fresh else None

    def put(self, key: dict, video: np.ndarray) -> Path:
        """Store a video atomically; returns the entry's path."""
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        header = json.dumps({"key": key, "sha256": _digest(video), "shape": list(video.shape)})
        buffer = io.BytesIO()
        np.savez_compressed(buffer, video=np.ascontiguousarray(video), header=np.array(header))
        tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
        tmp.write_bytes(buffer.getvalue())
        os.replace(tmp, path)
        return path


def _digest(video: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(video).tobytes()).hexdigest()
