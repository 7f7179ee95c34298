"""The gripper cue: its dataset, network, training, checkpoint and place in the hierarchy.

Tiny networks (width 4, 32 px) on the synthetic fixture files of ``tests/synthetic.py``.
"""

from __future__ import annotations

import itertools
import json
import math

import gymnasium as gym
import h5py
import numpy as np
import pytest
import torch
from baxter_imitate.policies.end_to_end import EndToEnd, EndToEndConfig
from baxter_imitate.policies.goal_generator import GoalGenerator, GoalGeneratorConfig
from baxter_imitate.policies.gripper_cue import (
    GripperCue,
    GripperCueConfig,
    fit_schedule,
    preset,
    release_step,
)
from baxter_imitate.policies.hierarchy import GRIPPER_LEAD, HierarchicalPolicy
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig
from benchmark_scripts import load_benchmark
from synthetic import write_synthetic

import baxter_imitate
from baxter_imitate.cli import main as cli_main
from baxter_imitate.data.loaders import COLOR_GAIN, GripperCueDataset, to_array
from baxter_imitate.evaluation.registry import make_policy
from baxter_imitate.evaluation.rollout import run_episode
from baxter_imitate.learning.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

gym.register_envs(baxter_imitate)
SIZE = 32
CROP = 27  # round(32 * 0.85)
pytestmark = pytest.mark.usefixtures("torch_one_thread_seeded")


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    root = tmp_path_factory.mktemp("place")
    return write_synthetic(root, {"train": 2, "val": 1, "test": 1}, SIZE, task="place", seed=3)


def tiny(**overrides) -> GripperCueConfig:
    fields = {"image_size": SIZE, "width": 4, "head": (8,), "batch_size": 8, "epochs": 1,
              "offsets": (0, 10)}  # fmt: skip
    return GripperCueConfig(**{**fields, **overrides})


def _options(data, out, **kw):
    return TrainOptions(data=data, out=out, threads=1, steps_per_epoch=3, val_batches=2,
                        progress=False, log=None, **kw)  # fmt: skip


def test_dataset_reads_the_offset_human_frames_and_the_steps_gripper_commands(place):
    plain = {"offsets": (-2, 0, 5), "crop": 1.0, "color_augment": False}
    data = GripperCueDataset(place, "train", label="robot", **plain)
    person = GripperCueDataset(place, "train", **plain)
    assert len(data) == 2 * 199
    with h5py.File(place, "r") as f:
        human = f["data/train/demo_1/human/images"][()]
        actions = f["data/train/demo_1/robot/actions"][()]
        warp = f["data/train/demo_1/human/time_warp"][()]
        time = f["data/train/demo_1/robot/time"][()]
    for t in (0, 60, 119, 120, 198):
        item = data[199 + t]
        frames = [human[min(199, max(0, t + o))] for o in (-2, 0, 5)]
        assert torch.equal(item["human"], torch.from_numpy(to_array(np.stack(frames))))
        assert torch.equal(item["target"], torch.from_numpy(actions[t, 14:16]))
        assert int(item["t"]) == t and int(item["demo"]) == 1
        # the person's label: the robot's commands at the moment of the plan frame t shows,
        # the first robot step at or past its plan time (the last once the robot is done)
        later = np.flatnonzero(time >= warp[t] - 1e-9)
        step = later[0] if len(later) else 199
        assert torch.equal(person[199 + t]["target"], torch.from_numpy(actions[step, 14:16]))
        assert torch.equal(person[199 + t]["human"], item["human"])
    with pytest.raises(ValueError, match="label must be one of"):
        GripperCueDataset(place, "train", label="hand")


