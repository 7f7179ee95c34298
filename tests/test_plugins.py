"""Plug-in policies: every registered name runs through the harness, entry points, refusals.

The first test is parameterised over every name ``available_policies()`` returns when the
tests are collected, so a built-in added to ``BUILTIN`` is covered without editing this file
-- except that a learned one needs a recipe for its tiny checkpoints in :data:`RECIPES`, and
its test fails until it has one.
"""

from __future__ import annotations

import dataclasses
import json
import sys

import gymnasium as gym
import jsonschema
import numpy as np
import pytest
import torch
from baxter_imitate.policies import trainable
from synthetic import write_synthetic

import baxter_imitate
from baxter_imitate.cli import main
from baxter_imitate.evaluation.protocol import episode_seeds
from baxter_imitate.evaluation.registry import (
    ENTRY_POINT_GROUP,
    available_policies,
    make_policy,
)
from baxter_imitate.evaluation.runner import EvalSettings, evaluate
from baxter_imitate.evaluation.schema import EVAL_INFO_SCHEMA
from baxter_imitate.learning.checkpoint import save_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

gym.register_envs(baxter_imitate)
SIZE = 32
TASK = "pour"
NAMES = list(dict.fromkeys(p.name for p in available_policies()))  # read at collection time

# TRAINABLE name -> overrides of its cpu preset that make it tiny (epochs, image size and
# DataLoader workers are set for every model)
TINY = {
    "goal-generator": {"base_filters": 4, "disc_filters": 4, "loss": "l1"},
    "inverse-model": {"width": 4, "head": (16,)},
    "end-to-end": {"width": 4, "head": (16,)},
    "daml": {"filters": 4, "hidden": (16,), "adapt_filters": 4},
}


@dataclasses.dataclass
class Tiny:
    """What a recipe may use: a synthetic data file and tiny trained checkpoints."""

    data: str
    root: object  # tmp_path_factory
    made: dict = dataclasses.field(default_factory=dict)

    def checkpoint(self, model: str) -> str:
        """The last.pt of ``model`` (a TRAINABLE name) trained for one step on ``data``."""
        if model not in self.made:
            cls, preset = trainable(model)
            fields = {f.name for f in dataclasses.fields(cls.config_class)}
            overrides = {"image_size": SIZE, "epochs": 1, **TINY.get(model, {})}
            overrides.update({k: 0 for k in ("num_workers", "decay_epochs") if k in fields})
            out = self.root.mktemp(model)
            options = TrainOptions(data=self.data, out=out, threads=1, steps_per_epoch=1,
                                   val_batches=1, progress=False, log=None)  # fmt: skip
            train(cls, preset("cpu", **overrides), options)
            self.made[model] = str(out / "last.pt")
        return self.made[model]


# Learned policy name -> recipe(tiny) returning (checkpoints, options) for a short run.
# A learned built-in without a recipe fails test_every_policy_runs_an_episode: add it here.
RECIPES = {
    "hierarchy": lambda tiny: (
        [tiny.checkpoint("goal-generator"), tiny.checkpoint("inverse-model")],
        {},
    ),
    "end_to_end": lambda tiny: ([tiny.checkpoint("end-to-end")], {}),
    "daml": lambda tiny: ([tiny.checkpoint("daml")], {}),
    "nearest": lambda tiny: ([tiny.data], {}),  # its "checkpoint" is a dataset file
}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    data = write_synthetic(tmp_path_factory.mktemp("data"), {"train": 2, "val": 1, "test": 0},
                           SIZE, task=TASK)  # fmt: skip
    return Tiny(data=str(data), root=tmp_path_factory)


@pytest.fixture(scope="module")
def env():
    env = gym.make(f"BaxterImitate/{TASK.capitalize()}-v1", image_size=SIZE)
    yield env
    env.close()


def _recipe(name, tiny, env):
    """(checkpoints, options) to build ``name`` with; fails for a learned name without one."""
    if name in RECIPES:
        return RECIPES[name](tiny)
    try:
        make_policy(name, env)
    except ValueError as err:
        pytest.fail(
            f"policy {name!r} cannot be built without checkpoints or options ({err}); add a "
            "recipe for its tiny checkpoints to RECIPES in tests/test_plugins.py"
        )
    return [], {}


def _validate(info: dict) -> None:
    jsonschema.Draft202012Validator(EVAL_INFO_SCHEMA).validate(info)


@pytest.mark.parametrize("name", NAMES)
def test_every_policy_runs_an_episode(name, tiny, env, tmp_path):
    checkpoints, options = _recipe(name, tiny, env)
    settings = EvalSettings(policy=name, task=TASK, episodes=1, image_size=SIZE,
                            checkpoints=tuple(checkpoints),
                            options=tuple(sorted(options.items())))  # fmt: skip
    info = evaluate(settings, tmp_path, workers=1, progress=False, log=None)
    _validate(info)
    assert json.loads((tmp_path / "eval_info.json").read_text()) == info
    (episode,) = info["episodes"]
    assert episode["seed"] == episode_seeds(TASK, "novel", 1)[0] and episode["steps"] == 200
    assert [c["path"] for c in info["checkpoints"]] == list(checkpoints)


