"""The evaluation harness: the protocol's seeds, policies by name, parallel and resumed runs."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

import baxter_imitate
from baxter_imitate.evaluation.protocol import episode_seeds
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.evaluation.runner import EvalSettings, aggregate, evaluate, wilson_interval
from baxter_imitate.policy import HoldStill
from baxter_imitate.tasks.registry import TASKS
from baxter_imitate.world import human

gym.register_envs(baxter_imitate)


def test_protocol_v0_seeds_are_published_and_fixed():
    # the README and the protocol module print these: they must never drift
    assert episode_seeds("pour", "novel", 3) == [1625948742, 241500631, 3839871192]
    assert episode_seeds("place", "novel", 2) == [1166260805, 279593848]
    assert episode_seeds("pour", "train", 1) == [4221558276]
    assert len(set(episode_seeds("pour", "novel"))) == 100
    with pytest.raises(ValueError, match="100 test episodes per task"):
        episode_seeds("pour", "novel", 101)
    with pytest.raises(ValueError, match="no evaluation protocol version 3"):
        episode_seeds("pour", "novel", 5, version=3)


def test_every_protocol_group_is_disjoint_from_every_other():
    from baxter_imitate.evaluation.protocol import SPLIT_EPISODES, groups

    seen: dict[int, tuple] = {}
    for g in groups():
        key = (g["task"], g["object_set"], g["split"], g["person_set"])
        seeds = episode_seeds(g["task"], g["object_set"], split=g["split"],
                              person_set=g["person_set"])  # fmt: skip
        assert len(seeds) == len(set(seeds)) == SPLIT_EPISODES[g["split"]]
        for s in seeds:
            assert seen.setdefault(s, key) == key, f"seed {s} is in {seen[s]} and {key}"
    # two object sets, two splits, every person set (the factors of "novel" included)
    assert {g["person_set"] for g in groups()} == set(human.PERSON_SETS)
    assert len(groups()) == 4 * len(human.PERSON_SETS) * len(TASKS)
    assert SPLIT_EPISODES == {"test": 100, "val": 50}
    # the validation group's first seeds are published too
    assert episode_seeds("pour", "novel", 2, split="val") == [1265305294, 3644074672]
    with pytest.raises(ValueError, match="50 val episodes"):
        episode_seeds("pour", "novel", 51, split="val")
    with pytest.raises(ValueError, match="split must be one of test, val, got 'train'"):
        episode_seeds("pour", "novel", 5, split="train")
    with pytest.raises(ValueError, match="person_set must be one of train, novel, novel_col"):
        episode_seeds("pour", "novel", 5, person_set="odd")


def test_the_task_split_is_published_disjoint_and_covers_every_task():
    from baxter_imitate.evaluation.protocol import TASK_SPLIT, split_tasks
    from baxter_imitate.tasks.registry import task_info

    train, held_out = split_tasks("train"), split_tasks("held_out")
    # every user holds out the same tasks: the published split must never drift
    assert held_out == ("stack", "close_book", "push_two_hands")
    assert not set(train) & set(held_out)
    # a new task must be placed in one group before it lands
    assert sorted(train + held_out) == sorted(TASKS) and len(TASK_SPLIT) == 2
    # the held-out tasks differ in kind: one two-handed, one articulated, one grasp
    assert {task_info(t).hands for t in held_out} == {1, 2}
    assert all(task_info(t).hands == 1 for t in train)
    assert task_info("close_book").source == "book" and "press" in train
    with pytest.raises(ValueError, match="task group must be one of train, held_out"):
        split_tasks("test")


def test_wilson_interval():
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and 0.27 < hi < 0.29
    lo, hi = wilson_interval(10, 10)
    assert 0.71 < lo < 0.73 and hi == 1.0
    # the interval holds the rate itself for every count (a bar's error never goes negative)
    for n in range(1, 201):
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n)
    assert wilson_interval(100, 100)[1] == 1.0 and wilson_interval(0, 100)[0] == 0.0


def test_policies_by_name_and_clear_refusals():
    env = gym.make("BaxterImitate/Place-v1", image_size=32)
    assert isinstance(make_policy("hold_still", env), HoldStill)
    assert make_policy("expert", env).privileged
    assert isinstance(make_policy("baxter_imitate.policy:HoldStill", env), HoldStill)
    with pytest.raises(ValueError, match="unknown policy 'nope'.*module:Class"):
        make_policy("nope", env)
    with pytest.raises(ValueError, match="importing no_such_module failed"):
        make_policy("no_such_module:X", env)
    with pytest.raises(ValueError, match="is not a baxter_imitate.policy.Policy subclass"):
        make_policy("baxter_imitate.evaluation.runner:EvalSettings", env)
    with pytest.raises(ValueError, match="does not implement act, reset"):
        make_policy("baxter_imitate.policy:Policy", env)
    with pytest.raises(ValueError, match="needs a goal_generator and an inverse_model"):
        make_policy("hierarchy", env)
    env.close()


SETTINGS = EvalSettings(policy="hold_still", task="place", episodes=3, image_size=32)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, evaluate(SETTINGS, out, workers=1, videos=1, progress=False, log=None)


def test_results_follow_the_documented_schema(serial):
    out, info = serial
    assert json.loads((out / "eval_info.json").read_text()) == info
    assert set(info) >= {"settings", "protocol_version", "versions", "checkpoints", "aggregate",
                         "episodes"}  # fmt: skip
    assert set(info["versions"]) == {"baxter_imitate", "mujoco", "torch"}
    assert info["settings"]["env_id"] == "BaxterImitate/Place-v1"
    agg = info["aggregate"]
    assert agg["episodes"] == 3 and set(agg) >= {"reached", "dropped", "is_success"}
    assert agg["is_success"]["count"] == 0  # holding still never places
    for i, ep in enumerate(info["episodes"]):
        assert ep["index"] == i and ep["seed"] == episode_seeds("place", "novel", 3)[i]
        assert ep["steps"] == 200 and set(ep["flags"]) == {"reached", "dropped", "is_success"}
        assert json.loads(ep["task_config"])["task"] == "place"
        # held still, the object never reaches the box or leaves the hand
        assert set(ep["measures"]) == {"closest_m", "release_offset_m"}
        assert ep["measures"]["release_offset_m"] is None
        assert ep["measures"]["closest_m"] is None or ep["measures"]["closest_m"] > 0.05
    assert agg["measures"]["release_offset_m"] == {"median": None, "measured": 0}
    assert (out / "videos" / "episode_000.mp4").stat().st_size > 1000
    assert not (out / "videos" / "episode_001.mp4").exists()


def test_the_aggregate_gives_each_measures_median_over_the_episodes_that_measured_it():
    def record(closest, release="absent"):
        measures = {"closest_m": closest}
        if release != "absent":
            measures["release_offset_m"] = release
        return {"flags": {"reached": False}, "steps": 200, "measures": measures}

    records = [record(0.04, 0.06), record(0.01, None), record(0.03), record(None, 0.02)]
    records.append({"flags": {}, "steps": 200})  # written before the measures existed
    measures = aggregate("place", records)["measures"]
    assert measures["closest_m"] == {"median": pytest.approx(0.03), "measured": 3}
    assert measures["release_offset_m"] == {"median": pytest.approx(0.04), "measured": 2}


def test_the_result_does_not_depend_on_the_number_of_workers(serial, tmp_path):
    _, one = serial
    two = evaluate(SETTINGS, tmp_path, workers=2, progress=False, log=None)
    strip = [{k: v for k, v in e.items() if k not in ("wall_s", "video")} for e in one["episodes"]]
    assert strip == [{k: v for k, v in e.items() if k not in ("wall_s", "video")}
                     for e in two["episodes"]]  # fmt: skip
    assert one["aggregate"] == two["aggregate"]


def test_a_rerun_keeps_finished_episodes_and_refuses_other_settings(serial, tmp_path):
    out, info = serial
    journal = (out / "episodes.jsonl").read_text().splitlines()
    resumed = tmp_path / "resumed"
    resumed.mkdir()
    (resumed / "settings.json").write_text((out / "settings.json").read_text())
    # two finished episodes and a line torn by a kill
    (resumed / "episodes.jsonl").write_text("\n".join(journal[:2]) + '\n{"index": 2, "se')
    messages = []
    again = evaluate(SETTINGS, resumed, progress=False, log=messages.append)
    assert "2 of 3 episodes already finished" in messages[0]
    assert [e["seed"] for e in again["episodes"]] == [e["seed"] for e in info["episodes"]]
    other = EvalSettings(policy="hold_still", task="place", episodes=2, image_size=32)
    with pytest.raises(ValueError, match="other settings \\(episodes\\)"):
        evaluate(other, resumed, progress=False, log=None)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_policy_that_refuses_its_env_fails_with_its_own_message(tmp_path, workers):
    from synthetic import write_synthetic

    pour_file = write_synthetic(tmp_path / "d", {"train": 2, "val": 0, "test": 0}, 32)
    settings = EvalSettings(policy="nearest", task="place", object_set="novel", episodes=2,
                            checkpoints=(str(pour_file),), image_size=32)  # fmt: skip
    # built in a worker process, the policy's refusal must not read "a worker process died"
    with pytest.raises(ValueError, match="holds 'pour' demos but the env's task is 'place'"):
        evaluate(settings, tmp_path / "out", workers=workers, progress=False, log=None)
    # and it leaves no settings behind: the corrected command may use the same folder
    assert not (tmp_path / "out" / "settings.json").exists()
    fixed = EvalSettings(policy="hold_still", task="place", episodes=1, image_size=32)
    info = evaluate(fixed, tmp_path / "out", workers=workers, progress=False, log=None)
    assert info["aggregate"]["episodes"] == 1 and (tmp_path / "out" / "settings.json").exists()
