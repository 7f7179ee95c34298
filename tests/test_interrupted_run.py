"""A run killed with ``kill -9`` leaves no worker behind to race the rerun."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

SCRIPT = textwrap.dedent(
    """
    import concurrent.futures, multiprocessing, os, sys, time
    from baxter_imitate.parallel import exit_with_parent

    def job(path):
        with open(path, "w") as f:
            f.write(str(os.getpid()))
        time.sleep(120)  # a long job: a demo, an episode, a training

    if __name__ == "__main__":
        context = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(
            1, mp_context=context, initializer=exit_with_parent
        ) as pool:
            pool.submit(job, sys.argv[1]).result()
    """
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:  # a zombie has exited
        return f.read().split(")")[-1].split()[0] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_pool_worker_exits_when_its_run_is_killed(tmp_path):
    script, marker = tmp_path / "run.py", tmp_path / "worker.pid"
    script.write_text(SCRIPT)
    run = subprocess.Popen([sys.executable, str(script), str(marker)])
    deadline = time.monotonic() + 60
    while not marker.exists() or not marker.read_text():
        assert time.monotonic() < deadline, "the worker never started"
        time.sleep(0.1)
    worker = int(marker.read_text())
    assert _alive(worker)
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    deadline = time.monotonic() + 15  # the watchdog polls every 2 s
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _alive(worker), "the worker outlived the killed run"
