"""Learning: the one training loop every model uses, checkpoints, metrics.

Layer 4, built on :mod:`baxter_imitate.data`: :mod:`~baxter_imitate.learning.model` (the
contract a trainable model fulfils), :mod:`~.trainer` (devices, seeding, epochs, progress,
logs, curves, checkpoints and resume), :mod:`~.checkpoint` (weights plus the config that
built them, loadable without unpickling code) and :mod:`~.metrics` (image and joint
metrics). The models themselves and their policies live in :mod:`baxter_imitate.policies`.
"""
