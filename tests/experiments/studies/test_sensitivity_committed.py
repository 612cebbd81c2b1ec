"""The committed sensitivity studies (docs/sensitivity, its factorial sub-study) render from
their data unchanged. Apart from test_sensitivity.py: each renders a study of thousands of
pairs, and pytest-xdist (``--dist loadfile``) gives each file to one worker."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize("folder", ["sensitivity", "sensitivity/factorial"])
def test_committed_study_renders_unchanged(tmp_path, folder):
    """SENSITIVITY.md of each committed study (the one-at-a-time study, the factorial design) is
    what its sensitivity.json gives: every number in it comes from the data."""
    import shutil
    from pathlib import Path

    from absprob.experiments.studies.sensitivity import write_sensitivity

    committed = Path(__file__).resolve().parents[3] / "docs" / folder
    out = tmp_path / "study"
    shutil.copytree(committed, out)
    data = json.loads((out / "sensitivity.json").read_text())
    text = (committed / "SENSITIVITY.md").read_text()
    command = text.split("Command: `")[1].split("`")[0]
    levels = data.get("factorial", {}).get("levels")
    write_sensitivity(data["runs"], out, data["seconds"], "paper", 2000, (), command, levels)
    assert (out / "SENSITIVITY.md").read_text() == text


def test_a_factorial_study_in_the_factorial_subfolder_is_shown_in_the_outer_report(tmp_path):
    import shutil
    from pathlib import Path

    from absprob.errors import FileFormatError
    from absprob.experiments.studies.sensitivity import write_sensitivity

    committed = Path(__file__).resolve().parents[3] / "docs" / "sensitivity" / "factorial"
    out = tmp_path / "study"
    shutil.copytree(committed, out)
    # the claim compared below alone: each claim's effects are judged on their own (Holm within
    # the claim), so its table is the committed one, and the renders take seconds, not minutes
    claim = "Fig. 10: every transfer method beats no transfer on average (c_2000)"
    data = json.loads((out / "sensitivity.json").read_text())
    for run in data["runs"]:
        run["deciding"] = {claim: run["deciding"][claim]}
    write_sensitivity(data["runs"], out, data["seconds"], "paper", 2000)
    assert "## Factorial design" not in (out / "SENSITIVITY.md").read_text()  # no sub-folder, no levels given
    shutil.copytree(committed, out / "factorial")
    (out / "factorial" / "sensitivity.json").write_text(json.dumps(data))
    write_sensitivity(data["runs"], out, data["seconds"], "paper", 2000)
    text = (out / "SENSITIVITY.md").read_text()
    assert "## Factorial design: 16 runs (the study in [`factorial/`](factorial/SENSITIVITY.md))" in text
    inner = (committed / "SENSITIVITY.md").read_text()
    table = inner[inner.index(f"### {claim}"):]
    assert table[:table.index("\n### ", 5)] in text  # the same effects as the sub-study's own report
    (out / "factorial" / "sensitivity.json").write_text("{}")
    with pytest.raises(FileFormatError, match=r"factorial/sensitivity.json: not a factorial study"):
        write_sensitivity(data["runs"], out, data["seconds"], "paper", 2000)
