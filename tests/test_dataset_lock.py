"""One writer per dataset: a second run is refused, a dead run's lock is stale, kill -9 resumes.

The reference is one uninterrupted run (3 place demos at 32 pixels, one worker); the kill
test interrupts the same command with SIGKILL after its first demo, reruns it and compares
the bytes of the two files. Nothing here depends on the file's layout.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest

from baxter_imitate.cli import main
from baxter_imitate.data import dataset, locking
from baxter_imitate.data.locking import LockedError, WriterLock, lock_path

ARGS = ["--task", "place", "--n-train", "3", "--n-val", "0", "--n-test", "0"]
ARGS += ["--image-size", "32", "--workers", "1", "--no-progress"]
HOLD = (
    "import sys\nfrom baxter_imitate.data.locking import WriterLock\n"
    "with WriterLock(sys.argv[1]):\n    print('locked', flush=True)\n    sys.stdin.read()\n"
)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "place.h5"
    assert main(["generate", *ARGS, "--out", str(out)]) == 0
    assert not lock_path(out).exists()  # a finished run leaves no lock file
    return out


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _differences(a: Path, b: Path) -> list[str]:
    """The objects and attributes whose contents differ (to tell data from byte changes)."""

    def load(path: Path) -> dict:
        out = {}
        with h5py.File(path, "r") as f:
            out["/@attrs"] = {k: str(v) for k, v in f.attrs.items()}

            def visit(name, obj):
                if isinstance(obj, h5py.Dataset):
                    out[name] = hashlib.sha256(obj[()].tobytes()).hexdigest()
                out[name + "@attrs"] = {k: str(v) for k, v in obj.attrs.items()}

            f.visititems(visit)
        return out

    x, y = load(a), load(b)
    return sorted(k for k in x.keys() | y.keys() if x.get(k) != y.get(k))


def _holder(out: Path) -> subprocess.Popen:
    """A separate process that holds the writer lock of ``out`` until its stdin closes."""
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().strip() == "locked"
    return proc


# ---------------------------------------------------------------------------- refusal
def test_a_second_writer_is_refused_with_the_first_named(reference, tmp_path, capsys):
    out = tmp_path / "place.h5"
    holder = _holder(out)
    try:
        assert main(["generate", *ARGS, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert f"{out} is being written by another run (pid {holder.pid} on " in err
        assert socket.gethostname() in err and "UTC" in err
        assert "WriterLock(sys.argv[1])" in err  # the holder's command line
        assert "wait for it to finish or stop it" in err
        assert "a run that crashed releases the lock by itself" in err
        assert "Traceback" not in err
        assert not out.exists() and not dataset._parts_dir(out).exists()  # nothing touched

        # even the check of a complete file waits for the writer to be gone
        copy = tmp_path / "copy.h5"
        shutil.copy(reference, copy)
        with WriterLock(copy):  # (held in this very process, on another open file)
            with pytest.raises(LockedError, match=f"pid {os.getpid()} on "):
                dataset.generate("place", copy, 3, 0, 0, image_size=32, workers=1, log=None)
    finally:
        holder.stdin.close()
        holder.wait(timeout=30)
    assert not lock_path(out).exists()  # the holder removed its lock file on release
    assert main(["generate", *ARGS, "--out", str(copy)]) == 0
    assert "nothing to do" in capsys.readouterr().out
    assert not lock_path(copy).exists()


def test_the_lock_file_says_who_holds_it(tmp_path):
    out = tmp_path / "x.h5"
    with WriterLock(out) as lock:
        assert lock.locked and lock.path == tmp_path / "x.h5.lock"
        holder = json.loads(lock.path.read_text())
        assert holder["pid"] == os.getpid() and holder["host"] == socket.gethostname()
        assert holder["started"].endswith(" UTC") and holder["command"]
        # what `paper_tables.py --status` shows of a unit being made; asking takes nothing
        assert WriterLock(out).holder().startswith(f"pid {os.getpid()} on {socket.gethostname()}")
        assert lock.path.exists()
    assert not lock.locked and not lock.path.exists()
    assert WriterLock(out).holder() is None


# ---------------------------------------------------------------------------- stale locks
def test_a_dead_writers_lock_is_stale_and_taken_over(reference, tmp_path):
    copy = tmp_path / "place.h5"
    shutil.copy(reference, copy)
    holder = _holder(copy)
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait(timeout=30)
    stale = lock_path(copy)
    assert json.loads(stale.read_text())["pid"] == holder.pid  # left behind, with its JSON
    assert WriterLock(copy).holder() is None  # but held by no one
    said: list[str] = []
    result = dataset.generate("place", copy, 3, 0, 0, image_size=32, workers=1, log=said.append)
    assert result["status"] == "exists"
    assert any(f"taking over the stale lock of pid {holder.pid} on " in m for m in said), said
    assert not stale.exists()


def test_an_acquirer_racing_with_a_release_locks_the_current_file(tmp_path, monkeypatch):
    # The holder unlinks its lock file and lets go between another run's open and flock: that
    # run then holds a lock on a dead inode, must notice it (stat compare) and start again.
    out = tmp_path / "x.h5"
    first = WriterLock(out).acquire()
    real_flock = locking.fcntl.flock
    calls = []

    def flock(fd, op):
        if not calls:
            first.release()
        calls.append(fd)
        return real_flock(fd, op)

    monkeypatch.setattr(locking.fcntl, "flock", flock)
    second = WriterLock(out).acquire()
    monkeypatch.undo()
    try:
        assert len(calls) == 2  # locked the dead inode, noticed, retried
        assert second.path.exists() and json.loads(second.path.read_text())["pid"] == os.getpid()
        with pytest.raises(LockedError):  # and the file on disk is really held
            WriterLock(out).acquire()
    finally:
        second.release()
    assert not second.path.exists()


# ---------------------------------------------------------------------------- kill -9
def _wait_for_a_part(parts: Path, proc: subprocess.Popen, timeout: float = 240) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if any(parts.rglob("*.h5")):  # finished demos only (unfinished ones end in .tmp<pid>)
            return
        if proc.poll() is not None:
            pytest.fail(f"generate ended (rc {proc.returncode}) before a demo was written")
        time.sleep(0.02)
    pytest.fail(f"no demo in {parts} after {timeout} s")


def test_kill_9_then_rerun_gives_the_same_bytes(reference, tmp_path):
    out = tmp_path / "place.h5"
    parts = dataset._parts_dir(out)
    cmd = [sys.executable, "-m", "baxter_imitate.cli", "generate", *ARGS, "--out", str(out)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    try:
        _wait_for_a_part(parts, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists() and 1 <= len(list(parts.rglob("*.h5"))) < 3
    assert json.loads(lock_path(out).read_text())["pid"] == proc.pid  # a stale lock file

    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"taking over the stale lock of pid {proc.pid} on " in rerun.stdout
    assert "resuming" in rerun.stdout
    assert not parts.exists() and not lock_path(out).exists()
    # (a mismatch here with equal data would be HDF5 bookkeeping; with unequal data, the
    # simulator's code changed between the reference and this run, or generation is not
    # deterministic)
    assert _sha256(out) == _sha256(reference), _differences(out, reference)
