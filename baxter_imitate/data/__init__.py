"""The paired dataset: generation, the HDF5 format, PyTorch loaders and the demo cache.

Layer 3, built on :mod:`baxter_imitate.tasks`: :mod:`~baxter_imitate.data.dataset`
(``baxter-imitate generate``, the file layout, reading and checking files),
:mod:`~.loaders` (the goal-generator, inverse-model and end-to-end torch datasets),
:mod:`~.locking` (one writer per file) and :mod:`~.demo_cache` (human videos on disk).
"""
