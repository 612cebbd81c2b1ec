"""Process-wide caches under threads (memo.py): one value per key or object, and a registry that
two cells grow at once on the threads of one Dask worker stays consistent."""

from __future__ import annotations

import gc
import threading
import time
import weakref
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from absprob.domains.navigation import NAVIGATION, ground_model, load_map
from absprob.support.memo import memoize, per_object
from absprob.tasks.compiled import AbstractRegistry, compile_model


def test_memoize_computes_each_key_once_under_threads():
    calls = []

    @memoize()
    def slow(x, y=1):
        calls.append(x)
        time.sleep(0.05)
        return object()

    barrier = threading.Barrier(8)

    def call(i):
        barrier.wait()
        return slow(i % 2) if i % 4 else slow(i % 2, y=1)

    with ThreadPoolExecutor(8) as pool:
        results = list(pool.map(call, range(8)))
    assert sorted(calls) == [0, 1]
    assert len({id(r) for r in results}) == 2  # one object per key, the default filled in


def test_memoize_drops_the_oldest_beyond_maxsize():
    @memoize(maxsize=2)
    def square(x):
        return x * x

    assert [square(i) for i in (1, 2, 3, 1)] == [1, 4, 9, 1]


def test_memoize_with_a_key_caches_on_the_key_alone():
    calls = []

    @memoize(key=lambda digest, data: digest)
    def parse(digest, data):
        calls.append(digest)
        return list(data)

    first = parse("a", {"x": 1})  # a dict argument: not hashable, not part of the key
    assert parse("a", {"y": 2}) is first and calls == ["a"]
    assert parse("b", {"y": 2}) == ["y"] and calls == ["a", "b"]


def test_per_object_keeps_one_value_per_live_object_and_lets_it_go():
    class Thing:
        pass

    calls = []

    @per_object
    def derived(obj):
        calls.append(type(obj))
        return [len(calls)]

    a, b = Thing(), Thing()
    assert derived(a) is derived(a) and derived(b) == [2] and len(calls) == 2
    ref = weakref.ref(a)
    del a
    gc.collect()
    assert ref() is None  # the cache does not keep its keys alive


def test_per_object_gives_every_thread_the_same_value():
    class Thing:
        pass

    thing = Thing()
    barrier = threading.Barrier(8)

    @per_object
    def derived(obj):
        time.sleep(0.01)
        return object()

    def call(_):
        barrier.wait()
        return derived(thing)

    with ThreadPoolExecutor(8) as pool:
        results = list(pool.map(call, range(8)))
    assert len({id(r) for r in results}) == 1


def test_registry_grown_by_threads_is_consistent():
    navmap = load_map("fv2006")
    models = [ground_model(navmap, g) for g in navmap.goals[:8]]
    shared = AbstractRegistry(NAVIGATION)
    errors = []

    def compile_and_read(model):
        try:
            task = compile_model(model, registry=shared)
            for _ in range(20):
                mask = shared.action_mask()
                assert mask.shape[0] >= task.sigma.max() + 1
                assert all(mask[sid].sum() == len(shared.actions(sid)) for sid in np.unique(task.sigma))
            return task
        except Exception as e:  # noqa: BLE001 - collected and asserted below
            errors.append(e)

    with ThreadPoolExecutor(4) as pool:
        tasks = list(pool.map(compile_and_read, models))
    assert errors == []
    sequential = AbstractRegistry(NAVIGATION)
    for model in models:
        compile_model(model, registry=sequential)
    assert {shared.state(i).key for i in range(len(shared))} == {sequential.state(i).key for i in range(len(sequential))}
    assert len(shared) == len(sequential)
    for task in tasks:  # every ground state keeps the abstract state it has when compiled alone
        alone = compile_model(task.model, registry=sequential)
        assert [shared.state(i).key for i in task.sigma] == [sequential.state(i).key for i in alone.sigma]


def test_action_mask_grows_with_the_registry_and_is_a_copy():
    navmap = load_map("fv2006")
    registry = AbstractRegistry(NAVIGATION)
    compile_model(ground_model(navmap, navmap.goals[0]), registry=registry)
    first = registry.action_mask()
    first[:] = False  # the caller's array: the registry's own rows are untouched
    again = registry.action_mask()
    assert again.any() and again is not first
    compile_model(ground_model(load_map("newdomain"), load_map("newdomain").goals[0]), registry=registry)
    grown = registry.action_mask()
    assert len(grown) == len(registry) > len(again)
    assert np.array_equal(grown[: len(again)], again)
    for sid in range(len(registry)):  # every row is A_ab(σ), old rows and new ones alike
        assert np.flatnonzero(grown[sid]).tolist() == sorted(registry.actions(sid))
