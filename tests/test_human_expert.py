"""The scripted human demonstrator: video format, determinism, pace and task success."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_imitate.tasks.config import sample_task_config
from baxter_imitate.tasks.experts import human as human_expert
from baxter_imitate.tasks.experts import plan as task_plans
from baxter_imitate.world import human
from baxter_imitate.world.rendering import Renderer

SIZE = 64  # small frames keep the tests fast; the default 128 is exercised once


def _config(task: str, seed: int):
    return sample_task_config(task, np.random.default_rng(seed))


@pytest.fixture(scope="module")
def renderer():
    with Renderer(None, SIZE, SIZE) as r:
        yield r


@pytest.fixture(scope="module")
def demos(renderer):
    """Two seeds of each task, recorded once for the module."""
    out = {}
    for task in ("pour", "place"):
        for seed in (0, 1):
            out[task, seed] = human_expert.record_human_demo(
                _config(task, seed), np.random.default_rng(100 + seed), SIZE, renderer=renderer
            )
    return out


def test_video_has_the_requested_frames_and_size(demos):
    for demo in demos.values():
        assert demo.video.shape == (200, SIZE, SIZE, 3)
        assert demo.video.dtype == np.uint8
        assert demo.time_warp.shape == (200,)
        assert demo.video.std() > 10  # a scene, not a blank image
        assert not np.array_equal(demo.video[0], demo.video[-1])  # the person moved


def test_default_size_and_own_renderer():
    demo = human_expert.record_human_demo(
        _config("place", 3), np.random.default_rng(3), n_frames=50
    )
    assert demo.video.shape == (50, 128, 128, 3) and demo.video.dtype == np.uint8


def test_same_seed_same_bytes_other_seed_other_pace(demos, renderer):
    config = _config("pour", 0)
    again = human_expert.record_human_demo(
        config, np.random.default_rng(100), SIZE, renderer=renderer
    )
    first = demos["pour", 0]
    assert again.video.tobytes() == first.video.tobytes()
    np.testing.assert_array_equal(again.time_warp, first.time_warp)
    assert again.raw_length == first.raw_length and again.success == first.success
    other = human_expert.record_human_demo(
        config, np.random.default_rng(999), SIZE, renderer=renderer
    )
    assert other.raw_length != first.raw_length
    assert not np.array_equal(other.time_warp, first.time_warp)
    assert other.video.tobytes() != first.video.tobytes()


def test_human_demos_succeed_and_the_beads_pour(demos):
    for (task, seed), demo in demos.items():
        assert demo.success["is_success"], (task, seed, demo.success)
        assert demo.success["reached"]
        assert demo.success["poured" if task == "pour" else "dropped"]
        if task == "pour":
            assert demo.beads_in_target > 0.5, (seed, demo.beads_in_target)
        else:
            assert demo.beads_in_target == 0.0
        assert demo.ik_misses == 0, (task, seed)
        assert demo.max_lean < 0.7, (task, seed, demo.max_lean)  # no stoop over the table


def test_more_seeds_succeed(renderer):
    for task, seed in (("pour", 5), ("place", 5), ("pour", 8)):
        demo = human_expert.record_human_demo(
            _config(task, seed), np.random.default_rng(seed), SIZE, n_frames=20, renderer=renderer
        )
        assert demo.success["is_success"], (task, seed, demo.success)
        if task == "pour":
            assert demo.beads_in_target > 0.5


def test_novel_people_short_and_tall_succeed(renderer):
    lo, hi = human.SAMPLED_STATURE_RANGE
    for task in ("pour", "place"):
        heights = []
        for seed in (0, 2):  # one of each novel stature band, for both tasks
            config = sample_task_config(task, np.random.default_rng(seed), person_set="novel")
            heights.append(config.human.height)
            demo = human_expert.record_human_demo(
                config, np.random.default_rng(100 + seed), SIZE, n_frames=20, renderer=renderer
            )
            assert demo.success["is_success"], (task, seed, config.human.height, demo.success)
            assert demo.ik_misses == 0, (task, seed)
            if task == "pour":
                assert demo.beads_in_target > 0.5
        assert min(heights) < lo and max(heights) > hi, (task, heights)


def test_time_warp_is_monotone_and_covers_the_plan(demos):
    lengths = set()
    for demo in demos.values():
        warp = demo.time_warp
        assert np.all(np.diff(warp) >= 0.0)
        assert np.sum(warp == 0.0) > 1  # the person waits at the start ...
        assert np.sum(warp == warp[-1]) > 1  # ... and lingers at the end
        lengths.add(demo.raw_length)
    assert len(lengths) == len(demos)  # the raw length varies with the pace


def test_sample_time_warp_ranges_and_monotonicity():
    speeds = []
    for seed in range(50):
        warp = human_expert.sample_time_warp(np.random.default_rng(seed), 12.5)
        lo, hi = human_expert.SPEED_RANGE
        assert lo <= warp.speed <= hi
        assert human_expert.START_PAUSE[0] <= warp.start_pause <= human_expert.START_PAUSE[1]
        assert human_expert.END_PAUSE[0] <= warp.end_pause <= human_expert.END_PAUSE[1]
        t = np.linspace(0.0, warp.total_duration, 500)
        source = warp.source_time(t)
        assert np.all(np.diff(source) >= 0.0)
        assert source[0] == 0.0 and source[-1] == pytest.approx(12.5)
        # the pace is the speed modulated, not a single constant
        pace = np.diff(warp.grid_source) / np.diff(warp.grid_time)
        assert pace.max() / pace.min() > 1.05
        speeds.append(warp.speed)
    assert min(speeds) < 0.9 and max(speeds) > 1.15
    a = human_expert.sample_time_warp(np.random.default_rng(7), 9.5)
    b = human_expert.sample_time_warp(np.random.default_rng(7), 9.5)
    np.testing.assert_array_equal(a.grid_time, b.grid_time)


def test_plan_duration_matches_the_shared_plan(demos):
    # The demonstration plays the plan the robot plays: its last frame shows the plan's end.
    for (task, seed), demo in demos.items():
        config = _config(task, seed)
        plan = task_plans.task_plan(
            config, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3)
        )
        assert demo.time_warp[-1] == pytest.approx(task_plans.duration(plan))


def test_renderer_of_another_size_is_refused(renderer):
    with pytest.raises(ValueError, match="64x64"):
        human_expert.record_human_demo(
            _config("place", 0), np.random.default_rng(0), 128, renderer=renderer
        )
    with pytest.raises(ValueError):
        human_expert.record_human_demo(_config("place", 0), np.random.default_rng(0), n_frames=1)
