"""Learning in a target task (paper §V, Figs. 6 and 7): Q-learning, π-guidance, PRQ-learning.

:func:`run_learning` is the entry point; :mod:`.reference` is the readable plain-Python
version of every algorithm box and the oracle of the numba :mod:`.kernels`. The names are
imported on first use, so that reading a configuration does not load numba.
"""

from importlib import import_module
from typing import Any

_WHERE = {
    "CompiledPolicies": ".compiled_policies",
    "TaskArrays": ".compiled_policies",
    "compile_policies": ".compiled_policies",
    "task_arrays": ".compiled_policies",
    "LearningConfig": ".config",
    "LearningResult": ".run",
    "run_learning": ".run",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(_WHERE[name], __name__), name)
    globals()[name] = value
    return value
