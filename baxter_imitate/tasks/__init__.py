"""The tasks: configurations, the simulated episode, success flags and the scripted experts.

Layer 2, built on :mod:`baxter_imitate.world`: :mod:`~baxter_imitate.tasks.registry` (the
tasks as data: what each one's props, start and success flag are),
:mod:`~baxter_imitate.tasks.config` (a task configuration and its sampler),
:mod:`~.grasping` (start states), :mod:`~.sim` (:class:`~.sim.TaskSim`: fixed-rate control
and latched success), :mod:`~.success` and :mod:`~.judge` (the paper's predicates), and
:mod:`~.experts` (the shared plan, the scripted robot and the scripted person).
"""