def test_training_samples_are_recoloured_alike_and_seeded(place):
    data = GripperCueDataset(place, "train", offsets=(0, 3), crop=1.0)
    with h5py.File(place, "r") as f:
        frames = f["data/train/demo_0/human/images"][[50, 53]]
    torch.manual_seed(5)
    item = data[50]
    torch.manual_seed(5)  # the same draws: one permutation and gain for both frames
    order = torch.randperm(3).numpy()
    gain = 1 + COLOR_GAIN * (2 * torch.rand(3).numpy() - 1)
    want = np.clip(frames[..., order] * gain, 0, 255).astype(np.uint8)
    assert torch.equal(item["human"], torch.from_numpy(to_array(want)))
    assert not torch.equal(item["human"], torch.from_numpy(to_array(frames)))
    val = GripperCueDataset(place, "val", offsets=(0, 3), crop=1.0)  # evaluation: as recorded
    with h5py.File(place, "r") as f:
        assert torch.equal(
            val[50]["human"],
            torch.from_numpy(to_array(f["data/val/demo_0/human/images"][[50, 53]])),
        )
    centre = GripperCueDataset(place, "val", crop=0.85)  # centre crop outside training
    full = GripperCueDataset(place, "val", crop=1.0)
    assert centre[0]["human"].shape == (12, CROP, CROP)  # the 4 default frames
    assert torch.equal(centre[0]["human"], full[0]["human"][:, 2:29, 2:29])


@pytest.mark.parametrize("fusion", ["early", "late"])
def test_the_network_fuses_the_frames_and_checks_its_inputs(fusion):
    model = GripperCue(tiny(offsets=(0, 10), fusion=fusion))
    human = torch.rand(3, 6, CROP, CROP) * 2 - 1
    swapped = torch.cat([human[:, 3:], human[:, :3]], 1)
    model.eval()
    with torch.no_grad():
        logits = model(human)
        if fusion == "early":  # the frames enter the first convolution together
            assert model.trunk.stem[0].in_channels == 6
            expected = model.head(model.trunk(human))
        else:  # one shared trunk per frame, the features side by side in frame order
            assert model.trunk.stem[0].in_channels == 3
            features = model.trunk(torch.cat([human[:, :3], human[:, 3:]], 0))
            expected = model.head(torch.cat(features.split(3), 1))
        assert logits.shape == (3, 2) and torch.allclose(logits, expected, atol=1e-6)
        assert not torch.allclose(model(swapped), logits)
    full = torch.rand(2, 6, SIZE, SIZE) * 2 - 1
    p = model.predict(full)
    assert p.shape == (2, 2) and ((p >= 0) & (p <= 1)).all()
    assert torch.equal(p, model.predict(full[:, :, 2:29, 2:29]))  # the centre crop
    with pytest.raises(ValueError, match=r"\(N, 6, H, W\): 2 frames \(offsets \[0, 10\]\)"):
        model.predict(torch.rand(1, 9, SIZE, SIZE))
    with pytest.raises(ValueError, match="takes 32x32 frames .*or 27x27 crops"):
        model.predict(torch.rand(1, 6, 40, 40))


def test_configs_and_presets():
    assert preset("cpu").image_size == 64 and preset("paper").image_size == 128
    assert preset("cpu", width=4).width == 4
    for bad, match in [({"offsets": ()}, "offsets"), ({"crop": 0}, "crop"),
                       ({"width": 0}, "width"), ({"stem": "x"}, "stem"),
                       ({"blocks": (1, 1)}, "blocks"), ({"lr": 0}, "lr"),
                       ({"label": "hand"}, "label"), ({"fusion": "mid"}, "fusion")]:  # fmt: skip
        with pytest.raises(ValueError, match=match):
            tiny(**bad)
    with pytest.raises(ValueError, match="unknown gripper-cue config fields"):
        preset("cpu", k=3)
    config = tiny(offsets=[0, 5])  # a JSON round trip gives lists
    assert (
        config.offsets == (0, 5)
        and GripperCue.from_config_dict(GripperCue(config).config_dict()).config == config
    )


def test_loss_decreases_on_a_fixed_batch():
    model = GripperCue(tiny(lr=1e-2))
    opts = model.configure_optimizers()
    batch = {
        "human": torch.rand(8, 6, CROP, CROP) * 2 - 1,
        "target": torch.randint(0, 2, (8, 2)).float(),
    }
    first = model.train_step(batch, opts)["loss"]
    for _ in range(30):
        last = model.train_step(batch, opts)["loss"]
    assert last < 0.5 * first


