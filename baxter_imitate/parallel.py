"""Where the workers of dataset generation and evaluation run: local processes or Ray.

Both :func:`baxter_imitate.data.dataset.generate` and
:func:`baxter_imitate.evaluation.runner.evaluate` cut their work into independent jobs (one
demo, one episode) that are fixed by their seeds, and hand them to :func:`run`, which runs them
on a :class:`Backend`:

* ``local`` (the default): a process pool on this machine, started with ``spawn`` (MuJoCo's
  OpenGL contexts and torch do not survive a ``fork``); one worker runs the jobs in this
  process.
* ``ray``: one Ray task per job (``num_cpus=1``) on a local Ray started on demand (with as
  many CPUs as workers) or on the running cluster at ``ray_address``; needs the optional
  extra ``pip install 'baxter-imitate[ray]'``, and every node must have the same
  baxter-imitate installed.

Whatever the backend, every result comes back to this process, in the order the jobs finish,
through one callback (``on_result``): the caller's progress bar, its resume journal (the
dataset's part files, the evaluation's ``episodes.jsonl``) and its lock stay in one place,
and the result does not depend on the backend or the number of workers.

Files. A job writes its files (a demo's part file, an episode's video) under a folder it
receives as its first argument. Local workers share this machine's disk, so they get the
caller's folder itself. Ray tasks may run on nodes that do not share it: each gets a fresh
temporary folder on its node, and what it wrote there travels back with its result and is
written into the caller's folder (each file under a temporary name, then renamed, so a kill
leaves no half file) before ``on_result`` sees the result.

Every worker process runs with one OpenMP/torch thread (each job is given one CPU, and two
busy-waiting OpenMP pools on one core run many times slower) and inherits this process's
``MUJOCO_GL`` / ``PYOPENGL_PLATFORM`` choice of OpenGL backend. A worker's per-process state
(the evaluation's env and policy) is built once per process by ``initializer``: by the pool's
initializer locally, and on a process's first task with Ray (cached for the next ones).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import importlib.util
import logging
import multiprocessing
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

BACKENDS = ("local", "ray")
INSTALL_HINT = "pip install 'baxter-imitate[ray]'"
# Forwarded to every worker as this process has them: the OpenGL backend rendering chose.
_FORWARDED = ("MUJOCO_GL", "PYOPENGL_PLATFORM")


class WorkerError(RuntimeError):
    """A worker process (or a Ray node) died before its job finished."""


@dataclasses.dataclass(frozen=True)
class Backend:
    """Where :func:`run` runs its jobs.

    Args:
        name: ``"local"`` (a process pool on this machine) or ``"ray"``.
        ray_address: the Ray cluster to connect to (``"auto"``, ``"ray://host:10001"``,
            ``"host:6379"``); ``None`` starts a local Ray for the run and stops it after.
            Only with ``name="ray"``.

    Raises:
        ValueError: for another name, an address without ``ray``, or ``ray`` when Ray is
            not installed (the message names the extra to install).

    """

    name: str = "local"
    ray_address: str | None = None

    def __post_init__(self) -> None:
        if self.name not in BACKENDS:
            raise ValueError(f"--backend must be one of {', '.join(BACKENDS)}, got {self.name!r}")
        if self.ray_address is not None and self.name != "ray":
            raise ValueError(
                f"--ray-address {self.ray_address} needs --backend ray (the {self.name} backend "
                "runs on this machine)"
            )
        # refused here, before a run takes its lock or starts any work
        if self.name == "ray" and importlib.util.find_spec("ray") is None:
            raise ValueError(f"--backend ray needs Ray, which is not installed: {INSTALL_HINT}")

    def describe(self) -> str:
        """A few words for log lines: ``local``, ``ray (local)`` or ``ray at ADDRESS``."""
        if self.name == "local":
            return "local"
        return f"ray at {self.ray_address}" if self.ray_address else "ray (local)"


def default_workers() -> int:
    """All the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def run(
    fn: Callable[..., Any],
    jobs: Sequence[tuple],
    on_result: Callable[[Any], None],
    folder: str | Path,
    workers: int | None = None,
    backend: Backend | str = "local",
    initializer: Callable[..., None] | None = None,
    initargs: tuple = (),
) -> int:
    """Run ``fn(folder, *job)`` for every job; pass each result to ``on_result`` as it finishes.

    Args:
        fn: a module-level function (it is pickled by reference), ``fn(folder, *job)``.
        jobs: the argument tuples, one per job.
        on_result: called in this process with every result, in the order the jobs finish,
            after the files the job wrote are in ``folder``.
        folder: where the jobs' files belong (see the module docstring).
        workers: jobs running at a time (at most ``len(jobs)``). Default: all cores of this
            machine; for a Ray cluster at an address, all CPUs of the cluster. With the local
            backend, 1 runs the jobs in this process.
        backend: a :class:`Backend` or a backend name.
        initializer: called once in every worker process with ``initargs``, before its first
            job (with one local worker: once, in this process).
        initargs: its arguments (picklable).

    Returns:
        The number of workers used.

    Raises:
        WorkerError: if a worker process dies (the results passed on so far stay passed on).
        ValueError: for the ray backend when Ray is not installed (the message says how).
        Exception: whatever ``fn`` or ``initializer`` raises, as raised.

    """
    backend = Backend(backend) if isinstance(backend, str) else backend
    jobs = list(jobs)
    if not jobs:
        return 0
    if backend.name == "ray":
        return _run_ray(fn, jobs, on_result, str(folder), workers, backend, initializer, initargs)
    workers = max(1, min(int(workers or default_workers()), len(jobs)))
    if workers == 1:
        if initializer is not None:
            initializer(*initargs)
        for job in jobs:
            on_result(fn(str(folder), *job))
        return 1
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_start_worker,
        initargs=(worker_environ(), initializer, initargs),
    )
    try:
        futures = [pool.submit(fn, str(folder), *job) for job in jobs]
        for fut in concurrent.futures.as_completed(futures):
            on_result(fut.result())
    except concurrent.futures.process.BrokenProcessPool as err:
        raise WorkerError(f"a worker process died ({err})") from err
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return workers


