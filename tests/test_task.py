import numpy as np
import pytest

from baxter_imitate.config import sample_task_config
from baxter_imitate.task import TaskSim


def test_observer_sees_the_state_between_control_steps():
    sim = TaskSim(sample_task_config("place", np.random.default_rng(0)))
    hold = sim.agent_pos()
    times = []
    half = sim.substeps // 2
    sim.step(hold, observer=lambda: times.append(sim.data.time), observe_every=half)
    assert len(times) == 2
    np.testing.assert_allclose(np.diff(times), half * sim.model.opt.timestep)
    with pytest.raises(ValueError, match="must divide"):
        sim.step(hold, observer=lambda: None, observe_every=7)


def test_reset_returns_to_the_same_bytes():
    sim = TaskSim(sample_task_config("pour", np.random.default_rng(1)))
    start = sim.data.qpos.copy()
    for _ in range(3):
        sim.step(np.zeros(16))
    sim.reset()
    assert sim.steps == 0 and sim.data.qpos.tobytes() == start.tobytes()
    assert sim.success_info()["is_success"] is False
