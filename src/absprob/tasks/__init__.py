"""The compiled-task layer: a task compiled into arrays (:mod:`.compiled`), the stochastic abstract
policies and libraries over its abstract states (:mod:`.policies`) and their fallback for abstract
states never seen (:mod:`.fallback`). It may import ``relational``, ``domains`` and ``support``.

``from absprob.tasks import Task, compile_task`` reads the compiled layer's names from here; they
are loaded on first use, so that importing :mod:`.fallback_names` (the command-line parsers do)
loads no numpy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .compiled import (
        AbstractRegistry, CompiledTask, Task, compile_model, compile_task, default_registry, file_stamp,
        ground_model, problem_of, task_name,
    )

__all__ = ["AbstractRegistry", "CompiledTask", "Task", "compile_model", "compile_task", "default_registry",
           "file_stamp", "ground_model", "problem_of", "task_name"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        return getattr(importlib.import_module(".compiled", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
