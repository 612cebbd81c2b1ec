"""absprob: transfer in reinforcement learning through stochastic abstract policies.

Importing the package registers its Gymnasium ids (``absprob/Navigation-v0``,
``absprob/Terrain-v0``, ...; docs/environments.md) without importing Gymnasium itself.
"""

from . import registration as _registration

__version__ = "0.1.0"

_registration.install()
