"""The long adversarial runs, marked ``long`` (``pytest --long tests/fuzz``): the fuzz run of
every input class at 300 inputs each (run_fuzz.py), and a stored study killed at many moments."""

from __future__ import annotations

import pytest

from tests.fuzz import run_fuzz


@pytest.mark.long
def test_the_fuzz_run_of_every_input_class_finds_no_failure(capsys):
    status = run_fuzz.main(["--examples", "300"])
    report = capsys.readouterr().out
    assert status == 0, report
    assert "FAILED " not in report and "module config" in report and "stored cell" in report
