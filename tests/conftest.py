"""Test session set-up."""

import os

# As the CLI does: OpenMP's busy-waiting threads slow torch tenfold on a loaded 2-core
# machine; it must be set before torch is imported.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


import pytest  # noqa: E402


@pytest.fixture
def torch_one_thread_seeded():
    """One torch thread and seed 0 for a test (the model tests use it for every test).

    On a shared 2-core machine OpenMP's two threads wait on each other and tiny networks run
    10-30 times slower than on one; the seed makes initial weights repeatable.
    """
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    yield
    torch.set_num_threads(threads)
