"""Running policies in the environments: episodes, rollout videos.

Layer 5 (on top of the tasks and, for learned policies, :mod:`baxter_imitate.policies`):
:mod:`~baxter_imitate.evaluation.rollout` (one episode of a policy, side-by-side frames)
and :mod:`~.video` (H.264 MP4 files that play in a browser).
"""
