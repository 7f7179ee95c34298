"""A new task trains and evaluates with the commands pouring uses: no per-task constant.

The pairing rate (dataset steps per env step) a policy follows the video at comes from
the data its models were trained on, recorded in the checkpoint.
"""

from __future__ import annotations

import h5py
import pytest
from baxter_imitate.policies.daml import DAML, DAMLConfig, DAMLPolicy
from baxter_imitate.policies.end_to_end import EndToEnd, EndToEndConfig, EndToEndPolicy
from baxter_imitate.policies.hierarchy import HUMAN_RATE, HierarchicalPolicy
from baxter_imitate.policies.inverse_model import InverseModel, InverseModelConfig
from synthetic import write_synthetic

from baxter_imitate.data import dataset
from baxter_imitate.learning.checkpoint import load_checkpoint
from baxter_imitate.learning.trainer import TrainOptions, train

SIZE = 32
RATE = 200 / 120  # the synthetic demos' expert takes 120 control steps


@pytest.fixture(scope="module")
def press_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("press")
    data = write_synthetic(root, {"train": 2, "val": 1, "test": 0}, SIZE, task="press")
    config = InverseModelConfig(image_size=SIZE, width=4, head=(16,), batch_size=4, epochs=1)
    options = TrainOptions(data=data, out=root / "inv", threads=1, steps_per_epoch=1,
                           val_batches=1, progress=False, log=None)  # fmt: skip
    train(InverseModel, config, options)
    return data, root / "inv" / "best.pt"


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