def test_trains_resumes_and_refuses_another_kind_or_size(place, tmp_path):
    summary = train(GripperCue, tiny(epochs=1), _options(place, tmp_path / "run"))
    assert summary["epochs"] == 1 and math.isfinite(summary["best"])
    ckpt = load_checkpoint(tmp_path / "run" / "best.pt", kind="gripper_cue", image_size=SIZE)
    model = ckpt.build(GripperCue)
    assert model.config == tiny(epochs=1)
    with pytest.raises(CheckpointError, match="'gripper_cue' checkpoint where a 'inverse_model'"):
        load_checkpoint(tmp_path / "run" / "best.pt", kind="inverse_model")
    with pytest.raises(ValueError, match="has 32 px images but this gripper cue is configured"):
        GripperCue(tiny(image_size=48)).make_dataset(place, "train")


def test_fit_schedule_keeps_one_change_per_gripper():
    p = np.full((40, 2), 0.9)
    p[:25, 0] = 0.1  # gripper 0 opens at 25 ...
    p[8:12, 0] = 0.8  # ... after a blip the fit ignores
    p[30:, 1] = 0.2  # gripper 1 closes at 30
    fitted = fit_schedule(p)
    assert fitted.dtype == np.float32
    assert np.array_equal(fitted[:, 0], (np.arange(40) >= 25).astype(np.float32))
    assert np.array_equal(fitted[:, 1], (np.arange(40) < 30).astype(np.float32))
    steady = fit_schedule(np.full((10, 1), 0.3))  # no change: the constant that fits
    assert np.array_equal(steady, np.zeros((10, 1), np.float32))
    with pytest.raises(ValueError, match=r"\(T, G\)"):
        fit_schedule(np.zeros(5))


def test_fit_schedule_takes_as_many_switches_as_it_is_allowed():
    # a stack: the gripper closes at 10 and opens again at 30 (with blips in between)
    p = np.where((np.arange(40) >= 10) & (np.arange(40) < 30), 0.1, 0.9)[:, None]
    p[18:20] = 0.7
    both = (np.arange(40) < 10) | (np.arange(40) >= 30)
    assert np.array_equal(fit_schedule(p, changes=2)[:, 0], both.astype(np.float32))
    assert np.count_nonzero(np.diff(fit_schedule(p, changes=1)[:, 0])) == 1
    assert np.array_equal(fit_schedule(p, changes=0), np.ones((40, 1), np.float32))
    # the best of every schedule with at most two switches, by brute force
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(size=(8, 1))
        best = min(
            np.abs(np.array(s)[:, None] - q).sum()
            for s in itertools.product([0, 1], repeat=8)
            if np.count_nonzero(np.diff(s)) <= 2
        )
        assert np.abs(fit_schedule(q, changes=2) - q).sum() == pytest.approx(best)
    with pytest.raises(ValueError, match="changes must be a whole number"):
        fit_schedule(p, changes=-1)


def test_release_step():
    assert release_step([0.9, 0.2, 0.3, 0.7, 0.1]) == 3
    assert release_step([0.9, 0.9]) is None  # open throughout: no release
    assert release_step([0.1, 0.2]) is None
    assert release_step([0.1, 0.5, 0.51], threshold=0.5) == 2


def test_the_benchmark_times_releases_against_the_demos():
    bench = load_benchmark("gripper_cue")
    truth = {0: np.array([[0, 1]] * 10 + [[1, 1]] * 10, float)}  # gripper 0 opens at 10
    on_time = {0: np.where(np.arange(20)[:, None] >= [12, 0], 0.9, 0.1)}
    row = bench.timing(on_time, truth)
    assert row["releases"] == 1 and row["on_time"] == 1 and row["median_error_steps"] == 2
    assert row["false_releases"] == 0 and row["accuracy"] == pytest.approx(38 / 40)
    never = {0: np.where(np.arange(20)[:, None] >= [99, 0], 0.9, 0.1)}
    assert bench.timing(never, truth)["missed"] == 1
    early = {0: np.where(np.arange(20)[:, None] >= [3, 5], 0.9, 0.1)}
    row = bench.timing(early, truth)
    assert row["early"] == 1 and row["false_releases"] == 1  # gripper 1 never let go in truth


