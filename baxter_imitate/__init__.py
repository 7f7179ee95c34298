"""baxter-imitate: third-person visual imitation on a MuJoCo-simulated Baxter.

Importing the package registers its Gymnasium environments (``BaxterImitate/Pour-v0``, ``Place-v0``,
``Pour-v1`` and ``Place-v1``; v1 is the current version).
"""

__version__ = "0.8.1"

from baxter_imitate.envs import register_envs as _register_envs  # noqa: E402

_register_envs()
