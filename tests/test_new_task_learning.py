"""A new task trains and evaluates with the commands pouring uses: no per-task constant.

The pairing rate (dataset steps per env step) a policy follows the video at, and the gripper
cue's schedule (how many switches, how far ahead), come from the data its models were
trained on, recorded in the checkpoint.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from baxter_imitate.policies.daml import DAML, DAMLConfig, DAMLPolicy
from baxter_imitate.policies.end_to_end import EndToEnd, EndToEndConfig, EndToEndPolicy
from baxter_imitate.policies.gripper_cue import GripperCue, GripperCueConfig
from baxter_imitate.policies.hierarchy import HUMAN_RATE, HierarchicalPolicy
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig
from synthetic import write_synthetic

from baxter_imitate.data import dataset
from baxter_imitate.learning.checkpoint import load_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

SIZE = 32
RATE = 200 / 120  # the synthetic demos' expert takes 120 control steps


def _trained(root, task: str, model_class, config, grippers=None):
    """A synthetic file of ``task`` (2 train demos, 1 val) and a one-step model trained on it."""
    data = write_synthetic(
        root, {"train": 2, "val": 1, "test": 0}, SIZE, task=task, grippers=grippers
    )
    options = TrainOptions(data=data, out=root / "run", threads=1, steps_per_epoch=1,
                           val_batches=1, progress=False, log=None)  # fmt: skip
    train(model_class, config, options)
    return data, root / "run" / "best.pt"


@pytest.fixture(scope="module")
def press_run(tmp_path_factory):
    config = InverseModelConfig(image_size=SIZE, width=4, head=(16,), batch_size=4, epochs=1)
    return _trained(tmp_path_factory.mktemp("press"), "press", InverseModel, config)


def test_the_dataset_and_the_checkpoint_record_the_pairing_rate(press_run):
    data, checkpoint = press_run
    with h5py.File(data) as f:
        assert dataset.pairing_rate(f) == pytest.approx(RATE)
    recorded = load_checkpoint(checkpoint).dataset
    assert recorded["task"] == "press" and recorded["human_rate"] == pytest.approx(RATE)


def test_policies_follow_a_new_tasks_video_at_its_datas_rate(press_run):
    _, checkpoint = press_run
    inverse = load_checkpoint(checkpoint).build(InverseModel)
    assert inverse.dataset["human_rate"] == pytest.approx(RATE)
    policy = HierarchicalPolicy(None, inverse, task="press")
    assert policy.human_rate == pytest.approx(RATE)
    # the paper's two tasks keep their measured rates, whatever the data says
    assert HierarchicalPolicy(None, inverse, task="pour").human_rate == HUMAN_RATE["pour"]
    e2e = EndToEnd(EndToEndConfig(image_size=SIZE, width=4, head=(16,)))
    e2e.dataset = {"human_rate": 1.5}
    assert EndToEndPolicy(e2e, task="stack").human_rate == 1.5
    daml = DAML(DAMLConfig(image_size=SIZE))
    daml.dataset = {"human_rate": 1.25}
    assert DAMLPolicy(daml, task="rotate").human_rate == 1.25


def test_a_checkpoint_without_a_rate_says_what_to_pass(press_run):
    _, checkpoint = press_run
    inverse = load_checkpoint(checkpoint).build(InverseModel)
    inverse.dataset = {"task": "press"}  # as checkpoints before 0.5.0 were written
    with pytest.raises(ValueError, match="no pairing rate for task 'press'.*pass human_rate"):
        HierarchicalPolicy(None, inverse, task="press")
    assert HierarchicalPolicy(None, inverse, task="press", human_rate=2.0).human_rate == 2.0


# a pick: the gripper closes over five steps from step 80 on (the robot's close ramp)
PICK_GRIPPERS = np.ones((200, 2), np.float32)
PICK_GRIPPERS[80:, 1] = 0.0
PICK_GRIPPERS[80:85, 1] = [0.8, 0.6, 0.4, 0.2, 0.0]


@pytest.fixture(scope="module")
def pick_cue(tmp_path_factory):
    config = GripperCueConfig(image_size=SIZE, width=4, head=(8,), batch_size=8, epochs=1,
                              offsets=(0, 10))  # fmt: skip
    root = tmp_path_factory.mktemp("pick")
    return _trained(root, "pick", GripperCue, config, grippers=PICK_GRIPPERS)


def test_the_data_records_how_often_and_how_late_the_persons_gripper_switches(pick_cue):
    data, checkpoint = pick_cue
    with h5py.File(data) as f:
        assert dataset.gripper_changes(f) == 1  # the ramp is one switch
        warp = f["data/train/demo_0/human/time_warp"][()]
        time = f["data/train/demo_0/robot/time"][()]
        shown = dataset.robot_steps_shown(warp, time)
        lag = dataset.gripper_lag(f)
    # the robot's command reads closed (<= 0.5) from step 82; the person's video shows that
    # moment at the first frame whose plan time reaches the robot's step 82
    person = int(np.flatnonzero(shown >= 82)[0])
    assert lag == pytest.approx(person - 82)  # each switch counted at the step before it
    recorded = load_checkpoint(checkpoint).dataset
    assert recorded["gripper_changes"] == 1 and recorded["gripper_lag"] == pytest.approx(lag)


def test_a_cue_for_a_new_task_sends_its_datas_schedule(pick_cue):
    data, checkpoint = pick_cue
    cue = load_checkpoint(checkpoint).build(GripperCue)
    inverse = InverseModel(InverseModelConfig(image_size=SIZE, width=4, head=(16,)))
    inverse.dataset = {"human_rate": RATE}
    policy = HierarchicalPolicy(None, inverse, task="pick", gripper_cue=cue)
    assert policy.gripper_lead == round(cue.dataset["gripper_lag"])
    with h5py.File(data) as f:
        video = f["data/train/demo_0/human/images"][()]
    policy.reset(video, {}, perfect_goals=video)
    switches = np.count_nonzero(np.diff(policy.gripper_schedule, axis=0), axis=0)
    assert switches.max() <= 1  # the data's most switches, whatever the untrained cue says
    # placing keeps its measured lead; a cue that records no lag says what to pass
    assert HierarchicalPolicy(None, inverse, task="place", gripper_cue=cue).gripper_lead == 40
    cue.dataset = {"task": "pick"}
    with pytest.raises(ValueError, match="no gripper lead for task 'pick'.*pass gripper_lead"):
        HierarchicalPolicy(None, inverse, task="pick", gripper_cue=cue)
    assert HierarchicalPolicy(None, inverse, task="pick", gripper_cue=cue, gripper_lead=5)