def test_every_listed_policy_loads_and_says_what_it_is():
    for p in available_policies():
        assert p.problem is None, f"{p.name}: {p.problem}"
        assert p.description, f"{p.name} ({p.target}): give it a docstring; its first line lists it"
    assert {"expert", "hold_still", "hierarchy"} <= set(NAMES)


class _Foreign(torch.nn.Linear):
    """A model of a kind no policy takes, saved as a real checkpoint."""

    kind = "foreign_kind"

    def config_dict(self):
        return {"image_size": SIZE}


@pytest.mark.parametrize("name", sorted(set(RECIPES) & set(NAMES)))
def test_learned_policies_explain_wrong_checkpoints(name, tiny, env, tmp_path):
    checkpoints, options = RECIPES[name](tiny)
    foreign = save_checkpoint(tmp_path / "foreign.pt", _Foreign(1, 1), {}, 1, 0.0, [], {})
    junk = tmp_path / "notes.pt"
    junk.write_text("not a checkpoint")
    for i in range(len(checkpoints)):
        # a model checkpoint's stand-in must be named by its kind; a data file's by its path
        foreign_says = "foreign_kind" if checkpoints[i].endswith(".pt") else str(foreign)
        for wrong, says in ((foreign, foreign_says), (junk, str(junk))):
            given = [*checkpoints[:i], str(wrong), *checkpoints[i + 1 :]]
            with pytest.raises(ValueError, match=says.replace(".", r"\.")):
                make_policy(name, env, given, options)
        if len(checkpoints) > 1:
            with pytest.raises(ValueError, match="checkpoint"):
                make_policy(name, env, checkpoints[:i] + checkpoints[i + 1 :], options)
    with pytest.raises(ValueError, match="no checkpoint at .*missing.pt"):
        settings = EvalSettings(policy=name, task=TASK, episodes=1, image_size=SIZE,
                                checkpoints=(str(tmp_path / "missing.pt"),))  # fmt: skip
        evaluate(settings, tmp_path / "out", progress=False, log=None)


def test_the_hierarchy_points_perfect_goals_to_their_benchmark(tiny, env):
    checkpoints, _ = RECIPES["hierarchy"](tiny)
    with pytest.raises(ValueError, match="closed_loop.py --oracle-data"):
        make_policy("hierarchy", env, checkpoints[1:], {"oracle": True})


# ------------------------------------------------------------------ entry points
PLUGIN = '''
import numpy as np
from baxter_imitate.policy import Policy


class Steady(Policy):
    """Holds its start pose (an entry-point test policy).

    More text that the listing does not show.
    """

    name = "steady"

    def __init__(self, gain=1.0, checkpoint=None):
        self.gain, self.checkpoint = gain, checkpoint

    def reset(self, human_demo, observation):
        self.action = np.asarray(observation["agent_pos"], np.float32).copy()

    def act(self, observation):
        return self.action


class Half(Policy):
    """Forgets act."""

    def reset(self, human_demo, observation):
        pass


class NotAPolicy:
    """Acts, but is no Policy."""

    def act(self, observation):
        return observation["agent_pos"]
'''

ENTRY_POINTS = """
[baxter_imitate.policies]
steady = bi_plugin_demo:Steady
half = bi_plugin_demo:Half
not_a_policy = bi_plugin_demo:NotAPolicy
no_such_attr = bi_plugin_demo:Nope
broken = bi_plugin_broken:Anything
hold_still = bi_plugin_demo:Steady
"""


def _dist(root, name, version, entry_points):
    info = root / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text(entry_points)


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """A package ``bi-plugin-demo`` declaring policies, as pip would leave it on sys.path."""
    (tmp_path / "bi_plugin_demo.py").write_text(PLUGIN)
    (tmp_path / "bi_plugin_broken.py").write_text("raise RuntimeError('boom at import')\n")
    _dist(tmp_path, "bi-plugin-demo", "0.1", ENTRY_POINTS)
    for module in ("bi_plugin_demo", "bi_plugin_broken"):
        monkeypatch.delitem(sys.modules, module, raising=False)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def test_entry_points_are_discovered_listed_and_their_failures_explained(installed):
    found = {p.name: p for p in available_policies() if p.source != "built-in"}
    assert set(found) == {"steady", "half", "not_a_policy", "no_such_attr", "broken",
                          "hold_still"}  # fmt: skip
    steady = found["steady"]
    assert steady.source == "entry point (bi-plugin-demo 0.1)"
    assert steady.target == "bi_plugin_demo:Steady" and steady.problem is None
    assert steady.description == "Holds its start pose (an entry-point test policy)."
    assert "does not implement act" in found["half"].problem
    assert "is not a baxter_imitate.policy.Policy subclass" in found["not_a_policy"].problem
    broken = found["broken"].problem
    assert (
        f"entry point `broken = bi_plugin_broken:Anything` (group {ENTRY_POINT_GROUP}, "
        "from bi-plugin-demo 0.1) failed to load: RuntimeError: boom at import" in broken
    )
    assert "Traceback" not in broken
    assert "failed to load: AttributeError" in found["no_such_attr"].problem
    assert "shadowed by the built-in 'hold_still'" in found["hold_still"].problem
    assert "--policy bi_plugin_demo:Steady" in found["hold_still"].problem