def _hierarchy_files(tmp_path, cue_config):
    gg = GoalGenerator(
        GoalGeneratorConfig(image_size=SIZE, base_filters=4, disc_filters=4, loss="l1")
    )
    inv = InverseModel(InverseModelConfig(image_size=SIZE, width=4, head=(8,)))
    cue = GripperCue(cue_config)
    for name, model in (("gg", gg), ("inv", inv), ("cue", cue)):
        save_checkpoint(tmp_path / f"{name}.pt", model, {}, 1, 0.0, [], {"task": "place"})
    return tmp_path / "gg.pt", tmp_path / "inv.pt", tmp_path / "cue.pt", cue


def _cue_over(cue, video: np.ndarray, offsets) -> np.ndarray:
    """The cue's probabilities at every step of a video (frames clipped to it)."""
    idx = np.clip(np.arange(len(video))[:, None] + np.asarray(offsets), 0, len(video) - 1)
    frames = torch.from_numpy(np.stack([to_array(video[i]) for i in idx]))
    return cue.predict(frames).numpy()


def test_the_hierarchy_fits_one_release_to_the_video_and_sends_it_ahead(tmp_path):
    gg, inv, cue_path, cue = _hierarchy_files(tmp_path, tiny(offsets=(-1, 3)))
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    policy = make_policy("hierarchy", env, [cue_path, inv, gg], {"gripper_lead": 7})
    assert isinstance(policy, HierarchicalPolicy) and policy.gripper_fit
    sent, at = [], []
    act = policy.act

    def recording_act(observation):
        action = act(observation)
        sent.append(action[14:])
        at.append(policy.human_index)
        return action

    policy.act = recording_act
    run_episode(env, policy, seed=2)
    schedule = fit_schedule(_cue_over(cue, policy.human, (-1, 3)))
    assert np.array_equal(policy.gripper_schedule, schedule)
    assert np.array_equal(np.stack(sent), schedule[np.minimum(199, np.add(at, 7))])
    env.close()


def test_the_hierarchy_sends_the_cues_commands_from_the_human_frames(tmp_path):
    gg, inv, cue_path, cue = _hierarchy_files(tmp_path, tiny(offsets=(0, 4)))
    env = gym.make("BaxterImitate/Place-v1", image_size=SIZE)
    policy = make_policy("hierarchy", env, [cue_path, inv, gg], {"gripper_fit": False})
    assert isinstance(policy, HierarchicalPolicy) and policy.gripper_cue is not None
    probabilities, sent = [], []
    act = policy.act

    def recording_act(observation):
        action = act(observation)
        t = min(199, policy.human_index + GRIPPER_LEAD["place"])  # the default lead
        frames = policy.human[np.clip([t, t + 4], 0, len(policy.human) - 1)]
        probabilities.append(cue.predict(torch.from_numpy(to_array(frames)))[0].numpy())
        sent.append(action[14:])
        return action

    policy.act = recording_act
    rollout = run_episode(env, policy, seed=2)
    assert rollout.steps == 200
    expected = (np.stack(probabilities) > 0.5).astype(np.float32)
    assert np.array_equal(np.stack(sent), expected)  # thresholded at gripper_threshold 0.5
    other = GripperCue(tiny(image_size=48))
    save_checkpoint(tmp_path / "cue48.pt", other, {}, 1, 0.0, [], {"task": "place"})
    with pytest.raises(ValueError, match="gripper cue works on 48 px images and the inverse"):
        make_policy("hierarchy", env, [gg, inv, tmp_path / "cue48.pt"])
    stray = EndToEnd(EndToEndConfig(image_size=SIZE, width=4, head=(8,)))
    save_checkpoint(tmp_path / "e2e.pt", stray, {}, 1, 0.0, [], {"task": "place"})
    with pytest.raises(ValueError, match="got a end_to_end checkpoint"):
        make_policy("hierarchy", env, [gg, inv, tmp_path / "e2e.pt"])
    env.close()


