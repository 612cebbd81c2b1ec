"""absprob: transfer in reinforcement learning through stochastic abstract policies."""

__version__ = "0.1.0"
