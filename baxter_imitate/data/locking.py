"""One writer per output file: an advisory lock next to the file, ``<out>.lock``.

:func:`baxter_imitate.data.dataset.generate` holds a :class:`WriterLock` from before it looks at
the output file until the file is complete, so that two ``baxter-imitate generate`` runs on
the same ``--out`` cannot interleave their demos, parts folders or consolidation. The second
run is refused with a :class:`LockedError` naming the first (pid, host, start time, command).
"""

from __future__ import annotations

import json
import os
import shlex
import socket
import sys
import time
from collections.abc import Callable
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

_RETRIES = 20  # times to retry when the lock file was removed under an acquirer


class LockedError(RuntimeError):
    """The output is being written by another live run (the message names it)."""


def lock_path(out: str | Path) -> Path:
    """The lock file of an output file: ``<out>.lock`` in the same folder."""
    out = Path(out)
    return out.with_name(out.name + ".lock")


def _command() -> str:
    argv = list(getattr(sys, "orig_argv", None) or sys.argv)
    if argv:
        argv[0] = os.path.basename(argv[0])
    if len(argv) > 1 and os.path.basename(argv[1]) == "baxter-imitate":  # python <script>
        argv = argv[1:]
        argv[0] = "baxter-imitate"
    return shlex.join(argv)


def _describe(holder: dict) -> str:
    pid = holder.get("pid", "?")
    host = holder.get("host", "?")
    started = holder.get("started", "?")
    command = " ".join(str(holder.get("command", "?")).split())  # (one line)
    if len(command) > 200:
        command = command[:197] + "..."
    return f"pid {pid} on {host}, started {started}: `{command}`"


def _read_holder(fd: int) -> dict | None:
    """The JSON a holder wrote into the lock file, or ``None`` (empty, or half written)."""
    try:
        text = os.pread(fd, 1 << 16, 0).decode("utf-8", "replace")
        holder = json.loads(text)
    except (OSError, ValueError):
        return None
    return holder if isinstance(holder, dict) else None


class WriterLock:
    """An exclusive, non-blocking lock on ``<out>.lock``, held as a context manager.

    ``with WriterLock(out):`` opens (creating it if need be) ``<out>.lock`` and takes
    ``fcntl.flock(LOCK_EX | LOCK_NB)`` on it, then writes the holder's pid, host, command
    line and start time into it as JSON. If another process holds the lock,
    :class:`LockedError` is raised at once, with those details in its message.

    Stale locks: the kernel releases a ``flock`` when the last descriptor of the open file
    closes, which includes the death of its process by any signal (``kill -9`` too). A
    lock file left behind by a crashed run is therefore not held by anyone, and the next
    run simply takes it over (and says whose it was). No pid liveness check is involved,
    so a reused pid cannot fool it.

    Removing the file: on release the holder unlinks ``<out>.lock`` *while still holding
    the lock*, then closes it, so no ``.lock`` file is left after a finished run. This is
    safe because every acquirer, once its ``flock`` succeeds, checks that the path still
    names the inode it locked (``fstat`` of its descriptor against ``stat`` of the path);
    if the file was unlinked (or replaced) in between, it has locked a dead inode, so it
    closes it and starts again. Two processes can thus never both believe they hold the
    lock, whatever the interleaving of open, flock, unlink and close.

    Only the process that entered the context holds the lock: the descriptor is opened
    close-on-exec, so worker processes started with ``spawn`` (or any ``exec``) do not
    inherit it. A worker made by a bare ``fork`` would share the lock and keep it alive
    after the parent's death, which is why the dataset's workers use ``spawn``.

    The lock is advisory and POSIX-only (``fcntl``): it works on local file systems and on
    NFS (Linux maps ``flock`` to NFS byte-range locks). Where ``fcntl`` does not exist
    (Windows) it does nothing but say so through ``log``.

    Args:
        out: the output file to protect; the lock is ``<out>.lock`` beside it (its folder
            must exist).
        log: where to print one-line messages (a stale lock taken over), or ``None``.

    """

    def __init__(self, out: str | Path, log: Callable[[str], None] | None = None) -> None:
        self.out = Path(out)
        self.path = lock_path(self.out)
        self._log = log or (lambda _msg: None)
        self._fd: int | None = None

    @property
    def locked(self) -> bool:
        """Whether this object holds the lock now."""
        return self._fd is not None

    def acquire(self) -> WriterLock:
        """Take the lock, or raise :class:`LockedError` if another run holds it."""
        if self._fd is not None:
            raise RuntimeError(f"{self.path} is already held by this WriterLock")
        if fcntl is None:  # pragma: no cover - not POSIX
            self._log(
                f"no file locking on this platform: a second writer of {self.out} is not stopped"
            )
            return self
        for _ in range(_RETRIES):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
            try:
                if self._lock_inode(fd):
                    self._take(fd)
                    self._fd = fd
                    return self
            except BaseException:
                os.close(fd)
                raise
            os.close(fd)  # the holder we raced with unlinked the file: we locked a dead inode
        raise RuntimeError(f"could not lock {self.path}: it keeps being removed and recreated")

    def holder(self) -> str | None:
        """Who holds the lock now (pid, host, start, command), or ``None``; changes nothing.

        A lock file left by a run that ended is not held: ``None``.
        """
        if fcntl is None:  # pragma: no cover - not POSIX
            return None
        try:
            fd = os.open(self.path, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
        except FileNotFoundError:
            return None
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = self._wait_for_holder(fd)
            return _describe(holder) if holder else "a run whose details are unreadable"
        finally:
            os.close(fd)  # (releases the shared lock, if taken)
        return None

    def _lock_inode(self, fd: int) -> bool:
        """Flock ``fd``; True if the path still names its inode, raise if another holds it."""
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise LockedError(self._refusal(self._wait_for_holder(fd))) from None
        return self._is_current(fd)

    def _is_current(self, fd: int) -> bool:
        """Whether ``self.path`` names the inode open as ``fd``."""
        try:
            now = os.stat(self.path)
        except FileNotFoundError:
            return False
        mine = os.fstat(fd)
        return (mine.st_dev, mine.st_ino) == (now.st_dev, now.st_ino)

    def _take(self, fd: int) -> None:
        stale = _read_holder(fd)
        if stale is not None:
            self._log(f"taking over the stale lock of {_describe(stale)} (that run has ended)")
        holder = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "started": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
            "command": _command(),
            "out": str(self.out),
        }
        data = (json.dumps(holder, sort_keys=True) + "\n").encode()
        os.ftruncate(fd, 0)
        os.pwrite(fd, data, 0)

    @staticmethod
    def _wait_for_holder(fd: int, timeout: float = 1.0) -> dict | None:
        """The holder's details; it writes them just after locking, so allow it a moment."""
        deadline = time.monotonic() + timeout
        while True:
            holder = _read_holder(fd)
            if holder is not None or time.monotonic() > deadline:
                return holder
            time.sleep(0.02)

    def _refusal(self, holder: dict | None) -> str:
        who = _describe(holder) if holder else "its details are unreadable"
        return (
            f"{self.out} is being written by another run ({who}); wait for it to finish or "
            f"stop it; a run that crashed releases the lock by itself (lock file {self.path})"
        )

    def release(self) -> None:
        """Remove the lock file and release the lock (unlink first, while still holding it)."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            if self._is_current(fd):  # (not if someone deleted it and another run made a new one)
                os.unlink(self.path)
        finally:
            os.close(fd)  # releases the flock

    def __enter__(self) -> WriterLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
