"""Process-wide caches that are safe under threads.

Ray and Dask workers run several cells in one process on threads; ``functools.lru_cache``
may then call the function twice for one key and hand the two callers different objects
(two registries of one domain class, say). :func:`memoize` computes each key once: callers
of one key wait for the first, callers of other keys run on.
"""

from __future__ import annotations

import functools
import inspect
import threading
from typing import Any, Callable, TypeVar

F = TypeVar("F", bound=Callable[..., Any])


def memoize(maxsize: int | None = None) -> Callable[[F], F]:
    """Cache on the arguments (defaults filled in); at most ``maxsize`` entries (oldest dropped first)."""

    def decorate(function: F) -> F:
        cache: dict[tuple, Any] = {}
        guard = threading.Lock()
        computing: dict[tuple, threading.Lock] = {}
        signature = inspect.signature(function)

        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()  # f(x) and f(x, default) are one key
            args = bound.args
            try:
                return cache[args]
            except KeyError:
                pass
            with guard:
                key_lock = computing.setdefault(args, threading.Lock())
            with key_lock:
                if args in cache:
                    return cache[args]
                value = function(*args)  # positional: bound.args holds them all
                with guard:
                    cache[args] = value
                    computing.pop(args, None)
                    while maxsize is not None and len(cache) > maxsize:
                        del cache[next(iter(cache))]
            return value

        def cache_clear() -> None:
            with guard:
                cache.clear()

        wrapper.cache_clear = cache_clear  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return decorate
