"""Test session set-up."""

import os

# As the CLI does: OpenMP's busy-waiting threads slow torch tenfold on a loaded 2-core
# machine; it must be set before torch is imported.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