def test_entry_point_policies_are_built_by_name(installed, env, tmp_path):
    policy = make_policy("steady", env, options={"gain": 2.0})
    assert type(policy).__name__ == "Steady" and policy.gain == 2.0
    assert make_policy("steady", env, [tmp_path / "w.pt"]).checkpoint == str(tmp_path / "w.pt")
    assert type(make_policy("hold_still", env)).__module__ == "baxter_imitate.policy"
    with pytest.raises(ValueError, match="could not be built as Steady.*'speed'"):
        make_policy("steady", env, options={"speed": 1})
    with pytest.raises(ValueError, match="`broken = bi_plugin_broken:Anything`.*boom at import"):
        make_policy("broken", env)
    with pytest.raises(ValueError, match="'half' does not implement act"):
        make_policy("half", env)
    with pytest.raises(ValueError, match="installed entry points: .*steady"):
        make_policy("stedy", env)
    # through the harness, as `baxter-imitate eval --policy steady` runs it
    settings = EvalSettings(policy="steady", task=TASK, episodes=1, image_size=SIZE)
    _validate(evaluate(settings, tmp_path / "run", progress=False, log=None))


def test_a_name_two_packages_declare_is_refused(installed, env):
    _dist(installed, "bi-plugin-other", "2.0", "[baxter_imitate.policies]\n"
          "steady = bi_plugin_demo:Half\n")  # fmt: skip
    problems = [p.problem for p in available_policies() if p.name == "steady"]
    assert len(problems) == 2 and all("also declared by bi-plugin-" in p for p in problems)
    with pytest.raises(ValueError, match="declared by several installed packages.*bi_plugin_"):
        make_policy("steady", env)


def test_the_policies_command_lists_names_sources_and_problems(installed, capsys):
    assert main(["policies"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].split() == ["name", "source", "description"]
    assert any(line.split()[:2] == ["hierarchy", "built-in"] for line in lines)
    row = next(line for line in lines if line.startswith("steady "))
    assert "entry point (bi-plugin-demo 0.1)" in row and "Holds its start pose" in row
    assert "! broken (entry point (bi-plugin-demo 0.1)): " in out and "boom at import" in out
    assert main(["policies", "--json"]) == 0
    listed = {p["name"]: p for p in json.loads(capsys.readouterr().out)}
    assert listed["expert"]["source"] == "built-in" and listed["half"]["problem"]


# ------------------------------------------------------------------ refusals
def test_wrong_names_fail_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "never"
    code = main(["eval", "--policy", "nope", "--episodes", "1", "--image-size", str(SIZE),
                 "--out", str(out), "--no-progress"])  # fmt: skip
    assert code == 2 and not out.exists()
    err = capsys.readouterr().err
    assert "unknown policy 'nope'" in err and "baxter-imitate policies" in err
    for name, says in (
        ("baxter_imitate.policy:Nope", "baxter_imitate.policy has no Nope"),
        ("baxter_imitate.policy:np", "is not a baxter_imitate.policy.Policy subclass"),
    ):
        assert main(["eval", "--policy", name, "--out", str(out), "--no-progress"]) == 2
        assert says in capsys.readouterr().err and not out.exists()


def test_the_schema_rejects_what_it_does_not_document(tmp_path):
    settings = EvalSettings(policy="hold_still", task="place", episodes=1, image_size=SIZE)
    info = evaluate(settings, tmp_path, progress=False, log=None)
    _validate(info)
    assert set(info["episodes"][0]["flags"]) == {"reached", "dropped", "is_success"}
    broken = [
        ("aggregate", lambda a: a.pop("dropped")),  # place results carry their flag
        ("episodes", lambda e: e[0].update(steps="200")),
        ("versions", lambda v: v.pop("mujoco")),
        ("settings", lambda s: s.update(backend="ray")),  # an undocumented key
    ]
    for key, damage in broken:
        copy = json.loads(json.dumps(info))
        damage(copy[key])
        with pytest.raises(jsonschema.ValidationError):
            _validate(copy)
    assert np.isclose(info["aggregate"]["mean_steps"], 200)