def test_the_benchmark_scores_a_cue_checkpoint_per_step_and_fitted(place, tmp_path):
    bench = load_benchmark("gripper_cue")
    cue = GripperCue(tiny())
    save_checkpoint(tmp_path / "cue.pt", cue, {}, 1, 0.0, [], {"task": "place"})
    per_step, fitted = bench.checkpoint_rows(place, "test", tmp_path / "cue.pt")
    assert per_step["reads"] == "human frames t+0, t+10" and "fitted" in fitted["reads"]
    data = cue.make_dataset(place, "test")
    batch = torch.utils.data.default_collate([data[i] for i in range(len(data))])
    p = cue.predict(batch["human"]).numpy()
    truth = batch["target"].numpy()
    assert per_step["accuracy"] == pytest.approx(((p > 0.5) == (truth > 0.5)).mean())
    schedule = fit_schedule(p)
    assert fitted["accuracy"] == pytest.approx(((schedule > 0.5) == (truth > 0.5)).mean())
    releases = sum(release_step(truth[:, g]) is not None for g in range(2))
    assert per_step["releases"] == fitted["releases"] == releases


def test_the_closed_loop_benchmark_gives_placing_perfect_goals_with_and_without_the_cue(
    tmp_path, monkeypatch, capsys
):
    data = tmp_path / "place.h5"
    generate = ["generate", "--task", "place", "--n-train", "1", "--n-val", "1", "--n-test", "1",
                "--image-size", str(SIZE), "--seed", "7", "--no-progress"]  # fmt: skip
    assert cli_main([*generate, "--workers", "1", "--out", str(data)]) == 0
    gg, inv, cue_path, cue = _hierarchy_files(tmp_path, tiny())
    built = []  # the gripper cue each policy the benchmark builds is given
    real_init = HierarchicalPolicy.__init__

    def recording_init(self, *args, **kwargs):
        built.append(kwargs.get("gripper_cue"))
        real_init(self, *args, **kwargs)

    monkeypatch.setattr(HierarchicalPolicy, "__init__", recording_init)
    bench = load_benchmark("closed_loop")
    out, report = tmp_path / "results", tmp_path / "rows.json"
    argv = ["closed_loop.py", "--tasks", "place", "--episodes", "1", "--workers", "1",
            "--videos", "0", "--image-size", str(SIZE), "--hierarchy", str(gg), str(inv),
            "--place-goal-generator", str(gg), "--place-inverse-model", str(inv),
            "--place-gripper-cue", str(cue_path), "--oracle-data", str(data),
            "--out", str(out), "--json", str(report)]  # fmt: skip
    monkeypatch.setattr("sys.argv", argv)
    bench.main()
    rows = {r["method"]: r for r in json.loads(report.read_text())["rows"]}
    oracle = "inverse model, trained on place, perfect goals (test demos)"
    helped = ", help: lead 1 + wrist orientation"  # the learned rows' default: the task's help
    assert {
        oracle + helped,
        oracle + " + gripper cue" + helped,
        "hierarchy + gripper cue, trained on place (ours)" + helped,
    } <= set(rows)
    assert all(r["aggregate"]["episodes"] == 1 for r in rows.values())
    # the last two policies built are the perfect-goal rows: without the cue, then with it
    assert built[-2] is None and isinstance(built[-1], GripperCue)
    weights = built[-1].state_dict()
    assert all(torch.equal(weights[k], v) for k, v in cue.state_dict().items())
    assert oracle + " + gripper cue" + helped in capsys.readouterr().out  # the printed table

    monkeypatch.setattr("sys.argv", ["closed_loop.py", "--place-goal-generator", str(gg)])
    with pytest.raises(SystemExit):
        bench.main()
    assert "give both --place-goal-generator and --place-inverse-model" in capsys.readouterr().err
