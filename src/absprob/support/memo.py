"""Process-wide caches that are safe under threads: the one policy of every module-level cache.

Ray and Dask workers run several cells in one process on threads; ``functools.lru_cache``
may then call the function twice for one key and hand the two callers different objects
(two registries of one domain class, say). Two helpers cover the package's caches:

* :func:`memoize` keys on the arguments' values (their ``==`` and hash; objects that compare
  by identity are held by the cache, so their identity stays theirs). It computes each key
  once: callers of one key wait for the first, callers of other keys run on. It holds at most
  ``maxsize`` entries, the oldest dropped first; ``maxsize=None`` only where the keys are a
  run's few tasks or domain classes.
* :func:`per_object` keeps what is derived from one object (a compiled task's index arrays,
  say) for as long as that object lives, keyed weakly, so it is bounded by the objects alive.
  Callers racing on a new object may each compute it, but all of them get the first result
  stored, so every caller of an object sees one value.

Neither keys on ``id()``: an id is reused once its object is gone.
"""

from __future__ import annotations

import functools
import inspect
import threading
import weakref
from typing import Any, Callable, Hashable, TypeVar

F = TypeVar("F", bound=Callable[..., Any])
K = TypeVar("K")
V = TypeVar("V")


def memoize(maxsize: int | None = None, key: Callable[..., Hashable] | None = None) -> Callable[[F], F]:
    """Cache on the arguments (defaults filled in), or on ``key(*arguments)`` when given (for
    arguments that are not hashable or not part of the identity, e.g. data and its digest);
    at most ``maxsize`` entries (oldest dropped first)."""

    def decorate(function: F) -> F:
        cache: dict[Hashable, Any] = {}
        guard = threading.Lock()
        computing: dict[Hashable, threading.Lock] = {}
        signature = inspect.signature(function)
        plain = all(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in signature.parameters.values())
        every = len(signature.parameters)  # a call giving all of them positionally is its own key

        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if kwargs or not plain or len(args) != every:
                bound = signature.bind(*args, **kwargs)
                bound.apply_defaults()  # f(x) and f(x, default) are one key
                args = bound.args
            k = args if key is None else key(*args)
            try:
                return cache[k]
            except KeyError:
                pass
            with guard:
                key_lock = computing.setdefault(k, threading.Lock())
            with key_lock:
                if k in cache:
                    return cache[k]
                value = function(*args)  # positional: bound.args holds them all
                with guard:
                    cache[k] = value
                    computing.pop(k, None)
                    while maxsize is not None and len(cache) > maxsize:
                        del cache[next(iter(cache))]
            return value

        def cache_clear() -> None:
            with guard:
                cache.clear()

        wrapper.cache_clear = cache_clear  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return decorate


def per_object(function: Callable[[K], V]) -> Callable[[K], V]:
    """Cache ``function(obj)`` for as long as ``obj`` lives (a weak key: the cache does not
    keep it alive); one value per object for every caller."""
    cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
    guard = threading.Lock()

    @functools.wraps(function)
    def wrapper(obj: K) -> V:
        found = cache.get(obj)
        if found is None:
            value = function(obj)
            with guard:
                found = cache.setdefault(obj, value)
        return found

    wrapper.cache = cache  # type: ignore[attr-defined]  # the weak mapping itself: a test plants a value in it
    return wrapper
