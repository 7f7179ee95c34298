import gymnasium as gym
import numpy as np
import pytest
from baxter_imitate.envs import base

import baxter_imitate
from baxter_imitate.data.demo_cache import DemoCache

gym.register_envs(baxter_imitate)


def _fresh_reset(tmp_path, seed=5):
    base._demo_cache.clear()  # the per-process cache would hide the disk
    env = gym.make("BaxterImitate/Place-v1", image_size=32, demo_cache=str(tmp_path))
    _, info = env.reset(seed=seed)
    env.close()
    return info["human_demo"]


def test_disk_cache_serves_identical_videos_without_recording(tmp_path, monkeypatch):
    recorded = _fresh_reset(tmp_path)
    entries = list(tmp_path.glob("*/*.npz"))
    assert len(entries) == 1
    import baxter_imitate.tasks.experts.human as human_expert

    def must_not_record(*args, **kwargs):
        raise AssertionError("the cached demo was recorded again")

    monkeypatch.setattr(human_expert, "seeded_human_demo", must_not_record)
    again = _fresh_reset(tmp_path)
    assert again.tobytes() == recorded.tobytes()


def test_damaged_or_stale_entries_are_ignored_and_rewritten(tmp_path, monkeypatch):
    recorded = _fresh_reset(tmp_path)
    (entry,) = tmp_path.glob("*/*.npz")
    entry.write_bytes(entry.read_bytes()[:1000])  # a torn copy
    assert _fresh_reset(tmp_path).tobytes() == recorded.tobytes()
    assert DemoCache(tmp_path).get(_key_of(entry, tmp_path)) is not None  # rewritten whole

    # another release of the same data version keeps the entry; another data version is
    # another key, so the old entry is never served
    import baxter_imitate
    import baxter_imitate.data.dataset as ds

    monkeypatch.setattr(baxter_imitate, "__version__", "9.9")
    _fresh_reset(tmp_path)
    assert len(list(tmp_path.glob("*/*.npz"))) == 1
    monkeypatch.setattr(ds, "DATA_VERSION", ds.DATA_VERSION + 1)
    _fresh_reset(tmp_path)
    assert len(list(tmp_path.glob("*/*.npz"))) == 2


def test_an_entry_whose_bytes_do_not_match_its_checksum_is_refused(tmp_path):
    cache = DemoCache(tmp_path)
    key = DemoCache.key("{}", 1, 8, 1)
    video = np.zeros((2, 8, 8, 3), np.uint8)
    path = cache.put(key, video)
    assert cache.get(key).tobytes() == video.tobytes()
    with np.load(path) as f:
        header = str(f["header"])
    np.savez_compressed(path, video=video + 1, header=np.array(header))
    assert cache.get(key) is None
    assert cache.get(DemoCache.key("{}", 2, 8, 1)) is None


def test_environment_variable_turns_the_cache_on(tmp_path, monkeypatch):
    monkeypatch.setenv("BAXTER_IMITATE_DEMO_CACHE", str(tmp_path))
    assert DemoCache.from_setting(None).root == tmp_path
    assert DemoCache.from_setting(False) is None  # told none: a measurement of recording
    assert DemoCache.from_setting(tmp_path / "mine").root == tmp_path / "mine"
    monkeypatch.delenv("BAXTER_IMITATE_DEMO_CACHE")
    assert DemoCache.from_setting(None) is None


def _key_of(entry, root):
    import json

    with np.load(entry) as f:
        return json.loads(str(f["header"]))["key"]


@pytest.fixture(autouse=True)
def _clear_process_cache():
    yield
    base._demo_cache.clear()
