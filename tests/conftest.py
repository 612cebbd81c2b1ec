"""The suite's one option: ``--long`` also runs the tests marked ``long`` (the adversarial runs
of many inputs and many kills, minutes each), left out of the default suite and of CI, which
run their quick subsets (tests/commands/test_input_contract.py, the kill test of
tests/experiments/run/test_reliability.py)."""

from __future__ import annotations

import pytest


def pytest_addoption(parser):
    parser.addoption("--long", action="store_true", help="also run the tests marked long (adversarial, minutes each)")


def pytest_configure(config):
    config.addinivalue_line("markers", "long: an adversarial run of many inputs or kills; runs with --long")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--long"):
        return
    skip = pytest.mark.skip(reason="a long adversarial run: pytest --long runs it")
    for item in items:
        if "long" in item.keywords:
            item.add_marker(skip)
