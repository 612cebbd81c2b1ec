"""The first-use notice of the learning kernels: shown only when numba's cache is cold, and
the warm-up call is made only when the kernels are not ready in the process."""

import io
from types import SimpleNamespace

from absprob.learning import warmup


def test_notice_only_when_the_cache_is_cold(monkeypatch):
    calls = []
    for cached, shown in ((False, True), (True, False)):
        monkeypatch.setattr(warmup, "run_executions", SimpleNamespace(signatures=[]))
        monkeypatch.setattr(warmup, "kernels_cached", lambda cached=cached: cached)
        stream = io.StringIO()
        warmup.prepare_kernels(lambda: calls.append(1), stream)
        assert (warmup.NOTICE in stream.getvalue()) is shown
    assert len(calls) == 2


def test_no_warm_up_once_compiled(monkeypatch):
    monkeypatch.setattr(warmup, "run_executions", SimpleNamespace(signatures=["compiled"]))
    stream = io.StringIO()
    assert warmup.prepare_kernels(lambda: 1 / 0, stream) == 0.0 and stream.getvalue() == ""


def test_cache_probe_answers():
    assert warmup.kernels_cached() in (True, False)
