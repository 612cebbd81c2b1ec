"""Learning in a target task (paper §V, Figs. 6 and 7): Q-learning, π-guidance, PRQ-learning.

:func:`run_learning` is the entry point; :mod:`.reference` is the readable plain-Python
version of every algorithm box and the oracle of the numba :mod:`.kernels`.
"""

from .compiled_policies import CompiledPolicies, TaskArrays, compile_policies, task_arrays
from .config import LearningConfig
from .run import LearningResult, run_learning

__all__ = [
    "CompiledPolicies",
    "LearningConfig",
    "LearningResult",
    "TaskArrays",
    "compile_policies",
    "run_learning",
    "task_arrays",
]
