"""The names of the fallbacks a policy can carry (what they do: :mod:`absprob.tasks.fallback`).

Kept apart from :mod:`absprob.tasks.fallback` because it imports nothing heavy: the command-line
parsers offer these names as choices without loading numpy or SciPy.
"""

from __future__ import annotations

from ..support.checks import shown
from ..errors import ParameterError

FALLBACKS = ("uniform", "existential", "nearest", "nearest-strict", "nearest-blend")


def check_fallback(name: object, where: str = "fallback") -> str:
    """``name`` as a str, or ParameterError naming ``where`` when it is not a fallback."""
    if name not in FALLBACKS:
        raise ParameterError(f"{where} = {shown(name)} is not a fallback (choose from {', '.join(FALLBACKS)})")
    return str(name)