# ---------------------------------------------------------------------------- workers
def worker_environ() -> dict[str, str]:
    """The environment variables every worker process sets before its first job."""
    env = {"OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY", "PASSIVE")}
    env.update({k: os.environ[k] for k in _FORWARDED if k in os.environ})
    return env


def exit_with_parent(poll_s: float = 2.0) -> None:
    """End this worker process soon after the process that started it is killed.

    A ``kill -9`` of a run leaves its pool's workers running (they finish their job and
    more), and the same command run again would then have two writers of one demo or
    episode. A daemon thread watches the parent's pid (a killed parent's children are
    handed to another process); Linux's ``PR_SET_PDEATHSIG`` is not honoured in every
    sandbox. What the run had finished is on disk: the rerun resumes from it.
    """
    import threading

    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(poll_s)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="exit-with-parent").start()


def _start_worker(environ: dict, initializer, initargs: tuple) -> None:
    """Set up a worker process: one thread, the caller's OpenGL backend, its state."""
    exit_with_parent()
    os.environ.update(environ)  # before torch or mujoco is imported by the jobs
    if "torch" in sys.modules:  # imported already (by the parent's main module, say)
        sys.modules["torch"].set_num_threads(1)
    if initializer is not None:
        initializer(*initargs)


_RAY_STATE: dict = {}  # in a Ray worker process: the (initializer, initargs) it was set up with


def _ray_job(environ: dict, initializer, initargs: tuple, fn, job: tuple) -> tuple[Any, dict]:
    """A Ray task: set the process up on its first task, run ``fn`` in a scratch folder.

    Returns ``fn``'s result and the files it wrote, ``{relative path: bytes}``.
    """
    key = (initializer, initargs)
    if _RAY_STATE.get("key") != key:  # Ray reuses worker processes: build the state once
        _start_worker(environ, initializer, initargs)
        _RAY_STATE["key"] = key
    scratch = Path(tempfile.mkdtemp(prefix="baxter-imitate-"))
    try:
        result = fn(str(scratch), *job)
        files = {
            str(p.relative_to(scratch)): p.read_bytes() for p in scratch.rglob("*") if p.is_file()
        }
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return result, files


def _import_ray():
    try:
        import ray
    except ImportError as err:
        raise ImportError(
            f"--backend ray needs Ray, which is not installed ({err}); install the extra: "
            f"{INSTALL_HINT}"
        ) from err
    return ray


def _ray_start(ray, backend: Backend, workers: int | None) -> bool:
    """Connect to (or start) Ray unless this process already has; True if we did."""
    if ray.is_initialized():  # a caller (a notebook, a test) holds a connection: use it
        return False
    quiet = {"log_to_driver": False, "logging_level": logging.ERROR}
    if backend.ray_address:
        try:
            ray.init(address=backend.ray_address, **quiet)
        except ConnectionError as err:
            raise RuntimeError(
                f"cannot connect to the Ray cluster at --ray-address {backend.ray_address} "
                f"({err}); start it with `ray start --head` or check the address"
            ) from err
    else:
        ray.init(num_cpus=int(workers or default_workers()), include_dashboard=False, **quiet)
    return True


def _write_atomically(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _run_ray(fn, jobs, on_result, folder: str, workers, backend, initializer, initargs) -> int:
    ray = _import_ray()
    started = _ray_start(ray, backend, workers)
    try:
        if not workers:
            workers = int(ray.cluster_resources().get("CPU", 1))
        workers = max(1, min(int(workers), len(jobs)))
        task = ray.remote(num_cpus=1)(_ray_job)
        environ = worker_environ()
        todo = iter(jobs)
        pending: list = []

        def submit() -> None:
            job = next(todo, None)
            if job is not None:
                pending.append(task.remote(environ, initializer, initargs, fn, job))

        # at most `workers` tasks in flight: the cluster's other CPUs stay free for others,
        # and finished results do not pile up in the object store
        for _ in range(workers):
            submit()
        try:
            while pending:
                [ready], _ = ray.wait(pending, num_returns=1)
                pending.remove(ready)
                try:
                    result, files = ray.get(ready)
                except ray.exceptions.RayTaskError:
                    raise  # the job's own error (it is also an instance of the error's class)
                except ray.exceptions.RayError as err:
                    raise WorkerError(f"a Ray worker or node died ({err})") from err
                for name, data in files.items():
                    _write_atomically(Path(folder) / name, data)
                on_result(result)
                submit()
        finally:
            for ref in pending:
                ray.cancel(ref)
    finally:
        if started:
            ray.shutdown()
    return workers
